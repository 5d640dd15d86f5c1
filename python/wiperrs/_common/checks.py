"""The one validation layer: every public entry point checks its arguments with these, so a
parameter is checked the same way (and refused with the same message, naming the parameter and
its allowed range) wherever it is passed.

Nothing is coerced silently: a bool, a string, a complex number, ``None``, a masked array (with
masked entries or not) or an integer too large for a float is refused with an :class:`InputError`,
where ``float()`` or ``np.asarray(..., dtype=float)`` would have turned it into a number (or
NaN, or dropped the imaginary part or the mask)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from .memory import memory_limit
from .types import FloatArray

#: Relative tolerance on "a whole number of steps" (``1/(dt sample_rate)``).
_WHOLE = 1e-9
#: Threads allowed per core for ``n_threads`` (the core's ``parallel::THREADS_PER_CORE``):
#: more only adds scheduling cost to CPU-bound work, and an absurd request (10,000) spends
#: minutes starting threads.
THREADS_PER_CORE = 4
#: Most nodes of a blade or lip chain: a node per micrometre on a 1 m blade, far finer than
#: the lip's own millimetre scale (the paper uses 308); per-node arrays stay within megabytes.
MAX_NODES = 1_000_000


def _short(value: Any) -> str:
    """A value for a message, cut short (a 10**400 integer has 401 digits)."""
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:20]}...{text[-8:]} ({len(text)} characters)"


def _not_real(name: str, value: Any) -> InputError | None:
    """Why ``value`` is not a real scalar wiperrs accepts, or None (it may still not convert)."""
    if isinstance(value, (bool, np.bool_)):
        return InputError(f"{name} = {value!r} is invalid: allowed a real number (not a bool)")
    if isinstance(value, (str, bytes, np.str_, np.bytes_)):
        return InputError(f"{name} must be a real number, got the string {_short(value)}")
    if isinstance(value, (complex, np.complexfloating)):
        return InputError(f"{name} = {value!r} is invalid: allowed a real number (not complex)")
    if value is None:
        return InputError(f"{name} must be a real number, got None")
    if isinstance(value, np.ndarray):
        return InputError(f"{name} must be a real number, got an array of shape {value.shape}")
    return None


def finite(name: str, value: Any) -> float:
    """A finite real scalar."""
    refused = _not_real(name, value)
    if refused is not None:
        raise refused
    try:
        x = float(value)
    except OverflowError:
        raise InputError(f"{name} = {_short(value)} is invalid: allowed a finite number (it is "
                         "beyond the float range, about 1.8e308)") from None
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a real number, got {_short(value)}") from None
    if not math.isfinite(x):
        raise InputError(f"{name} = {x} is invalid: allowed a finite number")
    return x


def positive(name: str, value: Any) -> float:
    """A finite scalar > 0."""
    x = finite(name, value)
    if x <= 0.0:
        raise InputError(f"{name} = {x} is invalid: allowed > 0")
    return x


def non_negative(name: str, value: Any) -> float:
    """A finite scalar >= 0."""
    x = finite(name, value)
    if x < 0.0:
        raise InputError(f"{name} = {x} is invalid: allowed >= 0")
    return x


def in_open_interval(name: str, value: Any, lo: float, hi: float) -> float:
    """A finite scalar strictly between lo and hi."""
    x = finite(name, value)
    if not lo < x < hi:
        raise InputError(f"{name} = {x} is invalid: allowed in ({lo:g}, {hi:g})")
    return x


def in_range(name: str, value: Any, lo: float, hi: float, unit: str = "") -> float:
    """A finite scalar in the closed range ``[lo, hi]`` (a physically meaningful band)."""
    x = finite(name, value)
    if not lo <= x <= hi:
        suffix = f" {unit}" if unit else ""
        raise InputError(f"{name} = {x} is invalid: allowed {lo:g} to {hi:g}{suffix}")
    return x


def integer_at_least(name: str, value: Any, minimum: int, maximum: int | None = None) -> int:
    """An integer >= minimum (and <= maximum when given); bools refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be an integer, got {_short(value)}")
    if value < minimum:
        allowed = f">= {minimum}" if maximum is None else f"{minimum} to {maximum}"
        raise InputError(f"{name} = {_short(int(value))} is invalid: allowed {allowed}")
    if maximum is not None and value > maximum:
        raise InputError(f"{name} = {_short(int(value))} is invalid: allowed {minimum} to "
                         f"{maximum}")
    return int(value)


def flag(name: str, value: Any) -> bool:
    """A bool (a NumPy bool too): no truthiness, so ``"no"`` or ``0.5`` is refused, not True."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be True or False, got {_short(value)}")
    return bool(value)


def cores() -> int:
    """Cores this process may run on: its CPU affinity, capped by a cgroup CPU quota (as the
    core's ``std::thread::available_parallelism`` counts them)."""
    count = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
        os.cpu_count() or 1)
    try:
        with open("/sys/fs/cgroup/cpu.max", encoding="ascii") as fh:
            quota, period = fh.read().split()[:2]
        if quota != "max":
            count = min(count, max(1, int(quota) // int(period)))
    except (OSError, ValueError):
        pass
    return max(1, count)


def n_threads(value: Any) -> int | None:
    """``None`` (all cores) or a thread count in ``1 .. THREADS_PER_CORE * cores()``."""
    if value is None:
        return None
    top = THREADS_PER_CORE * cores()
    count = integer_at_least("n_threads", value, 1, top)
    return count


def real_array(name: str, value: Any) -> NDArray[np.float64]:
    """``value`` as a new float64 array of any shape, refusing what NumPy would coerce: complex
    values (the imaginary part would be dropped), bools, strings, ``None`` (NaN), masked
    arrays (the mask would be dropped) and integers beyond the float range."""
    if isinstance(value, (str, bytes)):
        raise InputError(f"{name} must be an array of real numbers, got the string "
                         f"{_short(value)}")
    if isinstance(value, np.ma.MaskedArray):
        # One rule for every entry point: a masked array is refused, masked entries or not
        # (wiperrs does not guess what a masked value stands for, nor keep a mask).
        masked = np.flatnonzero(np.ma.getmaskarray(value))
        where = (f"has masked entries (the first at flat index {int(masked[0])})" if masked.size
                 else "is a masked array (none masked)")
        raise InputError(f"{name} {where}: masked arrays are refused; pass "
                         "np.ma.filled(value, fill) or value.compressed()")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of real numbers ({exc})") from None
    kind = raw.dtype.kind
    if kind == "c":
        raise InputError(f"{name} has complex values: allowed real numbers (pass .real if the "
                         "real part is meant)")
    if kind == "b":
        raise InputError(f"{name} has bool values: allowed real numbers")
    if kind == "O":
        for index, item in enumerate(raw.flat):
            refused = _not_real(f"{name}[{index}]" if raw.ndim else name, item)
            if refused is not None:
                raise refused
    elif kind not in "fiu":
        raise InputError(f"{name} must be an array of real numbers, got dtype {raw.dtype}")
    try:
        return np.array(raw, dtype=np.float64, copy=True)
    except OverflowError:
        raise InputError(f"{name} holds an integer beyond the float range (about 1.8e308): "
                         "allowed finite values") from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of real numbers ({exc})") from None


def array1(name: str, value: Any, length: int | None = None,
           max_abs: float | None = None) -> FloatArray:
    """A finite 1-D float64 array (a read-only, contiguous copy), optionally of a given length
    and with every ``|value| <= max_abs``."""
    arr = real_array(name, value)
    if arr.ndim != 1:
        raise InputError(f"{name} must be 1-D, got shape {arr.shape}")
    if length is not None and arr.shape[0] != length:
        raise InputError(f"{name} has length {arr.shape[0]}, expected {length}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise InputError(
            f"{name}[{bad[0]}] = {arr[bad[0]]} is invalid: allowed finite values"
        )
    if max_abs is not None:
        far = np.flatnonzero(np.abs(arr) > max_abs)
        if far.size:
            raise InputError(f"{name}[{far[0]}] = {arr[far[0]]:g} is invalid: allowed "
                             f"-{max_abs:g} to {max_abs:g}")
    arr.setflags(write=False)
    return arr


def is_scalar(value: Any) -> bool:
    """Whether ``value`` is one value rather than a sequence (a ragged nested list, for which
    ``np.ndim`` raises, is a sequence; a masked array is always an array)."""
    if isinstance(value, np.ma.MaskedArray):
        return False
    try:
        return bool(np.ndim(value) == 0)
    except ValueError:
        return False


def scalar_or_array(name: str, value: Any, length: int | None,
                    max_abs: float | None = None) -> float | FloatArray:
    """A finite scalar, or a finite 1-D array (of the given length, unless None), every
    ``|value| <= max_abs`` when given."""
    if is_scalar(value):
        x = finite(name, value)
        if max_abs is not None and abs(x) > max_abs:
            raise InputError(f"{name} = {x:g} is invalid: allowed -{max_abs:g} to {max_abs:g}")
        return x
    return array1(name, value, length, max_abs)


def node_indices(name: str, value: Sequence[int] | NDArray[np.integer[Any]] | None,
                 n: int) -> list[int] | None:
    """Node indices (``None``: every node), each in ``-n .. n-1`` as Python indexes, returned
    in ``0 .. n-1``; at least one; bools and non-integers refused."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)):
        raise InputError(f"{name} must be a sequence of node indices, got {_short(value)}")
    try:
        items = list(np.asarray(value).ravel()) if isinstance(value, np.ndarray) else list(value)
    except TypeError:
        raise InputError(f"{name} must be a sequence of node indices, got {_short(value)}") \
            from None
    if not items:
        raise InputError(f"{name} must name at least one node (or be None for all)")
    out: list[int] = []
    for pos, i in enumerate(items):
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
            raise InputError(f"{name}[{pos}] = {_short(i)} is invalid: allowed integer node "
                             "indices")
        if not -n <= int(i) < n:
            raise InputError(f"{name}[{pos}] = {_short(int(i))} is out of range: allowed -{n} "
                             f"to {n - 1} ({n} nodes)")
        out.append(int(i) % n)
    return out


def steps_per_sample(dt: float, sample_rate: float) -> int:
    """The whole number of steps of ``dt`` in one sample interval ``1/sample_rate``."""
    product = dt * sample_rate
    per_sample = 1.0 / product if product > 0.0 else math.inf
    if not math.isfinite(per_sample):
        raise InputError(f"sample_rate = {sample_rate} is invalid with dt = {dt}: one sample "
                         f"interval 1/sample_rate would be {per_sample:g} steps of dt")
    stride = round(per_sample)
    if stride < 1 or abs(per_sample - stride) > _WHOLE * stride:
        raise InputError(
            f"sample_rate = {sample_rate} is invalid: 1/dt = {1.0 / dt:g} must be a whole "
            f"multiple of it (one sample interval is {per_sample:g} steps of dt = {dt} s; it must "
            "be a whole number of steps)"
        )
    return stride


def sample_count(name: str, duration: float, sample_rate: float) -> int:
    """Samples after ``t = 0`` in ``duration`` seconds (at least one)."""
    product = duration * sample_rate * (1.0 + 1e-12)
    if not math.isfinite(product):
        raise InputError(f"{name} = {duration} is invalid with sample_rate = {sample_rate}: "
                         f"{name} * sample_rate is beyond the float range")
    samples = math.floor(product)
    if samples < 1:
        interval = 1.0 / sample_rate if sample_rate > 1e-300 else math.inf
        raise InputError(f"{name} = {duration} is invalid: allowed at least one sample "
                         f"interval (1/sample_rate = {interval:g} s)")
    return samples


def allocation(what: str, count: float, item_bytes: int, hint: str) -> None:
    """Refuse a buffer of ``count`` items of ``item_bytes`` each that would not fit in the
    memory this process may take (:func:`wiperrs._common.memory.memory_limit`: the machine's
    RAM, its cgroup's limit, ``RLIMIT_AS``/``RLIMIT_DATA``), naming its size and how to make
    it smaller, before anything allocates it (a failed allocation aborts the process or
    raises a bare ``MemoryError``)."""
    need = math.ceil(count) * item_bytes  # an int: counts beyond the float range compare too
    limit = memory_limit()
    if need > limit:
        raise InputError(f"{what} would need {_magnitude(need)} bytes, more than the "
                         f"{limit:.3g} bytes of memory this process may take (the least of "
                         f"the machine's RAM, its cgroup's limit and what ulimit -v leaves): "
                         f"{hint}")


def _magnitude(n: int) -> str:
    """``n`` as ``1.23e+45`` (also beyond the float range)."""
    if n < 10**300:
        return f"{float(n):.3g}"
    digits = str(n)
    return f"{digits[0]}.{digits[1:3]}e+{len(digits) - 1}"


def chain_only(design: Any, what: str) -> None:
    """Refuse a design with a body where ``what`` integrates the paper's chain only."""
    if getattr(design, "body", None) is not None:
        raise InputError(f"{what} takes the paper's chain only for now (the design has a "
                         "body): use wiperrs.Design.paper_chain(), or give the design "
                         "body=None and the chain's lip (wiperrs.Lip.paper_chain())")
