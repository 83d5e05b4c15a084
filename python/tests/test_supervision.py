"""Encoder supervision and encoder faults from Python: `with_supervision`,
`step_count`, `fault` and `clear_fault` on a controller, `Sensor(fault=...)`
in a simulation, and the errors that name the parameter."""

from __future__ import annotations

import json

import numpy as np
import pytest

import smc

CPR, BITS = 65536, 16
SENSOR_FAULT, FAULT, COASTING = 128, 4, 64


def supervised() -> smc.Controller:
    return smc.Prrl2Smc().with_observer(smc.ModelObserver(CPR, counter_bits=BITS)).with_supervision()


def test_a_stuck_count_latches_until_cleared() -> None:
    c = supervised()
    assert c.fault is None and c.supervision == {"dmax": 800.0}
    count, stuck_at = 0, 1500
    flagged = None
    for k in range(3000):
        if k < stuck_at:
            count = (count + min(k // 10, 109)) % (1 << BITS)
        out = c.step_count(1000.0, count)
        c.applied(out.u)
        if flagged is None and out.status & SENSOR_FAULT:
            flagged = k
            assert out.status & FAULT
    assert c.fault == "stuck"
    assert flagged is not None and stuck_at < flagged <= stuck_at + 200
    assert out.u == 0.0 and out.status & COASTING
    c.clear_fault()
    assert c.fault is None
    out = c.step_count(1000.0, count)
    assert not out.status & SENSOR_FAULT


def test_sensor_faults_in_a_simulation() -> None:
    drive = smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=CPR, counter_bits=BITS, fault={"kind": "stuck", "at": 0.2}),
        substeps=10,
        measure_y_dot=False,
    )
    res = smc.simulate(supervised(), drive)
    status = np.asarray(res.status).astype(int)
    t = np.asarray(res.t)
    first = t[np.flatnonzero(status & SENSOR_FAULT)[0]]
    assert 0.2 < first <= 0.22
    assert res.u[-1] == 0.0
    assert np.max(np.asarray(res.y_true)[t >= 0.2]) <= 1.1 * 1000.0
    # unsupervised, the same fault runs the motor away
    plain = smc.Prrl2Smc().with_observer(smc.ModelObserver(CPR, counter_bits=BITS))
    away = smc.simulate(plain, drive)
    assert np.max(np.asarray(away.y_true)) > 2000.0


def test_setup_json_and_errors() -> None:
    c = supervised()
    assert json.loads(c.to_json())["supervision"] == {"dmax": 800.0}
    assert "supervision" not in json.loads(smc.Prrl2Smc().to_json())
    assert smc.Controller.from_json(c.to_json()).supervision == {"dmax": 800.0}
    assert c.with_supervision(enabled=False).supervision is None
    with pytest.raises(ValueError, match="supervision"):
        smc.Prrl2Smc().with_supervision()
    with pytest.raises(ValueError, match="count"):
        smc.Prrl2Smc().step_count(1000.0, 0)
    with pytest.raises(ValueError, match="fault"):
        smc.Sensor(encoder_cpr=CPR, fault={"kind": "melted", "at": 0.1})
    with pytest.raises(ValueError, match="sensor.fault"):
        smc.Sensor(fault={"kind": "stuck", "at": 0.1})


def test_no_false_trip_in_a_2000_run_monte_carlo() -> None:
    """The supervised PRRL 2-SMC behind the model observer on the drive
    through its 16-bit encoder, 2000 drives drawn within +-20 % of every
    parameter, 0 -> 1000 rpm: no run latches a sensor fault, and every run
    settles; the column is not constant by construction (a stuck encoder
    in the same Monte Carlo trips every run)."""
    drive = smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=CPR, counter_bits=BITS),
        substeps=10,
        measure_y_dot=False,
        duration=0.25,
    )
    res = smc.montecarlo(supervised(), drive, n_runs=2000, uncertainty=0.2, seed=7, progress=False)
    assert res.n_runs == 2000
    assert not np.any(res["sensor_fault"]), np.flatnonzero(res["sensor_fault"])[:10]
    assert np.all(np.isfinite(res["settling_time"]))
    summary = res.summary()
    assert summary.n_sensor_fault == 0 and summary.n_settled == 2000
    stuck = smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=CPR, counter_bits=BITS, fault={"kind": "stuck", "at": 0.1}),
        substeps=10,
        measure_y_dot=False,
        duration=0.25,
    )
    tripped = smc.montecarlo(supervised(), stuck, n_runs=20, uncertainty=0.2, seed=7, progress=False)
    assert np.all(tripped["sensor_fault"])
    assert "sensor fault latched" in str(tripped.summary())
