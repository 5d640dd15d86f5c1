"""``wiperrs optimise``: the optimised design file, its summary and its errors."""

import json
from pathlib import Path

import numpy as np
import pytest

import wiperrs
from wiperrs.cli import main
from wiperrs.design import Design


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)


def test_optimise_writes_a_design_that_reproduces_the_optimum(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["optimise", "--objective", "uniform-pressure", "--set",
                 "screen.curvature=0.3", "--out", "best.toml",
                 "--json", "--plot", "best.png"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["converged"] and summary["objective_after"] < summary["objective_before"]
    best = Design.from_toml("best.toml")
    c = wiperrs.solve_contact(best.blade, best.screen, best.load, best.attachment)
    assert np.std(c.pressure) / np.mean(c.pressure) == pytest.approx(
        summary["objective_after"], rel=1e-9)
    assert Path("best.png").stat().st_size > 10_000
    assert Path("best.toml").read_text().startswith("# wiperrs optimise: uniform-pressure")


def test_optimise_over_screens_prints_each(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["optimise", "--screens", "0.2,0.5", "--vary", "precurvature,attachment",
                 "--max-iterations", "60"]) in (0, 1)
    out = capsys.readouterr().out
    assert "curvature 0.2 1/m:" in out and "curvature 0.5 1/m:" in out
    assert Path("optimised.toml").exists()


@pytest.mark.parametrize(("argv", "words"), [
    (["--vary", "twist"], "unknown variable 'twist'"),
    (["--screens", "a,b"], "--screens: 'a' is not a curvature"),
    (["--knots", "x"], "--knots 'x'"),
    (["--screens", "0.2", "--wipe"], "not both"),
])
def test_optimise_bad_input(capsys: pytest.CaptureFixture[str], argv: list[str],
                            words: str) -> None:
    assert main(["optimise", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wiperrs: error: ") and words in err


def test_the_default_that_returns_the_base_says_what_to_vary(
        capsys: pytest.CaptureFixture[str]) -> None:
    main(["optimise", "--out", "best.toml"])
    out = capsys.readouterr().out
    assert "vary precurvature:" in out and "returning the base" in out
    assert "hint: uniform friction needs the attachment to move: --vary " \
           "precurvature,attachment" in out
    assert main(["optimise", "--vary", "precurvature,attachment", "--out", "best.toml"]) == 0
    out = capsys.readouterr().out
    assert "hint" not in out and "returning the base" not in out
