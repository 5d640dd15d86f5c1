"""The optimisation problem: the cases a blade is judged on, and one evaluation of a design
vector on all of them (objective, full-contact margin and their exact gradients).

A case is one screen at one wiping speed: each of ``screens`` at the design's ``omega``, or
each sampled angle of a :class:`wiperrs.WipePattern` over a :class:`wiperrs.Surface` at the
pattern's speed there. Each evaluation solves every case once with the core's contact solver
and differentiates it by two adjoint solves with the same factor (the objective, and the
full-contact margin).
"""

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .. import _core
from .._common.types import FloatArray
from ..contact.screen import Screen
from ..contact.solve import Contact, check_resolution, core_ei
from ..contact.surface import Surface
from ..design import Design
from ..dynamics.body import support_extent
from ..errors import InputError
from ..wipe.pattern import WipePattern
from .objectives import Case, Objective
from .variables import BladeState, DesignVector

#: Sharpness of the smooth minimum (Kreisselmeier–Steinhauser) of the lip compression that
#: the full-contact constraint holds above zero: it lies below the true minimum by at most
#: ``log(n) / rho`` of the mean compression (3 % for 308 nodes), so it is conservative.
KS_SHARPNESS = 200.0
#: Default number of wipe angles of a pattern (the arc's 40 bin centres).
PATTERN_ANGLES = 40


@dataclass(frozen=True)
class CaseSpec:
    """One screen (kind, values per node), its label and the wiping speed there (rad/s)."""

    label: str
    screen: Screen
    omega: float


def _as_screen(item: Any, index: int) -> Screen:
    if isinstance(item, Screen):
        return item
    if isinstance(item, (int, float, np.floating, np.integer)) and not isinstance(item, bool):
        return Screen.arc(float(item))
    raise InputError(f"screens[{index}] = {item!r} is invalid: allowed a wiperrs.Screen or a "
                     "curvature (1/m)")


def pattern_angles(pattern: WipePattern, n: int) -> tuple[FloatArray, FloatArray]:
    """The centres of ``n`` equal bins of the arc and the outward stroke's angular speed
    there (rad/s): no angle sits on a reversal, where the blade is at rest and the friction
    law is its regularisation."""
    theta = pattern.start + pattern.arc * (np.arange(n) + 0.5) / n
    # Invert theta(t) on the outward stroke (monotone) on a fine grid of its half period.
    t = np.linspace(0.0, 0.5 * pattern.period, 4001)
    t_at = np.interp(theta, pattern.theta(t), t)
    return theta, np.abs(np.asarray(pattern.omega(t_at), dtype=np.float64))


def cases(base: Design, screens: Sequence[Any] | None, surface: Surface | None,
          pattern: WipePattern | None, n_angles: int = PATTERN_ANGLES) -> list[CaseSpec]:
    """The cases of an optimisation: the base's screen alone, ``screens``, or the pattern's
    angles over ``surface``."""
    if surface is not None or pattern is not None:
        if screens is not None:
            raise InputError("give screens, or surface and pattern, not both")
        if not isinstance(surface, Surface) or not isinstance(pattern, WipePattern):
            raise InputError("a wipe needs both surface (a wiperrs.Surface) and pattern (a "
                             "wiperrs.WipePattern)")
        theta, omega = pattern_angles(pattern, n_angles)
        heights = surface.heights_along(base.blade, theta)
        return [CaseSpec(label=f"{np.degrees(th):.1f} deg", screen=Screen.profile(h),
                         omega=float(w)) for th, h, w in zip(theta, heights, omega, strict=True)]
    if screens is None:
        return [CaseSpec(label="design screen", screen=base.screen, omega=base.omega)]
    items = list(screens) if not isinstance(screens, (str, bytes)) else None
    if not items:
        raise InputError(f"screens = {screens!r} is invalid: allowed a non-empty sequence of "
                         "wiperrs.Screen or curvatures (1/m)")
    out = []
    for k, item in enumerate(items):
        scr = _as_screen(item, k)
        kind, values = scr.resolve(base.blade.n_nodes)
        label = (f"curvature {values[0]:g} 1/m" if kind == "curvature" and np.all(
            values == values[0]) else f"screen {k}")
        out.append(CaseSpec(label=label, screen=scr, omega=base.omega))
    return out


@dataclass(frozen=True)
class Evaluation:
    """One design vector on every case: the objective per case and its gradient (per free
    value, SI), the full-contact margin per case (smooth minimum of compression over its
    mean, >= 0 in full contact) and its gradient."""

    objective: FloatArray
    objective_grad: FloatArray
    margin: FloatArray
    margin_grad: FloatArray
    reported: FloatArray


def tributary(n: int, ds: float) -> FloatArray:
    """Each node's share of the blade's length (m): ``ds``, half at the two ends."""
    w = np.full(n, ds)
    w[0] = w[-1] = 0.5 * ds
    return w


class Problem:
    """Evaluates design vectors on the cases, keeping the core's solver while the blade's
    EI and attachment stay the same (a pre-curvature or a load changes no factorisation)."""

    def __init__(self, base: Design, vector: DesignVector, specs: list[CaseSpec],
                 objective: Objective, needs_contact: bool) -> None:
        self.base = base
        self.vector = vector
        self.specs = specs
        self.objective = objective
        self.needs_contact = needs_contact
        blade = base.blade
        self._screens = [s.screen.resolve(blade.n_nodes) for s in specs]
        self._trib = tributary(blade.n_nodes, blade.ds)
        self._speeds = [abs(s.omega) * blade.radius for s in specs]
        self._mean_compression = base.load / (blade.foundation_stiffness * blade.length)
        self._solver_key: tuple[bytes, float] | None = None
        self._solver: _core.ContactSolver | None = None
        self._cache: tuple[bytes, Evaluation] | None = None
        self.evaluations = 0

    def solver(self, state: BladeState) -> _core.ContactSolver:
        """The core's solver for this state's EI and attachment (rebuilt when they change)."""
        key = (state.ei.tobytes(), state.attachment)
        if self._solver is None or key != self._solver_key:
            blade = self.vector.blade(state)
            check_resolution(blade)
            b = self.vector.base_blade
            self._solver = _core.ContactSolver(
                length=b.length, n_nodes=b.n_nodes, **core_ei(blade),
                connector_length=b.connector_length,
                connector_stiffness_factor=b.connector_stiffness_factor,
                foundation_stiffness=b.foundation_stiffness, attachment=state.attachment)
            self._solver_key = key
        return self._solver

    def contact(self, state: BladeState, k: int, solved: tuple[Any, ...]) -> Contact | None:
        """The :class:`wiperrs.Contact` of a solved case (for a user callable), else None."""
        if not self.needs_contact:
            return None
        force, pressure, deflection, gap, in_contact, iterations = solved
        return Contact(s=self.base.blade.s, force=force, pressure=pressure, initial_gap=gap,
                       deflection=deflection, in_contact=in_contact, iterations=int(iterations),
                       blade=self.vector.blade(state), screen=self.specs[k].screen,
                       load=state.load, attachment=state.attachment)

    def evaluate(self, values: FloatArray) -> Evaluation:
        """Every case at these SI values (cached for the last values)."""
        key = values.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        state = self.vector.state(values)
        solver = self.solver(state)
        m, size = len(self.specs), self.vector.size
        obj, obj_g = np.zeros(m), np.zeros((m, size))
        margin, margin_g = np.zeros(m), np.zeros((m, size))
        shown = np.zeros(m)
        for k, (kind, screen) in enumerate(self._screens):
            solved = solver.solve(precurvature=state.precurvature, screen_kind=kind,
                                  screen=screen, load=state.load)
            force, _, deflection, gap = solved[:4]
            case = Case(force=force, pressure=solved[1], tributary=self._trib,
                        speed=self._speeds[k], radius=self.base.blade.radius,
                        omega=self.specs[k].omega, lip=self.base.lip,
                        friction=self.base.friction, contact=self.contact(state, k, solved),
                        body=self.base.body,
                        # The connector follows the attachment being varied.
                        support=None if self.base.body is None
                        else support_extent(self.base.blade, state.attachment))
            value, dj_dn = self.objective(case)
            if not np.isfinite(value) or not np.all(np.isfinite(dj_dn)):
                raise InputError(f"the objective is not finite on case {self.specs[k].label}: "
                                 f"{value!r}")
            obj[k] = value
            shown[k] = self.objective.report(case)
            obj_g[k] = self.vector.chain(values, solver.gradient(dj_dn))
            margin[k], dks = smooth_min(-(deflection + gap) / self._mean_compression)
            grads = solver.gradient(np.zeros_like(force), dks / self._mean_compression)
            margin_g[k] = self.vector.chain(values, grads)
        self.evaluations += 1
        result = Evaluation(objective=obj, objective_grad=obj_g, margin=margin,
                            margin_grad=margin_g, reported=shown)
        self._cache = (key, result)
        return result

    def design(self, values: FloatArray) -> Design:
        """The base design with the blade, load and attachment of these SI values."""
        state = self.vector.state(values)
        return replace(self.base, blade=self.vector.blade(state), load=state.load,
                       attachment=state.attachment)


def smooth_min(x: FloatArray, rho: float = KS_SHARPNESS) -> tuple[float, FloatArray]:
    """The Kreisselmeier–Steinhauser smooth minimum ``-log(sum exp(-rho x)) / rho`` (<= the
    minimum) and its gradient (softmax weights)."""
    shifted = -rho * (x - x.min())
    w = np.exp(shifted)
    total = w.sum()
    return float(x.min() - np.log(total) / rho), w / total


def uniformity_weights(name: str, problem: "Problem", k: int) -> FloatArray | None:
    """The weights ``w_i`` whose product with the compression a uniformity term makes
    uniform: 1 for the pressure, ``mu(V_i)`` for the friction; None for other terms."""
    if name == "uniform-pressure":
        return np.ones(problem.base.blade.n_nodes)
    if name == "uniform-friction":
        return np.asarray(problem.base.friction.mu(problem._speeds[k]), dtype=np.float64)
    return None


def compression_residuals(problem: "Problem", values: FloatArray, k: int,
                          weights: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``r_i = (q_i - mean(q)) / q_ref`` with ``q_i = w_i d_i`` (``d`` the signed lip
    compression, smooth through lift-off, proportional to the pressure in contact) and
    ``q_ref = mean(w) F / (k_f L)`` (the compression of a uniform reaction; a fixed scale, as
    ``mean(q)`` is not: with the ends lifted off it nears zero), and its Jacobian with respect
    to the SI values: one adjoint solve per node in the core, with the factor of the solve. In full
    contact the force balance fixes the mean compression, so ``sum r^2`` is ``n CV(q)^2``
    to within the ratio of the two means."""
    state = problem.vector.state(values)
    solver = problem.solver(state)
    kind, screen = problem._screens[k]
    _, _, deflection, gap, _, _ = solver.solve(precurvature=state.precurvature,
                                               screen_kind=kind, screen=screen,
                                               load=state.load)
    q = -weights * (deflection + gap)
    dq = weights[:, None] * problem.vector.chain(values, solver.compression_jacobian())
    ref = float(weights.mean()) * problem._mean_compression
    return (q - q.mean()) / ref, (dq - dq.mean(axis=0)) / ref
