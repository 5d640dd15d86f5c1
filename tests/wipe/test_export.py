"""WipeRun.to_netcdf and WipeRun.to_zarr: chunked, compressed, streamed from the store, the
attributes round-tripped; a netCDF export opens with plain xarray, wiperrs not importable."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from wiperrs import Surface, WipePattern, WipeRun, simulate_wipe
from wiperrs.errors import ValidityWarning
from wiperrs.wipe import export

PATTERN = WipePattern(math.radians(90.0), 60.0)


@pytest.fixture(scope="module")
def stored(tmp_path_factory: pytest.TempPathFactory) -> WipeRun:
    path = tmp_path_factory.mktemp("export") / "run.wipe"
    # 0.7 s chunks: the stored strokes come in uneven chunks too (zarr needs even ones).
    # The paper's chain reverses its slip through the reversals (stick-slip beyond the
    # linear lip): the run warns, and the exports must carry that warning.
    with pytest.warns(ValidityWarning, match="simulate_wipe: slip reverses"):
        return simulate_wipe(None, Surface.reference(), PATTERN, 2.2, store=path,
                             progress=False, chunk=0.7)


def test_the_export_dataset_is_lazy_and_uniformly_chunked(stored: WipeRun) -> None:
    ds = export.dataset(stored)
    chunks = ds["x"].data.chunks[0]  # Dask: written chunk by chunk, never loaded whole
    assert set(chunks[:-1]) == {export.TIME_CHUNK} and sum(chunks) == stored.samples


def test_netcdf_export_round_trips_and_opens_without_wiperrs(stored: WipeRun,
                                                            tmp_path: Path) -> None:
    path = stored.to_netcdf(tmp_path / "run.nc")
    # A fresh interpreter in which wiperrs cannot be imported: plain xarray must do.
    probe = (
        "import sys, json; sys.modules['wiperrs'] = None\n"
        "try:\n    import wiperrs\nexcept ImportError:\n    pass\n"
        "else:\n    raise SystemExit('wiperrs importable')\n"
        "import xarray as xr\n"
        f"ds = xr.open_dataset({str(path)!r})\n"
        "x = ds['x']\n"
        "print(json.dumps({'shape': list(x.shape), 'units': x.attrs['units'], 'sum': "
        "float(x.sum()), 'chunks': list(x.encoding['chunksizes']), 'zlib': "
        "bool(x.encoding['zlib']), 'attrs': sorted(ds.attrs)}))\n"
    )
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=120, check=True)
    seen = json.loads(proc.stdout)
    x = np.asarray(stored.x)
    assert seen["shape"] == list(x.shape) and seen["units"] == "m"
    assert seen["sum"] == float(x.sum())
    assert seen["chunks"] == [export.TIME_CHUNK, x.shape[1]] and seen["zlib"]
    assert {"config", "design_toml", "warnings"} <= set(seen["attrs"])
    assert path.stat().st_size < 0.9 * export.dataset(stored).nbytes  # compressed


def test_attributes_round_trip(stored: WipeRun, tmp_path: Path) -> None:
    import xarray as xr

    with xr.open_dataset(stored.to_netcdf(tmp_path / "run.nc")) as back:
        assert json.loads(back.attrs["config"]) == json.loads(json.dumps(stored.config))
        tables = tomllib.loads(back.attrs["design_toml"])
        assert tables["run"]["load"] == stored.config["load"]
        assert tables["blade"]["n_nodes"] == 308
        assert stored.warnings  # something to carry
        assert json.loads(back.attrs["warnings"]) == list(stored.warnings)
        assert back["psd"].attrs["units"] == "m2/Hz" and back["time"].attrs["units"] == "s"


def test_zarr_export_round_trips(stored: WipeRun, tmp_path: Path) -> None:
    pytest.importorskip("zarr")
    import xarray as xr

    path = stored.to_zarr(tmp_path / "run.zarr")
    back = xr.open_zarr(path, consolidated=False)
    assert np.array_equal(back["x"].values, np.asarray(stored.x))
    assert back["x"].attrs["units"] == "m" and "design_toml" in back.attrs
    assert back["x"].data.chunks[0][0] == export.TIME_CHUNK
