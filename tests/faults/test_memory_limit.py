"""The fault suite under a process memory limit (issue 21, item 10): each size check compares
with what this process may take (``ulimit -v``, a cgroup's limit), not the machine's RAM, so
under ``ulimit -v`` every request too large for it is a clean InputError before any work
starts: no PanicException from the binding (NumPy failing to allocate an output), no
MemoryError after minutes of integration. Each case runs in a child under ``ulimit -v``."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import faultlib as fl
import pytest

HERE = Path(__file__).parent
#: The child's address-space limit (KiB): wiperrs imported takes about 0.2 GB of it.
LIMIT_KIB = 1_500_000

_CHILD = """
import json, math, sys
sys.path.insert(0, {here!r})
import faultlib as fl
import numpy as np
import wiperrs
from wiperrs import *
pattern = WipePattern(math.radians(90), 45)
for name, call, names in {cases!r}:
    outcome = fl.classify(lambda: eval(call), names=names)
    print(json.dumps({{"name": name, "cls": outcome.cls, "detail": outcome.detail}}),
          flush=True)
"""

#: (name, call, the words a clean refusal names); each must be refused by its size.
TOO_LARGE = [
    ("simulate(reference, t_end=500, 2000 Hz)", "wiperrs.run(Design.reference()"
     ".with_overrides({'run.t_end': 500.0, 'run.sample_rate': 2000.0}))", ("t_end", "output")),
    ("solve_contact_many(10**6 screens)", "solve_contact_many(Blade.reference(), "
     "[Screen.arc(0.5)] * 10**6, 15.0)", ("screens",)),
    # contact_through_arc(n_angles=10**7) (22.9 GiB) is now refused by its range, before
    # any size check (MAX_ARC_ANGLES: tests/faults/test_counts.py).
    ("optimise_blade(n_nodes=20000, knots='element')", "optimise_blade(Design.paper_chain()"
     ".with_overrides({'blade.n_nodes': 20000}), knots='element')", ("knots",)),
    ("sweep(10**7 designs)", "wiperrs.sweep(Design.paper_chain(), grid={'run.load': "
     "list(np.linspace(10, 20, 10**4)), 'run.attachment': list(np.linspace(0.3, 0.7, 10**3))}, "
     "progress=False)", ("grid", "designs")),
    ("simulate_wipe(600 s in memory)", "simulate_wipe(None, Surface.reference(), pattern, "
     "600.0, progress=False)", ("store", "memory")),
]
#: Past the Python check (as if it were wrong), the core's own check or the binding's fallible
#: allocation of the outputs refuses it: never a PanicException.
BEHIND = [("simulate, the Python check bypassed", "(setattr(wiperrs._common.checks, "
           "'memory_limit', lambda: 2**62), wiperrs.run(Design.reference().with_overrides("
           "{'run.t_end': 60.0, 'run.sample_rate': 2000.0})))[1]", ("output",))]
#: What fits still runs.
FITS = [("solve_contact(reference)", "solve_contact(Blade.reference(), Screen.arc(0.5), 15.0)",
         ("blade",))]


#: How a refusal by size reads (the checks; the binding's failed allocation).
_SIZED = ("this process may take", "available to this process", "could not be allocated")


def _run_limited(cases: list[tuple[str, str, tuple[str, ...]]]) -> list[tuple[str, fl.Outcome]]:
    code = _CHILD.format(here=str(HERE), cases=cases)
    proc = subprocess.run(["sh", "-c", f'ulimit -v {LIMIT_KIB} && exec "$0" -c "$1"',
                           sys.executable, code], capture_output=True, text=True, timeout=120,
                          check=False)
    done = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    out = [(d["name"], fl.Outcome(d["cls"], d["detail"])) for d in done]
    if len(out) < len(cases):  # the child died on the next case
        out.append((cases[len(out)][0], fl.Outcome("crash", f"status {proc.returncode}: "
                                                            f"{proc.stderr.strip()[-300:]}")))
    return out


@pytest.mark.skipif(shutil.which("sh") is None or sys.platform != "linux",
                    reason="needs a POSIX shell's ulimit -v on Linux")
def test_sizes_beyond_a_process_limit_are_refused_before_any_work() -> None:
    got = _run_limited(TOO_LARGE + FITS + BEHIND)
    bad = []
    for name, outcome in got:
        fl.record("memory limit", name, f"ulimit -v {LIMIT_KIB}", outcome)
        want = "valid result" if name in dict((n, c) for n, c, _ in FITS) else "clean error"
        if outcome.cls != want or (want == "clean error"
                                   and not any(w in outcome.detail for w in _SIZED)):
            bad.append(f"{name}: {outcome.cls}: {outcome.detail[:200]}")
    assert len(got) == len(TOO_LARGE) + len(FITS) + len(BEHIND) and bad == [], "\n".join(bad)
