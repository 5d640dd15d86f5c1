"""Dynamics section: the reference step-speed run (308 nodes, nominal contact case, reference
lip and Stribeck friction, omega = 1 rad/s step, 1 s at dt = 1e-4 s) with wiperrs' RK4 and
dopri5, a Numba-compiled RK4 of the same equations, and SciPy's RK45 at equal accuracy.

Accuracy is the largest displacement error over every node and 1 kHz sample against SciPy's
DOP853 at rtol 1e-10, atol 1e-12, relative to the largest displacement. SciPy's RK45
tolerance is the loosest of a ladder whose error does not exceed wiperrs RK4's. Times are
per node and per 1e-4 s of simulated time ("node-step"), best of several runs, one thread.
"""

from __future__ import annotations

import time
import tracemalloc
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

import wiperrs
from _table import Row, best_of
from peers import chain_numba, chain_numpy
from wiperrs import Blade, Lip, Screen, Stribeck

SECTION = "dynamics"
DT = 1e-4
FS = 1000.0
G = (0.25, 100.0, 10.0, 0.1, 100.0, 0.01)


def _rss_mb(field: str) -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return float(line.split()[1]) / 1024.0
    raise OSError(field)


def peak_memory_mb(fn: Callable[[], Any]) -> tuple[float, str]:
    """Peak resident memory added while `fn` runs (Linux: reset VmHWM via clear_refs), else
    the peak of Python-tracked allocations (tracemalloc)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        base = _rss_mb("VmRSS")
        fn()
        return max(_rss_mb("VmHWM") - base, 0.0), "RSS"
    except OSError:
        tracemalloc.start()
        fn()
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        return peak, "tracemalloc"


def run(quick: bool = False) -> list[Row]:
    repeats = 3 if quick else 7
    t_end = 0.2 if quick else 1.0
    blade = Blade.reference()
    force = wiperrs.solve_contact(blade, Screen.arc(wiperrs.cases.NOMINAL_CURVATURE),
                                  15.0).force
    radius = blade.heel_radius + blade.s
    n = blade.n_nodes
    lip, law = Lip.reference(), Stribeck.reference()
    node = lip.node_values(blade.ds)
    steps = round(t_end / DT)
    node_steps = n * steps
    case = f"{n} nodes, {t_end:g} s at dt = 1e-4 s"
    t_eval = np.arange(round(t_end * FS) + 1) / FS

    rhs = chain_numpy.make_rhs(force, radius, 1.0, node, G)
    y0 = np.zeros(2 * n)
    t0 = time.perf_counter()
    ref = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=t_eval)
    t_ref = time.perf_counter() - t0
    x_ref = ref.y[:n].T
    scale = float(np.max(np.abs(x_ref)))

    def err(x: np.ndarray) -> float:
        return float(np.max(np.abs(x - x_ref)) / scale)

    def simulate(**kw: Any) -> wiperrs.Simulation:
        return wiperrs.simulate(force, radius, 1.0, t_end, lip=lip, friction=law, dt=DT,
                                sample_rate=FS, **kw)

    def per(seconds: float) -> float:
        return seconds * 1e9 / node_steps

    rows: list[Row] = []
    sim = simulate()
    e_w = err(sim.x)
    t_w = best_of(simulate, repeats=repeats)
    m_w, how = peak_memory_mb(simulate)
    rows.append(Row(SECTION, case, f"wiperrs RK4 ({sim.isa})", per(t_w), "ns/node-step",
                    "1.00 (baseline)",
                    f"err {e_w:.1e}; {t_w * 1e3:.1f} ms per run; peak +{m_w:.1f} MB {how}; "
                    "target <= 10 ns"))

    t_e = best_of(lambda: simulate(energy=True), repeats=repeats)
    res = simulate(energy=True).energy
    assert res is not None
    closure = float(np.max(np.abs(res.residual)) / np.max(np.abs(res.friction_work)))
    rows.append(Row(SECTION, case, "wiperrs RK4 + energy balance", per(t_e), "ns/node-step",
                    f"{t_e / t_w:.2f}x the plain run", f"balance closes to {closure:.1e}"))

    d5 = simulate(method="dopri5")
    t_d5 = best_of(lambda: simulate(method="dopri5"), repeats=repeats)
    rows.append(Row(SECTION, case, "wiperrs dopri5 (ode45 control, rtol 1e-6)", per(t_d5),
                    "ns/node-step", f"{t_d5 / t_w:.2f}x wiperrs RK4",
                    f"err {err(d5.x):.1e}; {d5.steps} steps, {d5.rejected_steps} rejected"))

    stride = round(1.0 / (DT * FS))
    try:
        rk4 = chain_numba.build()
        chain_numba.run(rk4, force, radius, 1.0, node, G, DT, 10, stride)  # compile

        def numba_run() -> np.ndarray:
            return chain_numba.run(rk4, force, radius, 1.0, node, G, DT, steps, stride)

        x_nb = numba_run()
        t_nb = best_of(numba_run, repeats=max(2, repeats // 2))
        m_nb, _ = peak_memory_mb(numba_run)
        rows.append(Row(SECTION, case, "Numba RK4 (same equations, same dt)", per(t_nb),
                        "ns/node-step", f"{t_nb / t_w:.1f}x slower than wiperrs",
                        f"err {err(x_nb):.1e}; |x - wiperrs| <= "
                        f"{np.max(np.abs(x_nb - sim.x)) / scale:.0e}; peak +{m_nb:.1f} MB; "
                        "target >= 8x"))
    except ImportError:
        rows.append(Row(SECTION, case, "Numba RK4", float("nan"), "ns/node-step", "",
                        "numba not installed (pip install -e '.[bench]')"))

    # SciPy RK45: the loosest tolerance of the ladder that is at least as accurate as wiperrs.
    chosen = None
    for rtol in (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8):
        sol = solve_ivp(rhs, (0.0, t_end), y0, method="RK45", rtol=rtol, atol=rtol * 1e-6,
                        t_eval=t_eval)
        if err(sol.y[:n].T) <= e_w:
            chosen = (rtol, sol)
            break
    if chosen is None:
        rows.append(Row(SECTION, case, "SciPy RK45", float("nan"), "ns/node-step", "",
                        f"no tolerance down to 1e-8 reached err {e_w:.1e}"))
    else:
        rtol, sol = chosen

        def scipy_run() -> Any:
            return solve_ivp(rhs, (0.0, t_end), y0, method="RK45", rtol=rtol,
                             atol=rtol * 1e-6, t_eval=t_eval)

        t_sp = best_of(scipy_run, repeats=2)
        m_sp, _ = peak_memory_mb(scipy_run)
        rows.append(Row(SECTION, case, f"SciPy RK45, NumPy rhs (rtol {rtol:.0e})", per(t_sp),
                        "ns/node-step", f"{t_sp / t_w:.0f}x slower than wiperrs",
                        f"err {err(sol.y[:n].T):.1e} (equal accuracy); {sol.nfev} rhs calls; "
                        f"peak +{m_sp:.1f} MB; target >= 100x"))
    rows.append(Row(SECTION, case, "SciPy DOP853 (rtol 1e-10, the reference)", per(t_ref),
                    "ns/node-step", f"{t_ref / t_w:.0f}x slower than wiperrs",
                    f"{ref.nfev} rhs calls"))
    return rows
