"""Progress bars go to a terminal only: a redirected stderr (a log, a pipe, pytest's capture)
gets none of their redraws."""

from __future__ import annotations

import math

import pytest

import wiperrs

pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")


def test_a_sweep_and_a_map_write_no_bar_to_a_redirected_stderr(
        capsys: pytest.CaptureFixture[str]) -> None:
    base = wiperrs.Design.paper_chain().replace("t_end", 0.02)
    wiperrs.sweep(base, grid={"load": [10.0, 12.0]}, progress=True)
    wiperrs.chatter.map(base, {"load": [10.0, 12.0]}, modes=2, progress=True)
    assert capsys.readouterr().err == ""


def test_the_optimiser_and_a_wipe_write_no_bar_to_a_redirected_stderr(
        capsys: pytest.CaptureFixture[str]) -> None:
    base = wiperrs.Design.reference()
    wiperrs.optimise_blade(base, objective="uniform-pressure", knots=4, max_iterations=3,
                           progress=True)
    wiperrs.simulate_wipe(None, wiperrs.Surface.reference(),
                          wiperrs.WipePattern(math.radians(90), 60), 0.2, progress=True)
    assert capsys.readouterr().err == ""
