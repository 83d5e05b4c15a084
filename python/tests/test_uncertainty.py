"""Uncertainty on every plant (relative or absolute), in simulate and the
Monte Carlo; metrics over a window and after a disturbance; the summary."""

from __future__ import annotations

import numpy as np
import pytest

import smc

OWN = (0.125, 0.004, 0.06)


def test_plant_perturbed_relative_and_absolute() -> None:
    p = smc.FopdtPlant(*OWN)
    assert p.parameter_names == ["k", "td", "t"]
    q = p.perturbed({"k": -0.2}, absolute={"td": 0.001})
    d = q.to_dict()
    assert d["k"] == pytest.approx(0.1) and d["td"] == pytest.approx(0.005) and d["t"] == 0.06
    n = smc.NominalPlant().perturbed({"bn": 0.1})
    assert n.to_dict()["model"]["bn"] == pytest.approx(1.1 * smc.NominalModel.paper().bn)
    dr = smc.DrivePlant().perturbed({"jl": 0.3})
    assert dr.to_dict()["params"]["jl"] == pytest.approx(1.3 * smc.DrivePlant().to_dict()["params"]["jl"])
    with pytest.raises(ValueError, match="`relative`: the fopdt plant has no parameter `an`"):
        p.perturbed({"an": 0.1})
    with pytest.raises(ValueError, match=r"`relative.k` must be a signed fraction with \|f\| < 1"):
        p.perturbed({"k": -1.0})


def test_montecarlo_relative_uncertainty_on_the_fopdt_plant() -> None:
    ctrl = smc.PidZn(k=OWN[0], td=OWN[1], t=OWN[2], u_max=24.0)
    scen = smc.Scenario(plant=smc.FopdtPlant(*OWN), reference=smc.StepReference(0.0, 2000.0), duration=0.3)
    res = smc.montecarlo(ctrl, scen, 40, uncertainty=0.2, seed=4)
    for name in ("k", "td", "t"):
        dev = res[f"dev_{name}"]
        assert np.all(np.abs(dev) <= 0.2 + 1e-12) and np.std(dev) > 0.05, name
    assert res.ok.all()
    # run i is the simulation of the plant it drew
    i = 7
    plant = smc.FopdtPlant(*OWN).perturbed({n: float(res[f"dev_{n}"][i]) for n in ("k", "td", "t")})
    one = smc.simulate(ctrl, smc.Scenario(plant=plant, reference=smc.StepReference(0.0, 2000.0), duration=0.3))
    assert one.metrics()["iae"] == pytest.approx(res.iae[i], rel=1e-9)
    # per parameter, and absolute
    res = smc.montecarlo(ctrl, scen, 10, uncertainty={"td": 0.5}, uncertainty_abs={"k": 0.01})
    assert set(res) >= {"dev_k", "dev_td"} and "dev_t" not in res
    assert np.all(np.abs(res["dev_k"]) <= 0.01 / OWN[0] + 1e-12)
    # one fraction for every parameter, an absolute bound in its place for one
    res = smc.montecarlo(ctrl, scen, 10, uncertainty=0.2, uncertainty_abs={"k": 0.0})
    assert np.all(res["dev_k"] == 0.0) and np.std(res["dev_td"]) > 0.05


def test_montecarlo_uncertainty_on_the_drive() -> None:
    scen = smc.Scenario(plant=smc.DrivePlant(), duration=0.1, substeps=4)
    res = smc.montecarlo(smc.Prrl2Smc(), scen, 6, uncertainty={"jl": 0.3, "ra": 0.1})
    assert res.ok.all() and np.std(res["dev_jl"]) > 0.0


def test_an_absolute_bound_that_is_a_fraction_warns() -> None:
    with pytest.warns(UserWarning, match="uncertainty=0.2"):
        smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=0.02), 2, da_max=0.2)


def test_metrics_before_and_after_a_disturbance() -> None:
    scen = smc.Scenario(
        reference=smc.StepReference(0.0, 1500.0),
        disturbances=[smc.StepDisturbance(at=0.5, amplitude=-500.0)],
        duration=1.0,
    )
    whole = smc.montecarlo(smc.Prrl2Smc(), scen, 20, uncertainty=0.2, seed=1)
    split = smc.montecarlo(smc.Prrl2Smc(), scen, 20, uncertainty=0.2, seed=1, disturbance_at=0.5)
    # the step metrics end at the disturbance; the recovery is per run
    assert np.isfinite(split.settling_time).all()
    assert np.all(split.settling_time < 0.5)
    assert np.isfinite(split.peak_deviation).all() and np.all(split.peak_deviation > 0)
    assert "recovery_time" in split and "recovery_time" not in whole
    # a window of its own
    win = smc.montecarlo(smc.Prrl2Smc(), scen, 20, uncertainty=0.2, seed=1, t_start=0.0, t_end=0.5)
    np.testing.assert_array_equal(win.settling_time, split.settling_time)
    with pytest.raises(ValueError, match="t_end"):
        smc.montecarlo(smc.Prrl2Smc(), scen, 2, t_start=0.5, t_end=0.2)
    s = split.summary()
    assert s.n_runs == 20 and 0.0 <= s.settled <= 1.0
    row = s["settling_time"]
    assert row["p5"] <= row["p50"] <= row["p95"] and row["n"] == 20
    text = str(s)
    assert "| settling_time | s | 20 |" in text and "p95" in text
    assert "settled the step: 20 (100.00 %)" in text
    assert f"recovered from the disturbance: {s.n_recovered} (" in text
    with pytest.raises(ValueError, match="percentiles"):
        split.summary(percentiles=(120.0,))


def test_executor_shards_carry_the_spread_and_the_span() -> None:
    from concurrent.futures import ThreadPoolExecutor

    scen = smc.Scenario(plant=smc.FopdtPlant(*OWN), reference=smc.StepReference(0.0, 2000.0), duration=0.2)
    ctrl = smc.PidZn(k=OWN[0], td=OWN[1], t=OWN[2], u_max=24.0)
    opts = dict(uncertainty={"k": 0.2, "t": 0.1}, disturbance_at=0.1, seed=9)
    local = smc.montecarlo(ctrl, scen, 12, **opts)  # type: ignore[arg-type]
    with ThreadPoolExecutor(2) as ex:
        remote = smc.montecarlo(ctrl, scen, 12, executor=ex, shards=3, **opts)  # type: ignore[arg-type]
    assert list(local) == list(remote)
    for k in local:
        np.testing.assert_array_equal(local[k], remote[k], err_msg=k)


def test_summary_counts_settled_recovered_and_saturated_apart() -> None:
    # 0 -> 1500 rpm, then a load the 2.7 V actuator cannot hold for every
    # drawn plant: in steady state the load asks (Bn 1.5 krpm + 500) / Cn V
    limit = 2.7
    scen = smc.Scenario(
        reference=smc.StepReference(0.0, 1500.0),
        disturbances=[smc.StepDisturbance(at=0.5, amplitude=-500.0)],
        duration=1.0,
        actuator_limit=limit,
    )
    mc = smc.montecarlo(smc.Prrl2Smc(), scen, 200, uncertainty=0.2, seed=1, disturbance_at=0.5)
    bn = 783.5762419683435 * (1.0 + mc["dev_bn"])
    cn = 644.0996708979784 * (1.0 + mc["dev_cn"])
    need = (bn * 1.5 + 500.0) / cn
    settled = np.isfinite(mc.settling_time)
    recovered = np.isfinite(mc.recovery_time)
    sat = mc.failed_saturated
    assert sat.dtype == np.bool_
    assert settled.all()  # every run settles the step (it needs under 2.3 V)
    # the runs the limit cannot carry fail saturated; the others recover
    assert sat[need > 1.02 * limit].all() and (~recovered[need > 1.02 * limit]).all()
    assert (~sat[need < limit]).all() and recovered[need < limit].all()
    assert 20 < sat.sum() < 180
    assert not (sat & recovered).any()
    s = mc.summary()
    assert s.n_settled == 200 and s.n_recovered == int(recovered.sum())
    assert s.n_failed_saturated == int(sat.sum()) and s.n_diverged == 0 and s.n_not_run == 0
    assert s.settled == pytest.approx(recovered.mean())
    head = str(s).split("\n\n")[0].splitlines()
    k = int(sat.sum())
    assert head == [
        "200 runs",
        "- settled the step: 200 (100.00 %)",
        f"- recovered from the disturbance: {200 - k} ({100 * (200 - k) / 200:.2f} %)",
        "- failed (did not settle or did not recover) with the actuator held at its "
        f"voltage limit: {k} ({100 * k / 200:.2f} %)",
    ]
    assert "failed_saturated" not in s  # a count, not a metric row
    # without a disturbance: no recovery count; a run that settles is no failure
    step = smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(actuator_limit=0.5), 8, uncertainty=0.2)
    t = step.summary()
    assert t.n_recovered is None and "recovered" not in str(t)
    assert t.n_settled == 0 and t.n_failed_saturated == 8
