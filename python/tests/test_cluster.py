"""The Monte Carlo on a Dask cluster: ``smc.montecarlo`` given the
``concurrent.futures`` executor of a ``distributed`` client on a local
cluster of two worker processes returns the local result bit for bit, and
the shards really run on the workers."""

from __future__ import annotations

import os
import time

import numpy as np
from distributed import Client, LocalCluster, get_task_stream

import smc

SCEN = smc.Scenario(duration=0.1)
BOUNDS = dict(da_max=20.0, db_max=150.0, dc_max=120.0)
N_RUNS = 48
SHARDS = 6


def assert_bitwise_equal(a: smc.MonteCarloResult, b: smc.MonteCarloResult) -> None:
    assert list(a) == list(b)
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert x.dtype == y.dtype and x.shape == y.shape, k
        # Bytes, not values: NaN equals NaN here and -0.0 differs from 0.0.
        assert x.tobytes() == y.tobytes(), k


def test_montecarlo_on_a_two_process_dask_cluster_equals_the_local_run() -> None:
    t0 = time.perf_counter()
    local = smc.montecarlo(smc.Prrl2Smc(), SCEN, N_RUNS, seed=4, n_threads=1, **BOUNDS)
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        workers = set(client.scheduler_info()["workers"])
        worker_pids = set(client.run(os.getpid).values())
        with get_task_stream(client) as stream:
            remote = smc.montecarlo(
                smc.Prrl2Smc(),
                SCEN,
                N_RUNS,
                seed=4,
                n_threads=1,
                executor=client.get_executor(),
                shards=SHARDS,
                **BOUNDS,
            )
        tasks = stream.data
    elapsed = time.perf_counter() - t0

    assert len(workers) == 2
    assert len(worker_pids) == 2 and os.getpid() not in worker_pids
    # One task per shard, each run by a worker of this cluster.
    assert len(tasks) == SHARDS, tasks
    assert {t["worker"] for t in tasks} <= workers
    assert remote.n_runs == N_RUNS and remote.ok.all()
    assert_bitwise_equal(local, remote)
    assert elapsed < 60.0, f"{elapsed:.1f} s"


def test_the_comparison_tells_different_results_apart() -> None:
    # The check above would catch a shard merged out of order or a run
    # drawn from the wrong seed: both change the bytes.
    a = smc.montecarlo(smc.Prrl2Smc(), SCEN, 4, seed=4, **BOUNDS)
    b = smc.montecarlo(smc.Prrl2Smc(), SCEN, 4, seed=5, **BOUNDS)
    try:
        assert_bitwise_equal(a, b)
    except AssertionError:
        return
    raise AssertionError("different seeds compared equal")
