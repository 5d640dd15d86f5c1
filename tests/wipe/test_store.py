"""Streamed runs: the store, lazy reads, interrupts, checkpoint/resume bit for bit."""

from __future__ import annotations

import math
import os
import signal
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wiperrs import Surface, WipePattern, WipeProgress, WipeRun, simulate_wipe
from wiperrs.errors import InputError, StoreError
from wiperrs.wipe.store import StoredArray

# The paper's chain through the reversals leaves the linear lip (its heel travels 1.25 mm,
# past the 1 mm flip travel, and the slip runs against the conveyor for ~2 % of the time as
# the lip flips): simulate_wipe rightly warns of it. Here only that run-level warning is
# expected; tests/wipe/test_validity.py checks it, and any other warning still fails.
pytestmark = pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")

PATTERN = WipePattern(math.radians(90.0), 60.0)
SURFACE = Surface.reference()
DURATION = 1.8
OPTS: dict[str, Any] = {"progress": False, "spectrum": 256}


def _arrays(run: WipeRun) -> dict[str, np.ndarray]:
    out = {name: np.asarray(getattr(run, name)) for name in ("t", "theta", "omega", "x")}
    assert run.strokes is not None and run.spectrum is not None
    for name in ("index", "t_start", "mean", "rms", "p2p", "samples"):
        out[f"strokes.{name}"] = np.asarray(getattr(run.strokes, name))
    out["psd"] = run.spectrum.psd
    out["segments"] = np.array(run.spectrum.segments)
    return out


def _assert_identical(a: WipeRun, b: WipeRun) -> None:
    aa, bb = _arrays(a), _arrays(b)
    for name in aa:
        assert aa[name].shape == bb[name].shape, name
        assert np.array_equal(aa[name], bb[name]), name


@pytest.fixture(scope="module")
def whole(tmp_path_factory: pytest.TempPathFactory) -> WipeRun:
    path = tmp_path_factory.mktemp("whole") / "run.wipe"
    return simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.2, **OPTS)


class _StopAfter:
    def __init__(self, chunks: int) -> None:
        self.chunks = chunks
        self.seen: list[WipeProgress] = []

    def __call__(self, p: WipeProgress) -> None:
        self.seen.append(p)
        if len(self.seen) == self.chunks:
            raise KeyboardInterrupt


def test_store_reads_lazily_and_matches_memory(whole: WipeRun) -> None:
    assert whole.complete and whole.store is not None and whole.store.is_file()
    assert isinstance(whole.x, StoredArray) and whole.x.shape == (1801, 308)
    mem = simulate_wipe(None, SURFACE, PATTERN, DURATION, chunk=0.35, **OPTS)
    _assert_identical(whole, mem)
    x = np.asarray(mem.x)
    np.testing.assert_array_equal(whole.x[100:200, 7], x[100:200, 7])
    np.testing.assert_array_equal(whole.x[-1], x[-1])
    np.testing.assert_array_equal(whole.x[::50], x[::50])
    np.testing.assert_array_equal(WipeRun.open(whole.store).t[:], mem.t)
    np.testing.assert_array_equal(whole.x[5:1700:7, 2:9:3], x[5:1700:7, 2:9:3])
    np.testing.assert_array_equal(whole.x[:, [0, 2]], x[:, [0, 2]])
    np.testing.assert_array_equal(whole.x[::-300], x[::-300])
    assert whole.x[10:5].shape == (0, 308)
    with pytest.raises(IndexError):
        whole.x[1801]
    assert whole.strokes is not None and isinstance(whole.strokes.rms, StoredArray)
    np.testing.assert_array_equal(whole.strokes.rms[:, 3], np.asarray(mem.strokes.rms)[:, 3])


def test_interrupted_run_leaves_a_readable_store_and_resumes_bit_for_bit(
    tmp_path: Path, whole: WipeRun
) -> None:
    path = tmp_path / "cut.wipe"
    stop = _StopAfter(3)
    with pytest.raises(KeyboardInterrupt):
        simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.2,
                      **{**OPTS, "progress": stop})
    assert [p.chunk for p in stop.seen] == [1, 2, 3] and stop.seen[-1].chunks == 9
    part = WipeRun.open(path)
    assert not part.complete and part.samples == 601 and part.t_done == pytest.approx(0.6)
    np.testing.assert_array_equal(np.asarray(part.x), np.asarray(whole.x[:601]))
    assert part.strokes is not None and len(part.strokes) == 1  # the stroke ending at 0.5 s
    # Resuming needs resume=True; then it finishes what the uninterrupted run did.
    with pytest.raises(InputError, match="already exists"):
        simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.2, **OPTS)
    done = simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.2,
                         resume=True, **OPTS)
    assert done.complete
    _assert_identical(done, whole)


def test_extending_a_finished_run_equals_the_longer_run(tmp_path: Path,
                                                        whole: WipeRun) -> None:
    path = tmp_path / "grow.wipe"
    simulate_wipe(None, SURFACE, PATTERN, 0.9, store=path, chunk=0.2, **OPTS)
    grown = simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.2,
                          resume=True, **OPTS)
    _assert_identical(grown, whole)
    with pytest.raises(InputError, match="already holds"):
        simulate_wipe(None, SURFACE, PATTERN, 1.0, store=path, chunk=0.2, resume=True, **OPTS)
    after = WipeRun.open(path)  # the refused call changed nothing
    assert after.complete and after.duration == DURATION and after.samples == 1801


def test_ctrl_c_stops_at_the_chunk_boundary(tmp_path: Path, whole: WipeRun) -> None:
    path = tmp_path / "sigint.wipe"

    def press(p: WipeProgress) -> None:
        if p.chunk == 2:
            os.kill(os.getpid(), signal.SIGINT)

    # A process started in the background inherits SIGINT ignored (the test then failed
    # there): install Python's own handler for the test, as an interactive session has it.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.2,
                          **{**OPTS, "progress": press})
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)
    part = WipeRun.open(path)
    assert part.samples == 401 and not part.complete
    np.testing.assert_array_equal(np.asarray(part.x), np.asarray(whole.x[:401]))


def test_only_reductions_are_kept_when_asked(tmp_path: Path) -> None:
    path = tmp_path / "lean.wipe"
    r = simulate_wipe(None, SURFACE, PATTERN, 1.2, store=path, keep_samples=False,
                      record=[0, 307], **OPTS)
    assert r.x is None and r.strokes is not None and r.strokes.mean.shape == (2, 2)
    assert len(r.t) == 1201
    with pytest.raises(InputError, match="kept no samples"):
        r.spectrogram()


def test_progress_bar_runs_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    import io
    import sys

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    # A bar is drawn on a terminal only (tests/packaging/test_progress.py: none in a log).
    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    simulate_wipe(None, SURFACE, PATTERN, 0.4, chunk=0.1, progress=True, spectrum=False)
    assert "wipe" in terminal.getvalue()


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"load": 12.0}, "load differ"),
        ({"record": [0, 1]}, "record differ"),
        ({"pattern": WipePattern(math.radians(80.0), 60.0)}, "pattern differ"),
    ],
)
def test_resume_refuses_a_different_run(tmp_path: Path, change: dict[str, Any],
                                        words: str) -> None:
    path = tmp_path / "a.wipe"
    simulate_wipe(None, SURFACE, PATTERN, 0.3, store=path, **OPTS)
    args: dict[str, Any] = {"pattern": PATTERN, **change}
    pattern = args.pop("pattern")
    with pytest.raises(InputError, match=words):
        simulate_wipe(None, SURFACE, pattern, 0.6, store=path, resume=True, **OPTS, **args)


def test_bad_stores_are_named(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="does not exist: nothing to resume"):
        simulate_wipe(None, SURFACE, PATTERN, 0.3, store=tmp_path / "none.wipe", resume=True,
                      **OPTS)
    with pytest.raises(InputError, match="is a directory"):
        simulate_wipe(None, SURFACE, PATTERN, 0.3, store=tmp_path, **OPTS)
    with pytest.raises(InputError, match="does not exist"):
        simulate_wipe(None, SURFACE, PATTERN, 0.3, store=tmp_path / "no" / "run.wipe", **OPTS)
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    # Was InputError "cannot be opened as an HDF5 file": every bad store is now a StoreError
    # (the store is no longer HDF5, see wiperrs.wipe.journal).
    with pytest.raises(StoreError, match="is not a wiperrs wipe store"):
        WipeRun.open(junk)
    with pytest.raises(InputError, match="store must be a file path"):
        simulate_wipe(None, SURFACE, PATTERN, 0.3, store=3, **OPTS)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="resume=True needs a store"):
        simulate_wipe(None, SURFACE, PATTERN, 0.3, resume=True, **OPTS)
    # overwrite replaces.
    path = tmp_path / "b.wipe"
    simulate_wipe(None, SURFACE, PATTERN, 0.3, store=path, **OPTS)
    r = simulate_wipe(None, SURFACE, PATTERN, 0.2, store=path, overwrite=True, **OPTS)
    assert r.samples == 201
