"""The screen as the blade line sees it: a curvature (constant or per node) or heights."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._common.checks import array1, is_scalar, scalar_or_array
from .._common.types import FloatArray
from ..errors import InputError

#: Largest |curvature| of a screen along the blade line (1/m): a radius of 10 cm. No blade can
#: follow a sharper screen: its spring-steel rail (a strip of about 1 mm) yields bent to near
#: 10 1/m. Windscreens are 0.04-0.2 1/m (:mod:`wiperrs.reference`).
MAX_SCREEN_CURVATURE = 10.0
#: Largest |height| of the screen under a node (m): a windscreen's sag across a blade is
#: under 0.2 m; beyond 10 m the numbers describe no screen.
MAX_HEIGHT = 10.0


@dataclass(frozen=True, eq=False)
class Screen:
    """The screen surface along the blade line.

    Give exactly one of ``curvature`` and ``heights``. Build with :meth:`arc`,
    :meth:`varying` or :meth:`profile`.

    Parameters
    ----------
    curvature
        Curvature of the screen along the blade line (1/m): a constant, or one value per node,
        each within ``+-MAX_SCREEN_CURVATURE`` (10 1/m). Positive is a convex screen (bulging
        towards the blade).
    heights
        Height of the screen surface under each node (m), positive towards the blade.
    """

    curvature: float | FloatArray | None = None
    heights: FloatArray | None = None

    def __post_init__(self) -> None:
        if (self.curvature is None) == (self.heights is None):
            raise InputError("screen: give exactly one of curvature and heights")
        if self.curvature is not None:
            value = scalar_or_array("screen.curvature", self.curvature, None,
                                    MAX_SCREEN_CURVATURE)
            object.__setattr__(self, "curvature", value)
        if self.heights is not None:
            object.__setattr__(self, "heights", array1("screen.heights", self.heights,
                                                       max_abs=MAX_HEIGHT))

    @classmethod
    def arc(cls, curvature: float) -> Screen:
        """A screen of constant curvature (1/m) along the blade line (positive = convex)."""
        if not is_scalar(curvature):
            raise InputError("curvature must be one number (1/m); use Screen.varying for one "
                             "per node")
        return cls(curvature=scalar_or_array("curvature", curvature, None,
                                             MAX_SCREEN_CURVATURE))

    @classmethod
    def varying(cls, curvature: FloatArray) -> Screen:
        """A screen whose curvature along the blade line varies: one value per node (1/m)."""
        return cls(curvature=array1("curvature", curvature, max_abs=MAX_SCREEN_CURVATURE))

    @classmethod
    def profile(cls, heights: FloatArray) -> Screen:
        """A screen given by its height under each node (m, positive towards the blade)."""
        return cls(heights=array1("heights", heights, max_abs=MAX_HEIGHT))

    @property
    def kind(self) -> Literal["curvature", "heights"]:
        return "curvature" if self.curvature is not None else "heights"

    def resolve(self, n_nodes: int) -> tuple[Literal["curvature", "heights"], FloatArray]:
        """The screen as (kind, one value per node) for a blade of ``n_nodes`` nodes."""
        values = self.curvature if self.curvature is not None else self.heights
        arr = np.asarray(values, dtype=np.float64)
        if arr.ndim == 0:
            arr = np.full(n_nodes, float(arr))
        if arr.shape != (n_nodes,):
            raise InputError(
                f"screen.{self.kind} has length {arr.shape[0]}, expected {n_nodes} "
                "(one per blade node)"
            )
        return self.kind, np.ascontiguousarray(arr)

    def __repr__(self) -> str:
        value = self.curvature if self.heights is None else self.heights
        unit = "1/m" if self.heights is None else "m"
        arr = np.asarray(value)
        shown = (f"{float(arr):.4g} {unit}" if arr.ndim == 0 else
                 f"{arr.size} values {arr.min():.4g} to {arr.max():.4g} {unit}")
        return f"Screen({self.kind}: {shown})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Screen):
            return NotImplemented
        return self.kind == other.kind and np.array_equal(
            np.asarray(self.curvature if self.curvature is not None else self.heights),
            np.asarray(other.curvature if other.curvature is not None else other.heights),
        )

    def __hash__(self) -> int:
        values = self.curvature if self.curvature is not None else self.heights
        return hash((self.kind, np.asarray(values).tobytes()))
