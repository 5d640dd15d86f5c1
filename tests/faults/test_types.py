"""Wrong types and oversized files (issue 21, item 9): each is an
:class:`~wiperrs.InputError` naming the argument, not a raw AttributeError, TypeError,
MemoryError or SciPy's RuntimeError.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import wiperrs
from wiperrs import Design, InputError, chatter, io

CHAIN = Design.paper_chain().with_overrides({"blade.n_nodes": 31, "t_end": 0.02})


@pytest.mark.parametrize("contact", ["str", 3, CHAIN.blade])
def test_a_contact_that_is_not_one_is_named(contact: Any) -> None:
    # Before: AttributeError: 'str' object has no attribute 'force'.
    with pytest.raises(InputError, match=r"contact must be a wiperrs.Contact .* got "):
        chatter.analyse(CHAIN, contact=contact)


@pytest.mark.parametrize("call", [
    lambda p: Design.from_toml(p),
    lambda p: CHAIN.to_toml(p),
    lambda p: io.read_accelerometer(p),
], ids=["from_toml", "to_toml", "read_accelerometer"])
@pytest.mark.parametrize("path", [None, 3, 2.5, b"design.toml"])
def test_a_path_that_is_not_one_is_named(call: Callable[[Any], Any], path: Any) -> None:
    # Before: TypeError from pathlib (and to_toml(3) would have meant file descriptor 3).
    with pytest.raises(InputError, match=r"path must be a file path \(str or os.PathLike\)"):
        call(path)


@pytest.mark.parametrize(("read", "limit"), [
    (Design.from_toml, "64 MiB"), (io.read_accelerometer, "256 MiB")])
def test_an_oversized_file_is_refused_by_its_size_before_it_is_read(
        tmp_path: Path, read: Callable[[Path], Any], limit: str) -> None:
    big = tmp_path / "big.txt"
    with open(big, "wb") as fh:
        fh.truncate(300 * 2**20)  # sparse: no disk used, and never read
    with pytest.raises(InputError, match=rf"big.txt is 314572800 bytes: allowed at most {limit}"):
        read(big)


_DEV_ZERO = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))
import wiperrs
try:
    {call}
except wiperrs.InputError as exc:
    print(exc)
"""


@pytest.mark.skipif(not Path("/dev/zero").exists() or sys.platform == "win32",
                    reason="needs /dev/zero and RLIMIT_AS")
@pytest.mark.parametrize(("call", "limit"), [
    ("wiperrs.Design.from_toml('/dev/zero')", "64 MiB"),
    ("wiperrs.io.read_accelerometer('/dev/zero')", "256 MiB")])
def test_an_endless_file_is_read_only_up_to_its_limit(call: str, limit: str) -> None:
    # Before: MemoryError (the whole of /dev/zero read into memory). The child runs under a
    # 2 GiB address-space limit, so reading past the limit cannot pass unnoticed.
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(_DEV_ZERO.format(call=call))],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert f"/dev/zero yields more than {limit}: allowed at most {limit}" in out.stdout


def test_an_onset_bracket_is_checked_at_both_ends() -> None:
    # Before: only lo was checked; load = 1e308 reached brentq.
    with pytest.raises(InputError, match=r"load = 1e\+308 is invalid: allowed 1e-06 to 10000 N"):
        chatter.onset(CHAIN, "load", (1.0, 1e308))


def test_an_onset_that_brent_cannot_close_is_a_convergence_error(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # Before: SciPy's RuntimeError("Failed to converge after 200 iterations") surfaced.
    import scipy.optimize

    def fails(*_: Any, **kw: Any) -> float:
        raise RuntimeError(f"Failed to converge after {kw['maxiter']} iterations, value is 1.0.")

    monkeypatch.setattr(scipy.optimize, "brentq", fails)
    with pytest.raises(wiperrs.ConvergenceError, match=r"the onset of omega in \[0.5, 3\] was "
                                                      r"not found to tol = 1e-06 in 200 steps"):
        chatter.onset(CHAIN, "omega", (0.5, 3.0))
