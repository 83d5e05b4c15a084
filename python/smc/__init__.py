"""Second-order sliding mode control with the power rate reaching law
(PRRL 2-SMC) for DC motor speed control: the Python face of the Rust
crates ``smc-core`` (controllers) and ``motor-plant`` (plants, simulation,
metrics, identification, MCAP logs).

Speeds in this API are in rpm (references, measurements, results), voltages
in V, times in s. Controller gains and the nominal model keep the paper's
model units (speed in krpm, ``RPM_PER_UNIT = 1000``), so the paper's numbers
(``kp, ki, kd = 40, 2, 0.5``) are used as printed.

>>> import smc
>>> res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.3))
>>> round(float(res.y_true[-1]))
1000
"""

from smc._native import (
    CHATTERING_NAMES,
    EncoderObserver,
    chattering_metrics,
    METRIC_NAMES,
    MC_CHATTERING_NAMES,
    RPM_PER_UNIT,
    SIGNAL_NAMES,
    CallableRate,
    Controller,
    Differentiator,
    Disturbance,
    Fopdt,
    Identification,
    LinearSurface,
    NominalModel,
    PidSurface,
    Plant,
    Progress,
    ReachingLaw,
    Reference,
    Scenario,
    Sensor,
    StepOutput,
    SwitchingFunction,
    Uncertainty,
    __version__,
    control_energy,
    disturbance_recovery,
    iae,
    identify_step,
    ise,
    itae,
    overshoot,
    paper_design,
    reaching_time,
    rise_time,
    run_seed,
    settling_time,
    steady_state_error,
    total_variation,
)
from smc.interop import (
    identify_step_response,
    model_from_coefficients,
    model_from_transfer_function,
)
from smc.batch import draw_plants, draw_scenarios, montecarlo, run_shard
from smc.mc_results import MonteCarloResult
from smc.studies import grid, sweep, sweep_factory
from smc.results import SimulationResult, simulate

# design for any plant, Monte Carlo summaries, plots of runs, recorded
# load disturbances
from smc._native import Design, dmax_from_uncertainty
from smc.mc_results import MonteCarloSummary
from smc.results import plot_runs
from smc.interop import load_disturbance

# The members of the families (each a class of its family's base): the
# extension's `__all__`, from the Rust tables (the stub's `__all__` is the
# same list, written by scripts/stubgen.py). `__all__` below lists those of
# the controller parts' families (switching functions, reaching laws,
# estimators, encoder observers) from `_FAMILIES`;
# python/tests/test_families.py fails when a member the Rust tables declare
# is missing from the package or the stub.
from smc._native import *  # noqa: F403
from smc._native import _FAMILIES

__all__ = [
    "CHATTERING_NAMES",
    "EncoderObserver",
    "chattering_metrics",
    "METRIC_NAMES",
    "MC_CHATTERING_NAMES",
    "RPM_PER_UNIT",
    "SIGNAL_NAMES",
    "ConstantReference",
    "Controller",
    "Differentiator",
    "Disturbance",
    "DrivePlant",
    "Eker2Smc",
    "FixedUncertainty",
    "Fopdt",
    "FopdtPlant",
    "Identification",
    "LinearSurface",
    "MonteCarloResult",
    "NoiseDisturbance",
    "NominalModel",
    "NominalPlant",
    "NoUncertainty",
    "Pid",
    "PidSurface",
    "PidZn",
    "Plant",
    "Progress",
    "Prrl2Smc",
    "PulseDisturbance",
    "RampReference",
    "Reaching2Smc",
    "CallableRate",
    "ReachingLaw",
    "Reference",
    "Scenario",
    "Sensor",
    "SimulationResult",
    "SineDisturbance",
    "Smc",
    "SmcReaching",
    "SmoothStepReference",
    "SquareReference",
    "StepDisturbance",
    "StepOutput",
    "StepReference",
    "SuperTwisting",
    "SwitchingFunction",
    "Uncertainty",
    "UniformUncertainty",
    "__version__",
    "control_energy",
    "disturbance_recovery",
    "draw_plants",
    "draw_scenarios",
    "grid",
    "iae",
    "identify_step",
    "identify_step_response",
    "ise",
    "itae",
    "model_from_coefficients",
    "model_from_transfer_function",
    "montecarlo",
    "overshoot",
    "paper_design",
    "reaching_time",
    "rise_time",
    "run_seed",
    "run_shard",
    "settling_time",
    "simulate",
    "steady_state_error",
    "sweep",
    "sweep_factory",
    "total_variation",
    # design for any plant, Monte Carlo summaries, plots, load disturbances
    "Design",
    "MonteCarloSummary",
    "dmax_from_uncertainty",
    "load_disturbance",
    "plot_runs",
]
__all__ += [name for members in _FAMILIES.values() for name, _ in members]
