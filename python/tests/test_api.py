"""The objects of the API: evaluation on floats and arrays, stepping,
plain-data round trips, pickling, defaults."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import smc


def test_defaults_are_the_designed_gains() -> None:
    d = smc.paper_design()
    assert (d["kp"], d["ki"], d["kd"], d["beta"], d["k"], d["alpha"]) == (40.0, 2.0, 0.5, 160.0, 20.0, 0.5)
    c = smc.Prrl2Smc().to_dict()["controller"]
    assert c["lambda1"] == d["lambda1"] and c["ks"] == d["ks"] and c["omega"] == d["omega"]
    assert smc.Prrl2Smc().dt == 1e-4 and smc.Prrl2Smc().u_max == 12.0
    assert smc.Eker2Smc().to_dict()["controller"]["switching"] == {"kind": "tanh", "omega": d["omega"]}
    assert smc.Smc().to_dict()["controller"]["switching"] == {"kind": "saturation", "phi": d["phi"]}


def test_switching_and_reaching_are_vectorised() -> None:
    x = np.linspace(-3.0, 3.0, 7)
    np.testing.assert_allclose(smc.Tanh(1.5)(x), np.tanh(x / 1.5), rtol=1e-15)
    np.testing.assert_array_equal(smc.Sign()(x), np.sign(x))
    np.testing.assert_array_equal(smc.Saturation(2.0).eval(x), np.clip(x / 2.0, -1, 1))
    np.testing.assert_allclose(smc.Smooth(0.5)(x), x / (np.abs(x) + 0.5))
    assert smc.Tanh(2.0)(1.0) == pytest.approx(math.tanh(0.5))
    assert isinstance(smc.Sign()(0), float)
    law = smc.PowerRate(k=2.0, alpha=0.5)
    np.testing.assert_allclose(law(x.reshape(7, 1)), (2.0 * np.sqrt(np.abs(x)) * np.sign(x)).reshape(7, 1))
    assert law.reaching_time(0.25) == pytest.approx(0.5)
    assert smc.ConstantRate(3.0)(-2.0) == -3.0
    assert smc.Exponential(2.0, 10.0, smc.Sign())(0.5) == pytest.approx(7.0)
    assert smc.DoublePower(1.0, 2.0, 3.0, 0.5)(4.0) == pytest.approx(22.0)


def test_surfaces() -> None:
    surf = smc.LinearSurface(lc=50.0)
    assert surf.s(0.1, -2.0) == pytest.approx(3.0)
    np.testing.assert_allclose(surf.s(np.array([0.1, 0.0]), np.array([-2.0, 1.0])), [3.0, 1.0])
    pid = smc.PidSurface()
    s, s_dot = pid.step(1.0, 0.0)
    assert s == pytest.approx(40.0 / 160.0) and s_dot == 0.0
    pid.reset()
    assert pid.state == (0.0, 0.0)


def test_controller_step_in_rpm() -> None:
    c = smc.Pid(kp=2.0, ki=10.0, kd=0.0, dt=1e-3)
    out = c.step(1000.0, 0.0)
    assert out.u == pytest.approx(2.01) and out.e == 1.0 and out.status & 16
    c.reset()
    assert c.step(1000.0, 0.0).u == pytest.approx(2.01)
    prrl = smc.Prrl2Smc()
    out = prrl.step(1000.0, 0.0, 0.0)
    assert abs(out.u) <= 12.0 and out.e == 1.0
    est = smc.Prrl2Smc().step(1000.0, 0.0)
    assert est.status & 8


def test_differentiators() -> None:
    d = smc.FilteredDifference(tau=0.1, dt=0.1)
    assert d.update(0.0) == 0.0
    assert d.update(1.0) == pytest.approx(6.321205588, abs=1e-8)
    d.reset()
    assert not d.started
    ramp = smc.FilteredDifference(tau=0.0, dt=1e-3).update_many(np.arange(10) * 1e-3 * 5.0)
    np.testing.assert_allclose(ramp[1:], 5.0)
    lev = smc.Levant(4.0, 0.1)
    lev.update(0.0)
    assert lev.update(1.0) == pytest.approx(0.44)
    assert lev.state[1] == pytest.approx(0.44)


def test_plants_step() -> None:
    p = smc.NominalPlant()
    assert p.state_names == ["y krpm", "y' krpm/s"] or len(p.state_names) == 2
    for _ in range(20000):
        y, _ = p.step(1.0, 1e-4)
    assert y == pytest.approx(822.0, rel=1e-3)  # DC gain 0.822 krpm/V
    p.reset()
    assert p.output() == (0.0, 0.0)
    drive = smc.DrivePlant()
    y, yd = drive.step(6.0, 1e-4, substeps=4)
    assert math.isfinite(y) and len(drive.state) == 5
    assert drive.steady_speed_rpm(6.0) > 0


def test_references_and_disturbances() -> None:
    r, rd, rdd = smc.StepReference(0.0, 1000.0, 0.1).eval(np.array([0.0, 0.1, 0.2]))
    np.testing.assert_array_equal(r, [0.0, 1000.0, 1000.0])
    r, rd, rdd = smc.SmoothStepReference(0.0, 1000.0, 0.0, 1.0).eval(0.5)
    assert r == pytest.approx(500.0) and rd > 0
    assert smc.StepDisturbance(0.1, 5.0).eval(np.array([0.0, 0.2])).tolist() == [0.0, 5.0]
    n = smc.NoiseDisturbance(1.0, 100.0, seed=3)
    np.testing.assert_array_equal(n.eval(np.linspace(0, 1, 11)), n.eval(np.linspace(0, 1, 11)))


@pytest.mark.parametrize(
    "obj",
    [
        smc.Prrl2Smc(k=30.0),
        smc.Eker2Smc(switching=smc.Sign()),
        smc.Reaching2Smc(reaching=smc.DoublePower(1.0, 2.0, 3.0, 0.5)),
        smc.SmcReaching(reaching=smc.Exponential(1.0, 2.0)),
        smc.SuperTwisting(k1=10.0),
        smc.PidZn(method="reaction_curve"),
        smc.Tanh(2.0),
        smc.PowerRate(),
        smc.NominalModel.paper_printed(),
        smc.SquareReference(1500.0, 100.0, 0.2),
        smc.PulseDisturbance(0.0, 0.1, 0.05, 2.0),
        smc.Sensor(noise_rms=1.0, encoder_cpr=1024),
        smc.UniformUncertainty(da_max=1.0, seed=4),
        smc.FopdtPlant(k=1.0),
        smc.DrivePlant(ra=2.5),
        smc.Scenario(duration=0.2, disturbances=[smc.SineDisturbance(1.0, 5.0)]),
    ],
    ids=lambda o: type(o).__name__,
)
def test_pickle_and_json_round_trip(obj: object) -> None:
    back = pickle.loads(pickle.dumps(obj))
    assert type(back) is type(obj)
    assert back.to_json() == obj.to_json()  # type: ignore[attr-defined]
    assert type(type(obj).from_json(obj.to_json())) is type(obj)  # type: ignore[attr-defined]
    assert repr(obj)


def test_scenario_accessors() -> None:
    s = smc.Scenario(plant=smc.FopdtPlant(), reference=smc.ConstantReference(500.0), substeps=3, actuator_limit=None)
    assert isinstance(s.plant, smc.FopdtPlant) and isinstance(s.reference, smc.ConstantReference)
    assert s.substeps == 3 and s.actuator_limit is None and s.n_samples == 5000
    assert isinstance(s.uncertainty, smc.NoUncertainty) and s.sensor.ideal
    assert smc.Scenario.from_json("{}").to_json() == smc.Scenario().to_json()


def test_fopdt_tuning() -> None:
    f = smc.Fopdt()
    ku, pu = f.ultimate_point()
    assert ku == pytest.approx(30.9, abs=0.1) and pu == pytest.approx(0.0351, abs=1e-4)
    kp, ki, kd = f.ziegler_nichols()
    assert kp == pytest.approx(0.6 * ku)
    assert f.nominal_model() == smc.NominalModel.from_fopdt(0.822, 0.009, 0.1418)
    p1, p2 = smc.NominalModel.paper().poles()
    assert p1.real == pytest.approx(-1 / 0.1418, rel=1e-9) and p2.real == pytest.approx(-1 / 0.009, rel=1e-9)


def test_simulate_releases_the_gil() -> None:
    """A Python thread keeps running while Rust simulates (the GIL is
    released)."""
    import threading
    import time

    # long enough to take tens of milliseconds (2e6 steps, 16 MB of y)
    scen = smc.Scenario(duration=200.0)
    ticks: list[float] = []
    stop = threading.Event()

    def ticker() -> None:
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    th = threading.Thread(target=ticker)
    th.start()
    time.sleep(0.01)
    t0 = time.perf_counter()
    smc.simulate(smc.Prrl2Smc(), scen, record=["y_true"])
    t1 = time.perf_counter()
    stop.set()
    th.join()
    during = [t for t in ticks if t0 < t < t1]
    assert t1 - t0 > 0.02
    assert len(during) >= 3, (len(during), t1 - t0)


def test_levant_gains_and_substeps_reach_the_closed_loop() -> None:
    """A Levant differentiator with its own gains and substeps is accepted
    as a controller's estimator, keeps them in the controller's data form,
    and changes the run (y' estimated); the JSON round trip runs the same."""
    import json

    scen = smc.Scenario(duration=0.05, measure_y_dot=False)
    own = smc.Prrl2Smc(estimator=smc.Levant(2.0e6, lambda1=2.0, lambda0=1.3, substeps=4))
    est = json.loads(own.to_json())["estimator"]
    assert est == {"kind": "levant", "l": 2000.0, "lambda1": 2.0, "lambda0": 1.3, "substeps": 4}
    plain = smc.Prrl2Smc(estimator=smc.Levant(2.0e6))
    a, b = smc.simulate(own, scen), smc.simulate(plain, scen)
    assert np.all(np.isfinite(a.u)) and not np.array_equal(a.u, b.u)
    again = smc.simulate(type(own).from_json(own.to_json()), scen)
    np.testing.assert_array_equal(again.u, a.u)
