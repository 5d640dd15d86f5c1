"""Design sweeps: many designs at once, in parallel in the Rust core or on any executor.

``sweep(base, grid={"load": [10, 15, 20], "screen.curvature": [0.2, 0.5, 0.8]})`` runs the
full factorial about ``base`` and returns a pandas DataFrame, one row per design: the
parameters, the metrics (named with their units, as the JSON outputs: ``heel_force_N``,
``dominant_frequency_Hz``, ``heel_p2p_m``, ...), and an ``error`` column (missing, ``None``,
when the design ran; so ``df["error"].notna()`` picks the failed rows).

No design's failure costs another's row: a design that cannot be built or run, and every
design of an executor task that failed twice (or was lost), comes back as a row with its
``error`` and NaN metrics. Ctrl-C stops a sweep (``KeyboardInterrupt``) between core batches,
which are sized to a fraction of a second, and cancels the executor's pending tasks.
"""

from __future__ import annotations

import itertools
import math
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ThreadPoolExecutor, wait
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, analysis
from ._common import checks
from ._common.progress import bar as progress_bar
from .contact import measures
from .contact.solve import check_resolution, core_ei
from .design import RUN_KEYS, Design, unknown_parameter
from .dynamics.body import OWN_BODY, Body, DesignBody, with_body
from .dynamics.simulate import check_run_size
from .errors import InputError

if TYPE_CHECKING:
    import pandas as pd

#: Every metric a sweep can report, in column order, each named with its unit (as the JSON
#: outputs of the CLI), with the meaning :class:`wiperrs.Contact` gives them
#: (:mod:`wiperrs.contact.measures`): lip pressure at the heel, middle and tip (N/m), the force
#: on the heel's, middle and tip's tenth of the blade (N), the pressure's uniformity index
#: ``1 - cv``, then from the lip run (computed in the core, right after each design's run):
#: the dominant frequency (Hz), peak-to-peak displacements over the second half (m) and the
#: heel's settling time (s).
METRICS = (
    "heel_pressure_N_per_m", "centre_pressure_N_per_m", "tip_pressure_N_per_m",
    "heel_force_N", "centre_force_N", "tip_force_N", "pressure_uniformity",
    "dominant_frequency_Hz", "heel_p2p_m", "centre_p2p_m", "tip_p2p_m", "settling_time_s",
)
#: Older metric names, accepted in ``metrics=`` for one release (with a DeprecationWarning);
#: the columns always carry the new names.
RENAMED = {
    "heel_force": "heel_force_N", "centre_force": "centre_force_N", "tip_force": "tip_force_N",
    "uniformity": "pressure_uniformity", "uniformity_cv": "pressure_uniformity",
    "dominant_frequency": "dominant_frequency_Hz", "heel_p2p": "heel_p2p_m",
    "centre_p2p": "centre_p2p_m", "tip_p2p": "tip_p2p_m", "settling_time": "settling_time_s",
}
#: What one node-step of a sweep design costs (s), a generous estimate on one core: sizes the
#: tasks sent to an executor so each runs for about :data:`TASK_SECONDS`, and the local
#: batches so each runs for about :data:`BATCH_SECONDS`.
NODE_STEP_SECONDS = 15e-9
TASK_SECONDS = 1.0
#: Wall time of one local core batch: Ctrl-C is seen between batches (until the core polls
#: the cancel token inside a batch), so this bounds the interrupt latency; at a tenth of a
#: second the per-batch overhead (well under a millisecond) stays below 1 %.
BATCH_SECONDS = 0.1
#: Settling band (fraction of the peak deviation) for ``settling_time_s``.
SETTLING_BAND = 0.05


#: Bytes one design of a grid takes in Python besides its run: its override mapping (about
#: 190 bytes with two keys, measured with tracemalloc) and its result row, both about 100
#: bytes per entry.
_DESIGN_BYTES = 100
_ENTRY_BYTES = 100


def _expand(base: Design, grid: Mapping[str, Sequence[Any]] | None,
            designs: Sequence[Mapping[str, Any]] | None,
            columns: int = 0) -> list[dict[str, Any]]:
    """The override mappings of the sweep, checking names and values' types up front, and
    that a grid's designs (with ``columns`` metrics each) fit in memory before expanding
    it."""
    if grid is not None and designs is not None:
        raise InputError("give grid or designs, not both")
    valid = set(base.parameter_names()) | {f"run.{k}" for k in RUN_KEYS}

    def check_name(name: Any) -> str:
        if not isinstance(name, str) or name not in valid:
            raise unknown_parameter(name, base.parameter_names())
        return name

    def check_value(name: str, value: Any) -> Any:
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                             np.floating, str)):
            raise InputError(f"grid value for {name!r} must be a number (or a name), got "
                             f"{type(value).__name__}: {value!r}")
        return value.item() if isinstance(value, np.generic) else value

    if designs is not None:
        items = _items(designs, "designs must be a list of {parameter: value} mappings")
        out = []
        for i, d in enumerate(items):
            if not isinstance(d, Mapping):
                raise InputError(f"designs[{i}] must be a mapping, got {type(d).__name__}")
            out.append({check_name(k): check_value(k, v) for k, v in d.items()})
        if not out:
            raise InputError("designs is empty: give at least one design")
        return out
    if grid is None:
        return [{}]
    if not isinstance(grid, Mapping):
        raise InputError(f"grid must be a mapping of parameter name to values, got "
                         f"{type(grid).__name__}")
    axes = []
    for name, values in grid.items():
        check_name(name)
        vals = [check_value(name, v) for v in _items(
            values, f"grid[{name!r}] must be a sequence of values, got {type(values).__name__}")]
        if not vals:
            raise InputError(f"grid[{name!r}] is empty: give at least one value")
        axes.append([(name, v) for v in vals])
    count = math.prod(len(a) for a in axes)  # an int: no overflow however many
    checks.allocation(f"a sweep grid of {count} designs (their overrides and result rows)",
                      count, _DESIGN_BYTES + _ENTRY_BYTES * (len(axes) + columns + 1),
                      "give fewer grid values per call (split the sweep into parts)")
    return [dict(combo) for combo in itertools.product(*axes)]


def _items(value: Any, refusal: str) -> list[Any]:
    """The items of a sequence argument (not a string, a mapping or a 0-d array)."""
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise InputError(refusal)
    try:
        return list(value)
    except TypeError:  # a 0-d array is Iterable but cannot be iterated
        raise InputError(refusal) from None


def _record(design: Design) -> list[int]:
    n = design.blade.n_nodes
    return [0, (n - 1) // 2, n - 1]


def _metrics(design: Design, force: np.ndarray, core: Any,
             wanted: Sequence[str]) -> dict[str, float]:
    """Metrics of one design: the contact's from its forces, the lip run's from the core's
    ``(p2p, rms, dominant_frequency, settling_time)``."""
    s = design.blade.s
    pressure = measures.pressure_of(force, design.blade.ds)
    p_heel, p_mid, p_tip = measures.point_pressures(s, pressure)
    f_heel, f_mid, f_tip = measures.region_forces(s, pressure)
    p2p, _, dominant, settling = core
    values = {
        "heel_pressure_N_per_m": p_heel, "centre_pressure_N_per_m": p_mid,
        "tip_pressure_N_per_m": p_tip, "heel_force_N": f_heel, "centre_force_N": f_mid,
        "tip_force_N": f_tip, "dominant_frequency_Hz": dominant, "heel_p2p_m": p2p[0],
        "centre_p2p_m": p2p[1], "tip_p2p_m": p2p[2], "settling_time_s": settling,
    }
    out = {name: float(values[name]) for name in wanted if name in values}
    if "pressure_uniformity" in wanted:
        out["pressure_uniformity"] = analysis.uniformity(pressure)
    return {name: out[name] for name in wanted}


def _columns(designs: Sequence[Design]) -> dict[str, Any]:
    """The designs as the column arrays of ``_core.run_designs`` (one node count)."""
    # A profiled EI goes in ei_profiles below; its mean fills the (then unused) scalar slot.
    blades = np.array([[d.blade.length, core_ei(d.blade)["ei"], d.blade.connector_length,
                        d.blade.connector_stiffness_factor, d.blade.foundation_stiffness]
                       for d in designs])
    lips = np.array([[d.lip.mass, d.lip.stiffness, d.lip.damping, d.lip.coupling_stiffness,
                      d.lip.coupling_damping] for d in designs])
    screens = [d.screen.resolve(d.blade.n_nodes) for d in designs]

    def col(get: Callable[[Design], float]) -> np.ndarray:
        return np.array([get(d) for d in designs], dtype=np.float64)

    return {
        "blades": blades,
        "precurvature": np.stack([d.blade.precurvature_array() for d in designs]),
        "screen_kinds": [k for k, _ in screens],
        "screens": np.ascontiguousarray(np.stack([v for _, v in screens])),
        "loads": col(lambda d: d.load),
        "attachments": col(lambda d: d.attachment),
        "heel_radii": col(lambda d: d.blade.heel_radius),
        "lips": lips,
        "friction_kinds": [d.friction._kind for d in designs],
        "friction_params": [list(d.friction._params()) for d in designs],
        # Per-element EI rows only when some blade is profiled (the scalar is then unused).
        "ei_profiles": (np.stack([d.blade.ei_array() for d in designs])
                        if any(d.blade.ei_profiled for d in designs) else None),
        "omegas": col(lambda d: d.omega),
        "t_ends": col(lambda d: d.t_end),
        "dts": col(lambda d: d.dt),
        "sample_rates": col(lambda d: d.sample_rate),
        "bodies": _bodies(designs),
    }


def _bodies(designs: Sequence[Design]) -> np.ndarray | None:
    """The designs' bodies as the core's rows (m × 9: the body's values, its mode cutoff and
    the support from the blade and the attachment; NaN: the paper's chain); None when no
    design has a body."""
    if all(d.body is None for d in designs):
        return None
    rows = np.full((len(designs), 9), np.nan)
    for k, d in enumerate(designs):
        b = d.body
        if b is not None:
            rows[k] = [b.mass, b.bending_stiffness, b.damping, b.support_stiffness,
                       b.support_damping, b.arm_mass, b.mode_cutoff, *d.support()]
    return rows


def _failed(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


def _build(base: Design, override: Mapping[str, Any]) -> Design:
    """One design of the sweep, with the checks the core batch would otherwise fail on as a
    whole or run for ever (a blade the contact solve cannot resolve, an output that does not
    fit in memory): each refusal is that design's own InputError."""
    design = base.with_overrides(override)
    check_resolution(design.blade)
    if design.body is not None:
        design.support()  # the arm holds a body over the blade's connector: named if none
    check_run_size(design.t_end, design.dt, design.sample_rate, len(_record(design)))
    return design


#: A batch simulated but not yet summarised: rows so far, and per design its index, the
#: design and the core's result ``(error, force, t, x)``.
_Simulated = tuple[list[dict[str, Any]], list[tuple[int, Design, Any]]]


def _simulate(base: Design, overrides: Sequence[Mapping[str, Any]],
              n_threads: int | None) -> _Simulated:
    """Build the designs and run them in the Rust core, one GIL-free call per node count. A
    call that fails as a whole (not a design's own error) gives every design of it that
    error; only KeyboardInterrupt (Ctrl-C) passes through."""
    rows: list[dict[str, Any]] = [dict(o) for o in overrides]
    built: list[tuple[int, Design]] = []
    for i, o in enumerate(overrides):
        try:
            built.append((i, _build(base, o)))
        except InputError as exc:  # a bad combination: reported in its row
            rows[i]["error"] = _failed(exc)
    by_nodes: dict[int, list[tuple[int, Design]]] = {}
    for i, d in built:
        by_nodes.setdefault(d.blade.n_nodes, []).append((i, d))
    ran: list[tuple[int, Design, Any]] = []
    for group in by_nodes.values():
        designs = [d for _, d in group]
        try:
            results = _core.run_designs(**_columns(designs), record=_record(designs[0]),
                                        metrics=True, keep_trajectory=False,
                                        n_threads=n_threads)
        except Exception as exc:
            for i, _ in group:
                rows[i]["error"] = _failed(exc)
            continue
        ran += [(i, d, r) for (i, d), r in zip(group, results, strict=True)]
    return rows, ran


class _Stopped(Exception):
    """The sweep was interrupted: the summariser stops between designs."""


def _summarise(simulated: _Simulated, metrics: Sequence[str],
               stop: threading.Event | None = None) -> list[dict[str, Any]]:
    """The rows of a simulated batch: metrics, or the error of each design (``error`` is
    None for a design that ran)."""
    rows, ran = simulated
    for i, d, (err, force, _, _, core) in ran:
        if stop is not None and stop.is_set():
            raise _Stopped
        if err is not None:
            rows[i]["error"] = f"{err[0]}: {err[1]}"
            continue
        try:
            rows[i].update(_metrics(d, force, core, metrics))
        except InputError as exc:
            rows[i]["error"] = _failed(exc)
    for row in rows:
        row.setdefault("error", None)
    return rows


def run_batch(base: Design, overrides: Sequence[Mapping[str, Any]],
              metrics: Sequence[str] = METRICS, n_threads: int | None = None
              ) -> list[dict[str, Any]]:
    """Run a batch of designs (overrides of ``base``) in the Rust core, in one GIL-free call
    per node count, and return one row per design (parameters, metrics, ``error``).

    This is the unit of work of :func:`sweep`, and what an executor's task runs.
    """
    return _summarise(_simulate(base, overrides, checks.n_threads(n_threads)), metrics)


def _override_value(override: Mapping[str, Any], names: Sequence[str], default: float) -> float:
    """A scalar of one design as the override gives it (else ``default``), for cost estimates
    only: a value that is not a usable number (it is refused when the design is built) falls
    back to the default."""
    for name in names:
        value = override.get(name)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            try:
                x = float(value)
            except OverflowError:
                continue
            if 0.0 < x < math.inf:
                return x
    return default


def _cost(base: Design, override: Mapping[str, Any]) -> float:
    """Estimated core seconds of one design on one core (node-steps at NODE_STEP_SECONDS)."""
    nodes = _override_value(override, ("blade.n_nodes",), base.blade.n_nodes)
    steps = (_override_value(override, ("t_end", "run.t_end"), base.t_end)
             / _override_value(override, ("dt", "run.dt"), base.dt))
    # A two-layer node-step (the lip and the body's kept modes) costs about 3 chain ones.
    per_step = NODE_STEP_SECONDS * (1.0 if base.body is None else 3.0)
    return min(nodes * steps * per_step, 1e9)


def _batch_end(costs: Sequence[float], start: int, budget: float, most: int) -> int:
    """End of the batch from ``start``: designs while their estimated cost fits ``budget``
    (at least one, at most ``most``)."""
    end, spent = start, 0.0
    while end < len(costs) and end - start < most and (end == start
                                                        or spent + costs[end] <= budget):
        spent += costs[end]
        end += 1
    return end


def _run_local(base: Design, overrides: Sequence[Mapping[str, Any]], metrics: Sequence[str],
               n_threads: int | None, bar: Any) -> list[dict[str, Any]]:
    """The sweep on this machine, in batches of about BATCH_SECONDS of wall time: each runs in
    the core from this (the calling) thread, where the binding sees Ctrl-C, while a helper
    thread computes the metrics of the batch before; on any exception the helper stops at its
    next design. Batch sizes follow the measured speed (a loaded machine runs slower than
    NODE_STEP_SECONDS says), so the interval between two looks at Ctrl-C stays near
    BATCH_SECONDS."""
    threads = n_threads if n_threads is not None else checks.cores()
    costs = [_cost(base, o) for o in overrides]
    most = max(16, math.ceil(len(overrides) / 20))  # at least 20 batches: the bar moves
    slowdown = 1.0  # measured wall time over the estimate's
    rows: list[dict[str, Any]] = []
    stop = threading.Event()
    with ThreadPoolExecutor(1, thread_name_prefix="wiperrs-sweep-metrics") as summariser:
        pending: tuple[Future[list[dict[str, Any]]], int] | None = None
        try:
            start = 0
            while start < len(overrides):
                end = _batch_end(costs, start, BATCH_SECONDS * threads / slowdown, most)
                began = time.perf_counter()
                simulated = _simulate(base, overrides[start:end], n_threads)
                estimate = sum(costs[start:end]) / threads
                if estimate > 0.0:
                    slowdown = min(max((time.perf_counter() - began) / estimate, 0.1), 1e3)
                if pending is not None:
                    rows += pending[0].result()
                    bar.update(pending[1])
                pending = (summariser.submit(_summarise, simulated, metrics, stop), end - start)
                start = end
            if pending is not None:
                rows += pending[0].result()
                bar.update(pending[1])
        except BaseException:
            stop.set()
            raise
    return rows


def _task_size(base: Design, n_designs: int, n_workers: int) -> int:
    """Designs per executor task: about TASK_SECONDS of work, but enough tasks to go round."""
    per_design = _cost(base, {})
    size = max(1, math.ceil(TASK_SECONDS / max(per_design, 1e-9)))
    return max(1, min(size, math.ceil(n_designs / max(n_workers, 1))))


def _executor_workers(executor: Executor) -> int:
    for attr in ("_max_workers",):
        if isinstance(getattr(executor, attr, None), int):
            return int(getattr(executor, attr))
    return 2


def _error_rows(chunk: Sequence[Mapping[str, Any]], message: str) -> list[dict[str, Any]]:
    return [{**o, "error": message} for o in chunk]


def _submit(executor: Executor, base: Design, chunk: Sequence[Mapping[str, Any]],
            metrics: Sequence[str]) -> Future[list[dict[str, Any]]] | str:
    """The task's future, or why the executor would not take it (a broken or shut-down
    pool)."""
    try:
        return executor.submit(run_batch, base, list(chunk), tuple(metrics), 1)
    except Exception as exc:
        return _failed(exc)


def _task_rows(fut: Future[list[dict[str, Any]]], size: int) -> list[dict[str, Any]]:
    """A finished task's rows, checked: a task that returns the wrong number of rows lost
    some (an error, so that it is retried), not a shorter table."""
    rows = fut.result()
    if not isinstance(rows, list) or len(rows) != size:
        got = len(rows) if isinstance(rows, list) else type(rows).__name__
        raise RuntimeError(f"the task returned {got} rows for {size} designs")
    return rows


def _run_executor(executor: Executor, base: Design, overrides: Sequence[Mapping[str, Any]],
                  metrics: Sequence[str], bar: Any) -> list[dict[str, Any]]:
    """The sweep on an executor, in tasks of about TASK_SECONDS. A task that fails (or whose
    worker is lost) is submitted once more; if it fails again its designs become error rows.
    Ctrl-C cancels the tasks not yet started."""
    size = _task_size(base, len(overrides), _executor_workers(executor))
    chunks = [overrides[k:k + size] for k in range(0, len(overrides), size)]
    done: dict[int, list[dict[str, Any]]] = {}
    futures: dict[Future[list[dict[str, Any]]], tuple[int, int]] = {}

    def start(k: int, attempt: int, before: str = "") -> None:
        fut = _submit(executor, base, chunks[k], metrics)
        if isinstance(fut, str):
            done[k] = _error_rows(chunks[k], f"task failed: {before}{fut}")
            bar.update(len(chunks[k]))
        else:
            futures[fut] = (k, attempt)

    try:
        for k in range(len(chunks)):
            start(k, 0)
        while futures:
            finished, _ = wait(list(futures), return_when=FIRST_COMPLETED)
            for fut in finished:
                k, attempt = futures.pop(fut)
                try:
                    done[k] = _task_rows(fut, len(chunks[k]))
                except Exception as exc:
                    if attempt == 0:
                        start(k, 1, before=f"{_failed(exc)}; retried: ")
                        continue
                    done[k] = _error_rows(chunks[k], f"task failed twice: {_failed(exc)}")
                bar.update(len(chunks[k]))
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return [row for k in range(len(chunks)) for row in done[k]]


def _metric_names(metrics: Any) -> tuple[str, ...]:
    """The metrics asked for, the pre-unit names mapped to the new ones (deprecated)."""
    names = _items(metrics, f"metrics must be a sequence of metric names, got {metrics!r}: "
                            f"allowed {', '.join(METRICS)}")
    unknown = [m for m in names if not isinstance(m, str) or (m not in METRICS
                                                              and m not in RENAMED)]
    if unknown:
        raise InputError(f"unknown metrics {unknown}: allowed {', '.join(METRICS)}")
    old = [m for m in names if m in RENAMED]
    if old:
        warnings.warn(f"sweep metric names without units are deprecated and will be removed "
                      f"in the next release: use {', '.join(RENAMED[m] for m in old)} "
                      f"(the columns carry the new names)", DeprecationWarning, stacklevel=3)
    return tuple(dict.fromkeys(RENAMED.get(m, m) for m in names))


def sweep(
    base: Design,
    grid: Mapping[str, Sequence[Any]] | None = None,
    designs: Sequence[Mapping[str, Any]] | None = None,
    metrics: Sequence[str] = METRICS,
    executor: Executor | None = None,
    n_threads: int | None = None,
    progress: bool = True,
    body: Body | DesignBody | None = OWN_BODY,
) -> pd.DataFrame:
    """Run many designs about ``base`` and tabulate their metrics.

    Parameters
    ----------
    base
        The design every row starts from.
    grid
        Dotted parameter name (``"load"``, ``"attachment"``, ``"screen.curvature"``,
        ``"blade.ei"``, ``"omega"``, and with a body ``"body.support_stiffness"``, ...; see
        :meth:`Design.parameter_names`) to values: the full factorial is run. A base with a
        :class:`wiperrs.Body` runs the blade in motion (the metrics are then of the lip
        tip's displacement; the arm holds the body over the connector at the attachment).
    designs
        Instead of ``grid``: an explicit list of ``{name: value}`` overrides.
    metrics
        Which of :data:`METRICS` to report: the contact force on the heel's, the middle and
        the tip's tenth of the blade (``*_force_N``), the lip pressure at the heel, centre and
        tip (``*_pressure_N_per_m``), the uniformity index ``1 - cv`` of the pressure
        (``pressure_uniformity``, :func:`wiperrs.analysis.uniformity`), the
        dominant frequency of the heel, centre and tip displacements
        (``dominant_frequency_Hz``, :func:`wiperrs.analysis.dominant_frequency` of their mean
        spectrum), heel/centre/tip peak-to-peak displacement over the second half of the run
        (``*_p2p_m``), and the heel's settling time (``settling_time_s``): when it stays
        within 5 % of its peak deviation from its mean over the last tenth of the run (NaN
        if it is still outside at the end, i.e. it did not settle). The names without units
        (``heel_p2p``, ...) are accepted for one release, with a DeprecationWarning.
    executor
        Any :class:`concurrent.futures.Executor` (a process pool, or a Dask cluster's
        ``client.get_executor()``): the designs go out in tasks of about a second each. A
        task that fails is retried once; if it fails again its designs get error rows.
        ``None``: batches in the Rust core on this machine, in parallel with rayon.
    n_threads
        Threads of the local batch (``None``: all cores; else 1 to 4 per core). Results are
        bit-identical whatever the thread count or executor.
    progress
        Show a progress bar (tqdm).
    body
        The blade's body in place of the design's own (``None``: the paper's chain on a
        fixed base); left out, the design's (:func:`wiperrs.dynamics.body.with_body`).

    Returns
    -------
    pandas.DataFrame
        One row per design, in grid order: the parameters, the metrics and ``error`` (None
        when the design ran; else the exception's class and message).

    Raises
    ------
    InputError
        A bad grid, design list, metric name, ``n_threads`` or ``base``.
    KeyboardInterrupt
        Ctrl-C: the sweep stops between core batches (about :data:`BATCH_SECONDS` apart) and
        cancels the executor's tasks that have not started.

    Examples
    --------
    >>> import wiperrs
    >>> base = wiperrs.Design.paper_chain().replace("t_end", 0.1)
    >>> df = wiperrs.sweep(base, grid={"load": [10.0, 20.0]}, progress=False)
    >>> df["load"].tolist(), bool(df["error"].isna().all())
    ([10.0, 20.0], True)
    >>> bool((df["heel_force_N"] > 0).all())
    True
    """
    base = with_body(base, body)
    import pandas as pd

    if not isinstance(base, Design):
        raise InputError(f"base must be a wiperrs.Design, got {type(base).__name__}")
    wanted = _metric_names(metrics)
    threads = checks.n_threads(n_threads)
    show = checks.flag("progress", progress)
    if executor is not None and not isinstance(executor, Executor):
        raise InputError(f"executor must be a concurrent.futures.Executor (or None), got "
                         f"{type(executor).__name__}")
    overrides = _expand(base, grid, designs, len(wanted))
    with progress_bar(show, total=len(overrides), desc="sweep", unit="design") as bar:
        if executor is None:
            rows = _run_local(base, overrides, wanted, threads, bar)
        else:
            rows = _run_executor(executor, base, overrides, wanted, bar)
    names = list(dict.fromkeys(k for o in overrides for k in o))
    frame = pd.DataFrame(rows)
    for col in [*names, *wanted]:
        if col not in frame:
            frame[col] = np.nan
    frame["error"] = frame["error"].astype(object).where(frame["error"].notna(), None) \
        if "error" in frame else None
    return frame[[*names, *wanted, "error"]]
