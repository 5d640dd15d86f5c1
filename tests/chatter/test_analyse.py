"""wiperrs.chatter against closed forms, a dense NumPy eigensolver and the nonlinear model."""

from __future__ import annotations

import math

import numpy as np
import pytest

import wiperrs
from wiperrs import Design, InputError, Lip, Stribeck, chatter

LIP, LAW = Lip.paper_chain(), Stribeck.reference()


def _first_order(normal_force: np.ndarray, radius: np.ndarray, omega: float, lip: Lip,
                 law: Stribeck, ds: float) -> np.ndarray:
    """The first-order matrix of the linearised chain, built independently of the core."""
    n = normal_force.size
    m, k, c = lip.mass * ds, lip.stiffness * ds, lip.damping * ds
    kc, cc = lip.coupling_stiffness / ds, lip.coupling_damping / ds
    lap = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    lap[0, 0] = lap[-1, -1] = 1.0
    h = 1e-7
    v = omega * radius
    slope = (np.asarray(law.mu(v + h)) - np.asarray(law.mu(v - h))) / (2 * h)
    stiff = k * np.eye(n) + kc * lap
    damp = c * np.eye(n) + cc * lap + np.diag(slope * normal_force)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-stiff / m, -damp / m]])


def test_single_node_is_the_damped_oscillator() -> None:
    ds, n_force, r = 0.65 / 307, 0.03, 0.12
    for omega in (0.5, 1.0, 3.0):
        st = chatter.analyse_forces([n_force], [r], omega, lip=LIP, friction=LAW,
                                    node_length=ds)
        m, k, c = LIP.mass * ds, LIP.stiffness * ds, LIP.damping * ds
        slope = LAW.slope(omega * r)
        sigma = -(c + slope * n_force) / (2 * m)
        freq = math.sqrt(k / m - sigma**2) / (2 * math.pi)
        assert st.growth_rate[0] == pytest.approx(sigma, rel=1e-12, abs=1e-12)
        assert st.frequency[0] == pytest.approx(freq, rel=1e-12)
        assert st.unstable == (sigma > 0)
        assert st.negative_damping_nodes[0] == (c + slope * n_force < 0)


def test_uniform_chain_modes_shift_by_the_uniform_friction_damping() -> None:
    n, ds, omega = 40, 0.65 / 39, 1.2
    force, radius = np.full(n, 0.2), np.full(n, 0.15)  # one speed: one slope everywhere
    st = chatter.analyse_forces(force, radius, omega, lip=LIP, friction=LAW, node_length=ds)
    m, k, c = LIP.mass * ds, LIP.stiffness * ds, LIP.damping * ds
    kc, cc = LIP.coupling_stiffness / ds, LIP.coupling_damping / ds
    d = c + LAW.slope(omega * 0.15) * 0.2
    lam = 2 - 2 * np.cos(np.arange(n) * np.pi / n)  # free-free chain Laplacian
    roots = []
    for lj in lam:
        b, e = d + cc * lj, k + kc * lj
        roots.append(np.roots([m, b, e]))
    expected = np.concatenate(roots)
    expected = expected[expected.imag >= 0]
    order = np.argsort(-expected.real)
    np.testing.assert_allclose(st.growth_rate, expected.real[order], rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(st.frequency, expected.imag[order] / (2 * np.pi), rtol=1e-10)


def test_every_eigenvalue_matches_a_dense_numpy_solve() -> None:
    rng = np.random.default_rng(7)
    n = 60
    ds = 0.65 / (n - 1)
    radius = 0.12 + ds * np.arange(n)
    for omega in (0.6, 1.5, 3.0):
        force = 10.0 / n * rng.uniform(0.3, 1.7, n)
        st = chatter.analyse_forces(force, radius, omega, lip=LIP, friction=LAW)
        dense = np.linalg.eigvals(_first_order(force, radius, omega, LIP, LAW, ds))
        dense = dense[dense.imag >= -1e-9]
        mine = st.growth_rate + 2j * np.pi * st.frequency
        for z in dense:  # each dense eigenvalue has a match (slope by differences: 1e-8)
            assert np.min(np.abs(mine - z)) <= 1e-7 * abs(z), z
        fast = chatter.analyse_forces(force, radius, omega, lip=LIP, friction=LAW, modes=6)
        np.testing.assert_allclose(fast.growth_rate, st.growth_rate[:6], rtol=1e-10,
                                   atol=1e-10)
        assert st.complete and not fast.complete


def test_the_reference_is_stable_at_its_speed_and_unstable_slow() -> None:
    d = Design.paper_chain()
    assert not chatter.analyse(d, modes=6).unstable
    slow = chatter.analyse(d, omega=0.8, modes=6)
    assert slow.unstable and slow.negative_damping_nodes[0]
    # The fastest-growing mode lives at the heel (the slowest conveyor).
    assert slow.mode_shapes is not None
    shape = np.abs(slow.mode_shapes[0])
    assert shape[:50].max() > 10 * shape[-50:].max()
    assert "Stability(unstable" in repr(slow)


def test_regularised_speeds_are_said() -> None:
    d = Design.paper_chain()
    st = chatter.analyse(d, omega=0.1, modes=3)  # the heel slides at 12 mm/s
    assert st.regularised_nodes[0] and not st.regularised_nodes[-1]
    assert any("regularised" in w for w in st.warnings)
    assert LAW.regularised_below == pytest.approx(0.0202, abs=1e-3)


def _fit_growth(t: np.ndarray, y: np.ndarray) -> float:
    """Exponential rate of an oscillation's envelope (its successive extremes)."""
    a = np.abs(y)
    peaks = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])) + 1
    return float(np.polyfit(t[peaks], np.log(a[peaks]), 1)[0])


@pytest.mark.parametrize("omega", [0.8, 2.36])
def test_the_nonlinear_model_grows_or_decays_at_the_predicted_rate(omega: float) -> None:
    d = Design.paper_chain()
    contact = wiperrs.solve_contact(d.blade, d.screen, d.load, d.attachment)
    st = chatter.analyse(d, contact=contact, omega=omega, modes=1)
    assert st.mode_shapes is not None
    shape = st.mode_shapes[0]
    x0 = st.steady_state + 1e-9 * shape.real
    w = 2 * np.pi * st.frequency[0]
    v0 = 1e-9 * (st.growth_rate[0] * shape.real - w * shape.imag)
    t_end = 0.25
    sim = wiperrs.simulate(contact.force, d.blade.radius, omega, t_end, lip=d.lip,
                           friction=d.friction, dt=2e-5, sample_rate=10000.0, x0=x0, v0=v0)
    node = int(np.argmax(np.abs(shape)))
    y = sim.x[:, node] - st.steady_state[node]
    rate = _fit_growth(sim.t, y)
    assert rate == pytest.approx(st.max_growth_rate, rel=0.02), (rate, st.max_growth_rate)


def test_a_stable_design_settles_without_sustained_oscillation() -> None:
    d = Design.paper_chain().replace("t_end", 1.5)
    assert not chatter.analyse(d, modes=3).unstable
    run = wiperrs.run(d)
    x = run.simulation.x
    tail = x[run.simulation.t > 1.0]
    assert np.ptp(tail, axis=0).max() < 1e-3 * np.ptp(x, axis=0).max()


def test_onset_agrees_with_a_bisection_of_the_full_spectrum() -> None:
    d = Design.paper_chain()
    contact = wiperrs.solve_contact(d.blade, d.screen, d.load, d.attachment)
    w = chatter.onset(d, "omega", (0.5, 3.0), tol=1e-7)
    lo, hi = 0.5, 3.0
    while hi - lo > 1e-7:
        mid = 0.5 * (lo + hi)
        full = chatter.analyse(d, contact=contact, omega=mid)  # every eigenvalue
        lo, hi = (mid, hi) if full.unstable else (lo, mid)
    assert w == pytest.approx(0.5 * (lo + hi), abs=2e-7)


def test_onset_refuses_a_bracket_without_a_crossing() -> None:
    with pytest.raises(InputError, match="brackets no onset"):
        chatter.onset(Design.paper_chain(), "omega", (2.0, 3.0))
    with pytest.raises(InputError, match="unknown"):
        chatter.onset(Design.paper_chain(), "colour", (1.0, 2.0))


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"friction": lambda v: 0.1 * v}, "friction must be a wiperrs.Stribeck"),
        ({"lip": "rubber"}, "lip must be a wiperrs.Lip"),
        ({"normal_force": [-1.0, 1.0]}, "normal_force[0] is invalid"),
        ({"normal_force": [1.0]}, "normal_force has 1 values and radius 2"),
        ({"omega": math.nan}, "omega = nan is invalid"),
        ({"modes": 0}, "modes = 0 is invalid"),
        ({"radius": [0.1], "normal_force": [0.1]}, "node_length is required"),
    ],
)
def test_bad_input_is_named(kwargs: dict[str, object], words: str) -> None:
    args: dict[str, object] = {"normal_force": [0.1, 0.1], "radius": [0.1, 0.11],
                               "omega": 1.0, "lip": LIP, "friction": LAW}
    args.update(kwargs)
    with pytest.raises(InputError) as info:
        chatter.analyse_forces(**args)  # type: ignore[arg-type]
    assert words in str(info.value)
