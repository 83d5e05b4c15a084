"""Runs that cannot be trusted are refused or flagged: a run whose speed
leaves the physical range warns and says why, a sensor whose counter
aliases at the scenario's speeds is refused with the numbers, and an
identification of a quantised or friction-bound log says so."""

from __future__ import annotations

import math

import numpy as np
import pytest

import smc

# -- divergence ---------------------------------------------------------------


def test_a_run_beyond_the_physical_range_warns_and_names_the_cause() -> None:
    # RK4 with a step of 2000 s on the nominal plant: 6.8e22 rpm at the
    # second sample, finite for 16 samples
    with pytest.warns(UserWarning, match=r"diverged at t = 2000 s") as rec:
        res = smc.simulate(smc.Prrl2Smc(dt=2000.0), smc.Scenario(dt=2000.0, duration=2e4))
    msg = str(rec[0].message)
    assert "1e7 rpm" in msg and "substeps" in msg and "RK4" in msg, msg
    assert res.diverged_at == 2000.0
    assert len(res.t) == 1
    assert all(math.isnan(v) for v in res.metrics().values())


def test_an_unstable_loop_at_a_sound_step_names_the_loop() -> None:
    # a proportional gain far too high for 10 ms with an actuator of 1e9 V:
    # the integration is stable (h times the plant's fastest pole is 1.2),
    # the closed loop is not
    c = smc.Pid(kp=4000.0, ki=0.0, kd=0.0, dt=0.01, u_max=1e9)
    with pytest.warns(UserWarning, match=r"closed loop is unstable \(the RK4 step is within"):
        res = smc.simulate(c, smc.Scenario(dt=0.01, duration=5.0, actuator_limit=None))
    assert res.diverged_at == 0.03
    # a load no actuator holds
    sc = smc.Scenario(disturbances=[smc.StepDisturbance(at=0.1, amplitude=-1e8)])
    with pytest.warns(UserWarning, match="a disturbance drives the plant"):
        res = smc.simulate(smc.Prrl2Smc(), sc)
    assert res.diverged_at is not None and res.diverged_at > 0.1


def test_a_sound_run_does_not_warn() -> None:
    # warnings are errors in this suite
    res = smc.simulate(smc.Prrl2Smc(), smc.Scenario())
    assert res.diverged_at is None


# -- aliasing -----------------------------------------------------------------


def test_a_counter_too_short_for_the_speeds_is_refused_with_the_numbers() -> None:
    # 8 bits, 2^20 counts/rev, 10 kHz: 128 counts per sample at most,
    # 60 * 128 / (2^20 * 1e-4) = 73.24 rpm; the step to 1000 rpm needs 2000
    with pytest.raises(ValueError, match="sensor.counter_bits") as err:
        smc.Scenario(sensor=smc.Sensor(encoder_cpr=2**20, counter_bits=8))
    msg = str(err.value)
    for part in ["8-bit", "1048576", "dt = 0.0001 s", "73.2 rpm", "2000 rpm", "13 bits", "1000 rpm"]:
        assert part in msg, (part, msg)
    # the same refusal from JSON, and for the drive with an observer
    with pytest.raises(ValueError, match="73.2 rpm"):
        smc.Scenario.from_json(
            '{"sensor": {"encoder_cpr": 1048576, "counter_bits": 8}, "measure_y_dot": false}'
        )
    with pytest.raises(ValueError, match="73.2 rpm"):
        smc.Scenario(
            plant=smc.DrivePlant(),
            sensor=smc.Sensor(encoder_cpr=2**20, counter_bits=8),
            substeps=10,
            measure_y_dot=False,
        )


def test_a_counter_that_follows_the_speeds_is_accepted() -> None:
    # 13 bits follow 2000 rpm (4096 counts per sample > 3495)
    sc = smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=2**20, counter_bits=13),
        substeps=10,
        measure_y_dot=False,
    )
    ctl = smc.Prrl2Smc().with_observer(smc.ModelObserver(2**20, counter_bits=13))
    res = smc.simulate(ctl, sc)
    assert abs(float(np.mean(res.y_true[-500:])) - 1000.0) < 5.0
    # and the 8-bit counter follows a set point of 30 rpm
    smc.Scenario(
        sensor=smc.Sensor(encoder_cpr=2**20, counter_bits=8),
        reference=smc.ConstantReference(30.0),
    )
