"""Classic RK4 of the blade in motion compiled with Numba: the same equations as wiperrs' RK4
(the lip tip at every node, the body in its kept undamped modes ``y = Phi q``, math.tanh,
loops, preallocated stage arrays), the compiled-Python peer.

Per lip node (each ``ds`` long): ``m_l ds x'' = mu(V - x') N - k_l ds (x - y) - c_l ds (x' - y')
- (k_c / ds) L x - (c_c / ds) L x'``; per mode: ``q'' = Phi^T h - K_q q - D_q q'`` with
``h = ds (k_l x + c_l x')``, ``K_q = diag(omega^2) + Phi^T diag(k_l ds) Phi`` and
``D_q = Phi^T diag(c_b w + C_a a + c_l ds) Phi`` (:func:`modal_matrices`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


def modal_matrices(phi: F64, omega2: F64, lip: Any, body_c: F64, ds: float) -> tuple[F64, F64]:
    """``K_q`` and ``D_q`` of mass-normalised shapes ``phi`` (modes, nodes)."""
    kq = np.diag(omega2) + lip.stiffness * ds * phi @ phi.T
    dq = phi @ ((body_c + lip.damping * ds)[:, None] * phi.T)
    return kq, dq


def build() -> Any:
    """Compile and return ``rk4(force, radius, omega, lip, g, phi, kq, dq, dt, n_steps,
    stride)`` -> lip x samples (rows every ``stride`` steps, first row t = 0)."""
    from numba import njit

    @njit(cache=False)
    def rates(x, v, q, p, force, conveyor, lip, g, phi, kq, dq, h, ax, aq):  # type: ignore[no-untyped-def]
        m, k, c, kc, cc = lip
        g1, g2, g3, g4, g5, g6 = g
        n, nm = x.size, q.size
        h[:] = 0.0
        for i in range(n):
            y = 0.0
            vy = 0.0
            for j in range(nm):
                y += phi[j, i] * q[j]
                vy += phi[j, i] * p[j]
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
            ax[i] = (mu * force[i] - k * (x[i] - y) - c * (v[i] - vy) - kc * lx - cc * lv) / m
            tie = k * x[i] + c * v[i]
            for j in range(nm):
                h[j] += phi[j, i] * tie
        for j in range(nm):
            a = h[j]
            for m2 in range(nm):
                a -= kq[j, m2] * q[m2] + dq[j, m2] * p[m2]
            aq[j] = a

    @njit(cache=False)
    def rk4(force, radius, omega, lip, g, phi, kq, dq, dt, n_steps, stride):  # type: ignore[no-untyped-def]
        n, nm = force.size, kq.shape[0]
        conveyor = omega * radius
        x, v, q, p = np.zeros(n), np.zeros(n), np.zeros(nm), np.zeros(nm)
        xs, vs, qs, ps = np.empty(n), np.empty(n), np.empty(nm), np.empty(nm)
        # Stage rates: lip velocity and acceleration, modal velocity and acceleration.
        kv, ka = np.empty((4, n)), np.empty((4, n))
        kp, kb = np.empty((4, nm)), np.empty((4, nm))
        h = np.empty(nm)
        out = np.empty((n_steps // stride + 1, n))
        out[0] = x
        for step in range(n_steps):
            for s in range(4):
                w = 0.0 if s == 0 else (0.5 * dt if s < 3 else dt)
                for i in range(n):
                    xs[i] = x[i] + w * kv[s - 1, i] if s else x[i]
                    vs[i] = v[i] + w * ka[s - 1, i] if s else v[i]
                for j in range(nm):
                    qs[j] = q[j] + w * kp[s - 1, j] if s else q[j]
                    ps[j] = p[j] + w * kb[s - 1, j] if s else p[j]
                kv[s] = vs
                kp[s] = ps
                rates(xs, vs, qs, ps, force, conveyor, lip, g, phi, kq, dq, h, ka[s], kb[s])
            h6 = dt / 6.0
            for i in range(n):
                x[i] += h6 * (kv[0, i] + 2.0 * kv[1, i] + 2.0 * kv[2, i] + kv[3, i])
                v[i] += h6 * (ka[0, i] + 2.0 * ka[1, i] + 2.0 * ka[2, i] + ka[3, i])
            for j in range(nm):
                q[j] += h6 * (kp[0, j] + 2.0 * kp[1, j] + 2.0 * kp[2, j] + kp[3, j])
                p[j] += h6 * (kb[0, j] + 2.0 * kb[1, j] + 2.0 * kb[2, j] + kb[3, j])
            if (step + 1) % stride == 0:
                out[(step + 1) // stride] = x
        return out

    return rk4
