"""The on-disk store of a wipe run: one file (see :mod:`wiperrs.wipe.journal` for the format
and why it is not HDF5), appended chunk by chunk with a checkpoint after each.

What it holds::

    meta        config (JSON: everything that defines the run), record, s, the contact table
                over the arc and its validity warnings, steps per sample, storage settings
    chunks      per chunk: t, theta, omega (rows,) float64; x [, v] (rows, recorded) in
                column blocks of 32 (float64 or float32, compressed), and with a body
                body_x [, body_v] likewise; the strokes it finished (samples, mean, rms, p2p)
    checkpoint  samples, strokes, step, complete, duration, the exact state x, v (with a
                body also its modal q, p), the reductions' accumulators and the lip's
                validity envelope (``validity.*``) at the last chunk boundary

A chain run's store is as it was before bodies (no body key in its config, no q, p): stores
written before stay readable and resumable. A body run's config holds the body and its
support, so resuming it as a chain run (or the other way round) is refused as a different
run.

The checkpoint's ``samples`` and ``strokes`` are the truth: a reader shows no more, and a
resume cuts anything written after them (a chunk a kill cut short) before going on.
"""

from __future__ import annotations

import json
import os
import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, StoreError
from . import journal as jr
from .lock import check_still_ours, identity, lock_existing, lock_new

FORMAT = "wiperrs.wipe"
VERSION = 2
#: Columns per blob of x and v (a single node's history then reads 1/32 of the samples).
COLUMN_BLOCK = 32
#: Bytes of spare room in a checkpoint slot beyond the largest state.
_SLOT_SPARE = 1 << 16

State = dict[str, NDArray[Any]]
#: The integrator's exact state in a checkpoint (the rest is the reductions'): the lip's node
#: values and, with a body, its modal coordinates (absent from a chain run's store).
_EXACT_STATE = ("x_end", "v_end", "q_end", "p_end")


def store_path(store: str | os.PathLike[str]) -> Path:
    """The store's path, checked: a file path (not a folder) whose folder exists."""
    if not isinstance(store, (str, os.PathLike)):
        raise InputError(f"store must be a file path, got {type(store).__name__}")
    p = Path(store)
    if p.exists() and p.is_dir():
        raise InputError(f"store = {str(p)!r} is a directory: give a file path (e.g. run.wipe)")
    if not p.parent.exists():
        raise InputError(f"store = {str(p)!r}: the folder {str(p.parent)!r} does not exist")
    return p


def config_differences(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """The keys whose values differ between two run configurations."""
    keys = sorted(set(a) | set(b))
    return [k for k in keys if a.get(k) != b.get(k)]


# ------------------------------------------------------------------------------ reading


@dataclass(frozen=True)
class ChunkIndex:
    """Where each committed chunk record is and which sample and stroke rows it holds."""

    headers: tuple[jr.Header, ...]
    row0: NDArray[np.int64]
    rows: NDArray[np.int64]
    stroke0: NDArray[np.int64]
    strokes: NDArray[np.int64]


@dataclass(frozen=True)
class StoreInfo:
    """A store's meta, checkpoint and chunk index (everything but the samples)."""

    path: Path
    meta: dict[str, Any]
    arrays: dict[str, NDArray[Any]]
    checkpoint: dict[str, Any]
    state: State
    index: ChunkIndex

    @property
    def config(self) -> dict[str, Any]:
        """Everything that defines the run."""
        return dict(self.meta["config"])


def _open_fd(path: Path, flags: int) -> int:
    try:
        return os.open(path, flags)
    except FileNotFoundError:
        raise InputError(f"store = {str(path)!r} does not exist") from None
    except OSError as exc:
        raise StoreError(f"store = {str(path)!r} cannot be opened: {exc}") from None


def _pick_slot(path: Path, fd: int, head: jr.Head) -> tuple[dict[str, Any], State]:
    slots = [jr.read_slot(path, fd, head, k) for k in (0, 1)]
    good = [s for s in slots if s is not None]
    if not good:
        raise jr.damaged(path, "neither checkpoint slot is valid")
    meta, directory, raw = max(good, key=lambda s: int(s[0]["seq"]))
    if len(good) == 1 and _closed_cleanly(path, fd, meta):
        # A clean close writes both slots: one of them bad is damage, not a kill.
        bad = "A" if slots[0] is None else "B"
        raise jr.damaged(path, f"checkpoint slot {bad} of a cleanly closed store fails its "
                               "CRC32 check")
    return meta, directory.read_all(fd, raw)


def _closed_cleanly(path: Path, fd: int, survivor: dict[str, Any]) -> bool:
    """Whether the store was closed cleanly, told from its one valid slot: the close record
    (written after both slots) names the last checkpoint, the survivor's ("both") or the
    one after it ("first"). Without the record the bad slot is a kill's: during the close,
    or during the first checkpoint after a resume (which cut the record away)."""
    last = {"both": 0, "first": 1}.get(str(survivor.get("closed")))
    if last is None:
        return False
    return jr.read_close(path, fd, int(survivor["data_end"])) == int(survivor["seq"]) + last


def _scan(path: Path, fd: int, start: int, end: int) -> ChunkIndex:
    headers: list[jr.Header] = []
    off = start
    while off < end:
        h = jr.parse_header(os.pread(fd, jr.HEADER_SIZE, off), off)
        if h is None or h.kind != jr.CHUNK or h.end > end:
            raise jr.damaged(path, f"no valid chunk record at byte {off} (the checkpoint "
                                   f"covers bytes up to {end})")
        headers.append(h)
        off = h.end
    cols = [np.array([getattr(h, n) for h in headers], dtype=np.int64)
            for n in ("row0", "rows", "stroke0", "strokes")]
    return ChunkIndex(tuple(headers), *cols)


def _check_index(path: Path, index: ChunkIndex, samples: int, strokes: int) -> None:
    rows_end = np.cumsum(index.rows)
    strokes_end = np.cumsum(index.strokes)
    ok_rows = np.array_equal(index.row0, rows_end - index.rows) and (
        int(rows_end[-1]) if rows_end.size else 0) == samples
    ok_strokes = np.array_equal(index.stroke0, strokes_end - index.strokes) and (
        int(strokes_end[-1]) if strokes_end.size else 0) == strokes
    if not (ok_rows and ok_strokes):
        raise jr.damaged(path, f"its chunks do not add up to the checkpoint's {samples} "
                               f"samples and {strokes} strokes")


def verify_chunks(path: Path, fd: int, index: ChunkIndex) -> None:
    """Check the CRC32 of every committed chunk's directory and blobs (samples and strokes):
    a resume extends them into one run, so it refuses a store with a damaged one (reading
    the whole file once) instead of leaving it to fail when read."""
    for header in index.headers:
        jr.read_directory(path, fd, header).verify(fd)


def read_info(path: Path, fd: int | None = None) -> StoreInfo:
    """Open and check a store: head, checkpoint slots, meta record, chunk headers."""
    if not path.is_file():
        raise InputError(f"store = {str(path)!r} does not exist")
    own = fd is None
    fd = _open_fd(path, os.O_RDONLY) if fd is None else fd
    try:
        head = jr.read_head(path, fd)
        ck, state = _pick_slot(path, fd, head)
        mdir, mraw = jr.read_record(path, fd, head.meta_offset, head.data_start)
        if mdir.header.kind != jr.META or mdir.meta.get("format") != FORMAT:
            raise StoreError(f"store = {str(path)!r} is not a wiperrs wipe store")
        if int(mdir.meta.get("version", -1)) != VERSION:
            raise StoreError(f"store = {str(path)!r} has store version "
                             f"{mdir.meta.get('version')}, this wiperrs reads {VERSION}")
        arrays = mdir.read_all(fd, mraw)
        data_end = int(ck["data_end"])
        if data_end < head.data_start or os.fstat(fd).st_size < data_end:
            raise jr.damaged(path, f"the checkpoint covers bytes up to {data_end}, the file "
                                   f"holds {os.fstat(fd).st_size}")
        index = _scan(path, fd, head.data_start, data_end)
        _check_index(path, index, int(ck["samples"]), int(ck["strokes"]))
        return StoreInfo(path, mdir.meta, arrays, ck, state, index)
    finally:
        if own:
            os.close(fd)


class _Directories:
    """A small per-path cache of parsed chunk directories (lazy reads reopen the file)."""

    def __init__(self, size: int = 64) -> None:
        self.size = size
        self.items: OrderedDict[tuple[str, int], jr.Directory] = OrderedDict()
        self.lock = threading.Lock()  # Dask reads chunks from several threads

    def get(self, path: Path, fd: int, header: jr.Header) -> jr.Directory:
        """The parsed, checked directory of the record with ``header``."""
        key = (str(path), header.offset)
        with self.lock:
            d = self.items.get(key)
        if d is None or d.header != header:
            d = jr.read_directory(path, fd, header)
            with self.lock:
                self.items[key] = d
                while len(self.items) > self.size:
                    self.items.popitem(last=False)
        return d


_DIRS = _Directories()


class StoredArray:
    """An array in a store, read on indexing (``a[i:j]``, ``a[:, k]``) or by ``np.asarray``;
    each read opens the file, reads only the chunks (and column blocks) it needs, checks
    their CRC32s and closes it."""

    def __init__(self, info: StoreInfo, name: str) -> None:
        self.path = info.path
        self.name = name
        self.index = info.index
        by_stroke = name.startswith("strokes.")
        self._starts = self.index.stroke0 if by_stroke else self.index.row0
        self._counts = self.index.strokes if by_stroke else self.index.rows
        length = int(self._counts.sum())
        layout = info.meta["layout"][name]
        self.dtype = np.dtype(layout["dtype"])
        self._blocks: list[tuple[str, int, int]] = [tuple(b) for b in layout["blocks"]]
        width = self._blocks[-1][2] if self._blocks else 0
        self.shape: tuple[int, ...] = (length,) if layout["ndim"] == 1 else (length, width)

    @property
    def ndim(self) -> int:
        """Number of dimensions."""
        return len(self.shape)

    @property
    def chunks(self) -> tuple[tuple[int, ...], ...]:
        """Rows per stored chunk (and the columns), as Dask's ``chunks`` takes them."""
        rows = tuple(int(c) for c in self._counts if c > 0)
        return (rows,) if self.ndim == 1 else (rows, (self.shape[1],))

    def __len__(self) -> int:
        return self.shape[0]

    def __repr__(self) -> str:
        return f"StoredArray({str(self.path)!r}, {self.name!r}, shape={self.shape})"

    def __dask_tokenize__(self) -> tuple[Any, ...]:
        return ("wiperrs.StoredArray", str(self.path), self.name, self.shape,
                tuple(h.offset for h in self.index.headers[-1:]))

    def _rows(self, start: int, stop: int, cols: slice) -> NDArray[Any]:
        """Rows ``start:stop`` (0 <= start <= stop <= len), columns ``cols`` (a unit slice)."""
        c0, c1, _ = cols.indices(self.shape[1]) if self.ndim == 2 else (0, 0, 1)
        width = max(c1 - c0, 0)
        out = np.empty((stop - start, width) if self.ndim == 2 else (stop - start,),
                       dtype=self.dtype)
        if stop <= start:
            return out
        ends = self._starts + self._counts
        first = int(np.searchsorted(ends, start, side="right"))
        fd = _open_fd(self.path, os.O_RDONLY)
        try:
            k = first
            while k < len(self._starts) and self._starts[k] < stop:
                if self._counts[k] == 0:
                    k += 1
                    continue
                d = _DIRS.get(self.path, fd, self.index.headers[k])
                a, b = max(start, int(self._starts[k])), min(stop, int(ends[k]))
                lo, hi = a - int(self._starts[k]), b - int(self._starts[k])
                dst = slice(a - start, b - start)
                if self.ndim == 1:
                    out[dst] = d.read(fd, self._blocks[0][0])[lo:hi]
                for name, b0, b1 in self._blocks if self.ndim == 2 else ():
                    if b1 <= c0 or b0 >= c1:
                        continue
                    part = d.read(fd, name)[lo:hi]
                    s0, s1 = max(b0, c0), min(b1, c1)
                    out[dst, s0 - c0:s1 - c0] = part[:, s0 - b0:s1 - b0]
                k += 1
        finally:
            os.close(fd)
        return out

    def __getitem__(self, key: Any) -> Any:
        first, rest = (key[0], key[1:]) if isinstance(key, tuple) else (key, ())
        if len(rest) > self.ndim - 1:
            raise IndexError(f"too many indices for a {self.ndim}-D stored array")
        cols = slice(None)
        tail: tuple[Any, ...] = rest
        if rest and isinstance(rest[0], slice) and rest[0].step in (None, 1):
            cols, tail = rest[0], (slice(None), *rest[1:])
        elif rest and isinstance(rest[0], (int, np.integer)):
            j = int(rest[0]) + (self.shape[1] if int(rest[0]) < 0 else 0)
            if not 0 <= j < self.shape[1]:
                raise IndexError(f"index {rest[0]} is out of range for {self.shape[1]} columns")
            cols, tail = slice(j, j + 1), (0, *rest[1:])
        if isinstance(first, (int, np.integer)):
            i = int(first) + (self.shape[0] if int(first) < 0 else 0)
            if not 0 <= i < self.shape[0]:
                raise IndexError(f"index {first} is out of range for {self.shape[0]} rows")
            row = self._rows(i, i + 1, cols)[0]
            return row[tail] if tail else row
        if isinstance(first, slice):
            start, stop, stride = first.indices(self.shape[0])
            if stride > 0:
                block = self._rows(start, max(stop, start), cols)[::stride]
            else:
                lo = stop + 1 if stop >= -1 else 0
                block = self._rows(max(lo, 0), start + 1, cols)[::-1][::-stride]
        else:
            block = self._rows(0, self.shape[0], cols)[first]
        return block[(slice(None), *tail)] if tail else block

    def __array__(self, dtype: Any = None, copy: Any = None) -> NDArray[Any]:
        data = self[:]
        return np.asarray(data, dtype=dtype) if dtype is not None else np.asarray(data)


# ------------------------------------------------------------------------------ writing


@dataclass(frozen=True)
class Resumed:
    """What a resume goes on from."""

    samples: int
    strokes: int
    step: int
    x: NDArray[np.float64] | None
    v: NDArray[np.float64] | None
    reduce: State
    contact_theta: NDArray[np.float64]
    contact_force: NDArray[np.float64]
    q: NDArray[np.float64] | None = None  # the body's exact modal state (None: no body)
    p: NDArray[np.float64] | None = None


def sample_names(keep_samples: bool, velocity: bool, body: bool) -> tuple[str, ...]:
    """The kept sample arrays: ``x`` (``v`` with the velocity), and with a body ``body_x``
    (``body_v``)."""
    if not keep_samples:
        return ()
    lip = ("x", "v") if velocity else ("x",)
    return lip + tuple(f"body_{n}" for n in lip) if body else lip


def _layout(cols: int, dtype: str, keep_samples: bool, velocity: bool,
            strokes: bool, body: bool) -> dict[str, Any]:
    """Which blobs hold each array (name, first column, end column)."""
    one = {n: {"ndim": 1, "dtype": "<f8", "blocks": [[n, 0, 1]]} for n in ("t", "theta", "omega")}
    blocks = [[b0, min(b0 + COLUMN_BLOCK, cols)] for b0 in range(0, cols, COLUMN_BLOCK)]
    for n in sample_names(keep_samples, velocity, body):
        one[n] = {"ndim": 2, "dtype": np.dtype(dtype).str,
                  "blocks": [[f"{n}.{b0}", b0, b1] for b0, b1 in blocks]}
    if strokes:
        one["strokes.samples"] = {"ndim": 1, "dtype": "<i8", "blocks": [["strokes.samples", 0, 1]]}
        for n in ("mean", "rms", "p2p"):
            one[f"strokes.{n}"] = {"ndim": 2, "dtype": "<f8",
                                   "blocks": [[f"strokes.{n}", 0, cols]]}
    return one


class StoreWriter:
    """Appends chunks to a store and keeps its checkpoint (one writer at a time: it holds
    an exclusive lock on the file, which the OS drops if the process dies; see
    :mod:`wiperrs.wipe.lock`)."""

    def __init__(self, path: Path, fd: int, head: jr.Head, meta: dict[str, Any],
                 checkpoint: dict[str, Any], codec: str) -> None:
        self.path = path
        self.fd = fd
        self.head = head
        self.meta = meta
        self.ck = dict(checkpoint)
        self.codec = codec
        self.state: State = {}
        self._chunk_bytes: list[int] = []
        self._slot_used: dict[int, int] = {}  # bytes of each slot a record may occupy
        self.ident = identity(fd)  # the file this writer holds (its path must keep naming it)

    # ------------------------------------------------------------ creation and reopening

    @classmethod
    def create(cls, path: Path, *, config: dict[str, Any], duration: float,
               arrays: Mapping[str, NDArray[Any]], largest_state: State, columns: int,
               steps_per_sample: int, store_dtype: str, codec: str, keep_samples: bool,
               velocity: bool, strokes: bool, body: bool = False,
               notes: Mapping[str, Any] | None = None, replace: bool = True) -> StoreWriter:
        """A new store at ``path``: written to a temporary file in the same folder and put in
        place (:func:`_install`: over the old file with ``replace``, holding that file's
        lock, so a store another writer holds is refused; else only where there is none),
        so a kill leaves the old file or the new one. ``notes`` go into the meta beside the
        config (not compared on resume: the contact table's validity warnings)."""
        meta = {"format": FORMAT, "version": VERSION, "config": config, "columns": columns,
                "steps_per_sample": steps_per_sample, "store_dtype": store_dtype,
                "layout": _layout(columns, store_dtype, keep_samples, velocity, strokes, body),
                **(notes or {})}
        mrec = jr.encode_record(jr.META, meta, arrays)
        probe = jr.encode_record(jr.CHECKPOINT, _ck_meta(0, 0, 0, 0, 1e300, 1 << 62, 1 << 40),
                                 largest_state)
        slot = len(probe) + _SLOT_SPARE
        head = jr.Head(slot, jr.HEAD_SIZE + 2 * slot, len(mrec))
        ck = _ck_meta(0, 0, 0, 0, duration, head.data_start, 0)
        _remove_stale_temporaries(path)
        # One temporary per thread: two threads creating one store must not share it.
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
        fd = os.open(tmp, os.O_RDWR | os.O_CREAT | os.O_TRUNC, 0o644)
        try:
            lock_new(fd, path)
            state: State = {}  # nothing to restore before the first chunk
            blob = jr.encode_slot(head, {**ck, "seq": 0, "closed": False}, state)
            blob1 = jr.encode_slot(head, {**ck, "seq": 1, "closed": False}, state)
            data = jr.encode_head(head) + blob + blob1 + mrec
            _write_all(fd, data, 0, path, "creating the store")
            _install(tmp, path, replace)
        except BaseException:
            os.close(fd)
            tmp.unlink(missing_ok=True)
            raise
        w = cls(path, fd, head, meta, {**ck, "seq": 1}, codec)
        w.state = state
        w._slot_used = {0: len(blob.rstrip(b"\0")), 1: len(blob1.rstrip(b"\0"))}
        return w

    @classmethod
    def reopen(cls, path: Path, *, config: dict[str, Any], duration: float, total: int,
               codec: str) -> tuple[StoreWriter, Resumed]:
        """Open an existing store to go on; checks, before changing anything, every checksum
        in it (head, checkpoint, meta, and each chunk's directory and blobs:
        :func:`verify_chunks`), that it describes the same run and that it holds no more
        than ``total`` samples after ``t = 0``."""
        missing = InputError(f"store = {str(path)!r} does not exist: nothing to resume "
                             "(pass resume=False to start it)")
        if not path.is_file():
            raise missing
        fd = lock_existing(path, os.O_RDWR)
        if fd is None:
            raise missing
        try:
            info = read_info(path, fd)
            verify_chunks(path, fd, info.index)
            diff = config_differences(info.meta["config"], config)
            if diff:
                raise InputError(
                    f"store = {str(path)!r} holds a different run: {', '.join(diff)} "
                    "differ; resume needs the same inputs (only duration may change)"
                )
            ck = info.checkpoint
            samples = int(ck["samples"])
            if samples - 1 > total:
                fs = float(config["sample_rate"])
                raise InputError(
                    f"duration = {duration} is invalid: the store already holds "
                    f"{(samples - 1) / fs} s; allowed >= that when resuming"
                )
            # Cut whatever a chunk cut short left past the checkpoint.
            os.ftruncate(fd, int(ck["data_end"]))
        except BaseException:
            os.close(fd)
            raise
        head = jr.read_head(path, fd)
        w = cls(path, fd, head, info.meta, {**ck, "duration": float(duration),
                                            "complete": False, "closed": False}, codec)
        state = dict(info.state)
        w.state = state
        reduce = {k: v for k, v in state.items() if k not in _EXACT_STATE}
        at = {k: state.get(k) if samples else None for k in _EXACT_STATE}
        return w, Resumed(samples, int(ck["strokes"]), int(ck["step"]), at["x_end"],
                          at["v_end"], reduce, np.asarray(info.arrays["contact_theta"]),
                          np.asarray(info.arrays["contact_force"]), at["q_end"], at["p_end"])

    # ------------------------------------------------------------ appending

    def append(self, arrays: Mapping[str, NDArray[Any]], rows: int, strokes: int,
               step: int, state: State, chunks_left: int = 1) -> None:
        """One chunk: its record appended after the last, then the checkpoint naming it
        (``chunks_left``, this one included, sizes the space a full disk reports needed)."""
        check_still_ours(self.path, self.ident)
        ck = self.ck
        n0, k0 = int(ck["samples"]), int(ck["strokes"])
        rec = jr.encode_record(jr.CHUNK, {}, arrays, self.codec, rows=(n0, rows),
                               strokes=(k0, strokes))
        end = int(ck["data_end"])
        try:
            _write_all(self.fd, rec, end, self.path, "appending a chunk",
                       needed=len(rec) * max(chunks_left, 1))
        except StoreError:
            os.ftruncate(self.fd, end)  # the committed store stays as it was
            raise
        self._chunk_bytes.append(len(rec))
        self._commit(dict(state), samples=n0 + rows, strokes=k0 + strokes, step=step,
                     data_end=end + len(rec), chunks=int(ck["chunks"]) + 1)

    def bytes_per_chunk(self) -> float:
        """Mean size of the chunks this writer appended (bytes)."""
        return float(np.mean(self._chunk_bytes)) if self._chunk_bytes else 0.0

    def _commit(self, state: State | None = None, **changes: Any) -> None:
        seq = int(self.ck["seq"]) + 1
        ck = {**self.ck, **changes, "seq": seq}
        state = self.state if state is None else state
        rec = jr.encode_slot(self.head, ck, state, pad=False)
        at = self.head.slot_offset(seq)
        # The slot must read as the record then zeros: clear only what the last record
        # written there left beyond this one.
        stale = self._slot_used.get(seq % 2, self.head.slot_size) - len(rec)
        _write_all(self.fd, rec + bytes(max(stale, 0)), at, self.path, "a checkpoint")
        self._slot_used[seq % 2] = len(rec)
        self.ck, self.state = ck, state

    def finish(self, complete: bool) -> None:
        """Mark the run complete (or not) and close cleanly: both slots get the final
        checkpoint, then the close record (which makes a bad slot read as damage, not as a
        kill during the close) ends the file."""
        self._commit(complete=bool(complete), closed="first")
        self._commit(closed="both")
        end = int(self.ck["data_end"])
        marker = jr.encode_close(int(self.ck["seq"]))
        try:
            _write_all(self.fd, marker, end, self.path, "closing")
        except StoreError:
            marker = b""  # a full disk: the store is whole, only unmarked (read as before)
        os.ftruncate(self.fd, end + len(marker))

    def close(self) -> None:
        """Release the file (``finish`` first for a clean close)."""
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1


def _install(tmp: Path, path: Path, replace: bool) -> None:
    """Put the new store (written at ``tmp``, locked) at ``path``. ``replace``: rename it over
    the file there while holding that file's write lock (StoreError naming the writer that
    holds it); else only where there is no file (a hard link, which fails if one is there:
    two runs starting one store at once cannot both get it)."""
    if not replace:
        try:
            os.link(tmp, path)
        except FileExistsError:
            raise InputError(f"store = {str(path)!r} already exists: pass resume=True to go on "
                             "with it or overwrite=True to replace it") from None
        except OSError:  # a filesystem without hard links
            if path.exists():
                raise InputError(f"store = {str(path)!r} already exists: pass resume=True to "
                                 "go on with it or overwrite=True to replace it") from None
            os.replace(tmp, path)
            return
        tmp.unlink()
        return
    old = lock_existing(path, os.O_RDONLY)
    try:
        os.replace(tmp, path)
    finally:
        if old is not None:
            os.close(old)


def _remove_stale_temporaries(path: Path) -> None:
    """Remove the temporary files of creations a kill interrupted (their process is gone)."""
    for tmp in path.parent.glob(f".{path.name}.*.tmp"):
        try:
            pid = int(tmp.name[len(path.name) + 2:-4].split(".")[0])
            os.kill(pid, 0)
        except ProcessLookupError:
            tmp.unlink(missing_ok=True)
        except (ValueError, PermissionError, OSError):
            continue


def _ck_meta(samples: int, strokes: int, step: int, chunks: int, duration: float,
             data_end: int, seq: int) -> dict[str, Any]:
    return {"samples": samples, "strokes": strokes, "step": step, "chunks": chunks,
            "duration": duration, "data_end": data_end, "complete": False, "closed": False,
            "seq": seq}


def _write_all(fd: int, data: bytes, offset: int, path: Path, what: str,
               needed: int | None = None) -> None:
    view = memoryview(data)
    done = 0
    try:
        while done < len(view):
            done += os.pwrite(fd, view[done:], offset + done)
    except OSError as exc:
        raise jr.check_space(path, exc, len(data) if needed is None else needed,
                             what) from None


def read_store(path: Path) -> StoreInfo:
    """Open and check a store (everything but the samples, which are read lazily)."""
    info = read_info(path)
    try:
        json.dumps(info.meta["config"])
    except (TypeError, ValueError, KeyError) as exc:
        raise jr.damaged(path, f"its config is unreadable: {exc}") from None
    return info
