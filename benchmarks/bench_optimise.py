"""Optimiser section: optimise_blade on one screen, three screens and through the arc, and
the cost of an exact gradient against a contact solve; the peer is SciPy's SLSQP on the same
problem with finite-difference gradients (what a user without the adjoint would run). Quick
mode times one call of each (its result used for the note) and fewer gradient repeats."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numpy as np
from scipy.optimize import minimize

import wiperrs
from _table import Row, best_of
from wiperrs.contact.solve import _solver
from wiperrs.optimise.objectives import check_objective
from wiperrs.optimise.problem import Problem, cases
from wiperrs.optimise.variables import design_vector

T = TypeVar("T")


def _timed(fn: Callable[[], T], repeats: int, quick: bool, warm: bool = True) -> tuple[float, T]:
    """`fn`'s result and time: in quick mode of one call; else the best of `repeats` calls
    (after one untimed warm-up call where `warm`)."""
    if warm and not quick:
        out = fn()
        return best_of(fn, repeats=repeats), out
    results: list[T] = []
    seconds = best_of(lambda: results.append(fn()), repeats=1 if quick else repeats)
    return seconds, results[-1]


def _fd_peer(design: wiperrs.Design) -> tuple[float, float]:
    """SLSQP with 2-point difference gradients on the same 12-knot problem (time, CV)."""
    vector = design_vector(design.blade, design.load, design.attachment, ("precurvature",),
                           12, None)
    problem = Problem(design, vector, cases(design, None, None, None),
                      check_objective("uniform-friction"), False)
    scale = float(problem.evaluate(vector.start).objective[0])

    def fun(x: np.ndarray) -> float:
        return float(problem.evaluate(vector.from_unit(x)).objective[0]) / scale

    def margin(x: np.ndarray) -> np.ndarray:
        return np.asarray(problem.evaluate(vector.from_unit(x)).margin)

    lo, hi = vector.unit_bounds()
    res = minimize(fun, np.zeros(vector.size), method="SLSQP",
                   bounds=list(zip(lo, hi, strict=True)),
                   constraints=[{"type": "ineq", "fun": margin}],
                   options={"maxiter": 200, "ftol": 1e-12})
    return res.fun, float(np.sqrt(res.fun * scale))


def run(quick: bool = False) -> list[Row]:
    repeats = 2 if quick else 5
    sec = "optimise"
    d = wiperrs.Design.paper_chain()
    rows: list[Row] = []
    t_one, best = _timed(lambda: wiperrs.optimise_blade(d, progress=False), repeats, quick)
    t_peer, (_, peer_cv) = _timed(lambda: _fd_peer(d), repeats, quick, warm=False)
    case = "one screen, 308 nodes, 12-knot pre-curvature, uniform friction"
    rows.append(Row(sec, case, "wiperrs (adjoint gradients)", t_one, "s", "1.00 (baseline)",
                    f"CV {100 * best.objective:.2f} %, {best.iterations} iterations; target "
                    "<= 0.2 s"))
    rows.append(Row(sec, case, "SciPy SLSQP, difference gradients", t_peer, "s",
                    f"{t_peer / t_one:.1f}x slower than wiperrs",
                    f"CV {100 * peer_cv:.2f} %"))
    t_three, three = _timed(lambda: wiperrs.optimise_blade(d, screens=[0.2, 0.5, 0.8],
                                                           progress=False), repeats, quick)
    rows.append(Row(sec, "three screens 0.2/0.5/0.8 1/m, worst case", "wiperrs", t_three, "s",
                    "", f"worst CV {100 * three.objective_before.max():.1f} -> "
                    f"{100 * three.objective:.1f} %; target <= 1 s"))
    surface = wiperrs.Surface.reference()
    pattern = wiperrs.WipePattern(np.radians(90.0), 45.0)
    t_arc, arc = _timed(lambda: wiperrs.optimise_blade(d, surface=surface, pattern=pattern,
                                                       progress=False),
                        max(1, repeats // 2), quick)
    rows.append(Row(sec, "through the arc, 40 angles of the reference surface", "wiperrs",
                    t_arc, "s", "", f"worst CV {100 * arc.objective_before.max():.1f} -> "
                    f"{100 * arc.objective:.1f} %; target <= 5 s on 2 cores"))
    # One exact gradient against one contact solve (same assembled solver).
    b = d.blade
    solver = _solver(b, d.attachment)
    pre, screen = b.precurvature_array(), np.full(b.n_nodes, 0.1)
    lam = np.ones(b.n_nodes)

    def solve() -> None:
        solver.solve(precurvature=pre, screen_kind="curvature", screen=screen, load=d.load)

    def solve_and_gradient() -> None:
        solve()
        solver.gradient(lam)

    number = 300 if quick else 2000
    t_solve = best_of(solve, repeats=repeats, number=number)
    t_grad = best_of(solve_and_gradient, repeats=repeats, number=number) - t_solve
    rows.append(Row(sec, "exact gradient (adjoint) vs one contact solve", "wiperrs", t_grad * 1e6,
                    "us", f"{t_grad / t_solve:.2f}x one solve ({t_solve * 1e6:.1f} us)",
                    "target <= 3x"))
    return rows
