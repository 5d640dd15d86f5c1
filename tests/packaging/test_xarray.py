"""``to_xarray()``: dims, coordinates, units on every variable, and netCDF round trips."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import wiperrs

# Short runs chosen for their outputs' shapes: the lip model's validity is not the subject.
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")


def _units_everywhere(ds: xr.Dataset) -> None:
    for name, var in ds.variables.items():
        assert "units" in var.attrs, name
    assert ds.attrs["wiperrs_version"] == wiperrs.__version__


def _round_trip(ds: xr.Dataset, path: Path) -> xr.Dataset:
    ds.to_netcdf(path)
    with xr.open_dataset(path) as back:
        loaded = back.load()
    xr.testing.assert_identical(loaded, ds)
    return loaded


@pytest.fixture(scope="module")
def design() -> wiperrs.Design:
    return wiperrs.Design.paper_chain().replace("t_end", 0.05)


def test_contact_dataset(design: wiperrs.Design, tmp_path: Path) -> None:
    c = wiperrs.solve_contact(design.blade, design.screen, design.load, design.attachment)
    ds = c.to_xarray()
    assert dict(ds.sizes) == {"node": design.blade.n_nodes}
    np.testing.assert_array_equal(ds["s"].values, c.s)
    np.testing.assert_array_equal(ds["force"].values, c.force)
    np.testing.assert_array_equal(ds["in_contact"].values, c.in_contact)
    assert ds["s"].attrs["units"] == "m" and ds["pressure"].attrs["units"] == "N/m"
    assert ds.attrs["load"] == design.load and ds.attrs["blade.ei"] == design.blade.ei
    _units_everywhere(ds)
    back = _round_trip(ds, tmp_path / "contact.nc")
    assert back["in_contact"].dtype == np.bool_


def test_contact_dataset_of_a_height_profile(design: wiperrs.Design) -> None:
    heights = np.zeros(design.blade.n_nodes)
    c = wiperrs.solve_contact(design.blade, wiperrs.Screen.profile(heights), 15.0)
    ds = c.to_xarray()
    assert "screen_height" in ds and ds["screen_height"].attrs["units"] == "m"


def test_contact_set_dataset(design: wiperrs.Design, tmp_path: Path) -> None:
    screens = [wiperrs.Screen.arc(k) for k in (0.2, 0.5, 0.8)]
    many = wiperrs.solve_contact_many(design.blade, screens, 15.0)
    ds = many.to_xarray()
    assert dict(ds.sizes) == {"screen": 3, "node": design.blade.n_nodes}
    np.testing.assert_array_equal(ds["force"].values, many.force)
    np.testing.assert_array_equal(ds["iterations"].values, many.iterations)
    _units_everywhere(ds)
    _round_trip(ds, tmp_path / "many.nc")


def test_simulation_dataset(design: wiperrs.Design, tmp_path: Path) -> None:
    result = wiperrs.run(design, record=[0, 100, -1], energy=True)
    sim = result.simulation
    ds = sim.to_xarray()
    assert dict(ds.sizes) == {"time": sim.t.size, "node": 3}
    assert ds["x"].dims == ("time", "node")
    picked = [0, 100, design.blade.n_nodes - 1]
    np.testing.assert_array_equal(ds["node"].values, picked)
    np.testing.assert_allclose(ds["s"].values, result.contact.s[picked], rtol=1e-12)
    np.testing.assert_array_equal(ds["radius"].values, design.blade.radius[picked])
    np.testing.assert_array_equal(ds["x"].values, sim.x)
    np.testing.assert_array_equal(ds["normal_force"].values, result.contact.force[picked])
    assert sim.energy is not None
    np.testing.assert_array_equal(ds["stored"].values, sim.energy.stored)
    assert ds["time"].attrs["units"] == "s" and ds["v"].attrs["units"] == "m/s"
    assert ds.attrs["omega"] == design.omega and ds.attrs["friction.law"] == "stribeck"
    assert ds.attrs["lip.mass"] == design.lip.mass and ds.attrs["dt"] == design.dt
    _units_everywhere(ds)
    _round_trip(ds, tmp_path / "sim.nc")


def test_simulation_dataset_of_a_force_table(design: wiperrs.Design, tmp_path: Path) -> None:
    n = design.blade.n_nodes
    forces = np.vstack([np.full(n, 0.04), np.full(n, 0.06)])
    sim = wiperrs.simulate((np.array([0.0, 0.02]), forces), design.blade.radius,
                           lambda t: 1.0 + 0.0 * t, 0.02, lip=design.lip,
                           friction=design.friction, dt=design.dt,
                           sample_rate=design.sample_rate, record=[5])
    ds = sim.to_xarray()
    assert ds["normal_force"].dims == ("force_time", "node")
    assert ds.attrs["omega"] == "callable"
    assert "stored" not in ds
    _units_everywhere(ds)
    _round_trip(ds, tmp_path / "table.nc")
