"""Controllers in f32 (`Controller.with_float`): the controller an f32
firmware build runs (the export's own equality test,
test_export.py, compares them bit for bit), held, stepped, simulated and
studied from Python like an f64 one, and named in its plain data so that
no path runs it in f64 unseen."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import smc


def controllers() -> list[smc.Controller]:
    return [
        smc.Prrl2Smc(),
        smc.Eker2Smc(switching=smc.Sign()),
        smc.Smc(),
        smc.SuperTwisting(discretisation="implicit"),
        smc.PidZn(),
        smc.Prrl2Smc().with_observer(smc.ModelObserver(65536, counter_bits=16)).with_supervision(),
    ]


def test_with_float_round_trips_and_names_the_precision() -> None:
    for c in controllers():
        c32 = c.with_float("f32")
        assert (c.precision, c32.precision) == ("f64", "f32")
        assert type(c32) is type(c)
        assert '"float":"f32"' in c32.to_json() and "float" not in c.to_json()
        for back in (type(c).from_json(c32.to_json()), pickle.loads(pickle.dumps(c32)), eval(repr(c32), vars(smc))):
            assert back.precision == "f32" and back.to_json() == c32.to_json()
        assert c32.with_float("f64").to_json() == c.to_json()
        # a table or a plot of both tells them apart
        assert c32.label == c.label + " (f32)" and "f32" not in c.label
    with pytest.raises(ValueError, match="`float`"):
        smc.Prrl2Smc().with_float("f16")


def test_an_f32_step_rounds_to_f32() -> None:
    """Every output of an f32 step is an f32 (widened exactly), and the
    command is within f32's rounding of the f64 controller's."""
    c64, c32 = smc.Prrl2Smc(), smc.Prrl2Smc().with_float("f32")
    for k in range(200):
        y = 5.0 * k + 1e-7
        a, b = c64.step(1000.0, y), c32.step(1000.0, y)
        for v in (b.u, b.u_eq, b.u_sw, b.s, b.s_dot, b.e, b.e_dot):
            assert float(np.float32(v)) == v
        assert abs(a.u - b.u) <= 1e-4 * 12.0, k
        assert a.status == b.status


def test_simulate_runs_the_f32_controller() -> None:
    """`simulate` runs the f32 controller itself: the response is within
    f32's drift of the f64 one, not its bits, and the result's controller
    is the f32 one."""
    sc = smc.Scenario(disturbances=[smc.StepDisturbance(at=0.25, amplitude=-40.0)], duration=0.4)
    r64 = smc.simulate(smc.Prrl2Smc(), sc)
    r32 = smc.simulate(smc.Prrl2Smc().with_float("f32"), sc)
    assert not np.array_equal(r32.u, r64.u)
    assert np.max(np.abs(r32.y_true - r64.y_true)) <= 1e-3 * 1000.0
    m32, m64 = r32.metrics(), r64.metrics()
    assert abs(m32["settling_time"] - m64["settling_time"]) <= 1e-3
    assert r32.controller().precision == "f32"


def test_monte_carlo_runs_f32_on_the_scalar_path() -> None:
    """The Monte Carlo runs an f32 controller on the scalar path: `auto`
    takes it there (its runs equal `engine="scalar"`'s bit for bit), and
    `engine="batched"` refuses naming the f32 controller."""
    sc = smc.Scenario(duration=0.2)
    c32 = smc.Prrl2Smc().with_float("f32")
    auto = smc.montecarlo(c32, sc, 8, uncertainty=0.1, seed=3)
    scalar = smc.montecarlo(c32, sc, 8, uncertainty=0.1, seed=3, engine="scalar")
    assert np.array_equal(auto["settling_time"], scalar["settling_time"])
    wide = smc.montecarlo(smc.Prrl2Smc(), sc, 8, uncertainty=0.1, seed=3, engine="scalar")
    assert not np.array_equal(auto["settling_time"], wide["settling_time"])
    assert np.allclose(auto["settling_time"], wide["settling_time"], atol=1e-3)
    with pytest.raises(ValueError, match="f32"):
        smc.montecarlo(c32, sc, 8, uncertainty=0.1, seed=3, engine="batched")
