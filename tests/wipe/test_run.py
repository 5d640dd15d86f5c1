"""simulate_wipe in memory: reversals, friction direction, the streamed reductions against
direct computations, and the integrator against SciPy on a small blade."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import welch

from wiperrs import (
    Blade,
    Lip,
    Stribeck,
    Surface,
    WipePattern,
    cases,
    contact_through_arc,
    simulate_wipe,
)

# The paper's chain through the reversals leaves the linear lip (its heel travels 1.25 mm,
# past the 1 mm flip travel, and the slip runs against the conveyor for ~2 % of the time as
# the lip flips): simulate_wipe rightly warns of it. Here only that run-level warning is
# expected; tests/wipe/test_validity.py checks it, and any other warning still fails.
pytestmark = pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")

ARC = math.radians(90.0)
#: One cycle a second: a short test run passes several reversals.
PATTERN = WipePattern(ARC, 60.0)
SURFACE = Surface.reference()


@pytest.fixture(scope="module")
def run():  # type: ignore[no-untyped-def]
    return simulate_wipe(None, SURFACE, PATTERN, 2.6, progress=False, chunk=0.3)


def test_samples_start_at_rest_and_follow_the_pattern(run) -> None:  # type: ignore[no-untyped-def]
    assert run.complete and run.store is None
    assert run.x.shape == (2601, 308) and run.t[0] == 0.0 and run.t[-1] == pytest.approx(2.6)
    assert np.all(run.x[0] == 0.0)
    np.testing.assert_allclose(run.t, np.arange(2601) / 1000.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.theta, PATTERN.theta(run.t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.omega, PATTERN.omega(run.t), rtol=0, atol=1e-11)


def test_reversals_fall_where_the_pattern_says(run) -> None:  # type: ignore[no-untyped-def]
    om = np.asarray(run.omega)
    moving = np.abs(om) > 1e-9  # a sample may sit on a reversal (omega = 0 to round-off)
    sign, tt = np.sign(om[moving]), run.t[moving]
    flips = np.flatnonzero(sign[1:] != sign[:-1])
    flip_times = 0.5 * (tt[flips] + tt[flips + 1])
    expected = run.reversals[1:]  # t = 0 is a reversal too (from rest)
    np.testing.assert_allclose(expected, [0.5, 1.0, 1.5, 2.0, 2.5])
    assert flip_times.size == expected.size
    np.testing.assert_allclose(flip_times, expected, atol=1.01e-3)
    # theta turns at the ends of the arc.
    for tr in expected:
        j = round(tr * 1000)
        outer = round(tr / 0.5) % 2 == 1
        assert run.theta[j] == pytest.approx(ARC if outer else 0.0, abs=1e-5)


def test_friction_direction_flips_with_omega(run) -> None:  # type: ignore[no-untyped-def]
    st = run.strokes
    np.testing.assert_array_equal(st.index, np.arange(5))
    np.testing.assert_array_equal(st.direction, [1, -1, 1, -1, 1])
    np.testing.assert_allclose(st.t_start, [0.0, 0.5, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(st.t_end, [0.5, 1.0, 1.5, 2.0, 2.5])
    # The lip is dragged along the wiping direction: the mean deflection of each stroke
    # has the stroke's sign at (almost) every node.
    agree = np.mean(np.sign(st.mean[1:]) == st.direction[1:, None])
    assert agree > 0.95


def test_stroke_statistics_equal_direct_ones(run) -> None:  # type: ignore[no-untyped-def]
    idx = PATTERN.stroke_index(run.t)
    for row, k in enumerate(run.strokes.index):
        sel = run.x[idx == k]
        assert run.strokes.samples[row] == sel.shape[0]
        np.testing.assert_allclose(run.strokes.mean[row], sel.mean(axis=0), rtol=1e-10,
                                   atol=1e-18)
        np.testing.assert_allclose(run.strokes.rms[row], sel.std(axis=0), rtol=1e-8,
                                   atol=1e-15)
        np.testing.assert_array_equal(run.strokes.p2p[row],
                                      sel.max(axis=0) - sel.min(axis=0))


def test_running_spectrum_equals_scipy_welch(run) -> None:  # type: ignore[no-untyped-def]
    spec = run.spectrum
    f, p = welch(run.x, fs=1000.0, window="hann", nperseg=1024, detrend="constant", axis=0)
    np.testing.assert_allclose(spec.frequency, f)
    assert spec.segments == (2601 - 1024) // 512 + 1
    np.testing.assert_allclose(spec.psd, p.T, rtol=1e-10, atol=1e-12 * p.max())
    assert spec.blade.shape == f.shape


def test_record_and_reductions_only() -> None:
    r = simulate_wipe(None, SURFACE, PATTERN, 0.6, progress=False, record=[0, 154, 307],
                      keep_samples=False, spectrum=128)
    assert r.x is None and r.record.tolist() == [0, 154, 307]
    assert r.strokes.mean.shape == (1, 3) and r.spectrum.psd.shape == (3, 65)
    full = simulate_wipe(None, SURFACE, PATTERN, 0.6, progress=False, velocity=True,
                         spectrum=False, stroke_stats=False)
    assert full.spectrum is None and full.strokes is None and full.v.shape == full.x.shape
    np.testing.assert_array_equal(r.strokes.p2p[0], np.ptp(full.x[:500][:, [0, 154, 307]],
                                                            axis=0))


def test_the_chain_matches_scipy_on_a_small_blade() -> None:
    # 13 nodes: a chain SciPy integrates to high accuracy, with the same N(theta(t)), omega(t).
    blade = Blade.reference().with_(n_nodes=13, precurvature=0.9)
    lip = Lip.paper_chain()
    law = Stribeck.reference()
    pattern = WipePattern(ARC, 90.0)
    arc = contact_through_arc(blade, SURFACE, pattern, cases.NOMINAL_LOAD, n_angles=61)
    run = simulate_wipe(None, SURFACE, pattern, 0.4, progress=False, blade=blade, lip=lip,
                        friction=law, dt=1e-5, sample_rate=1000.0)
    m, k, c, kc, cc = lip.node_values(blade.ds)
    r = blade.radius
    n = blade.n_nodes

    def lap(a: np.ndarray) -> np.ndarray:
        out = 2 * a
        out[1:] -= a[:-1]
        out[:-1] -= a[1:]
        out[0] -= a[0]
        out[-1] -= a[-1]
        return out

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        x, v = y[:n], y[n:]
        force = arc.force_at(pattern.theta(t))
        mu = np.asarray(law.mu(pattern.omega(t) * r - v))
        a = (mu * force - c * v - k * x - kc * lap(x) - cc * lap(v)) / m
        return np.concatenate([v, a])

    sol = solve_ivp(rhs, (0.0, 0.4), np.zeros(2 * n), method="DOP853", t_eval=run.t,
                    rtol=1e-10, atol=1e-13, max_step=1e-3)
    assert sol.success
    scale = np.abs(run.x).max()
    assert scale > 1e-5
    np.testing.assert_allclose(run.x, sol.y[:n].T, rtol=0, atol=1e-7 * scale)


def test_spectrogram_marks_the_reversals(run) -> None:  # type: ignore[no-untyped-def]
    f, t, s = run.spectrogram(t_start=0.2, t_end=2.4, nperseg=128)
    assert s.shape == (f.size, t.size) and t[0] > 0.2 and t[-1] < 2.4
    ax = run.plot_spectrogram(t_start=0.2, t_end=2.4, nperseg=128, f_max=300.0)
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(lines) == 4  # reversals at 0.5, 1.0, 1.5, 2.0 s
    one = run.spectrogram(3, nperseg=64)[2]
    assert one.shape[0] == 33
    run.strokes.plot()
    run.spectrum.plot()


def test_a_table_pattern_drives_the_core_as_python_evaluates_it() -> None:
    t = np.array([0.0, 0.1, 0.25, 0.4, 0.5, 0.7, 0.9, 1.1, 1.2])
    th = ARC * np.array([0.0, 0.1, 0.5, 0.9, 1.0, 0.8, 0.4, 0.1, 0.0])
    pattern = WipePattern(ARC, 50.0, np.c_[t, th], start=0.2)
    r = simulate_wipe(None, SURFACE, pattern, 1.5, progress=False, spectrum=False)
    np.testing.assert_allclose(r.theta, pattern.theta(r.t), rtol=0, atol=1e-13)
    np.testing.assert_allclose(r.omega, pattern.omega(r.t), rtol=0, atol=1e-11)
    np.testing.assert_allclose(r.strokes.t_start, [0.0, 0.5], atol=1e-12)
    np.testing.assert_array_equal(r.strokes.direction, [1, -1])
    assert r.theta.min() >= 0.2 - 1e-15 and r.theta.max() <= 0.2 + ARC + 1e-15


@pytest.mark.parametrize(("arc_deg", "per_minute", "rate"), [(80.0, 50.0, 1000.0),
                                                             (90.0, 37.0, 2000.0)])
def test_stroke_statistics_are_those_of_each_stroke_s_own_samples(
        arc_deg: float, per_minute: float, rate: float) -> None:
    # Issue 21 (1): at 50 cycles/min a sample just below a reversal was numbered two strokes
    # ahead, then one back: extra one-sample strokes and peak-to-peaks of the wrong samples.
    pattern = WipePattern(math.radians(arc_deg), per_minute)
    blade = Blade.reference().with_(n_nodes=13, precurvature=0.9)  # a long run, cheaply
    run = simulate_wipe(None, SURFACE, pattern, 120.0, sample_rate=rate, record=[0],
                        progress=False, chunk=7.3, blade=blade)
    st = run.strokes
    assert st is not None
    # The stroke of each sample from its time alone (the pattern's reversals): numbers that
    # never go back nor skip, and every stroke before the last sample's is closed.
    number = np.asarray(pattern.stroke_index(run.t))
    assert set(np.diff(number)) <= {0, 1}
    assert len(st) == number[-1], (len(st), number[-1])
    np.testing.assert_array_equal(st.index, np.arange(len(st)))
    assert st.t_end[-1] <= run.t[-1] + 1e-9
    x = np.asarray(run.x)[:, 0]
    for k in range(len(st)):
        own = number == k
        assert int(np.asarray(st.samples)[k]) == own.sum()
        assert np.asarray(st.p2p)[k, 0] == x[own].max() - x[own].min()
