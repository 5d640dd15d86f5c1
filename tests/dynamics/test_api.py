"""The dynamics API: friction laws' mu(v), the forms of omega and normal_force, record,
determinism, the result object and its plot."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import wiperrs as w

# These checks use parameters chosen for their closed forms or their API, not wiper-realistic
# ones: results beyond the lip model's validity are expected here (tests/test_validity.py
# checks the warnings themselves).
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")

N = 16
DS = 0.65 / (N - 1)
RADIUS = 0.1 + DS * np.arange(N)
FORCE = np.linspace(0.5, 1.5, N)
FORCE *= 15.0 / FORCE.sum()


def sim(**kw: Any) -> w.Simulation:
    args: dict[str, Any] = {
        "normal_force": FORCE, "radius": RADIUS, "omega": 1.0, "t_end": 0.02,
        "lip": w.Lip.paper_chain(), "friction": w.Stribeck.reference(), "dt": 1e-4,
        "sample_rate": 1000.0,
    }
    args.update(kw)
    return w.simulate(**args)


V = np.concatenate([-np.logspace(-8, 1, 200), [0.0], np.logspace(-8, 1, 200)])


def test_stribeck_mu_matches_the_formula() -> None:
    g = (0.25, 100.0, 10.0, 0.1, 100.0, 0.01)
    law = w.Stribeck(*g)
    assert law == w.Stribeck.reference()
    exact = g[0] * (np.tanh(g[1] * V) - np.tanh(g[2] * V)) + g[3] * np.tanh(g[4] * V) + g[5] * V
    np.testing.assert_allclose(law.mu(V), exact, rtol=1e-14, atol=1e-300)
    assert isinstance(law.mu(0.02), float)
    assert law.mu(0.02) == pytest.approx(0.2883, abs=1e-4)
    grid = law.mu(V[:400].reshape(2, 200))
    assert isinstance(grid, np.ndarray) and grid.shape == (2, 200)


def test_coulomb_and_exponential_stribeck() -> None:
    np.testing.assert_allclose(w.Coulomb(0.3, 0.01).mu(V), 0.3 * np.tanh(V / 0.01),
                               rtol=1e-14, atol=1e-300)
    law = w.ExponentialStribeck(mu_s=0.3, mu_c=0.1, v_s=0.05, delta=2.0, viscous=0.02,
                                v_reg=1e-3)
    exact = ((0.1 + 0.2 * np.exp(-((np.abs(V) / 0.05) ** 2))) * np.tanh(V / 1e-3)
             + 0.02 * V)
    np.testing.assert_allclose(law.mu(V), exact, rtol=1e-14, atol=1e-300)
    lo, hi = law.slope_bounds()
    assert lo < 0 < hi and hi >= 0.3 / 1e-3


def test_omega_forms_agree() -> None:
    base = sim()
    # A constant, a table and a callable (array-aware or scalar-only) of the same value.
    same = [
        sim(omega=(np.array([0.0, 1.0]), np.array([1.0, 1.0]))),
        sim(omega=lambda t: np.ones_like(t)),
        sim(omega=lambda t: 1.0 if t >= 0 else 0.0),
    ]
    for other in same:
        np.testing.assert_array_equal(other.x, base.x)
    # A ramp as a callable and as a table agree (the table is exact on the grid).
    ramp = sim(omega=lambda t: 50.0 * t)
    table = sim(omega=(np.array([0.0, 1.0]), np.array([0.0, 50.0])))
    np.testing.assert_allclose(ramp.x, table.x, rtol=1e-10, atol=1e-12 * np.abs(ramp.x).max())
    assert np.abs(ramp.x).max() > 0
    # dopri5 interpolates the callable's dt/2 grid: close to the table run.
    r5 = sim(omega=lambda t: 50.0 * t, method="dopri5", rtol=1e-9, atol=1e-14)
    t5 = sim(omega=(np.array([0.0, 1.0]), np.array([0.0, 50.0])), method="dopri5",
             rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(r5.x, t5.x, rtol=0, atol=1e-6 * np.abs(t5.x).max())


def test_normal_force_tables() -> None:
    base = sim()
    flat = sim(normal_force=(np.array([0.0, 1.0]), np.vstack([FORCE, FORCE])))
    np.testing.assert_array_equal(flat.x, base.x)
    # The lip lifts (zero force) from the start: no friction, no motion.
    lifted = sim(normal_force=(np.array([0.0]), np.zeros((1, N))))
    assert np.all(lifted.x == 0)
    # Load applied over 10 ms: in between the two.
    ramp = sim(normal_force=(np.array([0.0, 0.01]), np.vstack([0 * FORCE, FORCE])))
    assert 0 < np.abs(ramp.x[5]).max() < np.abs(base.x[5]).max()


def test_record_and_accessors() -> None:
    full = sim()
    part = sim(record=[-1, 0, 7])
    assert part.x.shape == (21, 3)
    assert part.nodes.tolist() == [N - 1, 0, 7]
    np.testing.assert_array_equal(part.x, full.x[:, [N - 1, 0, 7]])
    np.testing.assert_array_equal(part.displacement(-1), full.x[:, -1])
    np.testing.assert_array_equal(part.velocity(7), full.v[:, 7])
    with pytest.raises(w.InputError, match="node 3 was not recorded"):
        part.displacement(3)
    np.testing.assert_allclose(full.t, np.arange(21) / 1000.0, rtol=0, atol=1e-15)


def test_runs_are_bit_identical_and_keep_their_inputs() -> None:
    a, b = sim(method="dopri5"), sim(method="dopri5")
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(sim().v, sim().v)
    assert a.method == "dopri5" and a.lip == w.Lip.paper_chain()
    assert a.node_length == pytest.approx(DS)
    assert a.isa in ("avx512", "avx2", "baseline")
    assert a.energy is None and a.rejected_steps >= 0 and a.steps > 0


def test_initial_conditions() -> None:
    free = sim(normal_force=np.zeros(N), x0=np.full(N, 1e-4), v0=np.zeros(N))
    # Uniform displacement, no friction: every node oscillates at the node frequency.
    lip = w.Lip.paper_chain()
    w0 = np.sqrt(lip.stiffness / lip.mass)
    zeta = lip.damping / (2.0 * np.sqrt(lip.stiffness * lip.mass))
    wd = w0 * np.sqrt(1 - zeta**2)
    expected = 1e-4 * np.exp(-zeta * w0 * free.t) * (
        np.cos(wd * free.t) + zeta * w0 / wd * np.sin(wd * free.t))
    # RK4 phase error (w dt)^4 w t / 120 = 2e-8 relative here.
    np.testing.assert_allclose(free.x[:, 0], expected, rtol=0, atol=5e-8 * 1e-4)


def test_plot_defaults_to_heel_centre_tip() -> None:
    import matplotlib.pyplot as plt

    ax = sim().plot()
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels == ["node 0 (heel)", "node 7 (centre)", "node 15 (tip)"]
    ax2 = sim(record=[3]).plot(quantity="v")
    assert [line.get_label() for line in ax2.get_lines()] == ["node 3"]
    plt.close("all")
