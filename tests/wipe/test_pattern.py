"""Wipe kinematics: theta(t), omega(t) and the reversals where the pattern puts them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wiperrs import WipePattern
from wiperrs.errors import InputError

ARC = math.radians(90.0)


def test_sinusoid_reverses_at_both_ends_every_half_period() -> None:
    p = WipePattern(ARC, 45.0, start=0.1)
    T = 60.0 / 45.0
    assert p.period == pytest.approx(T)
    assert p.theta(0.0) == 0.1 and p.omega(0.0) == 0.0
    assert p.theta(T / 2) == pytest.approx(0.1 + ARC, abs=1e-15)
    np.testing.assert_allclose(p.reversals(3 * T), np.arange(7) * T / 2, atol=1e-12)
    t = np.linspace(0.0, 3 * T, 30001)
    om = p.omega(t)
    # omega changes sign exactly at the reversals, > 0 outwards.
    signs = np.sign(om[np.abs(om) > 1e-9])
    flips = np.count_nonzero(np.diff(signs))
    assert flips == 5
    assert np.all(om[(t % T > 1e-6) & (t % T < T / 2 - 1e-6)] > 0)
    th = p.theta(t)
    assert th.min() == pytest.approx(0.1, abs=1e-12) and th.max() == pytest.approx(0.1 + ARC)
    # omega is d theta / dt.
    np.testing.assert_allclose(np.gradient(th, t)[1:-1], om[1:-1], atol=2e-4 * np.abs(om).max())
    assert p.stroke_index(0.0) == 0 and p.stroke_index(T / 2 + 1e-9) == 1
    assert p.stroke_index(T + 1e-9) == 2


def test_a_table_reverses_at_its_extremes_without_overshoot() -> None:
    T = 1.2
    # A faster outward stroke (0.5 s) than return (0.7 s).
    t = np.array([0.0, 0.1, 0.25, 0.4, 0.5, 0.7, 0.9, 1.1, 1.2])
    th = ARC * np.array([0.0, 0.1, 0.5, 0.9, 1.0, 0.8, 0.4, 0.1, 0.0])
    p = WipePattern(ARC, 60.0 / T, np.c_[t, th])
    assert p.kind == "table" and p.outer_reversal_phase == 0.5
    np.testing.assert_allclose(p.reversals(2 * T), [0.0, 0.5, 1.2, 1.7, 2.4], atol=1e-12)
    # Through the knots, periodic, inside the arc, omega zero at both reversals.
    np.testing.assert_allclose(p.theta(t), th, atol=1e-15)
    np.testing.assert_allclose(p.theta(t + T), th, atol=1e-14)
    dense = np.linspace(0.0, 2 * T, 20001)
    theta = p.theta(dense)
    assert theta.min() >= -1e-15 and theta.max() <= ARC + 1e-15
    assert p.omega(0.5) == 0.0 and p.omega(0.0) == 0.0 and p.omega(T) == 0.0
    om = p.omega(dense)
    phase = dense % T
    assert np.all(om[(phase > 1e-6) & (phase < 0.5 - 1e-6)] > 0)
    assert np.all(om[(phase > 0.5 + 1e-6) & (phase < T - 1e-6)] < 0)
    # omega is continuous (C1 curve): no jumps larger than the local change.
    assert np.max(np.abs(np.diff(om))) < 0.01 * np.abs(om).max()
    np.testing.assert_allclose(np.gradient(theta, dense)[1:-1], om[1:-1],
                               atol=1e-3 * np.abs(om).max())


def test_a_table_of_the_sinusoid_reproduces_it() -> None:
    p = WipePattern(ARC, 45.0)
    t = np.linspace(0.0, p.period, 81)
    q = WipePattern(ARC, 45.0, np.c_[t, p.theta(t)])
    dense = np.linspace(0.0, 2 * p.period, 5001)
    np.testing.assert_allclose(q.theta(dense), p.theta(dense), atol=2e-4)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"arc": 0.0}, "arc = 0 is invalid: allowed 0.01 to 2 pi rad (2 pi excluded)"),
        ({"arc": 7.0}, "arc = 7 is invalid"),
        ({"arc": math.nan}, "arc"),
        ({"cycles_per_minute": 0.0}, "cycles_per_minute = 0.0 is invalid: allowed > 0"),
        ({"cycles_per_minute": -45.0}, "cycles_per_minute"),
        ({"motion": "square"}, "motion = 'square'"),
        ({"start": math.inf}, "start"),
        ({"motion": np.zeros((3, 3))}, "shape (m, 2)"),
        ({"motion": [[0.0, 0.0], [0.5, ARC], [1.0, 0.0]]}, "t[-1] = 1.0 is invalid"),
        ({"motion": [[0.1, 0.0], [0.5, ARC], [60 / 45, 0.0]]}, "t[0] = 0.1"),
        ({"motion": [[0.0, 0.0], [0.0, ARC], [60 / 45, 0.0]]}, "increase strictly"),
        ({"motion": [[0.0, 0.0], [0.5, 1.0], [60 / 45, 0.0]]}, "must reach arc"),
        ({"motion": [[0.0, 0.1], [0.5, ARC], [60 / 45, 0.0]]}, "start and end at"),
        ({"motion": [[0.0, 0.0], [0.3, ARC], [0.5, 0.5], [0.7, 1.0], [60 / 45, 0.0]]},
         "rise strictly"),
        ({"motion": [[0.0, 0.0], [0.5, math.nan], [60 / 45, 0.0]]}, "motion[1, 1]"),
    ],
)
def test_bad_patterns_are_named(kwargs: dict[str, object], words: str) -> None:
    args: dict[str, object] = {"arc": ARC, "cycles_per_minute": 45.0}
    args.update(kwargs)
    with pytest.raises(InputError) as info:
        WipePattern(**args)  # type: ignore[arg-type]
    assert words in str(info.value)
    assert isinstance(info.value, ValueError)


def test_pattern_plots_with_reversals() -> None:
    ax = WipePattern(ARC, 45.0).plot(cycles=1.0)
    assert len([ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]) == 3
