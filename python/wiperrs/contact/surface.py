"""The windscreen as a polynomial surface ``z = f(x, y)`` and the profile the blade line sees.

Geometry (SI units):

- ``x``, ``y`` lie in the screen's mean plane, ``z`` is the height normal to it, **positive
  towards the blade** (out of the glass), the sign convention of :meth:`wiperrs.Screen.profile`.
  A convex screen bulges towards the blade: its heights fall away from the middle, and the
  curvature along a line is ``-d²z/dr²`` (positive = convex, as :meth:`wiperrs.Screen.arc`).
- The wiper spindle stands at ``spindle = (x_p, y_p)``. At wipe angle ``theta`` (rad, measured
  in the mean plane from the ``+x`` axis towards ``+y``) the blade line runs radially from the
  spindle: node ``i`` sits at radius ``r_i = heel_radius + s_i`` along the unit vector
  ``e = (cos theta, sin theta)``, shifted sideways by ``offset`` along
  ``n = (-sin theta, cos theta)`` (an arm whose blade line misses the spindle):
  ``(x_i, y_i) = spindle + r_i e + offset n``.
- The profile the blade sees is ``h_i = f(x_i, y_i)``. Distances along the blade are measured
  in the mean plane; the screen's slope relative to that plane (a few degrees over a wiped
  area) changes them by ``O(slope²)``, which is neglected. The rigid part of the profile (its
  height and tilt along the blade) does not matter: the blade rests on the screen
  (:func:`wiperrs.solve_contact` removes it), only the profile's shape does.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.polynomial import polynomial as P

from .._common.checks import finite, integer_at_least, is_scalar, real_array
from .._common.types import FloatArray
from ..errors import InputError
from .blade import Blade
from .screen import MAX_HEIGHT, Screen

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["MAX_FIT_DEGREE", "REFERENCE_ARC", "Surface", "read_points"]

#: Largest distance (m) of the spindle, or of the blade line's offset, from the surface's
#: origin: a windscreen is under 2 m across; beyond 10 m the blade is on no screen.
MAX_REACH = 10.0
#: Highest total degree :meth:`Surface.fit` accepts (beyond it the least-squares problem is
#: ill-conditioned on a screen-sized patch and the fit only follows the noise).
MAX_FIT_DEGREE = 8

#: Wipe angles (rad) the reference surface is laid out for: the blade parks along the bottom
#: edge (theta = 0) and sweeps 90 degrees up the screen.
REFERENCE_ARC = math.radians(90.0)

# The reference surface, written about the screen centre (u, w) = (x - XC, y - YC):
#   z = -(A/2) u^2 - (B/2) w^2 - (C/12) u^4 - (G/12) w^4 - D u^2 w
_XC, _YC = 0.40, 0.35
_A, _B, _C, _G, _D = 0.08, 0.14, 0.5, 0.3, 0.04


def _as_point(name: str, value: Any) -> tuple[float, float]:
    arr = real_array(name, value)
    if arr.shape != (2,):
        raise InputError(f"{name} must be a pair (x, y), got shape {arr.shape}")
    return (_within_reach(f"{name}[0]", arr[0]), _within_reach(f"{name}[1]", arr[1]))


def _within_reach(name: str, value: Any) -> float:
    """A position on the screen's plane (m) within :data:`MAX_REACH` of the origin."""
    x = finite(name, value)
    if abs(x) > MAX_REACH:
        raise InputError(f"{name} = {x:g} is invalid: allowed -{MAX_REACH:g} to {MAX_REACH:g} m "
                         "(a position on the screen's plane)")
    return x


def _angles(name: str, theta: Any) -> FloatArray:
    arr = np.atleast_1d(real_array(name, theta))
    if arr.ndim != 1:
        raise InputError(f"{name} must be a number or a 1-D array, got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise InputError(f"{name}[{bad[0]}] = {arr[bad[0]]} is invalid: allowed finite values")
    return arr


def read_points(path: str | os.PathLike[str]) -> FloatArray:
    """Read a point cloud ``x, y, z`` (m) from a text file, one point per line.

    Columns are separated by commas, semicolons, tabs or spaces; a first line that is not
    numeric is taken as a header; blank lines and lines starting with ``#`` are skipped.

    Raises
    ------
    InputError
        The file is missing or unreadable, or a line does not hold three numbers (the message
        names the file and the line).
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"points: no such file {str(p)!r}")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"points: cannot read {str(p)!r}: {exc}") from None
    rows: list[list[float]] = []
    first = True
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        for sep in (",", ";", "\t"):
            if sep in line:
                cells = [c.strip() for c in line.split(sep)]
                break
        else:
            cells = line.split()
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if first:
                first = False
                continue  # a header
            raise InputError(
                f"points: {p.name} line {number}: expected three numbers x, y, z, got {raw!r}"
            ) from None
        first = False
        if len(values) != 3:
            raise InputError(
                f"points: {p.name} line {number}: expected 3 columns (x, y, z), "
                f"got {len(values)}"
            )
        rows.append(values)
    if not rows:
        raise InputError(f"points: {p.name} holds no data rows")
    return np.asarray(rows, dtype=np.float64)


def _points(value: Any) -> FloatArray:
    if isinstance(value, (str, os.PathLike)):
        return read_points(value)
    arr = real_array("points", value)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"points must have shape (n, 3) (columns x, y, z), got {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        raise InputError(f"points[{bad[0]}] = {arr[bad[0]].tolist()} is invalid: "
                         "allowed finite values")
    return arr


def _monomials(degree: int) -> list[tuple[int, int]]:
    """Exponents (i, j) of x^i y^j with i + j <= degree, in graded order."""
    return [(i, total - i) for total in range(degree + 1) for i in range(total, -1, -1)]


@dataclass(frozen=True, eq=False)
class Surface:
    """A polynomial screen surface ``z = f(x, y) = sum_ij c[i, j] x^i y^j`` (m).

    See the module docstring for the geometry and sign conventions (``z`` positive towards
    the blade; a convex screen has falling heights).

    Parameters
    ----------
    coefficients
        2-D array ``c[i, j]`` multiplying ``x^i y^j`` (the layout of
        :func:`numpy.polynomial.polynomial.polyval2d`), finite.
    r_squared
        Coefficient of determination of the fit this surface came from (:meth:`fit`), or None.
    rms_residual
        RMS of the fit's residuals (m), or None.
    n_points
        Number of points fitted, or None.
    """

    coefficients: FloatArray
    r_squared: float | None = None
    rms_residual: float | None = None
    n_points: int | None = None

    def __post_init__(self) -> None:
        c = real_array("surface.coefficients", self.coefficients)
        if c.ndim != 2 or c.size == 0:
            raise InputError(
                f"surface.coefficients must be a non-empty 2-D array c[i, j] (x^i y^j), "
                f"got shape {c.shape}"
            )
        bad = np.argwhere(~np.isfinite(c))
        if bad.size:
            i, j = (int(k) for k in bad[0])
            raise InputError(
                f"surface.coefficients[{i}, {j}] = {c[i, j]} is invalid: allowed finite values"
            )
        c.setflags(write=False)
        object.__setattr__(self, "coefficients", c)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Surface):
            return NotImplemented
        return bool(np.array_equal(self.coefficients, other.coefficients))

    def __hash__(self) -> int:
        return hash((self.coefficients.shape, self.coefficients.tobytes()))

    @property
    def degree(self) -> int:
        """Highest total degree ``i + j`` with a non-zero coefficient (0 for a flat plane)."""
        nz = np.argwhere(self.coefficients != 0.0)
        return int(nz.sum(axis=1).max()) if nz.size else 0

    # ---------------------------------------------------------------- evaluation

    def height(self, x: Any, y: Any) -> FloatArray:
        """Height ``f(x, y)`` (m) at points of the mean plane (broadcasting arrays)."""
        xs, ys = real_array("x", x), real_array("y", y)
        if xs.shape != ys.shape:
            try:
                xs, ys = np.broadcast_arrays(xs, ys)
            except ValueError:
                raise InputError(f"x and y do not broadcast: shapes {xs.shape} and "
                                 f"{ys.shape}") from None
        with np.errstate(over="ignore", invalid="ignore"):
            out = np.asarray(P.polyval2d(xs, ys, self.coefficients), dtype=np.float64)
        if not np.all(np.isfinite(out)):
            raise InputError("x, y: the surface height is not finite there (non-finite or "
                             "far-out points)")
        return out

    def __call__(self, x: Any, y: Any) -> FloatArray:
        return self.height(x, y)

    def _derivative(self, dx: int, dy: int) -> FloatArray:
        c: Any = self.coefficients
        if dx:
            c = P.polyder(c, m=dx, axis=0) if c.shape[0] > dx else np.zeros((1, c.shape[1]))
        if dy:
            c = P.polyder(c, m=dy, axis=1) if c.shape[1] > dy else np.zeros((c.shape[0], 1))
        return np.asarray(c, dtype=np.float64)

    def blade_line(
        self,
        blade: Blade,
        theta: float,
        *,
        spindle: Any = (0.0, 0.0),
        offset: float = 0.0,
    ) -> tuple[FloatArray, FloatArray]:
        """Positions ``(x_i, y_i)`` (m) of the blade's nodes at wipe angle ``theta`` (rad)."""
        xs, ys = self._line(blade, _angles("theta", theta), spindle, offset)
        return xs[0], ys[0]

    def _line(self, blade: Blade, theta: FloatArray, spindle: Any,
              offset: float) -> tuple[FloatArray, FloatArray]:
        if not isinstance(blade, Blade):
            raise InputError(f"blade must be a wiperrs.Blade, got {type(blade).__name__}")
        px, py = _as_point("spindle", spindle)
        off = _within_reach("offset", offset)
        r = blade.radius[None, :]
        c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
        return px + r * c - off * s, py + r * s + off * c

    def heights_along(
        self,
        blade: Blade,
        theta: Any,
        *,
        spindle: Any = (0.0, 0.0),
        offset: float = 0.0,
    ) -> FloatArray:
        """Screen heights under each node (m) at each wipe angle: shape ``(angles, n_nodes)``.

        ``theta`` is one angle or an array of them (rad); see the module docstring for the
        geometry.
        """
        th = _angles("theta", theta)
        xs, ys = self._line(blade, th, spindle, offset)
        try:
            out = self.height(xs, ys)
        except InputError:  # not finite: named below by where the blade line runs
            out = np.full(xs.shape, math.inf)
        far = np.argwhere(~(np.abs(out) <= MAX_HEIGHT))
        if far.size:
            k, i = (int(j) for j in far[0])
            raise InputError(
                f"spindle = {tuple(float(v) for v in _as_point('spindle', spindle))}, offset = "
                f"{float(offset):g} m: at wipe angle {th[k]:.4g} rad the blade line runs off "
                f"this surface (height {out[k, i]:.4g} m under node {i}, allowed -{MAX_HEIGHT:g} "
                f"to {MAX_HEIGHT:g} m): move the spindle or the offset onto the screen")
        return out

    def profile(
        self,
        blade: Blade,
        theta: float,
        *,
        spindle: Any = (0.0, 0.0),
        offset: float = 0.0,
    ) -> Screen:
        """The screen the blade line sees at wipe angle ``theta`` (rad), as heights per node.

        Parameters
        ----------
        blade
            The blade (its length, node count and heel radius place the nodes).
        theta
            Wipe angle about the spindle (rad, from ``+x`` towards ``+y``).
        spindle
            Spindle position ``(x, y)`` in the surface's coordinates (m).
        offset
            Sideways offset of the blade line from the spindle's radius (m, along
            ``(-sin theta, cos theta)``).
        """
        if not is_scalar(theta):
            raise InputError("theta must be one angle (rad); use heights_along for many")
        return Screen.profile(self.heights_along(blade, theta, spindle=spindle,
                                                 offset=offset)[0])

    def curvature_along(
        self,
        blade: Blade,
        theta: Any,
        *,
        spindle: Any = (0.0, 0.0),
        offset: float = 0.0,
    ) -> FloatArray:
        """Curvature of the screen along the blade line under each node (1/m, + = convex).

        ``-e·H·e`` with ``H`` the Hessian of ``f`` and ``e`` the blade direction: shape
        ``(angles, n_nodes)``.
        """
        th = _angles("theta", theta)
        xs, ys = self._line(blade, th, spindle, offset)
        fxx = P.polyval2d(xs, ys, self._derivative(2, 0))
        fyy = P.polyval2d(xs, ys, self._derivative(0, 2))
        fxy = P.polyval2d(xs, ys, self._derivative(1, 1))
        c, s = np.cos(th)[:, None], np.sin(th)[:, None]
        return np.asarray(-(fxx * c * c + 2.0 * fxy * c * s + fyy * s * s), dtype=np.float64)

    # ---------------------------------------------------------------- construction

    @classmethod
    def plane(cls) -> Surface:
        """A flat screen (every height zero)."""
        return cls(np.zeros((1, 1)))

    @classmethod
    def fit(cls, points: Any, degree: int) -> Surface:
        """Least-squares polynomial surface of total degree ``degree`` through a point cloud.

        Parameters
        ----------
        points
            ``(n, 3)`` array of ``x, y, z`` (m), or a path to a text file of them
            (:func:`read_points`).
        degree
            Total degree of the polynomial (1 to :data:`MAX_FIT_DEGREE`); it has
            ``(degree + 1)(degree + 2)/2`` coefficients, and the points must determine them.

        Returns
        -------
        Surface
            With ``r_squared`` (``1 - SS_res / SS_tot``; 1 for an exact fit), ``rms_residual``
            and ``n_points`` set.
        """
        deg = integer_at_least("degree", degree, 1)
        if deg > MAX_FIT_DEGREE:
            raise InputError(f"degree = {deg} is invalid: allowed 1 to {MAX_FIT_DEGREE}")
        pts = _points(points)
        terms = _monomials(deg)
        if pts.shape[0] < len(terms):
            raise InputError(
                f"points: {pts.shape[0]} points cannot determine a degree-{deg} surface "
                f"({len(terms)} coefficients): give at least {len(terms)}"
            )
        x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
        # Fit in scaled coordinates (a unit box) for conditioning; scale back exactly.
        sx = float(np.max(np.abs(x))) or 1.0
        sy = float(np.max(np.abs(y))) or 1.0
        xn, yn = x / sx, y / sy
        design = np.stack([xn**i * yn**j for i, j in terms], axis=1)
        norms = np.linalg.norm(design, axis=0)
        norms[norms == 0.0] = 1.0
        sol, _, rank, _ = np.linalg.lstsq(design / norms, z, rcond=None)
        if rank < len(terms):
            raise InputError(
                f"points do not determine a degree-{deg} surface (rank {rank} of "
                f"{len(terms)}): they lie on a line or a low-degree curve; spread them over "
                "the screen or lower the degree"
            )
        scaled = sol / norms
        c = np.zeros((deg + 1, deg + 1))
        for (i, j), value in zip(terms, scaled, strict=True):
            c[i, j] = value / (sx**i * sy**j)
        residual = z - design @ scaled
        ss_res = float(residual @ residual)
        dz = z - z.mean()
        ss_tot = float(dz @ dz)
        if ss_tot > 0.0:
            r2 = 1.0 - ss_res / ss_tot
        else:  # a flat cloud: exact if the residual is round-off
            r2 = 1.0 if ss_res <= 1e-24 * max(1.0, float(z @ z)) else 0.0
        return cls(c, r_squared=float(r2), rms_residual=math.sqrt(ss_res / pts.shape[0]),
                   n_points=int(pts.shape[0]))

    @classmethod
    def reference(cls) -> Surface:
        """A built-in reference windscreen (synthetic, not a measured screen).

        Coordinates: the driver-side wiper spindle at the origin, ``x`` across the car (the
        blade parks along it, ``theta = 0``), ``y`` up the screen, ``z`` out of the glass
        (m). About the screen centre ``(u, w) = (x - 0.40, y - 0.35)``::

            z = -0.04 u² - 0.07 w² - (0.5/12) u⁴ - (0.3/12) w⁴ - 0.04 u² w

        a convex screen, more curved up the screen than across it and more towards its edges.
        For :meth:`wiperrs.Blade.reference` (0.65 m, heel radius 0.12 m) swept over
        :data:`REFERENCE_ARC` (``theta`` from 0 to 90 degrees) the curvature along the blade
        line stays within about 0.05–0.19 1/m, the range of :data:`wiperrs.cases.CURVATURES`
        and of real screens (0.04–0.2 1/m, derived in :mod:`wiperrs.reference` from the
        relative cross-curvature of windscreens): about 0.07 1/m on average when the blade is
        parked across the car, 0.15 1/m when it stands up the screen
        (:meth:`curvature_along`). The shape is an estimate, not taken from a car.
        """
        # Expand the polynomial in (u, w) about (XC, YC) into x^i y^j exactly.
        uw = np.zeros((5, 5))
        uw[2, 0] = -_A / 2.0
        uw[0, 2] = -_B / 2.0
        uw[4, 0] = -_C / 12.0
        uw[0, 4] = -_G / 12.0
        uw[2, 1] = -_D
        c = np.zeros((5, 5))
        for i in range(5):
            pu = P.polypow([-_XC, 1.0], i)
            for j in range(5):
                if uw[i, j] == 0.0:
                    continue
                pw = P.polypow([-_YC, 1.0], j)
                c[: pu.size, : pw.size] += uw[i, j] * np.outer(pu, pw)
        return cls(c)

    # ---------------------------------------------------------------- plotting

    def plot(
        self,
        ax: Axes | None = None,
        *,
        blade: Blade | None = None,
        angles: Any = None,
        spindle: Any = (0.0, 0.0),
        offset: float = 0.0,
        extent: tuple[float, float, float, float] | None = None,
    ) -> Axes:
        """Contour map of the heights (mm); with ``blade`` and ``angles``, the blade lines."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5))
        if extent is None:
            extent = (-0.3, 1.0, -0.2, 0.9) if blade is None else _wiped_extent(
                self, blade, angles, spindle, offset)
        x0, x1, y0, y1 = extent
        gx, gy = np.meshgrid(np.linspace(x0, x1, 121), np.linspace(y0, y1, 121))
        cs = ax.contourf(gx, gy, 1e3 * self.height(gx, gy), levels=20, cmap="viridis")
        ax.figure.colorbar(cs, ax=ax, label="height z (mm, + towards the blade)")
        if blade is not None and angles is not None:
            th = _angles("angles", angles)
            xs, ys = self._line(blade, th, spindle, offset)
            for k in range(th.size):
                ax.plot(xs[k], ys[k], color="w", lw=0.8)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        return ax


def _wiped_extent(surface: Surface, blade: Blade, angles: Any, spindle: Any,
                  offset: float) -> tuple[float, float, float, float]:
    th = _angles("angles", angles if angles is not None else np.linspace(0, REFERENCE_ARC, 5))
    xs, ys = surface._line(blade, th, spindle, offset)
    pad = 0.1 * blade.length
    return (float(xs.min() - pad), float(xs.max() + pad), float(ys.min() - pad),
            float(ys.max() + pad))
