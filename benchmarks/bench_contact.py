"""Contact section: one 308-node solve, and 1000 screen profiles, against SciPy."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

import wiperrs
from _table import Row, best_of
from peers import scipy_contact
from wiperrs import Blade, Screen

ROOT = Path(__file__).resolve().parents[1]


def _rust_timings() -> dict[str, float]:
    """Run the core's own timing example (pure Rust, no Python in the loop)."""
    out = subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "wiperrs-core", "--example", "bench_contact"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    ).stdout
    return {k: float(v) for k, v in (line.split() for line in out.splitlines() if line)}


def run(quick: bool = False) -> list[Row]:
    repeats = 3 if quick else 7
    blade = Blade.reference()
    screen = Screen.arc(wiperrs.cases.NOMINAL_CURVATURE)
    load = wiperrs.cases.NOMINAL_LOAD
    sec = "contact"
    case = "308-node solve, nominal case"

    t_py = best_of(lambda: wiperrs.solve_contact(blade, screen, load), repeats=repeats,
                   number=200)
    ref = wiperrs.solve_contact(blade, screen, load)

    n, length, s_a = blade.n_nodes, blade.length, 0.5 * blade.length
    ei_e = scipy_contact.element_ei(length, n, blade.ei, blade.connector_length,
                                    blade.connector_stiffness_factor, s_a)
    node_k = np.full(n, blade.foundation_stiffness * blade.ds)
    node_k[[0, -1]] *= 0.5
    shape = scipy_contact.load_vector(length, n, s_a)

    def scipy_solve(gap: np.ndarray) -> np.ndarray:
        # Assembly is part of a solve, as it is in wiperrs.solve_contact.
        ab = scipy_contact.assemble(length, n, ei_e)
        return scipy_contact.solve(ab, node_k, gap, load, shape)[0]

    t_sp = best_of(lambda: scipy_solve(ref.initial_gap), repeats=repeats, number=20)
    err = float(np.abs(scipy_solve(ref.initial_gap) - ref.force).max())
    rust = _rust_timings()
    rows = [
        Row(sec, case, "wiperrs (Python call, solver kept on the blade)", t_py * 1e6, "us",
            "1.00 (baseline)", "target <= 20 us"),
        Row(sec, case, "wiperrs core (Rust), assembled afresh", rust["solve_us"], "us",
            f"{rust['solve_us'] / (t_py * 1e6):.2f}x the Python call", "target <= 20 us"),
        Row(sec, case, "wiperrs core (Rust), re-used solver", rust["resolve_us"], "us",
            f"{rust['resolve_us'] / (t_py * 1e6):.2f}x the Python call", ""),
        Row(sec, case, "SciPy solveh_banded, same loop", t_sp * 1e6, "us",
            f"{t_sp / t_py:.1f}x slower than wiperrs", f"max |dN| = {err:.1e} N"),
    ]

    curvatures = np.linspace(0.2, 0.8, 1000)
    screens = [Screen.arc(k) for k in curvatures]
    case = "1000 screen profiles"
    t1 = best_of(lambda: wiperrs.solve_contact_many(blade, screens, load, n_threads=1),
                 repeats=repeats)
    t2 = best_of(lambda: wiperrs.solve_contact_many(blade, screens, load, n_threads=2),
                 repeats=repeats)
    many = wiperrs.solve_contact_many(blade, screens, load, n_threads=1)
    t_sp_many = best_of(lambda: [scipy_solve(g) for g in many.initial_gap[:100]],
                        repeats=1) * 10.0
    rows += [
        Row(sec, case, "wiperrs, 1 thread", t1 * 1e3, "ms", "1.00 (baseline)", "target <= 20 ms"),
        Row(sec, case, "wiperrs core (Rust), 1 thread", rust["batch1000_1thread_ms"], "ms",
            f"{rust['batch1000_1thread_ms'] / (t1 * 1e3):.2f}x the Python call", ""),
        Row(sec, case, "wiperrs, 2 threads", t2 * 1e3, "ms", f"{t1 / t2:.2f}x speed-up", ""),
        Row(sec, case, "SciPy, same loop (100 timed, x10)", t_sp_many * 1e3, "ms",
            f"{t_sp_many / t1:.1f}x slower than wiperrs", ""),
    ]
    return rows
