"""Messages that name the parameter at fault (issue 21, item 11). Before: a far-out spindle or
offset spoke of "x, y" or "heights[0]"; a radius one node short blamed normal_force; x0 or v0 of
1e308 ran and failed later as a SimulationError; a masked array with nothing masked was read
as its data by 13 entry points, although the README says masked arrays are refused.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from wiperrs import (
    Blade,
    InputError,
    Lip,
    Screen,
    Stribeck,
    Surface,
    WipePattern,
    analysis,
    chatter,
    contact_through_arc,
    simulate,
    simulate_wipe,
    stable_dt,
)

BLADE = Blade.reference()
SURFACE = Surface.reference()
PATTERN = WipePattern(math.radians(80.0), 50.0)
FORCE, RADIUS = np.full(5, 0.05), np.linspace(0.1, 0.2, 5)
LIP, LAW = Lip.paper_chain(), Stribeck.reference()


def _sim(**kw: Any) -> Any:
    args = {"normal_force": FORCE, "radius": RADIUS, "omega": 1.0, "t_end": 0.01, "lip": LIP,
            "friction": LAW, "dt": 1e-4, "sample_rate": 1000.0, **kw}
    return simulate(**args)


@pytest.mark.parametrize(("where", "words"), [
    ({"spindle": (1e308, 0.0)}, "spindle[0] = 1e+308 is invalid: allowed -10 to 10 m"),
    ({"offset": 1e3}, "offset = 1000 is invalid: allowed -10 to 10 m"),
    ({"offset": -1e308}, "offset = -1e+308 is invalid"),
    ({"spindle": (9.0, 9.0)}, "spindle = (9.0, 9.0), offset = 0 m: at wipe angle 0 rad the "
                              "blade line runs off this surface"),
    ({"offset": 9.5}, "offset = 9.5 m: at wipe angle 0 rad the blade line runs off"),
])
@pytest.mark.parametrize("call", [
    lambda kw: contact_through_arc(BLADE, SURFACE, PATTERN, 10.0, n_angles=3, **kw),
    lambda kw: SURFACE.profile(BLADE, 0.0, **kw),
    lambda kw: simulate_wipe(None, SURFACE, PATTERN, 0.01, progress=False, **kw),
], ids=["contact_through_arc", "Surface.profile", "simulate_wipe"])
def test_a_far_out_blade_line_names_the_spindle_or_the_offset(
        call: Callable[[dict[str, Any]], Any], where: dict[str, Any], words: str) -> None:
    with pytest.raises(InputError) as info:
        call(where)
    text = str(info.value)
    assert words in text
    assert "x, y" not in text and "heights[" not in text


@pytest.mark.parametrize("call", [
    lambda: _sim(radius=RADIUS[:4]),
    lambda: _sim(radius=RADIUS[:4], normal_force=(np.array([0.0, 1.0]), np.ones((2, 5)))),
    lambda: stable_dt(FORCE, RADIUS[:4], lip=LIP, friction=LAW),
    lambda: chatter.analyse_forces(FORCE, RADIUS[:4], 1.0, lip=LIP, friction=LAW),
], ids=["simulate", "simulate(table)", "stable_dt", "analyse_forces"])
def test_forces_and_radii_of_different_lengths_name_both(call: Callable[[], Any]) -> None:
    with pytest.raises(InputError, match=r"normal_force( forces)? has 5 (values|columns) and "
                                         r"radius 4: both give one value per node"):
        call()


@pytest.mark.parametrize(("name", "bound"), [("x0", "1"), ("v0", "100000")])
@pytest.mark.parametrize("value", [1e308, -1e308])
def test_an_initial_state_no_lip_has_is_refused_up_front(name: str, bound: str,
                                                         value: float) -> None:
    # Before: accepted, then SimulationError "non-finite at t = 0.0001 s".
    with pytest.raises(InputError) as info:
        _sim(**{name: np.full(5, value)})
    assert f"{name}[0] = {value:g} is invalid: allowed -{bound} to {bound}" in str(info.value)


def _clean(n: int) -> np.ma.MaskedArray[Any, Any]:
    return np.ma.masked_array(np.full(n, 0.5))  # nothing masked


@pytest.mark.parametrize("call", [
    lambda: _sim(normal_force=_clean(5)),
    lambda: _sim(x0=_clean(5)),
    lambda: Screen.varying(_clean(308)),
    lambda: analysis.peak_to_peak(np.arange(8.0), _clean(8)),
    lambda: LAW.mu(_clean(4)),
    lambda: PATTERN.theta(_clean(3)),
    lambda: WipePattern(1.5, 45.0, np.ma.masked_array([[0.0, 0.0], [0.5, 1.5], [60 / 45, 0.0]])),
    lambda: contact_through_arc(BLADE, SURFACE, np.ma.masked_array([0.1, 0.2]), 10.0),
    lambda: chatter.analyse_forces(_clean(5), RADIUS, 1.0, lip=LIP, friction=LAW),
], ids=["simulate(normal_force)", "simulate(x0)", "Screen.varying", "peak_to_peak", "mu",
        "WipePattern.theta", "WipePattern(motion)", "contact_through_arc", "analyse_forces"])
def test_a_masked_array_is_refused_even_with_nothing_masked(call: Callable[[], Any]) -> None:
    with pytest.raises(InputError, match=r"masked array.*refused"):
        call()
