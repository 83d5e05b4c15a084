"""Monte Carlo and sweeps: determinism across thread counts, seeds and
shards; progress; cancellation."""

from __future__ import annotations

import multiprocessing
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import smc

SCEN = smc.Scenario(duration=0.1)
BOUNDS = dict(da_max=20.0, db_max=150.0, dc_max=120.0)


def assert_same(a: smc.MonteCarloResult, b: smc.MonteCarloResult) -> None:
    assert list(a) == list(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_independent_of_thread_count() -> None:
    runs = [smc.montecarlo(smc.Prrl2Smc(), SCEN, 24, seed=11, n_threads=n, **BOUNDS) for n in (1, 2, 3)]
    assert_same(runs[0], runs[1])
    assert_same(runs[0], runs[2])
    r = runs[0]
    assert r.n_runs == 24 and r.ok.all() and not r.diverged.any()
    assert np.all(np.abs(r.da) <= 20.0) and np.all(np.abs(r.dc) <= 120.0)
    assert len(set(r.seed.tolist())) == 24


def test_seeds_define_the_draws() -> None:
    a = smc.montecarlo(smc.Prrl2Smc(), SCEN, 8, seed=1, **BOUNDS)
    b = smc.montecarlo(smc.Prrl2Smc(), SCEN, 8, seed=2, **BOUNDS)
    assert not np.array_equal(a.da, b.da)
    assert not np.array_equal(a.iae, b.iae)
    np.testing.assert_array_equal(a.seed, [smc.run_seed(1, i) for i in range(8)])
    # Run i is the same run whatever the batch it belongs to.
    tail = smc._native.montecarlo(smc.Prrl2Smc(), SCEN, 3, seed=1, start=5, **BOUNDS)
    for k in ("seed", "da", "iae", "settling_time"):
        np.testing.assert_array_equal(tail[k], a[k][5:], err_msg=k)


def test_a_run_equals_the_single_simulation_of_its_draw() -> None:
    a = smc.montecarlo(smc.Prrl2Smc(), SCEN, 3, seed=5, **BOUNDS)
    for i in range(3):
        seed = smc.run_seed(smc.run_seed(5, i), 0)
        u = smc.UniformUncertainty(seed=seed, **BOUNDS)
        assert u.resolve() == (a.da[i], a.db[i], a.dc[i])
        res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.1, uncertainty=u))
        assert res.metrics()["iae"] == a.iae[i]


def test_shards_on_a_process_pool_merge_into_the_local_result() -> None:
    local = smc.montecarlo(smc.Prrl2Smc(), SCEN, 30, seed=3, **BOUNDS)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=2, mp_context=ctx) as ex:
        sharded = smc.montecarlo(smc.Prrl2Smc(), SCEN, 30, seed=3, executor=ex, shards=7, **BOUNDS)
    assert_same(local, sharded)


def test_shards_on_a_thread_pool_and_uneven_splits() -> None:
    local = smc.montecarlo(smc.Eker2Smc(), SCEN, 10, seed=9, **BOUNDS)
    with ThreadPoolExecutor(max_workers=3) as ex:
        for shards in (1, 3, 10, 25):
            assert_same(local, smc.montecarlo(smc.Eker2Smc(), SCEN, 10, seed=9, executor=ex, shards=shards, **BOUNDS))


def test_sweep_over_a_gain_grid() -> None:
    res = smc.sweep(smc.Prrl2Smc(), SCEN, k=[10.0, 20.0, 40.0], alpha=[0.3, 0.7])
    assert res.n_runs == 6
    np.testing.assert_array_equal(res.k, [10, 10, 20, 20, 40, 40])
    np.testing.assert_array_equal(res.alpha, [0.3, 0.7] * 3)
    one = smc.simulate(smc.Prrl2Smc(k=20.0, alpha=0.7), SCEN).metrics()
    assert res.iae[3] == one["iae"]
    with ThreadPoolExecutor(max_workers=2) as ex:
        sharded = smc.sweep(smc.Prrl2Smc(), SCEN, executor=ex, shards=4, k=[10.0, 20.0, 40.0], alpha=[0.3, 0.7])
    assert_same(res, sharded)
    # Surface gains and u_max are found too.
    res = smc.sweep(smc.Eker2Smc(), SCEN, beta=[80.0, 160.0], u_max=[6.0, 12.0])
    assert res.ok.all() and res.max_abs_u[0] == 6.0


def test_to_pandas() -> None:
    df = smc.montecarlo(smc.Prrl2Smc(), SCEN, 4, **BOUNDS).to_pandas()
    assert df.shape[0] == 4 and {"run", "seed", "da", "iae", "ok"} <= set(df.columns)


def test_progress_bar_counts_every_run(capsys: pytest.CaptureFixture[str]) -> None:
    res = smc.montecarlo(smc.Prrl2Smc(), SCEN, 16, progress=True, **BOUNDS)
    assert res.n_runs == 16
    err = capsys.readouterr().err
    assert "16/16" in err


def test_progress_object_and_cancellation() -> None:
    prog = smc.Progress()
    scen = smc.Scenario(duration=0.5)
    box: dict[str, BaseException] = {}

    def work() -> None:
        try:
            smc._native.montecarlo(smc.Prrl2Smc(), scen, 100_000, progress=prog, n_threads=2)
        except BaseException as e:  # noqa: BLE001
            box["e"] = e

    th = threading.Thread(target=work)
    th.start()
    while prog.done < 5:
        time.sleep(0.01)
    t0 = time.perf_counter()
    prog.cancel()
    th.join(10)
    assert not th.is_alive()
    assert time.perf_counter() - t0 < 2.0, "cancellation is not prompt"
    assert isinstance(box.get("e"), KeyboardInterrupt)
    assert prog.cancelled and 5 <= prog.done < 100_000


def test_keyboard_interrupt_stops_the_workers(monkeypatch: pytest.MonkeyPatch) -> None:
    """A Ctrl-C reaching the waiting thread cancels the Rust workers and is
    re-raised; simulated by raising KeyboardInterrupt from the poll."""
    import smc.batch as mc

    calls = {"n": 0}
    real_join = threading.Thread.join

    def join(self: threading.Thread, timeout: float | None = None) -> None:
        if self.name == "smc-montecarlo" and timeout is not None:
            calls["n"] += 1
            if calls["n"] == 3:
                raise KeyboardInterrupt
        real_join(self, timeout)

    monkeypatch.setattr(threading.Thread, "join", join)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        mc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=0.5), 100_000)
    assert time.perf_counter() - t0 < 5.0


def test_a_span_after_the_end_of_the_run_is_refused() -> None:
    # the run's last sample is at 0.4999 s: nothing to measure after 0.6 s
    scen = smc.Scenario()
    for kw, name in ((dict(disturbance_at=0.6), "disturbance_at"), (dict(t_start=0.6), "t_start")):
        with pytest.raises(ValueError, match=f"`{name}`.*0.5 s"):
            smc.montecarlo(smc.Prrl2Smc(), scen, 4, **kw)  # type: ignore[arg-type]
        with pytest.raises(ValueError, match=f"`{name}`.*0.5 s"):
            smc.sweep(smc.Prrl2Smc(), scen, k=[20.0, 30.0], **kw)  # type: ignore[arg-type]
    # as disturbance_recovery refuses a t_dist after the record
    res = smc.simulate(smc.Prrl2Smc(), scen)
    with pytest.raises(ValueError, match="t_dist"):
        smc.disturbance_recovery(res.t, res.y_true, 1000.0, 0.6)
    # inside the run it measures
    mc = smc.montecarlo(smc.Prrl2Smc(), scen, 4, disturbance_at=0.3, t_start=0.01)
    assert mc["ok"].all() and np.isfinite(mc["peak_deviation"]).all()
