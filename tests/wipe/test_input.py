"""Bad input to simulate_wipe: an InputError (a ValueError) naming the parameter."""

from __future__ import annotations

import math
from typing import Any

import pytest

from wiperrs import Blade, Design, Surface, WipePattern, simulate_wipe
from wiperrs.errors import InputError, StabilityError

# The paper's chain through the reversals leaves the linear lip (its heel travels 1.25 mm,
# past the 1 mm flip travel, and the slip runs against the conveyor for ~2 % of the time as
# the lip flips): simulate_wipe rightly warns of it. Here only that run-level warning is
# expected; tests/wipe/test_validity.py checks it, and any other warning still fails.
pytestmark = pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")

PATTERN = WipePattern(math.radians(90.0), 60.0)
SURFACE = Surface.reference()


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"duration": 0.0}, "duration = 0.0 is invalid: allowed > 0"),
        ({"duration": 1e-4}, "one sample interval"),
        ({"chunk": -1.0}, "chunk = -1.0"),
        ({"record": [0, 308]}, "record[1] = 308 is out of range"),
        ({"record": []}, "at least one node"),
        ({"record": [0.5]}, "record[0]"),
        ({"spectrum": 4}, "spectrum = 4 is invalid: allowed 8 to 16777216"),
        ({"n_angles": 1}, "n_angles = 1"),
        ({"sample_rate": 3000.0}, "whole number of steps"),
        ({"dt": -1e-4}, "dt = -0.0001"),
        ({"load": 0.0}, "load = 0.0"),
        ({"progress": "yes"}, "progress must be"),
        ({"surface": "glass"}, "surface must be a wiperrs.Surface"),
        ({"pattern": 45.0}, "pattern must be a wiperrs.WipePattern"),
        ({"design": 3.0}, "design must be a wiperrs.Design"),
        ({"blade": "reference"}, "blade must be a wiperrs.Blade"),
        ({"friction": 0.3}, "friction must be a wiperrs.Stribeck, Coulomb or ExponentialStribeck"),
        ({"spindle": (0.0,)}, "spindle"),
    ],
)
def test_bad_arguments_are_named(kwargs: dict[str, Any], words: str) -> None:
    args: dict[str, Any] = {"design": None, "surface": SURFACE, "pattern": PATTERN,
                            "duration": 0.2, "progress": False}
    args.update(kwargs)
    with pytest.raises(InputError) as info:
        simulate_wipe(**args)
    assert words in str(info.value)
    assert isinstance(info.value, ValueError)


def test_a_step_beyond_the_stability_limit_names_the_largest_stable_dt() -> None:
    with pytest.raises(StabilityError, match="largest stable dt"):
        simulate_wipe(None, SURFACE, PATTERN, 0.2, progress=False, dt=1e-3,
                      sample_rate=1000.0)


def test_the_design_supplies_the_pieces_and_keywords_win() -> None:
    design = Design.paper_chain()
    a = simulate_wipe(design, SURFACE, PATTERN, 0.1, progress=False, spectrum=False)
    assert a.sample_rate == design.sample_rate and a.dt == design.dt
    small = Blade.reference().with_(n_nodes=101, precurvature=0.9)
    b = simulate_wipe(design, SURFACE, PATTERN, 0.1, progress=False, spectrum=False,
                      sample_rate=1000.0, blade=small)
    assert b.sample_rate == 1000.0 and b.x is not None and b.x.shape == (101, 101)
