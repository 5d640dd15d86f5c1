"""Implausible magnitudes (issue 21, item 3): a value no wiper has is refused with its physical
range (an :class:`~wiperrs.InputError`); a physical value outside the range
:data:`wiperrs.reference.TABLE` states is flagged with a :class:`~wiperrs.ValidityWarning`
naming the value and the range. Before: ``--set run.omega=135`` and ``--set
screen.curvature=100`` exited 0, and ``WipePattern(cycles_per_minute=1e30)``, ``start=1e30``
and ``arc=5e-324`` were accepted (the last two giving ``contact_through_arc`` identical angles).
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wiperrs import (
    Design,
    InputError,
    Lip,
    Screen,
    Stribeck,
    Surface,
    ValidityWarning,
    WipePattern,
    chatter,
    contact_through_arc,
    simulate,
    simulate_wipe,
    validity,
)
from wiperrs.cli import main

CHAIN = Design.paper_chain().with_overrides({"blade.n_nodes": 31, "t_end": 0.02})
SMALL = ["--set", "blade.n_nodes=31", "--set", "t_end=0.01"]


@pytest.fixture()
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize(("setting", "words"), [
    ("run.omega=135", "omega = 135 is invalid: allowed -50 to 50 rad/s (135 degrees per second "
                      "would be 2.356 rad/s)"),
    ("omega=-1e308", "omega = -1e+308 is invalid: allowed -50 to 50 rad/s"),
    ("screen.curvature=100", "screen.curvature = 100 is invalid: allowed -10 to 10"),
])
def test_a_magnitude_no_wiper_has_is_refused_by_the_cli(
        in_tmp: Path, capsys: pytest.CaptureFixture[str], setting: str, words: str) -> None:
    assert main(["contact", *SMALL, "--set", setting, "-o", "c.npz"]) == 2
    assert words in capsys.readouterr().err
    assert not (in_tmp / "c.npz").exists()


def test_a_physical_value_beyond_the_reference_range_is_a_warning_in_the_cli(
        in_tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["contact", *SMALL, "--set", "omega=9", "-o", "c.npz", "--json"]) == 0
    out = capsys.readouterr()
    note = ("|omega| = 9 rad/s is outside the reference range 1.57 to 3.7 rad/s")
    assert f"wiperrs: warning: {note}" in out.err
    assert json.loads(out.out)["warnings"][0].startswith(note)


def test_a_design_file_beyond_the_reference_range_warns(tmp_path: Path) -> None:
    path = CHAIN.with_overrides({"blade.ei": 1.0}).to_toml(tmp_path / "stiff.toml")
    with pytest.warns(ValidityWarning, match=r"stiff.toml: blade.ei = 1 N m\^2 is outside the "
                                             r"reference range 0.1142 to 0.3427 N m\^2"):
        Design.from_toml(path)


def test_the_reference_designs_are_inside_every_reference_range(tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        for design in (Design.reference(), Design.paper_chain()):
            assert validity.design_warnings(design) == ()
            Design.from_toml(design.to_toml(tmp_path / "d.toml"))


@pytest.mark.parametrize(("make", "words"), [
    (lambda: WipePattern(1.5, 1e30), "cycles_per_minute = 1e+30 is invalid with arc = 1.5 rad: "
                                     "the wipe peaks at 7.854e+28 rad/s, allowed at most 50"),
    (lambda: WipePattern(1.5, 45.0, start=1e30), "start = 1e+30 is invalid: allowed -2 pi to "
                                                 "2 pi rad"),
    (lambda: WipePattern(5e-324, 45.0), "arc = 4.94066e-324 is invalid: allowed 0.01 to 2 pi"),
    (lambda: Screen.arc(100.0), "curvature = 100 is invalid: allowed -10 to 10"),
    (lambda: CHAIN.replace("omega", 135.0), "omega = 135 is invalid"),
    (lambda: chatter.analyse(CHAIN, omega=1e308), "omega = 1e+308 is invalid"),
    (lambda: chatter.onset(CHAIN, "omega", (0.5, 1e308)), "omega = 1e+308 is invalid"),
])
def test_a_magnitude_no_wiper_has_is_refused(make: Any, words: str) -> None:
    with pytest.raises(InputError) as info:
        make()
    assert words in str(info.value)


def test_a_wipe_period_the_step_cannot_follow_is_refused() -> None:
    # 0.6 degrees at 3000 cycles/min peaks under 50 rad/s, but a period of 0.02 s is 200
    # steps of 1e-4 s; at 20000 cycles/min it would be 30.
    fast = WipePattern(0.01, 20000.0)
    with pytest.raises(InputError, match=r"cycles_per_minute = 20000 is invalid with dt = "
                                         r"0.0001 s: a wipe period of 0.003 s is under 100 steps"):
        simulate_wipe(CHAIN, Surface.reference(), fast, 0.01, progress=False)


def test_angles_through_the_arc_are_strictly_increasing_or_refused(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # The smallest arc far from zero still gives distinct angles on the largest grid.
    pattern = WipePattern(0.01, 45.0, start=2 * math.pi)
    theta = pattern.angles(100_000)
    assert np.all(np.diff(theta) > 0)
    # And a grid that is not strictly increasing is refused, never returned.
    monkeypatch.setattr(WipePattern, "angles", lambda self, n: np.full(n, self.start))
    with pytest.raises(InputError, match="angles must increase strictly"):
        contact_through_arc(CHAIN.blade, Surface.reference(), pattern, 10.0, n_angles=3)


@pytest.mark.parametrize("omega", [
    1e308, -1e308, 5.1e5,
    (np.array([0.0, 0.01]), np.array([1.0, 1e308])),
    lambda t: 1e6 + 0.0 * np.asarray(t),
])
def test_simulate_refuses_a_conveyor_speed_nothing_slides_at(omega: Any) -> None:
    # Before (item 11): omega = 1e308 ran, to a lip travel of 1e304 mm (a warning only). The
    # chain alone may be driven far beyond a wiper (the closed-form checks slide at 1e4 m/s),
    # up to 1e5 m/s at its farthest node (0.2 m here).
    with pytest.raises(InputError, match=r"omega.* is invalid: allowed -5e\+05 to 5e\+05 "
                                         r"rad/s \(a conveyor speed of at most 100000 m/s"):
        simulate(np.full(5, 0.05), np.linspace(0.1, 0.2, 5), omega, 0.01, lip=Lip.paper_chain(),
                 friction=Stribeck.reference(), dt=1e-4, sample_rate=1000.0)


def test_the_limits_are_physical_not_the_reference_range() -> None:
    # A slow wipe and a strongly bent screen are physical: accepted (and not flagged here).
    assert CHAIN.replace("omega", 0.5).omega == 0.5
    assert Screen.arc(2.0).curvature == 2.0


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
@pytest.mark.parametrize(("tolerance", "words"), [
    ({"rtol": 5.0}, "rtol = 5.0 is invalid: allowed in [2.2e-14 (100 eps), 1)"),
    ({"rtol": 1e-300}, "rtol = 1e-300 is invalid"),
    ({"atol": 1.0}, "atol = 1 is invalid: allowed > 0 to 0.001 m"),
])
def test_tolerances_are_checked_with_either_method(method: str, tolerance: dict[str, float],
                                                   words: str) -> None:
    # Before (issue 21, item 4): with RK4 any positive rtol passed, and atol was unbounded.
    with pytest.raises(InputError) as info:
        simulate(np.full(5, 0.05), np.linspace(0.1, 0.2, 5), 1.0, 0.01, lip=Lip.paper_chain(),
                 friction=Stribeck.reference(), dt=1e-4, sample_rate=1000.0, method=method,
                 **tolerance)
    assert words in str(info.value)
