"""Huge counts and sizes (issue 21, item 8): ``10**400``, ``2**63``, ``1e308`` and 1e10
given for a count are an :class:`~wiperrs.InputError` naming the parameter and its range,
raised before any ``int()`` conversion, array or contact solve (before the fix: OverflowError,
a bare ValueError "Maximum allowed size exceeded", IndexError, or a run that filled the disk).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from wiperrs import (
    Design,
    InputError,
    Lip,
    Stribeck,
    Surface,
    WipePattern,
    chatter,
    contact_through_arc,
    simulate,
    simulate_wipe,
)

CHAIN = Design.paper_chain().with_overrides({"blade.n_nodes": 31, "t_end": 0.02})
SURFACE = Surface.reference()
PATTERN = WipePattern(math.radians(80.0), 50.0)
HUGE = [("10**400", 10**400), ("2**63", 2**63), ("1e308", 1e308), ("10**10", 10**10)]


def _simulate(**kw: Any) -> Any:
    return simulate(np.full(5, 0.05), np.linspace(0.1, 0.2, 5), 1.0, 0.01, lip=Lip.paper_chain(),
                    friction=Stribeck.reference(), dt=1e-4, sample_rate=1000.0, **kw)


def _wipe(**kw: Any) -> Any:
    return simulate_wipe(CHAIN, SURFACE, PATTERN, 0.01, progress=False, **kw)


#: (call, the parameter it names, the range it states; a float is "not an integer").
CALLS: list[tuple[str, Callable[[Any], Any], str, str]] = [
    ("simulate(max_steps)", lambda v: _simulate(max_steps=v), "max_steps", "allowed 1 to "),
    ("simulate_wipe(chunk)", lambda v: _wipe(chunk=v), "chunk", "allowed > 0 to 1e+06 s"),
    ("simulate_wipe(spectrum)", lambda v: _wipe(spectrum=v), "spectrum", "allowed 8 to "),
    ("simulate_wipe(n_angles)", lambda v: _wipe(n_angles=v), "n_angles", "allowed 2 to 100000"),
    ("contact_through_arc(n_angles)",
     lambda v: contact_through_arc(CHAIN.blade, SURFACE, PATTERN, 10.0, n_angles=v),
     "n_angles", "allowed 2 to 100000"),
    ("WipePattern.angles", lambda v: PATTERN.angles(v), "n_angles", "allowed 2 to 100000"),
    ("through_wipe(angles)", lambda v: chatter.through_wipe(CHAIN, SURFACE, PATTERN, angles=v),
     "angles", "allowed "),
    ("through_wipe(modes)", lambda v: chatter.through_wipe(CHAIN, SURFACE, PATTERN, modes=v),
     "modes", "allowed 1 to 124"),
    ("map(modes)", lambda v: chatter.map(CHAIN, {"omega": [2.0]}, modes=v, progress=False),
     "modes", "allowed 1 to 124"),
    ("analyse(modes)", lambda v: chatter.analyse(CHAIN, modes=v), "modes", "allowed 1 to 124"),
]


@pytest.mark.parametrize(("label", "value"), HUGE, ids=[h[0] for h in HUGE])
@pytest.mark.parametrize(("call", "parameter", "allowed"), [c[1:] for c in CALLS],
                         ids=[c[0] for c in CALLS])
def test_a_huge_count_is_an_input_error_with_its_range(call: Callable[[Any], Any],
                                                       parameter: str, allowed: str,
                                                       label: str, value: Any) -> None:
    with pytest.raises(InputError) as info:
        call(value)
    text = str(info.value)
    assert text.startswith(parameter), text
    if isinstance(value, float) and parameter != "chunk" and parameter != "angles":
        assert "must be an integer" in text
    elif parameter == "chunk" or not isinstance(value, float):
        assert allowed in text, text


def test_explicit_wipe_angles_lie_on_the_patterns_arc() -> None:
    # Before: angles=1e308 was one angle far off the arc, its |omega| clamped to an end of
    # the stroke, and an answer came back.
    with pytest.raises(InputError, match=r"angles\[0\] = 1e\+308 rad is invalid: allowed on "
                                         r"the pattern's arc, 0 to 1.39626 rad"):
        chatter.through_wipe(CHAIN, SURFACE, PATTERN, angles=1e308)


@pytest.mark.parametrize(("duration", "extra"), [(1e300, {}),
                                                 (0.01, {"dt": 1e-300, "sample_rate": 1e300})])
def test_a_wipe_beyond_2_to_53_steps_is_refused(duration: float, extra: dict[str, Any]) -> None:
    # Before: 1e300 s with a store ran chunk after chunk (gigabytes a minute, for ever), and
    # dt = 1e-300 raised OverflowError.
    with pytest.raises(InputError, match=r"duration = .* steps, allowed at most 2\^53"):
        simulate_wipe(CHAIN, SURFACE, PATTERN, duration, progress=False, **extra)


@pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")
def test_a_chunk_longer_than_the_run_is_the_whole_run() -> None:
    # The chunk's memory check counts the rows a chunk can hold, not chunk * sample_rate.
    long = _wipe(chunk=1e6, keep_samples=True)
    short = _wipe()
    assert np.array_equal(np.asarray(long.x), np.asarray(short.x))
