"""The figures of the blade in motion (24, 25): its modes, and its speed-step spectra beside
the paper's chain. Spectra are whole-blade Fourier decompositions after the start-up (the mean
over the nodes of each node's amplitude spectrum), in mm, on a log scale: the body's modes and
the lip tip are decades apart in amplitude."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import analysis, cases
from .._common.style import CASE_COLOURS, figure, legend_outside, save
from .dynamics import DynamicsStudy
from .measures import TRANSIENT
from .two_layer import TwoLayerStudy

#: Spectra are drawn up to this frequency (Hz): past the lip tip and the body modes the runs
#: excite, below the 2.5 kHz Nyquist frequency of the 5 kHz sampling.
F_MAX = 1000.0
#: Mode shapes drawn (the lowest ones).
SHAPES = 6
#: Floor of the log amplitude axis, relative to the highest peak drawn.
FLOOR = 1e-5
LIP_COLOUR = "#D55E00"
MODE_COLOUR = "0.45"


def _mode_lines(ax: Any, st: TwoLayerStudy, *, labels: bool) -> None:
    for i, f in enumerate(st.mode_frequencies):
        if f <= F_MAX:
            ax.axvline(f, color=MODE_COLOUR, lw=0.7, ls="--",
                       label="body modes on the arm" if labels and i == 0 else None)
    ax.axvline(st.lip_frequency, color=LIP_COLOUR, lw=0.9, ls=":",
               label="lip tip on a fixed body" if labels else None)


def fig24_modes(st: TwoLayerStudy) -> Any:
    """The undamped body modes on the arm (lip tip as added mass) and the lip tip's own
    frequency: shapes along the blade, labelled with their frequency."""
    design = st.dynamics.design
    s = 1e3 * np.asarray(design.blade.s)
    lo, hi = (1e3 * v for v in design.support())
    fig, axes = figure(SHAPES // 2, 2, height=6.8, sharex=True, sharey=True)
    for i, ax in enumerate(np.ravel(axes)):
        ax.axvspan(lo, hi, color="0.9", lw=0, zorder=0, label="arm connector")
        ax.axhline(0.0, color="0.6", lw=0.5)
        if i < len(st.mode_frequencies):
            ax.plot(s, st.mode_shapes[i], color=CASE_COLOURS[0], lw=1.4,
                    label="body (the lip tip rides with it)")
            ax.set_title(f"mode {i + 1}: {st.mode_frequencies[i]:.1f} Hz", fontsize="small")
    for ax in np.asarray(axes)[-1]:
        ax.set_xlabel("s from the heel (mm)")
    for ax in np.asarray(axes)[:, 0]:
        ax.set_ylabel("lateral shape")
    np.ravel(axes)[1].legend(loc="lower right", fontsize="x-small")
    rest = ", ".join(f"{f:.0f}" for f in st.mode_frequencies[SHAPES:])
    fig.suptitle(f"Blade in motion: body modes on the arm (higher: {rest} Hz); the lip tip "
                 f"alone on its hinge rings at {st.lip_frequency:.0f} Hz", fontsize="medium")
    return fig


def _spectrum_line(ax: Any, spec: analysis.Spectrum, label: str, colour: str,
                   **kw: Any) -> float:
    f = spec.frequency
    keep = (f > 0.0) & (f <= F_MAX)
    amp = 1e3 * spec.amplitude[keep]
    ax.semilogy(f[keep], amp, color=colour, lw=1.0, label=label, **kw)
    return float(amp.max())


def fig25_spectra(st: TwoLayerStudy, chain: DynamicsStudy) -> Any:
    """Speed-step spectra of the blade in motion by curvature (the lip tip, and the body for
    the nominal case) above the paper's chain in the nominal case."""
    fig, (top, bottom) = figure(2, 1, height=7.0, width=10.0, sharex=True)
    top_peak = 0.0
    for r, name, colour in zip(st.dynamics.by_curvature, cases.CURVATURE_NAMES, CASE_COLOURS,
                               strict=True):
        top_peak = max(top_peak, _spectrum_line(top, r.spectrum, f"lip tip, {name} curvature",
                                                colour))
    nominal = st.dynamics.by_curvature[1].sim
    assert nominal.body_x is not None  # the blade in motion records its body
    body = analysis.spectrum(nominal.body_x[nominal.t >= TRANSIENT],
                             sample_rate=nominal.sample_rate)
    _spectrum_line(top, body, "body, nominal curvature", "k", ls="--")
    _mode_lines(top, st, labels=True)
    top.set_ylim(FLOOR * top_peak, 3.0 * top_peak)
    top.set_ylabel("amplitude (mm)")
    top.set_title("Blade in motion (two-layer reference)", fontsize="small")
    legend_outside(top)
    peak = _spectrum_line(bottom, chain.by_curvature[1].spectrum,
                          "lip chain, nominal curvature", CASE_COLOURS[1])
    _mode_lines(bottom, st, labels=False)
    bottom.set_ylim(FLOOR * peak, 3.0 * peak)
    bottom.set_ylabel("amplitude (mm)")
    bottom.set_title("The paper's chain (one layer on a fixed base)", fontsize="small")
    legend_outside(bottom)
    bottom.set_xlim(0.0, F_MAX)
    bottom.set_xlabel(f"frequency (Hz); after {TRANSIENT:g} s of a step to "
                      f"{st.dynamics.design.omega:.3g} rad/s")
    fig.suptitle("Speed-step spectra: which part of the blade rings", fontsize="medium")
    return fig


def two_layer_figures(st: TwoLayerStudy, chain: DynamicsStudy, out: Path) -> list[Path]:
    """Write figures 24 and 25."""
    files: list[Path] = []
    save(fig24_modes(st), out / "fig24_two_layer_modes.png", files)
    save(fig25_spectra(st, chain), out / "fig25_two_layer_spectra.png", files)
    return files
