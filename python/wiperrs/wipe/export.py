"""One-line exports of a wipe run to the formats other tools read: netCDF-4 and Zarr, via
xarray (:meth:`wiperrs.WipeRun.to_netcdf`, :meth:`wiperrs.WipeRun.to_zarr`).

Both are chunked along time and compressed, and stream: a run read from its store is a lazy
(Dask) dataset, written chunk by chunk, so an hour of wiping is never in memory whole. The
attributes round-trip: units and descriptions on every variable, the run's definition as JSON
(``config``), the blade, lip, friction and run values as TOML tables (``design_toml``,
readable by any TOML parser) and the run's validity warnings (``warnings``, a JSON list).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._common import toml as _toml

if TYPE_CHECKING:
    from .results import WipeRun

#: Samples per chunk along time in an export (about 2.5 MB of float64 at 308 nodes).
TIME_CHUNK = 1000
#: gzip level of the netCDF export (netCDF-4's own deflate: every netCDF reader has it).
NETCDF_LEVEL = 4


def design_toml(config: dict[str, Any]) -> str:
    """The run's blade, lip, friction and run values as TOML tables (as the run holds them:
    ``[friction]`` has the law's parameter vector, not a design file's named coefficients)."""
    def clean(table: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in table.items() if v is not None and not isinstance(v, dict)}

    doc = {name: clean(config[name]) for name in ("blade", "lip", "friction")
           if isinstance(config.get(name), dict)}
    if "kind" in doc.get("friction", {}):  # the run names the law "kind", a design file "law"
        doc["friction"] = {"law": doc["friction"].pop("kind"), **doc["friction"]}
    doc["run"] = {k: config[k] for k in ("load", "attachment", "dt", "sample_rate")
                  if k in config}
    return _toml.dumps(doc, header="wiperrs wipe run: the design it ran")


def dataset(run: WipeRun) -> Any:
    """The run's dataset with the export's attributes, chunked along time for writing."""
    ds = run.to_xarray()
    # The warnings attribute of issue 21's WipeRun, where this version has it.
    warnings = tuple(getattr(run, "warnings", ()) or ())
    ds.attrs.update({"design_toml": design_toml(run.config),
                     "warnings": json.dumps(list(warnings))})
    if any(hasattr(v.data, "dask") for v in ds.variables.values()):
        # Uniform chunks (zarr needs them; the store's follow its chunks): TIME_CHUNK samples
        # along time, one chunk along the rest (strokes, frequencies). Still lazy.
        ds = ds.chunk({dim: TIME_CHUNK if dim == "time" else -1 for dim in ds.dims})
    return ds


def _chunks(var: Any) -> tuple[int, ...]:
    return tuple(min(n, TIME_CHUNK) if dim == "time" else n
                 for dim, n in zip(var.dims, var.shape, strict=True))


def to_netcdf(run: WipeRun, path: str | os.PathLike[str]) -> Path:
    """See :meth:`wiperrs.WipeRun.to_netcdf`."""
    out = Path(path)
    ds = dataset(run)
    encoding = {name: {"zlib": True, "complevel": NETCDF_LEVEL, "shuffle": True,
                       "chunksizes": _chunks(var)}
                for name, var in ds.data_vars.items() if var.ndim and all(var.shape)}
    ds.to_netcdf(out, engine="h5netcdf", encoding=encoding)
    return out


def to_zarr(run: WipeRun, path: str | os.PathLike[str]) -> Path:
    """See :meth:`wiperrs.WipeRun.to_zarr`."""
    try:
        import zarr  # noqa: F401
    except ImportError as exc:  # an optional extra: say which
        raise ImportError("WipeRun.to_zarr needs zarr: pip install 'wiperrs[zarr]'") from exc
    out = Path(path)
    ds = dataset(run)
    if not any(hasattr(v.data, "dask") for v in ds.variables.values()):  # in memory
        ds = ds.chunk({dim: TIME_CHUNK if dim == "time" else -1 for dim in ds.dims})
    # zarr compresses every chunk by default (Zstd); no consolidated metadata (not in the
    # Zarr 3 format): open with xarray.open_zarr(path, consolidated=False)
    ds.to_zarr(out, mode="w", consolidated=False)
    return out
