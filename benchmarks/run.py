"""Print one table of every benchmark section: wiperrs against its peers, same machine, one run.

Each section is a module ``benchmarks/bench_<topic>.py`` exposing ``run(quick: bool) -> list[Row]``.
Usage: ``python benchmarks/run.py [--quick] [--only contact,dynamics]``. ``--quick`` (shorter
runs, fewer repeats) takes under a minute on 2 cores; the full mode about ten. Nothing here is
a test: no timing is asserted, the targets in the notes are for a reader to compare.
"""

from __future__ import annotations

import argparse
import importlib
import os
import platform
import sys
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import wiperrs  # noqa: E402
from _table import Row, render  # noqa: E402

SECTIONS = ["contact", "dynamics", "two_layer", "wipe", "sweep", "optimise"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true",
                        help="shorter runs, fewer repeats (under a minute on 2 cores)")
    parser.add_argument("--only", default="", help="comma-separated section names")
    args = parser.parse_args(argv)
    wanted = [s for s in args.only.split(",") if s] or SECTIONS
    # The runs leave the linear lip model at places (stick-slip): physics notes, not timings.
    warnings.simplefilter("ignore", wiperrs.ValidityWarning)
    start = time.perf_counter()
    rows: list[Row] = []
    walls: list[str] = []
    for name in wanted:
        t0 = time.perf_counter()
        rows.extend(_section(name, args.quick))
        walls.append(f"{name} {time.perf_counter() - t0:.1f} s")
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cpus, "
          f"python {platform.python_version()}; {'quick' if args.quick else 'full'} mode")
    print(render(rows))
    print(f"wall: {time.perf_counter() - start:.1f} s in all ({', '.join(walls)})")
    return 0


def _section(name: str, quick: bool) -> list[Row]:
    """The rows of section `name` (none if its module is missing)."""
    if not (HERE / f"bench_{name}.py").exists():
        print(f"(section {name}: not written yet)", file=sys.stderr)
        return []
    module = importlib.import_module(f"bench_{name}")
    print(f"running section {name} ...", file=sys.stderr, flush=True)
    rows: list[Row] = module.run(quick=quick)
    return rows


if __name__ == "__main__":
    raise SystemExit(main())
