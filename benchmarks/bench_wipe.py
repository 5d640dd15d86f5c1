"""Wipe section: ten minutes of wiping (600 s, dt = 1e-4 s, 308 nodes) streamed to an HDF5
store with 1 kHz output and every reduction on, in a child process on one core; its wall
time against the 60 s target, and its peak RSS against a run a tenth as long (memory must
not grow with the duration; target <= 300 MB).

Each run is a fresh ``python`` child whose own peak RSS (``VmHWM``) is read, with rayon, BLAS
and OpenMP held to one thread. Quick mode runs 20 s and 5 s instead.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from _table import Row

ROOT = Path(__file__).resolve().parents[1]
TARGET_WALL = 60.0
TARGET_RSS_MB = 300.0

_CHILD = r"""
import json, math, resource, sys, time
from pathlib import Path
import wiperrs
duration, store = float(sys.argv[1]), Path(sys.argv[2])
pattern = wiperrs.WipePattern(math.radians(90.0), 45.0)
t0 = time.perf_counter()
run = wiperrs.simulate_wipe(None, wiperrs.Surface.reference(), pattern, duration,
                            store=store, progress=False, dt=1e-4, sample_rate=1000.0)
wall = time.perf_counter() - t0
# VmHWM is this process's own peak RSS; ru_maxrss would also count the parent's peak, which
# Linux carries across fork and exec.
status = Path("/proc/self/status")
hwm = [line for line in status.read_text().splitlines() if line.startswith("VmHWM:")]
rss_kb = float(hwm[0].split()[1]) if hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"wall": wall, "rss_mb": rss_kb / 1024.0, "samples": run.samples,
                  "strokes": len(run.strokes), "bytes": store.stat().st_size,
                  "nodes": int(run.record.size), "complete": run.complete}))
"""


def _child(duration: float, folder: Path) -> dict[str, float]:
    env = dict(os.environ, RAYON_NUM_THREADS="1", OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    store = folder / f"wipe_{duration:g}s.h5"
    out = subprocess.run([sys.executable, "-c", _CHILD, str(duration), str(store)], cwd=ROOT,
                         env=env, capture_output=True, text=True, check=True).stdout
    result: dict[str, float] = json.loads(out.strip().splitlines()[-1])
    store.unlink()
    return result


def run(quick: bool = False) -> list[Row]:
    long_s, short_s = (20.0, 5.0) if quick else (600.0, 60.0)
    sec = "wipe"
    with tempfile.TemporaryDirectory(prefix="wiperrs-bench-") as tmp:
        folder = Path(tmp)
        short = _child(short_s, folder)
        long = _child(long_s, folder)
    steps = long_s / 1e-4
    ns = long["wall"] * 1e9 / (steps * long["nodes"])
    wall_ratio = (f"{long['wall'] / TARGET_WALL:.2f} of the 60 s target" if not quick
                  else f"{long['wall'] / long_s:.3f} s per simulated s")
    case = f"{long_s:g} s wipe, 308 nodes, dt 1e-4 s, 1 kHz to HDF5"
    grow = long["rss_mb"] - short["rss_mb"]
    return [
        Row(sec, case, "wiperrs.simulate_wipe (one core)", long["wall"], "s", wall_ratio,
            f"{ns:.1f} ns/node-step all in; {long['strokes']:g} strokes; "
            f"store {long['bytes'] / 1e9:.2f} GB"),
        Row(sec, f"peak RSS, {long_s:g} s run", "wiperrs.simulate_wipe", long["rss_mb"], "MB",
            f"{long['rss_mb'] / TARGET_RSS_MB:.2f} of the 300 MB target",
            f"{grow:+.1f} MB vs the {short_s:g} s run ({long_s / short_s:g}x longer)"),
        Row(sec, f"peak RSS, {short_s:g} s run", "wiperrs.simulate_wipe", short["rss_mb"],
            "MB", "", f"wall {short['wall']:.2f} s"),
    ]


if __name__ == "__main__":
    from _table import render

    print(render(run(quick="--quick" in sys.argv)))
