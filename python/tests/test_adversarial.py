"""Adversarial calls across the API: wrong types, NaN and infinities, zero
and negative sample periods, mismatched lengths, huge sizes, wrong enum
strings and malformed JSON. Each must raise ValueError or TypeError whose
message (or PEP 678 note) names the parameter; none may raise pyo3's
PanicException (a BaseException, so it is caught as such here) or crash the
interpreter. The riskiest calls (huge sizes, where a missing check would
mean an allocation failure and an abort) run in a subprocess whose exit
code is checked.

test_errors.py covers the constructors' basic range checks; the cases here
are chosen not to repeat them.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import smc

NAN, INF = float("nan"), float("inf")
SCEN = smc.Scenario(duration=0.01)
CTRL = smc.Prrl2Smc()

Case = tuple[str, Callable[[], Any], type[Exception], str]

CASES: list[Case] = [
    # controller step: wrong types for every input
    ("step r str", lambda: CTRL.step("x", 0.0), TypeError, "r"),  # type: ignore[arg-type]
    ("step y None", lambda: CTRL.step(1.0, None), TypeError, "y"),  # type: ignore[arg-type]
    ("step y_dot str", lambda: CTRL.step(1.0, 0.0, "a"), TypeError, "y_dot"),  # type: ignore[arg-type]
    ("step r_dot list", lambda: CTRL.step(1.0, 0.0, r_dot=[1.0, 2.0]), TypeError, "r_dot"),  # type: ignore[arg-type]
    ("step r_ddot complex", lambda: CTRL.step(1.0, 0.0, r_ddot=1j), TypeError, "r_ddot"),  # type: ignore[arg-type]
    # controllers: NaN / inf / zero or negative dt / wrong objects
    ("eker ks inf", lambda: smc.Eker2Smc(ks=INF), ValueError, "ks"),
    ("eker beta negative", lambda: smc.Eker2Smc(beta=-1.0), ValueError, "beta"),
    ("reaching2smc kd nan", lambda: smc.Reaching2Smc(reaching=smc.PowerRate(), kd=NAN), ValueError, "kd"),
    ("reaching2smc law is a switching fn", lambda: smc.Reaching2Smc(reaching=smc.Tanh(1.0)), TypeError, "reaching"),  # type: ignore[arg-type]
    ("smc_reaching lc negative", lambda: smc.SmcReaching(reaching=smc.PowerRate(), lc=-1.0), ValueError, "lc"),
    ("smc_reaching law None", lambda: smc.SmcReaching(reaching=None), TypeError, "reaching"),  # type: ignore[arg-type]
    ("super_twisting k2 zero", lambda: smc.SuperTwisting(k2=0.0), ValueError, "k2"),
    ("super_twisting dt negative", lambda: smc.SuperTwisting(dt=-1e-4), ValueError, "dt"),
    ("smc dt zero", lambda: smc.Smc(dt=0.0), ValueError, "dt"),
    ("smc switching is a law", lambda: smc.Smc(switching=smc.PowerRate()), TypeError, "switching"),  # type: ignore[arg-type]
    ("pid ki nan", lambda: smc.Pid(kp=1.0, ki=NAN, kd=0.0), ValueError, "ki"),
    ("pid filter n zero", lambda: smc.Pid(kp=1.0, ki=0.0, kd=0.1, n=0.0), ValueError, "`n`"),
    ("pid dt zero", lambda: smc.Pid(kp=1.0, ki=0.0, kd=0.0, dt=0.0), ValueError, "dt"),
    ("pid kd without kp", lambda: smc.Pid(kp=0.0, ki=0.0, kd=0.1), ValueError, "kd"),
    ("pid kp str", lambda: smc.Pid(kp="1", ki=0.0, kd=0.0), TypeError, "kp"),  # type: ignore[arg-type]
    ("pid_zn k negative", lambda: smc.PidZn(k=-1.0), ValueError, "`k`"),
    ("pid_zn method int", lambda: smc.PidZn(method=3), TypeError, "method"),  # type: ignore[arg-type]
    # differentiators, laws, switching functions, surfaces, models
    ("levant l inf", lambda: smc.Levant(INF), ValueError, "`l`"),
    ("levant dt zero", lambda: smc.Levant(1.0, dt=0.0), ValueError, "dt"),
    ("levant substeps huge", lambda: smc.Levant(1.0, substeps=10**6), ValueError, "substeps"),
    ("levant substeps negative", lambda: smc.Levant(1.0, substeps=-1), ValueError, "substeps"),
    ("filtered dt negative", lambda: smc.FilteredDifference(dt=-1.0), ValueError, "dt"),
    ("filtered tau nan", lambda: smc.FilteredDifference(tau=NAN), ValueError, "tau"),
    ("filtered update str", lambda: smc.FilteredDifference().update("x"), TypeError, "y"),  # type: ignore[arg-type]
    ("filtered update_many 2-D", lambda: smc.FilteredDifference().update_many(np.zeros((2, 2))), ValueError, "ys"),
    ("fopdt k nan", lambda: smc.Fopdt(k=NAN), ValueError, "`k`"),
    ("fopdt td inf", lambda: smc.Fopdt(td=INF), ValueError, "td"),
    ("model from_fopdt k zero", lambda: smc.NominalModel.from_fopdt(0.0, 0.01, 0.1), ValueError, "`k`"),
    ("model an str", lambda: smc.NominalModel("1", 1.0, 1.0), TypeError, "an"),  # type: ignore[arg-type]
    ("tanh omega -inf", lambda: smc.Tanh(-INF), ValueError, "omega"),
    ("smooth delta zero", lambda: smc.Smooth(0.0), ValueError, "delta"),
    ("saturation phi nan", lambda: smc.Saturation(NAN), ValueError, "phi"),
    ("power_rate k inf", lambda: smc.PowerRate(k=INF), ValueError, "`k`"),
    ("double_power alpha2 > 1", lambda: smc.DoublePower(1.0, 2.0, 1.0, 1.5), ValueError, "alpha2"),
    ("exponential eps nan", lambda: smc.Exponential(NAN, 1.0), ValueError, "eps"),
    ("constant_rate eps negative", lambda: smc.ConstantRate(-1.0), ValueError, "eps"),
    ("constant_rate switching is a law", lambda: smc.ConstantRate(1.0, switching=smc.PowerRate()), TypeError, "switching"),  # type: ignore[arg-type]
    ("reaching_time s0 str", lambda: smc.PowerRate().reaching_time("a"), TypeError, "s0"),
    ("pid_surface dt zero", lambda: smc.PidSurface(dt=0.0), ValueError, "dt"),
    ("pid_surface step str", lambda: smc.PidSurface().step("a", 0.0), TypeError, "e"),  # type: ignore[arg-type]
    ("linear_surface dt negative", lambda: smc.LinearSurface(dt=-1.0), ValueError, "dt"),
    ("linear_surface lc nan", lambda: smc.LinearSurface(lc=NAN), ValueError, "lc"),
    # plants
    ("plant step dt negative", lambda: smc.NominalPlant().step(1.0, -1e-4), ValueError, "dt"),
    ("plant step d nan", lambda: smc.NominalPlant().step(1.0, 1e-4, d=NAN), ValueError, "`d`"),
    ("plant step substeps huge", lambda: smc.NominalPlant().step(1.0, 1e-4, substeps=10**12), ValueError, "substeps"),
    ("plant model wrong type", lambda: smc.NominalPlant(model=3), TypeError, "model"),  # type: ignore[arg-type]
    # scenario: non-finite, negative dt, huge sizes, wrong objects
    ("scenario dt negative", lambda: smc.Scenario(dt=-1e-4), ValueError, "dt"),
    ("scenario dt inf", lambda: smc.Scenario(dt=INF), ValueError, "dt"),
    ("scenario duration huge", lambda: smc.Scenario(duration=1e12), ValueError, "duration"),
    ("scenario duration inf", lambda: smc.Scenario(duration=INF), ValueError, "duration"),
    ("scenario substeps huge", lambda: smc.Scenario(substeps=10**12), ValueError, "substeps"),
    ("scenario substeps negative", lambda: smc.Scenario(substeps=-1), ValueError, "substeps"),
    ("scenario reference float", lambda: smc.Scenario(reference=3.0), TypeError, "reference"),  # type: ignore[arg-type]
    ("scenario sensor str", lambda: smc.Scenario(sensor="x"), TypeError, "sensor"),  # type: ignore[arg-type]
    ("scenario uncertainty int", lambda: smc.Scenario(uncertainty=1), TypeError, "uncertainty"),  # type: ignore[arg-type]
    ("scenario measure_y_dot str", lambda: smc.Scenario(measure_y_dot="yes"), TypeError, "measure_y_dot"),  # type: ignore[arg-type]
    ("scenario disturbances mixed", lambda: smc.Scenario(disturbances=[smc.StepDisturbance(0.1, 1.0), "x"]), TypeError, "disturbances"),
    ("sensor noise nan", lambda: smc.Sensor(noise_rms=NAN), ValueError, "noise_rms"),
    ("uniform db_max nan", lambda: smc.UniformUncertainty(db_max=NAN), ValueError, "db_max"),
    ("square amplitude nan", lambda: smc.SquareReference(1500.0, NAN, 1.0), ValueError, "amplitude"),
    ("step at inf", lambda: smc.StepReference(at=INF), ValueError, "at"),
    ("pulse period zero", lambda: smc.PulseDisturbance(0.0, 0.0, 0.1, 1.0), ValueError, "period"),
    ("sine amplitude inf", lambda: smc.SineDisturbance(INF, 1.0), ValueError, "amplitude"),
    ("noise bandwidth zero", lambda: smc.NoiseDisturbance(1.0, 0.0), ValueError, "bandwidth"),
    ("reference eval list of str", lambda: smc.StepReference().eval(["a"]), TypeError, "`t`"),
    ("disturbance eval 2-D", lambda: smc.StepDisturbance(0.1, 1.0).eval(np.zeros((2, 2))), ValueError, "`t`"),
    # metrics and identification: mismatched lengths, NaN, 2-D, degenerate
    ("rise_time lengths", lambda: smc.rise_time([0.0, 1.0, 2.0], [0.0, 1.0], 0.0, 1.0), ValueError, "`y`"),
    ("settling_time lengths", lambda: smc.settling_time([0.0, 1.0], [0.0, 1.0, 2.0], 0.0, 1.0), ValueError, "`y`"),
    ("settling_time band zero", lambda: smc.settling_time([0.0, 1.0], [0.0, 1.0], 0.0, 1.0, band=0.0), ValueError, "band"),
    ("steady_state_error lengths", lambda: smc.steady_state_error([0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0], 0.5), ValueError, "`r`"),
    ("ise one sample", lambda: smc.ise([0.0, 1.0], [1.0]), ValueError, "`e`"),
    ("itae t nan", lambda: smc.itae([0.0, NAN], [1.0, 1.0]), ValueError, "`t`"),
    ("itae 2-D", lambda: smc.itae(np.zeros((2, 2)), np.zeros((2, 2))), ValueError, "`t`"),
    ("control_energy lengths", lambda: smc.control_energy([0.0, 1.0], [1.0, 2.0, 3.0]), ValueError, "`u`"),
    ("reaching_time eps negative", lambda: smc.reaching_time([0.0, 1.0], [1.0, 0.0], -0.1), ValueError, "eps"),
    ("total_variation str", lambda: smc.total_variation("abc"), TypeError, "`u`"),
    ("total_variation objects", lambda: smc.total_variation([object()]), TypeError, "`u`"),  # type: ignore[arg-type]
    ("overshoot y nan", lambda: smc.overshoot([0.0, NAN], 0.0, 1.0), ValueError, "`y`"),
    ("overshoot no step", lambda: smc.overshoot([0.0, 1.0], 1.0, 1.0), ValueError, "final_value"),
    ("disturbance_recovery band nan", lambda: smc.disturbance_recovery([0.0, 1.0], [1.0, 1.0], 1.0, 0.5, NAN), ValueError, "band"),
    ("identify_step lengths", lambda: smc.identify_step([0.0, 1.0, 2.0], [0.0, 1.0], 1.0), ValueError, "`y`"),
    # Monte Carlo: negative, huge and fractional counts, NaN bounds
    ("montecarlo n_runs negative", lambda: smc.montecarlo(CTRL, SCEN, -1), ValueError, "n_runs"),
    ("montecarlo n_runs 1e30", lambda: smc.montecarlo(CTRL, SCEN, 10**30), ValueError, "n_runs"),
    ("montecarlo n_runs float", lambda: smc.montecarlo(CTRL, SCEN, 2.5), TypeError, "n_runs"),  # type: ignore[arg-type]
    ("montecarlo da_max nan", lambda: smc.montecarlo(CTRL, SCEN, 2, da_max=NAN), ValueError, "da_max"),
    ("montecarlo n_threads zero", lambda: smc.montecarlo(CTRL, SCEN, 2, n_threads=0), ValueError, "n_threads"),
    ("montecarlo controller str", lambda: smc.montecarlo("x", SCEN, 2), TypeError, "controller"),  # type: ignore[arg-type]
    ("montecarlo seed negative", lambda: smc.montecarlo(CTRL, SCEN, 2, seed=-5), ValueError, "seed"),
    ("run_seed negative", lambda: smc.run_seed(-1, 0), ValueError, "base"),
    # JSON: unknown enum strings, wrong types
    ("controller json unknown kind", lambda: smc.Controller.from_json('{"controller": {"kind": "foo"}}'), ValueError, "text"),
    ("controller json not str", lambda: smc.Controller.from_json(3), TypeError, "text"),  # type: ignore[arg-type]
    ("model json missing kind", lambda: smc.NominalModel.from_json('{"an": "x"}'), ValueError, "text"),
    ("switching json unknown kind", lambda: smc.SwitchingFunction.from_json('{"kind": "cosine"}'), ValueError, "text"),
    ("reference json null", lambda: smc.Reference.from_json('{"kind": "step", "at": null}'), ValueError, "text"),
]


def _text(e: BaseException) -> str:
    return "\n".join([str(e), *getattr(e, "__notes__", [])])


def test_at_least_fifty_cases() -> None:
    assert len(CASES) >= 50
    assert len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize("call, exc, fragment", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_malformed_call_raises_naming_the_parameter(
    call: Callable[[], Any], exc: type[Exception], fragment: str
) -> None:
    try:
        call()
    except BaseException as e:  # PanicException derives from BaseException
        if type(e).__name__ == "PanicException":
            pytest.fail(f"PanicException: {e}")
        assert type(e) is exc, f"{type(e).__name__}: {e}"
        assert fragment in _text(e), _text(e)
    else:
        pytest.fail("no exception raised")


# Calls where a missing size check would allocate without bound; run in a
# child process with a 2 GiB address-space limit, so that an allocation
# failure shows as an abort (the exit code) instead of exhausting the host.
RISKY = textwrap.dedent(
    """
    import resource, sys
    resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))
    import numpy as np
    import smc
    c, sc = smc.Prrl2Smc(), smc.Scenario(duration=0.01)
    calls = {
        "duration 1e12": lambda: smc.Scenario(duration=1e12),
        "duration 1e9 dt": lambda: smc.Scenario(dt=1e-9, duration=1e3),
        "substeps 2**40": lambda: smc.Scenario(substeps=2**40),
        "n_runs 1e30": lambda: smc.montecarlo(c, sc, 10**30),
        "n_runs 2**64": lambda: smc.montecarlo(c, sc, 2**64),
        "levant substeps 2**40": lambda: smc.Levant(1.0, substeps=2**40),
        "plant substeps 2**40": lambda: smc.NominalPlant().step(1.0, 1e-4, substeps=2**40),
        "seed 2**70": lambda: smc.montecarlo(c, sc, 1, seed=2**70),
        "sensor delay 2**40": lambda: smc.Sensor(delay_samples=2**40),
        "update_many object array": lambda: smc.FilteredDifference().update_many(np.array([object()] * 10)),
    }
    for name, call in calls.items():
        try:
            call()
        except (ValueError, TypeError):
            continue
        except BaseException as e:
            print(f"{name}: {type(e).__name__}: {e}")
            sys.exit(3)
        print(f"{name}: no exception")
        sys.exit(2)
    print("ok")
    """
)


def _child(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)


def test_risky_calls_raise_in_a_subprocess_without_crashing() -> None:
    out = _child(RISKY)
    assert out.returncode == 0, (out.returncode, out.stdout, out.stderr[-2000:])
    assert out.stdout.strip().endswith("ok")


# Found by this suite (see the reliability report): sizes the validation
# admits but memory does not. Scenario caps a run at 1e8 samples and
# montecarlo at 1e8 runs, and the results are allocated up front (about
# 150 bytes per sample, about 100 per run); an infallible Rust allocation
# aborts the process when memory runs out. Both are now reserved
# fallibly, so under a 2 GiB address-space limit the call raises, naming
# the parameter, and the interpreter lives on.
OOM = textwrap.dedent(
    """
    import resource
    resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))
    import smc
    try:
        {call}
    except (ValueError, TypeError, MemoryError) as e:
        print(type(e).__name__, e)
    print("ok")
    """
)


@pytest.mark.parametrize(
    "call, fragment",
    [
        # motor-plant Run::prepare reserves the run's buffers fallibly
        ("smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=1e4))", "`duration`"),
        # smc-py mc.rs reserves the result columns fallibly (MemoryError)
        (
            "smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=1e-3), 100_000_000)",
            "`n_runs`",
        ),
    ],
    ids=["simulate 1e8 samples", "montecarlo 1e8 runs"],
)
def test_admitted_huge_sizes_do_not_abort(call: str, fragment: str) -> None:
    out = _child(OOM.format(call=call))
    assert out.returncode == 0, (out.returncode, out.stderr[-500:])
    assert out.stdout.strip().endswith("ok")
    assert fragment in out.stdout, out.stdout


def test_to_mcap_path_of_wrong_type_names_it() -> None:
    with pytest.raises(TypeError) as info:
        smc.simulate(CTRL, SCEN).to_mcap(3)
    assert "`path`" in _text(info.value)
    with pytest.raises(TypeError) as info:
        smc.simulate(CTRL, SCEN).to_mcap(b"run.mcap")
    assert "`path`" in _text(info.value)
