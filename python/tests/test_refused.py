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


# -- identification -----------------------------------------------------------

K, TD, T = 0.822, 0.009, 0.1418  # the paper's FOPDT, krpm/V, s, s


def _angle_rev(t: np.ndarray, du: float, at: float) -> np.ndarray:
    """Shaft angle (rev) of the FOPDT stepped by ``du`` V at ``at``: the
    integral of its speed, in closed form."""
    g = K * 1000.0 * du / 60.0  # rev/s
    a = np.maximum(t - at - TD, 0.0)
    return np.asarray(g * (a - T * (1.0 - np.exp(-a / T))))


def _edge_counted(cpr: int, dt: float, du: float = 6.0, at: float = 0.05, end: float = 1.55) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The speed as edge counting over periods of ``dt`` measures it."""
    t = np.arange(round(end / dt) + 1) * dt
    counts = np.floor(_angle_rev(t, du, at) * cpr)
    y = np.diff(counts, prepend=0.0) / cpr / dt * 60.0
    u = np.where(t >= at, du, 0.0)
    return t, y, u


def test_a_quantised_edge_count_warns_and_its_lag_is_corrected() -> None:
    # 2048 counts/rev over 1 ms: 29.3 rpm per count
    t, y, u = _edge_counted(2048, 1e-3)
    with pytest.warns(UserWarning, match="the log is quantised") as rec:
        plain = smc.identify_step(t, y, u=u)
    assert "edge_count_dt" in str(rec[0].message)
    assert plain.quantum == pytest.approx(60.0 / 2.048)
    assert plain.edge_lag == 0.0
    with pytest.warns(UserWarning, match="the log is quantised"):
        fixed = smc.identify_step(t, y, u=u, edge_count_dt=1e-3)
    # the lag: T ln((e^(dt/T) - 1) / (dt/T)), half a period to first order
    x = 1e-3 / fixed.fopdt.t
    assert fixed.edge_lag == pytest.approx(fixed.fopdt.t * math.log(math.expm1(x) / x), rel=1e-12)
    assert fixed.edge_lag == pytest.approx(5e-4, rel=0.01)
    assert fixed.fopdt.td == pytest.approx(plain.fopdt.td - fixed.edge_lag, rel=1e-9)
    assert abs(fixed.fopdt.td - TD) < abs(plain.fopdt.td - TD)
    assert abs(fixed.fopdt.td / TD - 1.0) < 0.03, fixed
    assert fixed.fopdt.k == plain.fopdt.k and fixed.fopdt.t == plain.fopdt.t


def test_a_fine_edge_count_does_not_warn_and_the_lag_is_all_of_the_bias() -> None:
    # 2^20 counts/rev: 0.06 rpm per count, 0.001 % of the step
    t, y, u = _edge_counted(2**20, 1e-3)
    plain = smc.identify_step(t, y, u=u)
    fixed = smc.identify_step(t, y, u=u, edge_count_dt=1e-3)
    assert plain.quantum is None
    assert abs(plain.fopdt.td / TD - 1.0) > 0.05  # half a period of 9 ms
    assert abs(fixed.fopdt.td / TD - 1.0) < 0.005, fixed
    with pytest.raises(ValueError, match="edge_count_dt"):
        smc.identify_step(t, y, u=u, edge_count_dt=0.0)


def test_a_gain_that_depends_on_the_step_size_warns() -> None:
    # friction as a dead zone of 0.5 V: y = k (u - 0.5) at steady state,
    # stepped from 2 V to 6 V: y0 / u0 = 0.75 k
    h, at = 1e-4, 0.05
    t = np.arange(15000) * h
    a = np.maximum(t - at - TD, 0.0)
    y = K * 1000.0 * (1.5 + 4.0 * (1.0 - np.exp(-a / T)))
    u = np.where(t >= at, 6.0, 2.0)
    with pytest.warns(UserWarning, match="the gain depends on the step size") as rec:
        id_ = smc.identify_step(t, y, u=u)
    assert "-25.0 %" in str(rec[0].message) and "0.500 V" in str(rec[0].message), rec[0].message
    assert id_.fopdt.k == pytest.approx(K, rel=1e-6)
    assert id_.offset_gain == pytest.approx(0.75 * K, rel=1e-6)
    # without the dead zone the gains agree: no warning (warnings are errors here)
    y = K * 1000.0 * (2.0 + 4.0 * (1.0 - np.exp(-a / T)))
    assert smc.identify_step(t, y, u=u).offset_gain is None


def test_a_staircase_of_two_step_sizes_warns_of_friction() -> None:
    """0 -> 3 V -> 6 V, each level held ten time constants, on a plant with
    a 0.5 V dead zone: the last step is fitted (k exact), and the gain at
    3 V, k (3 - 0.5) / 3, warns that the gain depends on the step size."""
    h, a1, a2 = 1e-4, 0.05, 1.5
    t = np.arange(30000) * h

    def resp(at: float) -> np.ndarray:
        return 1.0 - np.exp(-np.maximum(t - at - TD, 0.0) / T)

    u = np.where(t >= a2, 6.0, np.where(t >= a1, 3.0, 0.0))
    y = K * 1000.0 * (2.5 * resp(a1) + 3.0 * resp(a2))
    with pytest.warns(UserWarning, match="the gain depends on the step size") as rec:
        id_ = smc.identify_step(t, y, u=u)
    assert "from u0 = 3 V" in str(rec[0].message), rec[0].message
    assert "0.500 V" in str(rec[0].message), rec[0].message
    assert id_.steps == 2 and id_.t_step == a2 and id_.step == 3.0
    assert id_.fopdt.k == pytest.approx(K, rel=1e-4)
    assert id_.offset_gain == pytest.approx(K * 2.5 / 3.0, rel=1e-4)
    # no dead zone: no warning (warnings are errors here)
    y = K * 1000.0 * (3.0 * resp(a1) + 3.0 * resp(a2))
    assert smc.identify_step(t, y, u=u).offset_gain is None
