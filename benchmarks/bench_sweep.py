"""Sweep section: scaling from 1 to 2 threads, and a Dask LocalCluster against local."""

from __future__ import annotations

import time

import numpy as np

from _table import Row, best_of
from wiperrs import Design
from wiperrs.sweep import _expand, _simulate, sweep


def _grid(n: int) -> dict[str, list[float]]:
    # n designs: loads × curvatures (n = 4 k^2 style grids keep it a full factorial).
    k = int(np.sqrt(n))
    return {"load": list(np.linspace(10.0, 20.0, k)),
            "screen.curvature": list(np.linspace(0.2, 0.8, n // k))}


def run(quick: bool = False) -> list[Row]:
    sec = "sweep"
    base = Design.reference().with_overrides({"t_end": 0.1 if quick else 0.5})
    n = 16 if quick else 64
    grid = _grid(n)
    repeats = 1 if quick else 3
    t1 = best_of(lambda: sweep(base, grid=grid, n_threads=1, progress=False), repeats=repeats)
    t2 = best_of(lambda: sweep(base, grid=grid, n_threads=2, progress=False), repeats=repeats)
    case = f"{n} designs × {base.t_end:g} s, 308 nodes"
    # The core's batch alone (contact + dynamics in one GIL-free rayon call, no metrics).
    overrides = _expand(base, grid, None)
    c1 = best_of(lambda: _simulate(base, overrides, 1), repeats=repeats)
    c2 = best_of(lambda: _simulate(base, overrides, 2), repeats=repeats)
    rows = [
        Row(sec, case, "core batch (run_designs), 1 thread", c1, "s", "1.00 (baseline)",
            "no metrics"),
        Row(sec, case, "core batch (run_designs), 2 threads", c2, "s",
            f"{c1 / c2:.2f}x speed-up", "target >= 1.8x on 2 cores"),
        Row(sec, case, "wiperrs.sweep, 1 thread", t1, "s", "1.00 (baseline)", ""),
        Row(sec, case, "wiperrs.sweep, 2 threads", t2, "s", f"{t1 / t2:.2f}x speed-up",
            "metrics of one batch overlap the next batch's run"),
    ]
    try:
        import distributed
    except ImportError:
        rows.append(Row(sec, case, "Dask LocalCluster", float("nan"), "s", "",
                        "not installed: pip install -e '.[distributed]'"))
        return rows
    start = time.perf_counter()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        startup = time.perf_counter() - start
        ex = client.get_executor()
        # Warm the workers (imports) on other designs: Dask keeps the results of identical
        # tasks, so timing a repeat of the same sweep would time its cache.
        sweep(base, grid={"load": [11.0, 12.0]}, executor=ex, progress=False)
        t0 = time.perf_counter()
        sweep(base, grid=grid, executor=ex, progress=False)
        td = time.perf_counter() - t0
    rows += [
        Row(sec, case, "Dask LocalCluster, 2 workers", td, "s",
            f"{td / t2:.2f}x the local 2-thread time", f"cluster start-up {startup:.1f} s"),
    ]
    return rows
