"""Set-point shaping from Python: `Controller.with_shaper`, `Design.shaper`,
their units (rpm/s, rpm/s^2 at the API, krpm in JSON), the errors that
name the parameter, and what the shaping buys in closed loop: a set-point
step (a command from a UART) on the paper's drive behind the model
observer changes the command by less than the switching gain per sample,
without saturating and without overshoot."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import smc

CPR, BITS = 65536, 16


def test_limits_units_json_and_errors() -> None:
    d = smc.Design.paper()
    lim = d.shaper(2000.0)
    g = d.gains
    # a_max = Cn ks / 2, in rpm/s^2 at the API
    cn = d.model.cn
    assert lim["a_max"] == pytest.approx(cn * g["ks"] / 2.0 * 1000.0, rel=1e-12)
    assert 0.0 < lim["v_max"] < d.shaper(1000.0)["v_max"]
    assert d.shaper() == d.shaper(1000.0)
    c = smc.Prrl2Smc().with_shaper(**lim)
    assert c.shaper == pytest.approx(lim, rel=1e-15)
    spec = json.loads(c.to_json())["shaper"]
    assert spec["v_max"] == pytest.approx(lim["v_max"] / 1000.0, rel=1e-15)
    assert smc.Controller.from_json(c.to_json()).to_json() == c.to_json()
    assert pickle.loads(pickle.dumps(c)).to_json() == c.to_json()
    assert "shaper" not in json.loads(smc.Prrl2Smc().to_json())
    assert c.with_shaper(enabled=False).shaper is None
    with pytest.raises(ValueError, match="v_max"):
        smc.Prrl2Smc().with_shaper(0.0, 1e5)
    with pytest.raises(ValueError, match="a_max"):
        smc.Prrl2Smc().with_shaper(1e4, float("nan"))
    with pytest.raises(ValueError, match="a_max"):
        smc.Prrl2Smc().with_shaper(1e4)
    with pytest.raises(ValueError, match="r_max"):
        d.shaper(9000.0)
    with pytest.raises(ValueError, match="r_max"):
        d.shaper(-1.0)


def test_a_step_is_shaped_and_ignores_the_given_derivatives() -> None:
    c = smc.Prrl2Smc().with_shaper(v_max=20_000.0, a_max=500_000.0)
    plain = smc.Prrl2Smc()
    first = c.step(2000.0, 0.0, 0.0)
    # on the shaped reference the first sample sees an error of one sample
    # of acceleration, not the whole step
    assert abs(first.e) < 1e-3 < abs(plain.step(2000.0, 0.0, 0.0).e)
    c.reset()
    again = c.step(2000.0, 0.0, 0.0, r_dot=5e4, r_ddot=1e7)
    assert again.u == first.u


def _step_run(shaped: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = smc.Design.paper()
    c = d.prrl().with_observer(smc.ModelObserver(CPR, counter_bits=BITS))
    if shaped:
        c = c.with_shaper(**d.shaper(2000.0))
    sc = smc.Scenario(
        plant=smc.DrivePlant(),
        sensor=smc.Sensor(encoder_cpr=CPR, counter_bits=BITS),
        reference=smc.StepReference(0.0, 2000.0, at=0.05),
        substeps=10,
        duration=0.4,
        measure_y_dot=False,
    )
    r = smc.simulate(c, sc)
    return np.asarray(r.t), np.asarray(r.u), np.asarray(r.y_true)


def test_a_uart_step_on_the_drive_moves_the_command_less_than_ks() -> None:
    ks = smc.Design.paper().gains["ks"]
    t, u, y = _step_run(shaped=True)
    after = t >= 0.05
    assert np.max(np.abs(np.diff(u[after]))) < ks
    assert np.max(np.abs(u)) < 12.0
    assert np.max(y) <= 2000.0 * 1.01
    assert abs(y[-1] - 2000.0) < 2.0
    # the same step unshaped saturates the command
    _, u0, _ = _step_run(shaped=False)
    assert np.max(np.abs(u0)) == 12.0


def _reversal_overshoots(res: smc.SimulationResult, half_period: float) -> list[float]:
    """The overshoot (% of the step) of each set-point change of a square
    wave after the first, in the direction of the change."""
    t, r, y = np.asarray(res.t), np.asarray(res.r), np.asarray(res.y_true)
    out = []
    for k in range(1, int(round(t[-1] / half_period))):
        seg = (t >= k * half_period) & (t < (k + 1) * half_period)
        new, old = r[seg][-1], r[t < k * half_period][-1]
        sign = np.sign(new - old)
        out.append(max(0.0, float(np.max(sign * (y[seg] - new)))) / abs(new - old) * 100.0)
    return out


def test_later_set_point_steps_of_a_design_do_not_overshoot() -> None:
    """A design from requirements starts on its surface at the first
    sample, so its first step does not overshoot; a later set-point
    change enters the surface away from zero and overshoots by 20-25 %
    (the README's own motor, a square wave). With the design's shaper each
    change stays below 1 %."""
    f = smc.Fopdt(0.125, 0.004, 0.06)
    d = smc.Design(f, u_max=24.0, uncertainty=0.2, speed=1200.0)
    sc = smc.Scenario(plant=smc.FopdtPlant(f.k, f.td, f.t), reference=smc.SquareReference(900.0, 300.0, 0.6),
                      duration=1.8)
    plain = _reversal_overshoots(smc.simulate(d.prrl(), sc), 0.3)
    shaped = _reversal_overshoots(smc.simulate(d.prrl().with_shaper(**d.shaper()), sc), 0.3)
    assert len(plain) == len(shaped) == 5
    assert min(plain) > 15.0
    assert max(shaped) < 1.0
