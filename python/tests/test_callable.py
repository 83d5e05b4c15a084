"""Reaching laws given as Python callables (`smc.CallableRate`), the slow
path for what a formula cannot say: checked when built, stepped and
simulated like any law (bit for bit the formula of the same operations,
and a user's loop equals `simulate`), and refused, naming `reaching`,
wherever a law must be data."""

from __future__ import annotations

import concurrent.futures
import math
import pickle

import numpy as np
import pytest

import smc


def linear(s: float) -> float:
    return 5.0 * s


def adaptive(s: float) -> float:
    a = 0.5 + 0.4 * math.tanh(abs(s) / 0.5)
    return 20.0 * abs(s) ** a * math.copysign(1.0, s) * (s != 0.0) + 1.0 * s


ADAPTIVE = smc.FormulaRate("k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s", k=20.0, phi=0.5, q=1.0)


def scenario() -> smc.Scenario:
    return smc.Scenario(disturbances=[smc.StepDisturbance(at=0.2, amplitude=-40.0)], duration=0.3)


def test_a_callable_law_is_the_formula_of_its_operations() -> None:
    """`q s` as a callable and as a formula: the same bits in `simulate`,
    for the 2-SMC and the first-order SMC, a bare function or a
    `CallableRate`; the adaptive power rate agrees with its formula within
    rounding (Python's `tanh` and `**` against the crate's)."""
    sc = scenario()
    for make in (smc.Reaching2Smc, smc.SmcReaching):
        want = smc.simulate(make(reaching=smc.FormulaRate("q*s", q=5.0)), sc)
        for law in (linear, smc.CallableRate(linear)):
            got = smc.simulate(make(reaching=law), sc)
            assert np.array_equal(got.u, want.u) and np.array_equal(got.y_true, want.y_true)
    got = smc.simulate(smc.Reaching2Smc(reaching=adaptive), sc)
    want = smc.simulate(smc.Reaching2Smc(reaching=ADAPTIVE), sc)
    assert np.max(np.abs(got.y_true - want.y_true)) <= 1e-6
    assert got.metrics()["settling_time"] == pytest.approx(want.metrics()["settling_time"], abs=1e-4)


def test_a_users_loop_equals_simulate_with_a_callable_law() -> None:
    """`step` in a plain Python loop on the plant gives `simulate`'s
    commands bit for bit, the callable called at each step."""
    calls = []

    def law(s: float) -> float:
        calls.append(s)
        return adaptive(s)

    ctrl = smc.Reaching2Smc(reaching=law)
    sc = smc.Scenario(duration=0.05)
    res = smc.simulate(ctrl, sc)
    n_sim = len(calls)
    assert n_sim >= sc.n_samples
    plant = sc.plant
    plant.reset()
    ctrl.reset()
    y, y_dot = plant.output(0.0, 0.0)
    us = []
    for k in range(sc.n_samples):
        r, r_dot, r_ddot = sc.reference.eval(k * sc.dt)
        o = ctrl.step(r, y, y_dot, r_dot=r_dot, r_ddot=r_ddot)
        us.append(o.u)
        y, y_dot = plant.step(min(max(o.u, -12.0), 12.0), sc.dt, t=k * sc.dt, substeps=sc.substeps)
    assert np.array_equal(np.array(us), res.u)


def test_the_law_is_checked_when_built() -> None:
    with pytest.raises(TypeError, match="`reaching`"):
        smc.CallableRate(3.0)  # type: ignore[arg-type]
    for bad, what in [
        (lambda s: s + 1.0, r"rate\(0\)|<lambda>\(0\)"),
        (lambda s: -s, "sign of s"),
        (lambda s: s if abs(s) < 1e5 else math.inf, "finite"),
        (lambda s: "fast", "not a float"),
        (lambda s: s if abs(s) < 100.0 else 1.0 / 0.0, "raised"),
    ]:
        with pytest.raises(ValueError, match="`reaching`"):
            smc.CallableRate(bad)
        with pytest.raises(ValueError, match="`reaching`"):
            smc.Reaching2Smc(reaching=bad)
    law = smc.CallableRate(adaptive)
    assert law.name == "adaptive" and law.func is adaptive and law.rate(2.0) == adaptive(2.0)
    assert smc.CallableRate(linear, name="q s").name == "q s"
    assert "CallableRate(" in repr(law)


def test_an_exception_in_the_law_is_raised_by_step_and_simulate() -> None:
    state = {"armed": False}

    def law(s: float) -> float:
        if state["armed"]:
            raise ZeroDivisionError("boom")
        return 5.0 * s

    ctrl = smc.Reaching2Smc(reaching=law)
    ctrl.step(1000.0, 0.0, 0.0)
    state["armed"] = True
    with pytest.raises(ZeroDivisionError, match="boom"):
        ctrl.step(1000.0, 10.0, 0.0)
    with pytest.raises(ZeroDivisionError, match="boom"):
        smc.simulate(ctrl, smc.Scenario(duration=0.01))
    state["armed"] = False
    assert math.isfinite(ctrl.step(1000.0, 20.0, 0.0).u)


def test_paths_that_need_data_refuse_naming_reaching() -> None:
    ctrl = smc.Reaching2Smc(reaching=adaptive)
    sc = smc.Scenario(duration=0.05)
    refusals = [
        ctrl.to_json,
        ctrl.to_dict,
        lambda: pickle.dumps(ctrl),
        lambda: pickle.dumps(smc.CallableRate(adaptive)),
        lambda: ctrl.to_rust("f32"),
        lambda: ctrl.with_float("f32"),
        lambda: ctrl.with_observer(smc.ModelObserver(4096)),
        lambda: ctrl.with_shaper(1000.0, 1e5),
        lambda: smc.montecarlo(ctrl, sc, 4, uncertainty=0.1),
        lambda: smc.sweep(ctrl, sc, {"lambda1": [50.0]}),
        lambda: smc.sweep_factory(lambda lambda1: ctrl, sc, lambda1=[50.0]),
        lambda: smc.SimulationResult.from_arrays([0.0, 1e-4], [1.0, 1.0], [0.0, 0.0], [0.0, 0.0], controller=ctrl),
    ]
    for refuse in refusals:
        with pytest.raises(ValueError, match="`reaching`"):
            refuse()
    with concurrent.futures.ThreadPoolExecutor(1) as pool, pytest.raises(ValueError, match="`reaching`"):
        smc.montecarlo(ctrl, sc, 4, uncertainty=0.1, executor=pool, shards=2)
    with pytest.raises(ValueError, match="`discretisation`"):
        smc.Reaching2Smc(reaching=adaptive, discretisation="implicit")
    res = smc.simulate(ctrl, sc)
    with pytest.raises(ValueError, match="callable"):
        res.controller()
    assert "<Reaching2Smc with a reaching law given as a Python callable>" == repr(ctrl)
