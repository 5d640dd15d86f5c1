"""Post-processing of lip histories and contact distributions (pure NumPy/SciPy).

Spectra (:func:`spectrum`, :class:`Spectrum`), spectral peaks (:func:`find_peaks`,
:func:`dominant_frequency`), time-domain metrics (:func:`settling_time`, :func:`peak_to_peak`,
:func:`rms`, :func:`node_metrics`), friction along the blade (:func:`friction_force`,
:func:`uniformity`), crossing points of two contact distributions (:func:`crossings`), the
acceleration of a displacement history (:func:`acceleration`) and the comparison of a measured
spectrum with a simulated one (:func:`compare_spectra`, as the paper compares its model with
accelerometer data).

Conventions: a history is an array of shape ``(samples,)`` or ``(samples, nodes)`` (time along
the first axis); every quantity is in SI units (s, Hz, m, N); options are keyword-only; bad
input raises :class:`wiperrs.errors.InputError` naming the parameter.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._common import checks as v
from ._common.types import FloatArray
from .errors import InputError

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.axes import Axes


def _scipy_signal() -> Any:
    """``scipy.signal``, imported on first use: it is most of the time of ``import wiperrs``
    (2.7 of 3.6 s measured), which every CLI call and worker process pays."""
    from scipy import signal

    return signal


__all__ = [
    "NodeMetrics",
    "Peak",
    "PeakMatch",
    "Spectrum",
    "SpectrumComparison",
    "acceleration",
    "compare_spectra",
    "crossings",
    "dominant_frequency",
    "find_peaks",
    "friction_force",
    "node_metrics",
    "peak_to_peak",
    "rms",
    "settling_time",
    "spectrum",
    "uniformity",
]

Detrend = Literal["linear", "constant", "none"]


# --------------------------------------------------------------------------------------------
# input helpers
# --------------------------------------------------------------------------------------------


def _history(name: str, value: Any, *, min_samples: int = 2) -> FloatArray:
    """A finite float64 array of shape (samples,) or (samples, nodes), read-only copy."""
    arr = v.real_array(name, value)
    if arr.ndim not in (1, 2):
        raise InputError(f"{name} must be 1-D (samples) or 2-D (samples, nodes), got shape "
                         f"{arr.shape}")
    if arr.shape[0] < min_samples:
        raise InputError(f"{name} has {arr.shape[0]} samples, needs at least {min_samples}")
    if arr.ndim == 2 and arr.shape[1] < 1:
        raise InputError(f"{name} has no nodes (shape {arr.shape})")
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        idx = tuple(int(i) for i in bad[0])
        where = idx[0] if arr.ndim == 1 else idx
        raise InputError(f"{name}[{where}] = {arr[idx]} is invalid: allowed finite values")
    arr.setflags(write=False)
    return arr


def _signal1(name: str, value: Any, *, min_samples: int = 1) -> FloatArray:
    arr = v.array1(name, value)
    if arr.shape[0] < min_samples:
        raise InputError(f"{name} has {arr.shape[0]} samples, needs at least {min_samples}")
    return arr


def _time(name: str, value: Any, length: int) -> FloatArray:
    """A strictly increasing finite 1-D time array of the given length."""
    t = v.array1(name, value, length)
    if length >= 2:
        step = np.diff(t)
        bad = np.flatnonzero(step <= 0.0)
        if bad.size:
            i = int(bad[0]) + 1
            raise InputError(f"{name} must be strictly increasing: {name}[{i}] = {t[i]} <= "
                             f"{name}[{i - 1}] = {t[i - 1]}")
    return t


def _unit_scale(*arrays: NDArray[np.float64]) -> float:
    """A power of two ``2^-e`` that brings the largest magnitude in ``arrays`` near 1.

    Sums of squares, means and FFTs of values near 1e300 overflow; of the same values times
    ``2^-e`` they do not, and (binary floating point being scale-invariant under powers of two)
    they round exactly as before, so ordinary inputs give bit-identical results."""
    top = max((float(np.max(np.abs(a))) for a in arrays if a.size), default=0.0)
    if top == 0.0 or not math.isfinite(top):
        return 1.0
    # Capped at 2^1020 for subnormal inputs (2^1074 itself is beyond the float range).
    return math.ldexp(1.0, min(-math.frexp(top)[1], 1020))


def _finite_result(name: str, value: float, what: str) -> float:
    """``value``, or an InputError: the answer is beyond the float range for this input."""
    if not math.isfinite(value):
        raise InputError(f"{name}: {what} is beyond the float range (about 1.8e308) for these "
                         "values; rescale them (e.g. to another unit)")
    return value


def _trapezoid(y: FloatArray, t: FloatArray) -> float:
    return float(0.5 * np.sum((y[1:] + y[:-1]) * np.diff(t)))


def _window_mask(t: FloatArray, t_start: float | None, t_end: float | None) -> NDArray[np.bool_]:
    lo = -math.inf if t_start is None else v.finite("t_start", t_start)
    hi = math.inf if t_end is None else v.finite("t_end", t_end)
    if lo >= hi:
        raise InputError(f"t_start = {lo} is invalid: allowed < t_end = {hi}")
    mask = (t >= lo) & (t <= hi)
    count = int(mask.sum())
    if count < 2:
        raise InputError(f"t_start = {t_start}, t_end = {t_end}: the time window [{lo:g}, "
                         f"{hi:g}] s holds {count} sample(s) of t (t runs from {t[0]:g} to "
                         f"{t[-1]:g} s); it needs at least 2")
    return mask


# --------------------------------------------------------------------------------------------
# spectra
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Peak:
    """One spectral peak.

    Attributes
    ----------
    frequency : float
        Peak frequency [Hz], refined below the bin width by parabolic interpolation of the
        logarithm of the amplitude over the peak bin and its two neighbours.
    amplitude : float
        Interpolated peak amplitude (same unit as the signal).
    prominence : float
        Prominence of the peak bin (:func:`scipy.signal.peak_prominences`).
    index : int
        Index of the peak bin in :attr:`Spectrum.frequency`.
    """

    frequency: float
    amplitude: float
    prominence: float
    index: int

    def __repr__(self) -> str:
        return (f"<wiperrs.analysis.Peak: {self.frequency:.4g} Hz, amplitude "
                f"{self.amplitude:.4g}, prominence {self.prominence:.4g}, bin {self.index}>")


#: Peaks a spectrum's summary lists (most prominent first).
SUMMARY_PEAKS = 3


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A one-sided amplitude spectrum, per node and for the whole blade.

    Build it with :func:`spectrum`. Amplitudes are window-corrected so that a sine of amplitude
    ``A`` whose frequency falls on a bin shows a peak of height ``A`` (between bins the raw bin
    height drops by at most the window's scalloping loss, 15 % for Hann; :func:`find_peaks`
    interpolates it back).

    Attributes
    ----------
    frequency : ndarray, shape (bins,)
        Bin frequencies [Hz], ``0`` to the Nyquist frequency.
    amplitude : ndarray, shape (bins,)
        The whole-blade spectrum: the mean over nodes of the per-node amplitude spectra (the
        spectrum itself for a 1-D history).
    node_amplitude : ndarray, shape (bins, nodes)
        The amplitude spectrum of each node (one column for a 1-D history).
    resolution : float
        Frequency resolution [Hz]: ``sample_rate / samples``, the spacing of the DFT of the
        record (and the reciprocal of its duration). Zero padding (``n_fft``) makes the bins
        finer but not the resolution.
    bin_width : float
        Spacing of :attr:`frequency` [Hz]: ``sample_rate / n_fft``.
    window : str
        The window's name (:func:`scipy.signal.get_window`).
    sample_rate : float
        Sampling rate of the history [Hz].
    samples : int
        Number of samples in the history.
    detrend : str
        What was removed before windowing: ``"linear"``, ``"constant"`` or ``"none"``.
    """

    frequency: FloatArray
    amplitude: FloatArray
    node_amplitude: FloatArray
    resolution: float
    bin_width: float
    window: str
    sample_rate: float
    samples: int
    detrend: str = "linear"

    @property
    def nodes(self) -> int:
        """Number of nodes (columns of :attr:`node_amplitude`)."""
        return int(self.node_amplitude.shape[1])

    @property
    def nyquist(self) -> float:
        """The Nyquist frequency ``sample_rate / 2`` [Hz]."""
        return 0.5 * self.sample_rate

    def peaks(self, **options: Any) -> list[Peak]:
        """Shorthand for :func:`find_peaks(self, **options) <find_peaks>`."""
        return find_peaks(self, **options)

    @property
    def dominant_frequency(self) -> float:
        """The frequency of the highest peak of :attr:`amplitude` [Hz] (NaN if it has none)."""
        return dominant_frequency(self)

    def _summary_rows(self) -> list[tuple[str, str]]:
        """The summary's rows: the grid, then the most prominent peaks."""
        peaks = find_peaks(self, n=SUMMARY_PEAKS)
        shown = ", ".join(f"{p.frequency:.4g} Hz" for p in peaks) or "none"
        return [
            ("frequency (Hz)", f"0 to {self.nyquist:.4g}, bins {self.bin_width:.4g} apart, "
                               f"resolution {self.resolution:.4g}"),
            ("record", f"{self.samples} samples at {self.sample_rate:.4g} Hz, {self.window} "
                       f"window, {self.detrend} detrend"),
            ("largest peaks", shown),
        ]

    def __repr__(self) -> str:
        from ._common import present

        header = (f"<wiperrs.analysis.Spectrum: {self.frequency.size} bins × {self.nodes} "
                  f"node{'s' if self.nodes != 1 else ''}>")
        return present.block(header, self._summary_rows())

    def _repr_html_(self) -> str:
        """The summary as a table, with the peaks' frequency, amplitude and prominence."""
        from html import escape

        rows = "".join(f"<tr><th>{escape(k)}</th><td>{escape(val)}</td></tr>"
                       for k, val in self._summary_rows()[:2])
        peaks = "".join(f"<tr><td>{p.frequency:.4g}</td><td>{p.amplitude:.4g}</td>"
                        f"<td>{p.prominence:.4g}</td></tr>"
                        for p in find_peaks(self, n=SUMMARY_PEAKS))
        return (f"<p><b>wiperrs.analysis.Spectrum</b>: {self.frequency.size} bins × "
                f"{self.nodes} nodes</p><table>{rows}</table><table><tr><th>peak (Hz)</th>"
                f"<th>amplitude</th><th>prominence</th></tr>{peaks}</table>")

    def _band_top(self) -> float:
        """Where the whole-blade spectrum stays below 1 % of its peak for good, times 1.5
        (at most the Nyquist frequency): the useful upper limit of a plot."""
        a = self.amplitude
        if not a.size or a.max() <= 0:
            return self.nyquist
        above = np.flatnonzero(a >= 0.01 * a.max())
        return float(min(self.nyquist, 1.5 * self.frequency[above[-1]]))

    def plot(
        self,
        ax: Axes | None = None,
        *,
        nodes: ArrayLike | None = None,
        log: bool = False,
        label: str | None = None,
        f_max: float | None = None,
        unit: str | None = None,
    ) -> Axes:
        """Plot the whole-blade spectrum (and optionally some nodes' spectra).

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Axes to draw into; a new figure is made if omitted.
        nodes : array_like of int, optional
            Node indices whose spectra are drawn thinly behind the whole-blade one.
        log : bool
            Logarithmic amplitude axis.
        label : str, optional
            Legend label of the whole-blade curve.
        f_max : float, optional
            Upper frequency limit of the plot [Hz]; by default where the spectrum has fallen
            for good below 1 % of its peak (with a margin), not the Nyquist frequency.
        unit : str, optional
            Unit of the analysed signal (``"m"``, ``"m/s²"``), for the amplitude axis.

        Returns
        -------
        matplotlib Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(layout="constrained")
        if nodes is not None:
            for i in np.atleast_1d(np.asarray(nodes, dtype=np.int64)):
                if not 0 <= i < self.nodes:
                    raise InputError(f"nodes contains {i}: allowed 0 .. {self.nodes - 1}")
                ax.plot(self.frequency, self.node_amplitude[:, i], lw=0.6, alpha=0.5,
                        label=f"node {i}")
        ax.plot(self.frequency, self.amplitude, lw=1.2,
                label=label if label is not None else "whole blade")
        if log:
            ax.set_yscale("log")
        ax.set_xlim(0.0, self._band_top() if f_max is None else v.positive("f_max", f_max))
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("amplitude" if unit is None else f"amplitude [{unit}]")
        ax.set_title(f"{self.window} window, resolution {self.resolution:.3g} Hz")
        ax.legend(loc="best", fontsize="small")
        return ax


def spectrum(
    x: ArrayLike,
    *,
    sample_rate: float,
    window: str = "hann",
    detrend: Detrend = "linear",
    n_fft: int | None = None,
) -> Spectrum:
    """One-sided amplitude spectrum of a history, per node and for the whole blade.

    Each node's history is detrended, multiplied by the window and Fourier transformed; the
    magnitude is scaled by ``2 / sum(window)`` (``1 / sum(window)`` at 0 Hz and at the Nyquist
    bin) so that a sine of amplitude ``A`` on a bin gives a peak of height ``A``. The whole-blade
    spectrum is the mean over nodes of the per-node amplitude spectra (the paper's Fourier
    decomposition over the full blade length).

    Parameters
    ----------
    x : array_like, shape (samples,) or (samples, nodes)
        Displacement (or acceleration, or any) history, uniformly sampled, time along axis 0.
    sample_rate : float
        Sampling rate [Hz].
    window : str
        A window name understood by :func:`scipy.signal.get_window` (``"hann"``, ``"hamming"``,
        ``"blackman"``, ``"flattop"``, ``"boxcar"``, ...). Hann by default: it keeps the leakage
        of a sine between bins far below that of the rectangular window.
    detrend : {"linear", "constant", "none"}
        Removed from each node's history before windowing.
    n_fft : int, optional
        FFT length (zero padding) ``>= samples``; the record length by default.

    Returns
    -------
    Spectrum

    Raises
    ------
    InputError
        Non-finite or wrongly shaped ``x``, fewer than 4 samples, a bad ``sample_rate``,
        ``window``, ``detrend`` or ``n_fft``.
    """
    data = _history("x", x, min_samples=4)
    fs = v.positive("sample_rate", sample_rate)
    if detrend not in ("linear", "constant", "none"):
        raise InputError(f"detrend = {detrend!r} is invalid: allowed 'linear', 'constant', "
                         "'none'")
    n = int(data.shape[0])
    nfft = n if n_fft is None else v.integer_at_least("n_fft", n_fft, n)
    nodes = 1 if data.ndim == 1 else int(data.shape[1])
    v.allocation(f"a spectrum of n_fft = {nfft} for {nodes} node(s)", nfft * nodes, 24,
                 "lower n_fft")
    if not isinstance(window, str):
        raise InputError(f"window must be a window name (str), got {window!r}")
    try:
        w = np.asarray(_scipy_signal().get_window(window, n, fftbins=True), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"window = {window!r} is invalid: {exc}") from None
    gain = float(w.sum())
    if not gain > 0.0:
        raise InputError(f"window = {window!r} is invalid: its coherent gain is not positive")

    # Transformed in units of 2^e (exact): detrending and summing values near 1e308 would
    # overflow; the amplitudes are scaled back at the end.
    unit = _unit_scale(data)
    two_d = data.reshape(n, -1) * unit
    if detrend != "none":
        two_d = _detrend(two_d, detrend)
    coeffs = np.fft.rfft(two_d * w[:, None], n=nfft, axis=0)
    amp = np.abs(coeffs) * (2.0 / gain)
    amp[0] *= 0.5
    if nfft % 2 == 0:
        amp[-1] *= 0.5
    with np.errstate(over="ignore"):
        amp /= unit
    _finite_result("x", float(amp.max()), "the spectrum's largest amplitude")
    amp = np.ascontiguousarray(amp, dtype=np.float64)
    freq = np.asarray(np.fft.rfftfreq(nfft, d=1.0 / fs), dtype=np.float64)
    whole = np.ascontiguousarray(amp.mean(axis=1))
    for arr in (freq, amp, whole):
        arr.setflags(write=False)
    return Spectrum(
        frequency=freq,
        amplitude=whole,
        node_amplitude=amp,
        resolution=fs / n,
        bin_width=fs / nfft,
        window=window,
        sample_rate=fs,
        samples=n,
        detrend=detrend,
    )


def _detrend(data: FloatArray, kind: str) -> FloatArray:
    """``data`` (samples, columns) less each column's mean (``"constant"``) or least-squares
    line over the sample index (``"linear"``), as ``scipy.signal.detrend`` but by the closed
    form of the line's slope: one pass instead of a least-squares solve (8 ms, not 180 ms, on
    3000 samples of 308 nodes)."""
    centred = data - data.mean(axis=0)
    if kind == "constant" or data.shape[0] < 2:
        return np.asarray(centred)
    u = np.arange(data.shape[0], dtype=np.float64)
    u -= u.mean()
    slope = (u @ centred) / float(u @ u)
    return np.asarray(centred - np.outer(u, slope))


def _interpolate(y: FloatArray, i: int) -> tuple[float, float]:
    """Sub-bin offset and height of the peak at bin i (log-parabolic, else parabolic)."""
    if i <= 0 or i >= y.shape[0] - 1:
        return 0.0, float(y[i])
    a, b, c = float(y[i - 1]), float(y[i]), float(y[i + 1])
    if a > 0.0 and b > 0.0 and c > 0.0:
        la, lb, lc = math.log(a), math.log(b), math.log(c)
        den = la - 2.0 * lb + lc
        if den < 0.0:
            p = 0.5 * (la - lc) / den
            return p, math.exp(lb - 0.25 * (la - lc) * p)
    den = a - 2.0 * b + c
    if den < 0.0:
        p = 0.5 * (a - c) / den
        return p, b - 0.25 * (a - c) * p
    return 0.0, b


def find_peaks(
    spec: Spectrum,
    *,
    n: int | None = None,
    node: int | None = None,
    min_prominence: float = 0.0,
    relative_prominence: float = 0.05,
    f_min: float = 0.0,
    f_max: float | None = None,
) -> list[Peak]:
    """The peaks of a spectrum, ranked by prominence (most prominent first).

    Peaks are the local maxima found by :func:`scipy.signal.find_peaks` (the 0 Hz and Nyquist
    end bins are never peaks); each peak's frequency and height are refined by parabolic
    interpolation of ``log(amplitude)`` over the peak bin and its neighbours (exact for a
    Gaussian-shaped lobe; within a few percent of a bin for the Hann window's main lobe).

    Parameters
    ----------
    spec : Spectrum
        The spectrum to search.
    n : int, optional
        Keep at most this many peaks (all by default).
    node : int, optional
        Search one node's spectrum instead of the whole-blade spectrum.
    min_prominence : float
        Absolute minimum prominence (signal units).
    relative_prominence : float
        Minimum prominence as a fraction of the highest amplitude in the searched band; the
        larger of the two thresholds applies. The default 0.05 drops the window's side lobes
        (the Hann window's highest is 0.027 of its main lobe), which zero padding shows as
        separate peaks, and low noise.
    f_min, f_max : float, optional
        Search band [Hz] (the whole spectrum by default).

    Returns
    -------
    list of Peak
        Empty when the spectrum has no peak (for instance a signal identically zero).
    """
    if not isinstance(spec, Spectrum):
        raise InputError(f"spec must be a Spectrum, got {type(spec).__name__}")
    if node is None:
        y = spec.amplitude
    else:
        k = v.integer_at_least("node", node, 0)
        if k >= spec.nodes:
            raise InputError(f"node = {k} is invalid: allowed 0 .. {spec.nodes - 1}")
        y = np.ascontiguousarray(spec.node_amplitude[:, k])
    limit = None if n is None else v.integer_at_least("n", n, 1)
    floor_abs = v.non_negative("min_prominence", min_prominence)
    floor_rel = v.non_negative("relative_prominence", relative_prominence)
    lo = v.non_negative("f_min", f_min)
    hi = math.inf if f_max is None else v.positive("f_max", f_max)
    if lo >= hi:
        raise InputError(f"f_min = {lo} is invalid: allowed < f_max = {hi}")
    band = (spec.frequency >= lo) & (spec.frequency <= hi)
    if not band.any():
        return []
    top = float(y[band].max())
    if not top > 0.0:
        return []
    threshold = max(floor_abs, floor_rel * top)
    idx, props = _scipy_signal().find_peaks(y, prominence=threshold)
    proms = np.asarray(props["prominences"], dtype=np.float64)
    keep = band[idx] & (proms > 0.0)
    idx, proms = idx[keep], proms[keep]
    order = np.argsort(-proms, kind="stable")
    if limit is not None:
        order = order[:limit]
    peaks: list[Peak] = []
    for j in order:
        i = int(idx[j])
        offset, height = _interpolate(y, i)
        peaks.append(Peak(frequency=float((i + offset) * spec.bin_width),
                          amplitude=float(height), prominence=float(proms[j]), index=i))
    return peaks


def dominant_frequency(spec: Spectrum, *, node: int | None = None, f_min: float = 0.0,
                       f_max: float | None = None) -> float:
    """Frequency [Hz] of the highest peak (interpolated, see :func:`find_peaks`).

    Returns NaN when the spectrum has no peak (for instance a signal identically zero).
    """
    peaks = find_peaks(spec, node=node, f_min=f_min, f_max=f_max, relative_prominence=0.0)
    if not peaks:
        return math.nan
    return max(peaks, key=lambda p: p.amplitude).frequency


# --------------------------------------------------------------------------------------------
# time-domain metrics
# --------------------------------------------------------------------------------------------


def settling_time(
    t: ArrayLike,
    x: ArrayLike,
    *,
    band: float = 0.05,
    relative: bool = True,
    reference: float | None = None,
) -> float:
    """Time after which a signal stays within ``±band`` of a reference value.

    The reference is ``x[-1]`` (the final value) unless given. With ``relative=True`` (default)
    the band is a fraction of the peak deviation ``max|x - reference|``; otherwise it is an
    absolute half-width in the signal's unit. The settling time is the last instant the signal
    leaves the band, interpolated linearly between the last sample outside and the first one
    inside, measured on the scale of ``t`` (subtract ``t[0]`` for a duration).

    Parameters
    ----------
    t : array_like, shape (samples,)
        Strictly increasing times [s].
    x : array_like, shape (samples,)
        The signal.
    band : float
        Half-width of the band, > 0 (a fraction of the peak deviation when ``relative``).
    relative : bool
        Whether ``band`` is relative to the peak deviation.
    reference : float, optional
        Value to settle to (``x[-1]`` by default).

    Returns
    -------
    float
        The settling time; ``t[0]`` if the signal never leaves the band; NaN if it is still
        outside the band at the last sample (it did not settle within the record).
    """
    xs = _signal1("x", x, min_samples=2)
    ts = _time("t", t, xs.shape[0])
    b = v.positive("band", band)
    relative = v.flag("relative", relative)
    ref = float(xs[-1]) if reference is None else v.finite("reference", reference)
    # Deviations in units of 2^e (exact), so |x - ref| cannot overflow for values near 1e308.
    unit = _unit_scale(xs, np.array([ref]))
    dev = np.abs(xs * unit - ref * unit)
    half = b * float(dev.max()) if relative else b * unit
    outside = np.flatnonzero(dev > half)
    if outside.size == 0:
        return float(ts[0])
    last = int(outside[-1])
    if last == xs.shape[0] - 1:
        return math.nan
    d0, d1 = float(dev[last]), float(dev[last + 1])
    frac = (d0 - half) / (d0 - d1) if d0 != d1 else 1.0
    return float(ts[last] + frac * (ts[last + 1] - ts[last]))


def peak_to_peak(t: ArrayLike, x: ArrayLike, *, t_start: float | None = None,
                 t_end: float | None = None) -> float:
    """Peak-to-peak amplitude ``max(x) - min(x)`` over the samples with ``t_start <= t <= t_end``.

    Parameters
    ----------
    t : array_like, shape (samples,)
        Strictly increasing times [s].
    x : array_like, shape (samples,)
        The signal.
    t_start, t_end : float, optional
        The time window (inclusive; the whole record by default). It must hold >= 2 samples.
    """
    xs = _signal1("x", x, min_samples=2)
    ts = _time("t", t, xs.shape[0])
    sel = xs[_window_mask(ts, t_start, t_end)]
    top, bottom = float(sel.max()), float(sel.min())
    # The difference of two finite values overflows only when they span over 1.8e308.
    with np.errstate(over="ignore"):
        return _finite_result("x", top - bottom, f"the peak-to-peak {top:g} - ({bottom:g})")


def rms(t: ArrayLike, x: ArrayLike, *, t_start: float | None = None, t_end: float | None = None,
        remove_mean: bool = False) -> float:
    """Root mean square of a signal over a time window, time-weighted (trapezoid rule).

    ``sqrt( ∫ x² dt / (t_last - t_first) )`` over the samples with ``t_start <= t <= t_end``;
    for uniform sampling this is the sample RMS with half weight on the two end samples.

    Parameters
    ----------
    t : array_like, shape (samples,)
        Strictly increasing times [s].
    x : array_like, shape (samples,)
        The signal.
    t_start, t_end : float, optional
        The time window (inclusive; the whole record by default). It must hold >= 2 samples.
    remove_mean : bool
        Subtract the window's time-weighted mean first (the RMS of the fluctuation).
    """
    xs = _signal1("x", x, min_samples=2)
    ts = _time("t", t, xs.shape[0])
    remove_mean = v.flag("remove_mean", remove_mean)
    mask = _window_mask(ts, t_start, t_end)
    tt, xx = ts[mask], xs[mask]
    duration = float(tt[-1] - tt[0])
    unit = _unit_scale(xx)  # squares of 1e300 overflow; of 2^-e times them they do not
    xx = xx * unit
    if remove_mean:
        xx = xx - _trapezoid(xx, tt) / duration
    return math.sqrt(max(_trapezoid(xx * xx, tt) / duration, 0.0)) / unit


@dataclass(frozen=True, eq=False)
class NodeMetrics:
    """Time-domain metrics of every node of a history (see :func:`node_metrics`).

    Attributes
    ----------
    rms : ndarray, shape (nodes,)
        RMS over the window (:func:`rms`).
    peak_to_peak : ndarray, shape (nodes,)
        Peak-to-peak amplitude over the window (:func:`peak_to_peak`).
    settling_time : ndarray, shape (nodes,)
        Settling time of each node over the whole record (:func:`settling_time`; NaN where a
        node did not settle).
    """

    rms: FloatArray
    peak_to_peak: FloatArray
    settling_time: FloatArray


def node_metrics(
    t: ArrayLike,
    x: ArrayLike,
    *,
    t_start: float | None = None,
    t_end: float | None = None,
    band: float = 0.05,
    relative: bool = True,
    remove_mean: bool = False,
) -> NodeMetrics:
    """RMS, peak-to-peak and settling time of each node of a ``(samples, nodes)`` history.

    The options are those of :func:`rms`, :func:`peak_to_peak` (``t_start``, ``t_end``,
    ``remove_mean``) and :func:`settling_time` (``band``, ``relative``; the reference is each
    node's final value). A 1-D history is treated as one node.
    """
    data = _history("x", x, min_samples=2)
    ts = _time("t", t, data.shape[0])
    cols = data.reshape(data.shape[0], -1)
    r = np.array([rms(ts, cols[:, j], t_start=t_start, t_end=t_end, remove_mean=remove_mean)
                  for j in range(cols.shape[1])])
    p = np.array([peak_to_peak(ts, cols[:, j], t_start=t_start, t_end=t_end)
                  for j in range(cols.shape[1])])
    s = np.array([settling_time(ts, cols[:, j], band=band, relative=relative)
                  for j in range(cols.shape[1])])
    for arr in (r, p, s):
        arr.setflags(write=False)
    return NodeMetrics(rms=r, peak_to_peak=p, settling_time=s)


# --------------------------------------------------------------------------------------------
# friction and distributions along the blade
# --------------------------------------------------------------------------------------------


@runtime_checkable
class HasMu(Protocol):
    """Anything with a vectorised ``mu(v)`` method (for instance :class:`wiperrs.Stribeck`)."""

    def mu(self, v: Any, /) -> Any:  # pragma: no cover - protocol
        """Friction coefficient at slip velocity ``v`` [m/s]."""


def friction_force(
    mu: Callable[[FloatArray], Any] | HasMu,
    slip_velocity: ArrayLike,
    normal_force: ArrayLike,
) -> FloatArray:
    """Friction force per node, ``mu(slip_velocity) * normal_force`` [N].

    Parameters
    ----------
    mu : callable or friction law
        A vectorised callable ``mu(v) -> array``, or an object with a ``mu(v)`` method.
    slip_velocity : array_like, shape (nodes,) or (samples, nodes)
        Slip velocities [m/s] (for the model, ``V_i - x_i'``).
    normal_force : array_like, shape (nodes,)
        Nodal normal (contact) forces [N], broadcast against ``slip_velocity``.

    Returns
    -------
    ndarray
        The friction forces, the broadcast shape of the two arrays.
    """
    law: Callable[[FloatArray], Any]
    if callable(mu):
        law = mu
    elif isinstance(mu, HasMu):
        law = mu.mu
    else:
        raise InputError(f"mu must be a callable mu(v) or an object with a mu(v) method, got "
                         f"{type(mu).__name__}")
    slip = _history("slip_velocity", slip_velocity, min_samples=1)
    force = v.array1("normal_force", normal_force)
    if slip.shape[-1] != force.shape[0]:
        raise InputError(f"normal_force has length {force.shape[0]}, expected "
                         f"{slip.shape[-1]} (the last axis of slip_velocity)")
    try:
        coeff = np.asarray(law(np.array(slip)), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"mu could not be evaluated on slip_velocity: {exc}") from None
    if coeff.shape != slip.shape:
        raise InputError(f"mu(slip_velocity) has shape {coeff.shape}, expected {slip.shape} "
                         "(mu must be vectorised)")
    if not np.all(np.isfinite(coeff)):
        raise InputError("mu(slip_velocity) returned non-finite values")
    with np.errstate(over="ignore"):
        out = np.ascontiguousarray(coeff * force)
    _finite_result("normal_force", float(np.max(np.abs(out), initial=0.0)),
                   "the friction force mu * normal_force")
    out.setflags(write=False)
    return out


def uniformity(values: ArrayLike, *, method: Literal["cv", "minmax"] = "cv") -> float:
    """A uniformity index of a distribution along the blade (1 = perfectly uniform).

    ``method="cv"`` (default): ``1 - std(values) / |mean(values)|``, one minus the coefficient
    of variation (population standard deviation); 1 for a constant distribution, 0 when the
    scatter equals the mean, negative for still less uniform ones.
    ``method="minmax"``: ``min(values) / max(values)``; in [0, 1] for non-negative values,
    0 as soon as one node carries nothing (a lifted end).

    Parameters
    ----------
    values : array_like, shape (nodes,)
        The distribution (for instance nodal contact or friction forces [N]), finite.
    method : {"cv", "minmax"}
        Which index.

    Raises
    ------
    InputError
        Empty or non-finite ``values`` (naming the first bad index), a zero mean (``"cv"``), a
        non-positive maximum (``"minmax"``), or an unknown method.
    """
    arr = _signal1("values", values, min_samples=1)
    if method == "cv":
        # Scale-free: computed on 2^-e times the values (exact), whose mean and squares do
        # not overflow even for values near 1e308.
        arr = arr * _unit_scale(arr)
        mean = float(arr.mean())
        if mean == 0.0:
            raise InputError("values has zero mean: the 'cv' uniformity index is undefined")
        return 1.0 - float(arr.std()) / abs(mean)
    if method == "minmax":
        top = float(arr.max())
        if top <= 0.0:
            raise InputError(f"max(values) = {top} is invalid for the 'minmax' uniformity "
                             "index: allowed > 0")
        return float(arr.min()) / top
    raise InputError(f"method = {method!r} is invalid: allowed 'cv', 'minmax'")


def crossings(s: ArrayLike, a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Positions where two distributions cross (``a - b`` changes sign), linearly interpolated.

    A run of exact equality between samples of opposite sign counts as one crossing at the
    middle of the run; touching without a sign change (or equality at the ends) does not.

    Parameters
    ----------
    s : array_like, shape (nodes,)
        Strictly increasing positions along the blade [m].
    a, b : array_like, shape (nodes,)
        The two distributions (for instance nodal contact forces for two screen curvatures).

    Returns
    -------
    ndarray
        The crossing positions, increasing (empty if none).
    """
    aa = _signal1("a", a, min_samples=2)
    bb = v.array1("b", b, aa.shape[0])
    ss = _time("s", s, aa.shape[0])
    unit = _unit_scale(aa, bb)  # a - b of values near 1e308 would overflow; the scaled not
    d = aa * unit - bb * unit
    out: list[float] = []
    nz = np.flatnonzero(d != 0.0)
    for k in range(nz.shape[0] - 1):
        i, j = int(nz[k]), int(nz[k + 1])
        if np.sign(d[i]) == np.sign(d[j]):
            continue
        if j == i + 1:
            out.append(float(ss[i] - d[i] * (ss[j] - ss[i]) / (d[j] - d[i])))
        else:  # exact zeros on samples i+1 .. j-1
            out.append(float(0.5 * (ss[i + 1] + ss[j - 1])))
    res = np.array(out, dtype=np.float64)
    res.setflags(write=False)
    return res


# --------------------------------------------------------------------------------------------
# acceleration of a displacement history
# --------------------------------------------------------------------------------------------


def _second_derivative(data: FloatArray, fs: float, method: str) -> FloatArray:
    """The scheme of :func:`acceleration` on a validated history."""
    dt2 = (1.0 / fs) ** 2
    if method == "difference":
        out = np.empty_like(data)
        out[1:-1] = (data[2:] - 2.0 * data[1:-1] + data[:-2]) / dt2
        out[0] = (2.0 * data[0] - 5.0 * data[1] + 4.0 * data[2] - data[3]) / dt2
        out[-1] = (2.0 * data[-1] - 5.0 * data[-2] + 4.0 * data[-3] - data[-4]) / dt2
        return out
    n = data.shape[0]
    coeffs = np.fft.rfft(data, axis=0)
    omega = 2.0 * np.pi * np.fft.rfftfreq(n, d=1.0 / fs)
    gain = -(omega**2)
    if n % 2 == 0:
        gain[-1] = 0.0
    shape = (-1,) + (1,) * (data.ndim - 1)
    return np.asarray(np.fft.irfft(coeffs * gain.reshape(shape), n=n, axis=0), dtype=np.float64)


def acceleration(
    x: ArrayLike,
    *,
    sample_rate: float,
    method: Literal["difference", "spectral"] = "difference",
) -> FloatArray:
    """Second time derivative of a uniformly sampled displacement history.

    ``method="difference"`` (default): second-order central differences
    ``(x[i+1] - 2 x[i] + x[i-1]) / dt²`` inside, second-order one-sided four-point formulas at
    the two ends; error ``O(dt²)`` (relative ``(ω dt)² / 12`` for a sine of angular frequency
    ``ω``), for any record.
    ``method="spectral"``: multiply the FFT by ``-(2π f)²`` and transform back; exact to round-off
    for a record that is periodic over its length (a whole number of periods), but it rings at
    the ends of a non-periodic one (the Nyquist bin is dropped for even lengths).

    Parameters
    ----------
    x : array_like, shape (samples,) or (samples, nodes)
        Displacement [m] (time along axis 0).
    sample_rate : float
        Sampling rate [Hz].
    method : {"difference", "spectral"}
        Differentiation scheme.

    Returns
    -------
    ndarray, same shape as ``x``
        Acceleration [m/s²].
    """
    data = _history("x", x, min_samples=4)
    # 1/dt^2 must be a float: sample rates from 1e-150 to 1e150 Hz.
    fs = v.in_range("sample_rate", sample_rate, 1e-150, 1e150, "Hz")
    if method not in ("difference", "spectral"):
        raise InputError(f"method = {method!r} is invalid: allowed 'difference', 'spectral'")
    # Differentiated in units of 2^e (exact, the scheme being linear), scaled back at the end
    # with overflow reported below rather than as a NumPy warning and an inf.
    unit = _unit_scale(data)
    with np.errstate(over="ignore", invalid="ignore"):
        out = _second_derivative(data * unit, fs, method) / unit
    out = np.ascontiguousarray(out, dtype=np.float64)
    _finite_result("x", float(np.max(np.abs(out))),
                   f"the acceleration at sample_rate = {fs:g} Hz")
    out.setflags(write=False)
    return out


# --------------------------------------------------------------------------------------------
# measured against simulated spectra
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PeakMatch:
    """A measured peak paired with a simulated one (see :func:`compare_spectra`).

    Attributes
    ----------
    measured, simulated : Peak
        The two peaks.
    error : float
        ``simulated.frequency - measured.frequency`` [Hz].
    tolerance : float
        The tolerance this pair was matched under [Hz].
    weight : float
        The pair's share of the score (half the sum of the two peaks' normalised amplitudes).
    """

    measured: Peak
    simulated: Peak
    error: float
    tolerance: float
    weight: float

    @property
    def relative_error(self) -> float:
        """``error / measured.frequency``."""
        return self.error / self.measured.frequency if self.measured.frequency else math.nan


@dataclass(frozen=True, eq=False)
class SpectrumComparison:
    """How well a simulated spectrum's dominant peaks align with a measured one's.

    Attributes
    ----------
    measured, simulated : Spectrum
        The two spectra.
    measured_peaks, simulated_peaks : list of Peak
        The dominant peaks compared (at most ``n_peaks`` of each, ranked by prominence).
    matches : list of PeakMatch
        One-to-one pairs within tolerance, in increasing frequency error.
    score : float
        Alignment score in [0, 1] (see :func:`compare_spectra`).
    dominant_error : float
        Dominant frequency of the simulated spectrum minus that of the measured one [Hz] (NaN
        if either has no peak).
    """

    measured: Spectrum
    simulated: Spectrum
    measured_peaks: list[Peak]
    simulated_peaks: list[Peak]
    matches: list[PeakMatch]
    score: float
    dominant_error: float
    f_max: float | None = field(default=None)

    @property
    def unmatched_measured(self) -> list[Peak]:
        """Measured peaks with no simulated peak within tolerance."""
        used = {id(m.measured) for m in self.matches}
        return [p for p in self.measured_peaks if id(p) not in used]

    @property
    def unmatched_simulated(self) -> list[Peak]:
        """Simulated peaks with no measured peak within tolerance."""
        used = {id(m.simulated) for m in self.matches}
        return [p for p in self.simulated_peaks if id(p) not in used]

    def plot(self, ax: Axes | None = None, *, normalize: bool = True) -> Axes:
        """Both spectra on one axes, the compared peaks marked and matched pairs joined.

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Axes to draw into; a new figure is made if omitted.
        normalize : bool
            Scale each spectrum by its own maximum (measured and simulated amplitudes often
            differ in unit or level; the comparison is about frequencies).
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        scales = []
        for spec, name, marker in ((self.measured, "measured", "o"),
                                   (self.simulated, "simulated", "s")):
            top = float(spec.amplitude.max()) if normalize else 1.0
            scale = 1.0 / top if top > 0.0 else 1.0
            scales.append(scale)
            (line,) = ax.plot(spec.frequency, spec.amplitude * scale, lw=1.0, label=name)
            peaks = self.measured_peaks if name == "measured" else self.simulated_peaks
            ax.plot([p.frequency for p in peaks], [p.amplitude * scale for p in peaks], marker,
                    color=line.get_color(), mfc="none", ls="none")
        for m in self.matches:
            ax.plot([m.measured.frequency, m.simulated.frequency],
                    [m.measured.amplitude * scales[0], m.simulated.amplitude * scales[1]],
                    color="0.4", lw=0.8, ls=":")
        ax.set_xlim(0.0, self.f_max if self.f_max is not None
                    else min(self.measured.nyquist, self.simulated.nyquist))
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("amplitude (normalised)" if normalize else "amplitude")
        ax.set_title(f"peak alignment score {self.score:.2f}, {len(self.matches)} of "
                     f"{len(self.measured_peaks)} measured peaks matched")
        ax.legend(loc="best", fontsize="small")
        return ax


def compare_spectra(
    measured: Spectrum,
    simulated: Spectrum,
    *,
    n_peaks: int = 5,
    tolerance: float | None = None,
    relative_tolerance: float = 0.05,
    f_min: float = 0.0,
    f_max: float | None = None,
) -> SpectrumComparison:
    """Score how well the dominant peaks of a simulated spectrum align with a measured one's.

    The ``n_peaks`` most prominent peaks of each spectrum (in ``[f_min, f_max]``) are compared.
    Each peak gets a weight, its amplitude over the sum of its own spectrum's compared peak
    amplitudes (so the weights of each side sum to 1; a unit mismatch between measured and
    simulated amplitudes does not matter). Pairs are matched one-to-one, greedily in increasing
    ``|Δf|``, while ``|Δf| <= tol``, where ``tol`` is ``tolerance`` [Hz] if given, else
    ``max(relative_tolerance * f_measured, 2 * coarser resolution)``. The score is

        ``score = Σ_pairs ½ (w_measured + w_simulated) (1 - |Δf| / tol)``

    in [0, 1]: 1 when every compared peak of each spectrum has a partner at the same frequency,
    lowered by frequency errors, by unmatched peaks on either side and more so the larger they
    are; 0 when no peak is matched (or either spectrum has no peak).

    Parameters
    ----------
    measured, simulated : Spectrum
        For instance :func:`spectrum` of an accelerometer record
        (:func:`wiperrs.io.read_accelerometer`) and of the simulated lip acceleration
        (:func:`acceleration` of the displacement history).
    n_peaks : int
        How many of each spectrum's most prominent peaks to compare.
    tolerance : float, optional
        Absolute matching tolerance [Hz].
    relative_tolerance : float
        Matching tolerance relative to the measured peak's frequency, when ``tolerance`` is
        not given.
    f_min, f_max : float, optional
        Frequency band of the comparison [Hz].

    Returns
    -------
    SpectrumComparison
        With ``plot()`` drawing both spectra.
    """
    for name, spec in (("measured", measured), ("simulated", simulated)):
        if not isinstance(spec, Spectrum):
            raise InputError(f"{name} must be a Spectrum, got {type(spec).__name__}")
    k = v.integer_at_least("n_peaks", n_peaks, 1)
    tol_abs = None if tolerance is None else v.positive("tolerance", tolerance)
    tol_rel = v.positive("relative_tolerance", relative_tolerance)
    mp = find_peaks(measured, n=k, f_min=f_min, f_max=f_max)
    sp = find_peaks(simulated, n=k, f_min=f_min, f_max=f_max)
    floor = 2.0 * max(measured.resolution, simulated.resolution)

    def weights(peaks: list[Peak]) -> list[float]:
        total = sum(p.amplitude for p in peaks)
        return [p.amplitude / total if total > 0 else 0.0 for p in peaks]

    wm, ws = weights(mp), weights(sp)
    candidates: list[tuple[float, int, int, float]] = []
    for i, p in enumerate(mp):
        tol = tol_abs if tol_abs is not None else max(tol_rel * p.frequency, floor)
        for j, q in enumerate(sp):
            df = abs(q.frequency - p.frequency)
            if df <= tol:
                candidates.append((df, i, j, tol))
    candidates.sort()
    used_m: set[int] = set()
    used_s: set[int] = set()
    matches: list[PeakMatch] = []
    score = 0.0
    for df, i, j, tol in candidates:
        if i in used_m or j in used_s:
            continue
        used_m.add(i)
        used_s.add(j)
        weight = 0.5 * (wm[i] + ws[j])
        score += weight * (1.0 - df / tol)
        matches.append(PeakMatch(measured=mp[i], simulated=sp[j],
                                 error=sp[j].frequency - mp[i].frequency, tolerance=tol,
                                 weight=weight))
    dom_m = dominant_frequency(measured, f_min=f_min, f_max=f_max)
    dom_s = dominant_frequency(simulated, f_min=f_min, f_max=f_max)
    return SpectrumComparison(
        measured=measured,
        simulated=simulated,
        measured_peaks=mp,
        simulated_peaks=sp,
        matches=matches,
        score=float(min(max(score, 0.0), 1.0)),
        dominant_error=dom_s - dom_m,
        f_max=None if f_max is None else float(f_max),
    )
