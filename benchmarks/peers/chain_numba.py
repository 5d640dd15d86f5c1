"""Classic RK4 of the lip chain compiled with Numba: the same equations and step as wiperrs'
RK4 (math.tanh, loops over nodes, preallocated stage arrays), the compiled-Python peer."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


def build() -> Any:
    """Compile and return ``rk4(force, radius, omega, node, g, dt, n_steps, stride)`` -> x
    samples (rows every `stride` steps, first row t = 0). Imports Numba lazily."""
    from numba import njit

    @njit(cache=False)
    def accel(x, v, force, conveyor, m, k, c, kc, cc, g, out):  # type: ignore[no-untyped-def]
        n = x.size
        g1, g2, g3, g4, g5, g6 = g
        for i in range(n):
            lx = 0.0
            lv = 0.0
            if i > 0:
                lx += x[i] - x[i - 1]
                lv += v[i] - v[i - 1]
            if i < n - 1:
                lx += x[i] - x[i + 1]
                lv += v[i] - v[i + 1]
            u = conveyor[i] - v[i]
            mu = (g1 * (math.tanh(g2 * u) - math.tanh(g3 * u)) + g4 * math.tanh(g5 * u)
                  + g6 * u)
            out[i] = (mu * force[i] - c * v[i] - k * x[i] - kc * lx - cc * lv) / m

    @njit(cache=False)
    def rk4(force, radius, omega, node, g, dt, n_steps, stride):  # type: ignore[no-untyped-def]
        n = force.size
        m, k, c, kc, cc = node
        conveyor = omega * radius
        x = np.zeros(n)
        v = np.zeros(n)
        xs = np.empty(n)
        vs = np.empty(n)
        a1 = np.empty(n)
        a2 = np.empty(n)
        a3 = np.empty(n)
        a4 = np.empty(n)
        v2 = np.empty(n)
        v3 = np.empty(n)
        out = np.empty((n_steps // stride + 1, n))
        out[0] = x
        h2 = 0.5 * dt
        for step in range(n_steps):
            accel(x, v, force, conveyor, m, k, c, kc, cc, g, a1)
            for i in range(n):
                xs[i] = x[i] + h2 * v[i]
                vs[i] = v[i] + h2 * a1[i]
                v2[i] = vs[i]
            accel(xs, vs, force, conveyor, m, k, c, kc, cc, g, a2)
            for i in range(n):
                xs[i] = x[i] + h2 * v2[i]
                vs[i] = v[i] + h2 * a2[i]
                v3[i] = vs[i]
            accel(xs, vs, force, conveyor, m, k, c, kc, cc, g, a3)
            for i in range(n):
                xs[i] = x[i] + dt * v3[i]
                vs[i] = v[i] + dt * a3[i]
            accel(xs, vs, force, conveyor, m, k, c, kc, cc, g, a4)
            for i in range(n):
                x[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + vs[i])
                v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
            if (step + 1) % stride == 0:
                out[(step + 1) // stride] = x
        return out

    return rk4


def run(rk4: Any, force: F64, radius: F64, omega: float,
        node: tuple[float, float, float, float, float], g: tuple[float, ...], dt: float,
        n_steps: int, stride: int) -> F64:
    out: F64 = rk4(np.ascontiguousarray(force), np.ascontiguousarray(radius), float(omega),
                   tuple(float(a) for a in node), tuple(float(a) for a in g), float(dt),
                   int(n_steps), int(stride))
    return out
