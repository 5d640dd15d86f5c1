"""The ``wiperrs`` command: TOML round trips, outputs, JSON summaries, one-line errors."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wiperrs
from wiperrs.cli import main
from wiperrs.design import Design

#: A quick design: 31 nodes, 0.1 s.
SMALL = ["--set", "blade.n_nodes=31", "--set", "t_end=0.1"]


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)


def _json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict:  # type: ignore[type-arg]
    assert main(argv) == 0
    out = capsys.readouterr().out
    return json.loads(out)  # type: ignore[no-any-return]


def _fails(capsys: pytest.CaptureFixture[str], argv: list[str], status: int = 2) -> str:
    assert main(argv) == status
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert captured.out == ""
    assert err.startswith("wiperrs: error: ")
    assert "\n" not in err and "Traceback" not in err
    return err


# ------------------------------------------------------------------------------------- init


def test_init_writes_the_reference_design_commented(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["init"]) == 0
    assert "wrote wiperrs.toml" in capsys.readouterr().out
    text = Path("wiperrs.toml").read_text()
    assert text.startswith("# wiperrs design file")
    assert "# arm load (N)" in text and 'precurvature = "design"' in text
    assert Design.from_toml("wiperrs.toml") == Design.reference()
    err = _fails(capsys, ["init"])
    assert "wiperrs.toml exists: pass --force" in err
    Path("sub").mkdir()  # an output's folder must exist (none is made silently)
    assert main(["init", "--force", "sub/other.toml"]) == 0
    assert Path("sub/other.toml").exists()


# ---------------------------------------------------------------------------------- contact


def test_contact_round_trip_through_toml(capsys: pytest.CaptureFixture[str]) -> None:
    main(["init"])
    text = Path("wiperrs.toml").read_text().replace("curvature = 0.1\n", "curvature = 0.3\n")
    Path("low.toml").write_text(text.replace("load = 10.0\n", "load = 12.0\n"))
    capsys.readouterr()
    Path("out").mkdir()
    summary = _json(capsys, ["contact", "low.toml", "--json", "-o", "out/low.npz"])
    design = Design.from_toml("low.toml")
    direct = wiperrs.solve_contact(design.blade, design.screen, design.load, design.attachment)
    assert summary["load_N"] == 12.0
    assert summary["force_sum_N"] == pytest.approx(12.0, rel=1e-6)
    assert summary["heel_force_N"] == pytest.approx(direct.heel_force, rel=1e-12)
    assert summary["files"] == ["out/low.npz", "out/low.csv"]
    with np.load("out/low.npz") as data:
        np.testing.assert_array_equal(data["force"], direct.force)
        np.testing.assert_array_equal(data["s"], design.blade.s)
        assert float(data["load"]) == 12.0
        # the NPZ carries its design, which reads back to the same design
        Path("again.toml").write_text(str(data["design_toml"]))
    assert Design.from_toml("again.toml") == design
    with open("out/low.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["s_m", "force_N", "pressure_N_per_m", "initial_gap_m", "deflection_m",
                       "in_contact"]
    assert len(rows) == 1 + design.blade.n_nodes
    np.testing.assert_array_equal([float(r[1]) for r in rows[1:]], direct.force)


def test_contact_human_output_overrides_and_plot(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["contact", "--set", "screen.curvature=0.8", "--set", "run.load=20",
                 "--no-csv", "--plot", "p.png"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("contact: 20 N at 0.5 L, 308 nodes")
    assert "wrote contact.npz, p.png" in out
    assert not Path("contact.csv").exists() and Path("p.png").stat().st_size > 1000


# --------------------------------------------------------------------------------- simulate


def test_simulate_writes_the_history(capsys: pytest.CaptureFixture[str]) -> None:
    summary = _json(capsys, ["simulate", *SMALL, "--json"])
    # The default design is the reference, the blade in motion (5000 samples/s).
    assert summary["samples"] == 501 and summary["recorded_nodes"] == 31
    assert summary["files"] == ["simulation.npz"]
    design = Design.reference().with_overrides({"blade.n_nodes": 31, "t_end": 0.1})
    with wiperrs.validity.silenced():  # the heel sticks and slips: the run says so
        direct = wiperrs.run(design).simulation
    with np.load("simulation.npz") as data:
        np.testing.assert_array_equal(data["x"], direct.x)
        np.testing.assert_array_equal(data["t"], direct.t)
        assert float(data["sample_rate"]) == 5000.0
    assert summary["dominant_frequency_Hz"] == pytest.approx(
        wiperrs.analysis.spectrum(direct.x, sample_rate=5000.0).dominant_frequency)


def test_simulate_reports_the_runs_own_validity_warnings(
        capsys: pytest.CaptureFixture[str]) -> None:
    # Issue 21 (2): the lip run's warnings (here its travel past the flip-over, the paper's
    # chain at twice the load) reach stderr, the JSON and the .npz, not only the contact's.
    Design.paper_chain().with_overrides({"blade.n_nodes": 31, "t_end": 0.1}).to_toml("c.toml")
    assert main(["simulate", "c.toml", "--set", "run.load=20", "-o", "c.npz", "--json"]) == 0
    captured = capsys.readouterr()
    notes = json.loads(captured.out)["warnings"]
    assert any("lip travel" in n for n in notes), notes
    assert all(f"wiperrs: warning: {n}" in captured.err for n in notes)
    with np.load("c.npz") as data:
        assert list(data["warnings"]) == notes and "body_x" not in data


def test_simulate_from_a_file_with_another_law(capsys: pytest.CaptureFixture[str]) -> None:
    Path("c.toml").write_text('[blade]\nn_nodes = 21\n[friction]\nlaw = "coulomb"\n'
                              "mu_c = 0.15\nv_reg = 0.05\n[run]\nt_end = 0.05\n")
    assert main(["simulate", "c.toml", "-o", "c.npz", "--plot", "c.png"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("simulate: 101 samples x 21 nodes at 2000 Hz (rk4")
    assert Path("c.npz").exists() and Path("c.png").exists()


# --------------------------------------------------------------------------------- spectrum


def test_spectrum_of_a_design_a_saved_run_and_a_measurement(
        capsys: pytest.CaptureFixture[str]) -> None:
    fresh = _json(capsys, ["spectrum", *SMALL, "--json", "-o", "a.npz"])
    assert fresh["quantity"] == "simulated lip displacement"
    # The start-up is left out by default: of a 0.1 s run, the second half (251 samples).
    assert fresh["resolution_Hz"] == pytest.approx(5000.0 / 251)
    main(["simulate", *SMALL])
    capsys.readouterr()
    saved = _json(capsys, ["spectrum", "simulation.npz", "--json", "-o", "b.npz"])
    assert saved["dominant_frequency_Hz"] == pytest.approx(fresh["dominant_frequency_Hz"])
    with np.load("b.npz") as data:
        assert data["node_amplitude"].shape == (126, 31)
        assert str(data["window"]) == "hann"

    t = np.arange(2000) / 2000.0
    np.savetxt("bench.csv", np.c_[t, 2.0 * np.sin(2 * np.pi * 41.0 * t)], delimiter=";",
               header="time;acc", comments="")
    measured = _json(capsys, ["spectrum", "bench.csv", "--json", "-o", "m.npz"])
    assert measured["quantity"] == "measured acceleration"
    assert measured["dominant_frequency_Hz"] == pytest.approx(41.0, abs=1e-6)

    cmp = _json(capsys, ["spectrum", *SMALL, "--measured", "bench.csv", "--json",
                         "--plot", "cmp.png", "-o", "c.npz"])
    assert cmp["quantity"] == "simulated lip acceleration"
    assert 0.0 <= cmp["comparison"]["score"] <= 1.0
    assert cmp["comparison"]["measured_peaks"][0]["frequency_Hz"] == pytest.approx(41.0)
    assert Path("cmp.png").stat().st_size > 1000
    with np.load("c.npz") as data:
        assert float(data["score"]) == cmp["comparison"]["score"]


def test_spectrum_bad_sources(capsys: pytest.CaptureFixture[str]) -> None:
    Path("x.bin").write_text("")
    assert "x.bin: unknown kind of file" in _fails(capsys, ["spectrum", "x.bin"])
    np.savez("other.npz", y=np.zeros(3))
    assert "not a 'wiperrs simulate' output (no 't', 'x', 'sample_rate')" in _fails(
        capsys, ["spectrum", "other.npz"])
    Path("bad.csv").write_text("t,a\n0,1\n0.1,x\n")
    assert "bad.csv, line 3: column 2 is not a number" in _fails(capsys,
                                                                 ["spectrum", "bad.csv"])
    assert "--set applies to a design" in _fails(capsys, ["spectrum", "other.npz", *SMALL])
    assert "--t-start 5 leaves 0 samples" in _fails(capsys, ["spectrum", *SMALL,
                                                             "--t-start", "5"])


# ------------------------------------------------------------------------------------- demo


# ------------------------------------------------------------------------------- bad input


def test_bad_toml_is_one_clear_line(capsys: pytest.CaptureFixture[str]) -> None:
    Path("broken.toml").write_text("[blade\nei = 0.3\n")
    err = _fails(capsys, ["contact", "broken.toml"])
    assert err.startswith("wiperrs: error: broken.toml: invalid TOML: ")
    assert "line 1" in err


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("[blade]\neii = 0.3\n", "[blade] unknown key 'eii': allowed length"),
        ("[run]\nspeed = 2\n", "[run] unknown key 'speed': allowed load, attachment, omega"),
        ("[wiper]\n", "unknown table [wiper]"),
        ('[friction]\nlaw = "coulomb"\ng1 = 1\n', "unknown key 'g1' for law 'coulomb'"),
        ("[run]\nload = -3\n", "[run] load = -3.0 is invalid: allowed 1e-06 to 10000 N"),
        ("[run]\nload = \"3\"\n", "[run] load = '3' is invalid: allowed a number"),
    ],
)
def test_unknown_keys_are_named(capsys: pytest.CaptureFixture[str], text: str,
                                named: str) -> None:
    Path("d.toml").write_text(text)
    for command in ("contact", "simulate", "spectrum"):
        err = _fails(capsys, [command, "d.toml"])
        assert err.startswith("wiperrs: error: d.toml: ")
        assert named in err


def test_bad_command_lines(capsys: pytest.CaptureFixture[str]) -> None:
    assert "unknown design parameter 'screen.radius': valid names are" in _fails(
        capsys, ["contact", "--set", "screen.radius=2"])
    assert "expected NAME=VALUE" in _fails(capsys, ["contact", "--set", "load"])
    assert "invalid choice: 'frob'" in _fails(capsys, ["frob"])
    assert "the following arguments are required: COMMAND" in _fails(capsys, [])
    assert "nothere.toml: cannot be read" in _fails(capsys, ["simulate", "nothere.toml"])
    assert "1/dt" in _fails(capsys, ["simulate", "--set", "dt=3e-4"])
    assert "largest stable dt" in _fails(capsys, ["simulate", *SMALL, "--set", "dt=1e-3",
                                                  "--set", "sample_rate=1000"])


def test_the_installed_command_never_shows_a_traceback(tmp_path: Path) -> None:
    Path("bad.toml").write_text("[blade]\nfoo = 1\n")
    proc = subprocess.run([sys.executable, "-m", "wiperrs.cli", "contact", "bad.toml"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "unknown key 'foo'" in proc.stderr
    version = subprocess.run([sys.executable, "-m", "wiperrs.cli", "--version"],
                             capture_output=True, text=True, check=False)
    assert version.stdout.strip() == f"wiperrs {wiperrs.__version__}"
