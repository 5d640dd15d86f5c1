"""Stability through a wipe cycle: :func:`through_wipe` and :class:`WipeStability`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .._common.types import FloatArray
from ..dynamics.body import OWN_BODY, Body, DesignBody, with_body
from ..errors import InputError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..contact.surface import Surface
    from ..design import Design
    from ..wipe.pattern import WipePattern

#: Samples of one wipe period used to read ``|omega|`` at each angle of each stroke.
_PERIOD_SAMPLES = 4001
#: Angles analysed by default.
DEFAULT_ANGLES = 61


def _angles_in_time(pattern: WipePattern, count: int) -> FloatArray:
    """``count`` angles of the outward stroke at equal steps of time: each stands for the
    same share of the wipe, and they gather near the reversals, where |omega| changes fast
    and chatter sets in."""
    t_out = pattern.outer_reversal_phase  # the time of the outer reversal (s)
    theta = np.asarray(pattern.theta(np.linspace(0.0, t_out, count)), dtype=np.float64)
    out: FloatArray = np.unique(theta)  # sorted, and a flat stretch of a table counted once
    return out


@dataclass(frozen=True, eq=False)
class WipeStability:
    """Growth rates of steady sliding at each angle of both strokes of a wipe.

    Attributes
    ----------
    theta
        Wipe angles (rad).
    omega
        ``|omega|`` at each angle on the outward and the return stroke (rad/s),
        shape (2, angles).
    growth_rate, frequency
        The rightmost modes' growth rates (1/s) and frequencies (Hz), shape
        (2, angles, modes): stroke, angle, mode (growth rate descending).
    regularised
        Where ``|omega|`` is so small that the heel slides below the friction law's
        regularised speed: the linearisation there describes the regularisation, not the
        blade (shape (2, angles)). Near a reversal steady sliding does not exist at all.
    """

    theta: FloatArray
    omega: FloatArray
    growth_rate: FloatArray
    frequency: FloatArray
    regularised: np.ndarray

    @property
    def max_growth_rate(self) -> FloatArray:
        """Largest growth rate at each stroke and angle (1/s), shape (2, angles)."""
        out: FloatArray = self.growth_rate[..., 0]
        return out

    @property
    def unstable_fraction(self) -> float:
        """Share of the (stroke, angle) points where steady sliding is unstable, counting only
        points outside the regularised regime."""
        ok = ~self.regularised
        return float(np.mean(self.max_growth_rate[ok] > 0.0)) if ok.any() else float("nan")

    def __repr__(self) -> str:
        return (f"WipeStability({self.theta.size} angles x 2 strokes, "
                f"{self.growth_rate.shape[-1]} modes; largest growth "
                f"{np.nanmax(self.max_growth_rate):.4g} 1/s; unstable at "
                f"{100 * self.unstable_fraction:.3g} % of the points; "
                f"{int(self.regularised.sum())} points regularised)")

    def plot(self) -> Figure:
        """Growth rate and frequency of the fastest-growing mode against the wipe angle, both
        strokes; the regularised stretches shaded."""
        from .._common.style import CASE_COLOURS, figure

        fig, (a1, a2) = figure(2, 1, height=5.5, sharex=True)
        deg = np.degrees(self.theta)
        strokes = (("outward stroke", CASE_COLOURS[0], "-"),
                   ("return stroke", CASE_COLOURS[2], "--"))
        for k, (name, colour, style) in enumerate(strokes):
            keep = ~self.regularised[k]  # not drawn where the linearisation means nothing
            growth = np.where(keep, self.max_growth_rate[k], np.nan)
            a1.plot(deg, growth, color=colour, ls=style, marker=".", ms=3, label=name)
            a2.plot(deg, np.where(keep, self.frequency[k, :, 0], np.nan), color=colour,
                    ls=style, marker=".", ms=3)
            for j in np.flatnonzero(self.regularised[k]):
                for ax in (a1, a2):
                    ax.axvspan(deg[j] - 0.4, deg[j] + 0.4, color="0.85", lw=0, zorder=0)
        a1.axhline(0.0, color="0.3", lw=0.8)
        a1.set_ylabel("largest growth rate (1/s)")
        a1.legend(fontsize="small")
        a1.set_title("Steady sliding through the wipe (grey: regularised friction at the heel)",
                     fontsize="medium")
        a2.set_ylabel("its frequency (Hz)")
        a2.set_xlabel("wipe angle (deg)")
        return fig


def _angles_on_arc(pattern: WipePattern, angles: Any) -> FloatArray:
    """Wipe angles given by value, each on the pattern's arc: ``|omega|`` is read off the
    strokes, which exist only there."""
    from ..contact.surface import _angles

    theta = _angles("angles", angles)
    off = np.flatnonzero((theta < pattern.start) | (theta > pattern.end))
    if off.size:
        i = int(off[0])
        raise InputError(f"angles[{i}] = {theta[i]:g} rad is invalid: allowed on the pattern's "
                         f"arc, {pattern.start:g} to {pattern.end:g} rad")
    return theta


def _omega_by_stroke(pattern: WipePattern, theta: FloatArray) -> FloatArray:
    """``|omega|`` at each angle of the outward and the return stroke."""
    t = np.linspace(0.0, pattern.period, _PERIOD_SAMPLES)
    th, om = np.asarray(pattern.theta(t)), np.asarray(pattern.omega(t))
    split = int(np.argmax(th))
    out = np.empty((2, theta.size))
    for k, sl in enumerate((slice(0, split + 1), slice(split, None))):
        a, w = th[sl], np.abs(om[sl])
        order = np.argsort(a)
        out[k] = np.interp(theta, a[order], w[order])
    return out


def through_wipe(design: Design, surface: Surface, pattern: WipePattern, *,
                 angles: Any = None, modes: int = 6,
                 body: Body | DesignBody | None = OWN_BODY) -> WipeStability:
    """Growth rate and frequency of the rightmost modes at each wipe angle of both strokes:
    the contact through the arc (:func:`wiperrs.contact_through_arc`) and ``|omega(theta)|``
    of the pattern on each stroke, analysed in one parallel core call.

    ``angles``: wipe angles (rad, on the pattern's arc), or how many to take at equal steps of
    time over the outward stroke (2 to :data:`wiperrs.wipe.pattern.MAX_ARC_ANGLES`; default
    :data:`DEFAULT_ANGLES`): each then stands for the same share of the wipe, and they gather
    near the reversals, where |omega| changes fast.
    ``body``: in place of the design's own (``None``: the paper's chain on a fixed base);
    left out, the design's (:func:`wiperrs.dynamics.body.with_body`).
    """
    design = with_body(design, body)
    from .._common.checks import integer_at_least
    from ..wipe.arc import contact_through_arc
    from ..wipe.pattern import MAX_ARC_ANGLES, WipePattern

    if not isinstance(pattern, WipePattern):
        raise InputError(f"pattern must be a wiperrs.WipePattern, got {type(pattern).__name__}")
    k = integer_at_least("modes", modes, 1, 4 * design.blade.n_nodes)
    if angles is None or (isinstance(angles, (int, np.integer)) and not isinstance(angles, bool)):
        count = DEFAULT_ANGLES if angles is None else integer_at_least("angles", angles, 2,
                                                                        MAX_ARC_ANGLES)
        grid: Any = _angles_in_time(pattern, count)
    else:
        grid = _angles_on_arc(pattern, angles)
    arc = contact_through_arc(design.blade, surface, grid, design.load, design.attachment)
    theta = np.asarray(arc.theta)
    omega = _omega_by_stroke(pattern, theta)
    b = design.blade
    forces = np.asarray(arc.force)
    cases = np.concatenate([forces, forces])
    outs = _core.sliding_stability_many(
        lips=[design.lip._spec()], frictions=[design.friction._spec()],
        node_lengths=np.array([b.ds]), radius=np.tile(b.radius, (cases.shape[0], 1)),
        omegas=omega.ravel(), normal_force=np.ascontiguousarray(cases), modes=k,
        bodies=None if design.body is None else [design.body._spec()],
        supports=None if design.body is None else [design.support()])
    growth = np.full((2 * theta.size, k), np.nan)
    freq = np.full((2 * theta.size, k), np.nan)
    for i, out in enumerate(outs):
        if isinstance(out, tuple):
            raise InputError(f"the analysis at angle {theta[i % theta.size]:.4g} rad failed: "
                             f"{out[0]}: {out[1]}")
        m = np.asarray(out.growth_rate).size
        growth[i, :m], freq[i, :m] = out.growth_rate, out.frequency
    slow = omega * b.heel_radius < design.friction.regularised_below
    return WipeStability(theta=theta, omega=omega, growth_rate=growth.reshape(2, -1, k),
                         frequency=freq.reshape(2, -1, k), regularised=slow)
