"""Growth-rate maps over design parameters: :func:`map` and :func:`plot_map`."""

from __future__ import annotations

import builtins
import math
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .._common import checks
from .._common.progress import bar as progress_bar
from ..dynamics.body import OWN_BODY, Body, DesignBody, with_body
from ..errors import InputError, WiperrsError

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes

    from ..design import Design

#: The columns a map adds to its parameters, and their units.
COLUMNS = {"max_growth_rate": "1/s", "frequency_hz": "Hz", "n_unstable": "modes",
           "certified": "", "error": ""}
#: Designs per core call (and per executor task): small enough that Ctrl-C and the progress
#: bar answer within a fraction of a second, large enough to keep both cores busy.
BATCH = 64


def _failed(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def map_batch(base: Design, overrides: Sequence[Mapping[str, Any]], modes: int,
              n_threads: int | None = None) -> list[dict[str, Any]]:
    """The rows of one batch of designs (overrides of ``base``): each design's contact, then
    one parallel core call for every analysis. A design that cannot be built or solved, or
    whose analysis fails, keeps its error in its row. This is what an executor's task runs."""
    from ..contact.solve import solve_contact

    rows: list[dict[str, Any]] = [dict(o) for o in overrides]
    ready: list[tuple[int, Any, np.ndarray]] = []
    for i, o in enumerate(overrides):
        try:
            d = base.with_overrides(o)
            c = solve_contact(d.blade, d.screen, d.load, d.attachment)
            ready.append((i, d, c.force))
        except WiperrsError as exc:
            rows[i]["error"] = _failed(exc)
    by_nodes: dict[int, list[tuple[int, Any, np.ndarray]]] = {}
    for item in ready:
        by_nodes.setdefault(item[1].blade.n_nodes, []).append(item)
    for group in by_nodes.values():
        designs = [d for _, d, _ in group]
        bodies = [d.body for d in designs]
        with_body: dict[str, Any] = {}
        if any(b is not None for b in bodies):
            with_body = {"bodies": [None if b is None else b._spec() for b in bodies],
                         "supports": [None if d.body is None else d.support()
                                      for d in designs]}
        outs = _core.sliding_stability_many(
            lips=[d.lip._spec() for d in designs],
            frictions=[d.friction._spec() for d in designs],
            node_lengths=np.array([d.blade.ds for d in designs]),
            radius=np.stack([d.blade.radius for d in designs]),
            omegas=np.array([float(d.omega) for d in designs]),
            normal_force=np.stack([f for _, _, f in group]), modes=modes, n_threads=n_threads,
            **with_body)
        for (i, _, _), out in zip(group, outs, strict=True):
            if isinstance(out, tuple):
                rows[i]["error"] = f"{out[0]}: {out[1]}"
                continue
            g = np.asarray(out.growth_rate)
            rows[i].update(max_growth_rate=float(g[0]),
                           frequency_hz=float(np.asarray(out.frequency)[0]),
                           n_unstable=int(np.count_nonzero(g > 0.0)),
                           certified=bool(out.certified))
    for row in rows:
        for name in COLUMNS:
            row.setdefault(name, None if name == "error" else math.nan)
    return rows


def _batches(overrides: Sequence[Mapping[str, Any]]) -> list[tuple[int, int]]:
    return [(a, min(a + BATCH, len(overrides))) for a in range(0, len(overrides), BATCH)]


def _on_executor(base: Design, overrides: Sequence[Mapping[str, Any]], modes: int,
                 executor: Executor, bar: Any) -> list[dict[str, Any]]:
    spans = _batches(overrides)
    futures = [executor.submit(map_batch, base, overrides[a:b], modes, 1) for a, b in spans]
    rows: list[dict[str, Any]] = []
    try:
        for (a, b), fut in zip(spans, futures, strict=True):
            try:
                rows += fut.result()
            except Exception as exc:  # a lost or failed task costs its own rows only
                rows += [dict(o) | {n: (_failed(exc) if n == "error" else math.nan)
                                    for n in COLUMNS} for o in overrides[a:b]]
            bar.update(b - a)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return rows


def map(base: Design, grid: Mapping[str, Sequence[Any]], *, modes: int = 6,
        n_threads: int | None = None, executor: Executor | None = None,
        progress: bool = True, body: Body | DesignBody | None = OWN_BODY) -> pd.DataFrame:
    """The growth rate of steady sliding over a grid of design parameters.

    Every combination of ``grid`` (dotted names of :meth:`wiperrs.Design.replace`, as in
    :func:`wiperrs.sweep`) is solved for its contact and analysed for its ``modes``
    rightmost eigenvalues, in parallel in the core (or on ``executor``, in tasks of
    :data:`BATCH` designs).

    body
        The blade's body in place of the design's own (``None``: the paper's chain on a
        fixed base); left out, the design's (:func:`wiperrs.dynamics.body.with_body`).

    Returns
    -------
    pandas.DataFrame
        One row per design in grid order: the parameters, ``max_growth_rate`` (1/s; > 0 is
        unstable), ``frequency_hz`` (of the fastest-growing mode), ``n_unstable`` (growing
        modes among the ``modes`` reported), ``certified`` and ``error`` (``None`` when the
        design ran). ``df.attrs["units"]`` names the units.

    Examples
    --------
    >>> import wiperrs
    >>> base = wiperrs.Design.paper_chain()
    >>> df = wiperrs.chatter.map(base, {"omega": [0.8, 2.4], "load": [10.0]}, progress=False)
    >>> (df["max_growth_rate"] > 0).tolist()
    [True, False]
    """
    base = with_body(base, body)
    import pandas as pd

    from ..design import Design
    from ..sweep import _expand

    if not isinstance(base, Design):
        raise InputError(f"base must be a wiperrs.Design, got {type(base).__name__}")
    if not isinstance(grid, Mapping):
        raise InputError(f"grid must be a mapping of parameter name to values, got "
                         f"{type(grid).__name__}")
    k = checks.integer_at_least("modes", modes, 1, 4 * base.blade.n_nodes)
    threads = checks.n_threads(n_threads)
    if executor is not None and not isinstance(executor, Executor):
        raise InputError(f"executor must be a concurrent.futures.Executor, got "
                         f"{type(executor).__name__}")
    overrides = _expand(base, grid, None)
    bar = _progress(progress, len(overrides))
    try:
        if executor is not None:
            rows = _on_executor(base, overrides, k, executor, bar)
        else:
            rows = []
            for a, b in _batches(overrides):
                rows += map_batch(base, overrides[a:b], k, threads)
                bar.update(b - a)
    finally:
        bar.close()
    df = pd.DataFrame(rows, columns=[*grid, *COLUMNS])
    # pandas would infer a string column with NaN for the successful rows: keep None there.
    df["error"] = df["error"].astype(object).where(df["error"].notna(), None)
    df.attrs["units"] = COLUMNS
    return df


def _progress(progress: bool, total: int) -> Any:
    if not isinstance(progress, bool):
        raise InputError(f"progress must be True or False, got {progress!r}")
    return progress_bar(progress, total=total, desc="stability map", unit="design")


def plot_map(df: pd.DataFrame, x: str, y: str, ax: Axes | None = None) -> Axes:
    """The growth-rate map of :func:`map` over two of its parameters, with the neutral curve
    (``sigma = 0``, the Hopf onset of stick–slip) as a contour."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    for name in (x, y, "max_growth_rate"):
        if name not in df.columns:
            raise InputError(f"{name!r} is not a column of the map: allowed "
                             f"{', '.join(map_columns(df))}")
    table = df.pivot_table(index=y, columns=x, values="max_growth_rate", aggfunc="first")
    xs, ys, z = table.columns.to_numpy(float), table.index.to_numpy(float), table.to_numpy()
    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 4.5), layout="constrained")
    finite = z[np.isfinite(z)]
    lim = float(np.abs(finite).max()) if finite.size else 1.0
    norm = TwoSlopeNorm(vcenter=0.0, vmin=-lim, vmax=lim)
    mesh = ax.pcolormesh(xs, ys, z, shading="nearest", cmap="RdBu_r", norm=norm)
    ax.figure.colorbar(mesh, ax=ax, label="largest growth rate (1/s)")
    if finite.size and finite.min() < 0.0 < finite.max() and min(z.shape) > 1:
        ax.contour(xs, ys, z, levels=[0.0], colors="k", linewidths=1.5)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title("Growth rate of steady sliding; black: the neutral curve (onset)")
    return ax


def map_columns(df: pd.DataFrame) -> builtins.list[str]:
    """The columns of a map, for messages."""
    return [str(c) for c in df.columns]
