"""Whole wipe cycles: the blade swept over the screen surface through reversals, for minutes to
hours, streamed to disk in bounded memory.

:func:`simulate_wipe` solves the contact on a grid of wipe angles (:func:`contact_through_arc`,
in parallel in the core), builds the core's stepper once, then advances the lip chain chunk
by chunk (GIL released, Ctrl-C stops it mid-chunk) while a writer thread feeds each finished
chunk to the streamed reductions (per-stroke statistics, a running Welch spectrum, in Rust)
and to the store (:mod:`wiperrs.wipe.pipeline`). After each chunk the store commits a
checkpoint, so a stopped or killed run resumes bit-identically (``resume=True``).

Inside the core the normal forces follow the blade: ``N_i(t) = N_i(theta(t))``, linear in
``theta`` between the grid angles; the conveyor speed ``V_i = omega(t) r_i`` reverses at
each end of the arc, and the friction direction with it.

The steps: :func:`_prepare` (check and resolve the arguments), :func:`_resume` or
:func:`_fresh`, :func:`_stepper` and :func:`_reducer` (the core objects, built once),
:func:`_create` (the store), :func:`_sink`, :func:`_run_chunks`, and the result
(:meth:`WipeRun.open` or :func:`_in_memory`).
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import _core, validity
from .._common.checks import (
    _short,
    finite,
    integer_at_least,
    node_indices,
    positive,
    sample_count,
    steps_per_sample,
)
from .._common.progress import bar as progress_bar
from .._common.types import FloatArray
from ..cases import NOMINAL_ATTACHMENT, NOMINAL_LOAD
from ..contact.blade import Blade
from ..contact.surface import Surface, _as_point, _within_reach
from ..dynamics.body import Body, support_extent
from ..dynamics.friction import Stribeck, check_law
from ..dynamics.lip import Lip
from ..errors import InputError
from ..validity import LipEnvelope
from .arc import DEFAULT_ARC_ANGLES, MAX_ARC_ANGLES, contact_through_arc
from .journal import CODECS
from .lock import check_still_ours
from .pattern import WipePattern
from .pipeline import MemorySink, Pipeline, Sink, StoreSink, check_memory
from .results import (
    StrokeStats,
    WipeProgress,
    WipeRun,
    WipeSpectrum,
    spectrum_from,
    stroke_stats_from,
)
from .store import State, StoreWriter, store_path

if TYPE_CHECKING:
    from ..design import Design

__all__ = [
    "DEFAULT_CHUNK",
    "DEFAULT_CODEC",
    "DEFAULT_SPECTRUM_NPERSEG",
    "MAX_CHUNK",
    "MAX_SPECTRUM_NPERSEG",
    "StrokeStats",
    "WipeProgress",
    "WipeRun",
    "WipeSpectrum",
    "simulate_wipe",
]

#: Simulated seconds per chunk by default: long enough that the Python work per chunk is
#: negligible, short enough that memory stays small and progress is smooth.
DEFAULT_CHUNK = 1.0
#: Most steps of one wipe run: the core counts steps exactly in a float's 53-bit mantissa
#: (9e15 steps: 29,000 years at the default 1e-4 s).
MAX_WIPE_STEPS = 2**53
#: Fewest RK4 steps in one wipe cycle: RK4 follows a sinusoid to 1e-6 with 100 steps a period.
MIN_STEPS_PER_CYCLE = 100
#: Longest chunk (simulated s): a chunk's samples are held in memory, so a longer one only
#: costs memory (and a chunk longer than the run is the whole run).
MAX_CHUNK = 1e6
#: Segment length (samples) of the running Welch spectrum by default.
DEFAULT_SPECTRUM_NPERSEG = 1024
#: Longest Welch segment (samples): 2^24, 4.7 h at 1 kHz, a resolution of 60 microhertz.
MAX_SPECTRUM_NPERSEG = 2**24
#: The store's codec with ``compression=True`` (benchmarks/bench_wipe.py measures its cost).
DEFAULT_CODEC = "blosc-lz4"
#: Defaults of the pieces a design would supply.
DEFAULT_DT = 1e-4
#: The default step with a body. The light lip tip (2.6e-3 kg/m) is stiff to step through a
#: reversal, where the wiping speed crosses zero on the friction law's steepest slope: the
#: reference Stribeck law at 15 N gives a rate ``mu' N / m`` of 5e5 1/s, an RK4 limit of
#: 5.4e-6 s (a speed step away from zero speed runs at 1e-5 s).
DEFAULT_DT_BODY = 5e-6
DEFAULT_SAMPLE_RATE = 1000.0
_STORE_DTYPES = ("float64", "float32")


# ------------------------------------------------------------------------------ inputs


@dataclass(frozen=True)
class _Inputs:
    blade: Blade
    lip: Lip
    friction: Any
    load: float
    attachment: float
    dt: float
    sample_rate: float
    body: Body | None = None

    @property
    def support(self) -> tuple[float, float] | None:
        """Where the arm holds the body (m from the heel; None without a body)."""
        return None if self.body is None else support_extent(self.blade, self.attachment)


def _resolve(design: Any, pieces: dict[str, Any]) -> _Inputs:
    """The run's pieces: a keyword wins over the design, the design over the default. The
    body comes first: the lip and dt default to the lip tip's with one, the chain's without."""
    body = pieces.get("body")
    if body is None and design is not None:
        body = getattr(design, "body", None)
    if body is not None and not isinstance(body, Body):
        raise InputError(f"body must be a wiperrs.Body or None, got {type(body).__name__}")
    defaults: dict[str, Any] = {
        "blade": Blade.reference,
        "lip": Lip.paper_chain if body is None else Lip.reference,
        "friction": Stribeck.reference,
        "load": lambda: NOMINAL_LOAD, "attachment": lambda: NOMINAL_ATTACHMENT,
        "dt": lambda: DEFAULT_DT if body is None else DEFAULT_DT_BODY,
        "sample_rate": lambda: DEFAULT_SAMPLE_RATE,
    }
    got: dict[str, Any] = {}
    for name, default in defaults.items():
        value = pieces.get(name)
        if value is None and design is not None:
            if not hasattr(design, name):
                raise InputError(
                    f"design must be a wiperrs.Design (or have .{name}), got "
                    f"{type(design).__name__}"
                )
            value = getattr(design, name)
        got[name] = default() if value is None else value
    if not isinstance(got["blade"], Blade):
        raise InputError(f"blade must be a wiperrs.Blade, got {type(got['blade']).__name__}")
    if not isinstance(got["lip"], Lip):
        raise InputError(f"lip must be a wiperrs.Lip, got {type(got['lip']).__name__}")
    check_law(got["friction"])
    inp = _Inputs(
        blade=got["blade"], lip=got["lip"], friction=got["friction"],
        load=positive("load", got["load"]), attachment=finite("attachment", got["attachment"]),
        dt=positive("dt", got["dt"]), sample_rate=positive("sample_rate", got["sample_rate"]),
        body=body,
    )
    _ = inp.support  # a body needs a connector on the blade: checked here, named
    return inp


def _config(inp: _Inputs, surface: Surface, pattern: WipePattern, *, spindle: tuple[float, float],
            offset: float, n_angles: int, record: list[int] | None, stroke_stats: bool,
            spectrum: int, keep_samples: bool, velocity: bool,
            store_dtype: str) -> dict[str, Any]:
    """Everything that defines the run's numbers (JSON-able; compared on resume)."""
    b = inp.blade
    blade = {k: v for k, v in asdict(b).items() if k != "precurvature"}
    blade["precurvature"] = np.asarray(b.precurvature_array()).tolist()
    law = inp.friction
    # Only a run with a body has the key, so a chain run's config (and store) is as before.
    with_body = {} if inp.body is None else {"body": asdict(inp.body),
                                             "support": list(inp.support or ())}
    return {
        **with_body,
        "blade": blade,
        "lip": asdict(inp.lip),
        "friction": {"kind": law._kind, "params": law._params().tolist()},
        "load": inp.load,
        "attachment": inp.attachment,
        "dt": inp.dt,
        "sample_rate": inp.sample_rate,
        "surface": surface.coefficients.tolist(),
        "pattern": pattern.describe(),
        "spindle": list(spindle),
        "offset": offset,
        "n_angles": n_angles,
        "record": record,
        "stroke_stats": stroke_stats,
        "spectrum": spectrum,
        "keep_samples": keep_samples,
        "velocity": velocity,
        "store_dtype": store_dtype,
        "format": 1,
    }



# ------------------------------------------------------------------------------ the run


def simulate_wipe(
    design: Design | None,
    surface: Surface,
    pattern: WipePattern,
    duration: float,
    *,
    store: str | os.PathLike[str] | None = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool | Callable[[WipeProgress], None] = True,
    chunk: float = DEFAULT_CHUNK,
    record: Sequence[int] | None = None,
    keep_samples: bool = True,
    velocity: bool = False,
    stroke_stats: bool = True,
    spectrum: bool | int = True,
    n_angles: int = DEFAULT_ARC_ANGLES,
    spindle: Any = (0.0, 0.0),
    offset: float = 0.0,
    blade: Blade | None = None,
    lip: Lip | None = None,
    body: Body | None = None,
    friction: Any = None,
    load: float | None = None,
    attachment: float | None = None,
    dt: float | None = None,
    sample_rate: float | None = None,
    compression: bool | str = True,
    store_dtype: str = "float64",
) -> WipeRun:
    """Simulate whole wipe cycles of the lip over ``duration`` seconds.

    Parameters
    ----------
    design
        A :class:`wiperrs.Design` (its blade, lip, body, friction, load, attachment, dt and
        sample_rate are used), or None. Any of those given as keywords here win over the
        design; missing ones default to the reference pieces (``Blade.reference()``,
        ``Lip.paper_chain()``, no body, ``Stribeck.reference()``, 15 N, 0.5, ``dt = 1e-4``
        s, 1000 samples/s; with a body ``Lip.reference()`` and ``dt = 5e-6`` s: the light lip
        tip through the reversals needs it).
    surface
        The screen surface.
    pattern
        The wipe pattern (arc, rate, motion).
    duration
        Simulated time (s), > 0; the samples run from ``t = 0`` to the last sample time not
        after it. With ``resume=True`` it may exceed the stored run's, to extend it.
    store
        A file to stream the run into, chunk by chunk, with a checkpoint at each chunk
        boundary (:mod:`wiperrs.wipe.journal`: it survives a kill at any moment, losing at
        most the chunk in flight, and every byte is checksummed); memory then stays flat
        whatever the duration. None keeps everything in memory (refused up front when it
        would not fit).
    resume
        Go on from the store's checkpoint (the store must exist and describe the same run);
        the result is bit-identical to an uninterrupted run. Before anything changes, every
        checksum in the store is checked (head, checkpoint, meta and each chunk's directory
        and sample and stroke blobs: the whole file is read once), so a damaged chunk is a
        StoreError here, not a run extended past it.
    overwrite
        Replace an existing store (without it, an existing store is refused unless resuming,
        also one another run creates meanwhile). A store another writer is writing is never
        replaced: one writer per store (:mod:`wiperrs.wipe.lock`), overwrite included.
    progress
        True: a tqdm progress bar on stderr; False: none; a callable: called with a
        :class:`WipeProgress` after each chunk is saved (raising ``KeyboardInterrupt`` from it
        stops the run as Ctrl-C does).
    chunk
        Simulated seconds per chunk (rounded to whole samples), at most :data:`MAX_CHUNK`. It
        never changes the numbers.
    record
        Node indices to record (None: all); the reductions cover the recorded nodes.
    keep_samples
        Keep the displacement samples (False: only the reductions and ``t``, ``theta``,
        ``omega``).
    velocity
        Keep the velocity samples too.
    stroke_stats
        Stream per-stroke mean, RMS and peak-to-peak per node (:class:`StrokeStats`), of the
        lip's displacement ``x`` (the lip tip's, with a body), as the spectrum.
    spectrum
        Stream a running Welch spectrum per node: True (segments of
        :data:`DEFAULT_SPECTRUM_NPERSEG` samples), a segment length (8 to
        :data:`MAX_SPECTRUM_NPERSEG`), or False.
    n_angles
        Wipe angles of the contact table over the arc (:func:`wiperrs.contact_through_arc`),
        2 to :data:`wiperrs.wipe.pattern.MAX_ARC_ANGLES`.
    spindle, offset
        Where the blade line runs over the surface (:meth:`wiperrs.Surface.profile`).
    blade, lip, body, friction, load, attachment, dt, sample_rate
        The design's pieces, overriding it. With a :class:`wiperrs.Body` the blade is in
        motion: the lip is the tip on the body, the arm holds the body over the blade's
        connector at the attachment, and the run keeps ``body_x`` (``body_v`` with
        ``velocity``) beside ``x``; its store holds the body's exact modal state, so a resume
        stays bit-identical. ``body=None`` takes the design's (None: the paper's chain).
    compression
        Lossless compression of the stored samples: True (the default, ``"blosc-lz4"``:
        byte shuffle + LZ4, written on the writer thread while the next chunk integrates),
        False, or a codec name (:data:`wiperrs.wipe.journal.CODECS`). It never changes the
        numbers.
    store_dtype
        ``"float64"`` (exact) or ``"float32"`` (half the size, rounded) for the kept ``x``
        and ``v``; the checkpoint and the reductions stay exact, so a resume is still
        bit-identical.

    Returns
    -------
    WipeRun
        With a store, its arrays are read lazily from it (:meth:`WipeRun.open` reopens it).
        Its ``warnings`` list where the whole run (a resumed one from its start) leaves the
        models (:mod:`wiperrs.validity`); they are also issued as one
        :class:`~wiperrs.ValidityWarning`.

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C (within a fraction of a second, mid-chunk) or from the progress callback:
        the chunk being integrated is dropped, every completed chunk is saved, the store is
        closed (readable with :meth:`WipeRun.open`, resumable) and the interrupt goes on.
        Without a store the partial run is not kept: give one for long runs.
    InputError
        Bad inputs, naming the parameter; a store that exists (without ``resume`` or
        ``overwrite``), is missing (with ``resume``), or holds a different run.
    StabilityError
        ``dt`` beyond the RK4 stability estimate at the largest contact force.
    StoreError
        A damaged store (on resume: any byte that fails its checksum), a store another
        writer holds (naming it: "process N", or another thread of this process), a store
        replaced or removed under this run by something that took no lock (the run stops:
        it never returns another run's samples), or a write that failed: a full disk names
        the path and the space needed; every finished chunk stays readable and resumable.
    """
    plan = _prepare(design, surface, pattern, duration, locals())
    start = _resume(plan) if plan.resume else _fresh(plan)
    try:
        stepper = _stepper(plan, start)  # checks the chunk's size before any store is made
        reducer = _reducer(plan, start)
        start = start if plan.resume else _create(plan, start, stepper.body_modes)
        sink = _sink(plan, start)
    except BaseException:
        if start.writer is not None:
            start.writer.close()
        raise
    envelope = LipEnvelope.from_state(start.reduce, plan.columns)
    complete = _run_chunks(plan, start, stepper, reducer, sink, envelope)
    if plan.path is not None:
        assert start.writer is not None
        check_still_ours(plan.path, start.writer.ident)  # never another run's samples
        run = WipeRun.open(plan.path)
    else:
        assert isinstance(sink, MemorySink)
        run = _in_memory(plan, start, sink, reducer, complete, envelope)
    validity.warn(run.warnings, "simulate_wipe")
    return run


@dataclass(frozen=True)
class _Plan:
    """Everything :func:`simulate_wipe` resolved from its arguments."""

    inp: _Inputs
    surface: Surface
    pattern: WipePattern
    duration: float
    total: int  # samples after t = 0
    chunk_rows: int
    spindle: tuple[float, float]
    offset: float
    n_angles: int
    record: list[int] | None
    record_idx: NDArray[np.intp]
    s: FloatArray
    nperseg: int
    config: dict[str, Any]
    path: Path | None
    resume: bool
    overwrite: bool
    keep_samples: bool
    velocity: bool
    stroke_stats: bool
    codec: str
    store_dtype: str
    progress: bool | Callable[[WipeProgress], None]
    t_wall: float

    @property
    def columns(self) -> int:
        """Recorded nodes."""
        return int(self.record_idx.size)

    @property
    def fs(self) -> float:
        """Samples per second."""
        return self.inp.sample_rate


_PIECES = ("blade", "lip", "body", "friction", "load", "attachment", "dt", "sample_rate")


def _prepare(design: Any, surface: Any, pattern: Any, duration: float,
             kw: dict[str, Any]) -> _Plan:
    """Check every argument (naming the bad one) and resolve the run's pieces."""
    t_wall = time.perf_counter()
    inp = _resolve(design, {k: kw[k] for k in _PIECES})
    if not isinstance(surface, Surface):
        raise InputError(f"surface must be a wiperrs.Surface, got {type(surface).__name__}")
    if not isinstance(pattern, WipePattern):
        raise InputError(f"pattern must be a wiperrs.WipePattern, got {type(pattern).__name__}")
    duration = positive("duration", duration)
    chunk_s = _chunk(kw["chunk"])
    point = _as_point("spindle", kw["spindle"])
    off = _within_reach("offset", kw["offset"])
    n_angles = integer_at_least("n_angles", kw["n_angles"], 2, MAX_ARC_ANGLES)
    rec = node_indices("record", kw["record"], inp.blade.n_nodes)
    spectrum = kw["spectrum"]
    if isinstance(spectrum, bool):
        nperseg = DEFAULT_SPECTRUM_NPERSEG if spectrum else 0
    else:
        nperseg = integer_at_least("spectrum", spectrum, 8, MAX_SPECTRUM_NPERSEG)
    fs = inp.sample_rate
    stride = steps_per_sample(inp.dt, fs)
    _resolves(pattern, inp.dt)
    total = sample_count("duration", duration, fs)
    if total * stride > MAX_WIPE_STEPS:
        raise InputError(f"duration = {duration:g} s is invalid with dt = {inp.dt:g} s: "
                         f"{total * stride:.3g} steps, allowed at most 2^53 (beyond it the "
                         "time of a step is not exact in floating point)")
    progress = kw["progress"]
    if not isinstance(progress, bool) and not callable(progress):
        raise InputError("progress must be True, False or a callable taking a WipeProgress")
    codec, store_dtype = _storage(kw["compression"], kw["store_dtype"])
    flags = {k: bool(kw[k]) for k in ("keep_samples", "velocity", "stroke_stats")}
    config = _config(inp, surface, pattern, spindle=point, offset=off, n_angles=n_angles,
                     record=rec, spectrum=nperseg, store_dtype=store_dtype, **flags)
    rec_idx = np.arange(inp.blade.n_nodes) if rec is None else np.asarray(rec, dtype=np.intp)
    path = _store_target(kw["store"], bool(kw["resume"]), bool(kw["overwrite"]))
    return _Plan(inp=inp, surface=surface, pattern=pattern, duration=duration, total=total,
                 chunk_rows=max(1, round(chunk_s * fs)), spindle=point, offset=off,
                 n_angles=n_angles, record=rec, record_idx=rec_idx,
                 s=np.asarray(inp.blade.s[rec_idx], dtype=np.float64), nperseg=nperseg,
                 config=config, path=path, resume=bool(kw["resume"]),
                 overwrite=bool(kw["overwrite"]), codec=codec, store_dtype=store_dtype,
                 progress=progress, t_wall=t_wall, **flags)


def _resolves(pattern: WipePattern, dt: float) -> None:
    """Refuse a wipe period the time step cannot follow: fewer than
    :data:`MIN_STEPS_PER_CYCLE` steps per cycle would alias the motion."""
    if pattern.period < MIN_STEPS_PER_CYCLE * dt:
        raise InputError(f"cycles_per_minute = {pattern.cycles_per_minute:g} is invalid with dt "
                         f"= {dt:g} s: a wipe period of {pattern.period:.3g} s is under "
                         f"{MIN_STEPS_PER_CYCLE} steps (allowed at most "
                         f"{60.0 / (MIN_STEPS_PER_CYCLE * dt):.4g} cycles/min)")


def _chunk(chunk: Any) -> float:
    """Simulated seconds per chunk, in ``(0, MAX_CHUNK]`` (checked before it is turned into a
    sample count: ``chunk * sample_rate`` of 1e308 s is no count)."""
    too_big = isinstance(chunk, (int, np.integer)) and not isinstance(chunk, bool) \
        and chunk > MAX_CHUNK  # 10**400 as well, which no float holds
    seconds = math.inf if too_big else positive("chunk", chunk)
    if seconds > MAX_CHUNK:
        shown = _short(int(chunk)) if too_big else f"{seconds:g}"
        raise InputError(f"chunk = {shown} s is invalid: allowed > 0 to {MAX_CHUNK:g} s "
                         "(a chunk's samples are held in memory)")
    return seconds


def _storage(compression: Any, store_dtype: Any) -> tuple[str, str]:
    if isinstance(compression, bool):
        codec = DEFAULT_CODEC if compression else "none"
    elif compression in CODECS:
        codec = str(compression)
    else:
        raise InputError(f"compression = {compression!r} is invalid: allowed True, False or "
                         f"one of {', '.join(map(repr, CODECS))}")
    if store_dtype not in _STORE_DTYPES:
        raise InputError(f"store_dtype = {store_dtype!r} is invalid: allowed 'float64' or "
                         "'float32'")
    return codec, str(store_dtype)


def _store_target(store: Any, resume: bool, overwrite: bool) -> Path | None:
    path = None if store is None else store_path(store)
    if path is None and resume:
        raise InputError("resume=True needs a store to resume from")
    if path is not None and path.exists() and not resume and not overwrite:
        raise InputError(
            f"store = {str(path)!r} already exists: pass resume=True to go on with it or "
            "overwrite=True to replace it"
        )
    return path


# ------------------------------------------------------------------------------ the store


@dataclass(frozen=True)
class _Start:
    """Where the run starts: a fresh run or a store's checkpoint."""

    writer: StoreWriter | None
    done: int  # samples after t = 0 already saved
    step: int
    x: FloatArray | None
    v: FloatArray | None
    reduce: State
    angles: FloatArray
    forces: FloatArray
    q: FloatArray | None = None  # the body's exact modal state (None: at rest, or no body)
    p: FloatArray | None = None
    contact_warnings: tuple[str, ...] = ()  # the contact table's, over the arc


def _resume(plan: _Plan) -> _Start:
    """Reopen the store (checked) at its checkpoint."""
    assert plan.path is not None
    writer, ck = StoreWriter.reopen(plan.path, config=plan.config, duration=plan.duration,
                                    total=plan.total, codec=plan.codec)
    return _Start(writer, max(ck.samples - 1, 0), ck.step, ck.x, ck.v,
                  ck.reduce if ck.samples else {}, ck.contact_theta, ck.contact_force,
                  ck.q, ck.p, tuple(writer.meta.get("contact_warnings", ())))


def _fresh(plan: _Plan) -> _Start:
    """A new run: the contact over the arc, at rest at t = 0."""
    inp = plan.inp
    arc = contact_through_arc(inp.blade, plan.surface, plan.pattern, inp.load, inp.attachment,
                              spindle=plan.spindle, offset=plan.offset, n_angles=plan.n_angles)
    return _Start(None, 0, 0, None, None, {}, np.ascontiguousarray(arc.theta),
                  np.ascontiguousarray(arc.force), contact_warnings=arc.warnings)


def _create(plan: _Plan, start: _Start, modes: int) -> _Start:
    """Create the store (if any); without one, check the whole run fits in memory. ``modes``:
    the body modes the run keeps (they size the checkpoint)."""
    body = plan.inp.body is not None
    if plan.path is None:
        check_memory(plan.total + 1, plan.columns, keep_samples=plan.keep_samples,
                     velocity=plan.velocity, itemsize=np.dtype(plan.store_dtype).itemsize,
                     body=body)
        return start
    arrays = {"record": np.asarray(plan.record_idx, dtype=np.int64), "s": plan.s,
              "contact_theta": start.angles, "contact_force": start.forces}
    writer = StoreWriter.create(
        plan.path, config=plan.config, duration=plan.duration, arrays=arrays,
        largest_state=_largest_state(plan, modes), columns=plan.columns,
        steps_per_sample=_stride(plan), store_dtype=plan.store_dtype, codec=plan.codec,
        keep_samples=plan.keep_samples, velocity=plan.velocity, strokes=plan.stroke_stats,
        body=body, notes={"contact_warnings": list(start.contact_warnings)},
        replace=plan.overwrite)
    return replace(start, writer=writer)


def _stride(plan: _Plan) -> int:
    return round(1.0 / (plan.inp.dt * plan.fs))


def _largest_state(plan: _Plan, modes: int) -> State:
    """Arrays of the largest checkpoint this run can write (it sizes the slots)."""
    n, cols, nper = plan.inp.blade.n_nodes, plan.columns, plan.nperseg
    out: State = {"x_end": np.zeros(n), "v_end": np.zeros(n)}
    if plan.inp.body is not None:
        out["q_end"], out["p_end"] = np.zeros(modes), np.zeros(modes)
    if plan.stroke_stats:
        out["strokes.counters"] = np.zeros(2)
        for k in ("shift", "s1", "s2", "lo", "hi"):
            out[f"strokes.{k}"] = np.zeros(cols)
    if nper:
        out["welch.counters"] = np.zeros(2)
        out["welch.buffer"] = np.zeros(max(nper - 1, 0) * cols)
        out["welch.psd_sum"] = np.zeros(cols * (nper // 2 + 1))
    out.update(LipEnvelope(cols).state())
    return out


# ------------------------------------------------------------------------------ the core


def _stepper(plan: _Plan, start: _Start) -> _core.WipeStepper:
    """The core's integrator and state for the whole run (built once)."""
    inp, b = plan.inp, plan.inp.blade
    lip = inp.lip
    law = inp.friction

    def exact(a: FloatArray | None) -> FloatArray | None:
        return None if a is None else np.ascontiguousarray(a, dtype=np.float64)

    stepper = _core.WipeStepper(
        lip=lip._spec(),
        friction=law._spec(),
        node_length=b.ds, radius=np.ascontiguousarray(b.radius),
        **plan.pattern.core_motion(), arc_angles=np.ascontiguousarray(start.angles),
        arc_forces=np.ascontiguousarray(start.forces), dt=inp.dt, sample_rate=plan.fs,
        record=plan.record, step=start.step, x=exact(start.x), v=exact(start.v),
        body=None if inp.body is None else inp.body._spec(), support=inp.support,
        q=exact(start.q), p=exact(start.p))
    # The largest chunk the run holds: a chunk longer than the run is the whole run.
    stepper.check_chunk(min(plan.chunk_rows, plan.total))
    return stepper


def _reducer(plan: _Plan, start: _Start) -> _core.WipeReducer:
    """The streamed reductions, restored from the checkpoint when resuming."""
    # The checkpoint's validity.* arrays are the envelope's (run in Python), not the core's.
    state = {k: np.ascontiguousarray(v, dtype=np.float64).ravel()
             for k, v in start.reduce.items() if not k.startswith("validity.")} or None
    return _core.WipeReducer(columns=plan.columns, period=plan.pattern.period,
                             outer_reversal=plan.pattern.outer_reversal_phase,
                             strokes=plan.stroke_stats, nperseg=plan.nperseg,
                             sample_rate=plan.fs, state=state)


def _sink(plan: _Plan, start: _Start) -> Sink:
    keep, vel, dtype = plan.keep_samples, plan.velocity, plan.store_dtype
    body = plan.inp.body is not None
    if start.writer is not None:
        return StoreSink(start.writer, keep_samples=keep, velocity=vel, store_dtype=dtype,
                         body=body)
    return MemorySink(plan.total + 1, plan.columns, keep_samples=keep, velocity=vel,
                      store_dtype=dtype, body=body)


# ------------------------------------------------------------------------------ the chunks


class _Progress:
    """Reports saved chunks: a tqdm bar, a callback, or nothing."""

    def __init__(self, plan: _Plan, done: int) -> None:
        self.plan = plan
        self.chunks = math.ceil(plan.total / plan.chunk_rows)
        self.bar = None
        if plan.progress is True:
            self.bar = progress_bar(True, total=round(plan.duration, 6),
                                    initial=round(done / plan.fs, 6), unit="s sim", desc="wipe",
                                    dynamic_ncols=True,
                                    bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s "
                                               "[{elapsed}<{remaining}]")

    def saved(self, done: int, rows: int) -> None:
        """Tell that the chunk ending at sample ``done`` (``rows`` long) is saved."""
        p = self.plan
        if self.bar is not None:
            self.bar.update(round(rows / p.fs, 6))
        elif callable(p.progress) and not isinstance(p.progress, bool):
            p.progress(WipeProgress(t=done / p.fs, duration=p.duration,
                                    chunk=math.ceil(done / p.chunk_rows), chunks=self.chunks,
                                    samples=done + 1, wall=time.perf_counter() - p.t_wall))

    def close(self) -> None:
        """Close the bar."""
        if self.bar is not None:
            self.bar.close()


def _run_chunks(plan: _Plan, start: _Start, stepper: _core.WipeStepper,
                reducer: _core.WipeReducer, sink: Sink, envelope: LipEnvelope) -> bool:
    """Integrate chunk ``j + 1`` while chunk ``j`` is reduced and saved; the progress of
    chunk ``j`` is reported before chunk ``j + 1`` is handed on, so a callback that raises
    keeps exactly the chunks it was told about. Returns whether the run completed."""
    done = start.done
    report = _Progress(plan, done)
    radius = np.asarray(plan.inp.blade.radius, dtype=np.float64)[plan.record_idx]
    pipe = Pipeline(reducer, sink)
    complete = False
    try:
        waiting: tuple[int, int] | None = None  # (samples done, rows) of the chunk in the pipe
        while done < plan.total:
            # Chunks sit on a fixed grid of chunk_rows samples (a resume rejoins it).
            n = min(plan.chunk_rows - done % plan.chunk_rows, plan.total - done)
            chunk = stepper.advance(n)
            # On this thread, not the writer's: a Ctrl-C then waits only for the writer's
            # own work on the chunk before (the reductions and the store), as before.
            envelope.update_run(chunk.x, chunk.v, chunk.omega, radius, chunk.body_x)
            if waiting is not None:
                pipe.wait()
                report.saved(*waiting)
            left = math.ceil((plan.total - done) / plan.chunk_rows)
            pipe.submit(chunk, left, envelope.state())
            done += n
            waiting = (done, n)
        if waiting is not None:
            pipe.wait()
            report.saved(*waiting)
        complete = True
    finally:
        drained = False
        try:
            pipe.close()  # every chunk handed on is saved
            drained = True
        finally:
            report.close()
            # A second Ctrl-C while draining leaves the writer thread at work: then the store
            # is left as a kill would leave it (consistent), not closed under its feet.
            if start.writer is not None and drained:
                try:
                    start.writer.finish(complete)
                finally:
                    start.writer.close()
    return complete


def _in_memory(plan: _Plan, start: _Start, sink: MemorySink, reducer: _core.WipeReducer,
               complete: bool, envelope: LipEnvelope) -> WipeRun:
    def frozen(a: NDArray[Any]) -> NDArray[Any]:
        a = a[:sink.rows]
        a.setflags(write=False)
        return a

    cols = plan.columns
    stats = None
    if plan.stroke_stats:
        k = sum(len(s) for s in sink.strokes)
        stats = stroke_stats_from(plan.pattern, k, plan.s,
                                  {n: sink.table(n, cols) for n in ("samples", "mean", "rms",
                                                                    "p2p")})
    return WipeRun(
        t=frozen(sink.t), theta=frozen(sink.theta), omega=frozen(sink.omega),
        x=None if sink.x is None else frozen(sink.x),
        v=None if sink.v is None else frozen(sink.v),
        body_x=None if sink.body_x is None else frozen(sink.body_x),
        body_v=None if sink.body_v is None else frozen(sink.body_v),
        record=np.asarray(plan.record_idx, dtype=np.intp), s=plan.s, strokes=stats,
        spectrum=spectrum_from(reducer.state(), plan.config, plan.s),
        contact_theta=start.angles, contact_force=start.forces, pattern=plan.pattern,
        duration=plan.duration, t_done=plan.total / plan.fs, complete=complete, store=None,
        dt=plan.inp.dt, sample_rate=plan.fs, config=json.loads(json.dumps(plan.config)),
        steps_per_sample=_stride(plan),
        warnings=(*start.contact_warnings, *envelope.messages(plan.record_idx)),
    )
