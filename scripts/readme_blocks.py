"""Run every ```python and ```bash block of README.md (and of the docs pages) as written.

Usage: ``python scripts/readme_blocks.py [FILE.md ...] [--list]`` (default: README.md). The
blocks of each file run in order, each in a fresh process, in one temporary folder per file
(so a block may read what an earlier one wrote), with the ``python`` and ``wiperrs`` of the
current environment and matplotlib's non-interactive backend. A block fails the run if it
exits non-zero.

The files stay what a user types. The few places of the README that cannot run here as
written are changed by the table :data:`SUBSTITUTIONS` below, each entry naming why; every
entry's text must occur exactly once in the README's blocks, so a README edit that drops or
duplicates it fails the run instead of silently running something else. ``--list`` prints
the table. In the docs pages a block right after the line ``<!-- blocks: skip (why) -->``
is not run (installation commands, pending modules).

Shown outputs are checked, not only run. A ```text block right after the line
``<!-- output -->`` is the output of the block before it: that block's stdout must match it
(the rule of :func:`shown_output.mismatch`: ``...`` for any text, numbers to the digits
shown); the block before must be run as written (neither skipped nor substituted). A
```python block of ``>>>`` examples runs as a doctest under the same rule. A comment that
states a value after an expression statement (``x.sum()  # 10.0``) fails the run: nothing
would check it, so it belongs in an output block.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from shown_output import mismatch, run_doctest, unchecked_comments

ROOT = Path(__file__).resolve().parent.parent

#: Python that writes a stand-in for a user's accelerometer record: the simulated lip
#: acceleration at the heel of the run that ``wiperrs simulate ... --out run.npz`` wrote, with
#: a little noise (a real record comes from the test rig).
_MEASURED = (
    "python - <<'EOF'\n"
    "import numpy as np, wiperrs\n"
    "run = np.load('run.npz')\n"
    "t, x = run['t'], run['x'][:, 0]\n"
    "a = wiperrs.analysis.acceleration(x, sample_rate=1 / (t[1] - t[0]))\n"
    "a = a + 0.01 * np.abs(a).max() * np.random.default_rng(1).standard_normal(a.size)\n"
    "np.savetxt('accelerometer.csv', np.column_stack([t, a]), delimiter=',',\n"
    "           header='time_s,acceleration_m_s2', comments='')\n"
    "EOF\n"
)


@dataclass(frozen=True)
class Substitution:
    """Replace ``old`` by ``new`` in the one block holding ``old``; ``new=None`` skips it."""

    old: str
    new: str | None
    why: str


SUBSTITUTIONS = (
    Substitution(
        'python3 -m venv .venv && .venv/bin/pip install -e ".[test]" && .venv/bin/wiperrs demo;',
        None,
        "the from-a-clone install: .ci/run installs the wheel it built instead (one Rust "
        "build), and the demo runs below; checked by hand in a fresh clone",
    ),
    Substitution(
        "bash scripts/test.sh", None,
        "the test suite: .ci/run runs it as its own step",
    ),
    Substitution(
        "python3 -m venv .venv && .venv/bin/pip install wiperrs-*.whl && "
        ".venv/bin/wiperrs demo --quick", None,
        "the from-a-wheel install: .ci/run's wheel step runs exactly this in dist/",
    ),
    Substitution(
        'client = Client("tcp://scheduler.example:8786")',
        "from dask.distributed import LocalCluster\n"
        "client = Client(LocalCluster(n_workers=2, threads_per_worker=1,\n"
        "                             dashboard_address=None))",
        "no remote scheduler here: a local cluster of two worker processes stands in",
    ),
    Substitution(
        "wiperrs spectrum run.npz --measured accelerometer.csv",
        _MEASURED + "wiperrs spectrum run.npz --measured accelerometer.csv",
        "the user's measured record: a noisy simulated one stands in for it",
    ),
    Substitution(
        "surface, pattern, 600.0, store", "surface, pattern, 3.0, store",
        "a 10-minute wipe run takes about two minutes: 3 s of wiping here",
    ),
    Substitution(
        "surface, pattern, 1200.0, store", "surface, pattern, 6.0, store",
        "the resumed run extends the 3 s run to 6 s",
    ),
    Substitution(
        "wiperrs demo --out wiperrs-demo", "wiperrs demo --help > /dev/null",
        "the full study takes minutes on two cores; .ci/run runs it in quick mode in its "
        "install step (the same parts and checks) and the test suite once more, so here the "
        "command is only parsed; the full mode is run by hand before a release",
    ),
    Substitution(
        "run.plot_spectrogram(t_start=10, t_end=14)", "run.plot_spectrogram(t_start=1, t_end=5)",
        "a window inside the shortened run",
    ),
)

_FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```\s*$", re.MULTILINE | re.DOTALL)
_SKIP = re.compile(r"<!--\s*blocks:\s*skip\b[^>]*-->\s*$")
_OUTPUT = re.compile(r"<!--\s*output\s*-->\s*$")
_LANGUAGES = ("python", "bash")


@dataclass
class Block:
    """One fenced block: its language, first line number in the file, its code, and the
    output shown right after it (``None``: none shown)."""

    language: str
    line: int
    code: str
    marked_skip: bool = False
    shown: str | None = None
    shown_span: tuple[int, int] = (0, 0)  # where the shown output lies in the file's text

    @property
    def doctest(self) -> bool:
        """Whether the block is ``>>>`` examples (run as a doctest)."""
        return self.language == "python" and self.code.lstrip().startswith(">>>")


def blocks(text: str) -> list[Block]:
    """The ```python and ```bash blocks of ``text``, in order, with their shown outputs."""
    found: list[Block] = []
    previous = None  # the fenced block before this one, if it was a runnable one
    for m in _FENCE.finditer(text):
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        line = text.count("\n", 0, m.start()) + 1
        if _OUTPUT.search(before):
            if m.group(1) != "text" or previous is None or previous.shown is not None:
                raise SystemExit(f"readme_blocks: the output block at line {line} must be a "
                                 "```text block right after a python or bash block")
            previous.shown, previous.shown_span = m.group(2), m.span(2)
            previous = None
            continue
        previous = None
        if m.group(1) not in _LANGUAGES:
            continue
        previous = Block(m.group(1), line, m.group(2), bool(_SKIP.search(before)))
        found.append(previous)
    return found


def substitute(found: list[Block], table: tuple[Substitution, ...]
               ) -> list[tuple[Block, str | None]]:
    """Each block with its code to run (``None``: skipped), after the substitutions."""
    code: list[str | None] = [None if b.marked_skip else b.code for b in found]
    for sub in table:
        hits = [i for i, b in enumerate(found) if sub.old in b.code]
        count = sum(b.code.count(sub.old) for b in found)
        if count != 1:
            raise SystemExit(f"readme_blocks: {sub.old!r} occurs {count} times in the README's "
                             "blocks, expected once: update SUBSTITUTIONS with the README")
        i = hits[0]
        current = code[i]
        code[i] = None if sub.new is None or current is None else current.replace(sub.old,
                                                                                  sub.new)
    return list(zip(found, code, strict=True))


def check_comments(source: str, block: Block) -> None:
    """Exit if a python block states a value in a comment that nothing checks."""
    if block.language != "python" or block.doctest:
        return
    for line, comment in unchecked_comments(block.code):
        raise SystemExit(f"readme_blocks: {source} line {block.line + line}: the comment "
                         f"{comment!r} states a value nothing checks: print it and show it "
                         "in an output block (<!-- output --> then ```text), or drop it")


def _command(block: Block, code: str) -> tuple[list[str], str | None]:
    """The command running ``code`` and its stdin."""
    if block.doctest:
        return [sys.executable, str(Path(__file__).resolve()), "--doctest"], code
    if block.language == "python":
        return [sys.executable, "-c", code], None
    return ["bash", "-euo", "pipefail", "-c", code], None


def run_block(source: str, block: Block, code: str, where: Path,
              update: dict[tuple[int, int], str] | None = None) -> float:
    """Run one block in ``where`` and check its shown output; returns its seconds; exits
    on failure. With ``update``, a shown output that differs is collected there (its span in
    the file: the printed text) instead."""
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1"}
    command, stdin = _command(block, code)
    start = time.perf_counter()
    proc = subprocess.run(command, cwd=where, env=env, input=stdin,
                          stdin=None if stdin is not None else subprocess.DEVNULL,
                          capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        sys.stdout.write(proc.stdout)
        sys.stderr.write(proc.stderr)
        raise SystemExit(f"readme_blocks: the {block.language} block at {source} line "
                         f"{block.line} failed (exit {proc.returncode})")
    if block.shown is not None and (why := mismatch(block.shown, proc.stdout)) is not None:
        if update is not None:
            update[block.shown_span] = keep_ellipses(block.shown, proc.stdout)
            return seconds
        raise SystemExit(f"readme_blocks: the output shown after the block at {source} line "
                         f"{block.line} is not what it prints: {why}")
    return seconds


def keep_ellipses(shown: str, printed: str) -> str:
    """The printed text, but where a shown line with ``...`` still matches its printed line
    (a machine's ISA, a timing) the shown line stays, so ``--update`` keeps it general."""
    old, new = shown.rstrip("\n").splitlines(), printed.rstrip().splitlines()
    if len(old) == len(new):
        new = [o if "..." in o and mismatch(o, n) is None else n
               for o, n in zip(old, new, strict=True)]
    return "\n".join(new) + "\n"


def rewrite(path: Path, text: str, update: dict[tuple[int, int], str]) -> None:
    """Put the printed outputs in place of the shown ones that differ in ``text``, the file
    as its blocks were read (refused if it changed since: the spans would be wrong)."""
    if path.read_text(encoding="utf-8") != text:
        raise SystemExit(f"readme_blocks: {path} changed during the run: not updated")
    for (start, end), printed in sorted(update.items(), reverse=True):
        text = text[:start] + printed + text[end:]
    path.write_text(text, encoding="utf-8")


def run_file(path: Path, update: bool = False) -> tuple[int, int, list[str]]:
    """Run one file's blocks; returns (ran, skipped, report lines). ``update``: rewrite the
    shown outputs that differ from the printed ones (``--update``), instead of failing."""
    table = SUBSTITUTIONS if path.resolve() == (ROOT / "README.md").resolve() else ()
    text = path.read_text(encoding="utf-8")
    plan = substitute(blocks(text), table)
    name = str(path.resolve().relative_to(ROOT)) if path.resolve().is_relative_to(ROOT) \
        else str(path)
    ran = skipped = 0
    lines = []
    changes: dict[tuple[int, int], str] = {}
    with tempfile.TemporaryDirectory(prefix="wiperrs-blocks-") as tmp:
        where = Path(tmp)
        (where / "examples").symlink_to(ROOT / "examples")
        for block, code in plan:
            check_comments(name, block)
            if block.shown is not None and code != block.code:
                raise SystemExit(f"readme_blocks: the block at {name} line {block.line} shows "
                                 "its output but is skipped or substituted: run it as written")
            if code is None:
                lines.append(f"skip  {block.language:6} {name}:{block.line}")
                skipped += 1
                continue
            seconds = run_block(name, block, code, where, changes if update else None)
            lines.append(f"ok    {block.language:6} {name}:{block.line} ({seconds:.1f} s)")
            ran += 1
    if changes:
        rewrite(path, text, changes)
        lines.append(f"updated {len(changes)} shown output(s) of {name}")
    return ran, skipped, lines


def main() -> int:
    """Run the blocks of the files named (the README by default); 0 when all ran."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", default=[str(ROOT / "README.md")])
    parser.add_argument("--list", action="store_true", help="print the substitutions")
    parser.add_argument("--jobs", type=int, default=1,
                        help="files run at once (their blocks stay in order)")
    parser.add_argument("--update", action="store_true",
                        help="rewrite shown outputs that differ with the printed ones "
                             "(then review the diff)")
    parser.add_argument("--doctest", action="store_true",
                        help="run the >>> examples read from stdin (used by the blocks run)")
    args = parser.parse_args()
    if args.doctest:
        failures, report = run_doctest(sys.stdin.read(), "block")
        sys.stdout.write(report)
        return 1 if failures else 0
    if args.list:
        for sub in SUBSTITUTIONS:
            print(f"- {sub.old!r} -> {'(skipped)' if sub.new is None else repr(sub.new)}\n"
                  f"  why: {sub.why}")
        return 0
    ran = skipped = 0
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for r, s, lines in pool.map(lambda f: run_file(Path(f), args.update), args.files):
            print("\n".join(lines), flush=True)
            ran, skipped = ran + r, skipped + s
    print(f"blocks: {ran} passed, 0 failed, {skipped} skipped")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
