"""How result objects present themselves: short summarising reprs and xarray conversion.

Reprs follow xarray and pandas: a header line naming the object and its size, then one line
per quantity with its unit and a few key figures, never the arrays themselves. ``to_xarray``
methods share one set of conventions (used across wiperrs): dimensions ``time`` and ``node``,
coordinates ``time`` (s), ``node`` (index from the heel) and ``s`` (m along the blade from the
heel), ``attrs["units"]`` on every variable and coordinate, ``attrs["wiperrs_version"]`` and
the inputs as flat, netCDF-storable attributes (dotted names as in
:meth:`wiperrs.Design.replace`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import xarray as xr


def num(x: Any) -> str:
    """A number in 4 significant digits (``15``, ``0.8105``, ``1.2e-05``)."""
    return f"{float(x):.4g}"


def span(values: Any) -> str:
    """``min to max`` of an array (``empty`` for none)."""
    a = np.asarray(values)
    if a.size == 0:
        return "empty"
    return f"{num(np.min(a))} to {num(np.max(a))}"


def node_list(nodes: Any, n_nodes: int) -> str:
    """The recorded nodes in a few words (``all 308``, ``3 of 308: 0, 153, 307``)."""
    idx = np.asarray(nodes)
    if idx.size == n_nodes and np.array_equal(idx, np.arange(n_nodes)):
        return f"all {n_nodes}"
    shown = ", ".join(str(int(i)) for i in idx[:6]) + (", ..." if idx.size > 6 else "")
    return f"{idx.size} of {n_nodes}: {shown}"


def block(header: str, rows: Iterable[tuple[str, str]]) -> str:
    """A header line, then ``label  value`` rows with the values aligned."""
    items = list(rows)
    width = max((len(label) for label, _ in items), default=0)
    return "\n".join([header] + [f"  {label.ljust(width)}  {value}" for label, value in items])


def indent(text: str, by: str = "  ") -> str:
    """Every line of ``text`` indented."""
    return "\n".join(by + line for line in text.splitlines())


def screen_text(screen: Any) -> str:
    """A screen in a few words (``curvature 0.5 1/m``, ``heights -1e-3 to 2e-3 m``)."""
    values = screen.curvature if screen.curvature is not None else screen.heights
    unit = "1/m" if screen.kind == "curvature" else "m"
    if np.ndim(values) == 0:
        return f"{screen.kind} {num(values)} {unit}"
    return f"{screen.kind} {span(values)} {unit} (per node)"


def lip_text(lip: Any) -> str:
    """A lip's per-length properties with their units."""
    return (f"mass {num(lip.mass)} kg/m, stiffness {num(lip.stiffness)} N/m², damping "
            f"{num(lip.damping)} N s/m², coupling {num(lip.coupling_stiffness)} N and "
            f"{num(lip.coupling_damping)} N s")


def body_text(body: Any) -> str:
    """A blade body and its arm with their units (not the dataclass's 17-digit repr)."""
    return (f"mass {num(body.mass)} kg/m, bending {num(body.bending_stiffness)} N m², damping "
            f"{num(body.damping)} N s/m²; arm {num(body.support_stiffness)} N/m, "
            f"{num(body.support_damping)} N s/m, {num(body.arm_mass)} kg; modes to "
            f"{num(body.mode_cutoff)} Hz")


# --- xarray ----------------------------------------------------------------------------------


def attr_value(value: Any) -> Any:
    """A value as a netCDF attribute holds it: numbers, strings and 1-D numeric arrays
    (booleans as 0/1, ``None`` as the string ``"none"``)."""
    if value is None:
        return "none"
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, str):
        return value
    arr = np.asarray(value)
    if arr.dtype.kind in "biuf":
        return arr.astype(np.float64).ravel()
    return str(value)


def flat_attrs(prefix: str, obj: Any) -> dict[str, Any]:
    """The init fields of a dataclass (or the items of a mapping) as ``prefix.name``
    attributes."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        items: Mapping[str, Any] = {f.name: getattr(obj, f.name)
                                    for f in dataclasses.fields(obj) if f.init}
    else:
        items = obj
    return {f"{prefix}.{k}": attr_value(v) for k, v in items.items()}


def design_attrs(design: Any) -> dict[str, Any]:
    """A :class:`wiperrs.Design` as flat attributes: ``blade.ei``, ``friction.law``,
    ``load``, ... (the names :meth:`wiperrs.Design.replace` takes)."""
    out: dict[str, Any] = {}
    for table, content in design.to_dict().items():
        if table == "run":
            out.update({k: attr_value(v) for k, v in content.items()})
        else:
            out.update(flat_attrs(table, content))
    return out


def friction_attrs(law: Any) -> dict[str, Any]:
    """A friction law as ``friction.law`` and ``friction.<coefficient>`` attributes."""
    from ..dynamics.friction import law_name

    return {"friction.law": law_name(law), **flat_attrs("friction", law)}


def new_dataset(data_vars: Mapping[str, tuple[Any, ...]], coords: Mapping[str, tuple[Any, ...]],
                attrs: Mapping[str, Any]) -> xr.Dataset:
    """An :class:`xarray.Dataset` from ``name: (dims, values, units, description)`` entries,
    with ``units`` and ``description`` attributes on each and ``wiperrs_version``."""
    import xarray as xr

    from .._core import __version__

    def variable(dims: Any, values: Any, units: str, description: str) -> xr.Variable:
        return xr.Variable(dims, np.asarray(values),
                           attrs={"units": units, "description": description})

    ds = xr.Dataset(
        data_vars={k: variable(*v) for k, v in data_vars.items()},
        coords={k: variable(*v) for k, v in coords.items()},
    )
    ds.attrs.update({"wiperrs_version": __version__, **attrs})
    return ds
