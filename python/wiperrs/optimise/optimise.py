"""``optimise_blade``: find the blade's pre-curvature, EI profile, attachment and load that
make its contact most uniform (or its sliding most stable), with exact gradients.

The problem handed to SciPy's SLSQP (a maintained sequential quadratic programming code that
takes bounds, inequality constraints and exact gradients), in the design vector scaled to
``[0, 1]`` over its bounds:

- one case: minimise ``J(x)``;
- several, ``worst_case``: minimise ``t`` with ``J_k(x) <= t`` (the epigraph of the worst
  case), else minimise their mean;
- always, on every case ``k``: full contact, ``smooth_min(compression) >= 0``, where the
  base blade is in full contact (where it lifts off already, no more lift-off than it:
  ``smooth_min >= its value``; the result's ``lift_off`` says where contact stays partial);
  and with several cases ``J_k(x) <= J_k(base)``: no case may end worse than the base.

One case and one uniformity objective is a nonlinear least-squares problem in the residuals
``w_i d_i / mean(w d) - 1`` (``d`` the signed lip compression, which is smooth through
lift-off; ``w`` 1 or ``mu(V_i)``), nearly linear in the pre-curvature: SciPy's
``least_squares`` (trust-region reflective, with the bounds) with the exact Jacobian (one
adjoint per node) takes it first, converging in a few iterations where SLSQP's quasi-Newton
needs hundreds for 308 free values; SLSQP then starts from its point (and stops at once when
it is optimal), so the constraints are always SLSQP's.
"""

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .._common.checks import allocation, in_range, integer_at_least
from .._common.progress import bar as progress_bar
from .._common.types import FloatArray
from ..contact.solve import Contact, solve_contact_many
from ..contact.surface import Surface
from ..design import Design
from ..dynamics.body import OWN_BODY, Body, DesignBody, with_body
from ..errors import InputError
from ..wipe.pattern import WipePattern
from .objectives import check_objective
from .problem import (
    PATTERN_ANGLES,
    Problem,
    cases,
    compression_residuals,
    smooth_min,
    uniformity_weights,
)
from .result import BladeOptimum
from .variables import check_vary, design_vector

#: Default stopping tolerance of SLSQP on the objective, relative to its start value.
TOLERANCE = 1e-12
#: Allowed tolerances: below 1e-300 nothing is resolvable, above 0.1 the optimiser would stop
#: at its first step.
TOLERANCE_RANGE = (1e-300, 0.1)
#: Most optimiser iterations and wipe angles accepted (each iteration solves every case).
MAX_ITERATIONS = 100_000
MAX_ANGLES = 10_000
#: How far (in the optimiser's scaled units) a constraint may be violated at a point still
#: called feasible: SLSQP meets its constraints to round-off (1e-14 measured), not exactly.
FEASIBILITY = 1e-9
#: Free values from which the least-squares stage runs first: with fewer, SLSQP alone
#: converges in tens of iterations (measured: 12 knots, 15-90 iterations, 0.07-0.16 s) and
#: the stage's Jacobians (one adjoint per node each) would cost more than they save.
LEAST_SQUARES_MIN_VALUES = 40
#: Residual evaluations of the least-squares stage at most (each one contact solve and, for
#: its Jacobian, one adjoint per node).
LEAST_SQUARES_EVALUATIONS = 50
#: Slack of the "no case worse than the base" constraints, relative to the base value: the
#: round-off of a CV evaluated at the base itself.
NOT_WORSE_SLACK = 1e-9


def optimise_blade(
    base: Design,
    *,
    objective: str | Callable[..., Any] | Mapping[Any, float] = "uniform-friction",
    screens: Sequence[Any] | None = None,
    surface: Surface | None = None,
    pattern: WipePattern | None = None,
    vary: Sequence[str] = ("precurvature",),
    knots: int | str = 12,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    worst_case: bool = True,
    max_iterations: int = 200,
    progress: bool = True,
    n_angles: int = PATTERN_ANGLES,
    tolerance: float = TOLERANCE,
    body: Body | DesignBody | None = OWN_BODY,
) -> BladeOptimum:
    """Optimise the blade of ``base`` for uniform contact or stable sliding.

    Parameters
    ----------
    base
        The starting design; its lip, friction law and ``omega`` define the friction and
        growth objectives, and what does not vary stays as it is.
    objective
        ``"uniform-friction"`` (coefficient of variation of the friction force per unit
        length ``mu(V_i) N_i / w_i``, ``V_i = |omega| r_i``), ``"uniform-pressure"`` (CV of
        the lip pressure), ``"min-growth"`` (the largest chatter growth rate of
        :mod:`wiperrs.chatter`, 1/s), a callable of the :class:`wiperrs.Contact` returning
        J (or ``(J, dJ/dN)``), or a mapping of these to weights (a weighted sum; the
        uniformity terms enter as their squares, which are smooth at zero).
    screens
        Screens to judge on (:class:`wiperrs.Screen` or curvatures in 1/m); None: the base's.
    surface, pattern
        Or a whole wipe: the pattern's ``n_angles`` angles (bin centres of its arc) over the
        surface, each at the pattern's angular speed there.
    vary
        Any of ``"precurvature"`` (a spline along the blade), ``"ei"`` (the backbone EI per
        element, same form), ``"attachment"`` and ``"load"``.
    knots
        Knots of each profile (shared among the pieces of the blade split at the connector's
        ends, at least two on each), or ``"element"`` for one free value per node (per
        element for EI).
    bounds
        ``{name: (lower, upper)}`` in SI units for any varied name (each knot of a profile
        gets the same bounds); defaults in :mod:`wiperrs.optimise.variables`.
    worst_case
        With several cases, minimise the worst (True) or the mean (False).
    max_iterations
        SLSQP iterations at most (>= 1).
    progress
        Show a progress bar of the iterations.
    n_angles
        Angles of a pattern (>= 2).
    tolerance
        SLSQP's stopping tolerance on the objective relative to its start value (> 0).
    body
        The blade's body in place of the design's own (``None``: the paper's chain on a
        fixed base); left out, the design's (:func:`wiperrs.dynamics.body.with_body`).

    Returns
    -------
    BladeOptimum
        The optimised design and the comparison with the base on every case. When the
        optimiser stops short, ``converged`` is False, ``message`` says why, and the design
        is the best feasible point found.

    Ctrl-C (KeyboardInterrupt) while the optimiser iterates (either stage) does not raise: it
    returns the best feasible point found so far (the base design if none was), with
    ``converged = False``, ``interrupted = True`` and a ``message`` that says so. Before the
    iterations (checking the inputs, solving the base design) and after them (solving the
    optimised design) it raises as usual.

    Raises
    ------
    InputError
        Unknown variable or objective names, empty screens, infeasible or invalid bounds, a
        base design outside the bounds, an objective that is not finite.
    ConvergenceError
        The base design itself cannot be held on some case.

    Examples
    --------
    >>> import wiperrs
    >>> best = wiperrs.optimise_blade(wiperrs.Design.paper_chain(),
    ...                               vary=("precurvature", "attachment"), progress=False)
    >>> bool(best.objective < 0.01 < best.objective_before[0]), best.converged
    (True, True)
    """
    if not isinstance(base, Design):
        raise InputError(f"base must be a wiperrs.Design, got {type(base).__name__}")
    base = with_body(base, body)
    names = check_vary(vary)
    goal = check_objective(objective)
    iterations = integer_at_least("max_iterations", max_iterations, 1, MAX_ITERATIONS)
    tol = in_range("tolerance", tolerance, *TOLERANCE_RANGE)
    specs = cases(base, screens, surface, pattern,
                  integer_at_least("n_angles", n_angles, 2, MAX_ANGLES))
    vector = design_vector(base.blade, base.load, base.attachment, names, knots, bounds)
    needs_contact = any(n not in ("uniform-pressure", "uniform-friction", "min-growth")
                        for n, _, _ in goal.terms)
    problem = Problem(base, vector, specs, goal, needs_contact)
    screen_list = [s.screen for s in specs]
    before = solve_contact_many(base.blade, screen_list, base.load, base.attachment)
    base_eval = _base_evaluation(problem, before)
    run = _Run(problem, base_eval, worst_case, tol, progress, iterations)
    x_best, converged, message, n_iter = run.solve()
    if x_best is None:  # nothing feasible found: the base blade is the best answer there is
        design, after, reported = base, before, base_eval.copy()
    else:
        values = vector.from_unit(x_best)
        design = problem.design(values)
        after = solve_contact_many(design.blade, screen_list, design.load, design.attachment)
        reported = problem.evaluate(values).reported.copy()
        if _combine(reported, worst_case) > _combine(base_eval, worst_case):
            # The base's own profile need not lie in the knots' space: its best point there
            # can be worse than the base itself, which is then the answer.
            design, after, reported = base, before, base_eval.copy()
            message += ("; the base design is better than the best point of this "
                        "parametrisation (its profile is not in the knots' space): returning "
                        "the base")
    return BladeOptimum(
        design=design, blade=design.blade, objective=_combine(reported, worst_case),
        history=np.array(run.history), before=before, after=after,
        cases=tuple(s.label for s in specs), objective_before=base_eval,
        objective_after=reported, converged=converged, message=message,
        iterations=n_iter, evaluations=problem.evaluations, variables=names,
        objective_name=goal.label, omega=np.array([s.omega for s in specs]),
        interrupted=run.interrupted)


def _combine(per_case: FloatArray, worst_case: bool) -> float:
    return float(per_case.max() if worst_case else per_case.mean())


def _base_evaluation(problem: Problem, before: Any) -> FloatArray:
    """The objective of the base blade itself on each case (as reported), from its contacts;
    the internal values for the "not worse" constraints are kept on the problem."""
    from .objectives import Case

    shown, internal, floors = [], [], []
    base = problem.base
    for k in range(len(problem.specs)):
        case = Case(force=before.force[k], pressure=before.pressure[k],
                    tributary=problem._trib, speed=problem._speeds[k], radius=base.blade.radius,
                    omega=problem.specs[k].omega, lip=base.lip, friction=base.friction,
                    contact=_row(before, k, problem.specs[k].screen)
                    if problem.needs_contact else None, body=base.body,
                    support=None if base.body is None else base.support())
        internal.append(problem.objective(case)[0])
        shown.append(problem.objective.report(case))
        floors.append(min(0.0, smooth_min(-(before.deflection[k] + before.initial_gap[k])
                                          / problem._mean_compression)[0]))
    problem.base_values = np.array(internal)  # type: ignore[attr-defined]
    problem.margin_floor = np.array(floors)  # type: ignore[attr-defined]
    return np.array(shown)


def _row(many: Any, k: int, screen: Any) -> Contact:
    """Row ``k`` of a :class:`wiperrs.ContactSet` as a :class:`wiperrs.Contact`."""
    return Contact(s=many.s, force=many.force[k], pressure=many.pressure[k],
                   initial_gap=many.initial_gap[k], deflection=many.deflection[k],
                   in_contact=many.in_contact[k], iterations=int(many.iterations[k]),
                   blade=many.blade, screen=screen, load=many.load, attachment=many.attachment)


def _check_workspace(n: int, cases: int, nodes: int) -> None:
    """Refuse, before the first solve, an optimisation whose work arrays cannot fit: SLSQP's
    workspace (about 4.5 (n + 1)^2 doubles for n variables, as its Fortran sizes it) and the
    dense Jacobians of the least-squares start and the constraints."""
    allocation(f"the optimiser's work arrays over {n} variables", 5 * (n + 1) ** 2
               + (cases + nodes) * (n + 1), 8, "vary fewer values: a knot count (knots=12) "
               "instead of 'element', or fewer names in vary")


class _Run:
    """One SLSQP run: the scaled problem, its constraints, the history and the best point."""

    def __init__(self, problem: Problem, base_eval: FloatArray, worst_case: bool, tol: float,
                 progress: bool, max_iterations: int) -> None:
        self.problem = problem
        self.vector = problem.vector
        self.m = len(problem.specs)
        _check_workspace(self.vector.size, self.m, self.vector.base_blade.n_nodes)
        self.epigraph = worst_case and self.m > 1
        self.worst_case = worst_case
        self.span = self.vector.typical
        self.x0 = self.vector.to_unit(self.vector.start)
        self.lo, self.hi = self.vector.unit_bounds()
        start = problem.evaluate(self.vector.start)
        self.scale = max(float(np.max(np.abs(start.objective))), 1e-300)
        self.tol, self.max_iterations = tol, max_iterations
        self.history = [_combine(base_eval, worst_case)]
        self.best: tuple[float, FloatArray] | None = None
        self.interrupted = False
        self.bar = _progress_bar(progress, max_iterations)

    def _eval(self, z: FloatArray) -> Any:
        x = np.clip(z[: self.vector.size], self.lo, self.hi)  # SLSQP may step 1e-16 outside
        return self.problem.evaluate(self.vector.from_unit(x))

    def fun(self, z: FloatArray) -> tuple[float, FloatArray]:
        e = self._eval(z)
        grad = np.zeros_like(z)
        if self.epigraph:
            grad[-1] = 1.0
            return float(z[-1]), grad
        value = float(e.objective.mean()) / self.scale
        grad[: self.vector.size] = e.objective_grad.mean(axis=0) * self.span / self.scale
        return value, grad

    def constraints(self) -> list[dict[str, Any]]:
        size = self.vector.size

        floor = self.problem.margin_floor  # type: ignore[attr-defined]

        def margin(z: FloatArray) -> FloatArray:
            return np.asarray(self._eval(z).margin - floor)

        def margin_jac(z: FloatArray) -> FloatArray:
            jac = np.zeros((self.m, z.size))
            jac[:, :size] = self._eval(z).margin_grad * self.span
            return jac

        out = [{"type": "ineq", "fun": margin, "jac": margin_jac}]
        base_values = self.problem.base_values  # type: ignore[attr-defined]
        if self.m > 1:
            limit = base_values + NOT_WORSE_SLACK * np.abs(base_values)

            def not_worse(z: FloatArray) -> FloatArray:
                return np.asarray((limit - self._eval(z).objective) / self.scale)

            def not_worse_jac(z: FloatArray) -> FloatArray:
                jac = np.zeros((self.m, z.size))
                jac[:, :size] = -self._eval(z).objective_grad * self.span / self.scale
                return jac

            out.append({"type": "ineq", "fun": not_worse, "jac": not_worse_jac})
        if self.epigraph:
            def below_t(z: FloatArray) -> FloatArray:
                return np.asarray(z[-1] - self._eval(z).objective / self.scale)

            def below_t_jac(z: FloatArray) -> FloatArray:
                jac = np.zeros((self.m, z.size))
                jac[:, :size] = -self._eval(z).objective_grad * self.span / self.scale
                jac[:, -1] = 1.0
                return jac

            out.append({"type": "ineq", "fun": below_t, "jac": below_t_jac})
        return out

    def feasible(self, e: Any) -> bool:
        base_values = self.problem.base_values  # type: ignore[attr-defined]
        floor = self.problem.margin_floor  # type: ignore[attr-defined]
        ok = bool(np.all(e.margin >= floor - FEASIBILITY))
        if self.m > 1:
            ok &= bool(np.all(e.objective <= base_values + NOT_WORSE_SLACK
                              * np.abs(base_values) + FEASIBILITY * self.scale))
        return ok

    def callback(self, z: FloatArray) -> None:
        e = self._eval(z)
        value = _combine(e.reported, self.worst_case)
        self.history.append(value)
        if self.feasible(e) and (self.best is None or value <= self.best[0]):
            self.best = (value, np.clip(z[: self.vector.size], self.lo, self.hi))
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix_str(f"{value:.4g}")

    def least_squares_start(self) -> FloatArray:
        """The least-squares stage (see the module docstring) where it applies, else the
        start."""
        terms = self.problem.objective.terms
        if self.m != 1 or len(terms) != 1 or self.vector.size < LEAST_SQUARES_MIN_VALUES:
            return self.x0
        weights = uniformity_weights(terms[0][0], self.problem, 0)
        if weights is None:
            return self.x0

        def residuals(x: FloatArray) -> FloatArray:
            return compression_residuals(self.problem, self.vector.from_unit(x), 0,
                                         weights)[0]

        def jacobian(x: FloatArray) -> FloatArray:
            return compression_residuals(self.problem, self.vector.from_unit(x), 0,
                                         weights)[1] * self.span

        from scipy.optimize import least_squares  # on first use: a slow import

        inside = np.clip(self.x0, self.lo, self.hi)
        res = least_squares(residuals, inside, jac=jacobian, bounds=(self.lo, self.hi),
                            method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                            max_nfev=LEAST_SQUARES_EVALUATIONS)
        x = np.clip(res.x, self.lo, self.hi)
        e = self._eval(x)
        start = self._eval(self.x0)
        better = self.feasible(e) and e.objective[0] <= start.objective[0]
        return x if better or not self.feasible(start) else self.x0

    def solve(self) -> tuple[FloatArray | None, bool, str, int]:
        """Run both stages; a Ctrl-C anywhere in them stops the run with the best feasible
        point so far (``interrupted`` set), whichever stage it lands in."""
        try:
            return self._solve()
        except KeyboardInterrupt:
            self.interrupted = True
            return self._stopped("interrupted (KeyboardInterrupt)", max(len(self.history) - 1, 0))
        finally:
            if self.bar is not None:
                self.bar.close()

    def _solve(self) -> tuple[FloatArray | None, bool, str, int]:
        z0 = self.least_squares_start()
        self.x0 = z0.copy()
        if self.epigraph:
            z0 = np.append(z0, float(self._eval(z0).objective.max()) / self.scale)
        bounds = list(zip(self.lo, self.hi, strict=True))
        if self.epigraph:
            bounds.append((None, None))
        e0 = self._eval(z0)
        if self.feasible(e0):
            self.best = (_combine(e0.reported, self.worst_case), self.x0.copy())
        from scipy.optimize import minimize  # on first use: a slow import

        res = minimize(self.fun, z0, jac=True, method="SLSQP", bounds=bounds,
                       constraints=self.constraints(), callback=self.callback,
                       options={"maxiter": self.max_iterations, "ftol": self.tol})
        x = np.clip(res.x[: self.vector.size], self.lo, self.hi)
        final = self._eval(x)
        if res.success and self.feasible(final):
            return x, True, str(res.message), int(res.nit)
        reason = str(res.message) if not res.success else (
            "the final point violates a constraint (lift-off or a case worse than the base)")
        return self._stopped(reason, int(res.nit))

    def _stopped(self, reason: str, n_iter: int) -> tuple[FloatArray | None, bool, str, int]:
        if self.best is not None:
            return self.best[1], False, f"{reason}; returning the best feasible point", n_iter
        return None, False, (f"{reason}; no feasible point was found (none in full contact "
                             "and no worse than the base on every case): returning the base "
                             "design"), n_iter


def _progress_bar(progress: bool, total: int) -> Any:
    if not progress:
        return None
    return progress_bar(True, total=total, desc="optimise_blade", unit="it", leave=False)
