"""A scenario run through the Python API equals the Rust crates' run of the
same configuration, signal by signal and sample by sample.

The reference side (crates/smc-py/tests/rust_reference.rs) builds each
controller with smc-core's own constructors and each scenario as
motor-plant structs, and runs motor_plant::simulate; it never touches
ControllerSpec, JSON or the bindings. Here the same configurations are
spelled with the Python keywords in rpm. Both sides execute the same Rust
arithmetic in IEEE double precision without fast-math, so the comparison is
exact: any difference is a parameter or unit mapping error in the bindings.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import smc

SIGNALS = [
    "t", "r", "r_dot", "r_ddot", "y_true", "y_dot_true", "y_meas", "y_dot_meas",
    "u", "u_applied", "u_eq", "u_sw", "s", "s_dot", "e", "e_dot", "status", "d",
]


def python_configs() -> dict[str, tuple[smc.Controller, smc.Scenario]]:
    return {
        "prrl_paper": (smc.Prrl2Smc(), smc.Scenario()),
        "eker_sign_perturbed": (
            smc.Eker2Smc(switching=smc.Sign()),
            smc.Scenario(
                uncertainty=smc.FixedUncertainty(da=5.0, db=-50.0, dc=60.0),
                disturbances=[smc.StepDisturbance(at=0.2, amplitude=-300.0)],
                sensor=smc.Sensor(noise_rms=2.0, seed=7),
                duration=0.4,
            ),
        ),
        "smc_levant_square": (
            # L = 2000 krpm/s^2 = 2e6 rpm/s^2: the Python API speaks rpm.
            smc.Smc(estimator=smc.Levant(2.0e6)),
            smc.Scenario(
                reference=smc.SquareReference(1500.0, 100.0, 0.2, start=0.1),
                substeps=2,
                duration=0.3,
                measure_y_dot=False,
            ),
        ),
        "pid_zn_fopdt": (
            smc.PidZn(),
            smc.Scenario(plant=smc.FopdtPlant(), duration=0.3),
        ),
        "prrl_drive_encoder": (
            smc.Prrl2Smc(estimator=smc.FilteredDifference(tau=1e-3)),
            smc.Scenario(
                plant=smc.DrivePlant(),
                sensor=smc.Sensor(encoder_cpr=2048),
                substeps=4,
                duration=0.25,
                measure_y_dot=False,
            ),
        ),
        "prrl_drive_observer": (
            smc.Prrl2Smc().with_observer(
                smc.ModelObserver(65536, counter_bits=16, bandwidth=320.0)
            ),
            smc.Scenario(
                plant=smc.DrivePlant(),
                sensor=smc.Sensor(encoder_cpr=65536, counter_bits=16),
                substeps=4,
                duration=0.25,
                measure_y_dot=False,
            ),
        ),
    }


CONFIGS = python_configs()


def test_every_reference_is_covered(rust_reference: dict[str, Any]) -> None:
    assert sorted(rust_reference) == sorted(CONFIGS)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_python_run_equals_rust_run(name: str, rust_reference: dict[str, Any]) -> None:
    ref = rust_reference[name]
    controller, scenario = CONFIGS[name]
    res = smc.simulate(controller, scenario)
    assert res.n_samples == len(ref["t"]) > 0
    assert res.diverged_at is None and ref["diverged_at"] is None
    for sig in SIGNALS:
        expected = np.asarray(ref[sig], dtype=res[sig].dtype)
        np.testing.assert_array_equal(res[sig], expected, err_msg=f"{name}: signal {sig}")
    states = np.asarray(ref["states"], dtype=np.float64).reshape(res.n_samples, ref["n_states"])
    np.testing.assert_array_equal(res.states, states, err_msg=f"{name}: states")
    assert res.state_names == ref["state_names"]
