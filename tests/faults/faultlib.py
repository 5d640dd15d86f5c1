"""The fault suite's machinery: hostile values, the classification of an outcome, the tally.

Every case calls one public function with one hostile value in one parameter (the others
valid) and classifies what happened:

- ``clean error``: an :class:`~wiperrs.InputError` whose message names the parameter, or
  another documented :class:`~wiperrs.WiperrsError` (StabilityError naming the largest stable
  step, SimulationError naming the time and node, ConvergenceError) explaining the failure;
- ``valid result``: a result that passes its own invariants (finite where it must be, force
  balance, shapes, a design that reads back equal, ...);
- ``flagged result``: a result outside the model's envelope that says so (ValidityWarning);
- ``unclean error``: any other exception (a raw TypeError, OverflowError, MemoryError, a
  NumPy warning turned error, an InputError that does not name the parameter);
- ``crash``: the process died (the cases that must, run in a subprocess);
- ``hang``: the call ran over its time limit;
- ``silent garbage``: a result that breaks its invariants (NaN, inf, imbalance) with no error
  and no warning;
- ``data loss``: a result that dropped part of its input (sweep rows, a design field, an
  output file overwritten).

The suite asserts that none falls in the last five classes; ``report.py`` prints the tally.
"""

from __future__ import annotations

import json
import math
import os
import time
import warnings
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import wiperrs
from wiperrs import ConvergenceError, SimulationError, StabilityError, WiperrsError

CLASSES = ("clean error", "valid result", "flagged result", "unclean error", "crash", "hang",
           "silent garbage", "data loss")
#: The classes the suite must never see.
BAD = ("unclean error", "crash", "hang", "silent garbage", "data loss")
#: Seconds one in-process case may take before it counts as a hang (the slowest valid case,
#: a small sweep, takes well under a second).
LIMIT_S = 20.0

#: Every outcome so far: (target, parameter, value label, class, detail).
RECORDS: list[tuple[str, str, str, str, str]] = []


@dataclass(frozen=True)
class Outcome:
    cls: str
    detail: str = ""


def record(target: str, parameter: str, label: str, outcome: Outcome) -> Outcome:
    RECORDS.append((target, parameter, label, outcome.cls, outcome.detail))
    return outcome


def tally() -> Counter[str]:
    return Counter(cls for *_, cls, _ in RECORDS)


def table(counts: Counter[str] | dict[str, int]) -> str:
    """The fault-suite table: cases by class."""
    width = max(len(c) for c in CLASSES)
    lines = [f"{'class':<{width}}  cases", f"{'-' * width}  -----"]
    lines += [f"{c:<{width}}  {counts.get(c, 0):>5}" for c in CLASSES]
    lines.append(f"{'total':<{width}}  {sum(counts.values()):>5}")
    return "\n".join(lines)


def dump(path: str) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        json.dump({"counts": dict(tally()), "bad": [r for r in RECORDS if r[3] in BAD]}, fh)


# ----------------------------------------------------------------------------- classify


def _names_parameter(message: str, names: Sequence[str]) -> bool:
    low = message.lower()
    return any(n.lower() in low for n in names)


def classify(call: Callable[[], Any], *, names: Sequence[str],
             check: Callable[[Any], str | None] | None = None,
             limit: float = LIMIT_S) -> Outcome:
    """Run ``call`` and classify its outcome (see the module docstring); ``check`` returns
    why a result breaks its invariants ("loss: ..." for data loss), or None."""
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = call()
        except (StabilityError, SimulationError, ConvergenceError) as exc:
            return _timed(start, limit, Outcome("clean error", f"{type(exc).__name__}: {exc}"))
        except WiperrsError as exc:
            text = str(exc)
            if "internal error" in text:
                return Outcome("unclean error", f"{type(exc).__name__}: {text}")
            if isinstance(exc, wiperrs.InputError) and not _names_parameter(text, names):
                return Outcome("unclean error", f"InputError not naming {names[0]}: {text}")
            return _timed(start, limit, Outcome("clean error", text))
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException as exc:
            return Outcome("unclean error", f"{type(exc).__name__}: {exc}")
    elapsed = time.perf_counter() - start
    if elapsed > limit:
        return Outcome("hang", f"{elapsed:.1f} s")
    flagged = [w for w in caught if issubclass(w.category, wiperrs.ValidityWarning)]
    noise = [w for w in caught if not issubclass(w.category, (wiperrs.ValidityWarning,
                                                              DeprecationWarning))]
    if noise:
        return Outcome("silent garbage", f"{noise[0].category.__name__}: {noise[0].message}")
    problem = check(result) if check is not None else None
    if problem is not None and problem.startswith("loss: "):
        return Outcome("data loss", problem[6:])
    if problem is not None:
        return Outcome("flagged result" if flagged else "silent garbage", problem)
    return Outcome("flagged result" if flagged else "valid result")


def _timed(start: float, limit: float, outcome: Outcome) -> Outcome:
    elapsed = time.perf_counter() - start
    return Outcome("hang", f"{elapsed:.1f} s to fail") if elapsed > limit else outcome


# ------------------------------------------------------------------------------ checks


def finite_arrays(*arrays: Any, allow_nan: bool = False) -> str | None:
    """None if every array is finite (NaN allowed where documented), else what is not."""
    for k, a in enumerate(arrays):
        arr = np.asarray(a, dtype=np.float64)
        bad = ~np.isfinite(arr) if not allow_nan else np.isinf(arr)
        if bad.any():
            return f"array {k} has {int(bad.sum())} non-finite value(s)"
    return None


def first(*problems: str | None) -> str | None:
    return next((p for p in problems if p is not None), None)


# -------------------------------------------------------------------- hostile values


class _Opaque:
    def __repr__(self) -> str:
        return "object()"


def _masked(n: int) -> np.ma.MaskedArray[Any, Any]:
    return np.ma.masked_array(np.ones(n), mask=[True] + [False] * (n - 1))


#: Hostile scalars: (label, value).
SCALARS: list[tuple[str, Any]] = [
    ("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf), ("1e308", 1e308),
    ("-1e308", -1e308), ("1e-308", 1e-308), ("5e-324", 5e-324), ("0.0", 0.0), ("-0.0", -0.0),
    ("-1", -1.0), ("10**309", 10**309), ("-10**400", -(10**400)), ("2**64", 2**64),
    ("1+1j", 1 + 1j), ("complex128(0.5+0j)", np.complex128(0.5 + 0j)), ("True", True),
    ("np.False_", np.False_), ("None", None), ("'1.5'", "1.5"), ("'abc'", "abc"), ("''", ""),
    ("b'1'", b"1"), ("[]", []), ("[1.0, 2.0]", [1.0, 2.0]), ("array(0.5)", np.array(0.5)),
    ("array([0.5])", np.array([0.5])), ("ma.masked", np.ma.masked), ("object()", _Opaque()),
    ("float32(nan)", np.float32("nan")), ("int64(-1)", np.int64(-1)),
    ("Fraction(1, 3)", Fraction(1, 3)), ("Decimal('1e400')", Decimal("1e400")),
]


def arrays(n: int) -> list[tuple[str, Any]]:
    """Hostile arrays for a parameter of ``n`` values per node."""
    with_nan = np.ones(n)
    with_nan[n // 2] = np.nan
    with_inf = np.ones(n)
    with_inf[-1] = np.inf
    return [
        ("[]", []), ("2-D", np.ones((2, n))), ("short", np.ones(max(n - 1, 0))),
        ("long", np.ones(n + 1)), ("nan inside", with_nan), ("inf at end", with_inf),
        ("1e308", np.full(n, 1e308)), ("-1e308", np.full(n, -1e308)),
        ("5e-324", np.full(n, 5e-324)), ("-1", np.full(n, -1.0)), ("zeros", np.zeros(n)),
        ("complex", np.ones(n) * (1 + 1j)), ("complex, zero imag", np.ones(n) + 0j),
        ("masked", _masked(n)), ("masked, none masked", np.ma.masked_array(np.ones(n))),
        ("[None]*n", [None] * n), ("['1']*n", ["1"] * n), ("bool", np.ones(n, dtype=bool)),
        ("[10**400]*n", [10**400] * n), ("ragged", [[1.0], [1.0, 2.0]]), ("0.5", 0.5),
        ("None", None), ("'abc'", "abc"), ("datetime64", np.full(n, np.datetime64(1, "D"))),
        ("float32", np.ones(n, dtype=np.float32)), ("int", np.ones(n, dtype=np.int64)),
        ("strided", np.ones(2 * n)[::2]), ("object()", _Opaque()),
    ]


def scalar_strategy() -> st.SearchStrategy[Any]:
    """Hypothesis: the catalogue, any float, huge integers, complex numbers, short text."""
    return st.one_of(
        st.sampled_from([v for _, v in SCALARS]),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(min_value=-(10**400), max_value=10**400),
        st.complex_numbers(allow_nan=True, allow_infinity=True),
        st.text(max_size=8),
    )


def array_strategy(n: int) -> st.SearchStrategy[Any]:
    """Hypothesis: the catalogue and float arrays of (mostly) the right length with any
    values."""
    floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
    return st.one_of(
        st.sampled_from([v for _, v in arrays(n)]),
        hnp.arrays(np.float64, st.sampled_from([n, n, n, max(n - 1, 0), n + 1]),
                   elements=floats),
        hnp.arrays(np.float64, n, elements=st.floats(-1e6, 1e6)),
    )


def label(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def run_catalogue(target: str, cases: Iterable[tuple[str, str, Callable[[], Any]]], *,
                  names: Callable[[str], Sequence[str]] = lambda p: (p,),
                  check: Callable[[Any], str | None] | None = None) -> list[str]:
    """Classify and record every ``(parameter, value label, call)``; the bad ones, described."""
    bad = []
    for parameter, value_label, call in cases:
        outcome = record(target, parameter, value_label,
                         classify(call, names=names(parameter), check=check))
        if outcome.cls in BAD:
            bad.append(f"{target}({parameter}={value_label}): {outcome.cls}: {outcome.detail}")
    return bad


def environment_report_path() -> str | None:
    return os.environ.get("WIPERRS_FAULT_REPORT")
