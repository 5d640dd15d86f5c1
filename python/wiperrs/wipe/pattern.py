"""Wipe kinematics: the wipe angle ``theta(t)`` and speed ``omega(t)`` through whole cycles.

A cycle is an outward stroke from the inner reversal (``theta = start``, where the blade
parks) to the outer one (``theta = start + arc``) and the return stroke. The blade reverses
(``omega = 0``, changing sign) at both ends of the arc; ``omega > 0`` on the outward stroke.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._common.checks import finite, integer_at_least, positive, real_array
from .._common.types import FloatArray
from ..errors import InputError

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["WipePattern"]

#: Relative tolerance on a motion table's end time against the period ``60/cycles_per_minute``
#: and on its angle range against ``arc``.
TABLE_RTOL = 1e-9
#: Most wipe angles of a grid over the arc (one contact solve each): 1e5 angles over 90
#: degrees are 16 microradians apart, a 12 micrometre step at the tip of a 0.77 m arm, far
#: finer than the contact varies.
MAX_ARC_ANGLES = 100_000
#: Smallest wipe arc (rad): 0.6 degrees, 8 mm at the tip of a 0.77 m arm; wipers sweep
#: 80-110 degrees. Below it the grid's angles would not be distinct in floating point.
MIN_ARC = 0.01


def _pchip_slopes(t: FloatArray, y: FloatArray) -> FloatArray:
    """Fritsch–Carlson (PCHIP) knot slopes of a periodic table (``y[-1] == y[0]``).

    The slope is zero at every local extremum of the data (so the curve never overshoots the
    table's range) and the weighted harmonic mean of the neighbouring secants elsewhere; the
    first and last knots (the same point of the cycle) share the slope computed across the
    wrap.
    """
    h = np.diff(t)
    delta = np.diff(y) / h
    m = t.size
    slopes = np.zeros(m)
    # Knot k (1 <= k <= m-2) sits between secants k-1 and k; knot 0 = knot m-1 between the
    # last secant and the first.
    for k in range(m - 1):
        if k == 0:
            d0, d1, h0, h1 = delta[-1], delta[0], h[-1], h[0]
        else:
            d0, d1, h0, h1 = delta[k - 1], delta[k], h[k - 1], h[k]
        if d0 * d1 <= 0.0:
            slopes[k] = 0.0
        else:
            w1, w2 = 2.0 * h1 + h0, h1 + 2.0 * h0
            slopes[k] = (w1 + w2) / (w1 / d0 + w2 / d1)
    slopes[-1] = slopes[0]
    return slopes


@dataclass(frozen=True, eq=False)
class WipePattern:
    """How the wiper sweeps: arc, rate and the shape of the motion.

    Parameters
    ----------
    arc
        Wiped angle between the two reversals (rad), from :data:`MIN_ARC` (0.01) up to
        ``2 pi`` (excluded); 80–110 degrees is usual (an estimate; see
        :mod:`wiperrs.reference`).
    cycles_per_minute
        Wipe cycles (out and back) per minute, > 0; 37–60 is usual. The wipe's peak speed
        (``pi arc f`` for the sinusoid) must be within
        :data:`wiperrs.dynamics.simulate.MAX_OMEGA` (50 rad/s).
    motion
        ``"sinusoidal"``: ``theta = start + arc (1 - cos(2 pi t / T)) / 2`` (``T`` the
        period), a crank-driven linkage's motion to first order. Or a table of
        ``(t, theta)`` rows over one cycle, shape ``(m, 2)``: ``t`` strictly increasing from
        0 to ``T = 60 / cycles_per_minute``; ``theta`` measured from the inner reversal,
        starting and ending at 0, rising strictly to ``arc`` and falling strictly back (one
        outward and one return stroke). Between rows it is interpolated by a periodic
        monotone cubic (PCHIP), so ``omega`` is continuous, vanishes exactly at the two
        reversals and never overshoots the arc.
    start
        Wipe angle of the inner reversal (rad, -2 pi to 2 pi): the blade is there at
        ``t = 0``, at rest.
    """

    arc: float
    cycles_per_minute: float
    motion: Literal["sinusoidal"] | Any = "sinusoidal"
    start: float = 0.0
    _table: tuple[FloatArray, FloatArray, FloatArray] | None = field(
        init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        arc = finite("arc", self.arc)
        if not MIN_ARC <= arc < 2.0 * math.pi:
            raise InputError(f"arc = {arc:g} is invalid: allowed {MIN_ARC:g} to 2 pi rad "
                             "(2 pi excluded)")
        object.__setattr__(self, "arc", arc)
        object.__setattr__(self, "cycles_per_minute",
                           positive("cycles_per_minute", self.cycles_per_minute))
        start = finite("start", self.start)
        if abs(start) > 2.0 * math.pi:
            raise InputError(f"start = {start:g} is invalid: allowed -2 pi to 2 pi rad (a wipe "
                             "angle about the spindle)")
        object.__setattr__(self, "start", start)
        if isinstance(self.motion, str):
            if self.motion != "sinusoidal":
                raise InputError(
                    f"motion = {self.motion!r} is invalid: allowed 'sinusoidal' or a table of "
                    "(t, theta) rows over one cycle"
                )
            object.__setattr__(self, "_table", None)
        else:
            table = self._check_table(self.motion)
            table.setflags(write=False)
            object.__setattr__(self, "motion", table)
            slopes = _pchip_slopes(table[:, 0], table[:, 1])
            slopes.setflags(write=False)
            object.__setattr__(self, "_table", (table[:, 0].copy(), table[:, 1].copy(), slopes))
        self._check_speed()

    def _check_speed(self) -> None:
        """The peak wiping speed within :data:`~wiperrs.dynamics.simulate.MAX_OMEGA`: a faster
        pattern is no wiper (1e30 cycles/min would run a wipe period far below any step)."""
        from ..dynamics.simulate import MAX_OMEGA

        if self._table is None:
            peak = math.pi * self.arc * self.frequency
        else:
            t = np.linspace(0.0, self.period, 4001)
            peak = max(float(np.max(np.abs(self.omega(t)))),
                       float(np.max(np.abs(self._table[2]))))
        if not peak <= MAX_OMEGA:
            raise InputError(
                f"cycles_per_minute = {self.cycles_per_minute:g} is invalid with arc = "
                f"{self.arc:.4g} rad: the wipe peaks at {peak:.4g} rad/s, allowed at most "
                f"{MAX_OMEGA:g} rad/s")

    def _check_table(self, motion: Any) -> FloatArray:
        table = real_array("motion", motion)  # refuses a masked table, as every array
        if table.ndim != 2 or table.shape[1] != 2 or table.shape[0] < 3:
            raise InputError(
                f"motion table must have shape (m, 2) with m >= 3 rows of (t, theta), got "
                f"{table.shape}"
            )
        bad = np.argwhere(~np.isfinite(table))
        if bad.size:
            i, j = (int(k) for k in bad[0])
            raise InputError(f"motion[{i}, {j}] = {table[i, j]} is invalid: allowed finite values")
        t, th = table[:, 0], table[:, 1]
        period = self.period
        if t[0] != 0.0:
            raise InputError(f"motion table: t[0] = {t[0]} is invalid: the cycle starts at t = 0")
        step = np.diff(t)
        if np.any(step <= 0.0):
            i = int(np.flatnonzero(step <= 0.0)[0]) + 1
            raise InputError(
                f"motion table: t[{i}] = {t[i]} is invalid: times must increase strictly "
                f"(previous {t[i - 1]})"
            )
        if abs(t[-1] - period) > TABLE_RTOL * period:
            raise InputError(
                f"motion table: t[-1] = {t[-1]} is invalid: the table spans one cycle, "
                f"60 / cycles_per_minute = {period} s"
            )
        if th[0] != 0.0 or th[-1] != 0.0:
            raise InputError(
                f"motion table: theta must start and end at the inner reversal 0, got "
                f"theta[0] = {th[0]}, theta[-1] = {th[-1]}"
            )
        top = int(np.argmax(th))
        if abs(th[top] - self.arc) > TABLE_RTOL * self.arc:
            raise InputError(
                f"motion table: max theta = {th[top]} is invalid: it must reach arc = {self.arc}"
            )
        d = np.diff(th)
        if np.any(d[:top] <= 0.0) or np.any(d[top:] >= 0.0):
            raise InputError(
                "motion table: theta must rise strictly from 0 to arc and fall strictly back to "
                "0 (one outward and one return stroke per cycle)"
            )
        table[top, 1] = self.arc  # land exactly on the arc
        return table

    # ---------------------------------------------------------------- derived

    @property
    def period(self) -> float:
        """Duration of one cycle (s)."""
        return 60.0 / self.cycles_per_minute

    @property
    def frequency(self) -> float:
        """Cycles per second (Hz)."""
        return self.cycles_per_minute / 60.0

    @property
    def kind(self) -> Literal["sinusoidal", "table"]:
        """``"sinusoidal"`` or ``"table"``: how the motion was given."""
        return "sinusoidal" if self._table is None else "table"

    @property
    def outer_reversal_phase(self) -> float:
        """Time of the outer reversal within a cycle (s): ``T/2`` for the sinusoid."""
        table = self._table
        if table is None:
            return 0.5 * self.period
        times, theta, _ = table
        return float(times[int(np.argmax(theta))])

    @property
    def end(self) -> float:
        """Wipe angle of the outer reversal, ``start + arc`` (rad)."""
        return self.start + self.arc

    def angles(self, n: int) -> FloatArray:
        """``n`` equally spaced wipe angles from ``start`` to ``start + arc`` (rad), ``n`` from
        2 to :data:`MAX_ARC_ANGLES`."""
        count = integer_at_least("n_angles", n, 2, MAX_ARC_ANGLES)
        return np.linspace(self.start, self.end, count)

    # ---------------------------------------------------------------- evaluation

    def _phase(self, t: Any) -> tuple[FloatArray, bool]:
        arr = real_array("t", t)
        if not np.all(np.isfinite(arr)):
            raise InputError("t must be finite (s)")
        return arr, arr.ndim == 0

    def _hermite(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        assert self._table is not None
        times, theta, slopes = self._table
        k = np.clip(np.searchsorted(times, tau, side="right") - 1, 0, times.size - 2)
        h = times[k + 1] - times[k]
        u = (tau - times[k]) / h
        y0, y1, m0, m1 = theta[k], theta[k + 1], slopes[k] * h, slopes[k + 1] * h
        u2, u3 = u * u, u * u * u
        value = ((2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * m0
                 + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * m1)
        deriv = ((6 * u2 - 6 * u) * y0 + (3 * u2 - 4 * u + 1) * m0
                 + (-6 * u2 + 6 * u) * y1 + (3 * u2 - 2 * u) * m1) / h
        return value, deriv

    def theta(self, t: Any) -> Any:
        """Wipe angle (rad) at time(s) ``t`` (s); periodic, ``theta(0) = start``."""
        arr, scalar = self._phase(t)
        if self._table is None:
            out = self.start + 0.5 * self.arc * (1.0 - np.cos(2.0 * math.pi * self.frequency
                                                              * arr))
        else:
            out = self.start + self._hermite(np.mod(arr, self.period))[0]
        return float(out) if scalar else np.asarray(out, dtype=np.float64)

    def omega(self, t: Any) -> Any:
        """Wipe angular speed ``d theta / dt`` (rad/s) at time(s) ``t``; > 0 outwards."""
        arr, scalar = self._phase(t)
        if self._table is None:
            w = 2.0 * math.pi * self.frequency
            out = 0.5 * self.arc * w * np.sin(w * arr)
        else:
            out = self._hermite(np.mod(arr, self.period))[1]
        return float(out) if scalar else np.asarray(out, dtype=np.float64)

    def reversals(self, t_end: float, *, t_start: float = 0.0) -> FloatArray:
        """Times (s) of the reversals in ``[t_start, t_end]``, in order (``t = 0`` is one)."""
        t0 = finite("t_start", t_start)
        t1 = finite("t_end", t_end)
        if t1 < t0:
            raise InputError(f"t_end = {t1} is invalid: allowed >= t_start = {t0}")
        T, half = self.period, self.outer_reversal_phase
        first = max(math.floor(t0 / T) - 1, 0)
        last = math.ceil(t1 / T) + 1
        out = [c * T + p for c in range(first, last + 1) for p in (0.0, half)]
        arr = np.array([x for x in out if t0 <= x <= t1], dtype=np.float64)
        return np.sort(arr)

    def stroke_index(self, t: Any) -> Any:
        """Number of reversals after ``t = 0`` up to and including ``t`` (0 = first stroke)."""
        arr, scalar = self._phase(t)
        T, half = self.period, self.outer_reversal_phase
        # As the core's StrokeClock: the cycle count from the same exact remainder, not a
        # separately rounded floor(t / T), which disagreed with it just below a reversal.
        rem = np.mod(arr, T)
        cycles = np.round((arr - rem) / T)
        out = (2 * cycles + (rem >= half)).astype(np.int64)
        return int(out) if scalar else out

    def plot(self, ax: Axes | None = None, *, cycles: float = 2.0) -> Axes:
        """``theta`` (degrees) and ``omega`` (rad/s) over a few cycles, reversals marked."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5))
        t = np.linspace(0.0, cycles * self.period, 600)
        ax.plot(t, np.degrees(self.theta(t)), label="theta (deg)")
        ax2 = ax.twinx()
        ax2.plot(t, self.omega(t), color="#E69F00", label="omega (rad/s)")
        for tr in self.reversals(t[-1]):
            ax.axvline(tr, color="0.7", lw=0.8, ls="--")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("wipe angle (deg)")
        ax2.set_ylabel("wipe speed (rad/s)")
        return ax

    def core_motion(self) -> dict[str, Any]:
        """The motion as the core's ``WipeStepper`` takes it (used by simulate_wipe)."""
        if self._table is None:
            return {"motion_kind": "sinusoidal", "motion_start": self.start,
                    "motion_arc": self.arc, "motion_period": self.period,
                    "motion_table": np.zeros((0, 3))}
        times, theta, slopes = self._table
        return {"motion_kind": "table", "motion_start": self.start, "motion_arc": self.arc,
                "motion_period": self.period,
                "motion_table": np.ascontiguousarray(np.stack([times, theta, slopes], axis=1))}

    def describe(self) -> dict[str, Any]:
        """A JSON-able description (stored with a run, compared on resume)."""
        motion: Any = "sinusoidal" if self._table is None else np.asarray(
            self.motion).tolist()
        return {"arc": self.arc, "cycles_per_minute": self.cycles_per_minute,
                "start": self.start, "motion": motion}

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, WipePattern):
            return NotImplemented
        return self.describe() == other.describe()

    def __hash__(self) -> int:
        return hash(repr(self.describe()))
