"""The dynamics figures of the study (10–14, 17) and the robustness matrix (18).

Displacements are from the lip's rest position in its vertically deformed state (the paper's
zero), in mm; pressures in N/m; spectra are the whole-blade Fourier decomposition (the mean
over the nodes of each node's amplitude spectrum) after the start-up, in mm.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import cases
from .._common.style import (
    CASE_COLOURS,
    EXTRA_COLOURS,
    STYLES,
    coincide,
    figure,
    legend_outside,
    save,
    verdict_map,
)
from .dynamics import DynamicsStudy
from .measures import TRANSIENT, Response
from .robustness import Scan
from .types import Finding

#: Spectra are drawn up to this frequency (Hz): the chain's modes that the runs excite lie
#: below it.
F_MAX = 150.0
#: Length of the zoomed window of the time histories (s): a few node periods.
ZOOM = 0.12
#: Width of the windows over which the envelope of a long history is drawn (s).
ENVELOPE_WINDOW = 0.02

_REST = "displacement from the lip's rest (mm)"


def _envelope(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Window-wise min and max of ``x`` (the band a dense oscillation fills)."""
    width = max(1, round(ENVELOPE_WINDOW / (t[1] - t[0])))
    n = (x.size // width) * width
    blocks = x[:n].reshape(-1, width)
    return t[:n].reshape(-1, width).mean(axis=1), blocks.min(axis=1), blocks.max(axis=1)


def _history_row(axes: Any, responses: tuple[Response, ...], where: str,
                 labels: list[str]) -> None:
    full, zoom = axes
    for r, label, colour in zip(responses, labels, CASE_COLOURS, strict=True):
        t, x = r.sim.t, 1e3 * r.sim.x[:, r.node(where)]
        tc, lo, hi = _envelope(t, x)
        full.fill_between(tc, lo, hi, color=colour, alpha=0.35, lw=0)
        # The band's middle as a line: once the vibration dies out the band has no width.
        full.plot(tc, 0.5 * (lo + hi), color=colour, lw=0.9, label=label)
        window = t <= ZOOM
        zoom.plot(t[window], x[window], color=colour, lw=1.0, label=label)
    full.axvline(TRANSIENT, color="0.5", lw=0.6, ls="--")
    full.set_ylabel(f"{where}\n{_REST}", fontsize="small")
    zoom.set_title(f"first {1e3 * ZOOM:g} ms at the {where}", fontsize="small")


def fig10_histories(st: DynamicsStudy) -> Any:
    """Heel, centre and tip displacement after the step for the three curvatures: the whole
    run as an envelope beside a zoom of the first node periods."""
    labels = [f"{n} curvature" for n in cases.CURVATURE_NAMES]
    fig, axes = figure(3, 2, height=7.5, width=10.0, sharex="col", sharey="row",
                       gridspec_kw={"width_ratios": [2.2, 1.0]})
    for row, where in zip(axes, ("heel", "centre", "tip"), strict=True):
        _history_row(row, st.by_curvature, where, labels)
    axes[-1][0].set_xlabel(f"time (s); band: min to max over {1e3 * ENVELOPE_WINDOW:g} ms, line: "
                           f"its middle; dashed: end of the start-up ({TRANSIENT:g} s)")
    axes[-1][1].set_xlabel("time (s)")
    axes[0][0].legend(loc="upper right", fontsize="small", ncols=3)
    axes[0][1].legend(loc="upper right", fontsize="x-small")
    fig.suptitle(f"Lip displacement after a step to {st.design.omega:.3g} rad/s")
    return fig


def fig11_amplitude(st: DynamicsStudy) -> Any:
    """Peak-to-peak displacement after the start-up along the blade, by curvature."""
    fig, ax = figure()
    s = st.design.blade.s
    for r, n, colour in zip(st.by_curvature, cases.CURVATURE_NAMES, CASE_COLOURS, strict=True):
        ax.plot(s, 1e3 * r.peak_to_peak, color=colour, label=f"{n} curvature")
    ax.set_xlabel("position from heel s (m)")
    ax.set_ylabel(f"peak-to-peak after {TRANSIENT:g} s (mm)")
    ax.set_xlim(0.0, st.design.blade.length)
    ax.set_ylim(bottom=0.0)
    ax.set_title("Vibration amplitude along the blade")
    legend_outside(ax)
    return fig


def _spectra(ax: Any, responses: list[Response], labels: list[str],
             colours: list[str]) -> bool:
    """Whole-blade spectra (µm) in distinct line styles; whether they coincide (within 1 %),
    which the axes then say."""
    curves = []
    for i, (r, label, colour) in enumerate(zip(responses, labels, colours, strict=True)):
        f = r.spectrum.frequency
        keep = f <= F_MAX
        curves.append(1e6 * r.spectrum.amplitude[keep])
        ax.plot(f[keep], curves[-1], color=colour, lw=(2.4, 1.6, 1.4)[i % 3],
                ls=STYLES[i % len(STYLES)], label=label)
    ax.set_xlim(0.0, F_MAX)
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel("amplitude (µm)")
    same = len(curves) > 1 and coincide(curves)
    if same:
        _note(ax, "the curves coincide (within 1 %)")
    elif len(curves) > 1:
        gap = max(float(np.max(np.abs(c - curves[0]))) for c in curves[1:])
        _note(ax, f"largest difference: {100 * gap / max(float(np.max(c)) for c in curves):.2g} "
                  "% of the peak")
    return same


def _note(ax: Any, text: str) -> None:
    ax.text(0.98, 0.62, text, transform=ax.transAxes, ha="right", va="top",
            fontsize="small", color="0.3")


def fig12a_spectra(st: DynamicsStudy) -> Any:
    """Whole-blade spectra by curvature on one axis, in distinct styles (the panel says when
    they coincide)."""
    fig, ax = figure()
    _spectra(ax, list(st.by_curvature), [f"{n} curvature" for n in cases.CURVATURE_NAMES],
             list(CASE_COLOURS))
    ax.legend(loc="upper right", fontsize="small")
    ax.set_xlabel(f"frequency (Hz); resolution {st.by_curvature[0].spectrum.resolution:.2g}"
                  f" Hz, after {TRANSIENT:g} s")
    ax.set_title("Whole-blade Fourier decomposition by screen curvature")
    return fig


def fig12b_uniform(st: DynamicsStudy) -> Any:
    """The contact distribution of the nominal case against a uniform load and a uniform
    friction force."""
    fig, ax = figure()
    _spectra(ax, [st.by_curvature[1], st.uniform_load, st.uniform_friction],
             ["contact distribution (nominal case)", "uniform load", "uniform friction force"],
             [CASE_COLOURS[1], EXTRA_COLOURS["uniform load"], EXTRA_COLOURS["uniform friction"]])
    ax.set_xlabel("frequency (Hz)")
    ax.set_title("Uniform load, uniform friction\nand the contact distribution",
                 fontsize="medium")
    legend_outside(ax)
    return fig


def fig13_single(st: DynamicsStudy) -> Any:
    """The single mass–spring–damper at the centre point against the chain's centre node."""
    fig, (a1, a2) = figure(1, 2)
    chain = st.by_curvature[1]
    c, s = chain.sim, st.single.sim
    window = c.t <= 4 * ZOOM
    chain_x, single_x = 1e3 * c.x[window, chain.node("centre")], 1e3 * s.x[window, 0]
    a1.plot(c.t[window], chain_x, color="0.55", lw=2.2, label="chain, centre node")
    a1.plot(s.t[window], single_x, color=EXTRA_COLOURS["single"], lw=1.0, ls="--",
            label="single node")
    a1.set_xlabel("time (s)")
    a1.set_ylabel(_REST)
    a1.legend(loc="lower right", fontsize="small")
    if chain_x.shape == single_x.shape and coincide([chain_x, single_x]):
        _note(a1, "the curves coincide (within 1 %)")
    spectra = []
    for r, label, colour, lw, ls in ((chain, "chain, centre node", "0.55", 2.2, "-"),
                                     (st.single, "single node", EXTRA_COLOURS["single"], 1.0,
                                      "--")):
        f = r.spectrum.frequency
        keep = f <= F_MAX
        spectra.append(1e6 * r.spectrum.node_amplitude[keep, r.node("centre")])
        a2.plot(f[keep], spectra[-1], color=colour, lw=lw, ls=ls, label=label)
    a2.set_xlim(0.0, F_MAX)
    a2.set_ylim(bottom=0.0)
    a2.set_xlabel("frequency (Hz)")
    a2.set_ylabel("amplitude at the centre (µm)")
    if spectra[0].shape == spectra[1].shape and coincide(spectra):
        _note(a2, "the curves coincide (within 1 %)")
    a2.legend(loc="upper right", fontsize="small")
    fig.suptitle("Single mass–spring–damper against the 308-node chain, at the centre point")
    return fig


def fig14_attachment(st: DynamicsStudy) -> Any:
    """Asymmetric loading: the spectra and the amplitude along the blade."""
    fig, (a1, a2) = figure(1, 2)
    labels = [f"{n} attachment" for n in cases.ATTACHMENT_NAMES]
    _spectra(a1, list(st.by_attachment), labels, list(CASE_COLOURS))
    a1.set_xlabel("frequency (Hz)")
    a1.legend(loc="upper right", fontsize="small")
    s = st.design.blade.s
    for r, label, colour in zip(st.by_attachment, labels, CASE_COLOURS, strict=True):
        a2.plot(s, 1e3 * r.peak_to_peak, color=colour, label=label)
    a2.set_xlabel("position from heel s (m)")
    a2.set_ylabel(f"peak-to-peak after {TRANSIENT:g} s (mm)")
    a2.set_ylim(bottom=0.0)
    legend_outside(a2)
    fig.suptitle("Asymmetric loading: attachment towards heel or tip")
    return fig


def fig17_design_aim(st: DynamicsStudy) -> Any:
    """The uniform-friction design aim simulated directly: the distributions, their friction
    force, and the vibration they give."""
    d = st.design
    w = np.full(d.blade.n_nodes, d.blade.ds)
    w[[0, -1]] *= 0.5
    mu = np.asarray(d.friction.mu(d.omega * d.blade.radius))
    rows = [("contact distribution (nominal)", st.by_curvature[1], CASE_COLOURS[1]),
            ("uniform load", st.uniform_load, EXTRA_COLOURS["uniform load"]),
            ("uniform friction force", st.uniform_friction, EXTRA_COLOURS["uniform friction"])]
    fig, axes = figure(1, 3, height=3.4, width=12.0)
    for i, (label, r, colour) in enumerate(rows):
        force = np.asarray(r.sim.normal_force)
        style = {"color": colour, "ls": STYLES[i], "lw": (2.4, 1.6, 1.4)[i], "label": label}
        axes[0].plot(d.blade.s, force / w, **style)
        axes[1].plot(d.blade.s, mu * force / w, **style)
        axes[2].plot(d.blade.s, 1e3 * r.peak_to_peak, **style)
    axes[0].set_ylabel("lip pressure (N/m)")
    axes[1].set_ylabel("steady friction force (N/m)")
    axes[2].set_ylabel(f"peak-to-peak after {TRANSIENT:g} s (mm)")
    for ax in axes:
        ax.set_xlabel("position from heel s (m)")
        ax.set_ylim(bottom=0.0)
    for ax in axes:
        ax.legend(loc="lower center", fontsize="x-small")
    pressures = [np.asarray(r.sim.normal_force) / w for _, r, _ in rows[:2]]
    if coincide(pressures):
        _note(axes[0], "the contact distribution is uniform here:\nits curves and the "
                       "uniform load's coincide")
    fig.suptitle("Uniform load or uniform friction force: the paper's design aim, simulated")
    return fig


def fig18_robustness(findings: list[Finding]) -> Any:
    """Which finding holds on which variant of the reference."""
    names = list(findings[0].variants)
    grid = np.array([[1.0 if f.holds else 0.0] + [1.0 if f.variants[n] else 0.0 for n in names]
                     for f in findings])
    fig, ax = figure(height=4.2, width=11.0)
    ax.imshow(grid, cmap=verdict_map(), vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_yticks(range(len(findings)), [f"finding {f.number}" for f in findings])
    ax.set_xticks(range(len(names) + 1), ["reference", *names], rotation=60, ha="right",
                  fontsize="small")
    for i, f in enumerate(findings):
        k, n = f.robustness
        ax.text(len(names) + 0.7, i, f"{k}/{n}", va="center", fontsize="small")
    ax.set_title("Where each finding holds (blue) or not (orange): reference and variants")
    return fig


def dynamics_figures(st: DynamicsStudy, out: Path) -> list[Path]:
    """Figures 10–14 and 17."""
    files: list[Path] = []
    for name, make in (("fig10_displacement_by_curvature.png", fig10_histories),
                       ("fig11_amplitude_along_blade.png", fig11_amplitude),
                       ("fig12a_spectrum_by_curvature.png", fig12a_spectra),
                       ("fig12b_uniform_load.png", fig12b_uniform),
                       ("fig13_single_node_vs_chain.png", fig13_single),
                       ("fig14_asymmetric_loading.png", fig14_attachment),
                       ("fig17_uniform_friction_design_aim.png", fig17_design_aim)):
        save(make(st), out / name, files)
    return files


def fig19_scans(scans: list[Scan]) -> Any:
    """Where each finding holds as the deciding value moves (the reference's value ringed)."""
    from .. import reference

    fig, axes = figure(1, len(scans), height=3.2, width=11.0)
    ref_values = {"blade.foundation_stiffness": reference.FOUNDATION, "omega": reference.OMEGA}
    for ax, scan in zip(np.atleast_1d(axes), scans, strict=True):
        numbers = sorted(next(iter(scan.verdicts.values())))
        grid = np.array([[1.0 if scan.verdicts[v][n] else 0.0 for v in scan.values]
                         for n in numbers])
        ax.imshow(grid, cmap=verdict_map(), vmin=0.0, vmax=1.0, aspect="auto")
        ax.set_yticks(range(len(numbers)), [f"finding {n}" for n in numbers])
        ax.set_xticks(range(len(scan.values)), [f"{v:.3g}" for v in scan.values],
                      fontsize="small")
        ref = ref_values.get(scan.field)
        if ref is not None and ref in scan.values:
            ax.axvline(scan.values.index(ref), color="k", lw=1.2, ls=":")
        ax.set_xlabel(f"{scan.field} ({scan.unit}); dotted: the reference")
    fig.suptitle("Where the findings hold (blue) or not (orange) as the deciding value moves")
    return fig
