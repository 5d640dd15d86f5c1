"""Crash tests: the hostile sizes that once killed or hung the process (an allocation of
terabytes aborts in the core; a MemoryError; ten thousand threads), each in its own child
process so that a crash is seen as one (a signal or an abort status) and a hang as a timeout,
without taking the suite down. Each must now be a clean error, within seconds."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import faultlib as fl

HERE = Path(__file__).parent
#: Seconds a child may take (start-up included) before its case counts as a hang.
CHILD_LIMIT_S = 60.0

_CHILD = """
import json, sys
sys.path.insert(0, {here!r})
import faultlib as fl
import numpy as np
import wiperrs
from wiperrs import *
lip, law = Lip.paper_chain(), Stribeck.reference()
r308 = np.linspace(0.1, 0.75, 308)


def sweep_error(df):
    # A sweep reports a refused design in its row: an InputError for the classification.
    if df["error"].isna().any():
        return df
    raise wiperrs.InputError(df["error"][0])


for name, call, names in {cases!r}:
    print(json.dumps({{"name": name, "started": True}}), flush=True)
    outcome = fl.classify(lambda: eval(call), names=names)
    print(json.dumps({{"name": name, "cls": outcome.cls, "detail": outcome.detail}}),
          flush=True)
"""

CASES = [
    ("simulate(t_end=1e6)", "simulate(np.full(308, 0.05), r308, 1.0, 1e6, lip=lip, "
     "friction=law, dt=1e-4, sample_rate=2000.0)", ("t_end", "output")),
    ("simulate(dt=1e-12)", "simulate(np.full(308, 0.05), r308, 1.0, 1.0, lip=lip, "
     "friction=law, dt=1e-12, sample_rate=1000.0, record=[0])", ("t_end", "dt")),
    ("simulate(dopri5, every node, 3e5 s)", "simulate(np.full(308, 0.05), r308, 1.0, 3e5, "
     "lip=lip, friction=law, dt=5e-4, sample_rate=2000.0, method='dopri5')",
     ("t_end", "output")),
    ("Blade(n_nodes=10**12)", "Blade.reference().with_(n_nodes=10**12, precurvature=0.0)",
     ("n_nodes",)),
    ("solve_contact(n_nodes=10**6)", "solve_contact(Blade.reference().with_(n_nodes=10**6, "
     "precurvature=0.0), Screen.arc(0.5), 15.0)", ("blade", "n_nodes")),
    ("solve_contact_many(n_threads=10000)", "solve_contact_many(Blade.reference(), "
     "[Screen.arc(0.5)] * 2, 15.0, n_threads=10000)", ("n_threads",)),
    ("analysis.spectrum(n_fft=10**11)", "analysis.spectrum(np.ones(64), sample_rate=1.0, "
     "n_fft=10**11)", ("n_fft",)),
    ("Lip.mode_frequencies(10**12)", "lip.mode_frequencies(10**12, 1e-3)", ("n_nodes",)),
    ("sweep(t_end=1e6)", "sweep_error(wiperrs.sweep(Design.paper_chain(), grid={'t_end': "
     "[1e6]}, progress=False))", ("t_end",)),
]


def _run(cases: list[tuple[str, str, tuple[str, ...]]]) -> list[tuple[str, fl.Outcome]]:
    """Run the cases in one child; a case that kills it is a crash (a timeout a hang) and
    the cases after it run in a fresh child."""
    out: list[tuple[str, fl.Outcome]] = []
    while cases:
        code = _CHILD.format(here=str(HERE), cases=cases)
        try:
            proc = subprocess.run([sys.executable, "-c", code], capture_output=True,
                                  text=True, timeout=CHILD_LIMIT_S, check=False)
            lines, status, err = proc.stdout.splitlines(), proc.returncode, proc.stderr
        except subprocess.TimeoutExpired as exc:
            text = exc.stdout.decode() if isinstance(exc.stdout, bytes) else exc.stdout or ""
            lines, status, err = text.splitlines(), None, ""
        done = [json.loads(line) for line in lines if line.startswith("{")]
        finished = [d for d in done if "cls" in d]
        out += [(d["name"], fl.Outcome(d["cls"], d["detail"])) for d in finished]
        cases = cases[len(finished):]
        if cases and status == 0:
            raise AssertionError(f"the child stopped early: {err}")
        if cases:  # the first unfinished case killed or hung the child
            bad = fl.Outcome("hang", f"over {CHILD_LIMIT_S} s") if status is None else \
                fl.Outcome("crash", f"status {status}: {err.strip()[-300:]}")
            out.append((cases[0][0], bad))
            cases = cases[1:]
    return out


def test_hostile_sizes_in_a_child_process() -> None:
    bad = []
    for name, outcome in _run(list(CASES)):
        fl.record("crash test", name, "subprocess", outcome)
        if outcome.cls in fl.BAD:
            bad.append(f"{name}: {outcome}")
    assert bad == [], "\n".join(bad)


def test_the_cli_refuses_a_run_too_large_in_one_line(tmp_path: Path) -> None:
    code = textwrap.dedent("""
        import sys, wiperrs.cli
        sys.exit(wiperrs.cli.main(['simulate', '--set', 'run.t_end=1e6']))
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=CHILD_LIMIT_S, cwd=tmp_path, check=False)
    ok = (proc.returncode == 2 and proc.stdout == "" and proc.stderr.count("\n") == 1
          and "Traceback" not in proc.stderr)
    fl.record("crash test", "wiperrs simulate --set run.t_end=1e6", "subprocess",
              fl.Outcome("clean error" if ok else "crash", proc.stderr[-300:]))
    assert ok, (proc.returncode, proc.stderr)
    assert proc.stderr.startswith("wiperrs: error: ") and "record fewer nodes" in proc.stderr


def test_the_harness_sees_a_crash_and_carries_on() -> None:
    # A case that aborts the child is a crash; the case after it still runs.
    got = _run([("abort", "__import__('os').abort()", ("x",)), ("one", "1.0", ("x",))])
    assert [(n, o.cls) for n, o in got] == [("abort", "crash"), ("one", "valid result")]
