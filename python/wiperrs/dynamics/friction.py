"""Friction laws ``mu(v)`` of the slip velocity (odd, smooth), evaluated by the Rust core.

``law.mu(v)`` runs the same vector kernels as :func:`wiperrs.simulate`, so the friction a
simulation applies is exactly the one you plot.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, fields
from typing import Any, ClassVar, overload

import numpy as np
from numpy.typing import ArrayLike

from .. import _core, reference
from .._common.checks import in_range, real_array
from .._common.types import FloatArray
from ..errors import InputError

# Physically meaningful ranges of the laws' parameters. Outside them the numbers describe no
# contact, and the core's kernels (tanh, exp of v / v_reg) lose their arithmetic: a 5e-324
# m/s regularisation speed gives mu(0) = NaN, a 1e308 coefficient infinite friction.
#: Friction coefficients (g1, g4, mu_s, mu_c): wet rubber on glass is about 0.1, dry 1–2.
COEFFICIENT_RANGE = (0.0, 10.0)
#: Rates of the tanh terms (g2, g3, g5, s/m): 1e6 makes a transition over a micrometre per
#: second.
RATE_RANGE = (0.0, 1e6)
#: Viscous slopes (g6, viscous, s/m): wiping speeds stay below 3 m/s.
VISCOUS_RANGE = (0.0, 1e3)
#: Speeds (v_reg, v_s, m/s): a nanometre per second is far below any slip that matters.
SPEED_RANGE = (1e-9, 1e3)
#: The Stribeck exponent delta (2 Gaussian, 1 exponential).
EXPONENT_RANGE = (1e-3, 1e3)


def _set(law: Any, name: str, bounds: tuple[float, float], unit: str = "") -> None:
    object.__setattr__(law, name, in_range(name, getattr(law, name), *bounds, unit))


#: The core's value of each live law (equal laws share one).
_SPECS: weakref.WeakKeyDictionary[Any, _core.FrictionSpec] = weakref.WeakKeyDictionary()


class _Law:
    """Shared behaviour of the friction laws (a frozen dataclass of floats)."""

    _kind: ClassVar[str]

    def _params(self) -> FloatArray:
        """The parameters in field order (the core's order)."""
        return np.array([getattr(self, f.name) for f in fields(self)],  # type: ignore[arg-type]
                        dtype=np.float64)

    def _spec(self) -> _core.FrictionSpec:
        """The law as the core's one structured value, built once per (immutable) law and kept
        beside it (not in it: a law stays picklable for executors)."""
        spec = _SPECS.get(self)
        if spec is None:
            spec = _core.FrictionSpec(kind=self._kind, params=[float(p) for p in self._params()])
            _SPECS[self] = spec
        return spec

    def _checked_v(self, v: ArrayLike) -> tuple[np.ndarray, FloatArray, np.ndarray]:
        """``(array, flat finite copy, where infinite)`` of slip velocities, refusing NaN."""
        arr = real_array("v", v)
        flat = np.ascontiguousarray(arr.ravel())
        nan = np.flatnonzero(np.isnan(flat))
        if nan.size:
            where = "v" if arr.ndim == 0 else f"v[{nan[0]}]"
            raise InputError(f"{where} = nan is invalid: allowed real slip velocities (m/s; "
                             "±inf give the limits)")
        infinite = np.isinf(flat)
        # The kernels' arithmetic gives 0 * inf = NaN for a law without a viscous term: the
        # limits are taken by the caller instead, and the kernel sees a harmless 0.
        finite_v = np.where(infinite, 0.0, flat) if infinite.any() else flat
        return arr, np.ascontiguousarray(finite_v), infinite

    @overload
    def mu(self, v: float) -> float: ...
    @overload
    def mu(self, v: ArrayLike) -> FloatArray | float: ...
    def mu(self, v: ArrayLike) -> FloatArray | float:
        """Friction coefficient at slip velocity ``v`` (m/s, conveyor minus lip); a float for a
        scalar, else an array of the same shape. ``v = ±inf`` gives the limit
        ``±mu(inf)`` (see :meth:`mu_at_infinity`); NaN, None, complex, bool or masked input
        is an :class:`InputError`."""
        arr, finite_v, infinite = self._checked_v(v)
        out = self._spec().mu(finite_v)
        if infinite.any():
            out[infinite] = np.sign(arr.ravel()[infinite]) * self.mu_at_infinity()
        if arr.ndim == 0:
            return float(out[0])
        res: FloatArray = out.reshape(arr.shape)
        return res

    @overload
    def slope(self, v: float) -> float: ...
    @overload
    def slope(self, v: ArrayLike) -> FloatArray | float: ...
    def slope(self, v: ArrayLike) -> FloatArray | float:
        """The exact slope ``mu'(v)`` (s/m) at slip velocity ``v`` (m/s), from the law's
        formula (no finite differences); a float for a scalar, else an array of the same
        shape. The friction force ``mu(V - x') N`` adds ``mu'(V) N`` to a node's damping,
        so a negative slope is a negative damper. At ``v = ±inf`` the slope of the viscous
        term remains."""
        arr, finite_v, infinite = self._checked_v(v)
        out = self._spec().slope(finite_v)
        if infinite.any():
            out[infinite] = self._viscous_slope()
        if arr.ndim == 0:
            return float(out[0])
        res: FloatArray = out.reshape(arr.shape)
        return res

    def _viscous_slope(self) -> float:
        """The slope far from zero (the viscous coefficient, 0 without one)."""
        return 0.0

    @property
    def regularised_below(self) -> float:
        """Slip speed (m/s) below which ``mu'(v)`` is set by the law's regularisation of the
        sign at ``v = 0`` rather than by its physics (the Makkar law: below its static peak;
        Coulomb and exponential Stribeck: below 3 ``v_reg``). A stability analysis at such a
        speed depends on that regularisation and says so."""
        return float(self._spec().regularised_below)

    def mu_at_infinity(self) -> float:
        """The limit of ``mu(v)`` as ``v -> +inf`` (``-`` that at ``-inf``: the laws are odd);
        ``inf`` for a law with a viscous term."""
        raise NotImplementedError  # pragma: no cover - every law defines it

    def slope_bounds(self) -> tuple[float, float]:
        """Rigorous bounds ``(lo, hi)`` of ``mu'(v)`` over all ``v`` (used by the RK4
        stability guard: the friction force adds ``mu'(v) N`` to a node's damping)."""
        lo, hi = self._spec().slope_bounds()
        return float(lo), float(hi)


@dataclass(frozen=True)
class Stribeck(_Law):
    """Makkar et al. (2005) friction law, continuously differentiable and odd:

    ``mu(v) = g1 (tanh(g2 v) - tanh(g3 v)) + g4 tanh(g5 v) + g6 v``, each ``g >= 0``.

    The static value is about ``g1 + g4``; ``g1`` with ``g2 > g3`` makes the Stribeck peak,
    ``g4`` the Coulomb level, ``g6`` the viscous rise.
    """

    g1: float
    g2: float
    g3: float
    g4: float
    g5: float
    g6: float

    _kind: ClassVar[str] = "makkar"

    def __post_init__(self) -> None:
        for name, bounds, unit in (("g1", COEFFICIENT_RANGE, ""), ("g2", RATE_RANGE, "s/m"),
                                   ("g3", RATE_RANGE, "s/m"), ("g4", COEFFICIENT_RANGE, ""),
                                   ("g5", RATE_RANGE, "s/m"), ("g6", VISCOUS_RANGE, "s/m")):
            _set(self, name, bounds, unit)

    def mu_at_infinity(self) -> float:
        """``g6 v`` grows without bound when ``g6 > 0``; else each tanh tends to the sign of
        its rate: ``g1 (sgn g2 - sgn g3) + g4 sgn g5``."""
        if self.g6 > 0.0:
            return math.inf
        return self.g1 * (float(self.g2 > 0) - float(self.g3 > 0)) + self.g4 * float(self.g5 > 0)

    def _viscous_slope(self) -> float:
        return float(self.g6)

    @classmethod
    def reference(cls) -> Stribeck:
        """The reference coefficients (0.25, 100, 10, 0.1, 100, 0.01): the form of Makkar et al.
        (2005) with the numbers of the MathWorks friction-identification example (synthetic
        data, not a wiper measurement). mu ≈ 0.29 at its peak near 0.02 m/s, falling to its
        minimum 0.104 near 0.35 m/s (the wet wiper level mu ≈ 0.1 of SAE 2023-01-0602), rising
        slowly after. See :mod:`wiperrs.reference`."""
        return cls(*reference.MAKKAR)


@dataclass(frozen=True)
class Coulomb(_Law):
    """Regularised Coulomb friction ``mu(v) = mu_c tanh(v / v_reg)``.

    Attributes
    ----------
    mu_c
        Coulomb coefficient, >= 0.
    v_reg
        Regularisation speed (m/s), > 0: the slope at zero slip is ``mu_c / v_reg``.
    """

    mu_c: float
    v_reg: float = 1e-3

    _kind: ClassVar[str] = "coulomb"

    def __post_init__(self) -> None:
        _set(self, "mu_c", COEFFICIENT_RANGE)
        _set(self, "v_reg", SPEED_RANGE, "m/s")

    def mu_at_infinity(self) -> float:
        """``mu_c``."""
        return self.mu_c


@dataclass(frozen=True)
class ExponentialStribeck(_Law):
    """Exponential Stribeck friction with a smooth sign:

    ``mu(v) = (mu_c + (mu_s - mu_c) exp(-(|v| / v_s)^delta)) tanh(v / v_reg) + viscous v``.

    Attributes
    ----------
    mu_s, mu_c
        Static and Coulomb (kinetic) coefficients, >= 0.
    v_s
        Stribeck speed (m/s), > 0.
    delta
        Stribeck exponent, > 0 (2 is Gaussian, 1 exponential).
    viscous
        Viscous coefficient (s/m), >= 0.
    v_reg
        Smooth-sign regularisation speed (m/s), > 0.
    """

    mu_s: float
    mu_c: float
    v_s: float
    delta: float = 2.0
    viscous: float = 0.0
    v_reg: float = 1e-3

    _kind: ClassVar[str] = "exponential_stribeck"

    def __post_init__(self) -> None:
        _set(self, "mu_s", COEFFICIENT_RANGE)
        _set(self, "mu_c", COEFFICIENT_RANGE)
        _set(self, "v_s", SPEED_RANGE, "m/s")
        _set(self, "delta", EXPONENT_RANGE)
        _set(self, "viscous", VISCOUS_RANGE, "s/m")
        _set(self, "v_reg", SPEED_RANGE, "m/s")

    def mu_at_infinity(self) -> float:
        """``mu_c`` (the Stribeck term decays), or ``inf`` with a viscous term."""
        return math.inf if self.viscous > 0.0 else self.mu_c

    def _viscous_slope(self) -> float:
        return float(self.viscous)


#: Any friction law accepted by :func:`wiperrs.simulate`.
FrictionLaw = Stribeck | Coulomb | ExponentialStribeck
"""Any friction law accepted by :func:`wiperrs.simulate`, :class:`wiperrs.Design` and
:mod:`wiperrs.chatter`: :class:`Stribeck` (Makkar's smooth law, the paper's),
:class:`Coulomb` (regularised) or :class:`ExponentialStribeck`. Each gives ``mu(slip)`` and
its slope; a design file names it with ``[friction] law = ...``."""

#: The friction laws by their name in a design file (``[friction] law = ...``).
LAWS: dict[str, type[Stribeck] | type[Coulomb] | type[ExponentialStribeck]] = {
    "stribeck": Stribeck,
    "coulomb": Coulomb,
    "exponential_stribeck": ExponentialStribeck,
}
#: Other names accepted for a law: the Makkar law is the package's ``Stribeck``.
ALIASES = {"makkar": "stribeck"}


def law_class(name: Any, *, where: str = "") -> type[Stribeck] | type[Coulomb] | type[
        ExponentialStribeck]:
    """The law class named ``name`` (one of :data:`LAWS` or an alias)."""
    key = ALIASES.get(name, name) if isinstance(name, str) else None
    if key not in LAWS:
        raise InputError(f"{where}law = {name!r} is invalid: allowed "
                         f"{', '.join(repr(n) for n in LAWS)}")
    return LAWS[key]


def law_name(law: FrictionLaw) -> str:
    """The design-file name of a law (the key of :data:`LAWS`)."""
    return next(name for name, cls in LAWS.items() if type(law) is cls)


def check_law(friction: Any, name: str = "friction") -> FrictionLaw:
    """``friction`` if it is one of the package's laws, else an :class:`InputError`."""
    if not isinstance(friction, (Stribeck, Coulomb, ExponentialStribeck)):
        raise InputError(f"{name} must be a wiperrs.Stribeck, Coulomb or ExponentialStribeck "
                         f"(a friction law), got {type(friction).__name__}")
    return friction
