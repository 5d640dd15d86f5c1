"""The report's section and the results of the blade in motion: findings 6–9 on both models
side by side, and where a verdict differs, the clauses that differ with both models' numbers
and which part of the structure each measured frequency belongs to."""

from __future__ import annotations

import math
from typing import Any

from .dynamics import DynamicsStudy, dynamics_results
from .measures import Response
from .report import _fmt
from .two_layer import TwoLayerStudy
from .types import Finding

#: A measured peak belongs to a free mode when within this fraction of its frequency (or two
#: spectral resolutions, whichever is wider): the modes shift with the friction's damping and
#: the lip's coupling, by less than this at the reference.
MATCH = 0.1


def attribute(frequency: float, st: TwoLayerStudy, resolution: float) -> str:
    """Which part of the blade in motion a measured frequency (Hz) belongs to."""
    candidates = [(abs(frequency - f), f"body mode {i + 1} ({f:.1f} Hz)")
                  for i, f in enumerate(st.mode_frequencies)]
    candidates.append((abs(frequency - st.lip_frequency),
                       f"the lip tip on its hinge ({st.lip_frequency:.0f} Hz)"))
    gap, name = min(candidates)
    if gap <= max(MATCH * frequency, 2.0 * resolution):
        return name
    return "no free mode within 10 % (a motion the friction drives)"


def _frequencies_line(label: str, r: Response, st: TwoLayerStudy) -> str:
    res = r.spectrum.resolution
    parts = [f"{f:.1f} Hz ({attribute(f, st, res)})" for f in r.frequencies()]
    return f"- {label}: " + ("; ".join(parts) if parts else "no peak")


def _chain_line(chain: DynamicsStudy) -> str:
    lip = chain.design.lip
    node = math.sqrt(lip.stiffness / lip.mass) / (2.0 * math.pi)
    # The first non-uniform mode of the free chain bends once over the blade: its tie
    # stiffness is k_c (pi / L)^2 per length, against the node's own spring k.
    tie = lip.coupling_stiffness * (math.pi / chain.design.blade.length) ** 2
    shift = math.sqrt(1.0 + tie / lip.stiffness) - 1.0
    return ("- paper's chain, whole blade: "
            + ", ".join(f"{f:.1f} Hz" for f in chain.by_curvature[1].frequencies())
            + f" (each node on its own spring rings at sqrt(k/m)/2 pi = {node:.1f} Hz; the "
            f"neighbours' tie over the blade, k_c (pi/L)² = {tie:.3g} N/m² against k = "
            f"{lip.stiffness:.3g} N/m², moves the first bending mode of the chain by "
            f"{100 * shift:.2g} %)")


def _differences(chain: Finding, two: Finding) -> list[str]:
    lines = []
    for a, b in zip(chain.checks, two.checks, strict=True):
        if a.holds != b.holds:
            lines.append(f"  - *{a.clause}*: {'holds' if a.holds else 'fails'} on the chain, "
                         f"{'holds' if b.holds else 'fails'} on the blade in motion. Chain: "
                         + "; ".join(f"`{k}` {_fmt(v)}" for k, v in a.numbers.items())
                         + ". Blade in motion: "
                         + "; ".join(f"`{k}` {_fmt(v)}" for k, v in b.numbers.items()) + ".")
    return lines


def _verdict(f: Finding) -> str:
    k, n = f.robustness
    return f"{'holds' if f.holds else 'does not hold'} ({k} of {n})"


def model_section(chain: list[Finding], st: TwoLayerStudy,
                  chain_dynamics: DynamicsStudy) -> list[str]:
    """The report's comparison of the two models."""
    by_number = {f.number: f for f in chain}
    d = st.dynamics.design
    lines = ["## The paper's chain and the blade in motion", "",
             "Findings 1–5 are about the contact forces, which both models share. Findings "
             "6–9 on the paper's chain (`Design.paper_chain()`, its 18 variants above) and on "
             f"the blade in motion (`Design.reference()`: a body held by the arm carrying the "
             f"lip tip, run at RK4 steps of {d.dt:g} s; {len(st.findings[0].variants)} "
             "variants of its own values):", "",
             "| # | paper's chain (k of n variants) | blade in motion (k of n variants) |",
             "|---|---|---|"]
    for f in st.findings:
        lines.append(f"| {f.number} | {_verdict(by_number[f.number])} | {_verdict(f)} |")
    lines += ["", "Where the blade's structure puts the frequencies (undamped body modes on "
              "the arm with the lip tip as added mass: "
              + ", ".join(f"{f:.1f}" for f in st.mode_frequencies)
              + f" Hz; the lip tip alone on its hinge {st.lip_frequency:.0f} Hz). Measured "
              "peaks of the nominal speed step:", "",
              _frequencies_line("blade in motion, whole blade", st.dynamics.by_curvature[1], st),
              _frequencies_line("blade in motion, single lip node", st.dynamics.single, st),
              _chain_line(chain_dynamics), ""]
    for f in st.findings:
        diff = _differences(by_number[f.number], f)
        if diff:
            lines += [f"Finding {f.number} differs between the models:", *diff, ""]
    return lines


def two_layer_results(st: TwoLayerStudy) -> dict[str, Any]:
    """The blade in motion's numbers for ``results.json``."""
    d = st.dynamics.design
    return {"dt_s": d.dt, "sample_rate_Hz": d.sample_rate,
            "body_mode_frequencies_Hz": [float(f) for f in st.mode_frequencies],
            "lip_tip_frequency_Hz": st.lip_frequency,
            "dynamics": dynamics_results(st.dynamics),
            "findings": [{"number": f.number, "holds": f.holds,
                          "holds_in_variants": f.robustness[0],
                          "variants": f.robustness[1], "by_variant": f.variants,
                          "checks": [{"clause": c.clause, "holds": c.holds,
                                      "numbers": dict(c.numbers)} for c in f.checks]}
                         for f in st.findings]}
