"""Sweep section: sweeps of 8, 64 and 512 designs (loads × screen curvatures of the reference
design, 308 nodes) with ``wiperrs.sweep`` (contact, dynamics and the metrics) at 1 and 2
threads. The 64-design sweep is also timed as the core's batch alone (the designs built in
Python, then contact and dynamics in one GIL-free rayon call, no metrics) and on a 2-worker
Dask LocalCluster. The bigger sweeps
simulate less time per design (t_end is in the case name) so the full mode stays short; every
timing is of a warm process (one small sweep runs first).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from _table import Row, best_of
from wiperrs import Design
from wiperrs.sweep import _expand, _simulate, sweep

SECTION = "sweep"
#: (designs, t_end in s) per mode.
CASES = {False: ((8, 0.5), (64, 0.2), (512, 0.05)), True: ((8, 0.1), (64, 0.02), (512, 0.005))}
#: The sweep size that also gets the core-batch and Dask rows.
MIDDLE = 64

Grid = dict[str, list[float]]


def _grid(n: int) -> Grid:
    """A full factorial of exactly `n` designs: loads × curvatures, the two counts the
    divisor pair of `n` nearest its square root."""
    loads = max(d for d in range(1, math.isqrt(n) + 1) if n % d == 0)
    return {"load": list(np.linspace(10.0, 20.0, loads)),
            "screen.curvature": list(np.linspace(0.2, 0.8, n // loads))}


def _pair(fn: Callable[[int], object], repeats: int) -> tuple[float, float]:
    """Best times of `fn(threads)` at 1 and 2 threads."""
    return (best_of(lambda: fn(1), repeats=repeats), best_of(lambda: fn(2), repeats=repeats))


def _sweep_rows(base: Design, grid: Grid, case: str, repeats: int) -> tuple[float, list[Row]]:
    """wiperrs.sweep at 1 and 2 threads; also the 2-thread time."""
    n = len(_expand(base, grid, None))
    t1, t2 = _pair(lambda threads: sweep(base, grid=grid, n_threads=threads, progress=False),
                   repeats)
    return t2, [
        Row(SECTION, case, "wiperrs.sweep, 1 thread", t1, "s", "1.00 (baseline)",
            f"{t1 * 1e3 / n:.2f} ms per design with the metrics"),
        Row(SECTION, case, "wiperrs.sweep, 2 threads", t2, "s", f"{t1 / t2:.2f}x speed-up",
            "metrics of one batch overlap the next batch's run; target >= 1.8x on 2 cores"),
    ]


def _core_rows(base: Design, grid: Grid, case: str, repeats: int) -> list[Row]:
    """The core's batch alone (run_designs: contact and dynamics, no metrics)."""
    overrides = _expand(base, grid, None)
    c1, c2 = _pair(lambda threads: _simulate(base, overrides, threads), repeats)
    return [
        Row(SECTION, case, "core batch (run_designs), 1 thread", c1, "s", "1.00 (baseline)",
            f"no metrics; {c1 * 1e3 / len(overrides):.2f} ms per design, with the designs' "
            "serial build in Python (Design.with_overrides)"),
        Row(SECTION, case, "core batch (run_designs), 2 threads", c2, "s",
            f"{c1 / c2:.2f}x speed-up", "target >= 1.8x on 2 cores"),
    ]


def _dask_row(case: str, t_end: float, local: float) -> Row:
    """The same sweep through a 2-worker Dask LocalCluster's executor."""
    try:
        import distributed
    except ImportError:
        return Row(SECTION, case, "Dask LocalCluster", float("nan"), "s", "",
                   "not installed: pip install -e '.[distributed]'")
    base = Design.paper_chain().with_overrides({"t_end": t_end})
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
        sweep(base, grid=_grid(MIDDLE), executor=ex, progress=False)
        td = time.perf_counter() - t0
    return Row(SECTION, case, "Dask LocalCluster, 2 workers", td, "s",
               f"{td / local:.2f}x the local 2-thread time", f"cluster start-up {startup:.1f} s")


def run(quick: bool = False) -> list[Row]:
    repeats = 1 if quick else 3
    warm = Design.paper_chain().with_overrides({"t_end": 0.01})
    sweep(warm, grid={"load": [11.0, 12.0]}, n_threads=2, progress=False)
    rows: list[Row] = []
    for n, t_end in CASES[quick]:
        base = Design.paper_chain().with_overrides({"t_end": t_end})
        grid = _grid(n)
        case = f"{n} designs × t_end {t_end:g} s, 308 nodes"
        t2, sweep_rows = _sweep_rows(base, grid, case, repeats)
        rows += sweep_rows
        if n == MIDDLE:
            rows += _core_rows(base, grid, case, repeats)
            rows.append(_dask_row(case, t_end, t2))
    return rows
