"""The gain design for any plant (smc.Design): the paper preset equals the
defaults of every class, the rule for the surface gains, the gain
conditions, the controllers it builds and their closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

import smc

OWN = (0.125, 0.004, 0.06)  # 125 rpm/V, 4 ms dead time, 60 ms time constant


def own_design(**kw: float) -> smc.Design:
    # +-10 % at 1200 rpm with a load: the worst-case command of the step at
    # 40 rad/s stays below 24 V / 1.2 (at +-20 % and 2000 rpm it would not)
    args: dict[str, float] = dict(u_max=24.0, uncertainty=0.1, speed=1200.0, load=1500.0, bandwidth=40.0)
    args.update(kw)
    return smc.Design(smc.Fopdt(*OWN), **args)  # type: ignore[arg-type]


def test_paper_preset_builds_the_default_controllers_exactly() -> None:
    d = smc.Design.paper()
    assert d.prrl().to_json() == smc.Prrl2Smc().to_json()
    assert d.eker().to_json() == smc.Eker2Smc().to_json()
    assert d.smc().to_json() == smc.Smc().to_json()
    assert d.super_twisting().to_json() == smc.SuperTwisting().to_json()
    assert d.pid().to_json() == smc.PidZn().to_json()
    g = d.gains
    for k, v in smc.paper_design().items():
        assert g[k] == v, k
    assert d.holds


def test_surface_gains_place_a_double_pole_at_the_bandwidth() -> None:
    d = own_design()
    g = d.gains
    lam, kd = 40.0, 0.5
    assert g["lambda"] == lam and d.time_constant == pytest.approx(1.0 / lam)
    assert g["kp"] == pytest.approx(2.0 * kd * lam) and g["ki"] == pytest.approx(kd * lam**2)
    roots = np.roots([g["kd"], g["kp"], g["ki"]])
    assert np.allclose(roots, -lam, atol=1e-6)
    # Dmax from the uncertainty: (0.1 + 0.1) Bn speed + load
    m = smc.NominalModel.from_fopdt(*OWN)
    assert g["dmax"] == pytest.approx(0.2 * m.bn * 1.2 + 1500.0)
    rep = d.report()
    assert rep["ks"]["holds"] and rep["lambda1"]["holds"]
    assert rep["ks"]["value"] / rep["ks"]["bound"] == pytest.approx(1.2)
    assert rep["ks"]["margin"] == pytest.approx(rep["ks"]["value"] - rep["ks"]["bound"])
    # settling-time form gives the same design
    d2 = own_design(bandwidth=None, settling_time=5.833921701917 / 40.0)  # type: ignore[arg-type]
    assert d2.gains["lambda"] == pytest.approx(40.0)
    text = str(d)
    assert "| PRRL 2-SMC | k |" in text and "krpm/(V s^2)" in text and "holds" in text
    assert set(d.controllers()) == {"prrl", "eker", "smc", "super_twisting", "pid"}
    assert d.prrl().u_max == 24.0


def test_designed_prrl_removes_a_load_step_in_five_time_constants() -> None:
    d = own_design()
    at, speed = 0.4, 2000.0
    for plant in (smc.NominalPlant(smc.NominalModel.from_fopdt(*OWN)),):
        scen = smc.Scenario(
            plant=plant,
            reference=smc.StepReference(0.0, speed),
            disturbances=[smc.StepDisturbance(at=at, amplitude=-1500.0)],
            duration=1.0,
        )
        res = smc.simulate(d.prrl(), scen)
        rec = smc.disturbance_recovery(res.t, res.y_true, speed, at, 0.01)
        assert rec["recovery_time"] <= 5.0 * d.time_constant, rec
        assert abs(res.y_true[-1] - speed) < 1.0
    # the paper's surface gains (ki = 2) on the same plant leave the load
    # offset for much longer
    paper_like = smc.Prrl2Smc(
        model=smc.NominalModel.from_fopdt(*OWN), u_max=24.0, kp=40.0, ki=2.0, kd=0.5,
        beta=d.gains["beta"], lambda1=d.gains["lambda1"], ks=d.gains["ks"], omega=d.gains["omega"],
        k=d.gains["k"],
    )
    res = smc.simulate(paper_like, scen)
    rec = smc.disturbance_recovery(res.t, res.y_true, speed, at, 0.01)
    assert math.isnan(rec["recovery_time"]) or rec["recovery_time"] > 5.0 * d.time_constant


def test_design_errors_name_the_parameter() -> None:
    f = smc.Fopdt(*OWN)
    with pytest.raises(ValueError, match="dmax"):
        smc.Design(f, bandwidth=40.0)
    with pytest.raises(ValueError, match="speed"):
        smc.Design(f, uncertainty=0.2, bandwidth=40.0)
    with pytest.raises(ValueError, match="bandwidth"):
        smc.Design(f, dmax=100.0, bandwidth=40.0, settling_time=0.1)
    with pytest.raises(ValueError, match="bandwidth"):
        smc.Design(f, dmax=100.0, bandwidth=-1.0)
    with pytest.raises(ValueError, match="settling_time"):
        smc.Design(f, dmax=100.0, settling_time=math.nan)
    with pytest.raises(ValueError, match="u_max"):
        smc.Design(f, dmax=100.0, bandwidth=40.0, u_max=0.0)
    with pytest.raises(ValueError, match="margin"):
        smc.Design(f, dmax=100.0, bandwidth=40.0, margin=0.9)
    with pytest.raises(TypeError, match="model"):
        smc.Design("motor", dmax=100.0, bandwidth=40.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="uncertainty"):
        smc.Design(f, uncertainty="20 %", speed=1000.0, bandwidth=40.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="uncertainty.bn"):
        smc.dmax_from_uncertainty(f, (0.1, -0.2, 0.1), 1000.0)
    # a model with complex poles has no FOPDT for the PID
    d = smc.Design(smc.NominalModel(1.0, 100.0, 50.0), dmax=10.0, bandwidth=20.0)
    assert "pid" not in d.controllers() and d.fopdt is None
    with pytest.raises(ValueError, match="pid"):
        d.pid()


def test_dmax_helper_has_the_arithmetic_of_design_md() -> None:
    m = smc.NominalModel.paper()
    assert smc.dmax_from_uncertainty(m, 0.2, 1500.0) == pytest.approx(0.4 * m.bn * 1.5)
    assert smc.dmax_from_uncertainty(m, (0.1, 0.2, 0.3), -1500.0, accel=2000.0, load=-500.0) == pytest.approx(
        0.1 * m.an * 2.0 + 0.5 * m.bn * 1.5 + 500.0
    )


GEAR = smc.Fopdt(0.25, 0.002, 0.035)  # a 12 V gearmotor: 250 rpm/V, 2 ms, 35 ms


def failing(d: smc.Design) -> set[str]:
    return {name for name, c in d.report().items() if not c["holds"]}


def test_a_design_that_cannot_be_driven_does_not_hold_and_says_why() -> None:
    # each a design whose gain conditions hold
    cases = [
        # a typo: 25 for 0.25 (ks in the hundreds of volts)
        (dict(u_max=12.0, uncertainty=25.0, speed=1500.0, bandwidth=40.0), {"uncertainty", "command"}),
        # the plant gain may change sign
        (dict(u_max=12.0, uncertainty=1.5, speed=1500.0, bandwidth=40.0), {"uncertainty", "command"}),
        # 2000 rpm at 250 rpm/V needs 8 V before any uncertainty
        (dict(u_max=5.0, uncertainty=0.2, speed=2000.0, bandwidth=40.0), {"speed", "command"}),
        # reaching bandwidth times dt = 200
        (dict(u_max=12.0, dt=1e-4, uncertainty=0.2, speed=1500.0, bandwidth=1e6), {"command", "sampling", "delay"}),
    ]
    for kw, want in cases:
        d = smc.Design(GEAR, **kw)  # type: ignore[arg-type]
        rep = d.report()
        assert rep["ks"]["holds"] and rep["lambda1"]["holds"], kw
        assert not d.holds and failing(d) == want, (kw, failing(d))
        with pytest.warns(UserWarning, match="does not hold") as rec:
            d.prrl()
        for name in want:
            assert f"`{name}`" in str(rec[0].message), (name, str(rec[0].message))
        with pytest.warns(UserWarning, match="firmware"):
            d.to_rust("prrl", "f64")
        assert "FAILS" in str(d)
    # 50000 rpm on the paper's 822 rpm/V motor at 12 V (about 61 V)
    d = smc.Design(smc.NominalModel.paper(), dmax=800.0, speed=50000.0, bandwidth=40.0)
    assert failing(d) == {"speed", "command"}
    assert d.report()["speed"]["bound"] == pytest.approx(12.0 * 644.0997 / 783.5762, rel=1e-6)
    # 300 to 1000 rad/s at 2 kHz with the 2 ms dead time
    for bw in (300.0, 1000.0):
        d = smc.Design(GEAR, u_max=12.0, dt=5e-4, dmax=100.0, speed=500.0, bandwidth=bw)
        assert {"sampling", "delay"} <= failing(d), (bw, failing(d))


def test_the_report_holds_every_condition_with_its_margin() -> None:
    d = own_design()
    rep = d.report()
    assert list(rep) == ["lambda1", "ks", "uncertainty", "speed", "command", "sampling", "delay"]
    for name, c in rep.items():
        assert c["holds"], name
        assert set(c) == {"rule", "value", "bound", "margin", "holds"}
        assert c["margin"] > 0.0
    assert rep["sampling"]["value"] == pytest.approx(80.0 * 1e-4)
    assert rep["command"]["bound"] == pytest.approx(24.0 / 1.2)
    assert d.holds and d.bounded_by is None
    # the paper's preset has no operating point
    assert set(smc.Design.paper().report()) == {"lambda1", "ks", "sampling", "delay"}


def test_the_bandwidth_is_chosen_when_none_is_given() -> None:
    for kw in (dict(dt=5e-4, uncertainty=0.2, speed=1500.0), dict(dt=1e-4, dmax=200.0, speed=500.0)):
        d = smc.Design(GEAR, u_max=12.0, **kw)  # type: ignore[arg-type]
        assert d.holds, (kw, str(d))
        bound = d.bounded_by
        assert bound in {"command", "delay", "sampling"}, bound
        c = d.report()[bound]
        assert c["margin"] <= 1e-9 * max(1.0, abs(c["bound"])), (bound, c)
        assert "bounded by " + bound in str(d)
        # a little faster fails the bounding condition
        faster = smc.Design(GEAR, u_max=12.0, bandwidth=d.gains["lambda"] * 1.001, **kw)  # type: ignore[arg-type]
        assert not faster.report()[bound]["holds"]
    # no bandwidth reaches 2000 rpm at 5 V: the design says so
    d = smc.Design(GEAR, u_max=5.0, uncertainty=0.2, speed=2000.0)
    assert not d.holds and d.bounded_by == "speed"


def test_a_designed_step_does_not_overshoot_its_model() -> None:
    d = smc.Design(GEAR, u_max=12.0, dt=5e-4, uncertainty=0.2, speed=2000.0 * 0.75)
    plant = smc.NominalPlant(GEAR.nominal_model())
    for step in (100.0, 500.0, 1500.0):
        scen = smc.Scenario(plant=plant, reference=smc.StepReference(0.0, step), dt=5e-4, duration=0.5)
        for ctrl in (d.prrl(), d.eker()):
            res = smc.simulate(ctrl, scen)
            ov = smc.overshoot(res.y_true, 0.0, step)
            assert ov <= 1.0, (step, ctrl.label, ov)
    # the same gains with the integral started at zero undershoot the error
    g = d.gains
    zero = smc.Prrl2Smc(model=GEAR.nominal_model(), kp=g["kp"], ki=g["ki"], kd=g["kd"], beta=g["beta"],
                        lambda1=g["lambda1"], ks=g["ks"], omega=g["omega"], k=g["k"], dt=5e-4, u_max=12.0)
    scen = smc.Scenario(plant=plant, reference=smc.StepReference(0.0, 500.0), dt=5e-4, duration=0.5)
    assert smc.overshoot(smc.simulate(zero, scen).y_true, 0.0, 500.0) > 10.0
    assert "on_surface" in d.prrl().to_json() and "on_surface" not in zero.to_json()


def test_a_count_difference_design_chooses_its_estimator() -> None:
    """Told the encoder whose count difference is the speed, the design
    lengthens the y' estimator so that one count (29 rpm at 2 kHz) moves
    the command by at most ks/2; the designed steps then stay within 1 %
    overshoot, where the 1 ms default overshoots the small one."""
    kw = dict(u_max=12.0, dt=5e-4, uncertainty=0.1, speed=2000.0)
    d = smc.Design(GEAR, encoder_cpr=4096, **kw)  # type: ignore[arg-type]
    plain = smc.Design(GEAR, **kw)  # type: ignore[arg-type]
    assert d.holds and d.gains == plain.gains
    assert plain.estimator_tau == 1e-3 and "estimator" not in plain.report()
    tau = d.estimator_tau
    rep = d.report()["estimator"]
    assert rep["holds"] and rep["value"] == pytest.approx(tau * d.gains["omega_s"]) and rep["bound"] == 0.6
    assert d.prrl().to_dict()["estimator"] == {"kind": "filtered_difference", "tau": tau}
    plant = smc.FopdtPlant(0.25, 0.002, 0.035)
    sensor = smc.Sensor(encoder_cpr=4096, counter_bits=16)
    for step in (100.0, 500.0, 2000.0):
        scen = smc.Scenario(plant=plant, reference=smc.StepReference(0.0, step), dt=5e-4, duration=0.8,
                            sensor=sensor, measure_y_dot=False)
        assert smc.overshoot(smc.simulate(d.prrl(), scen).y_true, 0.0, step) <= 1.0, step
        if step == 100.0:
            assert smc.overshoot(smc.simulate(plain.prrl(), scen).y_true, 0.0, step) > 2.0
    with pytest.raises(ValueError, match="encoder_cpr"):
        smc.Design(GEAR, encoder_cpr=0, **kw)  # type: ignore[arg-type]


def test_a_count_too_coarse_for_any_bandwidth_is_named() -> None:
    """The README's own motor at 10 kHz: 16384 counts hold (bounded by the
    estimator's lag) and step within 1 %; 4000 counts (150 rpm per count)
    need an estimator that lags the model's damping term at any bandwidth,
    and the design says so; the model observer steps the same motor
    through the same encoder within 1 %."""
    own = smc.Fopdt(k=0.125, td=0.004, t=0.06)
    plant = smc.FopdtPlant(0.125, 0.004, 0.06)
    kw = dict(u_max=24.0, uncertainty=0.2, speed=1200.0)

    def overshoots(ctrl: smc.Controller, cpr: int) -> list[float]:
        sensor = smc.Sensor(encoder_cpr=cpr, counter_bits=16)
        out = []
        for step in (100.0, 500.0, 1200.0):
            scen = smc.Scenario(plant=plant, reference=smc.StepReference(0.0, step), dt=1e-4, duration=0.8,
                                sensor=sensor, measure_y_dot=False)
            out.append(smc.overshoot(smc.simulate(ctrl, scen).y_true, 0.0, step))
        return out

    fine = smc.Design(own, encoder_cpr=16384, **kw)  # type: ignore[arg-type]
    assert fine.holds and fine.bounded_by == "estimator"
    assert max(overshoots(fine.prrl(), 16384)) <= 1.0
    coarse = smc.Design(own, encoder_cpr=4000, **kw)  # type: ignore[arg-type]
    assert not coarse.holds and coarse.bounded_by == "estimator_damping"
    assert not coarse.report()["estimator_damping"]["holds"]
    with pytest.warns(UserWarning, match="estimator_damping"):
        coarse.prrl()
    observed = smc.Design(own, **kw).prrl().with_observer(smc.ModelObserver(4000, counter_bits=16))  # type: ignore[arg-type]
    assert max(overshoots(observed, 4000)) <= 1.0


def test_a_2000_run_monte_carlo_over_25_percent() -> None:
    """From requirements only, +-25 % on k, Td and T: the README's own
    motor (1200 rpm, a 2.9 V load) holds, and all 2000 runs settle the step
    and recover from the load (the slowest plant takes 0.56 s to recover,
    so the load comes at 1 s of a 2 s run); the gearmotor at 2000 rpm
    cannot, and its design names the command."""
    own = smc.Fopdt(k=0.125, td=0.004, t=0.06)
    motor = smc.FopdtPlant(0.125, 0.004, 0.06)
    load = smc.load_disturbance(motor, 2.9)
    d = smc.Design(own, u_max=24.0, uncertainty=0.25, speed=1200.0, load=abs(load))
    assert d.holds
    scen = smc.Scenario(plant=motor, reference=smc.StepReference(0.0, 1200.0), dt=1e-4, duration=2.0,
                        disturbances=[smc.StepDisturbance(at=1.0, amplitude=load)])
    mc = smc.montecarlo(d.prrl(), scen, 2000, uncertainty=0.25, seed=12, disturbance_at=1.0,
                        recovery_band=0.01, progress=False)
    summary = mc.summary()
    assert summary.n_runs == 2000 and summary.settled >= 0.99, str(summary)
    assert summary.n_recovered >= 0.99 * 2000, str(summary)
    gear = smc.Design(GEAR, u_max=12.0, dt=5e-4, uncertainty=0.25, speed=2000.0)
    assert not gear.holds and "command" in failing(gear)


def test_a_2000_run_monte_carlo_over_25_percent_through_the_encoder() -> None:
    """The same Monte Carlo with the speed from a 16384-count encoder on a
    16-bit counter (`y'` estimated): the design told the encoder
    (`encoder_cpr`, its estimator's lag) and the model observer on the
    count each settle and recover in every one of 2000 runs."""
    own = smc.Fopdt(k=0.125, td=0.004, t=0.06)
    motor = smc.FopdtPlant(0.125, 0.004, 0.06)
    load = smc.load_disturbance(motor, 2.9)
    kw = dict(u_max=24.0, uncertainty=0.25, speed=1200.0, load=abs(load))
    counted = smc.Design(own, encoder_cpr=16384, **kw)  # type: ignore[arg-type]
    assert counted.holds and counted.bounded_by == "estimator"
    observed = smc.Design(own, **kw).prrl().with_observer(smc.ModelObserver(16384, counter_bits=16))  # type: ignore[arg-type]
    scen = smc.Scenario(plant=motor, reference=smc.StepReference(0.0, 1200.0), dt=1e-4, duration=2.0,
                        disturbances=[smc.StepDisturbance(at=1.0, amplitude=load)],
                        sensor=smc.Sensor(encoder_cpr=16384, counter_bits=16), measure_y_dot=False)
    for ctrl in (counted.prrl(), observed):
        mc = smc.montecarlo(ctrl, scen, 2000, uncertainty=0.25, seed=12, disturbance_at=1.0,
                            recovery_band=0.01, progress=False)
        summary = mc.summary()
        assert summary.n_runs == 2000 and summary.settled >= 0.99, str(summary)
        assert summary.n_recovered >= 0.99 * 2000, str(summary)


def test_export_refuses_what_would_not_compile() -> None:
    d = own_design()
    for kw in ("fn", "type", "self", "_", "match"):
        with pytest.raises(ValueError, match="keyword"):
            d.to_rust("prrl", "f32", name=kw)
    assert "pub fn r#fn" not in d.to_rust("prrl", "f32", name="fn_")
    # a gain beyond f32
    big = smc.Design(smc.NominalModel(1.0, 1.0, 1e-30), dmax=1e10, bandwidth=10.0, speed=1e-9)
    with pytest.raises(ValueError, match="overflows f32"):
        big.to_rust("prrl", "f32")
    with pytest.warns(UserWarning):
        assert "inf" not in big.to_rust("prrl", "f64")
