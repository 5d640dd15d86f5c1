"""Design sweeps: determinism across thread counts, failure isolation, bad grids, executors."""

from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

from wiperrs import Design, InputError
from wiperrs.design import run
from wiperrs.sweep import METRICS, sweep

# These checks use parameters chosen for their closed forms or their API, not wiper-realistic
# ones: results beyond the lip model's validity are expected here (tests/test_validity.py
# checks the warnings themselves).
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")


@pytest.fixture(scope="module")
def base() -> Design:
    # Short runs: the sweep's machinery, not the physics, is under test here.
    return Design.paper_chain().with_overrides({"t_end": 0.05, "sample_rate": 2000.0})


GRID = {"load": [10.0, 20.0], "screen.curvature": [0.2, 0.8], "attachment": [0.42, 0.58]}


def test_full_factorial_in_grid_order_with_every_metric(base: Design) -> None:
    df = sweep(base, grid=GRID, progress=False)
    assert len(df) == 8
    assert list(df.columns) == [*GRID, *METRICS, "error"]
    # A design that ran has no error: a missing value, so notna() counts the failures.
    assert df["error"].isna().all() and df["error"].notna().sum() == 0
    assert list(df["load"]) == [10.0] * 4 + [20.0] * 4
    assert list(df["attachment"]) == [0.42, 0.58] * 4
    assert df[["heel_force_N", "centre_force_N", "tip_force_N", "heel_p2p_m"]].notna().all().all()


def test_rows_equal_running_each_design_alone(base: Design) -> None:
    df = sweep(base, grid={"load": [12.0, 18.0]}, progress=False)
    for load, row in zip([12.0, 18.0], df.itertuples(), strict=True):
        alone = run(base.replace("load", load))
        # The row's pressures are N_i / w_i of the core's forces, the contact's the core's
        # k_f d_i: the same numbers by two roundings (an ulp or two apart).
        assert row.heel_force_N == pytest.approx(alone.contact.heel_force, rel=1e-15)
        assert row.tip_pressure_N_per_m == pytest.approx(alone.contact.tip_pressure,
                                                         rel=1e-15)
        x = alone.simulation.x[:, 0]
        half = alone.simulation.t >= alone.simulation.t[-1] / 2
        assert row.heel_p2p_m == x[half].max() - x[half].min()


def test_bit_identical_whatever_the_thread_count(base: Design) -> None:
    frames = [sweep(base, grid=GRID, n_threads=k, progress=False) for k in (1, 2, 3)]
    for other in frames[1:]:
        pd.testing.assert_frame_equal(frames[0], other, check_exact=True)


def test_a_failing_design_fails_alone(base: Design) -> None:
    df = sweep(base, designs=[{"load": 15.0}, {"load": -1.0}, {"dt": 2e-3, "sample_rate": 500.0},
                              {"load": 20.0}], progress=False)
    assert df.loc[0, "error"] is None and df.loc[3, "error"] is None
    assert df["error"].notna().sum() == 2
    assert df.loc[1, "error"].startswith("InputError") and "load" in df.loc[1, "error"]
    assert df.loc[2, "error"].startswith("StabilityError") and "dt" in df.loc[2, "error"]
    assert np.isnan(df.loc[1, "heel_force_N"])


def test_any_executor_gives_the_same_rows(base: Design) -> None:
    local = sweep(base, grid=GRID, progress=False)
    with ThreadPoolExecutor(2) as pool:
        remote = sweep(base, grid=GRID, executor=pool, progress=False)
    pd.testing.assert_frame_equal(local, remote, check_exact=True)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"grid": {"blade.colour": [1, 2]}}, "unknown design parameter 'blade.colour'"),
        ({"grid": {"load": []}}, "grid['load'] is empty"),
        ({"grid": {"load": "15"}}, "must be a sequence"),
        ({"grid": {"load": [None]}}, "must be a number"),
        ({"grid": {"load": [True]}}, "must be a number"),
        ({"grid": [("load", [1.0])]}, "grid must be a mapping"),
        ({"designs": []}, "designs is empty"),
        ({"designs": [{"nope": 1.0}]}, "unknown design parameter 'nope'"),
        ({"grid": {"load": [1.0]}, "designs": [{"load": 1.0}]}, "not both"),
        ({"metrics": ("heel_force_N", "colour")}, "unknown metrics"),
        ({"metrics": "heel_force_N"}, "sequence of metric names"),
        ({"n_threads": 0}, "n_threads"),
        ({"n_threads": 10_000}, "n_threads = 10000 is invalid: allowed 1 to"),
        ({"n_threads": 2.0}, "n_threads must be an integer"),
        ({"executor": "dask"}, "executor must be a concurrent.futures.Executor"),
    ],
)
def test_bad_sweeps_are_refused_with_the_reason(base: Design, kwargs: dict[str, object],
                                                words: str) -> None:
    with pytest.raises(InputError) as info:
        sweep(base, progress=False, **kwargs)  # type: ignore[arg-type]
    assert words in str(info.value)


def test_progress_must_be_a_bool(base: Design) -> None:
    with pytest.raises(InputError, match="progress must be True or False"):
        sweep(base, progress="no")  # type: ignore[arg-type]


def test_metric_columns_carry_units_and_old_names_still_work_for_one_release(
        base: Design) -> None:
    assert all(m.endswith(("_N", "_N_per_m", "_uniformity", "_Hz", "_m", "_s")) for m in METRICS)
    with pytest.warns(DeprecationWarning, match="heel_p2p_m"):
        df = sweep(base, grid={"load": [15.0]}, metrics=("heel_p2p", "tip_force"),
                   progress=False)
    assert list(df.columns) == ["load", "heel_p2p_m", "tip_force_N", "error"]


@pytest.fixture(scope="module")
def body_base() -> Design:
    # The blade in motion, small and short (the light lip tip needs steps of 1e-5 s).
    return Design.reference().with_overrides({"blade.n_nodes": 21, "t_end": 0.03,
                                              "sample_rate": 2000.0})


def test_a_body_sweep_runs_the_blade_in_motion_bit_identically(body_base: Design) -> None:
    grid = {"body.support_stiffness": [2000.0, 8000.0], "load": [8.0, 10.0]}
    frames = [sweep(body_base, grid=grid, n_threads=k, progress=False) for k in (1, 3)]
    pd.testing.assert_frame_equal(frames[0], frames[1], check_exact=True)
    df = frames[0]
    assert df["error"].isna().all()
    # Each row is that design run alone: the lip tip's displacement on the moving body.
    for row in df.itertuples():
        design = body_base.with_overrides({"body.support_stiffness": row[1], "load": row[2]})
        alone = run(design)
        assert alone.simulation.body_x is not None
        x = alone.simulation.x[:, 0]
        half = alone.simulation.t >= alone.simulation.t[-1] / 2
        assert row.heel_p2p_m == x[half].max() - x[half].min()
    # The arm's stiffness changes the motion (the body is not fixed).
    assert df["heel_p2p_m"].iloc[0] != df["heel_p2p_m"].iloc[2]
    # A process pool (the designs, bodies included, pickled to workers) gives the same rows
    # (spawned: a fork of this process, rayon's threads started, could hang).
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as pool:
        remote = sweep(body_base, grid=grid, executor=pool, progress=False)
    pd.testing.assert_frame_equal(df, remote, check_exact=True)
    # Without a body the same design is the chain's: other numbers.
    chain = sweep(body_base.replace("body", None), grid={"load": [10.0]}, progress=False)
    assert chain["heel_p2p_m"].iloc[0] != df["heel_p2p_m"].iloc[0]


def test_a_bad_body_design_fails_alone(body_base: Design) -> None:
    df = sweep(body_base, designs=[{"blade.connector_length": 0.0}, {}], progress=False)
    assert "connector_length = 0" in df["error"].iloc[0]
    assert df["error"].iloc[1] is None and np.isfinite(df["heel_p2p_m"].iloc[1])


def test_the_core_names_a_bodies_array_of_the_wrong_shape(body_base: Design) -> None:
    from wiperrs import _core
    from wiperrs.sweep import _columns, _record

    cols = _columns([body_base])
    assert cols["bodies"].shape == (1, 9)
    assert _columns([body_base.replace("body", None)])["bodies"] is None
    cols["bodies"] = np.ascontiguousarray(cols["bodies"][:, :8])
    with pytest.raises(InputError, match="bodies is 1×8, expected 1×9"):
        _core.run_designs(**cols, record=_record(body_base))
