"""wiperrs.simulate refuses bad input with errors naming the parameter and the allowed range;
the RK4 stability guard; non-finite runs."""

from __future__ import annotations

import importlib
import math
import re
from typing import Any

import numpy as np
import pytest

import wiperrs as w
from wiperrs.errors import InputError, SimulationError, StabilityError

# These checks use parameters chosen for their closed forms or their API, not wiper-realistic
# ones: results beyond the lip model's validity are expected here (tests/test_validity.py
# checks the warnings themselves).
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")

N = 20
DS = 0.65 / (N - 1)
RADIUS = 0.1 + DS * np.arange(N)
FORCE = np.full(N, 15.0 / N)


def sim(**kw: Any) -> w.Simulation:
    args: dict[str, Any] = {
        "normal_force": FORCE, "radius": RADIUS, "omega": 1.0, "t_end": 0.01,
        "lip": w.Lip.paper_chain(), "friction": w.Stribeck.reference(), "dt": 1e-4,
        "sample_rate": 1000.0,
    }
    args.update(kw)
    return w.simulate(**args)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"normal_force": np.r_[FORCE[:-1], np.nan]}, r"normal_force\[19\] = nan"),
        ({"normal_force": -FORCE},
         r"normal_force\[0\] = -0.75 is invalid: allowed 0 to 10000 N"),
        ({"normal_force": FORCE[:5]}, "normal_force has 5 values and radius 20"),
        ({"normal_force": (np.array([0.0, 1.0]), np.ones((3, N)))},
         r"shape \(3, 20\), expected \(2, 20\)"),
        ({"normal_force": (np.array([1.0, 0.0]), np.ones((2, N)))}, "strictly increasing"),
        ({"radius": np.r_[RADIUS[:-1], np.inf]}, r"radius\[19\] = inf"),
        ({"radius": -RADIUS}, r"radius\[0\] = -0.1 is invalid: allowed >= 0"),
        ({"radius": RADIUS ** 2}, "not equally spaced"),
        ({"radius": RADIUS[::-1]}, "increase from heel to tip"),
        ({"omega": np.nan}, "omega = nan is invalid"),
        ({"omega": (np.array([0.0, 1.0]), np.array([1.0]))},
         "omega values has length 1, expected 2"),
        ({"omega": (np.array([0.0, 0.0]), np.array([1.0, 2.0]))}, "strictly increasing"),
        ({"omega": lambda t: np.inf}, r"omega\(t\) = inf at t = 0"),
        ({"omega": "fast"}, "omega must be a real number"),
        ({"t_end": 0.0}, "t_end = 0.0 is invalid: allowed > 0"),
        ({"t_end": 1e-4}, "at least one sample interval"),
        ({"dt": -1e-4}, "dt = -0.0001 is invalid: allowed > 0"),
        ({"sample_rate": 3000.0}, "sample_rate = 3000.0 is invalid: 1/dt"),
        ({"x0": np.zeros(N + 1)}, "x0 has length 21, expected 20"),
        ({"v0": np.full(N, np.nan)}, r"v0\[0\] = nan"),
        ({"record": [0, 20]}, r"record\[1\] = 20 is out of range: allowed -20 to 19"),
        ({"record": [0.5]}, r"record\[0\] = 0.5 is invalid: allowed integer node indices"),
        ({"method": "euler"}, "method = 'euler' is invalid: allowed 'rk4' or 'dopri5'"),
        ({"method": "dopri5", "rtol": 1e-20}, r"rtol = 1e-20 is invalid: allowed in \[2.2e-14"),
        ({"method": "dopri5", "atol": 0.0}, "atol = 0.0 is invalid: allowed > 0"),
        ({"lip": None}, "lip must be a wiperrs.Lip, got NoneType"),
        ({"friction": 0.3}, "friction must be a wiperrs.Stribeck, Coulomb or ExponentialStribeck"),
        ({"node_length": 0.0}, "node_length = 0.0 is invalid: allowed 1e-09 to 10 m"),
    ],
)
def test_bad_input_is_named(kw: dict[str, Any], match: str) -> None:
    with pytest.raises(InputError, match=match):
        sim(**kw)


def test_single_node_needs_node_length() -> None:
    with pytest.raises(InputError, match="node_length is required for a single node"):
        sim(normal_force=[0.5], radius=[0.3])
    one = sim(normal_force=[0.5], radius=[0.3], node_length=0.01)
    assert one.x.shape == (11, 1)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"mass": -1.0}, "mass = -1.0 is invalid: allowed 1e-06 to 1000 kg/m"),
        ({"stiffness": 0.0}, "stiffness = 0.0 is invalid: allowed 0.001 to 1e\\+12 N/m\\^2"),
        ({"damping": np.nan}, "damping = nan is invalid"),
        ({"coupling_stiffness": -1.0},
         "coupling_stiffness = -1.0 is invalid: allowed 0 to 1e\\+09 N"),
        ({"coupling_damping": "x"}, "coupling_damping must be a real number"),
    ],
)
def test_bad_lip(kw: dict[str, Any], match: str) -> None:
    args: dict[str, Any] = {"mass": 0.15, "stiffness": 1e4}
    args.update(kw)
    with pytest.raises(InputError, match=match):
        w.Lip(**args)


def test_bad_friction_parameters() -> None:
    with pytest.raises(InputError, match=r"g3 = -10.0 is invalid: allowed 0 to 1e\+06 s/m"):
        w.Stribeck(0.25, 100, -10, 0.1, 100, 0.01)
    with pytest.raises(InputError, match=r"v_reg = 0.0 is invalid: allowed 1e-09 to 1000 m/s"):
        w.Coulomb(0.3, 0.0)
    with pytest.raises(InputError, match=r"delta = -1.0 is invalid: allowed 0.001 to 1000"):
        w.ExponentialStribeck(0.3, 0.1, 0.01, delta=-1.0)
    with pytest.raises(InputError, match="v must be an array of real numbers"):
        w.Stribeck.reference().mu("fast")


def test_stability_guard_names_the_largest_stable_dt() -> None:
    limit = w.stable_dt(FORCE, RADIUS, lip=w.Lip.paper_chain(), friction=w.Stribeck.reference())
    over = 1.02 * limit
    with pytest.raises(StabilityError, match="largest stable dt is") as info:
        sim(dt=over, sample_rate=1.0 / over, t_end=0.01)
    named = float(re.search(r"largest stable dt is (\S+) s", str(info.value)).group(1))  # type: ignore[union-attr]
    assert named == pytest.approx(limit, rel=1e-6)
    assert isinstance(info.value, ValueError)
    under = 0.98 * limit
    ok = sim(dt=under, sample_rate=1.0 / under, t_end=0.05)
    assert np.all(np.isfinite(ok.x)) and np.max(np.abs(ok.x)) < 1e-2
    # dopri5 has no fixed step to refuse.
    assert sim(dt=over, sample_rate=1.0 / over, method="dopri5").steps > 0


def test_limit_follows_the_friction_slope_and_the_chain() -> None:
    lip, law = w.Lip.paper_chain(), w.Stribeck.reference()
    m, k, c, _, cc = lip.node_values(DS)
    rate = (c + law.slope_bounds()[1] * FORCE.max() + cc * (2 + 2 * np.cos(np.pi / N))) / m
    assert w.stable_dt(FORCE, RADIUS, lip=lip, friction=law) == pytest.approx(2.78 / rate)
    # Without normal force only the chain's top frequency limits the step (2.8 / omega_max,
    # the reference damping being light).
    omega_max = 2 * np.pi * lip.mode_frequencies(N, DS)[-1]
    assert w.stable_dt(0 * FORCE, RADIUS, lip=lip, friction=law) == pytest.approx(
        2.6 / omega_max if cc * 4 / (2 * np.sqrt(m * k)) > 0.3 else 2.8 / omega_max)


def test_non_finite_state_names_time_and_node(monkeypatch: pytest.MonkeyPatch) -> None:
    # x0 = 1e308 is refused up front (beyond MAX_TRAVEL); lifted here to reach the core's own
    # report of a state that overflows.
    monkeypatch.setattr(importlib.import_module("wiperrs.dynamics.simulate"), "MAX_TRAVEL",
                        math.inf)
    x0 = np.zeros(N)
    x0[7] = 1e308
    # The overflow at node 7 spreads over the 4 stages of the first step; the error names the
    # step's end time and the lowest-index node that is not finite.
    with pytest.raises(SimulationError, match=r"non-finite at t = 0.0001 s, node [3-7] "):
        sim(x0=x0)
