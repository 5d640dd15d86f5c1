"""Whole wipe cycles on the reference design (the paper's aim: the blade "as it transitions
through a full arc of wipe"): the contact distribution over the arc and the lip vibration
through the reversals. Not one of the nine findings; figures and key numbers for the report.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import reference, validity
from .._common.style import CASE_COLOURS, figure, save
from ..contact.surface import Surface
from ..design import Design
from ..wipe.arc import contact_through_arc
from ..wipe.pattern import WipePattern
from ..wipe.run import simulate_wipe

#: The demo's wipe: the reference pattern (:mod:`wiperrs.reference`).
ARC_DEGREES = math.degrees(reference.WIPE_ARC)
CYCLES_PER_MINUTE = reference.WIPE_CYCLES_PER_MINUTE


def _arc_figure(arc: Any) -> Any:
    """The pressure over s and theta, and its departure from the mean over the arc (the
    part that changes as the blade sweeps)."""
    fig, (a1, a2) = figure(1, 2, height=4.0, width=11.0)
    arc.plot(a1)
    a1.set_title("lip pressure through the arc")
    dev = arc.pressure - arc.pressure.mean(axis=0)
    lim = float(np.abs(dev).max()) or 1.0
    mesh = a2.pcolormesh(arc.s, np.degrees(arc.theta), dev, shading="nearest", cmap="RdBu_r",
                         vmin=-lim, vmax=lim)
    fig.colorbar(mesh, ax=a2, label="pressure minus its mean over the arc (N/m)")
    a2.set_xlabel("position from heel s (m)")
    a2.set_ylabel("wipe angle theta (deg)")
    a2.set_title("how it changes as the blade sweeps")
    fig.suptitle("Contact through the arc of wipe (reference windscreen)")
    return fig


def _run_figure(run: Any, seconds: float) -> Any:
    fig, (a1, a2) = figure(2, 1, height=6.5, width=9.0, sharex=True)
    t, x = np.asarray(run.t), np.asarray(run.x)
    for k, (name, colour) in enumerate(zip(("heel", "centre", "tip"), CASE_COLOURS,
                                           strict=True)):
        a1.plot(t, x[:, k] * 1e3, lw=0.6, color=colour, label=name)
    for i, r in enumerate(run.reversals):
        a1.axvline(r, color="0.5", lw=0.6, ls="--", label="reversal" if i == 0 else None)
    flip = 1e3 * reference.LIP_FLIP_TRAVEL
    for sign in (1, -1):  # the lip flips over beyond this travel (the model's validity)
        a1.axhline(sign * flip, color="k", lw=0.8, ls=":",
                   label=f"flip-over ({flip:g} mm)" if sign > 0 else None)
    a1.set_ylabel("displacement from the lip's rest (mm)")
    # The legend above the panel, not beside it: a right-hand column would push the
    # spectrogram's colour bar away from its plot.
    a1.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=5, fontsize="small",
              frameon=False)
    fig.suptitle(f"{seconds:g} s of wiping, {ARC_DEGREES:g}° at {CYCLES_PER_MINUTE:g} "
                 "cycles/min: friction flips at each reversal", fontsize="medium")
    run.plot_spectrogram(a2, f_max=300.0)
    a2.set_xlabel("time (s)")
    return fig


def wipe_part(design: Design, out: Path, *, seconds: float) -> tuple[list[Path], dict[str, Any]]:
    """Contact over the arc (figure 15) and ``seconds`` of wiping (figure 16)."""
    surface = Surface.reference()
    pattern = WipePattern(reference.WIPE_ARC, CYCLES_PER_MINUTE)
    arc = contact_through_arc(design.blade, surface, pattern, design.load, design.attachment)
    files: list[Path] = []
    save(_arc_figure(arc), out / "fig15_contact_through_arc.png", files)
    n = design.blade.n_nodes
    with validity.silenced():
        run = simulate_wipe(design, surface, pattern, seconds, progress=False,
                            record=[0, (n - 1) // 2, n - 1])
    save(_run_figure(run, seconds), out / "fig16_wipe_cycle_spectrogram.png", files)
    x = np.asarray(run.x)
    pressure = np.asarray(arc.pressure)
    results = {
        "arc_degrees": ARC_DEGREES, "cycles_per_minute": CYCLES_PER_MINUTE,
        "seconds": seconds, "reversals_s": [float(r) for r in run.reversals],
        "heel_pressure_range_N_per_m": [float(pressure[:, 0].min()),
                                        float(pressure[:, 0].max())],
        "tip_pressure_range_N_per_m": [float(pressure[:, -1].min()),
                                       float(pressure[:, -1].max())],
        "heel_rms_mm": float(np.sqrt(np.mean((x[:, 0] - x[:, 0].mean()) ** 2)) * 1e3),
        "heel_max_travel_mm": float(np.abs(x[:, 0]).max() * 1e3),
        # The run's validity warnings (the report lists them): the chain flips at reversals.
        "warnings": list(run.warnings),
    }
    return files, results
