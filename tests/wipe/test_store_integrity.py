"""A store's integrity beyond kills (issue 21, items 5 to 7): one writer per store, overwrite
included; a resume checks every checksum of what it extends; a bad checkpoint slot of a
cleanly closed store is damage, whichever slot."""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wiperrs import Surface, WipePattern, WipeProgress, WipeRun, simulate_wipe
from wiperrs.errors import StoreError
from wiperrs.wipe import journal as jr

# The paper's chain through a reversal warns that it leaves the linear lip (see
# tests/wipe/test_validity.py); only that run-level warning is expected here.
pytestmark = pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")

SURFACE = Surface.reference()
PATTERN = WipePattern(math.radians(90.0), 60.0)
OPTS: dict[str, Any] = {"progress": False, "spectrum": 64, "chunk": 0.05, "record": [0, 5]}


def _run(duration: float, path: Path | None, **kw: Any) -> Any:
    return simulate_wipe(None, SURFACE, PATTERN, duration, store=path, **{**OPTS, **kw})


# ------------------------------------------------------------------ 5. one writer per store


def test_overwrite_is_refused_while_another_writer_holds_the_store(tmp_path: Path) -> None:
    path = tmp_path / "one.wipe"
    alone = _run(0.3, None)
    refused: list[str] = []

    def meddle(p: WipeProgress) -> None:
        if p.chunk == 1:  # a second writer (here another thread's call) replaces it
            with pytest.raises(StoreError) as info:
                _run(0.1, path, overwrite=True, load=20.0)
            refused.append(str(info.value))

    first = _run(0.3, path, progress=meddle)
    assert refused and "is being written by another writer in this process" in refused[0]
    assert str(path) in refused[0] and f"pid {os.getpid()}" in refused[0]
    # The first writer finished its own run, untouched.
    assert first.complete
    np.testing.assert_array_equal(np.asarray(first.x), np.asarray(alone.x))
    assert not list(tmp_path.glob(".one.wipe.*.tmp"))


def test_overwrite_and_resume_name_a_writer_in_another_process(tmp_path: Path) -> None:
    import subprocess
    import sys

    path = tmp_path / "held.wipe"
    _run(0.1, path)
    # Another process holds the writer's lock (as a run writing there does).
    holder = subprocess.Popen(
        [sys.executable, "-c", "import fcntl, os, sys, time; fd = os.open(sys.argv[1], os.O_RDWR); "
         "fcntl.flock(fd, fcntl.LOCK_EX); print('held', flush=True); time.sleep(30)",
         str(path)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        for kw in ({"overwrite": True}, {"resume": True}):
            with pytest.raises(StoreError, match=f"is being written by process {holder.pid}"):
                _run(0.2, path, **kw)
    finally:
        holder.kill()
        holder.communicate()
    assert _run(0.2, path, resume=True).complete  # the lock went with its process


def test_a_writer_whose_store_is_replaced_stops_with_a_store_error(tmp_path: Path) -> None:
    path, other = tmp_path / "mine.wipe", tmp_path / "other.wipe"
    _run(0.1, other, load=20.0)

    def replace(p: WipeProgress) -> None:
        if p.chunk == 1:  # something that takes no lock (cp, an old wiperrs) replaces it
            shutil.copyfile(other, tmp_path / "copy.wipe")
            os.replace(tmp_path / "copy.wipe", path)

    with pytest.raises(StoreError, match=r"was replaced by .* while this run was writing it"):
        _run(0.3, path, progress=replace)
    assert WipeRun.open(path).config["load"] == 20.0  # the other run's, left as it was


def test_a_store_created_meanwhile_is_not_replaced_without_overwrite(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import wiperrs.wipe.run as wr
    from wiperrs.errors import InputError

    path = tmp_path / "race.wipe"
    real = wr._fresh
    raced: list[bool] = []

    def another_run_meanwhile(plan: Any) -> Any:
        start = real(plan)
        if not raced:  # after the existence check, before this run creates its store
            raced.append(True)
            _run(0.1, path, load=20.0)
        return start

    monkeypatch.setattr(wr, "_fresh", another_run_meanwhile)
    with pytest.raises(InputError, match="already exists"):
        _run(0.1, path)
    assert WipeRun.open(path).config["load"] == 20.0
    assert not list(tmp_path.glob(".race.wipe.*.tmp"))


# ------------------------------------------------------------------ 6. resume checks all


def _damage_a_sample_blob(path: Path) -> None:
    from wiperrs.wipe.store import read_info

    info = read_info(path)
    with open(path, "r+b") as fh:
        d = jr.read_directory(path, fh.fileno(), info.index.headers[1])
        entry = d.arrays["x.0"]
        at = d.blob_start + int(entry["offset"]) + int(entry["nbytes"]) // 2
        fh.seek(at)
        byte = fh.read(1)
        fh.seek(at)
        fh.write(bytes([byte[0] ^ 0x5A]))


def test_resume_refuses_a_damaged_sample_blob(tmp_path: Path) -> None:
    path = tmp_path / "r.wipe"
    _run(0.3, path)
    _damage_a_sample_blob(path)
    before = path.read_bytes()
    with pytest.raises(StoreError, match=r"r\.wipe.* is damaged: array 'x\.0' of the record at "
                                         r"byte \d+ fails its CRC32 check"):
        _run(0.6, path, resume=True)
    assert path.read_bytes() == before  # nothing changed, nothing extended


# ------------------------------------------------------------------ 7. both slots checked


def _slots(path: Path) -> tuple[int, int]:
    with open(path, "rb") as fh:
        head = jr.read_head(path, fh.fileno())
    return jr.HEAD_SIZE, jr.HEAD_SIZE + head.slot_size


@pytest.mark.parametrize("slot", ["A", "B"])
def test_a_bad_slot_of_a_closed_store_is_reported(tmp_path: Path, slot: str) -> None:
    path = tmp_path / "c.wipe"
    _run(0.1, path)
    at = _slots(path)["AB".index(slot)] + 100  # inside the slot's record
    data = bytearray(path.read_bytes())
    data[at] ^= 0x01
    bad = tmp_path / f"bad{slot}.wipe"
    bad.write_bytes(bytes(data))
    with pytest.raises(StoreError, match=f"checkpoint slot {slot} of a cleanly closed store"):
        WipeRun.open(bad)
    with pytest.raises(StoreError, match=f"checkpoint slot {slot}"):
        _run(0.2, bad, resume=True)


def test_a_kill_during_the_close_still_reads_from_the_other_slot(tmp_path: Path) -> None:
    # Killed while writing the close's second slot: that slot is bad and no close record
    # follows; the first slot holds the same checkpoint, and the store reads whole.
    path = tmp_path / "k.wipe"
    run = _run(0.1, path)
    info = WipeRun.open(path)
    from wiperrs.wipe.store import read_info

    ck = read_info(path).checkpoint
    data = bytearray(path.read_bytes())
    last = _slots(path)[int(ck["seq"]) % 2]
    data[last + 100] ^= 0x01
    cut = tmp_path / "killed.wipe"
    cut.write_bytes(bytes(data[:int(ck["data_end"])]))  # no close record
    again = WipeRun.open(cut)
    assert again.complete and again.samples == info.samples
    np.testing.assert_array_equal(np.asarray(again.x), np.asarray(run.x))
