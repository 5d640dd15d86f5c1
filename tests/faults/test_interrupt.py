"""Ctrl-C latency: a long call stops within 0.5 s of SIGINT with KeyboardInterrupt.

Each case runs in a child process that installs ``signal.default_int_handler`` itself (as an
interactive Python does), starts the call, sends itself SIGINT from a timer thread once the
call is under way, and reports how long the call took to stop after the signal. The binding
raises the core's cancel token on Ctrl-C (``errors::run_cancellable``) and the core polls it
inside its long loops (integrators, contact batch, design batch); the optimiser and the sweep
look between their Python-side steps.

``solve_contact_many`` is also signalled early (0.1 s, 0.3 s), while its outputs are being
allocated: writing zeros into 600 MB of batch outputs before the first poll once held a
Ctrl-C 0.6-0.85 s (now the allocator's zeroed pages are touched only as results land).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import faultlib as fl
import pytest

#: The bound on the interrupt latency (s).
LATENCY_S = 0.5
#: How long after the call starts the signal is sent (s): the call is well under way.
DELAY_S = 0.5

_CHILD = """
import json, os, signal, sys, threading, time
signal.signal(signal.SIGINT, signal.default_int_handler)
import numpy as np
import wiperrs
from wiperrs import Design, Screen, simulate, solve_contact, solve_contact_many

{setup}

sent = []

def fire():
    time.sleep({delay})
    sent.append(time.perf_counter())
    os.kill(os.getpid(), signal.SIGINT)

threading.Thread(target=fire, daemon=True).start()
start = time.perf_counter()
try:
    {call}
    outcome = "finished"
except KeyboardInterrupt:
    outcome = "interrupted"
end = time.perf_counter()
print(json.dumps({{"outcome": outcome, "total_s": end - start,
                   "latency_s": end - sent[0] if sent else None}}), flush=True)
os._exit(0)  # an executor's running tasks are not waited for
"""

REFERENCE = """
design = Design.paper_chain()
contact = solve_contact(design.blade, design.screen, design.load)
# Warm up: the first sweep imports pandas and tqdm (about a second), which a signal would
# interrupt instead of the work under test.
wiperrs.sweep(design.with_overrides({"blade.n_nodes": 31, "t_end": 0.01}), progress=False)


def sized(run, small, target=5.0, most=None):
    # The size making run(size) last about `target` seconds on this machine (timed on
    # `small`): long enough, on a fast machine as on a loaded one, that a latency over
    # 0.5 s cannot come from the call ending by itself.
    t0 = time.perf_counter()
    run(small)
    rate = small / max(time.perf_counter() - t0, 1e-6)
    size = max(small, int(rate * target))
    return size if most is None else min(size, most)


def lip_run(t_end):
    return simulate(contact.force, design.blade.radius, 1.0, t_end, lip=design.lip,
                    friction=design.friction, dt=1e-4, sample_rate=2000.0, record=[0])


rng = np.random.default_rng(1)
s = design.blade.s


def rough(count):
    # Rough screens: partial contact, several active-set iterations per screen.
    return [Screen.profile(-rng.uniform(0, 3) * (s - 0.3) ** 2 / 2 + sum(
        rng.normal(0, 2e-3) * np.sin(2 * np.pi * s / rng.uniform(0.05, 0.7)
                                     + rng.uniform(0, 6)) for _ in range(4)))
        for _ in range(count)]
"""

CASES = {
    # One long core call: depends on the core polling the token.
    "simulate": (REFERENCE + "t_end = sized(lip_run, 2)", "lip_run(t_end)", "core"),
    "solve_contact_many": (
        REFERENCE + "pool = rough(2000)\n"
        "count = sized(lambda k: solve_contact_many(design.blade, pool[:k], 5.0, 0.3), 500,"
        " most=60000)\nscreens = (pool * (count // len(pool) + 1))[:count]",
        "solve_contact_many(design.blade, screens, 5.0, 0.3)", "core"),
    "sweep, one long design": (
        REFERENCE + "t_end = sized(lip_run, 2)",
        "wiperrs.sweep(design.with_overrides({'t_end': float(t_end)}), grid={'load': [15.0]}, "
        "progress=False)", "core"),
    # The optimiser: a Python loop of short core calls. It returns its best feasible point
    # with "interrupted" in its message (and converged False) rather than raising: the child
    # turns that into the KeyboardInterrupt it measures.
    "optimise_blade through a wipe": (
        REFERENCE + "surface = wiperrs.Surface.reference()\n"
        "pattern = wiperrs.WipePattern(1.5, 45.0)",
        "best = wiperrs.optimise_blade(design, surface=surface, pattern=pattern, knots=40, "
        "max_iterations=100000, tolerance=1e-300, progress=False)\n"
        "    if 'interrupted' in best.message and not best.converged:\n"
        "        raise KeyboardInterrupt", "python"),
    # Many short designs: the sweep looks at Ctrl-C between its batches (Python side).
    "sweep, many designs": (REFERENCE + "grid = {'load': list(np.linspace(10, 20, 400))}",
                            "wiperrs.sweep(design.with_overrides({'t_end': 0.5}), grid=grid, "
                            "progress=False)", "python"),
    "sweep on an executor": (REFERENCE + "from concurrent.futures import ThreadPoolExecutor\n"
                             "pool = ThreadPoolExecutor(2)\n"
                             "grid = {'load': list(np.linspace(10, 20, 400))}",
                             "wiperrs.sweep(design.with_overrides({'t_end': 0.5}), grid=grid, "
                             "executor=pool, progress=False)", "python"),
}


def _measure(name: str, delay: float) -> dict[str, object]:
    setup, call, _ = CASES[name]
    code = _CHILD.format(setup=textwrap.dedent(setup), call=call, delay=delay)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, check=False)
    if proc.returncode != 0 or not proc.stdout.strip():
        fl.record("Ctrl-C", name, "SIGINT", fl.Outcome("crash", proc.stderr[-500:]))
        raise AssertionError(f"the child failed (status {proc.returncode}): {proc.stderr}")
    result: dict[str, object] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


#: Extra signal times (s) for calls that do heavy set-up before their first poll.
EARLY = {"solve_contact_many": [0.1, 0.3]}


@pytest.mark.parametrize(("name", "delay"), [(n, DELAY_S) for n in CASES] + [
    (n, d) for n, delays in EARLY.items() for d in delays])
def test_ctrl_c_stops_within_half_a_second(name: str, delay: float) -> None:
    result = _measure(name, delay)
    latency = result["latency_s"]
    stopped = result["outcome"] == "interrupted" and isinstance(latency, float)
    ok = stopped and latency <= LATENCY_S  # type: ignore[operator]
    case = name if delay == DELAY_S else f"{name}, signalled at {delay} s"
    fl.record("Ctrl-C", case, "SIGINT", fl.Outcome("clean error" if ok else "hang", f"{result}"))
    assert result["outcome"] == "interrupted", f"the call finished before the signal: {result}"
    assert latency is not None and latency <= LATENCY_S, (  # type: ignore[operator]
        f"{name} stopped {latency:.2f} s after SIGINT (allowed {LATENCY_S} s): {result}")
