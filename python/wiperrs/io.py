"""Measured data: accelerometer records from CSV files.

:func:`read_accelerometer` reads a two-or-more-column text file of time and acceleration into
an :class:`AccelerometerRecord`; :func:`wiperrs.analysis.compare_spectra` then compares its
spectrum with a simulated one (see :meth:`AccelerometerRecord.spectrum` and
:func:`wiperrs.analysis.acceleration`).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._common import checks as v
from ._common.files import path_argument, read_limited
from ._common.types import FloatArray
from .analysis import Detrend, Spectrum, spectrum
from .errors import InputError

__all__ = ["MAX_BYTES", "MIN_ROWS", "AccelerometerRecord", "read_accelerometer"]

MIN_ROWS = 8
"""Fewest data rows :func:`read_accelerometer` accepts (a spectrum needs a few samples)."""
MAX_BYTES = 256 * 2**20
"""Largest file :func:`read_accelerometer` reads (bytes): about ten million rows, 45 minutes at
4 kHz; each row costs some 100 bytes of memory while it is parsed."""


@dataclass(frozen=True, eq=False)
class AccelerometerRecord:
    """A uniformly sampled acceleration history (see :func:`read_accelerometer`).

    Attributes
    ----------
    t : ndarray, shape (samples,)
        Times [s], strictly increasing, uniformly spaced.
    acceleration : ndarray, shape (samples,)
        Acceleration (the file's unit, normally m/s²).
    sample_rate : float
        Sampling rate [Hz].
    resampled : bool
        Whether the file's samples were unevenly spaced and were linearly interpolated onto a
        uniform grid (``read_accelerometer(..., resample=True)``).
    source : str
        The file read ("" if built directly).
    """

    t: FloatArray
    acceleration: FloatArray
    sample_rate: float
    resampled: bool = False
    source: str = ""

    def __post_init__(self) -> None:
        t = v.array1("t", self.t)
        a = v.array1("acceleration", self.acceleration, t.shape[0])
        if t.shape[0] < 2:
            raise InputError(f"t has {t.shape[0]} samples, needs at least 2")
        if np.any(np.diff(t) <= 0.0):
            raise InputError("t must be strictly increasing")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "acceleration", a)
        object.__setattr__(self, "sample_rate", v.positive("sample_rate", self.sample_rate))

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` [s]."""
        return float(self.t[-1] - self.t[0])

    def spectrum(self, *, window: str = "hann", detrend: Detrend = "linear",
                 n_fft: int | None = None, t_start: float | None = None,
                 t_end: float | None = None) -> Spectrum:
        """Amplitude spectrum of the acceleration (see :func:`wiperrs.analysis.spectrum`).

        ``t_start`` / ``t_end`` [s] restrict it to a part of the record (for instance after a
        speed step's transient).
        """
        lo = -math.inf if t_start is None else v.finite("t_start", t_start)
        hi = math.inf if t_end is None else v.finite("t_end", t_end)
        mask = (self.t >= lo) & (self.t <= hi)
        return spectrum(self.acceleration[mask], sample_rate=self.sample_rate, window=window,
                        detrend=detrend, n_fft=n_fft)


_FLOAT = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")


def _split(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return line.split()
    fields = [f.strip() for f in line.split(delimiter)]
    while len(fields) > 1 and not fields[-1]:  # a trailing delimiter adds no column
        fields.pop()
    return fields


def _check_width(p: Path, number: int, fields: list[str], width: tuple[int, int] | None,
                 delimiter: str | None) -> None:
    """Every row has as many fields as the first (the header, if there is one): a row with
    more split a value on the delimiter, as "1,000" (a thousands separator) or "0,5" (a
    decimal comma) does in a comma-separated file, which would otherwise read as 1 or 0."""
    if width is None or len(fields) == width[1]:
        return
    line, expected = width
    if len(fields) > expected:
        what = (f"column {expected + 1} ({fields[expected]!r}) is one too many: a number "
                "written with a thousands separator or a decimal comma splits on the "
                "delimiter; write plain numbers (1000, 0.5), or use ';' as the delimiter "
                "with decimal commas")
    else:
        what = f"column {len(fields) + 1} is missing"
    raise InputError(f"{p}, line {number}: {len(fields)} {_delim_name(delimiter)}-separated "
                     f"fields where line {line} has {expected}: {what}")


def _guess_delimiter(line: str) -> str | None:
    if ";" in line:
        return ";"
    if "," in line:
        return ","
    if "\t" in line:
        return "\t"
    return None


def _number(field: str, decimal_comma: bool) -> float | None:
    text = field.strip()
    if decimal_comma:
        text = text.replace(",", ".")
    if not _FLOAT.match(text) and text.lower() not in ("nan", "inf", "-inf", "+inf"):
        return None
    return float(text)


def _rows(p: Path, text: str, tc: int, ac: int,
          scale: float) -> tuple[list[float], list[float], list[int]]:
    """(times in s, accelerations, line numbers) of the data rows of a record's text."""
    need = max(tc, ac) + 1

    delimiter: str | None = None
    decimal_comma = False
    header_seen = False
    width: tuple[int, int] | None = None  # (line, fields) of the row that sets the width
    times: list[float] = []
    values: list[float] = []
    lines: list[int] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if not times:  # the delimiter is read off the first data row
            delimiter = _guess_delimiter(line)
        fields = _split(line, delimiter)
        if not times:
            decimal_comma = (delimiter == ";" and any("," in f for f in fields)
                             and not any("." in f for f in fields))
        numeric = [_number(f, decimal_comma) for f in fields]
        if not times and not header_seen and any(x is None for x in numeric):
            header_seen = True
            # A header's width counts only with a real delimiter: a whitespace-separated
            # header may hold spaces in its names ("time [s]").
            width = (number, len(fields)) if delimiter is not None else None
            continue
        if len(fields) < need:
            raise InputError(f"{p}, line {number}: expected at least {need} columns "
                             f"({_delim_name(delimiter)}-separated), got {len(fields)}: "
                             f"{line!r}")
        _check_width(p, number, fields, width, delimiter)
        width = width or (number, len(fields))
        tv, av = numeric[tc], numeric[ac]
        if tv is None or av is None:
            col = tc if tv is None else ac
            raise InputError(f"{p}, line {number}: column {col + 1} is not a number: "
                             f"{fields[col]!r}")
        if not (math.isfinite(tv) and math.isfinite(av)):
            raise InputError(f"{p}, line {number}: non-finite value in {line!r}")
        if times and tv * scale <= times[-1]:
            raise InputError(f"{p}, line {number}: time {fields[tc]} does not increase (the "
                             f"previous row, line {lines[-1]}, has {times[-1] / scale:g})")
        times.append(tv * scale)
        values.append(av)
        lines.append(number)

    return times, values, lines


def read_accelerometer(
    path: str | os.PathLike[str],
    *,
    time_column: int = 0,
    acceleration_column: int = 1,
    time_scale: float = 1.0,
    resample: bool = False,
    uneven_tolerance: float = 0.01,
) -> AccelerometerRecord:
    """Read a CSV (or whitespace-separated) file of time and acceleration.

    Format: one sample per row, at least two numeric columns. Delimiters are detected from the
    first data row: ``;``, ``,``, tab, else any whitespace (with ``;`` a decimal comma is read,
    ``0,5;9,81``). An optional header row (the first non-comment row, if it is not numeric) is
    skipped; blank rows and rows starting with ``#`` are ignored anywhere. Any sample rate is
    accepted; it is taken from the median time step.

    Uneven sampling (any time step differing from the median by more than
    ``uneven_tolerance`` of it) is an error by default, naming the line of the first odd step;
    with ``resample=True`` the record is instead linearly interpolated onto a uniform grid at
    the median rate, over the file's time span, and flagged ``resampled``.

    Parameters
    ----------
    path : str or path-like
        The file.
    time_column, acceleration_column : int
        Zero-based column indices of time and acceleration (0 and 1 by default; for a
        three-axis file pick the axis normal to the lip, e.g. ``acceleration_column=2``).
    time_scale : float
        Factor from the file's time unit to seconds (``1e-3`` for milliseconds).
    resample : bool
        Interpolate unevenly sampled records instead of refusing them.
    uneven_tolerance : float
        Relative tolerance on the time step, > 0.

    Returns
    -------
    AccelerometerRecord

    Raises
    ------
    InputError
        ``path`` is not a path; the file cannot be read or is larger than :data:`MAX_BYTES`;
        a row is malformed (too few columns, not a number, not
        finite); the time does not strictly increase; fewer than :data:`MIN_ROWS` rows;
        uneven sampling without ``resample``. Messages name the file and the line number
        (1-based).
    """
    p = path_argument("path", path)
    tc = v.integer_at_least("time_column", time_column, 0)
    ac = v.integer_at_least("acceleration_column", acceleration_column, 0)
    if tc == ac:
        raise InputError(f"time_column and acceleration_column are both {tc}")
    # From picoseconds to 30,000 years per unit; the relative tolerance from round-off up.
    scale = v.in_range("time_scale", time_scale, 1e-12, 1e12)
    tol = v.in_range("uneven_tolerance", uneven_tolerance, 1e-12, 1e3)
    resample = v.flag("resample", resample)
    try:
        text = read_limited(p, MAX_BYTES, "an accelerometer record (about ten million "
                            "rows)").decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot be read ({exc})") from None
    times, values, lines = _rows(p, text, tc, ac, scale)
    if len(times) < MIN_ROWS:
        raise InputError(f"{p}: {len(times)} data rows, needs at least {MIN_ROWS}")
    t = np.array(times, dtype=np.float64)
    a = np.array(values, dtype=np.float64)
    steps = np.diff(t)
    dt = float(np.median(steps))
    if not math.isfinite(1.0 / dt):
        raise InputError(f"{p}: the median time step {dt:g} s gives a sample rate beyond the "
                         "float range (check the time column and time_scale)")
    odd = np.flatnonzero(np.abs(steps - dt) > tol * dt)
    if odd.size and not resample:
        k = int(odd[0])
        raise InputError(f"{p}, line {lines[k + 1]}: uneven sampling: time step "
                         f"{steps[k]:.6g} s against the median {dt:.6g} s (uneven_tolerance "
                         f"{tol:g}); pass resample=True to interpolate onto a uniform grid")
    if odd.size:
        count = math.floor((t[-1] - t[0]) / dt + 1e-9) + 1
        grid = t[0] + dt * np.arange(count, dtype=np.float64)
        a = np.interp(grid, t, a)
        t = grid
    return AccelerometerRecord(t=t, acceleration=a, sample_rate=1.0 / dt,
                               resampled=bool(odd.size), source=str(p))


def _delim_name(delimiter: str | None) -> str:
    names: dict[Any, str] = {";": "semicolon", ",": "comma", "\t": "tab", None: "whitespace"}
    return names[delimiter]
