"""Design profiles along the blade as linear maps from a few knot values.

A profile (the pre-curvature per node, the backbone EI per element) is ``B @ c``: ``c`` the
values at the knots, ``B`` a fixed basis matrix, so its gradient is ``B.T @ g`` exactly. The
blade is split at the arm connector's two ends, where the closed form of a uniform reaction
(``kappa = kappa_screen + M(s)/EI(s)``) jumps with the EI; on each piece the profile is the
interpolating cubic spline of its knots (not-a-knot; quadratic or linear on a piece of three
or two knots), smooth inside a piece and free to jump between pieces.
"""

from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from .._common.checks import allocation
from .._common.types import FloatArray
from ..errors import InputError

#: ``knots="element"``: one free value per node (pre-curvature) or per element (EI).
PER_ELEMENT = "element"
#: Fewest knots on one piece of the blade (a straight line through its two ends).
MIN_KNOTS_PER_PIECE = 2


@dataclass(frozen=True)
class ProfileBasis:
    """``values = matrix @ knot_values``: ``matrix`` (points × knots), the knot positions
    (m from the heel) and the piece each knot belongs to."""

    matrix: FloatArray
    knot_positions: FloatArray
    piece_of_knot: tuple[int, ...]

    @property
    def n_knots(self) -> int:
        """Number of free values."""
        return int(self.matrix.shape[1])

    def fit(self, values: FloatArray) -> FloatArray:
        """The knot values whose profile is closest to ``values`` (least squares)."""
        coef, *_ = np.linalg.lstsq(self.matrix, values, rcond=None)
        return np.asarray(coef, dtype=np.float64)


def pieces(length: float, connector: tuple[float, float] | None) -> list[tuple[float, float]]:
    """The pieces of the blade: split at the connector's ends where they lie inside it."""
    cuts = [0.0]
    if connector is not None:
        cuts += [c for c in connector if 0.0 < c < length]
    cuts.append(length)
    return [(a, b) for a, b in pairwise(cuts) if b > a]


def _knots_per_piece(spans: list[tuple[float, float]], n_knots: int) -> list[int]:
    """``n_knots`` shared out in proportion to the pieces' lengths, each getting at least
    :data:`MIN_KNOTS_PER_PIECE` (largest remainders first, ties to the earlier piece)."""
    need = MIN_KNOTS_PER_PIECE * len(spans)
    if n_knots < need:
        raise InputError(
            f"knots = {n_knots} is invalid: allowed >= {need} ({MIN_KNOTS_PER_PIECE} on each "
            f"of the blade's {len(spans)} pieces, split at the connector's ends), or "
            f"{PER_ELEMENT!r}")
    lengths = np.array([b - a for a, b in spans])
    extra = n_knots - need
    share = extra * lengths / lengths.sum()
    counts = np.floor(share).astype(int)
    order = np.argsort(-(share - counts), kind="stable")
    counts[order[: extra - int(counts.sum())]] += 1
    return [MIN_KNOTS_PER_PIECE + int(c) for c in counts]


def spline_basis(points: FloatArray, length: float, connector: tuple[float, float] | None,
                 n_knots: int) -> ProfileBasis:
    """The basis of a piecewise cubic spline with ``n_knots`` knots, evaluated at ``points``
    (m from the heel). A point on a connector end belongs to the connector's piece, as the
    connector's EI does in :func:`wiperrs.design_precurvature`."""
    from scipy.interpolate import make_interp_spline  # on first use: a slow import

    spans = pieces(length, connector)
    counts = _knots_per_piece(spans, n_knots)
    matrix = np.zeros((points.size, n_knots))
    positions: list[float] = []
    owner: list[int] = []
    col = 0
    inside = _piece_index(points, spans, connector)
    for k, ((a, b), m) in enumerate(zip(spans, counts, strict=True)):
        knots = np.linspace(a, b, m)
        rows = np.flatnonzero(inside == k)
        degree = min(3, m - 1)
        # The spline of each unit vector: the columns of this piece's basis.
        for j in range(m):
            unit = np.zeros(m)
            unit[j] = 1.0
            matrix[rows, col + j] = make_interp_spline(knots, unit, k=degree)(points[rows])
        positions += list(knots)
        owner += [k] * m
        col += m
    return ProfileBasis(matrix=matrix, knot_positions=np.array(positions),
                        piece_of_knot=tuple(owner))


def _piece_index(points: FloatArray, spans: list[tuple[float, float]],
                 connector: tuple[float, float] | None) -> np.ndarray:
    """Which piece each point lies on (connector ends to the connector's piece)."""
    index = np.searchsorted([b for _, b in spans[:-1]], points, side="left")
    if connector is not None:
        c0, c1 = connector
        on_connector = (points >= c0) & (points <= c1)
        for k, (a, b) in enumerate(spans):
            if a >= c0 and b <= c1:
                index = np.where(on_connector, k, index)
    return np.asarray(index)


def element_basis(n: int) -> ProfileBasis:
    """One free value per point: the identity (refused, before it is made, where its n x n
    doubles would not fit in memory)."""
    allocation(f"knots = 'element' over {n} points (a {n} x {n} basis)", n * n, 8,
               "give a knot count (e.g. knots=12) for a blade of this many nodes")
    return ProfileBasis(matrix=np.eye(n), knot_positions=np.arange(n, dtype=np.float64),
                        piece_of_knot=(0,) * n)


def basis(points: FloatArray, length: float, connector: tuple[float, float] | None,
          knots: int | str) -> ProfileBasis:
    """:func:`spline_basis` for a knot count, :func:`element_basis` for ``"element"``."""
    if isinstance(knots, str):
        if knots != PER_ELEMENT:
            raise InputError(f"knots = {knots!r} is invalid: allowed an integer or "
                             f"{PER_ELEMENT!r}")
        return element_basis(points.size)
    if isinstance(knots, bool) or not isinstance(knots, (int, np.integer)):
        raise InputError(f"knots = {knots!r} is invalid: allowed an integer or "
                         f"{PER_ELEMENT!r}")
    if knots > points.size:
        raise InputError(f"knots = {knots} is invalid: allowed at most {points.size} (one per "
                         f"point), or {PER_ELEMENT!r}")
    return spline_basis(points, length, connector, int(knots))
