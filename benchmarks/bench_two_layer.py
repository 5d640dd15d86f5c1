"""Two-layer section: the blade in motion (the reference design: 308 lip nodes on the body in
its 12 modes below 5 kHz, nominal contact, omega 2.36 rad/s) against the paper's chain on the
same forces, both with wiperrs' RK4 at the same step and sampling, and a Numba-compiled RK4
of the same two-layer equations (:mod:`peers.two_layer_numba`, the body in the same modes).

Times are per lip node and per time step ("node-step"), best of several runs, one thread; the
issue's target is a two-layer node-step at most 2x a chain node-step. The Numba peer's answer
is checked against wiperrs' (the largest lip displacement difference relative to the largest
displacement, in its note): the same equations, not a different model. Quick mode: shorter
runs, fewer repeats.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import numpy as np

import wiperrs
from _table import Row, best_of, versus
from wiperrs import _core

SECTION = "two-layer"
UNIT = "ns/node-step"
FS = 5000.0
T_END = {False: 0.2, True: 0.02}
NO_NUMBA = "numba not installed (pip install -e '.[bench]')"


class _Case:
    """The reference design's speed step and everything the peer needs of its body."""

    def __init__(self, t_end: float) -> None:
        d = wiperrs.Design.reference()
        assert d.body is not None
        self.design, self.body, self.support = d, d.body, d.support()
        self.force = wiperrs.solve_contact(d.blade, d.screen, d.load, d.attachment).force
        self.radius = d.blade.radius
        self.t_end, self.dt = t_end, d.dt
        self.n = d.blade.n_nodes

    def run(self, *, body: bool) -> wiperrs.Simulation:
        d = self.design
        lip = d.lip if body else wiperrs.Lip.paper_chain()
        return wiperrs.simulate(self.force, self.radius, d.omega, self.t_end, lip=lip,
                                friction=d.friction, dt=self.dt, sample_rate=FS,
                                body=self.body if body else None,
                                support=self.support if body else None)

    def modal(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The kept body modes (mass-normalised to the body alone, as the core keeps them)
        and the reduced matrices."""
        from peers.two_layer_numba import modal_matrices

        ds = self.design.blade.ds
        f, phi = _core.body_modes(body=self.body._spec(), support=self.support, lip_mass=0.0,
                                  n_nodes=self.n, node_length=ds, count=None)
        keep = f < self.body.mode_cutoff
        f, phi = f[keep], np.ascontiguousarray(phi[keep])
        s = ds * np.arange(self.n)
        lo = np.maximum(np.maximum(s - ds / 2, 0.0), self.support[0])
        hi = np.minimum(np.minimum(s + ds / 2, s[-1]), self.support[1])
        share = np.maximum(hi - lo, 0.0) / (self.support[1] - self.support[0])
        weight = np.full(self.n, ds)
        weight[[0, -1]] /= 2
        body_c = self.body.damping * weight + self.body.support_damping * share
        kq, dq = modal_matrices(phi, (2 * math.pi * f) ** 2, self.design.lip, body_c, ds)
        return phi, kq, dq


@cache
def _numba() -> Any:
    from peers import two_layer_numba

    return two_layer_numba.build()


def _numba_runner(c: _Case) -> Any:
    rk4 = _numba()
    phi, kq, dq = c.modal()
    lip, ds = c.design.lip, c.design.blade.ds
    node = (lip.mass * ds, lip.stiffness * ds, lip.damping * ds, lip.coupling_stiffness / ds,
            lip.coupling_damping / ds)
    g = tuple(float(v) for v in wiperrs.reference.MAKKAR)
    steps, stride = round(c.t_end / c.dt), round(1.0 / (c.dt * FS))
    rk4(c.force, c.radius, c.design.omega, node, g, phi, kq, dq, c.dt, 2 * stride, stride)

    def go() -> np.ndarray:
        out: np.ndarray = rk4(c.force, c.radius, c.design.omega, node, g, phi, kq, dq, c.dt,
                              steps, stride)
        return out

    return go, phi.shape[0]


def run(quick: bool) -> list[Row]:
    c = _Case(T_END[quick])
    repeats = 2 if quick else 5
    node_steps = c.n * round(c.t_end / c.dt)
    case = f"{c.n} nodes, {c.t_end:g} s at dt = {c.dt:g} s"
    chain_t = best_of(lambda: c.run(body=False), repeats=repeats)
    moving = c.run(body=True)
    two_t = best_of(lambda: c.run(body=True), repeats=repeats)
    chain_ns, two_ns = 1e9 * chain_t / node_steps, 1e9 * two_t / node_steps
    rows = [
        Row(SECTION, case, "wiperrs RK4, the paper's chain", chain_ns, UNIT, "1.00 (baseline)",
            "the same forces, no body"),
        Row(SECTION, case, f"wiperrs RK4, blade in motion ({moving.body_modes} modes)", two_ns,
            UNIT, f"{two_ns / chain_ns:.2f}x the chain node-step (target <= 2)",
            "lip per node, body in its modes below 5 kHz"),
    ]
    try:
        go, modes = _numba_runner(c)
    except ImportError:
        return [*rows, Row(SECTION, case, "Numba RK4, blade in motion", float("nan"), UNIT,
                           "", NO_NUMBA)]
    x = go()
    numba_ns = 1e9 * best_of(go, repeats=repeats) / node_steps
    diff = float(np.max(np.abs(x - moving.x)) / np.max(np.abs(moving.x)))
    rows.append(Row(SECTION, case, f"Numba RK4, blade in motion ({modes} modes)", numba_ns,
                    UNIT, versus(numba_ns, two_ns),
                    f"same equations; differs from wiperrs by {diff:.1e} of the amplitude"))
    return rows
