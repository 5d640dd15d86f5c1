"""The chunk pipeline of a wipe run: the calling thread integrates chunk ``j + 1`` in the core
(GIL released) while one writer thread feeds chunk ``j`` to the reductions (Rust, GIL
released) and the sink (the store, or arrays in memory). At most one chunk waits between
them, so memory stays flat whatever the duration, and chunks are reduced and saved strictly
in order, so the results never depend on the timing.
"""

from __future__ import annotations

import queue
import threading
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from .._common.memory import memory_available
from ..errors import InputError
from .store import COLUMN_BLOCK, State, StoreWriter, sample_names

if TYPE_CHECKING:
    from .._core import FinishedStrokes, WipeChunk, WipeReducer


class Sink(Protocol):
    """Where the chunks go."""

    def append(self, chunk: WipeChunk, strokes: FinishedStrokes, state: State,
               chunks_left: int) -> None:
        """Keep one chunk, the strokes it finished and the reducer state after it."""


class StoreSink:
    """Chunks into a store: samples in column blocks (in the storage dtype), the finished
    strokes, and the checkpoint (exact state and reducer state)."""

    def __init__(self, writer: StoreWriter, *, keep_samples: bool, velocity: bool,
                 store_dtype: str, body: bool = False) -> None:
        self.writer = writer
        self.keep_samples = keep_samples
        self.velocity = velocity
        self.dtype = np.dtype(store_dtype)
        self.names = sample_names(keep_samples, velocity, body)

    def append(self, chunk: WipeChunk, strokes: FinishedStrokes, state: State,
               chunks_left: int) -> None:
        """Append the chunk to the store and commit its checkpoint."""
        arrays: dict[str, NDArray[Any]] = {"t": chunk.t, "theta": chunk.theta,
                                           "omega": chunk.omega}
        for name in self.names:
            data = getattr(chunk, name).astype(self.dtype, copy=False)
            for b0 in range(0, data.shape[1], COLUMN_BLOCK):
                arrays[f"{name}.{b0}"] = data[:, b0:b0 + COLUMN_BLOCK]
        if len(strokes):
            arrays["strokes.samples"] = strokes.samples
            arrays["strokes.mean"] = strokes.mean
            arrays["strokes.rms"] = strokes.rms
            arrays["strokes.p2p"] = strokes.p2p
        full = {"x_end": chunk.x_end, "v_end": chunk.v_end, **state}
        if chunk.q_end is not None and chunk.p_end is not None:
            full["q_end"], full["p_end"] = chunk.q_end, chunk.p_end
        self.writer.append(arrays, chunk.rows, len(strokes), chunk.step, full, chunks_left)


class MemorySink:
    """Chunks into arrays allocated once for the whole run (no copy at the end)."""

    def __init__(self, rows: int, cols: int, *, keep_samples: bool, velocity: bool,
                 store_dtype: str, body: bool = False) -> None:
        self.rows = 0
        self.t = np.empty(rows)
        self.theta = np.empty(rows)
        self.omega = np.empty(rows)
        dtype = np.dtype(store_dtype)
        self.x = np.empty((rows, cols), dtype=dtype) if keep_samples else None
        self.v = np.empty((rows, cols), dtype=dtype) if keep_samples and velocity else None
        body_kept = keep_samples and body
        self.body_x = np.empty((rows, cols), dtype=dtype) if body_kept else None
        self.body_v = np.empty((rows, cols), dtype=dtype) if body_kept and velocity else None
        self.strokes: list[FinishedStrokes] = []

    def append(self, chunk: WipeChunk, strokes: FinishedStrokes, state: State,
               chunks_left: int) -> None:
        """Copy the chunk into the run's arrays."""
        a, b = self.rows, self.rows + chunk.rows
        self.t[a:b] = chunk.t
        self.theta[a:b] = chunk.theta
        self.omega[a:b] = chunk.omega
        if self.x is not None:
            self.x[a:b] = chunk.x
        if self.v is not None:
            self.v[a:b] = chunk.v
        if self.body_x is not None:
            self.body_x[a:b] = chunk.body_x
        if self.body_v is not None:
            self.body_v[a:b] = chunk.body_v
        if len(strokes):
            self.strokes.append(strokes)
        self.rows = b

    def table(self, name: str, cols: int) -> NDArray[Any]:
        """One stroke table over the whole run."""
        parts = [getattr(s, name) for s in self.strokes]
        if parts:
            return np.concatenate(parts)
        return np.zeros((0, cols)) if name in ("mean", "rms", "p2p") else np.zeros(0, np.int64)


def check_memory(rows: int, cols: int, *, keep_samples: bool, velocity: bool,
                 itemsize: int, body: bool = False) -> None:
    """Refuse, before running, a run without a store whose samples cannot fit in memory
    (80 % of what :func:`wiperrs._common.memory.memory_available` finds: MemAvailable, the
    cgroup's free memory, what ``ulimit -v`` leaves)."""
    arrays = len(sample_names(keep_samples, velocity, body))
    per_row = 3 * 8 + cols * itemsize * arrays
    need = rows * per_row
    free = memory_available()
    if free is not None and need > 0.8 * free:
        raise InputError(
            f"this run keeps {rows} samples x {cols} nodes in memory, {need / 1e9:.3g} GB, "
            f"more than the {0.8 * free / 1e9:.3g} GB available to this process (80 % of "
            "the least of MemAvailable, its cgroup's free memory and what ulimit -v leaves): "
            "stream it to a store (store='run.wipe'), or record fewer nodes, keep no samples "
            "(keep_samples=False), use a lower sample_rate or a shorter duration"
        )


class Pipeline:
    """The writer thread: reductions and sink, chunk after chunk, in order. Each chunk comes
    with the state of the lip's validity envelope after it (kept in its checkpoint)."""

    def __init__(self, reducer: WipeReducer, sink: Sink) -> None:
        self.reducer = reducer
        self.sink = sink
        self.pending = 0
        self._in: queue.Queue[tuple[WipeChunk, int, State] | None] = queue.Queue(maxsize=1)
        self._out: queue.Queue[BaseException | None] = queue.Queue()
        self._failed = False
        self._thread = threading.Thread(target=self._work, name="wiperrs-wipe-writer",
                                        daemon=True)
        self._thread.start()

    def _work(self) -> None:
        while (item := self._in.get()) is not None:
            if self._failed:  # nothing after a failed chunk is saved
                self._out.put(None)
                continue
            chunk, left, envelope = item
            try:
                strokes = self.reducer.update(chunk)
                state = {**self.reducer.state(), **envelope}
                self.sink.append(chunk, strokes, state, left)
            except BaseException as exc:  # handed to the caller's thread
                self._failed = True
                self._out.put(exc)
            else:
                self._out.put(None)

    def submit(self, chunk: WipeChunk, chunks_left: int, envelope: State) -> None:
        """Hand a chunk to the writer (blocks while the one before it still waits)."""
        self._in.put((chunk, chunks_left, envelope))
        self.pending += 1

    def wait(self) -> None:
        """Wait until the oldest submitted chunk is saved; raise what saving it raised."""
        exc = self._out.get()
        self.pending -= 1
        if exc is not None:
            raise exc

    def close(self) -> None:
        """Let every submitted chunk be saved (their errors are dropped: the caller is
        already unwinding from one) and stop the thread."""
        self._in.put(None)
        self._thread.join()
        while self.pending:
            self.pending -= 1
            self._out.get()
