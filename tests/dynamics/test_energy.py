"""The energy balance: friction work = dissipation + change of stored energy, from the core's
diagnostics and, independently, from a finely sampled trajectory."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import wiperrs as w

# These checks use parameters chosen for their closed forms or their API, not wiper-realistic
# ones: results beyond the lip model's validity are expected here (tests/test_validity.py
# checks the warnings themselves).
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")

N_NODES = 40
DS = 0.65 / (N_NODES - 1)
S = DS * np.arange(N_NODES)
RADIUS = 0.1 + S
FORCE = 15.0 * (1 + 0.5 * (2 * S / 0.65 - 1) ** 2)
FORCE /= FORCE.sum() / 15.0


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_diagnostics_close_the_balance(method: str) -> None:
    sim = w.simulate(FORCE, RADIUS, 1.0, 0.2, lip=w.Lip.paper_chain(),
                     friction=w.Stribeck.reference(), dt=2e-5, sample_rate=1e4,
                     method=method, rtol=1e-9, atol=1e-13, energy=True)  # type: ignore[arg-type]
    e = sim.energy
    assert e is not None
    scale = np.max(np.abs(e.friction_work))
    assert scale > 1e-5  # friction does real work
    assert np.max(np.abs(e.residual)) < 1e-7 * scale
    assert np.all(np.diff(e.dissipated) >= 0)
    assert e.stored[0] == 0.0


def test_balance_from_the_recorded_trajectory() -> None:
    # Independent of the diagnostics: power sum_i mu(V_i - v_i) N_i v_i from the samples,
    # integrated by the trapezoid rule; stored energy from x and v.
    lip, law = w.Lip.paper_chain(), w.Stribeck.reference()
    sim = w.simulate(FORCE, RADIUS, 1.0, 0.1, lip=lip, friction=law, dt=1e-5,
                     sample_rate=1e5, energy=True)
    m, k, c, kc, cc = lip.node_values(DS)
    mu = law.mu(RADIUS[None, :] - sim.v)
    p_fric = np.sum(mu * FORCE * sim.v, axis=1)
    dv = np.diff(sim.v, axis=1)
    p_diss = c * np.sum(sim.v**2, axis=1) + cc * np.sum(dv**2, axis=1)
    dx = np.diff(sim.x, axis=1)
    stored = 0.5 * (m * np.sum(sim.v**2, axis=1) + k * np.sum(sim.x**2, axis=1)
                    + kc * np.sum(dx**2, axis=1))
    work = cumulative_trapezoid(p_fric, sim.t, initial=0.0)
    diss = cumulative_trapezoid(p_diss, sim.t, initial=0.0)
    scale = np.max(np.abs(work))
    assert np.max(np.abs(stored - (work - diss))) < 2e-5 * scale
    e = sim.energy
    assert e is not None
    np.testing.assert_allclose(e.stored, stored, rtol=1e-12, atol=1e-12 * scale)
    assert np.max(np.abs(e.friction_work - work)) < 2e-5 * scale
    assert np.max(np.abs(e.dissipated - diss)) < 2e-5 * scale
