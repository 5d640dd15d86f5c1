"""A store under faults: SIGKILL at random moments, random corruption, a full disk, Ctrl-C
mid-chunk, and runs too large for memory. After each, the store opens (or names what is
wrong with a StoreError) and a resume is bit-identical to an uninterrupted run."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import random
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wiperrs import Surface, WipePattern, WipeRun, simulate_wipe
from wiperrs.errors import InputError, StoreError

# The paper's chain through the reversals leaves the linear lip (its heel travels 1.25 mm,
# past the 1 mm flip travel, and the slip runs against the conveyor for ~2 % of the time as
# the lip flips): simulate_wipe rightly warns of it. Here only that run-level warning is
# expected; tests/wipe/test_validity.py checks it, and any other warning still fails.
pytestmark = pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")

PATTERN = WipePattern(math.radians(90.0), 60.0)
SURFACE = Surface.reference()
DURATION = 1.6
OPTS: dict[str, Any] = {"progress": False, "spectrum": 128, "chunk": 0.05, "velocity": True}


def _arrays(run: WipeRun) -> dict[str, np.ndarray]:
    out = {name: np.asarray(getattr(run, name)) for name in ("t", "theta", "omega", "x")}
    assert run.strokes is not None and run.spectrum is not None
    for name in ("index", "t_start", "t_end", "mean", "rms", "p2p", "samples"):
        out[f"strokes.{name}"] = np.asarray(getattr(run.strokes, name))
    out["psd"] = run.spectrum.psd
    out["segments"] = np.array(run.spectrum.segments)
    return out


def _assert_identical(a: WipeRun, b: WipeRun) -> None:
    aa, bb = _arrays(a), _arrays(b)
    for name in aa:
        assert aa[name].shape == bb[name].shape, name
        assert np.array_equal(aa[name], bb[name], equal_nan=True), name


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> WipeRun:
    path = tmp_path_factory.mktemp("ref") / "ref.wipe"
    return simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, **OPTS)


# ------------------------------------------------------------------------------ SIGKILL


def test_sigkill_at_random_moments_never_loses_the_store(tmp_path: Path,
                                                         reference: WipeRun) -> None:
    # A fork server that imported wiperrs (and started no thread pool) starts each child in
    # milliseconds; the child is SIGKILLed at a random moment of its run.
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(["wiperrs"])
    rng = random.Random(20240611)
    run_wall = 0.0
    for k in range(2):  # the first also starts the fork server: time the second
        probe = ctx.Process(target=simulate_wipe, args=(None, SURFACE, PATTERN, DURATION),
                            kwargs={**OPTS, "store": tmp_path / f"probe{k}.wipe"})
        t0 = time.perf_counter()
        probe.start()
        probe.join()
        run_wall = time.perf_counter() - t0
        assert probe.exitcode == 0
    ref = _arrays(reference)
    outcomes = {"before the store existed": 0, "mid-run": 0, "after it finished": 0}
    kills = 24
    for trial in range(kills):
        path = tmp_path / f"k{trial}.wipe"
        p = ctx.Process(target=simulate_wipe, args=(None, SURFACE, PATTERN, DURATION),
                        kwargs={**OPTS, "store": path})
        p.start()
        time.sleep(rng.uniform(0.0, 1.1 * run_wall))
        p.kill()
        p.join()
        if not path.exists():
            outcomes["before the store existed"] += 1
            again = simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, **OPTS)
        else:
            part = WipeRun.open(path)  # opens after every kill
            n = part.samples
            outcomes["after it finished" if part.complete else "mid-run"] += 1
            np.testing.assert_array_equal(np.asarray(part.x), ref["x"][:n])
            np.testing.assert_array_equal(np.asarray(part.v), np.asarray(reference.v)[:n])
            again = simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, resume=True,
                                  **OPTS)
        _assert_identical(again, reference)
        assert not list(tmp_path.glob(f".{path.name}.*.tmp")) or not path.exists()
    assert sum(outcomes.values()) == kills
    assert outcomes["mid-run"] >= kills // 2, outcomes


# ------------------------------------------------------------------------------ corruption


def _read_everything(path: Path) -> dict[str, np.ndarray]:
    run = WipeRun.open(path)
    return {**_arrays(run), "v": np.asarray(run.v)}


def test_random_corruption_is_always_detected_never_garbage(tmp_path: Path,
                                                            reference: WipeRun) -> None:
    assert reference.store is not None

    clean = reference.store.read_bytes()
    ref = _read_everything(reference.store)
    from wiperrs.wipe.store import read_info

    close_record = int(read_info(reference.store).checkpoint["data_end"])
    rng = np.random.default_rng(7)
    bad = tmp_path / "bad.wipe"
    detected = harmless = 0
    trials = 150
    for trial in range(trials):
        data = bytearray(clean)
        if trial % 3 == 0:  # 4 KB of random bytes somewhere (the case)
            at = int(rng.integers(0, len(data) - 4096))
            data[at:at + 4096] = rng.integers(0, 256, 4096, dtype=np.uint8).tobytes()
            changed = [at, at + 4095]
        else:  # a few random bytes at random offsets
            changed = [int(a) for a in rng.integers(0, len(data), int(rng.integers(1, 9)))]
            for at in changed:
                data[at] ^= int(rng.integers(1, 256))
        bad.write_bytes(bytes(data))
        try:
            got = _read_everything(bad)
        except StoreError as exc:
            assert str(bad) in str(exc)
            detected += 1
            continue
        # Not detected: then nothing read differs, and every changed byte lies in the close
        # record after the last chunk (damaged, it reads as a kill during the close, and
        # both slots hold the same checkpoint). A bad slot of a closed store is reported.
        for name in ref:
            assert np.array_equal(got[name], ref[name], equal_nan=True), (trial, name)
        assert all(at >= close_record for at in changed), (trial, changed)
        harmless += 1
    assert detected + harmless == trials
    print(f"corruption: {detected} of {trials} detected, {harmless} harmless (close record)")


@pytest.mark.parametrize("cut", [0.999, 0.7, 0.3, 0.01])
def test_a_truncated_store_is_a_store_error(tmp_path: Path, reference: WipeRun,
                                            cut: float) -> None:
    assert reference.store is not None
    data = reference.store.read_bytes()
    bad = tmp_path / "short.wipe"
    bad.write_bytes(data[:int(cut * len(data))])
    with pytest.raises(StoreError, match=r"short\.wipe"):
        _read_everything(bad)
    with pytest.raises(StoreError):
        simulate_wipe(None, SURFACE, PATTERN, DURATION, store=bad, resume=True, **OPTS)


def test_missing_checkpoints_and_a_bad_meta_are_store_errors(tmp_path: Path,
                                                             reference: WipeRun) -> None:
    from wiperrs.wipe import journal as jr

    assert reference.store is not None
    data = bytearray(reference.store.read_bytes())
    head = jr.read_head(reference.store, os.open(reference.store, os.O_RDONLY))
    no_ck = bytearray(data)
    no_ck[jr.HEAD_SIZE:head.meta_offset] = bytes(head.meta_offset - jr.HEAD_SIZE)
    meta = bytearray(data)
    meta[head.meta_offset + jr.HEADER_SIZE + 10] ^= 0x55  # inside the config JSON
    for name, blob, words in (("nock", no_ck, "neither checkpoint slot"),
                              ("meta", meta, "directory CRC32")):
        p = tmp_path / f"{name}.wipe"
        p.write_bytes(bytes(blob))
        with pytest.raises(StoreError, match=words):
            WipeRun.open(p)
        with pytest.raises(StoreError, match=words):
            simulate_wipe(None, SURFACE, PATTERN, DURATION, store=p, resume=True, **OPTS)


# ------------------------------------------------------------------------------ full disk


@pytest.fixture
def small_disk(tmp_path: Path) -> Any:
    mnt = tmp_path / "small"
    mnt.mkdir()
    if shutil.which("mount") is None:
        pytest.skip("no mount command: cannot make a small filesystem")
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"mounting a 2 MB tmpfs is not allowed here: {r.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def test_a_full_disk_names_the_path_and_the_space_and_keeps_every_chunk(
        small_disk: Path) -> None:
    opts = {**OPTS, "spectrum": False}
    whole = simulate_wipe(None, SURFACE, PATTERN, DURATION, **opts)
    path = small_disk / "full.wipe"
    with pytest.raises(StoreError, match=r"disk is full .*needs about [0-9.]+ MB more") as e:
        simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, compression=False, **opts)
    assert str(path) in str(e.value)
    part = WipeRun.open(path)
    assert 1 < part.samples < whole.samples and not part.complete
    np.testing.assert_array_equal(np.asarray(part.x), np.asarray(whole.x)[:part.samples])
    r = subprocess.run(["mount", "-o", "remount,size=64m", str(small_disk)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    done = simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, resume=True,
                         compression=False, **opts)
    assert done.complete
    np.testing.assert_array_equal(np.asarray(done.x), np.asarray(whole.x))
    assert done.strokes is not None and whole.strokes is not None
    np.testing.assert_array_equal(np.asarray(done.strokes.rms), np.asarray(whole.strokes.rms))


def test_a_disk_too_small_for_the_store_leaves_nothing_behind(small_disk: Path) -> None:
    path = small_disk / "tiny.wipe"
    # The default spectrum's checkpoint slots alone exceed 2 MB.
    with pytest.raises(StoreError, match="disk is full"):
        simulate_wipe(None, SURFACE, PATTERN, 0.2, store=path, progress=False)
    assert list(small_disk.iterdir()) == []


# ------------------------------------------------------------------------------ Ctrl-C

#: The chunk (s of wiping) of the Ctrl-C run: long enough in wall time (about 0.5 s here, a
#: 5 s chunk took 80 ms) that the signal lands inside one, however fast the machine.
CTRL_C_CHUNK = 30.0

_CHILD = textwrap.dedent(f"""
    import math, signal, sys, time
    import wiperrs
    # A process started in the background inherits SIGINT ignored: install Python's own.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    pattern = wiperrs.WipePattern(math.radians(90.0), 60.0)
    def progress(p):
        print("saved", p.samples, flush=True)
    try:
        wiperrs.simulate_wipe(None, wiperrs.Surface.reference(), pattern, 3600.0,
                              store=sys.argv[1], chunk={CTRL_C_CHUNK}, progress=progress,
                              spectrum=128)
    except KeyboardInterrupt:
        print("stopped", flush=True)
""")


def test_ctrl_c_stops_mid_chunk_within_half_a_second(tmp_path: Path) -> None:
    path = tmp_path / "ctrlc.wipe"
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, str(path)], stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout is not None
    told = [proc.stdout.readline()]  # the first chunk is saved
    assert told[0].startswith("saved"), told
    time.sleep(0.1)  # inside a later chunk's integration
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    # A chunk may still be told between the signal and the stop (on a machine where a chunk
    # is shorter than the sleep): read up to "stopped".
    while not told[-1].startswith("stopped") and told[-1]:
        told.append(proc.stdout.readline())
    latency = time.perf_counter() - sent
    proc.wait(timeout=30)
    proc.stdout.close()
    assert told[-1].strip() == "stopped", told
    assert latency <= 0.5, f"Ctrl-C took {latency:.3f} s"
    print(f"Ctrl-C latency {latency * 1e3:.0f} ms")
    part = WipeRun.open(path)
    # A chunk's progress is told once the next one is integrated (the writer saves chunk j
    # while chunk j + 1 integrates): the store holds one chunk more than was last told.
    per_chunk = int(told[0].split()[1]) - 1  # the first chunk's samples, less the initial one
    last_told = int(told[-2].split()[1])
    assert last_told == (len(told) - 1) * per_chunk + 1, told
    assert part.samples == last_told + per_chunk and not part.complete
    duration = part.samples / per_chunk * CTRL_C_CHUNK + CTRL_C_CHUNK / 2  # a part chunk more
    opts = {"chunk": CTRL_C_CHUNK, "spectrum": 128, "progress": False}
    done = simulate_wipe(None, SURFACE, PATTERN, duration, store=path, resume=True, **opts)
    whole = simulate_wipe(None, SURFACE, PATTERN, duration, **opts)
    _assert_identical(done, whole)


# ------------------------------------------------------------------------------ memory


def test_a_run_too_large_for_memory_is_refused_before_it_starts(tmp_path: Path) -> None:
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="stream it to a store"):
        simulate_wipe(None, SURFACE, PATTERN, 1e5, progress=False)
    with pytest.raises(InputError, match=r"would need .* bytes.*smaller chunk"):
        simulate_wipe(None, SURFACE, PATTERN, 1e5, chunk=1e5, progress=False)
    with pytest.raises(InputError, match=r"would need .* bytes.*smaller chunk"):
        simulate_wipe(None, SURFACE, PATTERN, 1e5, chunk=1e5, progress=False,
                      store=tmp_path / "big.wipe")
    assert not (tmp_path / "big.wipe").exists()
    assert time.perf_counter() - t0 < 60  # refused, not attempted
