"""Dynamics section: the reference step-speed run (308 nodes, nominal screen at 15 N, reference
lip and Stribeck friction, omega = 1 rad/s step, 1 s at dt = 1e-4 s) with wiperrs' RK4 and
dopri5, a Numba-compiled RK4 of the same equations, and SciPy's RK45 at equal accuracy with a
NumPy and with a Numba-compiled right-hand side; then RK4's cost from 77 to 4928 nodes.

Accuracy is the largest displacement error over every node and 1 kHz sample against SciPy's
DOP853 at rtol 1e-10, atol 1e-12, relative to the largest displacement. SciPy's RK45
tolerance is the loosest of a ladder whose error does not exceed wiperrs RK4's; the
Numba-rhs RK45 runs at that same tolerance. Times are per node and per time step of
simulated time ("node-step", 1e-4 s unless a row says otherwise), best of several runs, one
thread. Peak memory (full mode only) is measured for one run in a fresh child process
(resident set growth).

What each row records is part of its cost, and each note says it: ``wiperrs.simulate``
keeps x and v of the recorded nodes (default all) at ``sample_rate`` (1 kHz here; the
full-rate row keeps every step of every node, as ode45 users keep its whole output); the
Numba RK4 keeps x only, every node, at 1 kHz; SciPy keeps x and v (its whole state) at
``t_eval`` (1 kHz).

The scaling rows use the reference blade at each node count (its pre-curvature realised
there), shorter runs for longer chains (about the same node-steps per run) and the largest of
1e-4, 5e-5, 2e-5, 1e-5 s within RK4's stability limit as the step. Quick mode: 0.1 s runs,
fewer repeats, no peak-memory children.
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

import wiperrs
from _blades import SCALING_NODES, reference_blade
from _table import Row, best_of, versus
from peers import chain_numba, chain_numba_rhs, chain_numpy
from wiperrs import Lip, Screen, Stribeck

HERE = Path(__file__).resolve().parent
SECTION = "dynamics"
FS = 1000.0
LOAD = 15.0
G = (0.25, 100.0, 10.0, 0.1, 100.0, 0.01)
#: RK4 steps tried, largest first: each divides 1/FS.
STEPS = (1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6)
LADDER = (1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7, 5e-8, 2e-8, 1e-8)
UNIT = "ns/node-step"
NUMBA_RECORDS = "records x only, every node, at 1 kHz"
SCIPY_RECORDS = "records x and v (its whole state) at t_eval, 1 kHz"
#: The reference run's t_end (s), and the node-steps of each scaling run, per mode.
T_END = {False: 1.0, True: 0.1}
SCALING_NODE_STEPS = {False: 1e7, True: 1.5e6}
NO_NUMBA = "numba not installed (pip install -e '.[bench]')"


def _rss_mb(field: str) -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return float(line.split()[1]) / 1024.0
    raise OSError(field)


def _records(sim: wiperrs.Simulation) -> str:
    """What a wiperrs run kept, in words (read from the result itself)."""
    v = getattr(sim, "v", None)
    kept = "x and v" if v is not None and np.size(v) else "x only"
    every = " (every step)" if round(sim.sample_rate * sim.dt, 9) == 1.0 else ""
    return f"records {kept} of {sim.x.shape[1]} nodes at {sim.sample_rate:g} Hz{every}"


def _sci(value: float) -> str:
    """A step or tolerance as the rows write it: 1e-4, 5e-5."""
    return f"{value:.0e}".replace("e-0", "e-")


@cache
def _numba_rk4() -> Any:
    """The Numba RK4, compiled once (on a two-node chain) for every case of the section."""
    rk4 = chain_numba.build()
    chain_numba.run(rk4, np.ones(2), np.ones(2), 1.0, (1.0,) * 5, G, 1e-4, 2, 1)
    return rk4


class _Case:
    """One run's inputs (shared by the timing runs and the memory children): the reference
    blade at `n_nodes`, its contact forces at 15 N, and the largest stable step of STEPS."""

    def __init__(self, t_end: float, n_nodes: int = 308) -> None:
        blade = reference_blade(n_nodes)
        self.force = wiperrs.solve_contact(
            blade, Screen.arc(wiperrs.cases.NOMINAL_CURVATURE), LOAD).force
        self.radius = blade.heel_radius + blade.s
        self.n = n_nodes
        self.lip, self.law = Lip.paper_chain(), Stribeck.reference()
        self.node = self.lip.node_values(blade.ds)
        limit = wiperrs.stable_dt(self.force, self.radius, lip=self.lip, friction=self.law)
        self.dt = next(dt for dt in STEPS if dt <= limit)
        self.t_end = t_end
        self.rhs = chain_numpy.make_rhs(self.force, self.radius, 1.0, self.node, G)

    @property
    def steps(self) -> int:
        return round(self.t_end / self.dt)

    @property
    def t_eval(self) -> np.ndarray:
        return np.arange(round(self.t_end * FS) + 1) / FS

    def wiperrs(self, **kw: Any) -> wiperrs.Simulation:
        kw.setdefault("sample_rate", FS)
        return wiperrs.simulate(self.force, self.radius, 1.0, self.t_end, lip=self.lip,
                                friction=self.law, dt=self.dt, **kw)

    def scipy(self, method: str, rtol: float, atol: float,
              rhs: Callable[[float, np.ndarray], np.ndarray] | None = None) -> Any:
        return solve_ivp(rhs or self.rhs, (0.0, self.t_end), np.zeros(2 * self.n),
                         method=method, rtol=rtol, atol=atol, t_eval=self.t_eval)

    def numba_rhs(self) -> Callable[[float, np.ndarray], np.ndarray]:
        return chain_numba_rhs.make_rhs(self.force, self.radius, 1.0, self.node, G)

    def numba_runner(self) -> Callable[[], np.ndarray]:
        rk4 = _numba_rk4()
        stride = round(1.0 / (self.dt * FS))

        def go() -> np.ndarray:
            return chain_numba.run(rk4, self.force, self.radius, 1.0, self.node, G, self.dt,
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
    for rtol in LADDER:
        x = run(rtol)
        if err(x) <= target:
            return rtol, x
    return None


class _Reference:
    """The 308-node reference run: its case, SciPy DOP853's answer and wiperrs RK4's, and the
    rows timed against them (each group of rows one method)."""

    def __init__(self, quick: bool) -> None:
        self.quick = quick
        self.repeats = 2 if quick else 7
        self.c = _Case(T_END[quick])
        self.case = f"{self.c.n} nodes, {self.c.t_end:g} s at dt = {_sci(self.c.dt)} s"
        t0 = time.perf_counter()
        self.ref = self.c.scipy("DOP853", 1e-10, 1e-12)
        self.t_ref = time.perf_counter() - t0
        self.x_ref = self.ref.y[: self.c.n].T
        self.scale = float(np.max(np.abs(self.x_ref)))
        self.sim = self.c.wiperrs()
        self.e_w = self.err(self.sim.x)
        self.t_w = best_of(self.c.wiperrs, repeats=self.repeats)
        self.t_d5e = float("nan")  # dopri5 at equal accuracy, once timed

    def err(self, x: np.ndarray) -> float:
        return float(np.max(np.abs(x - self.x_ref)) / self.scale)

    def row(self, implementation: str, seconds: float, ratio: str, note: str) -> Row:
        per = seconds * 1e9 / (self.c.n * self.c.steps)
        return Row(SECTION, self.case, implementation, per, UNIT, ratio, note)

    def peak(self, name: str, arg: float = 0.0) -> str:
        return "" if self.quick else f"; peak {peak_memory_mb(name, self.c.t_end, arg)}"

    def rk4_rows(self) -> list[Row]:
        c, t_w = self.c, self.t_w
        full = c.wiperrs(sample_rate=round(1.0 / c.dt))
        t_full = best_of(lambda: c.wiperrs(sample_rate=round(1.0 / c.dt)), repeats=self.repeats)
        t_e = best_of(lambda: c.wiperrs(energy=True), repeats=self.repeats)
        res = c.wiperrs(energy=True).energy
        assert res is not None
        closure = float(np.max(np.abs(res.residual)) / np.max(np.abs(res.friction_work)))
        mb = (full.x.nbytes + full.v.nbytes) / 1e6
        return [
            self.row(f"wiperrs RK4 ({self.sim.isa})", t_w, "1.00 (baseline)",
                     f"err {self.e_w:.1e}; {t_w * 1e3:.1f} ms per run; {_records(self.sim)}"
                     f"{self.peak('wiperrs')}; target <= 10 ns"),
            self.row("wiperrs RK4, full-rate recording (sample_rate = 1/dt)", t_full,
                     f"{t_full / t_w:.2f}x the plain run",
                     f"{_records(full)}, as ode45 users keep its output; {mb:.0f} MB"),
            self.row("wiperrs RK4 + energy balance", t_e, f"{t_e / t_w:.2f}x the plain run",
                     f"friction work = dissipation + stored energy to {closure:.1e}; "
                     f"{_records(self.sim)} + the balance"),
        ]

    def dopri5_rows(self) -> list[Row]:
        c = self.c
        d5 = c.wiperrs(method="dopri5")
        t_d5 = best_of(lambda: c.wiperrs(method="dopri5"), repeats=self.repeats)
        rows = [self.row("wiperrs dopri5 (ode45 control, rtol 1e-6)", t_d5,
                         f"{t_d5 / self.t_w:.2f}x wiperrs RK4",
                         f"err {self.err(d5.x):.1e}; {d5.steps} steps, {d5.rejected_steps} "
                         f"rejected; {_records(d5)}")]
        same = _ladder(lambda rt: c.wiperrs(method="dopri5", rtol=rt, atol=1e-12).x,
                       self.err, self.e_w)
        if same is None:
            return rows
        rt5, x5 = same
        self.t_d5e = best_of(lambda: c.wiperrs(method="dopri5", rtol=rt5, atol=1e-12),
                             repeats=self.repeats)
        return [*rows, self.row(f"wiperrs dopri5 at equal accuracy (rtol {_sci(rt5)})",
                                self.t_d5e, f"{self.t_d5e / self.t_w:.2f}x wiperrs RK4",
                                f"err {self.err(x5):.1e}{self.peak('dopri5', rt5)}")]

    def numba_rows(self) -> list[Row]:
        try:
            numba_run = self.c.numba_runner()
        except ImportError:
            return [self.row("Numba RK4", float("nan"), "", NO_NUMBA)]
        x_nb = numba_run()
        t_nb = best_of(numba_run, repeats=max(1, self.repeats // 2))
        same = np.max(np.abs(x_nb - self.sim.x)) / self.scale
        return [self.row("Numba RK4 (same equations, same dt)", t_nb, versus(t_nb, self.t_w),
                         f"err {self.err(x_nb):.1e}; |x - wiperrs| <= {same:.0e}; "
                         f"{NUMBA_RECORDS}{self.peak('numba')}; target >= 8x")]

    def scipy_rows(self) -> list[Row]:
        c, n = self.c, self.c.n
        reference = self.row("SciPy DOP853 (rtol 1e-10, the reference)", self.t_ref,
                             versus(self.t_ref, self.t_w),
                             f"{self.ref.nfev} rhs calls; {SCIPY_RECORDS}")
        chosen = _ladder(lambda rt: c.scipy("RK45", rt, rt * 1e-6).y[:n].T, self.err, self.e_w)
        if chosen is None:
            return [self.row("SciPy RK45", float("nan"), "",
                             f"no tolerance down to 1e-8 reached err {self.e_w:.1e}"), reference]
        rtol, x_sp = chosen
        sol = c.scipy("RK45", rtol, rtol * 1e-6)
        t_sp = best_of(lambda: c.scipy("RK45", rtol, rtol * 1e-6), repeats=1 if self.quick else 2)
        versus_d5 = (f"; {t_sp / self.t_d5e:.0f}x wiperrs dopri5 at equal accuracy"
                     if not np.isnan(self.t_d5e) else "")
        numpy_row = self.row(f"SciPy RK45, NumPy rhs (rtol {_sci(rtol)})", t_sp,
                             versus(t_sp, self.t_w),
                             f"err {self.err(x_sp):.1e} (equal accuracy); {sol.nfev} rhs calls; "
                             f"{SCIPY_RECORDS}{self.peak('scipy', rtol)}{versus_d5}; "
                             "target >= 100x")
        return [numpy_row, self._numba_rhs_row(rtol, t_sp), reference]

    def _numba_rhs_row(self, rtol: float, t_numpy: float) -> Row:
        """SciPy RK45 at the NumPy-rhs row's tolerance with the rhs compiled by Numba."""
        name = f"SciPy RK45 with a Numba-compiled RHS (rtol {_sci(rtol)})"
        try:
            rhs = self.c.numba_rhs()
        except ImportError:
            return self.row(name, float("nan"), "", NO_NUMBA)
        sol = self.c.scipy("RK45", rtol, rtol * 1e-6, rhs)
        t = best_of(lambda: self.c.scipy("RK45", rtol, rtol * 1e-6, rhs),
                    repeats=1 if self.quick else 2)
        return self.row(name, t, versus(t, self.t_w),
                        f"{t / t_numpy:.2f}x the NumPy-rhs RK45; err "
                        f"{self.err(sol.y[: self.c.n].T):.1e}; {sol.nfev} rhs calls; "
                        f"{SCIPY_RECORDS}")


def _scaled(n: int, node_steps: float) -> _Case:
    """The case at `n` nodes with t_end (whole ms) giving about `node_steps` node-steps."""
    c = _Case(1.0, n)
    c.t_end = max(1.0, round(node_steps / n * c.dt * FS)) / FS
    return c


def _scaling_case(n: int, node_steps: float, repeats: int) -> list[Row]:
    """RK4 alone at `n` nodes: wiperrs against the Numba RK4, same dt and run."""
    c = _scaled(n, node_steps)
    case = f"RK4 scaling: {n} nodes, {c.t_end:g} s at dt = {_sci(c.dt)} s"
    per = 1e9 / (c.n * c.steps)
    sim = c.wiperrs()
    t_w = best_of(c.wiperrs, repeats=repeats)
    rows = [Row(SECTION, case, f"wiperrs RK4 ({sim.isa})", t_w * per, UNIT, "1.00 (baseline)",
                f"{t_w * 1e3:.0f} ms per run; {_records(sim)}")]
    try:
        numba_run = c.numba_runner()
    except ImportError:
        return [*rows, Row(SECTION, case, "Numba RK4", float("nan"), UNIT, "", NO_NUMBA)]
    t_nb = best_of(numba_run, repeats=max(1, repeats - 1))
    return [*rows, Row(SECTION, case, "Numba RK4 (same equations, same dt)", t_nb * per, UNIT,
                       versus(t_nb, t_w), f"{t_nb * 1e3:.0f} ms per run; {NUMBA_RECORDS}")]


def _scaling_rows(quick: bool) -> list[Row]:
    repeats = 2 if quick else 3
    return [row for n in SCALING_NODES
            for row in _scaling_case(n, SCALING_NODE_STEPS[quick], repeats)]


def run(quick: bool = False) -> list[Row]:
    ref = _Reference(quick)
    return (ref.rk4_rows() + ref.dopri5_rows() + ref.numba_rows() + ref.scipy_rows()
            + _scaling_rows(quick))
