"""Growth-rate maps and the stability through a wipe cycle."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wiperrs import Design, InputError, Surface, WipePattern, chatter

BASE = Design.paper_chain()
GRID = {"omega": [0.8, 1.6, 2.4], "load": [8.0, 12.0]}


def test_map_rows_follow_the_grid_and_equal_one_analysis_each() -> None:
    df = chatter.map(BASE, GRID, progress=False)
    assert list(df.columns) == ["omega", "load", "max_growth_rate", "frequency_hz",
                                "n_unstable", "certified", "error"]
    assert df[["omega", "load"]].values.tolist() == [[w, f] for w in GRID["omega"]
                                                     for f in GRID["load"]]
    for row in df.itertuples():
        alone = chatter.analyse(BASE.with_overrides({"omega": row.omega, "load": row.load}),
                                modes=6)
        assert row.max_growth_rate == alone.max_growth_rate
        assert row.frequency_hz == alone.dominant_frequency
        assert row.n_unstable == alone.n_unstable and row.error is None
    assert df.attrs["units"]["max_growth_rate"] == "1/s"


def test_maps_are_bit_identical_whatever_the_threads_or_executor() -> None:
    frames = [chatter.map(BASE, GRID, n_threads=k, progress=False) for k in (1, 2)]
    with ThreadPoolExecutor(2) as pool:
        frames.append(chatter.map(BASE, GRID, executor=pool, progress=False))
    for other in frames[1:]:
        pd.testing.assert_frame_equal(frames[0], other, check_exact=True)


def test_a_bad_design_fails_in_its_own_row() -> None:
    df = chatter.map(BASE, {"load": [10.0, -1.0]}, progress=False)
    assert df.loc[0, "error"] is None and "load" in df.loc[1, "error"]
    assert math.isnan(df.loc[1, "max_growth_rate"])


def test_the_neutral_curve_is_drawn(tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    df = chatter.map(BASE, {"omega": list(np.linspace(0.6, 3.0, 7)),
                            "load": [6.0, 10.0, 14.0]}, progress=False)
    ax = chatter.plot_map(df, "omega", "load")
    assert ax.collections  # the mesh (and the neutral contour: the map changes sign)
    assert df["max_growth_rate"].min() < 0 < df["max_growth_rate"].max()
    ax.figure.savefig(tmp_path / "map.png")
    plt.close("all")
    with pytest.raises(InputError, match="not a column"):
        chatter.plot_map(df, "omega", "colour")


def test_through_the_wipe_both_strokes_and_the_reversals() -> None:
    pattern = WipePattern(math.radians(90.0), 45.0)
    ws = chatter.through_wipe(BASE, Surface.reference(), pattern, angles=13)
    assert ws.growth_rate.shape == (2, 13, 6) and ws.omega.shape == (2, 13)
    # A sinusoidal wipe is symmetric: both strokes see the same |omega| at each angle.
    np.testing.assert_allclose(ws.omega[0], ws.omega[1], rtol=1e-3, atol=1e-3)
    # Near the reversals |omega| -> 0: the heel slides in the regularised regime.
    assert ws.regularised[:, 0].all() and ws.regularised[:, -1].all()
    assert not ws.regularised[:, 6].any()
    # At mid-stroke the wipe is fastest (3.7 rad/s): steady sliding is stable there.
    assert ws.max_growth_rate[0, 6] < 0
    assert "WipeStability(13 angles" in repr(ws)
    fig = ws.plot()
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_stability_plot() -> None:
    import matplotlib.pyplot as plt

    fig = chatter.analyse(BASE, omega=0.8, modes=8).plot()
    assert len(fig.axes) == 2
    plt.close(fig)
