"""Every invalid argument raises ValueError or TypeError naming the
parameter; nothing raises PanicException or crashes the interpreter."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import smc

NAN, INF = float("nan"), float("inf")
SCEN = smc.Scenario(duration=0.01)

# (id, call, exception, a fragment of the message that names the parameter)
CASES: list[tuple[str, Callable[[], Any], type[Exception], str]] = [
    # controllers: out of range, non-finite, wrong type
    ("prrl alpha>1", lambda: smc.Prrl2Smc(alpha=1.5), ValueError, "alpha"),
    ("prrl alpha=0", lambda: smc.Prrl2Smc(alpha=0.0), ValueError, "alpha"),
    ("prrl k<0", lambda: smc.Prrl2Smc(k=-1.0), ValueError, "`k`"),
    ("prrl beta nan", lambda: smc.Prrl2Smc(beta=NAN), ValueError, "beta"),
    ("prrl kd 0", lambda: smc.Prrl2Smc(kd=0.0), ValueError, "kd"),
    ("prrl kp inf", lambda: smc.Prrl2Smc(kp=INF), ValueError, "kp"),
    ("prrl ks<0", lambda: smc.Prrl2Smc(ks=-0.1), ValueError, "ks"),
    ("prrl lambda1 nan", lambda: smc.Prrl2Smc(lambda1=NAN), ValueError, "lambda1"),
    ("prrl omega 0", lambda: smc.Prrl2Smc(omega=0.0), ValueError, "omega"),
    ("prrl dt 0", lambda: smc.Prrl2Smc(dt=0.0), ValueError, "dt"),
    ("prrl dt -1", lambda: smc.Prrl2Smc(dt=-1e-4), ValueError, "dt"),
    ("prrl u_max inf", lambda: smc.Prrl2Smc(u_max=INF), ValueError, "u_max"),
    ("prrl kp str", lambda: smc.Prrl2Smc(kp="40"), TypeError, "kp"),  # type: ignore[arg-type]
    ("prrl model wrong", lambda: smc.Prrl2Smc(model=3.0), TypeError, "model"),  # type: ignore[arg-type]
    ("prrl estimator wrong", lambda: smc.Prrl2Smc(estimator=smc.Tanh(1.0)), TypeError, "estimator"),  # type: ignore[arg-type]
    ("prrl estimator dt", lambda: smc.Prrl2Smc(estimator=smc.FilteredDifference(dt=1e-3)), ValueError, "estimator"),
    ("prrl levant lambda0 0", lambda: smc.Prrl2Smc(estimator=smc.Levant(1e6, lambda0=0.0)), ValueError, "lambda0"),
    ("prrl unknown kw", lambda: smc.Prrl2Smc(kk=1.0), TypeError, "kk"),  # type: ignore[call-arg]
    ("prrl positional", lambda: smc.Prrl2Smc(40.0), TypeError, "positional"),  # type: ignore[misc]
    ("eker switching wrong", lambda: smc.Eker2Smc(switching=smc.PowerRate()), TypeError, "switching"),  # type: ignore[arg-type]
    ("smc k_sw 0", lambda: smc.Smc(k_sw=0.0), ValueError, "k_sw"),
    ("smc lc nan", lambda: smc.Smc(lc=NAN), ValueError, "lc"),
    ("st k1 nan", lambda: smc.SuperTwisting(k1=NAN), ValueError, "k1"),
    ("pid kp<0", lambda: smc.Pid(kp=-1.0, ki=0.0, kd=0.0), ValueError, "kp"),
    ("pid missing", lambda: smc.Pid(kp=1.0), TypeError, "ki"),  # type: ignore[call-arg]
    ("pidzn method", lambda: smc.PidZn(method="magic"), ValueError, "method"),
    ("pidzn td 0", lambda: smc.PidZn(td=0.0), ValueError, "td"),
    ("reaching2smc missing", lambda: smc.Reaching2Smc(), TypeError, "reaching"),  # type: ignore[call-arg]
    ("from_json bad", lambda: smc.Controller.from_json("{"), ValueError, "text"),
    ("from_json unknown field", lambda: smc.Controller.from_json('{"controller": {"kind": "prrl", "kk": 1}}'), ValueError, "text"),
    # laws and switching functions
    ("tanh omega 0", lambda: smc.Tanh(0.0), ValueError, "omega"),
    ("tanh omega str", lambda: smc.Tanh("1"), TypeError, "omega"),  # type: ignore[arg-type]
    ("saturation phi<0", lambda: smc.Saturation(-1.0), ValueError, "phi"),
    ("smooth delta nan", lambda: smc.Smooth(NAN), ValueError, "delta"),
    ("powerrate alpha", lambda: smc.PowerRate(alpha=1.0), ValueError, "alpha"),
    ("doublepower alpha1", lambda: smc.DoublePower(1.0, 1.0, 1.0, 0.5), ValueError, "alpha1"),
    ("constantrate eps", lambda: smc.ConstantRate(0.0), ValueError, "eps"),
    ("exponential q", lambda: smc.Exponential(1.0, -1.0), ValueError, "q"),
    ("eval str", lambda: smc.Tanh(1.0)("x"), TypeError, "x"),
    ("eval bool", lambda: smc.Sign()(True), TypeError, "x"),
    ("rate object", lambda: smc.PowerRate().rate(object()), TypeError, "s"),
    ("linear surface shapes", lambda: smc.LinearSurface().s(np.zeros(3), np.zeros(4)), ValueError, "e_dot"),
    ("pid surface e nan", lambda: smc.PidSurface().step(NAN, 0.0), ValueError, "e"),
    ("pid surface beta 0", lambda: smc.PidSurface(beta=0.0), ValueError, "beta"),
    # models
    ("model cn 0", lambda: smc.NominalModel(1.0, 1.0, 0.0), ValueError, "cn"),
    ("model an<0", lambda: smc.NominalModel(-1.0, 1.0, 1.0), ValueError, "an"),
    ("model bn nan", lambda: smc.NominalModel(1.0, NAN, 1.0), ValueError, "bn"),
    ("fopdt t 0", lambda: smc.Fopdt(t=0.0), ValueError, "`t`"),
    ("fopdt zn method", lambda: smc.Fopdt().ziegler_nichols("x"), ValueError, "method"),
    # references, disturbances, sensor, uncertainty
    ("square period 0", lambda: smc.SquareReference(1500.0, 100.0, 0.0), ValueError, "period"),
    ("step nan", lambda: smc.StepReference(final_value=NAN), ValueError, "final_value"),
    ("ramp slope", lambda: smc.RampReference(0.0, -1.0, 0.0, 100.0), ValueError, "slope"),
    ("smooth shape", lambda: smc.SmoothStepReference(0, 1, 0, 1, shape="cubic"), ValueError, "shape"),
    ("smooth duration", lambda: smc.SmoothStepReference(0, 1, 0, 0.0), ValueError, "duration"),
    ("reference eval 2d", lambda: smc.StepReference().eval(np.zeros((2, 2))), ValueError, "t"),
    ("pulse width", lambda: smc.PulseDisturbance(0.0, 0.1, 0.2, 1.0), ValueError, "width"),
    ("sine freq", lambda: smc.SineDisturbance(1.0, 0.0), ValueError, "frequency"),
    ("noise rms", lambda: smc.NoiseDisturbance(-1.0, 100.0), ValueError, "rms"),
    ("noise seed<0", lambda: smc.NoiseDisturbance(1.0, 100.0, seed=-1), ValueError, "seed"),
    ("noise seed huge", lambda: smc.NoiseDisturbance(1.0, 100.0, seed=2**64), ValueError, "seed"),
    ("noise seed float", lambda: smc.NoiseDisturbance(1.0, 100.0, seed=1.5), TypeError, "seed"),  # type: ignore[arg-type]
    ("sensor noise", lambda: smc.Sensor(noise_rms=-1.0), ValueError, "noise_rms"),
    ("sensor cpr 0", lambda: smc.Sensor(encoder_cpr=0), ValueError, "encoder_cpr"),
    ("sensor cpr str", lambda: smc.Sensor(encoder_cpr="1"), TypeError, "encoder_cpr"),  # type: ignore[arg-type]
    ("sensor delay", lambda: smc.Sensor(delay_samples=-2), ValueError, "delay_samples"),
    ("uniform bound", lambda: smc.UniformUncertainty(da_max=-1.0), ValueError, "da_max"),
    ("fixed nan", lambda: smc.FixedUncertainty(dc=NAN), ValueError, "dc"),
    # differentiators and plants
    ("filtered tau<0", lambda: smc.FilteredDifference(tau=-1.0), ValueError, "tau"),
    ("levant l 0", lambda: smc.Levant(0.0), ValueError, "`l`"),
    ("levant substeps 0", lambda: smc.Levant(1.0, substeps=0), ValueError, "substeps"),
    ("update_many str", lambda: smc.FilteredDifference().update_many("abc"), TypeError, "ys"),
    ("plant dt 0", lambda: smc.NominalPlant().step(1.0, 0.0), ValueError, "dt"),
    ("plant u nan", lambda: smc.NominalPlant().step(NAN, 1e-4), ValueError, "`u`"),
    ("plant substeps 0", lambda: smc.NominalPlant().step(1.0, 1e-4, substeps=0), ValueError, "substeps"),
    ("fopdt plant h", lambda: smc.FopdtPlant().step(1.0, 1e-3), ValueError, "dt"),
    ("drive la", lambda: smc.DrivePlant(la=0.0), ValueError, "la"),
    ("fopdt plant td", lambda: smc.FopdtPlant(td=-1.0), ValueError, "td"),
    # scenario and simulate
    ("scenario dt 0", lambda: smc.Scenario(dt=0.0), ValueError, "dt"),
    ("scenario duration nan", lambda: smc.Scenario(duration=NAN), ValueError, "duration"),
    ("scenario duration tiny", lambda: smc.Scenario(duration=1e-9), ValueError, "duration"),
    ("scenario substeps 0", lambda: smc.Scenario(substeps=0), ValueError, "substeps"),
    ("scenario substeps float", lambda: smc.Scenario(substeps=2.5), TypeError, "substeps"),  # type: ignore[arg-type]
    ("scenario limit", lambda: smc.Scenario(actuator_limit=-1.0), ValueError, "actuator_limit"),
    ("scenario disturbances", lambda: smc.Scenario(disturbances=[1.0]), TypeError, "disturbances"),
    ("scenario disturbances not seq", lambda: smc.Scenario(disturbances=3), TypeError, "disturbances"),
    ("scenario plant", lambda: smc.Scenario(plant=smc.NominalModel.paper()), TypeError, "plant"),  # type: ignore[arg-type]
    ("scenario uncertainty on fopdt", lambda: smc.Scenario(plant=smc.FopdtPlant(), uncertainty=smc.FixedUncertainty(1.0)), ValueError, "uncertainty"),
    ("scenario dc too negative", lambda: smc.Scenario(uncertainty=smc.FixedUncertainty(dc=-1000.0)), ValueError, "dc"),
    ("simulate dt mismatch", lambda: smc.simulate(smc.Prrl2Smc(dt=1e-3), SCEN), ValueError, "dt"),
    ("simulate wrong controller", lambda: smc.simulate(smc.Tanh(1.0), SCEN), TypeError, "controller"),  # type: ignore[arg-type]
    ("simulate wrong scenario", lambda: smc.simulate(smc.Prrl2Smc(), {}), TypeError, "scenario"),  # type: ignore[arg-type]
    ("metrics band", lambda: smc.simulate(smc.Prrl2Smc(), SCEN).metrics(band=0.0), ValueError, "band"),
    ("metrics window", lambda: smc.simulate(smc.Prrl2Smc(), SCEN).metrics(window=NAN), ValueError, "window"),
    ("metrics eps", lambda: smc.simulate(smc.Prrl2Smc(), SCEN).metrics(reaching_eps=-1.0), ValueError, "reaching_eps"),
    # metric functions: empty, mismatched, non-finite, unsorted
    ("iae empty", lambda: smc.iae([], []), ValueError, "t"),
    ("iae mismatch", lambda: smc.iae([0.0, 1.0, 2.0], [0.0, 1.0]), ValueError, "e"),
    ("iae nan", lambda: smc.iae([0.0, 1.0], [1.0, NAN]), ValueError, "e"),
    ("ise unsorted", lambda: smc.ise([0.0, 0.0], [1.0, 1.0]), ValueError, "t"),
    ("itae 2d", lambda: smc.itae(np.zeros((2, 2)), np.zeros((2, 2))), ValueError, "t"),
    ("rise final=initial", lambda: smc.rise_time([0, 1], [0, 1], 1.0, 1.0), ValueError, "final_value"),
    ("rise initial str", lambda: smc.rise_time([0, 1], [0, 1], "a", 1.0), TypeError, "initial"),  # type: ignore[arg-type]
    ("settling band", lambda: smc.settling_time([0, 1], [0, 1], 0.0, 1.0, band=0.0), ValueError, "band"),
    ("overshoot y str", lambda: smc.overshoot("abc", 0.0, 1.0), TypeError, "y"),
    ("tv short", lambda: smc.total_variation([1.0]), ValueError, "u"),
    ("energy mismatch", lambda: smc.control_energy([0.0, 1.0], [1.0, 2.0, 3.0]), ValueError, "u"),
    ("reaching eps", lambda: smc.reaching_time([0.0, 1.0], [1.0, 0.0], -1.0), ValueError, "eps"),
    ("sse window", lambda: smc.steady_state_error([0.0, 1.0], [1.0, 1.0], [0.0, 1.0], 0.0), ValueError, "window"),
    ("recovery band", lambda: smc.disturbance_recovery([0.0, 1.0], [1.0, 1.0], 1.0, 0.0, 0.0), ValueError, "band"),
    # identification
    ("identify short", lambda: smc.identify_step([0.0, 1.0], [0.0, 1.0], 6.0), ValueError, "t"),
    ("identify mismatch", lambda: smc.identify_step(np.arange(10.0), np.arange(9.0), 6.0), ValueError, "y"),
    ("identify step 0", lambda: smc.identify_step(np.arange(10.0), np.arange(10.0), 0.0), ValueError, "step"),
    ("identify nan", lambda: smc.identify_step(np.arange(10.0), np.r_[np.arange(9.0), NAN], 6.0), ValueError, "y"),
    ("identify flat", lambda: smc.identify_step(np.arange(10.0), np.zeros(10), 6.0), ValueError, "y"),
    # Monte Carlo and sweeps
    ("mc n_runs<0", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, -1), ValueError, "n_runs"),
    ("mc n_runs float", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2.5), TypeError, "n_runs"),  # type: ignore[arg-type]
    ("mc bound", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, da_max=-1.0), ValueError, "da_max"),
    ("mc bound nan", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, dc_max=NAN), ValueError, "dc_max"),
    ("mc seed", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, seed=-5), ValueError, "seed"),
    ("mc threads 0", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, n_threads=0), ValueError, "n_threads"),
    ("mc executor", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, executor=object()), TypeError, "executor"),  # type: ignore[arg-type]
    ("mc shards 0", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, executor=__import__("concurrent.futures").futures.ThreadPoolExecutor(1), shards=0), ValueError, "shards"),
    ("mc shards without executor", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, shards=-1), ValueError, "shards"),
    ("mc on fopdt", lambda: smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(plant=smc.FopdtPlant(), duration=0.01), 2, da_max=1.0), ValueError, "da_max"),
    ("mc dt mismatch", lambda: smc.montecarlo(smc.Prrl2Smc(dt=1e-3), SCEN, 2), ValueError, "dt"),
    ("sweep unknown", lambda: smc.sweep(smc.Prrl2Smc(), SCEN, kk=[1.0]), ValueError, "kk"),
    ("sweep empty axis", lambda: smc.sweep(smc.Prrl2Smc(), SCEN, k=[]), ValueError, "k"),
    ("sweep bad value", lambda: smc.sweep(smc.Prrl2Smc(), SCEN, alpha=[0.5, 2.0]), ValueError, "alpha"),
    ("sweep dt", lambda: smc.sweep(smc.Prrl2Smc(), SCEN, dt=[1e-4]), ValueError, "dt"),
    ("sweep no axes", lambda: smc.sweep(smc.Prrl2Smc(), SCEN), ValueError, "`axes`: a sweep needs at least one axis"),
    ("native sweep columns", lambda: smc._native.sweep(smc.Prrl2Smc(), SCEN, ["k"], np.zeros((2, 2))), ValueError, "values"),
    ("run_seed negative", lambda: smc.run_seed(-1, 0), ValueError, "base"),
    # interop
    ("coeff third order", lambda: smc.model_from_coefficients([1.0], [1.0, 2.0, 3.0, 4.0]), ValueError, "den"),
    ("coeff num not constant", lambda: smc.model_from_coefficients([1.0, 2.0], [1.0, 2.0, 3.0]), ValueError, "num"),
    ("coeff num zero", lambda: smc.model_from_coefficients([0.0], [1.0, 2.0, 3.0]), ValueError, "num"),
    ("coeff nan", lambda: smc.model_from_coefficients([1.0], [1.0, NAN, 3.0]), ValueError, "den"),
    ("coeff empty", lambda: smc.model_from_coefficients([], [1.0, 2.0, 3.0]), ValueError, "num"),
    ("coeff str", lambda: smc.model_from_coefficients("1", [1.0, 2.0, 3.0]), TypeError, "num"),
    ("coeff negative gain", lambda: smc.model_from_coefficients([-1.0], [1.0, 2.0, 3.0]), ValueError, "num"),
    ("coeff unstable", lambda: smc.model_from_coefficients([1.0], [1.0, -2.0, 3.0]), ValueError, "den"),
    ("coeff unit", lambda: smc.model_from_coefficients([1.0], [1.0, 2.0, 3.0], speed_unit="rad/s"), ValueError, "speed_unit"),
    ("tf object", lambda: smc.model_from_transfer_function(3.0), TypeError, "tf"),
    # each names the argument the user gave, and states the rule it breaks
    ("scenario duration below dt", lambda: smc.Scenario(dt=1.0, duration=0.5), ValueError, "`duration` must lie in [dt"),
    ("mc absolute bound", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, uncertainty_abs={"an": -1.0}), ValueError, "`uncertainty_abs.an` must be finite and non-negative"),
    ("mc bound twice", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, uncertainty={"an": 0.01}, uncertainty_abs={"an": 50.0}), ValueError, "`uncertainty_abs.an`: `an` has a relative bound in `uncertainty` too"),
    ("mc relative bound", lambda: smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, uncertainty={"an": 1.5}), ValueError, "`uncertainty.an` must be a fraction in [0, 1)"),
    ("perturbed relative", lambda: smc.FopdtPlant().perturbed({"k": 1.5}), ValueError, "`relative.k` must be a signed fraction with |f| < 1, got 1.5"),
    ("perturbed absolute", lambda: smc.FopdtPlant().perturbed(absolute={"td": NAN}), ValueError, "`absolute.td` must be finite"),
    ("perturbed unknown", lambda: smc.FopdtPlant().perturbed({"kk": 0.1}), ValueError, "`relative`: the fopdt plant has no parameter `kk`"),
    ("identify edge_count_dt", lambda: smc.identify_step(np.arange(20.0), 1 - np.exp(-np.arange(20.0) / 3), 1.0, edge_count_dt=-1.0), ValueError, "`edge_count_dt` must be positive"),
    ("identify step past the log", lambda: smc.identify_step(np.arange(20.0), 1 - np.exp(-np.arange(20.0) / 3), 1.0, t_step=15.0), ValueError, "`t_step` (15 s) leaves 5 samples"),
    ("step_count negative", lambda: smc.Prrl2Smc().with_observer(smc.TrackingObserver(4096)).step_count(1000.0, -5), ValueError, "`count` must be an integer"),
    ("design encoder_cpr negative", lambda: smc.Design(smc.Fopdt(), dmax=5.0, encoder_cpr=-1), ValueError, "`encoder_cpr` must be an integer"),
    ("from_arrays None", lambda: smc.SimulationResult.from_arrays(np.arange(4.0), np.ones(4), np.ones(4), [None] * 4), TypeError, "`u` must be a 1-D array of numbers, not list of object"),
    ("from_arrays text", lambda: smc.SimulationResult.from_arrays(np.arange(4.0), ["a"] * 4, np.ones(4), np.ones(4)), TypeError, "`r` must be a 1-D array of numbers, not list of <U1"),
    ("f32 export of a number lost in f32", lambda: smc.Prrl2Smc(dt=1e-300).to_rust("f32"), ValueError, "`dt` must be positive"),
]


@pytest.mark.parametrize("call, exc, fragment", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_argument_raises_and_names_it(call: Callable[[], Any], exc: type[Exception], fragment: str) -> None:
    with pytest.raises(exc) as info:
        call()
    assert type(info.value) in (ValueError, TypeError), type(info.value)
    # pyo3 0.30 names the argument of a failed conversion in a PEP 678 note
    # ("while processing 'kp'"), printed under the message in a traceback.
    text = "\n".join([str(info.value), *getattr(info.value, "__notes__", [])])
    assert fragment in text, text


def test_non_finite_step_inputs_fault_instead_of_raising() -> None:
    c = smc.Prrl2Smc()
    good = c.step(1000.0, 0.0, 0.0)
    bad = c.step(NAN, 0.0, 0.0)
    assert bad.status & 4 and bad.u == good.u
    assert np.isfinite(c.step(1000.0, INF).u)
