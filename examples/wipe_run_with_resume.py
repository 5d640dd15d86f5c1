"""A whole wipe run streamed to a store (the wiperrs journal file), stopped part-way and resumed.

Runs the reference design over the reference screen surface for half the duration, then
resumes the same store to the full duration, and checks the result is bit-identical to one
uninterrupted run (what a resume after Ctrl-C gives too). Prints per-stroke statistics and
plots a spectrogram with the reversals marked.

    python examples/wipe_run_with_resume.py [--fast] [--out DIR]
"""

from __future__ import annotations

import math

import numpy as np
from _common import setup

import wiperrs

fast, out = setup(__doc__.splitlines()[0])
duration = 4.0 if fast else 30.0
design = wiperrs.Design.paper_chain()
surface = wiperrs.Surface.reference()
pattern = wiperrs.WipePattern(math.radians(90), 45)  # 90 degrees, 45 cycles/min
options = {"sample_rate": 1000.0, "progress": False, "record": [0, 153, 307]}

first = wiperrs.simulate_wipe(design, surface, pattern, duration / 2, store=out / "wipe.store",
                              overwrite=True, **options)
print(f"first part: {first.t_done:g} s of {first.duration:g} s")
resumed = wiperrs.simulate_wipe(design, surface, pattern, duration, store=out / "wipe.store",
                                resume=True, **options)
whole = wiperrs.simulate_wipe(design, surface, pattern, duration, store=out / "whole.h5",
                              overwrite=True, **options)
same = np.array_equal(np.asarray(resumed.x), np.asarray(whole.x))
print(f"resumed to {resumed.t_done:g} s; bit-identical to one uninterrupted run: {same}")
assert same

strokes = resumed.strokes
assert strokes is not None
rms = 1e3 * np.asarray(strokes.rms)
for k in range(len(strokes.index)):
    print(f"stroke {strokes.index[k]} ({'out' if strokes.direction[k] > 0 else 'back'}, "
          f"{strokes.t_start[k]:.2f}-{strokes.t_end[k]:.2f} s): rms heel {rms[k, 0]:.3f} mm, "
          f"centre {rms[k, 1]:.3f} mm, tip {rms[k, 2]:.3f} mm")
again = wiperrs.WipeRun.open(out / "wipe.store")  # reopened from the store alone
print(f"reopened: {again.t_done:g} s, last second at the heel "
      f"{1e3 * np.abs(again.x[-1000:, 0]).max():.3f} mm peak")
ax = resumed.plot_spectrogram()
ax.figure.savefig(out / "spectrogram.png", dpi=120)
print(f"wrote {out / 'wipe.store'} and {out / 'spectrogram.png'}")
