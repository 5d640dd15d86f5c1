"""Part 3 of the study, beyond the paper: the linear stability of steady sliding
(:mod:`wiperrs.chatter`) behind findings 6–9, a speed × load map with its neutral curve, the
onset speed, and the growth rate through one wipe cycle.

Amplitude trends from a finite run depend on its length, its start-up and the node read;
growth rates do not, so they are the sharper test of the dynamic findings.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import cases, chatter, reference
from .._common.style import CASE_COLOURS, EXTRA_COLOURS, figure, legend_outside, save
from ..chatter.stability import Stability
from ..chatter.wipe import WipeStability
from ..contact.surface import Surface
from ..wipe.pattern import WipePattern
from .contact import ContactStudy
from .dynamics import DynamicsStudy

if TYPE_CHECKING:
    import pandas as pd

#: The map's axes: wiping speed (rad/s) and arm load (N), about the reference.
MAP_SPEEDS = tuple(np.round(np.linspace(0.6, 3.7, 16), 4))
MAP_LOADS = tuple(np.round(np.linspace(6.0, 14.0, 9), 4))
QUICK_MAP = (tuple(np.round(np.linspace(0.6, 3.7, 7), 4)), (6.0, 10.0, 14.0))
#: Wipe angles of the linear stability through a wipe: the full study and ``--quick``.
WIPE_ANGLES = 61
QUICK_WIPE_ANGLES = 25
#: Modes a study analysis reports (the rightmost).
MODES = 8
#: Modes within this growth rate of the rightmost (1/s) count as "nearly as lightly damped".
NEAR = 5.0
#: A slow speed where the heel slides on the steep falling branch (rad/s): |omega| is below it
#: for a fifth of each stroke of the reference wipe (near the reversals), and it is the
#: speed-step of the paper's era.
SLOW = 1.0


@dataclass(frozen=True)
class Cases:
    """The study's cases analysed at one speed."""

    omega: float
    by_curvature: tuple[Stability, Stability, Stability]
    by_attachment: tuple[Stability, Stability, Stability]
    uniform_load: Stability
    uniform_friction: Stability
    single: Stability


@dataclass(frozen=True)
class StabilityStudy:
    """The linear analyses of the study's cases at its speed and at :data:`SLOW`."""

    at_speed: Cases
    slow: Cases
    onset_omega: float
    map: pd.DataFrame
    wipe: WipeStability


def _three(items: list[Stability]) -> tuple[Stability, Stability, Stability]:
    return items[0], items[1], items[2]


def _cases(dyn: DynamicsStudy, contacts: ContactStudy, omega: float) -> Cases:
    d, b = dyn.design, dyn.design.blade

    def at(force: np.ndarray) -> Stability:
        return chatter.analyse_forces(force, b.radius, omega, lip=d.lip, friction=d.friction,
                                      node_length=b.ds, modes=MODES)

    centre = (b.n_nodes - 1) // 2
    single = chatter.analyse_forces(contacts.by_curvature[1].force[centre:centre + 1],
                                    b.radius[centre:centre + 1], omega, lip=d.lip,
                                    friction=d.friction, node_length=b.ds)
    uniform_friction = dyn.uniform_friction_force  # made uniform at the study's speed
    return Cases(omega, _three([at(c.force) for c in contacts.by_curvature]),
                 _three([at(c.force) for c in contacts.by_attachment]),
                 at(dyn.uniform_load_force), at(uniform_friction), single)


def stability_study(dyn: DynamicsStudy, contacts: ContactStudy, *,
                    quick: bool) -> StabilityStudy:
    """Analyse the study's cases at its speed and at :data:`SLOW`, the onset speed, a map
    and a wipe cycle."""
    d = dyn.design
    speeds, loads = QUICK_MAP if quick else (MAP_SPEEDS, MAP_LOADS)
    pattern = WipePattern(reference.WIPE_ARC, reference.WIPE_CYCLES_PER_MINUTE)
    return StabilityStudy(
        at_speed=_cases(dyn, contacts, d.omega), slow=_cases(dyn, contacts, SLOW),
        onset_omega=chatter.onset(d, "omega", (0.3, 3.7), tol=1e-4),
        map=chatter.map(d, {"omega": list(speeds), "load": list(loads)}, modes=4,
                        progress=False),
        wipe=chatter.through_wipe(d, Surface.reference(), pattern,
                                  angles=QUICK_WIPE_ANGLES if quick else WIPE_ANGLES, modes=4))


def _heel_share(st: Stability) -> float:
    """How much of the fastest-growing mode sits in the heel's third versus the tip's."""
    if st.mode_shapes is None:
        return float("nan")
    a = np.abs(st.mode_shapes[0])
    third = a.size // 3
    return float(a[:third].max() / max(a[-third:].max(), 1e-300))


def _sigma(items: tuple[Stability, ...]) -> list[float]:
    return [s.max_growth_rate for s in items]


def _trend(values: list[float], falling: str, otherwise: str) -> str:
    spread = max(values) - min(values)
    shown = ", ".join(f"{x:.4g}" for x in values)
    verdict = falling if values[0] > values[1] > values[2] else otherwise
    return f"{shown} 1/s (spread {spread:.2g} 1/s): {verdict}"


def _at(c: Cases) -> dict[str, str]:
    k, a = _sigma(c.by_curvature), _sigma(c.by_attachment)
    heel = _heel_share(c.by_curvature[1])
    near = int(np.count_nonzero(c.by_curvature[1].growth_rate
                                >= c.by_curvature[1].max_growth_rate - NEAR))
    f = c.by_curvature[1].frequency[:near]
    u, uf, d = (c.uniform_load.max_growth_rate, c.uniform_friction.max_growth_rate,
                c.by_curvature[1].max_growth_rate)
    return {
        "curvature": _trend(k, "falls as curvature rises", "does not fall as curvature rises"),
        "attachment": _trend(a, "falls as the load moves towards the tip",
                             "does not fall as the load moves towards the tip"),
        "heel": (f"the least stable mode is {_times(heel)} in the heel's third than in the "
                 f"tip's, {int(c.by_curvature[1].negative_damping_nodes.sum())} nodes "
                 "negatively damped"),
        "modes": (f"the single node has one mode ({c.single.dominant_frequency:.4g} Hz); the "
                  f"chain has {near} within {NEAR:g} 1/s of its least stable one, "
                  f"{f.min():.4g}-{f.max():.4g} Hz"),
        "uniform": (f"contact distribution {d:.4g}, uniform load {u:.4g}, uniform friction "
                    f"{uf:.4g} 1/s: uniform friction is "
                    + ("the most stable" if uf < min(u, d) else "not the most stable")),
    }


def _times(ratio: float) -> str:
    """A ratio in words: ``3.2 times larger``, or its order of magnitude when huge (a mode
    that is 5e9 times larger at the heel is, to a reader, absent at the tip)."""
    if not np.isfinite(ratio):
        return "infinitely larger"
    if ratio < 1000.0:
        return f"{ratio:.3g} times larger"
    return f"about 10^{int(np.floor(np.log10(ratio)))} times larger (nil at the tip)"


def linear_notes(st: StabilityStudy, omega: float) -> dict[int, str]:
    """What the linear analysis says on each finding, at the study's speed and at
    :data:`SLOW`."""
    onset = (f"Steady sliding of the reference is unstable below {st.onset_omega:.3g} rad/s "
             f"(Hopf onset). At the study's {omega:.3g} rad/s: ")
    fast, slow = _at(st.at_speed), _at(st.slow)
    at_slow = f" At {SLOW:g} rad/s: "
    notes = {n: "A static finding: the linear analysis of sliding does not bear on it."
             for n in range(1, 6)}
    notes[6] = (onset + f"largest growth rate by curvature {fast['curvature']}; by attachment "
                f"{fast['attachment']}." + at_slow + f"by curvature {slow['curvature']}; by "
                f"attachment {slow['attachment']}.")
    notes[7] = onset + fast["heel"] + "." + at_slow + slow["heel"] + "."
    notes[8] = (onset + fast["modes"] + "." + at_slow + slow["modes"] + ". Close frequencies "
                "beat: the mechanism of the paper's pulses.")
    notes[9] = onset + fast["uniform"] + "." + at_slow + slow["uniform"] + "."
    return notes


def stability_results(st: StabilityStudy) -> dict[str, Any]:
    """The analyses' key numbers for ``results.json``."""
    def row(s: Stability) -> dict[str, Any]:
        return {"max_growth_rate_per_s": s.max_growth_rate,
                "frequency_Hz": s.dominant_frequency, "n_unstable": s.n_unstable,
                "negative_damping_nodes": int(s.negative_damping_nodes.sum()),
                "certified": s.certified, "warnings": list(s.warnings)}

    def cases_row(c: Cases) -> dict[str, Any]:
        return {"omega_rad_per_s": c.omega,
                "by_curvature": [row(s) for s in c.by_curvature],
                "by_attachment": [row(s) for s in c.by_attachment],
                "uniform_load": row(c.uniform_load),
                "uniform_friction": row(c.uniform_friction), "single_node": row(c.single)}

    return {"onset_omega_rad_per_s": st.onset_omega, "at_study_speed": cases_row(st.at_speed),
            "slow": cases_row(st.slow),
            "map": {"omega_rad_per_s": sorted(set(st.map["omega"])),
                    "load_N": sorted(set(st.map["load"])),
                    "unstable_fraction": float((st.map["max_growth_rate"] > 0).mean())},
            "through_wipe": {"unstable_fraction": st.wipe.unstable_fraction,
                             "max_growth_rate_per_s": float(np.nanmax(st.wipe.max_growth_rate))}}


def _cases_figure(st: StabilityStudy) -> Any:
    fig, axes = figure(1, 2)
    labels = [f"{n} curvature" for n in cases.CURVATURE_NAMES]
    for ax, c in zip(axes, (st.at_speed, st.slow), strict=True):
        for s, label, colour in zip(c.by_curvature, labels, CASE_COLOURS, strict=True):
            ax.scatter(s.frequency, s.growth_rate, s=16, color=colour, label=label)
        ax.scatter(c.uniform_friction.frequency, c.uniform_friction.growth_rate, s=20,
                   marker="x", color=EXTRA_COLOURS["uniform friction"], label="uniform friction")
        ax.axhline(0.0, color="0.3", lw=0.8)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("growth rate (1/s)")
        ax.set_title(f"the {MODES} rightmost modes at {c.omega:.3g} rad/s", fontsize="medium")
    legend_outside(axes[1])
    fig.suptitle("Linear stability of steady sliding: growth rate > 0 is chatter setting in")
    return fig


def _shapes_figure(st: StabilityStudy) -> Any:
    fig, ax = figure()
    s = st.slow.by_curvature[1]
    if s.mode_shapes is not None:
        for j in range(min(3, s.mode_shapes.shape[0])):
            ax.plot(np.abs(s.mode_shapes[j]), lw=1.0,
                    label=f"{s.frequency[j]:.4g} Hz, growth rate {s.growth_rate[j]:.3g} 1/s")
    bad = np.flatnonzero(s.negative_damping_nodes)
    if bad.size:
        ax.axvspan(bad[0], bad[-1], color="0.85", lw=0,
                   label="negatively damped nodes")
    ax.set_xlabel("node (0 = heel)")
    ax.set_ylabel("|mode shape| (largest = 1)")
    ax.set_title(f"The least stable modes at {st.slow.omega:g} rad/s: they live at the heel")
    legend_outside(ax)
    return fig


def stability_figures(st: StabilityStudy, out: Path) -> list[Path]:
    """Figures 20–22: the cases' modes and shapes, the speed × load map, and the wipe
    cycle."""
    files: list[Path] = []
    save(_cases_figure(st), out / "fig20_stability_modes.png", files)
    save(_shapes_figure(st), out / "fig20b_unstable_mode_shapes.png", files)
    fig, ax = figure(height=4.4)
    chatter.plot_map(st.map, "omega", "load", ax=ax)
    ax.set_xlabel("wiping speed omega (rad/s)")
    ax.set_ylabel("arm load (N)")
    ax.axvline(reference.OMEGA, color="0.3", lw=0.8, ls=":")
    save(fig, out / "fig21_stability_map.png", files)
    save(st.wipe.plot(), out / "fig22_stability_through_wipe.png", files)
    return files
