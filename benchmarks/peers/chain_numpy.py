"""The lip chain's right-hand side in NumPy (vectorised over nodes), for SciPy's solve_ivp:
the same equations as wiperrs.simulate, written the way an engineer would with NumPy.

    m x'' + c x' + k x + k_c L x + c_c L x' = mu(omega r - x') N,   L = free-free Laplacian
    mu(v) = g1 (tanh(g2 v) - tanh(g3 v)) + g4 tanh(g5 v) + g6 v   (Makkar)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


def makkar(g: tuple[float, ...], u: F64) -> F64:
    g1, g2, g3, g4, g5, g6 = g
    out: F64 = g1 * (np.tanh(g2 * u) - np.tanh(g3 * u)) + g4 * np.tanh(g5 * u) + g6 * u
    return out


def laplacian(x: F64) -> F64:
    """(x_i - x_{i-1}) + (x_i - x_{i+1}) with free ends."""
    out = np.zeros_like(x)
    d = x[1:] - x[:-1]
    out[1:] += d
    out[:-1] -= d
    return out


def make_rhs(
    force: F64, radius: F64, omega: float, node: tuple[float, float, float, float, float],
    g: tuple[float, ...],
) -> Callable[[float, F64], F64]:
    """f(t, y) with y = (x, v); `node` = per-node (m, k, c, k_c, c_c)."""
    n = force.size
    m, k, c, kc, cc = node
    conveyor = omega * radius

    def rhs(t: float, y: F64) -> F64:
        x, v = y[:n], y[n:]
        a = (makkar(g, conveyor - v) * force - c * v - k * x - kc * laplacian(x)
             - cc * laplacian(v)) / m
        return np.concatenate([v, a])

    return rhs
