"""The study's report (``report.md``): the reference design with its sources, each finding
clause by clause with the numbers behind it and its robustness over the variants, where the
model disagrees with the paper, and the validity warnings of the runs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .. import cases, reference
from .captions import CAPTIONS
from .robustness import Scan
from .types import Finding

#: A list of numbers under a key ending so is one per case of that factor: shown with them.
_CASES = {"_by_curvature": (cases.CURVATURES, "1/m"), "_by_load": (cases.LOADS, "N"),
          "_by_attachment": (cases.ATTACHMENTS, "L")}


def _fmt_numbers(key: str, v: Any) -> str:
    """A check's number; a per-case list labelled with its cases (``13.19 at 0.46 L, ...``)."""
    for suffix, (values, unit) in _CASES.items():
        if key.endswith(suffix) and isinstance(v, (list, tuple)) and len(v) == len(values):
            return ", ".join(f"{_fmt(x)} at {c:g} {unit}" for x, c in zip(v, values, strict=True))
    return _fmt(v)


def _fmt(v: Any) -> str:
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, float):
        return "n/a" if v != v else f"{v:.4g}"
    return str(v)


def _reference_table() -> list[str]:
    lines = ["## The reference design", "",
             "Every value is sourced, derived from sourced values, or an estimate; the study "
             "varies the unsourced ones over the range shown (see `wiperrs.reference`).", "",
             "| value | | unit | status | source or derivation | varied over |",
             "|---|---|---|---|---|---|"]
    for v in reference.TABLE:
        rng = "" if v.range is None else f"{v.range[0]:.3g} – {v.range[1]:.3g}"
        lines.append(f"| `{v.name}` | {v.value:.4g} | {v.unit} | {v.status} | {v.source} | "
                     f"{rng} |")
    return [*lines, ""]


def _summary(findings: list[Finding]) -> list[str]:
    lines = ["## Findings", "",
             "| # | the paper's finding | on the reference | holds in k of n variants |",
             "|---|---|---|---|"]
    for f in findings:
        k, n = f.robustness
        lines.append(f"| {f.number} | {f.statement} | {'holds' if f.holds else 'does not hold'}"
                     f" | {k} of {n} |")
    return [*lines, ""]


def _finding(f: Finding) -> list[str]:
    k, n = f.robustness
    lines = [f"### Finding {f.number}: {'holds' if f.holds else 'does not hold'} "
             f"({k} of {n} variants)", "", f"> {f.statement}", ""]
    for i, c in enumerate(f.checks):
        per = f.check_variants[i] if i < len(f.check_variants) else {}
        held = sum(per.values())
        lines.append(f"- **{'holds' if c.holds else 'fails'}** — *{c.clause}*. Measured: "
                     f"{c.measure}. Variants: {held} of {len(per)}.")
        for key, value in c.numbers.items():
            lines.append(f"  - `{key}`: {_fmt_numbers(key, value)}")
        fails = [name for name, ok in per.items() if ok != c.holds]
        if fails:
            lines.append(f"  - differs from the reference on: {', '.join(fails)}")
    if not f.holds:
        lines += ["", "**The model disagrees with the paper here** on the reference design "
                  "(see the failing clauses above)."]
    if f.linear:
        lines += ["", f"Linear stability: {f.linear}"]
    if f.note:
        lines += ["", f"Note: {f.note}"]
    return [*lines, ""]


def scan_section(scans: list[Scan]) -> list[str]:
    """Where each finding holds along each scan."""
    lines = ["## Where the findings hold", "",
             "The lip foundation decides how far the arm's load spreads along the blade (its "
             "characteristic length (4 EI / k_f)^(1/4)); the wiping speed decides where on the "
             "friction curve the heel slides. Each group of findings over its deciding value "
             "(the rest of the reference unchanged):", ""]
    for scan in scans:
        numbers = sorted(next(iter(scan.verdicts.values())))
        lines.append("| finding | " + " | ".join(f"{v:.3g}" for v in scan.values)
                     + f" ({scan.field}, {scan.unit}) |")
        lines.append("|---|" + "---|" * len(scan.values))
        for n in numbers:
            marks = " | ".join("holds" if scan.verdicts[v][n] else "no" for v in scan.values)
            lines.append(f"| {n} | {marks} |")
        lines.append("")
    return lines


def _warnings(results: dict[str, Any]) -> list[str]:
    found: list[str] = []

    def walk(node: Any, path: str) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                if k == "warnings" and isinstance(v, list):
                    found.extend(f"{path}: {w}" for w in v)
                else:
                    walk(v, f"{path}/{k}" if path else str(k))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{path}[{i}]")

    walk(results, "")
    lines = ["## Validity", ""]
    if not found:
        return [*lines, "Every run of the reference stays inside the linear lip and the "
                "Winkler lip (`wiperrs.validity`).", ""]
    lines.append("These results are outside the models' validity and are not predictions:")
    return lines + [f"- {w}" for w in found] + [""]


def write_report(path: Path, *, findings: list[Finding], results: dict[str, Any],
                 files: list[Path], seconds: float, sections: list[list[str]],
                 preface: list[str] | None = None) -> None:
    """Write ``report.md``; ``sections`` are extra parts (stability, wipe, optimised blade),
    ``preface`` lines come right under the title (what a quick run left out)."""
    lines = ["# wiperrs demo: the paper's study on a grounded reference design", "",
             *(preface or []),
             f"Run time {seconds:.1f} s. Figures and `results.json` (every number behind each "
             "verdict) are beside this file.", ""]
    lines += _summary(findings) + _reference_table()
    lines += ["## Each finding, clause by clause", ""]
    for f in findings:
        lines += _finding(f)
    for extra in sections:
        lines += [*extra, ""]
    lines += _warnings(results)
    lines += ["## Figures", ""] + [f"- [{p.name}]({p.name}): {CAPTIONS[p.name]}"
                                  for p in files if p.suffix == ".png"]
    path.write_text("\n".join(lines) + "\n")
