"""A design sweep: load, screen curvature and attachment point, one DataFrame row per design.

Runs the full factorial in one parallel call into the Rust core, prints the designs with the
least heel vibration and the effect of each parameter, and writes the table as CSV.

    python examples/design_sweep.py [--fast] [--out DIR]
"""

from __future__ import annotations

from _common import setup

import wiperrs

fast, out = setup(__doc__.splitlines()[0])
base = wiperrs.Design.paper_chain().replace("t_end", 0.3 if fast else 2.0)
cases = wiperrs.cases  # the study's named loads, curvatures and attachment points
if fast:
    grid = {"load": [cases.LOADS[0], cases.LOADS[2]],
            "screen.curvature": [cases.CURVATURES[0], cases.CURVATURES[2]]}
else:
    grid = {"load": list(cases.LOADS), "screen.curvature": list(cases.CURVATURES),
            "attachment": list(cases.ATTACHMENTS)}
df = wiperrs.sweep(base, grid=grid, progress=False)
assert df["error"].isna().all(), df[df["error"].notna()]
print(f"{len(df)} designs")
columns = [*grid, "heel_force_N", "heel_p2p_m", "dominant_frequency_Hz"]
print(df.sort_values("heel_p2p_m")[columns].head().to_string(index=False))
for name in grid:
    print(f"mean heel peak-to-peak (mm) by {name}:",
          (1e3 * df.groupby(name)["heel_p2p_m"].mean()).round(3).to_dict())
df.to_csv(out / "sweep.csv", index=False)
print(f"wrote {out / 'sweep.csv'}")
