"""Contact through the arc: the static contact distribution at a grid of wipe angles.

At each wipe angle the blade line sees its own profile of the screen surface
(:meth:`wiperrs.Surface.profile`); the contact is quasi-static (the lip's dynamics are far
faster than the sweep), so ``N_i(theta)`` is the static solution at that angle. The grid is
solved in parallel in the Rust core (:func:`wiperrs.solve_contact_many`, GIL released), and
between grid angles the forces are interpolated linearly in ``theta`` — as the wipe
integrator does (:func:`wiperrs.simulate_wipe`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .._common.checks import allocation, integer_at_least
from .._common.types import FloatArray
from ..contact.blade import Blade
from ..contact.screen import Screen
from ..contact.solve import solve_contact_many
from ..contact.surface import Surface, _angles, _as_point, _within_reach
from ..errors import InputError
from .pattern import MAX_ARC_ANGLES, WipePattern

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["DEFAULT_ARC_ANGLES", "MAX_ARC_ANGLES", "ArcContact", "contact_through_arc"]

#: Grid angles over a pattern's arc when none are given (1.5 degrees apart over 90 degrees).
DEFAULT_ARC_ANGLES = 61


@dataclass(frozen=True, eq=False)
class ArcContact:
    """Contact distributions of one blade over a grid of wipe angles.

    Attributes
    ----------
    theta
        Wipe angles (rad), strictly increasing, shape ``(angles,)``.
    s
        Node positions from the heel (m), shape ``(nodes,)``.
    force
        Contact force ``force[k, i]`` on node ``i`` at angle ``theta[k]`` (N); each row sums
        to ``load``.
    pressure
        Line pressure (N/m), same shape.
    in_contact
        Whether each node carries load, same shape.
    heights
        The screen heights each solve saw (m), same shape.
    iterations
        Active-set iterations per angle.
    warnings
        Where a contact leaves its models (:func:`wiperrs.validity.contact_warnings`), each
        starting ``theta[k] = ... deg:`` with the angle's index; empty when all are inside
        (:func:`wiperrs.solve_contact_many` issues them as a
        :class:`~wiperrs.ValidityWarning`).
    """

    theta: FloatArray
    s: FloatArray
    force: FloatArray
    pressure: FloatArray
    in_contact: NDArray[np.bool_]
    heights: FloatArray
    iterations: NDArray[np.uint64]
    blade: Blade
    surface: Surface
    load: float
    attachment: float
    spindle: tuple[float, float]
    offset: float
    warnings: tuple[str, ...] = ()

    def __len__(self) -> int:
        return int(self.theta.shape[0])

    def __repr__(self) -> str:
        deg = np.degrees(self.theta)
        share = float(np.mean(self.in_contact)) if self.in_contact.size else 0.0
        return (f"ArcContact({self.theta.size} angles ({deg[0]:.4g} to {deg[-1]:.4g} deg) x "
                f"{self.s.size} nodes, load {self.load:g} N at {self.attachment:g}, peak node "
                f"force {float(np.max(self.force)):.4g} N, {100 * share:.1f} % of nodes in "
                "contact)")

    def to_xarray(self) -> Any:
        """The contact as an :class:`xarray.Dataset` over ``(theta, node)``: ``force`` (N),
        ``pressure`` (N/m), ``in_contact`` (0/1), ``heights`` (m), ``iterations``;
        coordinates ``theta`` (rad), ``node`` and ``s`` (m along the blade); load,
        attachment, spindle, offset, the blade (JSON) and the surface in ``attrs``."""
        from .xr import arc_dataset

        return arc_dataset(self)

    def force_at(self, theta: Any) -> FloatArray:
        """Forces per node (N) at wipe angle(s) ``theta``, linear in ``theta`` between grid
        angles and held at the end rows outside the grid: shape ``(nodes,)`` or
        ``(angles, nodes)``."""
        th = _angles("theta", theta)
        grid = self.theta
        if grid.size == 1:
            out = np.repeat(self.force, th.size, axis=0)
        else:
            k = np.clip(np.searchsorted(grid, th, side="right") - 1, 0, grid.size - 2)
            w = np.clip((th - grid[k]) / (grid[k + 1] - grid[k]), 0.0, 1.0)[:, None]
            # (1 - w) a + w b is exact at both ends of an interval (w = 0 or 1).
            out = (1.0 - w) * self.force[k] + w * self.force[k + 1]
        return out[0] if np.ndim(theta) == 0 else out

    def plot(self, ax: Axes | None = None, *, quantity: str = "pressure",
             **kwargs: Any) -> Axes:
        """Heat map of the distribution over ``s`` (m) and ``theta`` (degrees).

        ``quantity`` is ``"pressure"`` (N/m, the default) or ``"force"`` (N per node).
        """
        import matplotlib.pyplot as plt

        if quantity not in ("pressure", "force"):
            raise InputError(f"quantity = {quantity!r} is invalid: allowed 'pressure', 'force'")
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4))
        data = self.pressure if quantity == "pressure" else self.force
        mesh = ax.pcolormesh(self.s, np.degrees(self.theta), data, shading="nearest",
                             cmap=kwargs.pop("cmap", "magma"), **kwargs)
        label = "lip pressure (N/m)" if quantity == "pressure" else "node force (N)"
        ax.figure.colorbar(mesh, ax=ax, label=label)
        half = 0.5 * self.blade.connector_length
        sa = self.attachment * self.blade.length
        if half > 0:
            for edge in (sa - half, sa + half):
                ax.axvline(edge, color="w", lw=0.6, ls=":")
        ax.set_xlabel("position from heel s (m)")
        ax.set_ylabel("wipe angle theta (deg)")
        return ax


def contact_through_arc(
    blade: Blade,
    surface: Surface,
    angles: WipePattern | Any,
    load: float,
    attachment: float = 0.5,
    *,
    spindle: Any = (0.0, 0.0),
    offset: float = 0.0,
    n_angles: int = DEFAULT_ARC_ANGLES,
    n_threads: int | None = None,
) -> ArcContact:
    """Contact of ``blade`` on ``surface`` at a grid of wipe angles, in parallel in the core.

    Parameters
    ----------
    blade
        The blade.
    surface
        The screen surface (:class:`wiperrs.Surface`).
    angles
        A :class:`wiperrs.WipePattern` (then ``n_angles`` equally spaced angles over its arc)
        or the wipe angles themselves (rad, strictly increasing).
    load, attachment
        Arm load (N) and attachment point (fraction of the length from the heel), as for
        :func:`wiperrs.solve_contact`.
    spindle, offset
        Where the blade line runs (see :meth:`wiperrs.Surface.profile`).
    n_angles
        Grid size when ``angles`` is a pattern (2 to :data:`MAX_ARC_ANGLES`).
    n_threads
        Threads for the batch (None: all).

    Raises
    ------
    ConvergenceError
        The blade cannot be held at some angle; the message's ``profile k`` is the index of
        that angle in ``theta``.
    """
    if not isinstance(surface, Surface):
        raise InputError(f"surface must be a wiperrs.Surface, got {type(surface).__name__}")
    if not isinstance(blade, Blade):
        raise InputError(f"blade must be a wiperrs.Blade, got {type(blade).__name__}")
    if isinstance(angles, WipePattern):
        count = integer_at_least("n_angles", n_angles, 2, MAX_ARC_ANGLES)
        _check_table("n_angles", count, blade.n_nodes)
        theta = angles.angles(count)
        where = f"n_angles = {n_angles} over arc = {angles.arc:g} rad: angle "
    else:
        theta = _angles("angles", angles)
        if theta.size == 0:
            raise InputError("angles must hold at least one wipe angle (rad)")
        _check_table("angles", theta.size, blade.n_nodes)
        where = "angles["
    step = np.diff(theta)
    if np.any(step <= 0.0):  # the pattern's grid too: its angles must be distinct floats
        i = int(np.flatnonzero(step <= 0.0)[0]) + 1
        raise InputError(
            f"{where}{i}{']' if where == 'angles[' else ''} = {theta[i]} is invalid: angles "
            f"must increase strictly (previous {theta[i - 1]})"
        )
    point = _as_point("spindle", spindle)
    off = _within_reach("offset", offset)
    heights = surface.heights_along(blade, theta, spindle=point, offset=off)
    screens = [Screen.profile(row) for row in heights]
    batch = solve_contact_many(blade, screens, load, attachment, n_threads=n_threads)
    theta.setflags(write=False)
    heights.setflags(write=False)
    return ArcContact(
        theta=theta, s=blade.s, force=batch.force, pressure=batch.pressure,
        in_contact=batch.in_contact, heights=heights, iterations=batch.iterations, blade=blade,
        surface=surface, load=batch.load, attachment=batch.attachment, spindle=point,
        offset=off, warnings=_at_angles(batch.warnings, theta),
    )


def _check_table(name: str, count: int, nodes: int) -> None:
    """Refuse, before any of it is made, a table that cannot fit: per angle and node its
    heights, its screen's copy and the batch's results and temporaries (about 96 bytes), per
    angle its screen object."""
    allocation(f"{name}: the contact table of {count} angles x {nodes} nodes", count,
               96 * nodes + 512, "use fewer angles (n_angles)")


def _at_angles(notes: tuple[str, ...], theta: FloatArray) -> tuple[str, ...]:
    """The batch's ``screens[k]: ...`` messages, naming wipe angle ``k`` instead."""
    out = []
    for note in notes:
        head, _, rest = note.partition(": ")
        k = int(head[len("screens["):-1])
        out.append(f"theta[{k}] = {np.degrees(theta[k]):.4g} deg: {rest}")
    return tuple(out)
