"""The contact solve in NumPy/SciPy: the same discretisation as the Rust core (Hermite beam in
(w, ds w'), trapezoid-lumped unilateral foundation) and the same active-set Newton loop, with
each banded system solved by ``scipy.linalg.solveh_banded``. What an engineer would write
with SciPy; the benchmark times it and the tests check it agrees with wiperrs.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solveh_banded

F64 = NDArray[np.float64]

_KE = np.array([[12.0, 6.0, -12.0, 6.0], [6.0, 4.0, -6.0, 2.0],
                [-12.0, -6.0, 12.0, -6.0], [6.0, 2.0, -6.0, 4.0]])


def assemble(length: float, n: int, element_ei: F64) -> F64:
    """Upper banded storage (4 × 2n) of the stiffness, as solveh_banded takes it."""
    ds = length / (n - 1)
    ndof = 2 * n
    ab = np.zeros((4, ndof))
    for e in range(n - 1):
        ke = _KE * element_ei[e] / ds**3
        for a in range(4):
            for b in range(a, 4):
                i, j = 2 * e + a, 2 * e + b
                ab[3 + i - j, j] += ke[a, b]
    return ab


def element_ei(length: float, n: int, ei: float, lc: float, factor: float, s_a: float) -> F64:
    ds = length / (n - 1)
    a = np.arange(n - 1) * ds
    overlap = np.clip(np.minimum(a + ds, s_a + lc / 2) - np.maximum(a, s_a - lc / 2), 0, None)
    return np.asarray(ei * (1 + (factor - 1) * overlap / ds))


def load_vector(length: float, n: int, s_a: float) -> F64:
    ds = length / (n - 1)
    e = min(int(np.floor(s_a / ds)), n - 2)
    xi = s_a / ds - e
    f = np.zeros(2 * n)
    f[2 * e: 2 * e + 4] = [1 - 3 * xi**2 + 2 * xi**3, xi - 2 * xi**2 + xi**3,
                           3 * xi**2 - 2 * xi**3, -(xi**2) + xi**3]
    return f


def solve(stiffness_ab: F64, node_k: F64, gap: F64, load: float, shape: F64,
          max_iter: int = 100) -> tuple[F64, int]:
    """Active-set Newton (full steps; the reference cases need no line search). Returns the
    nodal forces and the iteration count."""
    n = gap.size
    active = np.ones(n, dtype=bool)
    for it in range(1, max_iter + 1):
        ab = stiffness_ab.copy()
        ab[3, 0::2] += np.where(active, node_k, 0.0)
        rhs = -load * shape
        rhs[0::2] -= np.where(active, node_k * gap, 0.0)
        u = solveh_banded(ab, rhs, check_finite=False)
        new = -u[0::2] - gap > 0
        if np.array_equal(new, active):
            return node_k * np.maximum(0.0, -u[0::2] - gap), it
        active = new
    raise RuntimeError("no convergence")
