"""The Rust reductions against the Python ones they replaced, storage options (compression,
float32), xarray views (lazy from a store, netCDF round trip) and summaries."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wiperrs import Surface, WipePattern, WipeRun, contact_through_arc, simulate_wipe
from wiperrs.contact.blade import Blade
from wiperrs.errors import InputError
from wiperrs.wipe.reduce import StrokeAccumulator, WelchAccumulator

# The paper's chain through the reversals leaves the linear lip (its heel travels 1.25 mm,
# past the 1 mm flip travel, and the slip runs against the conveyor for ~2 % of the time as
# the lip flips): simulate_wipe rightly warns of it. Here only that run-level warning is
# expected; tests/wipe/test_validity.py checks it, and any other warning still fails.
pytestmark = pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")

PATTERN = WipePattern(math.radians(90.0), 60.0)
SURFACE = Surface.reference()


@pytest.fixture(scope="module")
def mem() -> WipeRun:
    return simulate_wipe(None, SURFACE, PATTERN, 2.2, progress=False, chunk=0.3, spectrum=256)


def test_rust_reductions_equal_the_python_accumulators(mem: WipeRun) -> None:
    x, t = np.asarray(mem.x), np.asarray(mem.t)
    strokes = StrokeAccumulator(PATTERN, x.shape[1])
    welch = WelchAccumulator(256, x.shape[1], 1000.0)
    done = []
    for a in range(0, t.size, 377):  # another chunking than the run's
        done += strokes.update(t[a:a + 377], x[a:a + 377].copy())
        welch.update(x[a:a + 377])
    st = mem.strokes
    assert st is not None and mem.spectrum is not None
    assert [d.index for d in done] == list(st.index)
    for row, d in enumerate(done):  # bit for bit
        assert np.array_equal(d.mean, st.mean[row])
        assert np.array_equal(d.rms, st.rms[row])
        assert np.array_equal(d.p2p, st.p2p[row])
        assert d.samples == st.samples[row]
    assert welch.segments == mem.spectrum.segments
    psd = welch.psd
    # A different FFT (rustfft vs pocketfft): round-off of the transform, relative to each
    # node's largest bin.
    err = np.abs(mem.spectrum.psd - psd) / psd.max(axis=1, keepdims=True)
    assert err.max() < 1e-12, err.max()


def test_storage_options_never_change_the_numbers(tmp_path: Path, mem: WipeRun) -> None:
    opts = {"progress": False, "chunk": 0.3, "spectrum": 256}
    raw = simulate_wipe(None, SURFACE, PATTERN, 2.2, store=tmp_path / "raw.wipe",
                        compression=False, **opts)
    lz4 = simulate_wipe(None, SURFACE, PATTERN, 2.2, store=tmp_path / "lz4.wipe", **opts)
    zstd = simulate_wipe(None, SURFACE, PATTERN, 2.2, store=tmp_path / "zstd.wipe",
                         compression="blosc-zstd", **opts)
    f32 = simulate_wipe(None, SURFACE, PATTERN, 2.2, store=tmp_path / "f32.wipe",
                        store_dtype="float32", **opts)
    for r in (raw, lz4, zstd):
        assert np.array_equal(np.asarray(r.x), np.asarray(mem.x))
    assert np.asarray(f32.x).dtype == np.float32
    assert np.array_equal(np.asarray(f32.x), np.asarray(mem.x).astype(np.float32))
    assert f32.strokes is not None and mem.strokes is not None
    assert np.array_equal(np.asarray(f32.strokes.rms), np.asarray(mem.strokes.rms))
    sizes = {n: (tmp_path / f"{n}.wipe").stat().st_size for n in ("raw", "lz4", "zstd", "f32")}
    assert sizes["lz4"] < sizes["raw"] and sizes["zstd"] < sizes["raw"]
    assert sizes["f32"] < 0.8 * sizes["lz4"]
    with pytest.raises(InputError, match="compression = 'gzip' is invalid"):
        simulate_wipe(None, SURFACE, PATTERN, 0.2, compression="gzip", progress=False)
    with pytest.raises(InputError, match="store_dtype = 'float16' is invalid"):
        simulate_wipe(None, SURFACE, PATTERN, 0.2, store_dtype="float16", progress=False)


def test_to_xarray_is_lazy_from_a_store_and_round_trips_through_netcdf(tmp_path: Path,
                                                                       mem: WipeRun) -> None:
    import dask.array as da
    import xarray as xr

    path = tmp_path / "run.wipe"
    run = simulate_wipe(None, SURFACE, PATTERN, 2.2, store=path, progress=False, chunk=0.3,
                        spectrum=256, velocity=True)
    ds = run.to_xarray()
    assert isinstance(ds["x"].data, da.Array) and isinstance(ds["v"].data, da.Array)
    assert ds["x"].dims == ("time", "node") and ds["x"].attrs["units"] == "m"
    assert ds["x"].data.chunks[0] == (301, *(300,) * 6, 100)  # one Dask chunk per stored one
    assert np.array_equal(ds["time"].values, np.asarray(run.t))  # computed, not read
    assert ds["s"].attrs["units"] == "m" and ds["time"].attrs["units"] == "s"
    assert np.array_equal(ds["x"].isel(time=slice(500, 900), node=7).values,
                          np.asarray(mem.x)[500:900, 7])
    assert ds.attrs["config"].startswith("{") and ds.attrs["store"] == str(path)
    assert ds["psd"].dims == ("node", "frequency") and ds["stroke_rms"].dims == ("stroke", "node")
    out = tmp_path / "run.nc"
    ds.to_netcdf(out, engine="scipy")
    back = xr.open_dataset(out, engine="scipy")
    try:
        assert np.array_equal(back["x"].values, np.asarray(mem.x))
        assert np.array_equal(back["stroke_p2p"].values, np.asarray(run.strokes.p2p))
    finally:
        back.close()
    m = mem.to_xarray()
    assert isinstance(m["x"].data, np.ndarray) and m["x"].shape == (2201, 308)


def test_arc_contact_to_xarray_and_summaries(mem: WipeRun) -> None:
    arc = contact_through_arc(Blade.reference(), SURFACE, PATTERN, 15.0, n_angles=7)
    ds = arc.to_xarray()
    assert ds["force"].dims == ("theta", "node") and ds["force"].attrs["units"] == "N"
    assert np.array_equal(ds["pressure"].values, arc.pressure)
    assert ds.attrs["load"] == 15.0 and '"n_nodes": 308' in ds.attrs["blade"]
    text = repr(arc)
    assert text.startswith("ArcContact(7 angles") and len(text) < 300
    text = repr(mem)
    assert "2201 samples" in text and "in memory" in text and len(text) < 400
    assert mem.strokes is not None and mem.spectrum is not None
    assert repr(mem.strokes).startswith("StrokeStats(4 strokes")
    assert "Hz" in repr(mem.spectrum)


def test_the_run_summary_names_the_peak_above_the_wipe_and_its_band() -> None:
    mem = simulate_wipe(None, SURFACE, PATTERN, 2.6, progress=False)  # 1024-sample segments
    sp = mem.spectrum
    assert sp is not None
    # The wipe's own motion fills the lowest bins; the summary searches above it, and says so.
    f_min = max(5 * PATTERN.frequency, 2 * sp.frequency[1])
    peak = sp.peak_in(f_min)
    assert peak >= f_min and peak != sp.peak_frequency
    assert (f"spectrum peak {peak:.4g} Hz in {f_min:.3g} to {sp.frequency[-1]:.4g} Hz (above 5 "
            f"x the wipe frequency; {sp.segments} segments)") in repr(mem)
    assert math.isnan(sp.peak_in(1e6))


def test_the_core_stepper_keeps_its_state_across_chunks() -> None:
    from wiperrs import _core
    from wiperrs.wipe import run as wr

    kw = {"chunk": 1.0, "spindle": (0.0, 0.0), "offset": 0.0, "n_angles": 61, "record": [0, 5],
          "spectrum": False, "progress": False, "compression": True, "store_dtype": "float64",
          "keep_samples": True, "velocity": False, "stroke_stats": False, "store": None,
          "resume": False, "overwrite": False, **dict.fromkeys(wr._PIECES)}
    plan = wr._prepare(None, SURFACE, PATTERN, 0.5, kw)
    start = wr._fresh(plan)
    one, two = wr._stepper(plan, start), wr._stepper(plan, start)
    whole = one.advance(300)
    a, b = two.advance(120), two.advance(180)
    assert isinstance(whole, _core.WipeChunk) and whole.rows == 301 and a.rows == 121
    assert whole.x.shape == (301, 2) and whole.t[0] == 0.0 and b.step == whole.step == 3000
    assert np.array_equal(np.concatenate([a.x, b.x]), whole.x)
    assert np.array_equal(b.x_end, whole.x_end) and two.step == one.step == 3000
    assert one.steps_per_sample == 10 and one.columns == 2 and isinstance(one.isa, str)


def test_every_public_name_of_the_wipe_subsystem_has_a_docstring() -> None:
    import inspect

    from wiperrs.wipe import arc, journal, pattern, pipeline, results, run, store

    missing = []
    for mod in (arc, journal, pattern, pipeline, results, run, store):
        for name, obj in vars(mod).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            if not inspect.getdoc(obj):
                missing.append(f"{mod.__name__}.{name}")
            for attr, member in vars(obj).items() if inspect.isclass(obj) else ():
                fn = member.fget if isinstance(member, property) else member
                if attr.startswith("_") or not (inspect.isfunction(fn) or
                                                isinstance(member, property)):
                    continue
                if not inspect.getdoc(fn):
                    missing.append(f"{mod.__name__}.{name}.{attr}")
    assert missing == []
