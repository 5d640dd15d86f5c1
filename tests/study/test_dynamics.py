"""The dynamics part of the study and the whole demo: the measures against signals whose answer
is known, verdicts that follow their inputs, and the demo's files, report and strict JSON."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wiperrs
from wiperrs import analysis, reference, study
from wiperrs.study import measures
from wiperrs.study.dynamics import uniform_friction, uniform_load

FS = 2000.0
T = np.arange(0.0, 1.9, 1.0 / FS)


def test_pulse_depth_tells_beats_from_decays() -> None:
    decay = np.exp(-12 * T) * np.cos(2 * np.pi * 41 * T) + 0.3
    steady = np.cos(2 * np.pi * 41 * T)
    beats = (np.cos(2 * np.pi * 41 * T) + np.cos(2 * np.pi * 43 * T)) * np.exp(-T)
    assert measures.pulse_depth(decay, FS) < 0.01
    assert measures.pulse_depth(steady, FS) < 0.05
    assert measures.pulse_depth(beats, FS) > 0.9


def test_harmonics_are_not_counted_as_other_frequencies() -> None:
    x = (np.sin(2 * np.pi * 40 * T) + 0.3 * np.sin(2 * np.pi * 80 * T)
         + 0.2 * np.sin(2 * np.pi * 120 * T) + 0.2 * np.sin(2 * np.pi * 57 * T))
    spec = analysis.spectrum(x, sample_rate=FS)
    peaks = analysis.find_peaks(spec, relative_prominence=measures.PEAK_FRACTION, f_min=1.0)
    found = measures.distinct_frequencies(peaks)
    assert len(found) == 2
    assert found[0] == pytest.approx(40, abs=0.5) and found[1] == pytest.approx(57, abs=0.5)


def test_higher_mode_share_of_chain_motions() -> None:
    n = 50
    shape = np.cos(np.pi * (np.arange(n) + 0.5) / n)  # the free chain's first mode
    wave = np.sin(2 * np.pi * 41 * T)[:, None]
    assert measures.higher_mode_share(wave * np.ones(n)) == pytest.approx(0.0, abs=1e-12)
    assert measures.higher_mode_share(wave * shape) == pytest.approx(1.0, abs=1e-12)


def test_uniform_friction_makes_mu_n_uniform_per_length() -> None:
    d = study.Recipe().design(t_end=0.6)
    force = uniform_friction(d)
    assert force.sum() == pytest.approx(d.load)
    w = np.full(d.blade.n_nodes, d.blade.ds)
    w[[0, -1]] /= 2
    per_length = np.asarray(d.friction.mu(d.omega * d.blade.radius)) * force / w
    np.testing.assert_allclose(per_length, per_length.mean(), rtol=1e-12)
    np.testing.assert_allclose(uniform_load(d) / w, d.load / d.blade.length, rtol=1e-12)


@pytest.fixture(scope="module")
def slow_and_reference() -> tuple[study.DynamicsStudy, study.DynamicsStudy]:
    contacts = study.contact_study()
    slow = study.dynamics_study(study.Recipe(omega=1.0).design(t_end=1.0), contacts)
    ref = study.dynamics_study(study.Recipe().design(t_end=1.0), contacts)
    return slow, ref


def test_the_heel_finding_follows_where_the_heel_slides(
        slow_and_reference: tuple[study.DynamicsStudy, study.DynamicsStudy]) -> None:
    # At 1 rad/s the heel slides at 0.12 m/s, on the steep falling branch: it vibrates longer
    # and more than the tip. At the reference speed it slides near the friction minimum.
    slow, ref = slow_and_reference
    assert study.dynamics_findings(slow)[1].holds
    assert not study.dynamics_findings(ref)[1].holds


def test_swapping_the_curvature_cases_flips_finding_6(
        slow_and_reference: tuple[study.DynamicsStudy, study.DynamicsStudy]) -> None:
    slow, _ = slow_and_reference
    before = study.dynamics_findings(slow)[0].checks[0].holds
    swapped = dataclasses.replace(slow, by_curvature=slow.by_curvature[::-1])
    after = study.dynamics_findings(swapped)[0].checks[0].holds
    assert before and not after


def test_the_single_node_has_one_frequency(
        slow_and_reference: tuple[study.DynamicsStudy, study.DynamicsStudy]) -> None:
    slow, _ = slow_and_reference
    f8 = study.dynamics_findings(slow)[2]
    assert f8.checks[0].holds
    lip = slow.design.lip
    f = f8.numbers["single_node_frequencies_Hz"]
    assert isinstance(f, list) and f[0] == pytest.approx(lip.node_frequency, rel=0.03)


#: Per saved figure of the demo: its texts that reach outside the canvas (cut off).
CUT_TEXTS: dict[str, list[str]] = {}


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, study.DemoResult]:
    from matplotlib.figure import Figure

    from wiperrs._common.style import texts_outside

    out = tmp_path_factory.mktemp("demo")
    save = Figure.savefig

    def checked(fig: Figure, fname: object, *args: object, **kwargs: object) -> None:
        CUT_TEXTS[Path(str(fname)).name] = texts_outside(fig)  # as drawn, at its own size
        save(fig, fname, *args, **kwargs)  # type: ignore[arg-type]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Figure, "savefig", checked)
        return out, study.run_demo(out, quick=True)


def test_no_demo_figure_cuts_off_a_text(demo: tuple[Path, study.DemoResult]) -> None:
    out, result = demo
    pngs = {p.name for p in result.files if p.suffix == ".png"}
    assert pngs and pngs <= set(CUT_TEXTS)
    assert {name: cut for name, cut in CUT_TEXTS.items() if cut} == {}
    # The report gives each figure a caption saying what to look for.
    report = (out / "report.md").read_text()
    for name in pngs:
        line = next(x for x in report.splitlines() if x.startswith(f"- [{name}]"))
        assert len(line) > len(name) * 2 + 30, line


def test_demo_writes_its_figures_report_and_strict_json(
        demo: tuple[Path, study.DemoResult]) -> None:
    out, result = demo
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == sorted(p.name for p in result.files if p.suffix == ".png")
    for number in ("06", "09", "10", "12a", "13", "15", "16", "17", "18", "19"):
        assert any(p.startswith(f"fig{number}_") for p in pngs), number
    assert all((out / p).stat().st_size > 10_000 for p in pngs)

    def no_nan(token: str) -> float:
        raise AssertionError(f"bare {token} in results.json")

    data = json.loads((out / "results.json").read_text(), parse_constant=no_nan)
    assert [f["number"] for f in data["findings"]] == list(range(1, 10))
    for f in data["findings"]:
        assert f["variants"] == len(study.neighbourhood())
        assert all(c["numbers"] for c in f["checks"])


def test_report_gives_each_verdict_its_numbers_and_robustness(
        demo: tuple[Path, study.DemoResult]) -> None:
    out, result = demo
    report = (out / "report.md").read_text()
    for f in result.findings:
        k, n = f.robustness
        assert f"### Finding {f.number}: " in report and f"({k} of {n} variants)" in report
    for v in reference.TABLE:
        assert f"`{v.name}`" in report
    assert "## Where the findings hold" in report and "## Validity" in report
    # A quick run says so at the top, and what it shortened.
    head = report.splitlines()[2]
    assert head.startswith("> **A quick run** (`wiperrs demo --quick`): speed steps of 0.6 s "
                           "instead of 2 s") and "25 wipe angles" in head, head


def test_cli_demo_quick_end_to_end(tmp_path: Path) -> None:
    out = tmp_path / "cli-demo"
    # The one whole CLI demo of the suite (each takes a minute): its text summary says what
    # the same run's results.json holds, finding by finding.
    proc = subprocess.run([sys.executable, "-m", "wiperrs.cli", "demo", "--quick", "--out",
                           str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (out / "report.md").exists()
    assert "findings hold on the paper's chain" in proc.stdout, proc.stdout
    assert "dynamic ones on the blade in motion" in proc.stdout, proc.stdout
    data = json.loads((out / "results.json").read_text())
    for f in data["findings"]:
        verdict = "holds" if f["holds"] else "does NOT hold"
        assert (f"finding {f['number']}: {verdict} (holds in {f['holds_in_variants']} of "
                f"{f['variants']} variants)") in proc.stdout


def test_demo_judges_the_blade_in_motion_beside_the_chain(
        demo: tuple[Path, study.DemoResult]) -> None:
    out, result = demo
    from wiperrs.study.two_layer import two_layer_neighbourhood

    assert (out / "fig24_two_layer_modes.png").stat().st_size > 10_000
    assert (out / "fig25_two_layer_spectra.png").stat().st_size > 10_000
    moving = result.results["blade_in_motion"]
    assert [f["number"] for f in moving["findings"]] == [6, 7, 8, 9]
    assert all(f["variants"] == len(two_layer_neighbourhood()) for f in moving["findings"])
    # The body's modes are the blade's own: the lowest is the yaw on the arm, far below the
    # chain's 41 Hz node, and the lip tip rings at sqrt(k_l / m_l) / 2 pi.
    lip = wiperrs.Lip.reference()
    assert moving["lip_tip_frequency_Hz"] == pytest.approx(lip.node_frequency, rel=1e-12)
    assert moving["body_mode_frequencies_Hz"][0] < 10.0
    report = (out / "report.md").read_text()
    assert "## The paper's chain and the blade in motion" in report
    for f in moving["findings"]:
        chain = next(c for c in result.findings if c.number == f["number"])
        if chain.holds != f["holds"] or any(
                a.holds != b["holds"] for a, b in zip(chain.checks, f["checks"], strict=True)):
            assert f"Finding {f['number']} differs between the models:" in report
