"""The batched Monte Carlo engine through ``smc.montecarlo``: the same
results as the scalar path (every metric within 1e-9 relative, the draws,
``ok`` and ``diverged`` equal), for the benchmark configuration and other
covered ones; independent of thread count and shards; uncovered
configurations fall back, or raise with ``engine="batched"``."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import smc

# the columns that are not metrics (the rest are)
NOT_METRICS = {"run", "seed", "da", "db", "dc", "ok", "diverged", "failed_saturated", "sensor_fault"}
# compare.py's spread: dA, dB, dC within 20 % of An, Bn, Cn
AN, BN, CN = 118.16329728882623, 783.5762419683435, 644.0996708979784
BENCH = dict(da_max=0.2 * AN, db_max=0.2 * BN, dc_max=0.2 * CN)


def max_rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest relative difference; NaN must match NaN."""
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    np.testing.assert_array_equal(nan_a, nan_b)
    a, b = a[~nan_a], b[~nan_b]
    if a.size == 0:
        return 0.0
    scale = np.maximum(np.abs(a), np.abs(b))
    d = np.where(a == b, 0.0, np.abs(a - b) / np.where(scale > 0, scale, 1.0))
    return float(d.max())


def assert_agree(ctrl: smc.Controller, scen: smc.Scenario, n: int, **kw: object) -> dict[str, float]:
    fast = smc.montecarlo(ctrl, scen, n, engine="batched", **kw)
    slow = smc.montecarlo(ctrl, scen, n, engine="scalar", **kw)
    assert list(fast) == list(slow)
    for k in sorted(NOT_METRICS):
        np.testing.assert_array_equal(fast[k], slow[k], err_msg=k)
    metrics = [k for k in fast if k not in NOT_METRICS]
    # the step metrics and the steady window's chattering (no RMS above a
    # cutoff: a spectral metric, scalar path only)
    assert metrics == [*smc.METRIC_NAMES, *smc.MC_CHATTERING_NAMES[:3]]
    worst = {m: max_rel(fast[m], slow[m]) for m in metrics}
    for m, w in worst.items():
        assert w <= 1e-9, f"{m}: {w:e}"
    return worst


def test_benchmark_configuration_agrees() -> None:
    worst = assert_agree(smc.Prrl2Smc(), smc.Scenario(), 256, seed=3, **BENCH)
    # the default is the batched path
    auto = smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(), 256, seed=3, **BENCH)
    fast = smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(), 256, seed=3, engine="batched", **BENCH)
    for m in fast:
        np.testing.assert_array_equal(auto[m], fast[m], err_msg=m)
    assert max(worst.values()) <= 1e-9


def test_other_covered_configurations_agree() -> None:
    scen = smc.Scenario(duration=0.2)
    assert_agree(smc.Prrl2Smc(alpha=0.3, k=40.0), scen, 64, seed=4, **BENCH)
    assert_agree(smc.Eker2Smc(), scen, 64, seed=5, **BENCH)
    # a tight actuator limit: runs that never settle
    tight = smc.Scenario(duration=0.2, actuator_limit=1.0)
    r = smc.montecarlo(smc.Prrl2Smc(), tight, 64, seed=6, engine="batched", **BENCH)
    assert np.isnan(r["settling_time"]).any()
    # held at 1 V, short of the step: failed with the actuator saturated,
    # on both paths alike (compared in assert_agree)
    assert r["failed_saturated"].any()
    assert not (r["failed_saturated"] & np.isfinite(r["settling_time"])).any()
    assert_agree(smc.Prrl2Smc(), tight, 64, seed=6, **BENCH)
    # draws wide enough that some plants are refused (ok = False; Bn + dB
    # < 0), from a seed whose first run is not (which the call checks)
    for seed in range(50):
        try:
            wide = smc.montecarlo(smc.Prrl2Smc(), scen, 64, seed=seed, engine="batched", db_max=1000.0)
        except ValueError:
            continue
        break
    assert not wide["ok"].all() and wide["ok"].any()
    assert_agree(smc.Prrl2Smc(), scen, 64, seed=seed, db_max=1000.0)


def test_independent_of_threads_and_shards() -> None:
    scen = smc.Scenario(duration=0.1)
    runs = [
        smc.montecarlo(smc.Prrl2Smc(), scen, 300, seed=8, n_threads=t, engine="batched", **BENCH)
        for t in (1, 2, 3)
    ]
    with ThreadPoolExecutor(2) as ex:
        sharded = smc.montecarlo(
            smc.Prrl2Smc(), scen, 300, seed=8, executor=ex, shards=7, engine="batched", **BENCH
        )
    for other in runs[1:] + [sharded]:
        for k in runs[0]:
            np.testing.assert_array_equal(runs[0][k], other[k], err_msg=k)


def test_uncovered_falls_back_or_raises() -> None:
    noisy = smc.Scenario(duration=0.05, sensor=smc.Sensor(noise_rms=1.0))
    a = smc.montecarlo(smc.Prrl2Smc(), noisy, 8, seed=1, **BENCH)
    b = smc.montecarlo(smc.Prrl2Smc(), noisy, 8, seed=1, engine="scalar", **BENCH)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    with pytest.raises(ValueError, match="sensor"):
        smc.montecarlo(smc.Prrl2Smc(), noisy, 8, engine="batched", **BENCH)
    with pytest.raises(ValueError, match="span"):
        smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=0.05), 8, engine="batched", t_start=0.01)
    with pytest.raises(ValueError, match="engine"):
        smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=0.05), 8, engine="simd")
