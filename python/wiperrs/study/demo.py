"""The paper's study on the built-in reference design (``wiperrs demo``).

Each part computes its results, judges the findings of the paper from the numbers it measured
(never by hand) on the reference design and on its neighbourhood of variants, and writes
figures. :func:`run_demo` runs every part and writes ``results.json`` and ``report.md`` beside
the figures.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from .._common.json import dumps
from .._common.style import save
from . import stability
from . import wipe as study_wipe
from .contact import contact_figures, contact_results
from .dynamics import dynamics_results
from .figures import dynamics_figures, fig18_robustness, fig19_scans
from .optimised import optimised_part
from .report import scan_section, write_report
from .robustness import foundation_scan, robustness_study, speed_scan
from .stability import linear_notes, stability_figures, stability_results, stability_study
from .two_layer import two_layer_study
from .two_layer_figures import two_layer_figures
from .two_layer_report import model_section, two_layer_results
from .types import Finding


@dataclass
class DemoResult:
    """What :func:`run_demo` wrote and found."""

    out: Path
    files: list[Path] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    results: dict[str, Any] = field(default_factory=dict)
    seconds: float = 0.0


Progress = Callable[[str], None]

#: Simulated seconds of each speed-step run: the default demo and ``--quick``.
FULL_SECONDS = 2.0
QUICK_SECONDS = 0.6
#: Seconds of whole-cycle wiping: the default demo and ``--quick``.
FULL_WIPE_SECONDS = 8.0
QUICK_WIPE_SECONDS = 2.0


def _quiet(_: str) -> None:
    pass


def quick_note() -> list[str]:
    """The report's first lines after a ``--quick`` run: what it shortened or left out."""
    speeds, loads = stability.QUICK_MAP
    full = len(stability.MAP_SPEEDS) * len(stability.MAP_LOADS)
    return [f"> **A quick run** (`wiperrs demo --quick`): speed steps of {QUICK_SECONDS:g} s "
            f"instead of {FULL_SECONDS:g} s, {QUICK_WIPE_SECONDS:g} s of whole-cycle wiping "
            f"instead of {FULL_WIPE_SECONDS:g} s, a stability map of {len(speeds) * len(loads)} "
            f"designs instead of {full}, and {stability.QUICK_WIPE_ANGLES} wipe angles of "
            f"linear stability instead of {stability.WIPE_ANGLES}. The variants, findings and "
            "checks are the same; `wiperrs demo` runs the full study.", ""]


def _finding_results(f: Finding) -> dict[str, Any]:
    k, n = f.robustness
    return {"number": f.number, "statement": f.statement, "holds": f.holds,
            "holds_in_variants": k, "variants": n, "by_variant": f.variants,
            "checks": [asdict(c) | {"by_variant": f.check_variants[i]}
                       for i, c in enumerate(f.checks)],
            "linear": f.linear, "note": f.note}


def run_demo(out: Path | str = "wiperrs-demo", *, quick: bool = False,
             progress: Progress | None = None) -> DemoResult:
    """Run the paper's study on the reference design and write figures, results and report.

    Parameters
    ----------
    out
        Output folder (created if missing; removed again if the run stops, by Ctrl-C or an
        error, before writing anything into it).
    quick
        Shorter runs (the variants and checks are the same): what the tests run.
    progress
        Called with a short message as each part starts (``None``: silent).
    """
    say = progress or _quiet
    out = Path(out)
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)  # at once: a folder that cannot be made fails now
    try:
        return _study(out, quick, say)
    except BaseException:
        # Ctrl-C (or a failure) before anything was written leaves no empty folder behind.
        if created and out.is_dir() and not any(out.iterdir()):
            out.rmdir()
        raise


def _study(out: Path, quick: bool, say: Progress) -> DemoResult:
    """The study itself, writing into ``out`` (which exists)."""
    start = time.perf_counter()
    result = DemoResult(out=out)
    t_end = QUICK_SECONDS if quick else FULL_SECONDS
    say(f"findings 1-9 on the reference design and its variants ({t_end:g} s speed steps)")
    ref, result.findings = robustness_study(t_end=t_end, progress=say)
    scans = [foundation_scan(say), speed_scan(ref.contact, t_end=t_end, progress=say)]
    say("findings 6-9 on the blade in motion (the two-layer reference) and its variants")
    moving = two_layer_study(ref.contact, t_end=t_end, progress=say)
    say("linear stability of steady sliding: the cases, the onset, a map, a wipe cycle")
    linear = stability_study(ref.dynamics, ref.contact, quick=quick)
    notes = linear_notes(linear, ref.dynamics.design.omega)
    result.findings = [replace(f, linear=notes[f.number]) for f in result.findings]
    say("figures")
    result.files += contact_figures(ref.contact, out)
    result.files += dynamics_figures(ref.dynamics, out)
    save(fig18_robustness(result.findings), out / "fig18_robustness.png", result.files)
    save(fig19_scans(scans), out / "fig19_where_findings_hold.png", result.files)
    result.files += stability_figures(linear, out)
    result.files += two_layer_figures(moving, ref.dynamics, out)
    result.results["blade_in_motion"] = two_layer_results(moving)
    result.results["stability"] = stability_results(linear)
    result.results["scans"] = [{"field": s.field, "unit": s.unit, "values": s.values,
                                "holds": {str(n): s.holds_at(n)
                                          for n in next(iter(s.verdicts.values()))}}
                               for s in scans]
    result.results["contact"] = contact_results(ref.contact)
    result.results["dynamics"] = dynamics_results(ref.dynamics)
    seconds = QUICK_WIPE_SECONDS if quick else FULL_WIPE_SECONDS
    say(f"whole wipe cycles: contact through the arc, {seconds:g} s of wiping")
    files, wipe_results = study_wipe.wipe_part(ref.dynamics.design, out, seconds=seconds)
    result.files += files
    result.results["wipe"] = wipe_results
    say("the optimised blade: uniform friction through the wipe, findings judged again")
    files, optimised_results, optimised_section = optimised_part(
        ref.dynamics.design, out, result.findings)
    result.files += files
    result.results["optimised_blade"] = optimised_results
    result.results["quick"] = quick
    result.seconds = time.perf_counter() - start
    result.results["findings"] = [_finding_results(f) for f in result.findings]
    (out / "results.json").write_text(dumps(result.results, indent=2))
    result.files.append(out / "results.json")
    write_report(out / "report.md", findings=result.findings, results=result.results,
                 files=result.files, seconds=result.seconds,
                 preface=quick_note() if quick else [],
                 sections=[model_section(result.findings, moving, ref.dynamics),
                           scan_section(scans), optimised_section])
    result.files.append(out / "report.md")
    say(f"done in {result.seconds:.1f} s: {out}")
    return result
