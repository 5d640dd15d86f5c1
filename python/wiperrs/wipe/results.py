"""The results of a whole-wipe run: :class:`WipeRun` (samples in memory or read lazily from
its store), :class:`StrokeStats`, :class:`WipeSpectrum`, and :class:`WipeProgress` (what a
progress callback is given)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .._common.checks import finite, integer_at_least, positive
from .._common.types import FloatArray
from ..errors import InputError
from ..validity import LipEnvelope
from .pattern import WipePattern
from .store import StoredArray, StoreInfo, read_store, store_path

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["StrokeStats", "WipeProgress", "WipeRun", "WipeSpectrum"]


@dataclass(frozen=True)
class WipeProgress:
    """Where a run stands, passed to a ``progress`` callback after each chunk is saved.

    Attributes
    ----------
    t, duration
        Simulated time reached and asked for (s).
    chunk, chunks
        Chunks saved so far (counted from the run's start, a resume included) and in all.
    samples
        Samples saved (``t = 0`` included).
    wall
        Wall time since the call started (s).
    """

    t: float
    duration: float
    chunk: int
    chunks: int
    samples: int
    wall: float

    @property
    def fraction(self) -> float:
        """Share of the simulated duration done, 0 to 1."""
        return self.t / self.duration if self.duration > 0 else 1.0


@dataclass(frozen=True, eq=False)
class StrokeStats:
    """Per-stroke statistics of each recorded node (finished strokes only).

    A stroke runs from one reversal (included) to the next (excluded); ``direction`` is +1 on
    the outward stroke (``omega > 0``) and -1 on the return.

    Attributes
    ----------
    index, t_start, t_end, direction, samples
        Per stroke: its number (0 = the first, from ``t = 0``), reversal times (s), direction
        and sample count.
    mean
        Mean displacement over the stroke (m), shape ``(strokes, nodes)``: the quasi-static
        friction deflection, whose sign follows the wiping direction.
    rms
        RMS of the displacement about the stroke mean (m): the vibration, including the lip's
        flip at the reversal that opens the stroke.
    p2p
        Peak-to-peak displacement over the stroke (m).

    From a store, ``samples``, ``mean``, ``rms`` and ``p2p`` are :class:`StoredArray`
    objects (read on indexing or with ``np.asarray``).
    """

    index: NDArray[np.int64]
    t_start: FloatArray
    t_end: FloatArray
    direction: NDArray[np.int64]
    samples: NDArray[np.int64] | StoredArray
    mean: Samples
    rms: Samples
    p2p: Samples
    s: FloatArray

    def __len__(self) -> int:
        return int(self.index.shape[0])

    def __repr__(self) -> str:
        return (f"StrokeStats({len(self)} strokes x {self.s.size} nodes"
                + (f", {self.t_start[0]:g} to {self.t_end[-1]:g} s)" if len(self) else ")"))

    def plot(self, ax: Axes | None = None, *, quantity: str = "rms",
             nodes: Sequence[int] | None = None) -> Axes:
        """``rms``, ``p2p`` or ``mean`` per stroke (mm) at a few nodes (heel, middle, tip by
        default; indices into the recorded nodes)."""
        import matplotlib.pyplot as plt

        if quantity not in ("rms", "p2p", "mean"):
            raise InputError(f"quantity = {quantity!r} is invalid: allowed 'rms', 'p2p', 'mean'")
        data = getattr(self, quantity)
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5))
        cols = data.shape[1]
        picks = list(nodes) if nodes is not None else sorted({0, cols // 2, cols - 1})
        mid = 0.5 * (np.asarray(self.t_start) + np.asarray(self.t_end))
        for j in picks:
            ax.plot(mid, 1e3 * data[:, j], marker=".", label=f"s = {self.s[j]:.3f} m")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"{quantity} per stroke (mm)")
        ax.legend()
        return ax


@dataclass(frozen=True, eq=False)
class WipeSpectrum:
    """The running Welch spectrum of each recorded node's displacement over the whole run.

    Attributes
    ----------
    frequency
        Frequencies (Hz).
    psd
        Power spectral density (m²/Hz), shape ``(nodes, frequencies)``.
    segments
        Number of segments averaged; ``nperseg`` their length (samples, Hann, 50 % overlap).
    """

    frequency: FloatArray
    psd: FloatArray
    segments: int
    nperseg: int
    s: FloatArray

    def __repr__(self) -> str:
        return (f"WipeSpectrum({self.s.size} nodes x {self.frequency.size} frequencies, "
                f"{self.segments} segments of {self.nperseg} samples, highest above DC "
                f"at {self.peak_frequency:.4g} Hz)")

    @property
    def peak_frequency(self) -> float:
        """Frequency of the highest blade-average PSD above DC (Hz); NaN before a segment."""
        b = self.blade[1:]
        if b.size == 0 or not np.any(np.isfinite(b)):
            return math.nan
        return float(self.frequency[1 + int(np.nanargmax(b))])

    def peak_in(self, f_min: float, f_max: float | None = None) -> float:
        """Frequency of the highest blade-average PSD with ``f_min <= f <= f_max`` (Hz; to
        the Nyquist frequency by default); NaN when the band holds no finite value."""
        top = math.inf if f_max is None else f_max
        band = (self.frequency >= f_min) & (self.frequency <= top)
        b = np.where(band, self.blade, np.nan)
        if not np.any(np.isfinite(b)):
            return math.nan
        return float(self.frequency[int(np.nanargmax(b))])

    @property
    def blade(self) -> FloatArray:
        """The PSD averaged over the recorded nodes (m²/Hz)."""
        return np.asarray(self.psd.mean(axis=0), dtype=np.float64)

    def plot(self, ax: Axes | None = None, *, node: int | None = None) -> Axes:
        """PSD against frequency (log scale); one recorded node, or the blade average."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5))
        y = self.blade if node is None else self.psd[node]
        ax.semilogy(self.frequency[1:], y[1:])
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("PSD of x (m²/Hz)")
        return ax


Samples = FloatArray | StoredArray

#: A WipeRun's summary searches its spectrum's peak above this many times the wipe frequency.
SUMMARY_WIPE_HARMONICS = 5


@dataclass(frozen=True, eq=False)
class WipeRun:
    """A whole-wipe run: samples (in memory, or read lazily from the store), reductions and
    what defined it.

    Attributes
    ----------
    t, theta, omega
        Sample times (s), wipe angle (rad) and speed (rad/s); ``t[0] = 0``.
    x, v
        Displacement and velocity of the recorded nodes (m, m/s), shape
        ``(samples, nodes)``; ``None`` when not kept (``keep_samples=False``,
        ``velocity=False``). With a store they are :class:`StoredArray` objects, read on
        indexing (``run.x[1000:2000, 0]``) or with ``np.asarray(run.x)``.
    body_x, body_v
        With a :class:`wiperrs.Body`: the body's displacement and velocity at the recorded
        nodes (m, m/s), the shape of ``x`` and ``v`` and kept with them (``x - body_x`` is
        the lip tip's travel on the body); ``None`` without a body.
    record, s
        Recorded node indices and their positions from the heel (m).
    strokes
        Per-stroke statistics, or None.
    spectrum
        The running Welch spectrum, or None.
    contact_theta, contact_force
        The contact table over the arc the run used (rad; N, ``(angles, n_nodes)``).
    pattern
        The wipe pattern.
    duration
        The duration asked for (s); ``t_done`` is how far the run got, ``complete`` whether it
        got there.
    store
        The store's path, or None.
    dt, sample_rate, steps_per_sample
        RK4 step (s), output samples per second, steps per sample.
    config
        Everything that defines the run (JSON-able; stored with it, compared on resume).
    warnings
        Where the run leaves its models (:mod:`wiperrs.validity`): the contact table's over
        the arc (each naming its angle) and the lip's over every sample of the whole run so
        far (travel beyond the flip travel, slip reversed too often; the node named), a
        resumed run's included; empty when it stays inside. :func:`wiperrs.simulate_wipe`
        issues them as one :class:`~wiperrs.ValidityWarning`; a store keeps them (the
        envelope in its checkpoint, the contact's in its meta), so :meth:`open` has them
        without reading a sample.
    """

    t: Samples
    theta: Samples
    omega: Samples
    x: Samples | None
    v: Samples | None
    record: NDArray[np.intp]
    s: FloatArray
    strokes: StrokeStats | None
    spectrum: WipeSpectrum | None
    contact_theta: FloatArray
    contact_force: FloatArray
    pattern: WipePattern
    duration: float
    t_done: float
    complete: bool
    store: Path | None
    dt: float
    sample_rate: float
    config: dict[str, Any]
    steps_per_sample: int = 1
    body_x: Samples | None = None
    body_v: Samples | None = None
    warnings: tuple[str, ...] = ()

    @classmethod
    def open(cls, store: str | os.PathLike[str]) -> WipeRun:
        """Open a run from its store (complete, interrupted or still to be resumed); the
        store is checked (head, checkpoint, chunk headers) and its samples read lazily.

        Raises
        ------
        StoreError
            Not a wiperrs store, or damaged (the message names the file and what is wrong).
        """
        path = store_path(store)
        info = read_store(path)
        cfg = info.config
        ck = info.checkpoint
        layout = info.meta["layout"]
        n = int(ck["samples"])
        pattern = pattern_from(cfg["pattern"])
        s = np.asarray(info.arrays["s"], dtype=np.float64)
        strokes = None
        if cfg["stroke_stats"]:
            strokes = stroke_stats_from(
                pattern, int(ck["strokes"]), s,
                {k: StoredArray(info, f"strokes.{k}") for k in ("samples", "mean", "rms",
                                                                 "p2p")})
        return cls(
            t=StoredArray(info, "t"),
            theta=StoredArray(info, "theta"),
            omega=StoredArray(info, "omega"),
            x=StoredArray(info, "x") if "x" in layout else None,
            v=StoredArray(info, "v") if "v" in layout else None,
            record=np.asarray(info.arrays["record"], dtype=np.intp),
            s=s,
            strokes=strokes,
            spectrum=spectrum_from(info.state, cfg, s),
            contact_theta=np.asarray(info.arrays["contact_theta"]),
            contact_force=np.asarray(info.arrays["contact_force"]),
            pattern=pattern,
            duration=float(ck["duration"]),
            t_done=(n - 1) / cfg["sample_rate"] if n else 0.0,
            complete=bool(ck["complete"]),
            store=path,
            dt=cfg["dt"],
            sample_rate=cfg["sample_rate"],
            config=cfg,
            steps_per_sample=int(info.meta["steps_per_sample"]),
            body_x=StoredArray(info, "body_x") if "body_x" in layout else None,
            body_v=StoredArray(info, "body_v") if "body_v" in layout else None,
            warnings=stored_warnings(info, s.size),
        )

    @property
    def samples(self) -> int:
        """Number of samples (``t = 0`` included)."""
        return len(self.t)

    @property
    def time(self) -> FloatArray:
        """The sample times (s) computed as the core computes them (``k dt`` with ``k`` the
        step index), without reading the store: equal to ``t`` bit for bit."""
        k = np.arange(self.samples, dtype=np.float64) * float(self.steps_per_sample)
        return np.asarray(k * self.dt, dtype=np.float64)

    def __repr__(self) -> str:
        where = f"store={str(self.store)!r}" if self.store is not None else "in memory"
        shape = "no samples kept" if self.x is None else f"x {self.x.shape[0]} x {self.x.shape[1]}"
        parts = [f"{self.samples} samples ({shape}) over {self.t_done:g} of {self.duration:g} s",
                 "complete" if self.complete else "incomplete",
                 f"dt={self.dt:g} s, {self.sample_rate:g} samples/s", where]
        if self.strokes is not None:
            parts.append(f"{len(self.strokes)} strokes")
        if self.spectrum is not None:
            parts.append(self._spectrum_text(self.spectrum))
        if self.warnings:
            parts.append(f"{len(self.warnings)} validity warning(s): see .warnings")
        return "WipeRun(" + ", ".join(parts) + ")"

    def _spectrum_text(self, spectrum: WipeSpectrum) -> str:
        """The spectrum's peak above the wipe's own motion, with the band searched: below it
        the displacement follows the wipe (its frequency and first harmonics), which would
        hide the lip's modes."""
        f_min = max(SUMMARY_WIPE_HARMONICS * self.pattern.frequency,
                    2 * float(spectrum.frequency[1]) if spectrum.frequency.size > 1 else 0.0)
        f_top = float(spectrum.frequency[-1]) if spectrum.frequency.size else 0.0
        return (f"spectrum peak {spectrum.peak_in(f_min):.4g} Hz in {f_min:.3g} to "
                f"{f_top:.4g} Hz (above {SUMMARY_WIPE_HARMONICS} x the wipe frequency; "
                f"{spectrum.segments} segments)")

    def to_xarray(self) -> Any:
        """The run as an :class:`xarray.Dataset`: ``x``, ``v`` (m, m/s) over ``(time,
        node)``, ``theta``, ``omega`` over ``time``, the stroke table over ``stroke``, the
        spectrum over ``(node, frequency)`` and the contact table; coordinates ``time`` (s),
        ``node`` (index from the heel) and ``s`` (m along the blade); units in each
        variable's attributes and the run's definition (JSON) in ``attrs["config"]``.

        From a store the sample arrays are Dask arrays reading the store lazily (one Dask
        chunk per stored chunk), so even hours of wiping open at once; ``.to_netcdf(...)``
        writes the whole run (e.g. ``engine="scipy"``)."""
        from .xr import run_dataset

        return run_dataset(self)

    def to_netcdf(self, path: str | os.PathLike[str]) -> Path:
        """Write the run to a netCDF-4 file (through h5netcdf), chunked along time (1000
        samples) and gzip-compressed; returns the path.

        The dataset is :meth:`to_xarray`'s, with units on every variable and as attributes
        the run's definition (``config``, JSON), its blade, lip, friction and run values as
        TOML tables (``design_toml``) and its validity warnings (``warnings``, a JSON
        list). From a store it streams, chunk by chunk: the run is never in memory whole.
        Any netCDF reader opens it (``xarray.open_dataset(path)``), wiperrs not needed."""
        from .export import to_netcdf

        return to_netcdf(self, path)

    def to_zarr(self, path: str | os.PathLike[str]) -> Path:
        """Write the run to a Zarr store (a folder), chunked along time and compressed,
        streaming as :meth:`to_netcdf` does, with the same attributes; returns the path.
        Needs ``zarr`` (``pip install 'wiperrs[zarr]'``)."""
        from .export import to_zarr

        return to_zarr(self, path)

    @property
    def reversals(self) -> FloatArray:
        """Reversal times (s) within the run."""
        return self.pattern.reversals(self.t_done)

    def _window(self, t_start: float | None, t_end: float | None) -> tuple[int, int]:
        n = self.samples
        fs = self.sample_rate
        i0 = 0 if t_start is None else max(0, math.ceil(finite("t_start", t_start) * fs - 1e-9))
        i1 = n if t_end is None else min(n, math.floor(finite("t_end", t_end) * fs + 1e-9) + 1)
        if i1 - i0 < 2:
            raise InputError(
                f"the window [{t_start}, {t_end}] s holds {max(i1 - i0, 0)} samples of the run "
                f"(0 to {self.t_done} s): need at least 2"
            )
        return i0, i1

    def spectrogram(
        self,
        node: int | None = None,
        *,
        t_start: float | None = None,
        t_end: float | None = None,
        nperseg: int = 256,
        noverlap: int | None = None,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Spectrogram of the lip displacement: ``(frequency (Hz), time (s), PSD (m²/Hz))``.

        ``node`` indexes the recorded nodes (None: the PSD averaged over them). Only the
        window ``[t_start, t_end]`` is read from the store. Each segment is detrended
        linearly (the quasi-static deflection is not vibration).
        """
        from scipy.signal import spectrogram as _spectrogram

        if self.x is None:
            raise InputError("the run kept no samples (keep_samples=False): no spectrogram")
        nper = integer_at_least("nperseg", nperseg, 8)
        i0, i1 = self._window(t_start, t_end)
        if i1 - i0 < nper:
            raise InputError(f"nperseg = {nper} is longer than the window ({i1 - i0} samples)")
        if node is None:
            data = np.asarray(self.x[i0:i1])
        else:
            j = integer_at_least("node", node, 0)
            if j >= self.record.size:
                raise InputError(
                    f"node = {j} is out of range: allowed 0 to {self.record.size - 1} "
                    "(an index into the recorded nodes)"
                )
            data = np.asarray(self.x[i0:i1, j])[:, None]
        f, tt, sxx = _spectrogram(data, fs=self.sample_rate, window="hann", nperseg=nper,
                                  noverlap=noverlap, detrend="linear", axis=0)
        # sxx: (freq, nodes, times)
        psd = np.asarray(sxx.mean(axis=1), dtype=np.float64)
        return (np.asarray(f, dtype=np.float64),
                np.asarray(tt + i0 / self.sample_rate, dtype=np.float64), psd)

    def plot_spectrogram(
        self,
        ax: Axes | None = None,
        node: int | None = None,
        *,
        t_start: float | None = None,
        t_end: float | None = None,
        nperseg: int = 256,
        f_max: float | None = None,
    ) -> Axes:
        """The spectrogram (dB) over the cycle, reversals marked (dashed lines; ``out`` /
        ``in`` at the outer and inner ends of the arc)."""
        import matplotlib.pyplot as plt
        from matplotlib.patheffects import withStroke  # white labels readable off the mesh

        f, tt, psd = self.spectrogram(node, t_start=t_start, t_end=t_end, nperseg=nperseg)
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4))
        db = 10.0 * np.log10(np.maximum(psd, np.finfo(float).tiny))
        top = db.max()
        mesh = ax.pcolormesh(tt, f, db, shading="nearest", cmap="viridis",
                             vmin=top - 80.0, vmax=top)
        ax.figure.colorbar(mesh, ax=ax, label="PSD of x (dB re 1 m²/Hz)", pad=0.01)
        lo = tt[0] - 0.5 * nperseg / self.sample_rate
        hi = tt[-1] + 0.5 * nperseg / self.sample_rate
        half = self.pattern.outer_reversal_phase
        for tr in self.pattern.reversals(hi, t_start=max(lo, 0.0)):
            outer = abs(math.fmod(tr, self.pattern.period) - half) < 1e-9
            ax.axvline(tr, color="w", ls="--", lw=0.8)
            # At the window's ends the label leans inwards, not cut in half by the edge.
            edge = 0.02 * (hi - lo)
            align = "left" if tr - lo < edge else "right" if hi - tr < edge else "center"
            ax.text(tr, f[-1] if f_max is None else f_max, "out" if outer else "in",
                    color="w", ha=align, va="top", fontsize=8,
                    path_effects=[withStroke(linewidth=2, foreground="k")])
        if f_max is not None:
            ax.set_ylim(0.0, positive("f_max", f_max))
        ax.set_xlabel("time (s)")
        ax.set_ylabel("frequency (Hz)")
        which = "blade average" if node is None else f"s = {self.s[node]:.3f} m"
        ax.set_title(f"lip vibration over the wipe ({which})")
        return ax


def stored_warnings(info: StoreInfo, columns: int) -> tuple[str, ...]:
    """A stored run's validity warnings: the contact's (its meta) and the lip envelope's
    (its checkpoint; none in a store written before wiperrs kept it)."""
    record = np.asarray(info.arrays["record"], dtype=np.intp)
    envelope = LipEnvelope.from_state(info.state, columns)
    return (*info.meta.get("contact_warnings", ()), *envelope.messages(record))


def pattern_from(desc: dict[str, Any]) -> WipePattern:
    """The pattern a run's config describes."""
    motion = desc["motion"]
    return WipePattern(desc["arc"], desc["cycles_per_minute"],
                       motion if motion == "sinusoidal" else np.asarray(motion),
                       start=desc["start"])


def stroke_times(pattern: WipePattern, k: int) -> tuple[FloatArray, FloatArray,
                                                        NDArray[np.int64]]:
    """``t_start``, ``t_end`` (s) and direction of strokes ``0..k-1``, computed as the core
    computes them (bit for bit)."""
    idx = np.arange(k + 1, dtype=np.int64)
    base = (idx // 2).astype(np.float64) * pattern.period
    start = np.where(idx % 2 == 1, base + pattern.outer_reversal_phase, base)
    return start[:-1], start[1:], np.where(idx[:-1] % 2 == 0, 1, -1).astype(np.int64)


def stroke_stats_from(pattern: WipePattern, k: int, s: FloatArray,
                      tables: dict[str, Any]) -> StrokeStats:
    """Stroke statistics of ``k`` strokes from their per-node tables."""
    t0, t1, direction = stroke_times(pattern, k)
    return StrokeStats(index=np.arange(k, dtype=np.int64), t_start=t0, t_end=t1,
                       direction=direction, samples=tables["samples"], mean=tables["mean"],
                       rms=tables["rms"], p2p=tables["p2p"], s=s)


def spectrum_from(state: dict[str, Any], cfg: dict[str, Any], s: FloatArray,
                  ) -> WipeSpectrum | None:
    """The spectrum from the reducer's state (None when the run keeps none)."""
    nper = int(cfg["spectrum"])
    if not nper:
        return None
    freq = np.asarray(np.fft.rfftfreq(nper, 1.0 / cfg["sample_rate"]), dtype=np.float64)
    if "welch.psd_sum" not in state:  # before the first chunk
        psd, segments = np.full((s.size, freq.size), np.nan), 0
    else:
        segments = int(state["welch.counters"][1])
        total = np.asarray(state["welch.psd_sum"], dtype=np.float64).reshape(s.size, freq.size)
        psd = total / segments if segments else np.full_like(total, np.nan)
    return WipeSpectrum(frequency=freq, psd=psd, segments=segments, nperseg=nper, s=s)
