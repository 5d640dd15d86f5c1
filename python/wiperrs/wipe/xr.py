"""xarray views of wipe results (:meth:`WipeRun.to_xarray`, :meth:`ArcContact.to_xarray`):
named dimensions and coordinates, units in the attributes, the definition as JSON; arrays of
a store become Dask arrays that read it lazily.

Every attribute and dtype is one netCDF3 takes (no booleans, no int64), so ``to_netcdf``
works with SciPy's writer too.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from typing import TYPE_CHECKING, Any

import numpy as np

from .store import StoredArray

if TYPE_CHECKING:
    from .arc import ArcContact
    from .results import WipeRun


def lazy(arr: Any) -> Any:
    """A Dask array over a stored array (one Dask chunk per stored chunk); others as they
    are."""
    if not isinstance(arr, StoredArray):
        return np.asarray(arr)
    import dask.array as da
    from dask.base import tokenize

    if arr.shape[0] == 0:
        return np.zeros(arr.shape, dtype=arr.dtype)
    return da.from_array(arr, chunks=arr.chunks, asarray=False, lock=False, fancy=False,
                         meta=np.empty((0,) * arr.ndim, dtype=arr.dtype),
                         name=f"wiperrs-{arr.name}-{tokenize(arr)}")


def _int32(a: Any) -> Any:
    return np.asarray(a).astype(np.int32) if not isinstance(a, StoredArray) else (
        lazy(a).astype(np.int32))


def run_dataset(run: WipeRun) -> Any:
    """See :meth:`wiperrs.WipeRun.to_xarray`."""
    import xarray as xr

    coords: dict[str, Any] = {
        "time": ("time", run.time, {"units": "s", "long_name": "time from the start"}),
        "node": ("node", run.record.astype(np.int32), {"long_name": "node index from the heel"}),
        "s": ("node", run.s, {"units": "m", "long_name": "position along the blade from the "
                                                         "heel"}),
    }
    data: dict[str, Any] = {
        "theta": ("time", lazy(run.theta), {"units": "rad", "long_name": "wipe angle"}),
        "omega": ("time", lazy(run.omega), {"units": "rad/s", "long_name": "wipe speed"}),
    }
    if run.x is not None:
        data["x"] = (("time", "node"), lazy(run.x), {"units": "m", "long_name": "lip "
                                                     "displacement along the wipe"})
    if run.v is not None:
        data["v"] = (("time", "node"), lazy(run.v), {"units": "m/s", "long_name": "lip velocity"})
    for name, unit, what in (("body_x", "m", "displacement along the wipe"),
                             ("body_v", "m/s", "velocity")):
        arr = getattr(run, name)
        if arr is not None:  # a run with a body
            data[name] = (("time", "node"), lazy(arr), {"units": unit,
                                                        "long_name": f"body {what}"})
    st = run.strokes
    if st is not None:
        coords["stroke"] = ("stroke", np.asarray(st.index, dtype=np.int32),
                            {"long_name": "stroke number (0 from t = 0)"})
        data["stroke_t_start"] = ("stroke", np.asarray(st.t_start), {"units": "s"})
        data["stroke_t_end"] = ("stroke", np.asarray(st.t_end), {"units": "s"})
        data["stroke_direction"] = ("stroke", np.asarray(st.direction, dtype=np.int32),
                                    {"long_name": "+1 outward, -1 return"})
        data["stroke_samples"] = ("stroke", _int32(st.samples), {"units": "1"})
        for name, long in (("mean", "mean displacement"), ("rms", "RMS about the mean"),
                           ("p2p", "peak-to-peak displacement")):
            data[f"stroke_{name}"] = (("stroke", "node"), lazy(getattr(st, name)),
                                      {"units": "m", "long_name": f"per-stroke {long}"})
    sp = run.spectrum
    if sp is not None:
        coords["frequency"] = ("frequency", sp.frequency, {"units": "Hz"})
        data["psd"] = (("node", "frequency"), sp.psd,
                       {"units": "m2/Hz", "long_name": f"Welch PSD of x ({sp.segments} "
                                                       f"segments of {sp.nperseg})"})
    coords["contact_theta"] = ("contact_theta", run.contact_theta, {"units": "rad"})
    data["contact_force"] = (("contact_theta", "blade_node"), run.contact_force,
                             {"units": "N", "long_name": "contact force per node over the arc"})
    attrs = {
        "title": "wiperrs whole-wipe run", "config": json.dumps(run.config, sort_keys=True),
        "dt": run.dt, "dt_units": "s", "sample_rate": run.sample_rate,
        "sample_rate_units": "1/s", "duration": run.duration, "t_done": run.t_done,
        "complete": int(run.complete), "store": "" if run.store is None else str(run.store),
        "warnings": json.dumps(list(run.warnings)),  # the validity warnings, JSON (netCDF3)
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def arc_dataset(arc: ArcContact) -> Any:
    """See :meth:`wiperrs.ArcContact.to_xarray`."""
    import xarray as xr

    dims = ("theta", "node")
    coords = {
        "theta": ("theta", arc.theta, {"units": "rad", "long_name": "wipe angle"}),
        "node": ("node", np.arange(arc.s.size, dtype=np.int32), {"long_name": "node index "
                                                                 "from the heel"}),
        "s": ("node", arc.s, {"units": "m", "long_name": "position along the blade from the "
                                                         "heel"}),
    }
    data = {
        "force": (dims, arc.force, {"units": "N", "long_name": "contact force per node"}),
        "pressure": (dims, arc.pressure, {"units": "N/m", "long_name": "line pressure"}),
        "in_contact": (dims, arc.in_contact.astype(np.int8), {"long_name": "node carries "
                                                              "load (1) or not (0)"}),
        "heights": (dims, arc.heights, {"units": "m", "long_name": "screen height under "
                                                                   "the node"}),
        "iterations": ("theta", arc.iterations.astype(np.int32), {"units": "1"}),
    }
    blade = {k: v for k, v in asdict(arc.blade).items() if k != "precurvature"}
    blade["precurvature"] = np.asarray(arc.blade.precurvature_array()).tolist()
    attrs = {
        "title": "wiperrs contact through the arc", "load": arc.load, "load_units": "N",
        "attachment": arc.attachment, "spindle": list(arc.spindle), "spindle_units": "m",
        "offset": arc.offset, "offset_units": "m", "blade": json.dumps(blade, sort_keys=True),
        "surface": json.dumps(arc.surface.coefficients.tolist()),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)
