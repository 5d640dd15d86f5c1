"""Objectives of a contact solution and their derivatives with respect to the nodal forces.

Each term maps one solved case (the forces on one screen, at the wipe's speeds there) to a
number and its gradient ``dJ/dN`` per node, which the core's adjoint turns into gradients of
the design. The uniformity terms are the square of a coefficient of variation: the square is
smooth where the CV reaches zero (the CV itself has a kink there, which stalls a quasi-Newton
optimiser short of an exactly uniform profile); results report the CV.
"""

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._common.types import FloatArray
from ..chatter.analyse import analyse_forces
from ..dynamics.body import Body
from ..dynamics.friction import FrictionLaw
from ..dynamics.lip import Lip
from ..errors import InputError

#: The objectives by name.
OBJECTIVES = ("uniform-pressure", "uniform-friction", "min-growth")
#: Rightmost eigenvalues the growth-rate objective computes (the fast path of
#: :func:`wiperrs.chatter.analyse_forces`); the largest growth rate is the first.
GROWTH_MODES = 6
#: Relative step of the central differences that give a user callable's dJ/dN.
CALLABLE_STEP = 1e-6


@dataclass(frozen=True)
class Case:
    """One solved case as the objectives see it: forces (N) and line pressures (N/m) per
    node, the nodes' tributary lengths (m), their slip speeds (m/s) and the lip and law."""

    force: FloatArray
    pressure: FloatArray
    tributary: FloatArray
    speed: FloatArray
    radius: FloatArray
    omega: float
    lip: Lip
    friction: FrictionLaw
    contact: Any  # the Contact handed to a user callable (built only when one is used)
    body: Body | None = None  # the body carrying the lip (None: the paper's chain)
    support: tuple[float, float] | None = None  # where the arm holds it (m from the heel)


def cv_squared(q: FloatArray) -> tuple[float, FloatArray]:
    """``(std q / mean q)^2`` and its gradient with respect to ``q``."""
    n = q.size
    m = float(q.mean())
    if m <= 0.0:
        raise InputError("the blade carries no load on some screen (mean force 0): no "
                         "uniformity can be measured")
    var = float(np.mean((q - m) ** 2))
    grad = 2.0 / (n * m * m) * (q - m - var / m)
    return var / (m * m), grad


def uniform_pressure(case: Case) -> tuple[float, FloatArray]:
    """CV^2 of the lip's line pressure ``N_i / w_i`` (N/m)."""
    value, dq = cv_squared(case.force / case.tributary)
    return value, dq / case.tributary


def friction_line_load(case: Case) -> FloatArray:
    """The friction force per unit length ``mu(V_i) N_i / w_i`` (N/m) at the case's speeds."""
    return np.asarray(case.friction.mu(case.speed)) * case.force / case.tributary


def uniform_friction(case: Case) -> tuple[float, FloatArray]:
    """CV^2 of the friction force per unit length ``mu(V_i) N_i / w_i`` (N/m): what the
    paper names as the design aim (uniform friction, not uniform load)."""
    mu = np.asarray(case.friction.mu(case.speed))
    value, dq = cv_squared(mu * case.force / case.tributary)
    return value, dq * mu / case.tributary


def max_growth(case: Case) -> tuple[float, FloatArray]:
    """The largest chatter growth rate (1/s) of steady sliding on these forces, and its
    derivative by the eigenvalue's sensitivity.

    The linearised chain ``(lambda^2 M + lambda C(N) + K) v = 0`` has symmetric ``M, K`` and
    ``C = C_lip + diag(mu'(V_i) N_i)``, so its left eigenvector is ``v`` itself (transposed,
    not conjugated) and ``d lambda / dN_i = -lambda mu'_i v_i^2 / (v^T (2 lambda M + C) v)``.
    """
    st = analyse_forces(case.force, case.radius, case.omega, lip=case.lip,
                        friction=case.friction, node_length=float(case.tributary.max()),
                        modes=GROWTH_MODES, body=case.body, support=case.support)
    assert st.mode_shapes is not None
    if case.body is not None:
        return float(st.growth_rate[0]), _two_layer_growth_gradient(case, st)
    lam = complex(st.growth_rate[0], 2.0 * np.pi * st.frequency[0])
    v = st.mode_shapes[0]
    ds = float(case.tributary.max())
    mass = case.lip.mass * ds
    lap_v = np.empty_like(v)  # the free-ended Laplacian of the coupling, applied to v
    lap_v[1:-1] = 2.0 * v[1:-1] - v[:-2] - v[2:]
    lap_v[0] = v[0] - v[1]
    lap_v[-1] = v[-1] - v[-2]
    slope = np.asarray(case.friction.slope(case.speed))
    damp_v = (case.lip.damping * ds + slope * case.force) * v \
        + case.lip.coupling_damping / ds * lap_v
    denom = 2.0 * lam * mass * np.dot(v, v) + np.dot(v, damp_v)
    dlam = -lam * slope * v * v / denom
    return float(st.growth_rate[0]), np.asarray(dlam.real, dtype=np.float64)


def support_shares(n: int, ds: float, support: tuple[float, float]) -> FloatArray:
    """The arm's share of each node: the fraction of the connector ``support`` its cell
    (``ds`` wide, cut to the blade) covers (the issue's discretisation, as the core's)."""
    if n == 1:
        return np.ones(1)
    s = np.arange(n) * ds
    length = ds * (n - 1)
    lo = np.maximum(np.maximum(s - 0.5 * ds, 0.0), support[0])
    hi = np.minimum(np.minimum(s + 0.5 * ds, length), min(support[1], length))
    return np.asarray(np.maximum(hi - lo, 0.0) / (min(support[1], length) - support[0]))


def _two_layer_growth_gradient(case: Case, st: Any) -> FloatArray:
    """``d growth / d N_i`` of the two-layer blade's rightmost mode: as the chain's, with
    ``z = (x, y)`` both layers' shape and ``M, C`` of both layers: the lip's nodes ``ds`` long
    (the paper chain's), the body's trapezoid weights ``w`` (as the core's model)."""
    assert case.body is not None and case.support is not None
    assert st.body_mode_shapes is not None
    lam = complex(st.growth_rate[0], 2.0 * np.pi * st.frequency[0])
    x, y = st.mode_shapes[0], st.body_mode_shapes[0]
    w = case.tributary
    ds = float(w.max())
    a = support_shares(w.size, ds, case.support)
    b, lip = case.body, case.lip
    lap_x = np.empty_like(x)
    lap_x[1:-1] = 2.0 * x[1:-1] - x[:-2] - x[2:]
    lap_x[0], lap_x[-1] = x[0] - x[1], x[-1] - x[-2]
    if x.size == 1:
        lap_x[0] = 0.0
    slope = np.asarray(case.friction.slope(case.speed))
    tie_c = lip.damping * ds
    z_m = lip.mass * ds * np.dot(x, x) + np.dot((b.mass * w + b.arm_mass * a) * y, y)
    z_c = (np.dot((tie_c + slope * case.force) * x, x)
           + lip.coupling_damping / ds * np.dot(lap_x, x) - 2.0 * np.dot(tie_c * x, y)
           + np.dot((b.damping * w + b.support_damping * a + tie_c) * y, y))
    dlam = -lam * slope * x * x / (2.0 * lam * z_m + z_c)
    return np.asarray(dlam.real, dtype=np.float64)


NAMED: dict[str, Callable[[Case], tuple[float, FloatArray]]] = {
    "uniform-pressure": uniform_pressure,
    "uniform-friction": uniform_friction,
    "min-growth": max_growth,
}


def reported(name: str, value: float) -> float:
    """The value a report shows for a term: the CV for uniformity terms (their internal
    value is its square), the growth rate itself otherwise."""
    return float(np.sqrt(max(value, 0.0))) if name.startswith("uniform") else value


@dataclass(frozen=True)
class Objective:
    """A weighted sum of named terms and user callables."""

    terms: tuple[tuple[str, float, Callable[[Case], tuple[float, FloatArray]]], ...]

    @property
    def label(self) -> str:
        """How a report names it."""
        return " + ".join(name if w == 1.0 else f"{w:g} {name}" for name, w, _ in self.terms)

    def __call__(self, case: Case) -> tuple[float, FloatArray]:
        total, grad = 0.0, np.zeros_like(case.force)
        for _, weight, term in self.terms:
            value, g = term(case)
            total += weight * value
            grad += weight * g
        return total, grad

    def report(self, case: Case) -> float:
        """The objective as a report shows it (CVs, not their squares, for one named term)."""
        value, _ = self(case)
        if len(self.terms) == 1 and self.terms[0][0] in NAMED:
            return reported(self.terms[0][0], value)
        return value


def user_term(fn: Callable[..., Any]) -> Callable[[Case], tuple[float, FloatArray]]:
    """A callable of the :class:`wiperrs.Contact` as a term: it returns J, or ``(J, dJ/dN)``
    for an exact gradient; else dJ/dN comes from central differences of the nodal forces
    (and the pressures with them)."""

    def call(contact: Any) -> tuple[float, FloatArray | None]:
        out = fn(contact)
        grad = None
        if isinstance(out, tuple):
            out, grad = out
            grad = np.asarray(grad, dtype=np.float64)
            if grad.shape != contact.force.shape or not np.all(np.isfinite(grad)):
                raise InputError(f"objective callable {fn!r}: its gradient must be "
                                 f"{contact.force.size} finite values (dJ/dN per node)")
        try:
            value = float(out)
        except (TypeError, ValueError):
            raise InputError(f"objective callable {fn!r} returned {out!r}: allowed a finite "
                             "number, or (number, dJ/dN per node)") from None
        if not np.isfinite(value):
            raise InputError(f"objective callable {fn!r} returned {value!r}: allowed a finite "
                             "number")
        return value, grad

    def term(case: Case) -> tuple[float, FloatArray]:
        from dataclasses import replace

        base = case.contact
        value, grad = call(base)
        if grad is not None:
            return value, grad
        grad = np.zeros_like(case.force)
        for i in range(case.force.size):
            h = CALLABLE_STEP * max(float(np.max(case.force)), 1e-12)
            sides = []
            for sign in (1.0, -1.0):
                f = base.force.copy()
                f[i] += sign * h
                p = base.pressure.copy()
                p[i] += sign * h / case.tributary[i]
                sides.append(call(replace(base, force=f, pressure=p))[0])
            grad[i] = (sides[0] - sides[1]) / (2.0 * h)
        return value, grad

    return term


def check_objective(objective: Any) -> Objective:
    """A name, a callable, or a mapping of names/callables to weights, as an
    :class:`Objective`."""
    def one(item: Any, weight: float) -> tuple[str, float, Callable[[Case], Any]]:
        if isinstance(item, str):
            if item not in NAMED:
                raise InputError(f"objective {item!r} is unknown: allowed "
                                 f"{', '.join(OBJECTIVES)}, a callable of the contact, or a "
                                 "mapping of these to weights")
            return item, weight, NAMED[item]
        if callable(item):
            return getattr(item, "__name__", "callable"), weight, user_term(item)
        raise InputError(f"objective = {item!r} is invalid: allowed {', '.join(OBJECTIVES)}, "
                         "a callable of the contact, or a mapping of these to weights")

    if isinstance(objective, Mapping):
        if not objective:
            raise InputError("objective: an empty mapping names no term")
        terms = []
        for item, weight in objective.items():
            w = float(weight)
            if not np.isfinite(w) or w <= 0.0:
                raise InputError(f"objective weight of {item!r} = {weight!r} is invalid: "
                                 "allowed a finite number > 0")
            terms.append(one(item, w))
        return Objective(terms=tuple(terms))
    return Objective(terms=(one(objective, 1.0),))
