"""Both integrators against SciPy's DOP853 (rtol 1e-12, atol 1e-15) on the 308-node chain with
the reference lip and friction, the nominal contact force and radius = heel + s."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import wiperrs as w
from wiperrs import cases

T_END = 0.05
FS = 2000.0


@cache
def setup() -> tuple[np.ndarray, np.ndarray, float]:
    blade = w.Blade.reference()
    force = w.solve_contact(blade, w.Screen.arc(cases.NOMINAL_CURVATURE), cases.NOMINAL_LOAD).force
    radius = blade.heel_radius + blade.s
    return force, radius, blade.length / (blade.n_nodes - 1)


@cache
def reference() -> tuple[np.ndarray, np.ndarray]:
    """DOP853 on an independent NumPy right-hand side (np.tanh, textbook Makkar law)."""
    force, radius, ds = setup()
    n = force.size
    m, k, c, kc, cc = w.Lip.paper_chain().node_values(ds)
    g1, g2, g3, g4, g5, g6 = 0.25, 100.0, 10.0, 0.1, 100.0, 0.01

    def lap(x: np.ndarray) -> np.ndarray:
        out = np.zeros_like(x)
        d = x[1:] - x[:-1]
        out[1:] += d
        out[:-1] -= d
        return out

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        x, v = y[:n], y[n:]
        u = 1.0 * radius - v
        mu = g1 * (np.tanh(g2 * u) - np.tanh(g3 * u)) + g4 * np.tanh(g5 * u) + g6 * u
        a = (mu * force - c * v - k * x - kc * lap(x) - cc * lap(v)) / m
        return np.concatenate([v, a])

    t_eval = np.arange(round(T_END * FS) + 1) / FS
    sol = solve_ivp(rhs, (0.0, T_END), np.zeros(2 * n), method="DOP853", rtol=1e-12,
                    atol=1e-15, t_eval=t_eval)
    assert sol.success
    return sol.y[:n].T, sol.y[n:].T


def run(**kw: object) -> w.Simulation:
    force, radius, _ = setup()
    return w.simulate(force, radius, 1.0, T_END, lip=w.Lip.paper_chain(),
                      friction=w.Stribeck.reference(), sample_rate=FS, **kw)  # type: ignore[arg-type]


def errors(sim: w.Simulation) -> tuple[float, float]:
    x_ref, v_ref = reference()
    assert sim.x.shape == x_ref.shape
    ex = np.max(np.abs(sim.x - x_ref)) / np.max(np.abs(x_ref))
    ev = np.max(np.abs(sim.v - v_ref)) / np.max(np.abs(v_ref))
    return float(ex), float(ev)


def test_rk4_matches_dop853() -> None:
    ex, ev = errors(run(dt=1e-4))
    assert ex < 1e-5 and ev < 3e-4, (ex, ev)
    ex2, ev2 = errors(run(dt=5e-5))
    # Fourth order: halving dt divides the error by about 16.
    assert 10 < ex / ex2 < 25 and 10 < ev / ev2 < 25, (ex / ex2, ev / ev2)


@pytest.mark.parametrize(("rtol", "tol_x", "tol_v"), [(1e-6, 1e-6, 2e-6), (1e-8, 1e-8, 1e-7)])
def test_dopri5_matches_dop853(rtol: float, tol_x: float, tol_v: float) -> None:
    sim = run(dt=1e-4, method="dopri5", rtol=rtol, atol=1e-12)
    ex, ev = errors(sim)
    assert ex < tol_x and ev < tol_v, (ex, ev)
    assert sim.steps < 1000


def test_nominal_case_has_the_documented_physics() -> None:
    # Heel on the falling side of the friction curve, tip on the rising side (physics notes).
    force, radius, _ = setup()
    law = w.Stribeck.reference()
    assert law.slope_bounds()[1] == pytest.approx(0.25 * 90 + 0.1 * 100 + 0.01)
    du = 1e-6
    slope = (law.mu(radius + du) - law.mu(radius - du)) / (2 * du)  # type: ignore[operator]
    assert slope[0] < 0 < slope[-1]
    assert force.sum() == pytest.approx(cases.NOMINAL_LOAD)
