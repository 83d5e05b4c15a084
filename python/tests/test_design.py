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
    args: dict[str, float] = dict(u_max=24.0, uncertainty=0.2, speed=2000.0, load=1500.0, bandwidth=40.0)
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
    # Dmax from the uncertainty: (0.2 + 0.2) Bn speed + load
    m = smc.NominalModel.from_fopdt(*OWN)
    assert g["dmax"] == pytest.approx(0.4 * m.bn * 2.0 + 1500.0)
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
        smc.Design(f, dmax=100.0)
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
