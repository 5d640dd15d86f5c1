"""Regression tests of the robustness defects found in the issues, one (or a few) per defect.

Each failed before its fix (wrong exception type, silent coercion, data loss, ...); the fault
suite beside it (test_hostile.py) then looks for the same class of defect everywhere.
"""

from __future__ import annotations

import importlib
import json
import math
import subprocess
import sys
import threading
import time
import types
import warnings
from collections import OrderedDict
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import wiperrs
from wiperrs import (
    Blade,
    Coulomb,
    Design,
    ExponentialStribeck,
    InputError,
    Lip,
    Screen,
    Stribeck,
    ValidityWarning,
    analysis,
    simulate,
    solve_contact,
    solve_contact_many,
    stable_dt,
)
from wiperrs._common import json as wjson
from wiperrs.cli import main
from wiperrs.contact import solve as solve_module
from wiperrs.sweep import run_batch, sweep

REF = Blade.reference()
#: The sweep module (``wiperrs.sweep`` is the function).
SWEEP = importlib.import_module("wiperrs.sweep")
CHAIN = np.linspace(0.1, 0.2, 5)
FORCE = np.full(5, 0.05)


def _small_design() -> Design:
    return Design.paper_chain().with_overrides({"blade.n_nodes": 31, "t_end": 0.02})


# ------------------------------------------------------------- 1. wrong exception types


@pytest.mark.parametrize("make", [
    lambda: REF.with_(length=10**309),
    lambda: Lip(mass=10**309, stiffness=1.0),
    lambda: Stribeck(10**309, 1, 1, 1, 1, 1),
    lambda: Screen.arc(-(10**400)),
    lambda: solve_contact(REF, Screen.arc(0.5), 10**309),
    lambda: simulate(FORCE, CHAIN, 1.0, 10**309, lip=Lip.paper_chain(),
                     friction=Stribeck.reference(), dt=1e-4, sample_rate=1000.0),
    lambda: analysis.spectrum(np.ones(8), sample_rate=10**309),
])
def test_integers_beyond_the_float_range_are_input_errors(make: Any) -> None:
    # float(10**309) raises OverflowError: every float parameter let it through.
    with pytest.raises(InputError, match="beyond the float range"):
        make()


@pytest.mark.parametrize(("field", "value", "allowed"), [
    ("length", 1e300, "allowed 0.01 to 10 m"),
    ("ei", 1e300, "allowed 0.0001 to 1000 N m^2"),
    ("foundation_stiffness", 1e-300, "allowed 1 to 1e+08 N/m^2"),
    ("connector_stiffness_factor", 1e300, "allowed 1 to 1e+06"),
    ("heel_radius", 1e300, "allowed 0 to 10 m"),
])
def test_meaningless_blade_magnitudes_are_input_errors(field: str, value: float,
                                                       allowed: str) -> None:
    # Before: a ConvergenceError from the core (zero or negative pivots).
    with pytest.raises(InputError, match=field) as info:
        REF.with_(**{field: value, "precurvature": 0.0})
    assert allowed in str(info.value)


def test_a_blade_the_nodes_cannot_resolve_is_refused_before_the_solve() -> None:
    coarse = REF.with_(ei=1e-4, foundation_stiffness=1e8, precurvature=0.0)
    with pytest.raises(InputError, match="use n_nodes >= "):
        solve_contact(coarse, Screen.arc(0.5), 15.0)
    fine = REF.with_(n_nodes=100_000, precurvature=0.0)
    with pytest.raises(InputError, match="lose its force balance"):
        solve_contact(fine, Screen.arc(0.5), 15.0)


def test_a_huge_node_count_is_an_input_error_with_the_size() -> None:
    # Before: a raw MemoryError (7.28 TiB for the node positions).
    with pytest.raises(InputError, match=r"n_nodes = 1000000000000 is invalid: allowed 3 to "):
        REF.with_(n_nodes=10**12, precurvature=0.0)
    with pytest.raises(InputError, match="n_nodes"):
        Lip.paper_chain().mode_frequencies(10**12, 1e-3)


class _SlowSolver:
    """Stands in for the core's ContactSolver: building one takes a while (releasing the GIL,
    as the real one does), which opens the window the cache race needs."""

    def __init__(self, **_: Any) -> None:
        time.sleep(2e-4)


def test_solver_cache_is_thread_safe_and_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    # Before: KeyError from two threads evicting the same key, and the cache outgrew 16.
    monkeypatch.setattr(solve_module, "_core", types.SimpleNamespace(ContactSolver=_SlowSolver))
    blade = REF.with_(n_nodes=31, precurvature=0.0)
    errors: list[BaseException] = []
    sizes: list[int] = []
    attachments = np.linspace(0.3, 0.7, 40)

    def hammer(seed: int) -> None:
        rng = np.random.default_rng(seed)
        try:
            for a in rng.choice(attachments, 400):
                solve_module._solver(blade, float(a))
                sizes.append(len(blade.__dict__["_solvers"]))
        except BaseException as exc:
            errors.append(exc)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=hammer, args=(k,)) for k in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(old)
    assert errors == []
    assert max(sizes) <= solve_module._SOLVERS_PER_BLADE
    assert isinstance(blade.__dict__["_solvers"], OrderedDict)


def test_the_solver_cache_keeps_the_most_recently_used() -> None:
    blade = REF.with_(n_nodes=31, precurvature=0.0)
    first = solve_module._solver(blade, 0.5)
    for a in np.linspace(0.3, 0.7, solve_module._SOLVERS_PER_BLADE + 4):
        solve_module._solver(blade, 0.5)  # keeps 0.5 fresh
        solve_module._solver(blade, float(a))
    assert solve_module._solver(blade, 0.5) is first
    assert len(blade.__dict__["_solvers"]) == solve_module._SOLVERS_PER_BLADE


def test_deeply_nested_toml_is_an_input_error(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    # Before: RecursionError from tomllib.
    deep = "[" * 500 + "]" * 500
    (tmp_path / "deep.toml").write_text(f"[run]\nload = {deep}\n")
    with pytest.raises(InputError, match="nested too deep"):
        Design.from_toml(tmp_path / "deep.toml")
    assert main(["contact", "--set", f"load={deep}", "-o", str(tmp_path / "c.npz")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wiperrs: error: --set load: the value is nested too deep")
    assert err.count("\n") == 1


def test_stable_dt_on_an_empty_force_table_is_an_input_error() -> None:
    # Before: numpy's "zero-size array to reduction operation maximum".
    with pytest.raises(InputError, match="normal_force times must hold at least one time"):
        stable_dt((np.array([]), np.zeros((0, 5))), CHAIN, lip=Lip.paper_chain(),
                  friction=Stribeck.reference())


# ------------------------------------------------------------------- 2. silent coercion


@pytest.mark.parametrize("make", [
    lambda: Screen.varying(np.full(308, 0.5 + 0.1j)),
    lambda: Screen.arc(np.complex128(0.5 + 1j)),
    lambda: REF.with_(precurvature=np.full(308, 1 + 1j)),
    lambda: simulate(FORCE + 0j, CHAIN, 1.0, 0.01, lip=Lip.paper_chain(),
                     friction=Stribeck.reference(), dt=1e-4, sample_rate=1000.0),
    lambda: analysis.uniformity(np.array([1.0, 2.0 + 1j])),
    lambda: analysis.spectrum(np.ones(8) * 1j, sample_rate=10.0),
    lambda: Stribeck.reference().mu(np.array([0.1 + 1j])),
])
def test_complex_values_are_refused(make: Any) -> None:
    # Before: the imaginary part was dropped (a ComplexWarning at most).
    with pytest.raises(InputError, match="complex"):
        make()


@pytest.mark.parametrize("make", [
    lambda m: Screen.varying(m(308)),
    lambda m: simulate(m(5), CHAIN, 1.0, 0.01, lip=Lip.paper_chain(),
                       friction=Stribeck.reference(), dt=1e-4, sample_rate=1000.0),
    lambda m: analysis.peak_to_peak(np.arange(8.0), m(8)),
    lambda m: Stribeck.reference().mu(m(4)),
])
def test_masked_entries_are_refused(make: Any) -> None:
    def masked(n: int) -> np.ma.MaskedArray[Any, Any]:
        return np.ma.masked_array(np.ones(n), mask=[False] * (n - 1) + [True])

    with pytest.raises(InputError, match="masked entries"):
        make(masked)
    # One rule (issue 21, item 11): a masked array with nothing masked is refused too.
    with pytest.raises(InputError, match=r"is a masked array \(none masked\)"):
        make(lambda n: np.ma.masked_array(np.ones(n)))


def test_mu_refuses_none_and_nan_and_gives_the_limits_at_infinity() -> None:
    law = ExponentialStribeck(mu_s=0.3, mu_c=0.1, v_s=0.01)
    with pytest.raises(InputError, match="v must be a real number, got None"):
        law.mu(None)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"v\[1\] = nan"):
        law.mu(np.array([0.1, np.nan]))
    # Before: NaN (0 * inf in the viscous term of the kernel).
    np.testing.assert_array_equal(law.mu(np.array([np.inf, -np.inf])), [0.1, -0.1])
    assert ExponentialStribeck(0.3, 0.1, 0.01, viscous=0.2).mu(-np.inf) == -math.inf
    makkar = Stribeck(0.25, 100.0, 10.0, 0.1, 100.0, 0.0)
    assert makkar.mu(np.inf) == 0.1 and makkar.mu(-np.inf) == -0.1
    assert Stribeck.reference().mu(np.inf) == math.inf
    assert Coulomb(0.2).mu(-np.inf) == -0.2
    # The limits agree with the kernel far out on the curve.
    for any_law in (law, makkar, Coulomb(0.2)):
        assert any_law.mu(1e12) == pytest.approx(any_law.mu(np.inf), rel=1e-12)


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1.0])
def test_uniformity_and_rms_do_not_overflow(scale: float) -> None:
    # Before: uniformity([1e300] * 50) = -inf (the squares overflowed).
    values = np.r_[np.full(25, 1.0), np.full(25, 3.0)] * scale
    assert analysis.uniformity(values) == pytest.approx(0.5, rel=1e-12)
    assert analysis.uniformity(np.full(50, 1e300)) == pytest.approx(1.0, abs=1e-15)
    t = np.arange(50.0)
    assert analysis.rms(t, np.full(50, 2.0 * scale)) == pytest.approx(2.0 * scale, rel=1e-12)
    unit = analysis.spectrum(np.sin(np.arange(64.0)), sample_rate=10.0).amplitude
    scaled = analysis.spectrum(np.sin(np.arange(64.0)) * scale, sample_rate=10.0).amplitude
    np.testing.assert_allclose(scaled, unit * scale, rtol=1e-9, atol=1e-12 * scale)


def test_overflowing_answers_are_input_errors_not_infinities() -> None:
    with pytest.raises(InputError, match="beyond the float range"):
        analysis.peak_to_peak(np.arange(4.0), [1e308, -1e308, 0.0, 1.0])
    with pytest.raises(InputError, match="beyond the float range"):
        analysis.acceleration(np.array([1e308, -1e308, 1e308, -1e308]), sample_rate=1e3)


def test_a_thousands_separator_in_a_comma_file_is_refused(tmp_path: Path) -> None:
    # Before: "0.001,1,000" read as t = 0.001, a = 1 (the "000" ignored).
    rows = ["t,a"] + [f"{k / 1000:.3f},{k % 3}" for k in range(10)]
    rows[4] = "0.003,1,000"
    (tmp_path / "k.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(InputError, match=r"k.csv, line 5: 3 comma-separated fields where "
                                         r"line 1 has 2: column 3 \('000'\)"):
        wiperrs.io.read_accelerometer(tmp_path / "k.csv")


def test_a_byte_order_mark_is_accepted_in_toml_as_in_csv(tmp_path: Path) -> None:
    # Before: the TOML reader refused the BOM that editors such as Notepad write.
    (tmp_path / "bom.toml").write_bytes("\ufeff[run]\nload = 12.0\n".encode())
    assert Design.from_toml(tmp_path / "bom.toml").load == 12.0
    t = np.arange(10) / 100.0
    text = "t,a\n" + "\n".join(f"{x},{math.sin(x)}" for x in t) + "\n"
    (tmp_path / "bom.csv").write_bytes(("\ufeff" + text).encode())
    assert wiperrs.io.read_accelerometer(tmp_path / "bom.csv").t.size == 10


def test_strings_and_bools_are_not_numbers() -> None:
    with pytest.raises(InputError, match="load must be a real number, got the string '15'"):
        solve_contact(REF, Screen.arc(0.5), "15")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="load = True is invalid: allowed a real number"):
        solve_contact(REF, Screen.arc(0.5), True)
    with pytest.raises(InputError, match="energy must be True or False"):
        simulate(FORCE, CHAIN, 1.0, 0.01, lip=Lip.paper_chain(), friction=Stribeck.reference(),
                 dt=1e-4, sample_rate=1000.0, energy="no")  # type: ignore[arg-type]


# ------------------------------------------------------------------------------ 3. CLI


@pytest.fixture()
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path


SMALL = ["--set", "blade.n_nodes=31", "--set", "t_end=0.05"]


def _one_line_error(capsys: pytest.CaptureFixture[str]) -> str:
    captured = capsys.readouterr()
    err = captured.err
    assert err.startswith("wiperrs: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


def test_clashing_output_paths_are_refused(in_tmp: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    # Before: --out result.csv wrote the CSV over the NPZ and exited 0.
    assert main(["contact", *SMALL, "--out", "result.csv"]) == 2
    assert "--csv result.csv is the same file as --out result.csv" in _one_line_error(capsys)
    assert not Path("result.csv").exists()
    Path("d.toml").write_text("[run]\nload = 12.0\n")
    assert main(["simulate", "d.toml", *SMALL, "--out", "d.toml"]) == 2
    assert "is the same file as the input d.toml" in _one_line_error(capsys)
    assert Path("d.toml").read_text() == "[run]\nload = 12.0\n"
    assert main(["spectrum", *SMALL, "--out", "s.png", "--plot", "./s.png"]) == 2
    assert "the same file" in _one_line_error(capsys)
    assert main(["contact", *SMALL, "--out", "a.npz", "--csv", "b.csv"]) == 0


@pytest.mark.parametrize(("argv", "words"), [
    (["contact", "--out", ""], "--out '' is invalid: give a file name"),
    (["contact", "--csv", ""], "--csv '' is invalid"),
    (["simulate", "--out", "sub/"], "--out 'sub/' is invalid"),
    (["simulate", "--out", "."], "--out '.' is invalid"),
    (["contact", "--plot", "p.nope"], "unknown image type '.nope'"),
    (["spectrum", "--plot", "p"], "unknown image type '(none)'"),
    (["demo", "--out", ""], "--out '' is invalid: give a folder"),
])
def test_bad_output_names_are_usage_errors(in_tmp: Path, capsys: pytest.CaptureFixture[str],
                                           argv: list[str], words: str) -> None:
    # Before: --out "" gave "internal error: ValueError: PosixPath('.') has an empty name".
    assert main(argv) == 2
    assert words in _one_line_error(capsys)


def test_exit_status_per_class(in_tmp: Path, capsys: pytest.CaptureFixture[str],
                               monkeypatch: pytest.MonkeyPatch) -> None:
    # 2: bad input or usage.
    assert main(["contact", "--set", "load=-3"]) == 2
    assert main(["contact", "missing.toml"]) == 2
    assert main(["frob"]) == 2
    capsys.readouterr()
    # 2 as well: an output whose folder is a file is bad input, refused before anything runs
    # (issue 21, item 13; it was an I/O error from the write, "(File exists)").
    Path("plain").write_text("x")
    assert main(["contact", *SMALL, "--out", "plain/c.npz"]) == 2
    assert "plain is a file, not a folder" in _one_line_error(capsys)
    assert Path("plain").read_text() == "x"
    # 1: an output that cannot be written (I/O) -- for init as for every other command (a
    # full disk, as the rename into place would report it: unwritable even for root).
    def full(*_: Any, **__: Any) -> Any:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("wiperrs.cli.os.replace", full)
    assert main(["contact", *SMALL, "--out", "c.npz"]) == 1
    assert "c.npz: cannot be written (No space left on device)" in _one_line_error(capsys)
    assert main(["init", "w.toml"]) == 1
    assert "w.toml: cannot be written" in _one_line_error(capsys)
    assert not Path("c.npz").exists() and not Path("w.toml").exists()
    monkeypatch.undo()
    # 1: a run that failed.
    def fail(*_: Any, **__: Any) -> Any:
        raise wiperrs.ConvergenceError("did not converge (test)")

    monkeypatch.setattr(solve_module, "_core", types.SimpleNamespace(ContactSolver=fail))
    assert main(["contact", *SMALL, "--set", "attachment=0.43"]) == 1
    assert "ConvergenceError: did not converge (test)" in _one_line_error(capsys)
    monkeypatch.undo()
    # 130: interrupted.
    def interrupt(*_: Any, **__: Any) -> Any:
        raise KeyboardInterrupt

    monkeypatch.setattr("wiperrs.cli._cmd_contact", interrupt)
    parser_args = ["contact"]
    assert main(parser_args) in (130,)
    assert "wiperrs: interrupted" in capsys.readouterr().err


def test_the_help_states_the_exit_statuses(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["contact", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for words in ("exit status: 0 done", "1 a run failed", "2 bad input or usage",
                  "130 interrupted", "141 stdout closed early"):
        assert words in text
    assert "130: interrupted" in wiperrs.cli.__doc__  # type: ignore[operator]


def test_a_closed_pipe_exits_quietly(tmp_path: Path) -> None:
    # Before: "wiperrs: error: Broken pipe", status 1, in 3 of 6 runs of `... | head -1`.
    code = ("import sys, wiperrs.cli; sys.exit(wiperrs.cli.main(['contact', '--json', "
            "'--set', 'blade.n_nodes=31', '-o', 'c.npz']))")
    for k in range(3):
        with open(tmp_path / f"err{k}", "wb") as err_file:
            proc = subprocess.Popen([sys.executable, "-c", code], cwd=tmp_path,
                                    stdout=subprocess.PIPE, stderr=err_file)
            assert proc.stdout is not None
            proc.stdout.close()  # the reader is gone before the first line: EPIPE on write
            status = proc.wait(timeout=60)
        err = (tmp_path / f"err{k}").read_text()
        assert status == 141, err
        assert err == ""


def test_dotted_names_are_listed_as_typed_and_run_errors_name_their_table(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["contact", "--set", "run.lod=20"]) == 2
    err = _one_line_error(capsys)
    assert "unknown design parameter 'run.lod'" in err
    assert "run.load, run.attachment, run.omega" in err and ", load," not in err
    with pytest.raises(InputError, match=r"\[run\] load = -3.0 is invalid"):
        Design.from_dict({"run": {"load": -3.0}})
    with pytest.raises(InputError, match=r"\[run\] load = '3' is invalid"):
        Design.from_dict({"run": {"load": "3"}})


def test_a_run_too_large_for_memory_is_one_line_and_status_2(
        in_tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Before: the core aborted allocating 4.9 TB.
    assert main(["simulate", "--set", "run.t_end=1e6"]) == 2
    err = _one_line_error(capsys)
    assert "bytes of memory this process may take" in err and "record fewer nodes" in err


# ---------------------------------------------------------------------------- 4. sweep


class _Flaky(Executor):
    """A thread pool whose tasks for designs with load 13 N fail the first ``fail`` times
    (as a lost worker's would)."""

    def __init__(self, fail: int) -> None:
        self.pool = ThreadPoolExecutor(2)
        self.fail = fail
        self.tries: dict[tuple[float, ...], int] = {}

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
        key = tuple(o["load"] for o in args[1])
        self.tries[key] = self.tries.get(key, 0) + 1
        if 13.0 in key and self.tries[key] <= self.fail:
            fut: Future[Any] = Future()
            fut.set_exception(RuntimeError("worker lost"))
            return fut
        return self.pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self.pool.shutdown(wait=wait, cancel_futures=cancel_futures)


GRID = {"load": [11.0, 12.0, 13.0, 14.0]}


def test_a_failed_task_is_retried_once() -> None:
    base = _small_design()
    with _Flaky(fail=1) as flaky:
        df = sweep(base, grid=GRID, executor=flaky, progress=False)
    assert df["error"].isna().all() and len(df) == 4
    assert max(flaky.tries.values()) == 2
    local = sweep(base, grid=GRID, progress=False)
    np.testing.assert_array_equal(df["heel_force_N"], local["heel_force_N"])


def test_a_task_that_fails_twice_costs_only_its_own_rows() -> None:
    # Before: one failed task discarded the whole sweep (every completed row lost).
    base = _small_design()
    with _Flaky(fail=2) as flaky:
        df = sweep(base, grid=GRID, executor=flaky, progress=False)
    assert list(df["load"]) == GRID["load"]
    failed = df["error"].notna()
    assert list(df.loc[failed, "load"]) == [13.0, 14.0]  # the task of two designs
    assert df.loc[failed, "error"].str.contains("task failed twice: RuntimeError: worker "
                                                "lost").all()
    assert df.loc[~failed, "heel_force_N"].notna().all()
    assert df.loc[failed, "heel_force_N"].isna().all()


def test_a_broken_executor_gives_error_rows() -> None:
    base = _small_design()
    pool = ThreadPoolExecutor(1)
    pool.shutdown()
    df = sweep(base, grid=GRID, executor=pool, progress=False)
    assert len(df) == 4 and df["error"].str.startswith("task failed: RuntimeError").all()


def test_the_local_batch_failing_as_a_whole_keeps_the_rows(monkeypatch: pytest.MonkeyPatch
                                                           ) -> None:
    calls = {"n": 0}
    real = SWEEP._core.run_designs

    def flaky(**kwargs: Any) -> Any:
        calls["n"] += 1
        if calls["n"] == 1:
            raise wiperrs.WiperrsError("internal error in the wiperrs core (test)")
        return real(**kwargs)

    monkeypatch.setattr(SWEEP, "_core", types.SimpleNamespace(run_designs=flaky))
    monkeypatch.setattr(SWEEP, "BATCH_SECONDS", 1e-9)  # one design per batch
    df = sweep(_small_design(), grid=GRID, progress=False)
    assert len(df) == 4
    assert df.loc[0, "error"] == "WiperrsError: internal error in the wiperrs core (test)"
    assert df.loc[1:, "error"].isna().all()


def test_n_threads_is_checked_the_same_way_everywhere() -> None:
    top = 4 * wiperrs._common.checks.cores()
    for call in (lambda k: solve_contact_many(REF, [Screen.arc(0.5)], 15.0, n_threads=k),
                 lambda k: sweep(_small_design(), n_threads=k, progress=False),
                 lambda k: run_batch(_small_design(), [{}], n_threads=k)):
        for bad in (0, top + 1, 10_000, 10**30, 2.0, True, "2"):
            with pytest.raises(InputError, match="n_threads"):
                call(bad)
        call(top)


# ----------------------------------------------------------------------------- 5. JSON


def test_json_has_null_where_a_value_is_missing(in_tmp: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    text = wjson.dumps({"f": math.nan, "g": [np.float64(np.inf), np.int64(3)],
                        "a": np.array([1.0, np.nan]), "p": Path("x"), "b": np.bool_(True)})
    assert json.loads(text) == {"f": None, "g": [None, 3], "a": [1.0, None], "p": "x",
                                "b": True}
    # Whatever slips past the mapping (here a default= hook returning NaN) fails loudly.
    with pytest.raises(ValueError, match="not JSON compliant"):
        wjson.dumps(object(), default=lambda _: math.nan)
    # A run with no motion has no dominant frequency: null in the CLI's JSON, not NaN.
    assert main(["simulate", *SMALL, "--set", "omega=0", "--json"]) == 0
    out = capsys.readouterr().out

    def refuse(name: str) -> Any:
        raise AssertionError(f"bare {name} in the JSON")

    summary = json.loads(out, parse_constant=refuse)
    assert summary["dominant_frequency_Hz"] is None


# --------------------------------------------------------------------- 6. validity


@pytest.mark.parametrize("attachment", [0.001, 0.999, 1e-300])
def test_an_answer_outside_the_model_is_flagged(attachment: float) -> None:
    # Before: 15 N on about 2 nodes and a 389 m deflection, silently.
    with pytest.warns(ValidityWarning) as caught:
        c = solve_contact(REF, Screen.arc(0.5), 15.0, attachment)
    assert len(c.warnings) == 3 and len(caught) == 1  # one warning lists every bound crossed
    assert "lip compression" in c.warnings[0] and "4 mm lip height" in c.warnings[0]
    assert "deflection" in c.warnings[1] and "node(s) carry the load" in c.warnings[2]
    assert issubclass(ValidityWarning, UserWarning)


def test_the_reference_and_named_cases_are_inside_the_envelope() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        for load in wiperrs.cases.LOADS:
            for att in wiperrs.cases.ATTACHMENTS:
                for k in wiperrs.cases.CURVATURES:
                    assert solve_contact(REF, Screen.arc(k), load, att).warnings == ()
    with pytest.warns(ValidityWarning, match="1 of 2 contact results"):
        batch = solve_contact_many(REF, [Screen.arc(0.5), Screen.arc(10.0)], 15.0)
    assert batch.warnings and all(n.startswith("screens[1]: ") for n in batch.warnings)


# ------------------------------------------------------------ 7. threads and allocation


def test_simulate_refuses_an_output_too_large_and_absurd_step_counts(
        monkeypatch: pytest.MonkeyPatch) -> None:
    lip, law = Lip.paper_chain(), Stribeck.reference()
    r = np.linspace(0.1, 0.75, 308)
    with pytest.raises(InputError, match=r"the output of 2000000001 samples x 308 recorded "
                                         r"nodes would need 9\.\d+e\+12 bytes"):
        simulate(np.full(308, 0.05), r, 1.0, 1e6, lip=lip, friction=law, dt=1e-4,
                 sample_rate=2000.0)
    with pytest.raises(InputError, match=r"1e\+12 time steps, allowed at most 1e\+09"):
        simulate(FORCE, CHAIN, 1.0, 1.0, lip=lip, friction=law, dt=1e-12, sample_rate=1.0,
                 record=[0])
    # A callable omega is sampled every dt/2: on a 10 MB machine 2e6 samples do not fit.
    monkeypatch.setattr(wiperrs._common.checks, "memory_limit", lambda: 10_000_000)
    with pytest.raises(InputError, match=r"omega\(t\) sampled at 2000001 times"):
        simulate(FORCE, CHAIN, lambda t: 1.0, 1.0, lip=lip, friction=law, dt=1e-6,
                 sample_rate=1.0, record=[0], method="dopri5")


@pytest.mark.parametrize("k", [-900, -1, 1, 900])
def test_analysis_is_exactly_scale_invariant_under_powers_of_two(k: int) -> None:
    # The overflow fix computes in units of 2^e: ordinary inputs keep their bits, and a
    # record scaled by 2^k gives results scaled by 2^k exactly, up to the float range.
    rng = np.random.default_rng(0)
    x, t = rng.normal(size=(256, 2)), np.arange(256) / 100.0
    s = 2.0**k
    np.testing.assert_array_equal(analysis.spectrum(x * s, sample_rate=100.0).node_amplitude,
                                  analysis.spectrum(x, sample_rate=100.0).node_amplitude * s)
    assert analysis.rms(t, x[:, 0] * s) == analysis.rms(t, x[:, 0]) * s
    assert analysis.uniformity((np.abs(x[:, 0]) + 1) * s) == analysis.uniformity(
        np.abs(x[:, 0]) + 1)
    np.testing.assert_array_equal(analysis.acceleration(x * s, sample_rate=100.0),
                                  analysis.acceleration(x, sample_rate=100.0) * s)
