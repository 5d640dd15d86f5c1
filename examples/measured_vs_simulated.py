"""Measured accelerometer data against a simulation: read a CSV, compare the spectra.

A real record comes from an accelerometer on the blade in a rig. This example makes a
stand-in one first — the simulated heel acceleration of a slightly different blade (a 4 % heavier
lip) with sensor noise, written as a CSV with a header — then reads it with
:func:`wiperrs.io.read_accelerometer`, simulates the reference design and scores how well the
spectral peaks align (:func:`wiperrs.analysis.compare_spectra`). Pass ``--measured FILE`` to
use your own record (time s, acceleration m/s²).

    python examples/measured_vs_simulated.py [--fast] [--out DIR] [--measured CSV]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from _common import setup

import wiperrs

measured_path = None
if "--measured" in sys.argv:  # taken out before the shared options are parsed
    i = sys.argv.index("--measured")
    measured_path = Path(sys.argv[i + 1])
    del sys.argv[i:i + 2]
fast, out = setup(__doc__.splitlines()[0])
t_end = 1.0 if fast else 4.0
design = wiperrs.Design.paper_chain().replace("t_end", t_end)
t_start = t_end / 4  # after the start-up transient


def heel_acceleration(d: wiperrs.Design) -> tuple[np.ndarray, np.ndarray]:
    """Time (s) and simulated heel acceleration (m/s²) of a design."""
    sim = wiperrs.run(d, record=[0]).simulation
    return sim.t, wiperrs.analysis.acceleration(sim.x[:, 0], sample_rate=d.sample_rate)


if measured_path is None:
    t, a = heel_acceleration(design.replace("lip.mass", 1.04 * design.lip.mass))
    a = a + 0.05 * np.abs(a).max() * np.random.default_rng(7).standard_normal(a.size)
    measured_path = out / "accelerometer.csv"
    np.savetxt(measured_path, np.column_stack([t, a]), delimiter=",",
               header="time_s,acceleration_m_s2", comments="")
record = wiperrs.io.read_accelerometer(measured_path)
print(f"measured: {record.t.size} samples at {record.sample_rate:g} Hz from {measured_path}")

t, a = heel_acceleration(design)
simulated = wiperrs.analysis.spectrum(a[t > t_start], sample_rate=design.sample_rate)
measured = record.spectrum(t_start=t_start)
comparison = wiperrs.analysis.compare_spectra(measured, simulated, n_peaks=5)
print(f"peak alignment score {comparison.score:.2f} (1 = every peak matched); dominant "
      f"frequency error {comparison.dominant_error:+.1f} Hz")
for m in comparison.matches:
    print(f"  measured {m.measured.frequency:6.1f} Hz ~ simulated {m.simulated.frequency:6.1f} Hz")
ax = comparison.plot()
ax.figure.savefig(out / "measured_vs_simulated.png", dpi=120)
print(f"wrote {out / 'measured_vs_simulated.png'}")
