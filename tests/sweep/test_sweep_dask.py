"""A sweep on a Dask distributed LocalCluster equals the local sweep, row for row."""

from __future__ import annotations

import pandas as pd
import pytest

from wiperrs import Design
from wiperrs.sweep import sweep

distributed = pytest.importorskip("distributed")


def test_dask_local_cluster_sweep_equals_local() -> None:
    base = Design.paper_chain().with_overrides({"t_end": 0.05})
    grid = {"load": [10.0, 15.0, 20.0], "screen.curvature": [0.2, 0.8]}
    local = sweep(base, grid=grid, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = sweep(base, grid=grid, executor=client.get_executor(), progress=False)
    pd.testing.assert_frame_equal(local, remote, check_exact=True)
