"""wiperrs.simulate against closed forms: one node under constant friction, the free chain's
eigenfrequencies from a spectrum, RK4's fourth order."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import find_peaks
from scipy.signal.windows import blackmanharris

import wiperrs as w

# These checks use parameters chosen for their closed forms or their API, not wiper-realistic
# ones: results beyond the lip model's validity are expected here (tests/test_validity.py
# checks the warnings themselves).
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")

# One node of 1 cm: m = 1.5e-3 kg, k = 100 N/m; the conveyor at 1e4 m/s and v_reg = 1 m/s
# make tanh(V / v_reg) exactly 1, so the friction force is the constant mu N.
LENGTH = 0.01
LIP = w.Lip(mass=0.15, stiffness=1e4)
MU, N = 0.3, 0.5


def one_node(**kw: object) -> w.Simulation:
    args: dict[str, object] = {
        "lip": LIP, "friction": w.Coulomb(MU, 1.0), "dt": 1e-5, "sample_rate": 1e4,
        "node_length": LENGTH,
    }
    args.update(kw)
    return w.simulate([N], [1.0], 1e4, 0.2, **args)  # type: ignore[arg-type]


def exact(t: np.ndarray, damping: float = 0.0) -> np.ndarray:
    m, k, c = 0.15 * LENGTH, 1e4 * LENGTH, damping * LENGTH
    w0 = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wd = w0 * np.sqrt(1 - zeta**2)
    return MU * N / k * (1 - np.exp(-zeta * w0 * t) * (np.cos(wd * t) + zeta * w0 / wd
                                                       * np.sin(wd * t)))


def test_single_undamped_node_is_one_minus_cos() -> None:
    amp = MU * N / (1e4 * LENGTH)
    for method, rtol, tol in (("rk4", 1e-6, 1e-9), ("dopri5", 1e-6, 2e-5),
                              ("dopri5", 1e-10, 2e-8)):
        sim = one_node(method=method, rtol=rtol, atol=1e-12 * amp)
        assert sim.x.shape == (2001, 1)
        err = np.max(np.abs(sim.x[:, 0] - exact(sim.t)))
        assert err < tol * amp, (method, rtol, err / amp)
    assert one_node(method="dopri5").steps < 2000  # adaptive: fewer steps than RK4


def test_single_damped_node() -> None:
    lip = w.Lip(mass=0.15, stiffness=1e4, damping=3.0)
    sim = one_node(lip=lip)
    err = np.max(np.abs(sim.x[:, 0] - exact(sim.t, damping=3.0)))
    assert err < 1e-9 * MU * N / (1e4 * LENGTH)


def test_rk4_is_fourth_order() -> None:
    errs = []
    for dt in (4e-4, 2e-4, 1e-4):
        sim = one_node(dt=dt, sample_rate=100.0)
        errs.append(np.max(np.abs(sim.x[:, 0] - exact(sim.t))))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 14) & (ratios < 18)), (errs, ratios)


def test_free_chain_eigenfrequencies_from_the_spectrum() -> None:
    # No normal force (no friction), undamped, random small initial displacement: the
    # spectrum of the motion peaks at omega_j^2 = (k + 2 k_c (1 - cos(j pi / n))) / m.
    n = 12
    lip = w.Lip(mass=0.15, stiffness=1e4, coupling_stiffness=10 * 1e4 * (0.65 / (n - 1)) ** 2)
    ds = 0.65 / (n - 1)
    rng = np.random.default_rng(7)
    fs, t_end = 2000.0, 4.0
    sim = w.simulate(
        np.zeros(n), 0.1 + ds * np.arange(n), 1.0, t_end, lip=lip,
        friction=w.Stribeck.reference(), dt=1e-4, sample_rate=fs,
        x0=1e-5 * rng.standard_normal(n),
    )
    x = sim.x - sim.x.mean(axis=0)
    window = blackmanharris(x.shape[0])[:, None]  # side lobes below -92 dB
    pad = 16 * x.shape[0]
    power = (np.abs(np.fft.rfft(x * window, n=pad, axis=0)) ** 2).sum(axis=1)
    freqs = np.fft.rfftfreq(pad, 1 / fs)
    peaks, _ = find_peaks(power, height=1e-6 * power.max(), distance=int(2.0 / freqs[1]))
    found = np.sort(freqs[peaks])
    expected = lip.mode_frequencies(n, ds)
    assert expected[0] == pytest.approx(41.09, abs=0.01)  # the 41 Hz node frequency
    assert found.size == n, (found, expected)
    # Resolution of a 4 s record is 0.25 Hz; the zero-padded peaks sit within 0.05 Hz.
    assert np.max(np.abs(found - expected)) < 0.05, found - expected


def test_reference_lip_values_follow_their_derivations() -> None:
    # wiperrs.reference: node mass = blade body per metre, lip spring from the hinged flap,
    # damping ratio = half the loss factor, coupling = the flap's twist G t^3 / (3 l).
    lip = w.Lip.paper_chain()
    ref = w.reference
    assert lip.node_frequency == pytest.approx(np.sqrt(1e4 / 0.15) / (2 * np.pi))
    m, k, c, kc, cc = lip.node_values(0.65 / 307)
    assert c / (2 * np.sqrt(k * m)) == pytest.approx(ref.LOSS_FACTOR / 2)
    assert lip.coupling_stiffness == pytest.approx(1.2e6 * 1.5e-3**3 / (3 * 4e-3))
    assert cc / kc == pytest.approx(c / k)
    # The free chain's modes: the node frequency, up to the closed form's highest mode.
    f = lip.mode_frequencies(308, 0.65 / 307)
    top = np.sqrt((k + 2 * kc * (1 - np.cos(307 * np.pi / 308))) / m) / (2 * np.pi)
    assert f[0] == pytest.approx(lip.node_frequency) and f[-1] == pytest.approx(top)
