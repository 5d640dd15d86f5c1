"""The Hopf onset of stick–slip: :func:`onset`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .._common.checks import finite, positive
from ..dynamics.body import OWN_BODY, Body, DesignBody, with_body
from ..errors import ConvergenceError, InputError
from .analyse import analyse

if TYPE_CHECKING:
    from ..design import Design


def onset(base: Design, parameter: str, bounds: Sequence[float], *, tol: float = 1e-6,
          body: Body | DesignBody | None = OWN_BODY) -> float:
    """The value of one design parameter at which steady sliding loses stability: where the
    rightmost eigenvalue crosses ``sigma = 0`` (a Hopf bifurcation: stick–slip sets in).

    ``bounds = (lo, hi)`` must bracket the crossing (the largest growth rate has opposite
    signs at the two ends); the root is then found by Brent's method (SciPy) to ``tol``
    (absolute, in the parameter's unit). ``parameter`` is any dotted name of
    :meth:`wiperrs.Design.replace`; the contact is solved again for each value unless the
    parameter is ``"omega"`` (the speed does not change the contact).
    ``body``: in place of the design's own (``None``: the paper's chain on a fixed base);
    left out, the design's (:func:`wiperrs.dynamics.body.with_body`).

    Raises
    ------
    InputError
        A bad parameter or bracket (either end out of the parameter's range), or a bracket
        without a crossing (the message gives the growth rates at both ends).
    ConvergenceError
        Brent's method did not meet ``tol`` within its step budget (four times the bisection
        count ``log2((hi - lo) / tol)``, at least 200).

    Examples
    --------
    >>> import wiperrs
    >>> w = wiperrs.chatter.onset(wiperrs.Design.paper_chain(), "omega", (0.5, 3.0), tol=1e-4)
    >>> 1.0 < w < 2.5       # below this wiping speed the heel's chatter grows
    True
    """
    base = with_body(base, body)
    from scipy.optimize import brentq

    from ..contact.solve import solve_contact

    if not isinstance(parameter, str):
        raise InputError(f"parameter must be a dotted design name, got {parameter!r}")
    try:
        lo, hi = (finite("bounds", b) for b in bounds)
    except (TypeError, ValueError):
        raise InputError(f"bounds must be two numbers (lo, hi), got {bounds!r}") from None
    if not lo < hi:
        raise InputError(f"bounds = ({lo}, {hi}) is invalid: allowed lo < hi")
    if not math.isfinite(hi - lo):
        raise InputError(f"bounds = ({lo:g}, {hi:g}) is invalid: hi - lo is beyond the float "
                         "range")
    tol = positive("tol", tol)
    if not tol < 0.5 * (hi - lo):
        # A tolerance as wide as the bracket locates nothing: brentq would return an end.
        raise InputError(f"tol = {tol:g} is invalid: allowed 0 < tol < (hi - lo) / 2 = "
                         f"{0.5 * (hi - lo):g} (the bracket's half-width, in the parameter's "
                         "unit)")
    for end in (lo, hi):  # a bad name or value is refused here, naming the valid ones
        base.replace(parameter, end)
    contact = (solve_contact(base.blade, base.screen, base.load, base.attachment)
               if parameter in ("omega", "run.omega") else None)

    def growth(value: float) -> float:
        d = base.replace(parameter, value)
        return analyse(d, contact=contact, modes=1).max_growth_rate

    g_lo, g_hi = growth(lo), growth(hi)
    if g_lo == 0.0:
        return lo
    if g_hi == 0.0:
        return hi
    if (g_lo > 0.0) == (g_hi > 0.0):
        raise InputError(f"{parameter} in [{lo}, {hi}] brackets no onset: the largest growth "
                         f"rate is {g_lo:.6g} 1/s at {lo} and {g_hi:.6g} 1/s at {hi} (both "
                         f"{'unstable' if g_lo > 0 else 'stable'}); widen the bounds")
    # Brent's method never needs many more steps than bisection, log2((hi - lo) / tol): a
    # wide bracket at a fine tolerance takes more than the 200 of a narrow one.
    steps = max(200, 4 * math.ceil(math.log2(hi - lo) - math.log2(tol)))
    try:
        root: Any = brentq(growth, lo, hi, xtol=tol, rtol=8.9e-16, maxiter=steps)
    except RuntimeError as exc:  # SciPy's "Failed to converge after ... iterations"
        raise ConvergenceError(f"the onset of {parameter} in [{lo:g}, {hi:g}] was not found "
                               f"to tol = {tol:g} in {steps} steps ({exc})") from None
    return float(root)
