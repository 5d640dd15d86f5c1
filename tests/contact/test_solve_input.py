"""Bad input to the contact solver: a ValueError naming the parameter and the allowed range."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import wiperrs
from wiperrs import Blade, Screen, solve_contact, solve_contact_many
from wiperrs.errors import InputError

REF = Blade.reference()


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("length", math.nan, "length"),
        ("length", -0.65, "allowed 0.01 to 10 m"),
        ("length", 1e300, "allowed 0.01 to 10 m"),
        ("length", 10**309, "beyond the float range"),
        ("n_nodes", 2, "allowed 3 to 1000000"),
        ("n_nodes", 3.5, "integer"),
        ("n_nodes", 10**12, "allowed 3 to 1000000"),
        ("ei", 0.0, "allowed 0.0001 to 1000 N m^2"),
        ("ei", 1e300, "allowed 0.0001 to 1000 N m^2"),
        ("ei", -1.0, "ei"),
        ("foundation_stiffness", 0.0, "foundation_stiffness"),
        ("foundation_stiffness", math.inf, "finite"),
        ("foundation_stiffness", 1e-300, "allowed 1 to 1e+08 N/m^2"),
        ("connector_length", -0.01, ">= 0"),
        ("connector_length", 0.7, "length"),
        ("connector_stiffness_factor", 0.5, "allowed 1 to 1e+06"),
        ("heel_radius", -0.1, "heel_radius"),
        ("precurvature", np.ones(307), "length 307, expected 308"),
        ("precurvature", np.r_[np.ones(307), np.nan], "precurvature[307]"),
    ],
)
def test_bad_blade_fields_are_named(field: str, value: Any, words: str) -> None:
    with pytest.raises(ValueError, match=field.split("_")[0]) as info:
        REF.with_(**{field: value})
    assert words in str(info.value)
    assert isinstance(info.value, InputError)


@pytest.mark.parametrize(
    ("load", "attachment", "words"),
    [
        (0.0, 0.5, "load = 0.0 is invalid: allowed 1e-06 to 10000 N"),
        (1e300, 0.5, "load = 1e+300 is invalid: allowed 1e-06 to 10000 N"),
        (-3.0, 0.5, "load"),
        (math.nan, 0.5, "load"),
        (15.0, 0.0, "attachment = 0.0 is invalid: allowed in (0, 1)"),
        (15.0, 1.0, "attachment"),
        (15.0, math.nan, "attachment"),
    ],
)
def test_bad_load_and_attachment(load: float, attachment: float, words: str) -> None:
    with pytest.raises(InputError) as info:
        solve_contact(REF, Screen.arc(0.5), load, attachment)
    assert words in str(info.value)


def test_bad_screens() -> None:
    with pytest.raises(InputError, match="curvature"):
        Screen.arc(math.nan)
    with pytest.raises(InputError, match="exactly one"):
        Screen()
    with pytest.raises(InputError, match="heights"):
        Screen.profile(np.zeros((3, 3)))
    with pytest.raises(InputError, match="length 10, expected 308"):
        solve_contact(REF, Screen.profile(np.zeros(10)), 15.0)
    with pytest.raises(InputError, match="one kind"):
        solve_contact_many(REF, [Screen.arc(0.5), Screen.profile(np.zeros(308))], 15.0)
    with pytest.raises(InputError, match="n_threads"):
        solve_contact_many(REF, [Screen.arc(0.5)], 15.0, n_threads=0)
    with pytest.raises(InputError, match="Screen"):
        solve_contact(REF, 0.5, 15.0)  # type: ignore[arg-type]


def test_core_validates_on_its_own() -> None:
    # The binding passes arrays straight to the core: the core names the parameter too.
    def solver(ei: float) -> wiperrs._core.ContactSolver:
        return wiperrs._core.ContactSolver(
            length=0.65, n_nodes=10, ei=ei, connector_length=0.0,
            connector_stiffness_factor=1.0, foundation_stiffness=6e3, attachment=0.5)

    with pytest.raises(InputError, match="ei = -1 is invalid"):
        solver(-1.0)
    with pytest.raises(InputError, match="screen_kind"):
        solver(1.0).solve(precurvature=np.zeros(10), screen_kind="bumpy",
                          screen=np.zeros(10), load=1.0)
    with pytest.raises(InputError, match="precurvature has length 9, expected 10"):
        solver(1.0).solve(precurvature=np.zeros(9), screen_kind="curvature",
                          screen=np.zeros(10), load=1.0)
