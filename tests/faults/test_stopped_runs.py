"""Ctrl-C in the optimiser and the demo, and the CLI's output folders (issue 21, items 12 and
13). Before: ``optimise_blade`` returned on Ctrl-C in most runs but raised when the signal
fell between its stages, and said so only in its message; ``wiperrs optimise`` exited 0 and
wrote its output; ``--out /nonexistent/dir/c.npz`` created the folder, ``--out afile/c.npz``
said "(File exists)", and a Ctrl-C in ``demo`` left an empty folder.

The interrupts are raised where a Ctrl-C lands (inside the optimiser's stages, inside the
demo's study), so each case is deterministic; tests/faults/test_interrupt.py sends real
signals.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import wiperrs
from wiperrs import Design
from wiperrs.cli import main
from wiperrs.optimise import optimise as optimise_module

SMALL = ["--set", "blade.n_nodes=31", "--set", "t_end=0.01"]
CHAIN = Design.paper_chain().with_overrides({"blade.n_nodes": 31})


def _interrupt(*_: Any, **__: Any) -> Any:
    raise KeyboardInterrupt


@pytest.mark.parametrize("where", ["minimize", "feasible"])
def test_ctrl_c_in_the_optimiser_returns_the_best_point_marked_interrupted(
        monkeypatch: pytest.MonkeyPatch, where: str) -> None:
    # "feasible" is called between the stages, where a Ctrl-C used to escape as an exception.
    if where == "minimize":
        import scipy.optimize
        monkeypatch.setattr(scipy.optimize, "minimize", _interrupt)
    else:
        monkeypatch.setattr(optimise_module._Run, "feasible", _interrupt)
    try:
        best = wiperrs.optimise_blade(CHAIN, knots=6, max_iterations=3, progress=False)
    except KeyboardInterrupt:  # would stop the whole pytest session
        pytest.fail("the KeyboardInterrupt escaped optimise_blade")
    assert best.interrupted and not best.converged
    assert best.message.startswith("interrupted (KeyboardInterrupt)")
    # The best feasible point so far (here the base's own point), never worse than the base.
    assert best.objective <= float(best.objective_before.max()) * (1 + 1e-9)


def test_an_uninterrupted_optimum_is_not_marked() -> None:
    best = wiperrs.optimise_blade(CHAIN, knots=6, max_iterations=3, progress=False)
    assert best.interrupted is False


@pytest.fixture()
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_ctrl_c_in_wiperrs_optimise_exits_130_and_writes_nothing(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    import scipy.optimize
    monkeypatch.setattr(scipy.optimize, "minimize", _interrupt)
    assert main(["optimise", *SMALL, "--knots", "6", "--out", "best.toml"]) == 130
    assert capsys.readouterr().err == "wiperrs: interrupted\n"
    assert list(in_tmp.iterdir()) == []


def test_ctrl_c_in_the_demo_leaves_no_empty_folder(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    from wiperrs.study import demo
    monkeypatch.setattr(demo, "robustness_study", _interrupt)
    assert main(["demo", "--out", "new/demo", "--quick"]) == 130
    assert not (in_tmp / "new" / "demo").exists()
    # A folder that was there already is left as it was.
    (in_tmp / "mine").mkdir()
    assert main(["demo", "--out", "mine", "--quick"]) == 130
    assert (in_tmp / "mine").is_dir()


@pytest.mark.parametrize(("out", "words"), [
    ("nowhere/dir/c.npz", "--out nowhere/dir/c.npz: the folder nowhere/dir does not exist: "
                          "create it first"),
    ("afile/c.npz", "--out afile/c.npz: afile is a file, not a folder"),
    ("afile/sub/c.npz", "--out afile/sub/c.npz: afile is a file, not a folder"),
])
def test_an_output_folder_must_exist_and_be_a_folder(
        in_tmp: Path, capsys: pytest.CaptureFixture[str], out: str, words: str) -> None:
    (in_tmp / "afile").write_text("x")
    assert main(["contact", *SMALL, "--out", out]) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1
    assert sorted(p.name for p in in_tmp.iterdir()) == ["afile"]  # nothing made


def test_an_output_into_an_existing_folder_is_written(in_tmp: Path) -> None:
    (in_tmp / "sub").mkdir()
    assert main(["contact", *SMALL, "--out", "sub/c.npz"]) == 0
    assert (in_tmp / "sub" / "c.npz").is_file() and (in_tmp / "sub" / "c.csv").is_file()
