"""The lip chain after a step in wiping speed: displacements, energy balance, spectrum.

Runs the reference design (contact, then the 308-node chain), prints its summary and the
energy balance residual, the whole-blade spectrum's peaks after the transient, and the same
run by the adaptive dopri5 integrator (ode45's method) for comparison.

    python examples/dynamics_and_spectrum.py [--fast] [--out DIR]
"""

from __future__ import annotations

import numpy as np
from _common import setup

import wiperrs

fast, out = setup(__doc__.splitlines()[0])
t_end = 0.5 if fast else 3.0
design = wiperrs.Design.paper_chain().replace("t_end", t_end)
result = wiperrs.run(design, energy=True)
sim = result.simulation
print(result)
assert sim.energy is not None
print(f"energy balance: largest residual {np.abs(sim.energy.residual).max():.2e} J of "
      f"{sim.energy.friction_work[-1]:.3e} J friction work")

settled = sim.t > t_end / 3  # drop the start-up transient
spec = wiperrs.analysis.spectrum(sim.x[settled], sample_rate=design.sample_rate)
peaks = wiperrs.analysis.find_peaks(spec, n=5)
print(f"dominant frequency {spec.dominant_frequency:.1f} Hz (resolution {spec.resolution:.2f} "
      "Hz); peaks: " + ", ".join(f"{p.frequency:.1f} Hz" for p in peaks))

ax = sim.plot()
ax.figure.savefig(out / "displacement.png", dpi=120)
ax = spec.plot()
ax.figure.savefig(out / "spectrum.png", dpi=120)

# The same run with the adaptive Dormand-Prince integrator, a few nodes recorded.
nodes = [0, design.blade.n_nodes // 2, -1]
rk4 = wiperrs.run(design, record=nodes).simulation
dp = wiperrs.run(design, method="dopri5", record=nodes).simulation
gap = np.abs(dp.x - rk4.x).max() / np.abs(rk4.x).max()
print(f"dopri5: {dp.steps} steps ({dp.rejected_steps} rejected) against RK4's {rk4.steps}; "
      f"largest difference {gap:.1e} of the largest displacement")
sim.to_xarray().to_netcdf(out / "simulation.nc")
print(f"wrote {out / 'displacement.png'}, {out / 'spectrum.png'}, {out / 'simulation.nc'}")
