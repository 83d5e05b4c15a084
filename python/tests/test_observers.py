"""The encoder observers from Python: stepped on their own, as a
controller's observer in a simulation, validated inputs, plain data."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

import smc


def drive_scenario(cpr: int = 65536, bits: int = 16, **kw: object) -> smc.Scenario:
    return smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=cpr, counter_bits=bits),
        substeps=10,
        measure_y_dot=False,
        **kw,  # type: ignore[arg-type]
    )


def test_tracking_observer_follows_a_constant_speed() -> None:
    # 600 rpm = 10 rev/s = 10,000 counts/s at 1000 counts/rev: 1 count/sample at 1 kHz... here 10 kHz
    obs = smc.TrackingObserver(1000, counter_bits=16, dt=1e-4, bandwidth=500.0)
    counts = (np.arange(20000) * 1.0).astype(np.int64) % 65536  # 1 count per sample
    y, y_dot, d = obs.update_many(counts)
    # 1 count per 100 us = 10,000 counts/s = 10 rev/s = 600 rpm
    assert abs(float(np.mean(y[-1000:])) - 600.0) < 1e-6
    assert abs(float(np.mean(y_dot[-1000:]))) < 1e-3
    assert np.all(d == 0.0)
    assert obs.estimate[0] == pytest.approx(600.0)


def test_model_observer_uses_the_applied_voltage() -> None:
    a = smc.ModelObserver(65536)
    b = smc.ModelObserver(65536)
    assert a.bandwidth == pytest.approx(320.0)  # 2 x the design's 160 rad/s
    a.update(0)
    b.update(0)
    a.apply(0.0)
    b.apply(12.0)
    ya = a.update(0)[0]
    yb = b.update(0)[0]
    assert yb > ya
    with pytest.raises(ValueError, match="`u` has 2 samples"):
        a.update_many([1, 2, 3], u=[0.0, 1.0])


def test_observer_in_closed_loop_removes_the_chattering() -> None:
    sc = drive_scenario(duration=0.5)
    base = smc.simulate(smc.Prrl2Smc(), sc).metrics()
    ctl = smc.Prrl2Smc().with_observer(smc.ModelObserver(65536, counter_bits=16))
    assert ctl.observer is not None and ctl.observer["kind"] == "model"
    res = smc.simulate(ctl, sc)
    m = res.metrics()
    assert set(smc.CHATTERING_NAMES) <= set(m)
    assert m["std_u"] <= 0.01 < base["std_u"]
    assert m["chattering_index"] <= 100.0 < base["chattering_index"]
    assert abs(m["steady_state_error"]) <= 0.5
    # every sample was observed (status bit ESTIMATED_SPEED = 32)
    assert np.all(res.status & 32)


def test_with_observer_round_trips_and_pickles() -> None:
    ctl = smc.Eker2Smc().with_observer(smc.TrackingObserver(8192, counter_bits=16))
    back = smc.Controller.from_json(ctl.to_json())
    assert back.to_json() == ctl.to_json()
    assert pickle.loads(pickle.dumps(ctl)).to_json() == ctl.to_json()
    assert json.loads(ctl.to_json())["observer"] == {
        "kind": "tracking",
        "cpr": 8192,
        "counter_bits": 16,
        "bandwidth": None,
    }
    assert ctl.with_observer(None).observer is None


def test_bad_parameters_name_themselves() -> None:
    with pytest.raises(ValueError, match="cpr"):
        smc.ModelObserver(0)
    with pytest.raises(TypeError, match="cpr"):
        smc.ModelObserver(1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="counter_bits"):
        smc.TrackingObserver(1000, counter_bits=40)
    with pytest.raises(ValueError, match="bandwidth"):
        smc.TrackingObserver(1000, bandwidth=-5.0)
    with pytest.raises(ValueError, match="bandwidth"):
        smc.ModelObserver(1000, bandwidth=math.nan)
    with pytest.raises(ValueError, match="dt"):
        smc.ModelObserver(1000, dt=0.0)
    with pytest.raises(ValueError, match="count"):
        smc.TrackingObserver(1000).update(-1)
    with pytest.raises(ValueError, match="counter_bits"):
        smc.Sensor(encoder_cpr=100, counter_bits=1)
    # the observer's dt must be the controller's
    with pytest.raises(ValueError, match="dt"):
        smc.Prrl2Smc().with_observer(smc.ModelObserver(1000, dt=2e-4))
    # the observer's encoder must be the scenario's
    ctl = smc.Prrl2Smc().with_observer(smc.ModelObserver(8192, counter_bits=16))
    with pytest.raises(ValueError, match="sensor.encoder_cpr"):
        smc.simulate(ctl, drive_scenario(65536, 16, duration=0.01))
    with pytest.raises(ValueError, match="sensor.counter_bits"):
        smc.simulate(ctl, drive_scenario(8192, 32, duration=0.01))
    with pytest.raises(ValueError, match="sensor.encoder_cpr"):
        smc.montecarlo(ctl, drive_scenario(65536, 16, duration=0.01), n_runs=2)
    with pytest.raises(ValueError, match="chattering_window"):
        smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.01)).metrics(chattering_window=0.0)


def test_feed_forward_removes_the_load_offset() -> None:
    load = smc.StepDisturbance(at=0.25, amplitude=3.7e-3)  # N m on the drive's load
    sc = smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=65536, counter_bits=16),
        reference=smc.ConstantReference(1500.0),
        disturbances=[load],
        substeps=10,
        duration=0.6,
        measure_y_dot=False,
    )
    offsets = []
    for ff in (False, True):
        obs = smc.ModelObserver(65536, counter_bits=16, feed_forward=ff)
        assert json.loads(obs.to_json())["feed_forward"] is ff
        res = smc.simulate(smc.Prrl2Smc().with_observer(obs), sc)
        tail = res.t > 0.5
        offsets.append(float(np.mean((res.r - res.y_true)[tail])))
    assert abs(offsets[0]) > 2.0 and abs(offsets[1]) < 0.5, offsets


def test_an_absurd_command_leaves_the_model_observer_finite() -> None:
    obs = smc.ModelObserver(65536, counter_bits=16)
    ref = smc.ModelObserver(65536, counter_bits=16)
    counts = np.arange(4000) // 10  # a slow, steady turn
    for k, c in enumerate(counts[:2000]):
        obs.update(int(c))
        ref.update(int(c))
        obs.apply(1e308 if k == 1000 else 1.0)
        ref.apply(1.0)
    # the absurd command is a fault, taken as 0 V like a non-finite one
    y, y_dot, d = obs.update_many(counts[2000:], np.ones(2000))
    assert np.isfinite(y).all() and np.isfinite(y_dot).all() and np.isfinite(d).all()
    zero = smc.ModelObserver(65536, counter_bits=16)
    for k, c in enumerate(counts[:2000]):
        zero.update(int(c))
        zero.apply(0.0 if k == 1000 else 1.0)
    y0, yd0, d0 = zero.update_many(counts[2000:], np.ones(2000))
    np.testing.assert_array_equal(y, y0)
    np.testing.assert_array_equal(d, d0)
    # a large but possible command is integrated
    one, hundred = smc.ModelObserver(65536, counter_bits=16), smc.ModelObserver(65536, counter_bits=16)
    for o, u in ((one, 1.0), (hundred, 100.0)):
        o.update(0)
        o.apply(u)
    assert hundred.update(0)[1] == pytest.approx(100.0 * one.update(0)[1], rel=1e-9)


def test_feed_forward_on_a_pid_is_refused() -> None:
    # the PID has no equivalent control to take the disturbance estimate
    for pid in (smc.PidZn(), smc.Pid(kp=18.0, ki=1000.0, kd=0.05)):
        with pytest.raises(ValueError, match="feed_forward"):
            pid.with_observer(smc.ModelObserver(65536, counter_bits=16, feed_forward=True))
        # without feed-forward the observer feeds the PID
        assert pid.with_observer(smc.ModelObserver(65536, counter_bits=16)).observer is not None
    assert smc.Prrl2Smc().with_observer(smc.ModelObserver(65536, counter_bits=16, feed_forward=True)).observer


def modulo_scenario(modulus: int | None, **kw: object) -> smc.Scenario:
    """The drive read through a 1000-line encoder (4000 counts per
    revolution) on a 16-bit timer, counting modulo `modulus` when given."""
    return smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=4000, counter_bits=16, counter_modulus=modulus),
        substeps=10,
        measure_y_dot=False,
        **kw,  # type: ignore[arg-type]
    )


def test_a_counter_of_any_modulus() -> None:
    # 1000 rpm at 10 kHz on 4000 counts per revolution: 6.67 counts per
    # sample, the counter modulo 4000 wraps 33 times in 2 s
    n = np.floor(np.arange(20000) * (4000 * 1000 / 60 * 1e-4)).astype(np.int64)
    for cls in (smc.ModelObserver, smc.TrackingObserver):
        mod = cls(4000, counter_bits=16, counter_modulus=4000)
        wide = cls(4000, counter_bits=32)
        assert mod.counter_modulus == 4000 and wide.counter_modulus is None
        a, b = mod.update_many(n % 4000), wide.update_many(n)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
        assert abs(float(np.mean(a[0][-5000:])) - 1000.0) < 0.5
        assert json.loads(mod.to_json())["counter_modulus"] == 4000
        assert "counter_modulus" not in json.loads(wide.to_json())
    # in closed loop: the loop of the 16-bit counter, bit for bit, and
    # the supervision does not trip on the wrap
    for supervised in (False, True):
        runs = []
        for m in (None, 4000):
            ctl = smc.Prrl2Smc().with_observer(smc.ModelObserver(4000, counter_bits=16, counter_modulus=m))
            if supervised:
                ctl = ctl.with_supervision()
            runs.append(smc.simulate(ctl, modulo_scenario(m, duration=1.0)))
        np.testing.assert_array_equal(runs[0].u, runs[1].u)
        np.testing.assert_array_equal(runs[0].status, runs[1].status)
        assert not np.any(runs[1].status & 128)  # SENSOR_FAULT
    sensor = smc.Sensor(encoder_cpr=4000, counter_bits=16, counter_modulus=4000)
    assert json.loads(sensor.to_json())["counter_modulus"] == 4000
    assert "counter_modulus" not in json.loads(smc.Sensor(encoder_cpr=4000).to_json())
    assert smc.Sensor.from_json(sensor.to_json()) == sensor
    text = smc.Design.paper().to_rust("prrl", encoder=(4000, 16, 4000))
    assert "Encoder::new(4000, 16)?.modulo(4000)?" in text
    assert "modulo" not in smc.Design.paper().to_rust("prrl", encoder=(4000, 16))


def test_a_bad_counter_modulus_is_refused_by_name() -> None:
    for bad in (0, 1, 70000):
        with pytest.raises(ValueError, match="counter_modulus"):
            smc.ModelObserver(4000, counter_bits=16, counter_modulus=bad)
        with pytest.raises(ValueError, match="counter_modulus"):
            smc.TrackingObserver(4000, counter_bits=16, counter_modulus=bad)
        with pytest.raises(ValueError, match="counter_modulus"):
            smc.Sensor(encoder_cpr=4000, counter_bits=16, counter_modulus=bad)
    with pytest.raises(TypeError, match="counter_modulus"):
        smc.Sensor(encoder_cpr=4000, counter_modulus=4000.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="counter_modulus"):
        smc.Design.paper().to_rust("prrl", encoder=(4000, 16, 1))
    # a counter too short for the scenario's speeds (2000 rpm: 13.3
    # counts per sample, half of 26 is less)
    with pytest.raises(ValueError, match="sensor.counter_modulus.*counter of modulus 26"):
        modulo_scenario(26, duration=0.01)
    modulo_scenario(27, duration=0.01)
    # the observer's counter must be the sensor's
    ctl = smc.Prrl2Smc().with_observer(smc.ModelObserver(4000, counter_bits=16, counter_modulus=4000))
    with pytest.raises(ValueError, match="sensor.counter_modulus"):
        smc.simulate(ctl, modulo_scenario(None, duration=0.01))
    with pytest.raises(ValueError, match="sensor.counter_modulus"):
        smc.simulate(ctl, modulo_scenario(4001, duration=0.01))
