"""Dynamics section: the reference step-speed run (308 nodes, nominal contact case, reference
lip and Stribeck friction, omega = 1 rad/s step, 1 s at dt = 1e-4 s) with wiperrs' RK4 and
dopri5, a Numba-compiled RK4 of the same equations, and SciPy's RK45 at equal accuracy.

Accuracy is the largest displacement error over every node and 1 kHz sample against SciPy's
DOP853 at rtol 1e-10, atol 1e-12, relative to the largest displacement. SciPy's RK45
tolerance is the loosest of a ladder whose error does not exceed wiperrs RK4's. Times are
per node and per 1e-4 s of simulated time ("node-step"), best of several runs, one thread.
Peak memory is measured for one run in a fresh child process (resident set growth).
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

import wiperrs
from _table import Row, best_of
from peers import chain_numba, chain_numpy
from wiperrs import Blade, Lip, Screen, Stribeck

HERE = Path(__file__).resolve().parent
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


class _Case:
    """The reference run's inputs (shared by the timing runs and the memory children)."""

    def __init__(self, t_end: float) -> None:
        blade = Blade.reference()
        self.force = wiperrs.solve_contact(
            blade, Screen.arc(wiperrs.cases.NOMINAL_CURVATURE), 15.0).force
        self.radius = blade.heel_radius + blade.s
        self.n = blade.n_nodes
        self.lip, self.law = Lip.reference(), Stribeck.reference()
        self.node = self.lip.node_values(blade.ds)
        self.t_end = t_end
        self.steps = round(t_end / DT)
        self.t_eval = np.arange(round(t_end * FS) + 1) / FS
        self.rhs = chain_numpy.make_rhs(self.force, self.radius, 1.0, self.node, G)

    def wiperrs(self, **kw: Any) -> wiperrs.Simulation:
        return wiperrs.simulate(self.force, self.radius, 1.0, self.t_end, lip=self.lip,
                                friction=self.law, dt=DT, sample_rate=FS, **kw)

    def scipy(self, method: str, rtol: float, atol: float) -> Any:
        return solve_ivp(self.rhs, (0.0, self.t_end), np.zeros(2 * self.n), method=method,
                         rtol=rtol, atol=atol, t_eval=self.t_eval)

    def numba_runner(self) -> Callable[[], np.ndarray]:
        rk4 = chain_numba.build()
        stride = round(1.0 / (DT * FS))
        chain_numba.run(rk4, self.force, self.radius, 1.0, self.node, G, DT, 10, stride)

        def go() -> np.ndarray:
            return chain_numba.run(rk4, self.force, self.radius, 1.0, self.node, G, DT,
                                   self.steps, stride)

        return go


def _child(name: str, t_end: float, arg: float) -> None:
    """Run one implementation once in a fresh process and print the peak resident memory it
    added (MB): VmHWM reset through /proc/self/clear_refs, else the growth of ru_maxrss."""
    import resource

    case = _Case(t_end)
    runs: dict[str, Callable[[], Any]] = {
        "wiperrs": lambda: case.wiperrs(),
        "dopri5": lambda: case.wiperrs(method="dopri5", rtol=arg, atol=1e-12),
        "scipy": lambda: case.scipy("RK45", arg, arg * 1e-6),
    }
    fn = case.numba_runner() if name == "numba" else runs[name]
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        base = _rss_mb("VmRSS")
        fn()
        peak = _rss_mb("VmHWM") - base
    except OSError:
        base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        fn()
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0 - base
    print(f"{max(peak, 0.0):.2f}")


def peak_memory_mb(name: str, t_end: float, arg: float = 0.0) -> str:
    """Peak memory of one run of `name`, measured in a child process ("?" if that fails)."""
    code = (f"import sys; sys.path.insert(0, {str(HERE)!r}); import bench_dynamics as b; "
            f"b._child({name!r}, {t_end!r}, {arg!r})")
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True, timeout=600).stdout.split()
        return f"+{float(out[-1]):.1f} MB"
    except (subprocess.SubprocessError, OSError, ValueError, IndexError):
        return "? MB"


def _ladder(run: Callable[[float], np.ndarray], err: Callable[[np.ndarray], float],
            target: float) -> tuple[float, np.ndarray] | None:
    """The loosest tolerance of a 1-2-5 ladder whose displacement error is <= target."""
    for rtol in (1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7, 5e-8, 2e-8, 1e-8):
        x = run(rtol)
        if err(x) <= target:
            return rtol, x
    return None


def run(quick: bool = False) -> list[Row]:
    repeats = 3 if quick else 7
    t_end = 0.2 if quick else 1.0
    c = _Case(t_end)
    n = c.n
    node_steps = n * c.steps
    case = f"{n} nodes, {t_end:g} s at dt = 1e-4 s"

    t0 = time.perf_counter()
    ref = c.scipy("DOP853", 1e-10, 1e-12)
    t_ref = time.perf_counter() - t0
    x_ref = ref.y[:n].T
    scale = float(np.max(np.abs(x_ref)))

    def err(x: np.ndarray) -> float:
        return float(np.max(np.abs(x - x_ref)) / scale)

    def per(seconds: float) -> float:
        return seconds * 1e9 / node_steps

    rows: list[Row] = []
    sim = c.wiperrs()
    e_w = err(sim.x)
    t_w = best_of(c.wiperrs, repeats=repeats)
    rows.append(Row(SECTION, case, f"wiperrs RK4 ({sim.isa})", per(t_w), "ns/node-step",
                    "1.00 (baseline)",
                    f"err {e_w:.1e}; {t_w * 1e3:.1f} ms per run; peak "
                    f"{peak_memory_mb('wiperrs', t_end)}; target <= 10 ns"))

    t_e = best_of(lambda: c.wiperrs(energy=True), repeats=repeats)
    res = c.wiperrs(energy=True).energy
    assert res is not None
    closure = float(np.max(np.abs(res.residual)) / np.max(np.abs(res.friction_work)))
    rows.append(Row(SECTION, case, "wiperrs RK4 + energy balance", per(t_e), "ns/node-step",
                    f"{t_e / t_w:.2f}x the plain run",
                    f"friction work = dissipation + stored energy to {closure:.1e}"))

    d5 = c.wiperrs(method="dopri5")
    t_d5 = best_of(lambda: c.wiperrs(method="dopri5"), repeats=repeats)
    rows.append(Row(SECTION, case, "wiperrs dopri5 (ode45 control, rtol 1e-6)", per(t_d5),
                    "ns/node-step", f"{t_d5 / t_w:.2f}x wiperrs RK4",
                    f"err {err(d5.x):.1e}; {d5.steps} steps, {d5.rejected_steps} rejected"))
    same = _ladder(lambda rt: c.wiperrs(method="dopri5", rtol=rt, atol=1e-12).x, err, e_w)
    t_d5e = float("nan")
    if same is not None:
        rt5, x5 = same
        t_d5e = best_of(lambda: c.wiperrs(method="dopri5", rtol=rt5, atol=1e-12),
                        repeats=repeats)
        rows.append(Row(SECTION, case, f"wiperrs dopri5 at equal accuracy (rtol {rt5:.0e})",
                        per(t_d5e), "ns/node-step", f"{t_d5e / t_w:.2f}x wiperrs RK4",
                        f"err {err(x5):.1e}; peak {peak_memory_mb('dopri5', t_end, rt5)}"))

    try:
        numba_run = c.numba_runner()
        x_nb = numba_run()
        t_nb = best_of(numba_run, repeats=max(2, repeats // 2))
        rows.append(Row(SECTION, case, "Numba RK4 (same equations, same dt)", per(t_nb),
                        "ns/node-step", f"{t_nb / t_w:.1f}x slower than wiperrs",
                        f"err {err(x_nb):.1e}; |x - wiperrs| <= "
                        f"{np.max(np.abs(x_nb - sim.x)) / scale:.0e}; peak "
                        f"{peak_memory_mb('numba', t_end)}; target >= 8x"))
    except ImportError:
        rows.append(Row(SECTION, case, "Numba RK4", float("nan"), "ns/node-step", "",
                        "numba not installed (pip install -e '.[bench]')"))

    # SciPy RK45: the loosest tolerance of the ladder at least as accurate as wiperrs RK4.
    chosen = _ladder(lambda rt: c.scipy("RK45", rt, rt * 1e-6).y[:n].T, err, e_w)
    if chosen is None:
        rows.append(Row(SECTION, case, "SciPy RK45", float("nan"), "ns/node-step", "",
                        f"no tolerance down to 1e-8 reached err {e_w:.1e}"))
    else:
        rtol, x_sp = chosen
        sol = c.scipy("RK45", rtol, rtol * 1e-6)
        t_sp = best_of(lambda: c.scipy("RK45", rtol, rtol * 1e-6), repeats=2)
        versus = f"; {t_sp / t_d5e:.0f}x wiperrs dopri5 at equal accuracy" if same else ""
        rows.append(Row(SECTION, case, f"SciPy RK45, NumPy rhs (rtol {rtol:.0e})", per(t_sp),
                        "ns/node-step", f"{t_sp / t_w:.0f}x slower than wiperrs",
                        f"err {err(x_sp):.1e} (equal accuracy); {sol.nfev} rhs calls; peak "
                        f"{peak_memory_mb('scipy', t_end, rtol)}{versus}; target >= 100x"))
    rows.append(Row(SECTION, case, "SciPy DOP853 (rtol 1e-10, the reference)", per(t_ref),
                    "ns/node-step", f"{t_ref / t_w:.0f}x slower than wiperrs",
                    f"{ref.nfev} rhs calls"))
    return rows
