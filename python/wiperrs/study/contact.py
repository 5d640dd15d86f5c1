"""Part 1 of the paper's study: the contact distributions (Figures 6–9, findings 1–5).

Nine contacts, one factor at a time about the nominal point (screen curvature, arm load,
attachment), plus the blade with a connector that adds no stiffness (finding 2). Every clause
is measured on the lip pressure (N/m) at the paper's points: the blade's centre ``s = L/2``,
the heel ``s = 0`` and the tip ``s = L``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import cases, validity
from .._common.style import CASE_COLOURS, connector_band, figure, legend_outside, save
from ..contact.blade import Blade
from ..contact.screen import Screen
from ..contact.solve import Contact, solve_contact
from .types import Check, Finding

#: Finding 2: the connector "affects" the centre when it changes the centre pressure by more
#: than this fraction (a change a reader sees on the paper's plot).
CONNECTOR_EFFECT = 0.05
#: Finding 3: "at the midpoint" of a span, read as within this fraction of the span of it.
MIDPOINT_TOLERANCE = 0.1
#: Finding 4: "at the blade extremities", read as within this fraction of the length of an end.
EXTREMITY = 0.1

STATEMENTS = {
    1: "Lower screen curvature gives a lower contact force at the blade centre and a higher one "
       "at heel and tip; higher curvature the reverse.",
    2: "The connector's rigidity shapes the force at the centre, significantly more so on the "
       "nominal curvature.",
    3: "Distributions for different curvatures cross at common points, at the midpoint between "
       "the connector's end and the heel or tip.",
    4: "A higher arm load raises the central force and a lower one the heel and tip force; yet "
       "load and curvature are not equivalent: they differ most at the blade extremities.",
    5: "Moving the attachment towards the tip or heel raises the force at that end, and the "
       "local minima on that side.",
}


@dataclass(frozen=True)
class ContactStudy:
    """The contacts of findings 1–5 for one blade."""

    blade: Blade
    by_curvature: tuple[Contact, Contact, Contact]
    by_load: tuple[Contact, Contact, Contact]
    by_attachment: tuple[Contact, Contact, Contact]
    #: The blade whose connector adds no stiffness, at each curvature (finding 2).
    soft_by_curvature: tuple[Contact, Contact, Contact]


def _solve(blade: Blade, curvature: float, load: float, attachment: float) -> Contact:
    return solve_contact(blade, Screen.arc(curvature), load, attachment)


def contact_study(blade: Blade | None = None) -> ContactStudy:
    """Solve the named cases on ``blade`` (the reference blade by default)."""
    b = Blade.reference() if blade is None else blade
    with validity.silenced():  # each contact carries its warnings; the report lists them
        return _cases(b)


def _cases(b: Blade) -> ContactStudy:
    k0, f0, a0 = cases.NOMINAL_CURVATURE, cases.NOMINAL_LOAD, cases.NOMINAL_ATTACHMENT
    soft = b.with_(connector_stiffness_factor=1.0)
    return ContactStudy(
        blade=b,
        by_curvature=_three([_solve(b, k, f0, a0) for k in cases.CURVATURES]),
        by_load=_three([_solve(b, k0, f, a0) for f in cases.LOADS]),
        by_attachment=_three([_solve(b, k0, f0, a) for a in cases.ATTACHMENTS]),
        soft_by_curvature=_three([_solve(soft, k, f0, a0) for k in cases.CURVATURES]),
    )


def _three(items: list[Contact]) -> tuple[Contact, Contact, Contact]:
    return items[0], items[1], items[2]


def _rising(values: list[float]) -> bool:
    return values[0] < values[1] < values[2]


def _falling(values: list[float]) -> bool:
    return values[0] > values[1] > values[2]


def finding_1(st: ContactStudy) -> Finding:
    centre = [c.centre_pressure for c in st.by_curvature]
    heel = [c.heel_pressure for c in st.by_curvature]
    tip = [c.tip_pressure for c in st.by_curvature]
    return Finding(1, STATEMENTS[1], (
        Check("lower curvature: lower force at the centre; higher curvature: higher",
              "lip pressure at s = L/2 rises with screen curvature (low < nominal < high)",
              _rising(centre), {"centre_pressure_N_per_m_by_curvature": centre}),
        Check("lower curvature: higher force at heel and tip",
              "lip pressure at s = 0 and at s = L falls with screen curvature",
              _falling(heel) and _falling(tip),
              {"heel_pressure_N_per_m_by_curvature": heel,
               "tip_pressure_N_per_m_by_curvature": tip}),
    ))


def finding_2(st: ContactStudy) -> Finding:
    change = [abs(c.centre_pressure - s.centre_pressure) / c.centre_pressure
              for c, s in zip(st.by_curvature, st.soft_by_curvature, strict=True)]
    return Finding(2, STATEMENTS[2], (
        Check("the connector's rigidity affects the contact force at the central point",
              "centre pressure with the connector's stiffening against the same blade without "
              f"it (factor 1), nominal curvature: changed by more than {CONNECTOR_EFFECT:.0%}",
              change[1] > CONNECTOR_EFFECT,
              {"centre_pressure_change_without_connector_by_curvature": change}),
        Check("the influence is significantly more pronounced on the nominal curvature",
              "that change is larger at nominal curvature than at low and at high curvature",
              change[1] > max(change[0], change[2]),
              {"centre_pressure_change_low_nominal_high": change}),
    ))


def _crossings(a: Contact, b: Contact, span: tuple[float, float]) -> list[float]:
    d = a.pressure - b.pressure
    s = a.s
    out = []
    for i in np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0):
        x = s[i] + (s[i + 1] - s[i]) * d[i] / (d[i] - d[i + 1])
        if span[0] < x < span[1]:
            out.append(float(x))
    return out


def finding_3(st: ContactStudy) -> Finding:
    b, c0 = st.blade, st.by_curvature[1]
    half = 0.5 * b.connector_length
    spans = {"heel": (0.0, c0.attachment_position - half),
             "tip": (c0.attachment_position + half, b.length)}
    low, nom, high = st.by_curvature
    pairs = {"low-nominal": (low, nom), "nominal-high": (nom, high), "low-high": (low, high)}
    found = {side: {name: _crossings(p, q, span) for name, (p, q) in pairs.items()}
             for side, span in spans.items()}
    single = all(len(v) == 1 for side in found.values() for v in side.values())
    common = single and all(np.ptp([v[0] for v in found[side].values()]) <= 2 * b.ds
                            for side in found)
    where = {side: (float(np.mean([v[0] for v in found[side].values()])) if single
                    else float("nan")) for side in found}
    mids = {side: 0.5 * (span[0] + span[1]) for side, span in spans.items()}
    located = single and all(abs(where[side] - mids[side])
                             <= MIDPOINT_TOLERANCE * (spans[side][1] - spans[side][0])
                             for side in spans)
    numbers: dict[str, Any] = {
        "crossings_heel_side_m": [x for v in found["heel"].values() for x in v],
        "crossings_tip_side_m": [x for v in found["tip"].values() for x in v],
        "span_midpoints_m": [mids["heel"], mids["tip"]]}
    return Finding(3, STATEMENTS[3], (
        Check("common intersection points",
              "each pair of the three curvature cases crosses once on each side, all pairs "
              f"within two node spacings ({2e3 * b.ds:.1f} mm) of each other", common,
              numbers),
        Check("at the midpoint between the end of the connector and the tip or heel",
              f"the crossing lies within {MIDPOINT_TOLERANCE:.0%} of the span from the "
              "midpoint between the connector's end and the blade's end, on both sides",
              located, {"crossing_m": [where["heel"], where["tip"]]}),
    ), note="In full contact the model is linear in the screen, so any three curvatures cross "
            "at common points; the location is the content of the claim.")


def _extremity_share(a: Contact, b: Contact) -> float:
    """Where (m) the per-unit-load distributions of two contacts differ most."""
    d = np.abs(a.pressure / a.load - b.pressure / b.load)
    return float(a.s[int(np.argmax(d))])


def finding_4(st: ContactStudy) -> Finding:
    centre = [c.centre_pressure for c in st.by_load]
    heel = [c.heel_pressure for c in st.by_load]
    tip = [c.tip_pressure for c in st.by_load]
    length = st.blade.length
    where = [_extremity_share(st.by_load[2], st.by_curvature[2]),
             _extremity_share(st.by_load[0], st.by_curvature[0])]
    at_ends = all(min(x, length - x) <= EXTREMITY * length for x in where)
    return Finding(4, STATEMENTS[4], (
        Check("a higher normal load raises the contact force in the central region",
              "lip pressure at s = L/2 rises with the arm load (low < nominal < high)",
              _rising(centre), {"centre_pressure_N_per_m_by_load": centre}),
        Check("the contact force at the blade tip and heel increases as the normal load "
              "decreases", "lip pressure at s = 0 and at s = L falls as the load rises",
              _falling(heel) and _falling(tip),
              {"heel_pressure_N_per_m_by_load": heel, "tip_pressure_N_per_m_by_load": tip}),
        Check("load and curvature are not equivalent: the greatest discrepancies occur at the "
              "blade extremities",
              "per unit load, the high-load and high-curvature distributions (and the low-load "
              "and low-curvature ones) differ most within "
              f"{EXTREMITY:.0%} of the length of an end", at_ends,
              {"largest_difference_at_m": where}),
    ))


def _side_minimum(c: Contact, side: str) -> float:
    half = 0.5 * c.blade.connector_length
    centre = c.attachment_position
    if side == "heel":
        mask = c.s < centre - half
    else:
        mask = c.s > centre + half
    return float(c.pressure[mask].min())


def finding_5(st: ContactStudy) -> Finding:
    heel_b, central, tip_b = st.by_attachment
    ends = {"heel_pressure_N_per_m_by_attachment": [c.heel_pressure for c in st.by_attachment],
            "tip_pressure_N_per_m_by_attachment": [c.tip_pressure for c in st.by_attachment]}
    heel_min = [_side_minimum(c, "heel") for c in st.by_attachment]
    tip_min = [_side_minimum(c, "tip") for c in st.by_attachment]
    minima = {"heel_side_minimum_N_per_m_by_attachment": heel_min,
              "tip_side_minimum_N_per_m_by_attachment": tip_min}
    raised = (heel_b.heel_pressure > central.heel_pressure
              and tip_b.tip_pressure > central.tip_pressure)
    minima_up = heel_min[0] > heel_min[1] and tip_min[2] > tip_min[1]
    lifted = [1.0 - c.contact_fraction for c in st.by_attachment]
    return Finding(5, STATEMENTS[5], (
        Check("the contact force at the heel and tip increases as the attachment moves closer "
              "to that point",
              "heel pressure higher with the heel-biased attachment than the central one, tip "
              "pressure higher with the tip-biased one", raised, ends),
        Check("the local minima show increased contact force when the attachment is moved "
              "closer to the tip or heel",
              "the smallest pressure between that end and the connector is higher with the "
              "attachment moved towards that end", minima_up,
              minima | {"lifted_fraction_by_attachment": lifted}),
    ))


def contact_findings(study: ContactStudy) -> list[Finding]:
    """Findings 1–5, clause by clause."""
    return [f(study) for f in (finding_1, finding_2, finding_3, finding_4, finding_5)]


def contact_results(study: ContactStudy) -> dict[str, Any]:
    """The distributions' key numbers for ``results.json``."""
    def row(c: Contact) -> dict[str, Any]:
        return {"curvature_per_m": float(np.mean(np.asarray(c.screen.curvature))),
                "load_N": c.load, "attachment": c.attachment,
                "heel_pressure_N_per_m_by_attachment": c.heel_pressure,
                "centre_pressure_N_per_m": c.centre_pressure,
                "tip_pressure_N_per_m_by_attachment": c.tip_pressure,
                "contact_fraction": c.contact_fraction, "warnings": list(c.warnings)}

    return {"by_curvature": [row(c) for c in study.by_curvature],
            "by_load": [row(c) for c in study.by_load],
            "by_attachment": [row(c) for c in study.by_attachment]}


def _pressure_panel(ax: Any, contacts: tuple[Contact, ...], labels: list[str],
                    title: str) -> None:
    c0 = contacts[1]
    connector_band(ax, c0.attachment_position, c0.blade.connector_length)
    for c, label, colour in zip(contacts, labels, CASE_COLOURS, strict=True):
        ax.plot(c.s, c.pressure, color=colour, label=label)
    ax.set_xlabel("position from heel s (m)")
    ax.set_ylabel("lip pressure (N/m)")
    ax.set_xlim(0.0, c0.blade.length)
    ax.set_ylim(bottom=0.0)
    ax.set_title(title)
    legend_outside(ax)


def contact_figures(study: ContactStudy, out: Path) -> list[Path]:
    """Figures 6–9."""
    files: list[Path] = []
    k_labels = [f"{n} curvature {k:g} 1/m" for n, k in zip(cases.CURVATURE_NAMES,
                                                            cases.CURVATURES, strict=True)]
    f_labels = [f"{n} load {f:g} N" for n, f in zip(cases.LOAD_NAMES, cases.LOADS, strict=True)]
    fig, ax = figure()
    _pressure_panel(ax, study.by_curvature, k_labels, "Contact pressure by screen curvature")
    save(fig, out / "fig06_contact_by_curvature.png", files)
    fig, ax = figure()
    _pressure_panel(ax, study.by_load, f_labels, "Contact pressure by arm load")
    save(fig, out / "fig07_contact_by_load.png", files)
    save(_load_vs_curvature(study), out / "fig08_load_vs_curvature.png", files)
    save(_attachment_figure(study), out / "fig09_contact_by_attachment.png", files)
    return files


def _load_vs_curvature(study: ContactStudy) -> Any:
    fig, ax = figure()
    c0 = study.by_curvature[1]
    connector_band(ax, c0.attachment_position, c0.blade.connector_length)
    for i, (name, colour) in enumerate((("low", CASE_COLOURS[0]), ("high", CASE_COLOURS[2]))):
        a, b = study.by_load[2 * i], study.by_curvature[2 * i]
        diff = a.pressure / a.load - b.pressure / b.load
        ax.plot(a.s, diff * study.blade.length, color=colour,
                label=f"{name} load minus {name} curvature")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("position from heel s (m)")
    ax.set_ylabel("difference of pressure / mean pressure")
    ax.set_xlim(0.0, study.blade.length)
    ax.set_title("Load and curvature are not equivalent (per unit load)")
    legend_outside(ax)
    return fig


def _attachment_figure(study: ContactStudy) -> Any:
    fig, ax = figure()
    labels = [f"{n} ({a:g} L)" for n, a in zip(cases.ATTACHMENT_NAMES, cases.ATTACHMENTS,
                                               strict=True)]
    for i, (c, label, colour) in enumerate(zip(study.by_attachment, labels, CASE_COLOURS,
                                               strict=True)):
        # Each connector as a bar of its case's colour near the bottom: overlapping shades
        # of three colours blend into one.
        half = 0.5 * c.blade.connector_length
        ax.plot([c.attachment_position - half, c.attachment_position + half],
                [0.03 + 0.035 * i] * 2, transform=ax.get_xaxis_transform(), color=colour,
                lw=4, solid_capstyle="butt")
        ax.plot(c.s, c.pressure, color=colour, label=label)
    ax.set_xlabel("position from heel s (m); bars: each case's connector")
    ax.set_ylabel("lip pressure (N/m)")
    ax.set_xlim(0.0, study.blade.length)
    ax.set_ylim(bottom=0.0)
    ax.set_title("Contact pressure by attachment point")
    legend_outside(ax)
    return fig
