# Hand-written stub of the native module (crates/smc-py), checked against
# the built extension by `python -m mypy.stubtest smc._native`.
# Units: speeds in rpm at the API; controller gains and the nominal model
# in the paper's model units (krpm); voltages in V; times in s.
# (The future import lets pdoc evaluate the stub's forward references when
# it builds the API reference, scripts/python-doc.sh.)

from __future__ import annotations

from typing import Any, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, disjoint_base

_Float = float
_ArrayLike = npt.ArrayLike
_FloatOrArray = float | npt.NDArray[np.float64]

__all__ = [
    "ConstantRate",
    "ConstantReference",
    "Controller",
    "Differentiator",
    "Disturbance",
    "DoublePower",
    "DrivePlant",
    "Eker2Smc",
    "Exponential",
    "FilteredDifference",
    "FixedUncertainty",
    "Fopdt",
    "FopdtPlant",
    "Identification",
    "Levant",
    "LinearSurface",
    "METRIC_NAMES",
    "NoUncertainty",
    "NoiseDisturbance",
    "NominalModel",
    "NominalPlant",
    "Pid",
    "PidSurface",
    "PidZn",
    "Plant",
    "PowerRate",
    "Progress",
    "Prrl2Smc",
    "PulseDisturbance",
    "RPM_PER_UNIT",
    "RampReference",
    "Reaching2Smc",
    "ReachingLawBase",
    "Reference",
    "Run",
    "SIGNAL_NAMES",
    "CHATTERING_NAMES",
    "chattering_metrics",
    "EncoderObserver",
    "TrackingObserver",
    "ModelObserver",
    "Saturation",
    "Scenario",
    "Sensor",
    "Sign",
    "SineDisturbance",
    "Smc",
    "SmcReaching",
    "Smooth",
    "SmoothStepReference",
    "SquareReference",
    "StepDisturbance",
    "StepOutput",
    "StepReference",
    "SuperTwisting",
    "SwitchingFunction",
    "Tanh",
    "Uncertainty",
    "UniformUncertainty",
    "__version__",
    # issue #12
    "Design",
    "dmax_from_uncertainty",
    "control_energy",
    "disturbance_recovery",
    "iae",
    "identify_step",
    "ise",
    "itae",
    "montecarlo",
    "overshoot_percent",
    "paper_cases",
    "paper_controllers",
    "paper_design",
    "reaching_time",
    "rise_time",
    "run_seed",
    "settling_time",
    "simulate",
    "steady_state_error",
    "sweep",
    "total_variation",
]
__version__: str
RPM_PER_UNIT: float
METRIC_NAMES: list[str]
SIGNAL_NAMES: list[str]
CHATTERING_NAMES: list[str]

# -- switching functions ------------------------------------------------------

@disjoint_base
class SwitchingFunction:
    def eval(self, x: _ArrayLike) -> Any: ...
    def __call__(self, x: _ArrayLike) -> Any: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> SwitchingFunction: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class Sign(SwitchingFunction):
    def __new__(cls) -> Self: ...

@final
class Tanh(SwitchingFunction):
    def __new__(cls, omega: float) -> Self: ...
    @property
    def omega(self) -> float: ...

@final
class Saturation(SwitchingFunction):
    def __new__(cls, phi: float) -> Self: ...
    @property
    def phi(self) -> float: ...

@final
class Smooth(SwitchingFunction):
    def __new__(cls, delta: float) -> Self: ...
    @property
    def delta(self) -> float: ...

# -- reaching laws ------------------------------------------------------------

@disjoint_base
class ReachingLawBase:
    def rate(self, s: _ArrayLike) -> Any: ...
    def __call__(self, s: _ArrayLike) -> Any: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> ReachingLawBase: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class ConstantRate(ReachingLawBase):
    def __new__(cls, eps: float, switching: SwitchingFunction | None = None) -> Self: ...

@final
class Exponential(ReachingLawBase):
    def __new__(cls, eps: float, q: float, switching: SwitchingFunction | None = None) -> Self: ...

@final
class PowerRate(ReachingLawBase):
    def __new__(cls, k: float | None = None, alpha: float | None = None) -> Self: ...
    def reaching_time(self, s0: _ArrayLike) -> Any: ...

@final
class DoublePower(ReachingLawBase):
    def __new__(cls, k1: float, alpha1: float, k2: float, alpha2: float) -> Self: ...

# -- surfaces, models -------------------------------------------------------

@final
class LinearSurface:
    def __new__(cls, lc: float | None = None, dt: float = 0.0001) -> Self: ...
    @property
    def lc(self) -> float: ...
    def s(self, e: _ArrayLike, e_dot: _ArrayLike) -> Any: ...

@final
class PidSurface:
    def __new__(
        cls,
        *,
        kp: float | None = None,
        ki: float | None = None,
        kd: float | None = None,
        beta: float | None = None,
        dt: float = 0.0001,
    ) -> Self: ...
    def step(self, e: float, e_dot: float, bumpless: bool = True) -> tuple[float, float]: ...
    def reset(self) -> None: ...
    @property
    def state(self) -> tuple[float, float]: ...
    @property
    def beta(self) -> float: ...

@final
class NominalModel:
    def __new__(cls, an: float, bn: float, cn: float) -> Self: ...
    @classmethod
    def paper(cls) -> NominalModel: ...
    @classmethod
    def paper_printed(cls) -> NominalModel: ...
    @classmethod
    def from_fopdt(cls, k: float, td: float, t: float) -> NominalModel: ...
    @property
    def an(self) -> float: ...
    @property
    def bn(self) -> float: ...
    @property
    def cn(self) -> float: ...
    def dc_gain(self) -> float: ...
    def poles(self) -> tuple[complex, complex]: ...
    def transfer_function(self) -> tuple[list[float], list[float]]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> NominalModel: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class Fopdt:
    def __new__(cls, k: float | None = None, td: float | None = None, t: float | None = None) -> Self: ...
    @property
    def k(self) -> float: ...
    @property
    def td(self) -> float: ...
    @property
    def t(self) -> float: ...
    def nominal_model(self) -> NominalModel: ...
    def ziegler_nichols(self, method: str = "ultimate_gain") -> tuple[float, float, float]: ...
    def ultimate_point(self) -> tuple[float, float]: ...
    def __eq__(self, value: object, /) -> bool: ...

# -- references, disturbances, sensor, uncertainty ---------------------------

@disjoint_base
class Reference:
    def eval(self, t: _ArrayLike) -> tuple[Any, Any, Any]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Reference: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class ConstantReference(Reference):
    def __new__(cls, value: float) -> Self: ...

@final
class StepReference(Reference):
    def __new__(cls, initial: float = 0.0, final_value: float = 1000.0, at: float = 0.0) -> Self: ...

@final
class SquareReference(Reference):
    def __new__(cls, offset: float, amplitude: float, period: float, start: float = 0.0) -> Self: ...

@final
class RampReference(Reference):
    def __new__(cls, initial: float, slope: float, at: float, final_value: float) -> Self: ...

@final
class SmoothStepReference(Reference):
    def __new__(
        cls, initial: float, final_value: float, at: float, duration: float, shape: str = "quintic"
    ) -> Self: ...

@disjoint_base
class Disturbance:
    def eval(self, t: _ArrayLike) -> Any: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Disturbance: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class StepDisturbance(Disturbance):
    def __new__(cls, at: float, amplitude: float) -> Self: ...

@final
class PulseDisturbance(Disturbance):
    def __new__(cls, start: float, period: float, width: float, amplitude: float) -> Self: ...

@final
class SineDisturbance(Disturbance):
    def __new__(cls, amplitude: float, frequency: float, phase: float = 0.0) -> Self: ...

@final
class NoiseDisturbance(Disturbance):
    def __new__(cls, rms: float, bandwidth: float, seed: int | None = None) -> Self: ...

@final
class Sensor:
    def __new__(
        cls,
        *,
        noise_rms: float = 0.0,
        y_dot_noise_rms: float = 0.0,
        seed: int | None = None,
        encoder_cpr: int | None = None,
        delay_samples: int | None = None,
        counter_bits: int | None = None,
    ) -> Self: ...
    @property
    def ideal(self) -> bool: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Sensor: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@disjoint_base
class Uncertainty:
    def resolve(self) -> tuple[float, float, float]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Uncertainty: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class NoUncertainty(Uncertainty):
    def __new__(cls) -> Self: ...

@final
class FixedUncertainty(Uncertainty):
    def __new__(cls, da: float = 0.0, db: float = 0.0, dc: float = 0.0) -> Self: ...

@final
class UniformUncertainty(Uncertainty):
    def __new__(
        cls, da_max: float = 0.0, db_max: float = 0.0, dc_max: float = 0.0, seed: int | None = None
    ) -> Self: ...

# -- differentiators, plants --------------------------------------------------

@disjoint_base
class Differentiator:
    def update(self, y: float) -> float: ...
    def update_many(self, ys: _ArrayLike) -> npt.NDArray[np.float64]: ...
    def init(self, y: float, y_dot: float) -> None: ...
    def reset(self) -> None: ...
    @property
    def estimate(self) -> float: ...
    @property
    def started(self) -> bool: ...
    @property
    def dt(self) -> float: ...

@final
class FilteredDifference(Differentiator):
    def __new__(cls, tau: float = 0.001, dt: float = 0.0001) -> Self: ...
    @property
    def tau(self) -> float: ...

@final
class Levant(Differentiator):
    def __new__(
        cls,
        l: float,
        dt: float = 0.0001,
        *,
        lambda1: float = 1.5,
        lambda0: float = 1.1,
        substeps: int | None = None,
    ) -> Self: ...
    @property
    def state(self) -> tuple[float, float]: ...

# -- encoder observers ---------------------------------------------------------

@disjoint_base
class EncoderObserver:
    def update(self, count: int) -> tuple[float, float, float]: ...
    def apply(self, u: float) -> None: ...
    def update_many(
        self, counts: _ArrayLike, u: _ArrayLike | None = None
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def reset(self) -> None: ...
    @property
    def estimate(self) -> tuple[float, float, float]: ...
    @property
    def dt(self) -> float: ...
    @property
    def bandwidth(self) -> float: ...
    @property
    def cpr(self) -> int: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...

@final
class TrackingObserver(EncoderObserver):
    def __new__(
        cls,
        cpr: int,
        *,
        counter_bits: int | None = None,
        bandwidth: float | None = None,
        dt: float = 0.0001,
    ) -> Self: ...

@final
class ModelObserver(EncoderObserver):
    def __new__(
        cls,
        cpr: int,
        *,
        counter_bits: int | None = None,
        bandwidth: float | None = None,
        dt: float = 0.0001,
        model: NominalModel | None = None,
        feed_forward: bool = False,
    ) -> Self: ...

@disjoint_base
class Plant:
    def step(
        self, u: float, dt: float, *, d: float = 0.0, substeps: int | None = None
    ) -> tuple[float, float]: ...
    def output(self, u: float = 0.0, d: float = 0.0) -> tuple[float, float]: ...
    def reset(self) -> None: ...
    @property
    def state(self) -> npt.NDArray[np.float64]: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def parameter_names(self) -> list[str]: ...
    def perturbed(
        self, relative: dict[str, float] | None = None, *, absolute: dict[str, float] | None = None
    ) -> Plant: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Plant: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

@final
class NominalPlant(Plant):
    def __new__(cls, model: NominalModel | None = None) -> Self: ...

@final
class FopdtPlant(Plant):
    def __new__(
        cls, k: float | None = None, td: float | None = None, t: float | None = None, *, h: float = 0.0001
    ) -> Self: ...

@final
class DrivePlant(Plant):
    def __new__(
        cls,
        *,
        la: float | None = None,
        ra: float | None = None,
        km: float | None = None,
        jm: float | None = None,
        rm: float | None = None,
        jl: float | None = None,
        rl: float | None = None,
        ksh: float | None = None,
        bsh: float | None = None,
        tc_m: float | None = None,
        tc_l: float | None = None,
        w_coulomb: float | None = None,
    ) -> Self: ...
    def steady_speed_rpm(self, v: float) -> float: ...

# -- controllers --------------------------------------------------------------

@final
class StepOutput:
    @property
    def u(self) -> float: ...
    @property
    def u_eq(self) -> float: ...
    @property
    def u_sw(self) -> float: ...
    @property
    def s(self) -> float: ...
    @property
    def s_dot(self) -> float: ...
    @property
    def e(self) -> float: ...
    @property
    def e_dot(self) -> float: ...
    @property
    def status(self) -> int: ...

@disjoint_base
class Controller:
    def step(
        self,
        r: float,
        y: float,
        y_dot: float | None = None,
        *,
        r_dot: float = 0.0,
        r_ddot: float = 0.0,
    ) -> StepOutput: ...
    def reset(self) -> None: ...
    def with_observer(self, observer: EncoderObserver | None) -> Controller: ...
    @property
    def observer(self) -> dict[str, Any] | None: ...
    @property
    def dt(self) -> float: ...
    @property
    def u_max(self) -> float: ...
    @property
    def label(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Controller: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

@final
class Prrl2Smc(Controller):
    def __new__(
        cls,
        *,
        kp: float | None = None,
        ki: float | None = None,
        kd: float | None = None,
        beta: float | None = None,
        lambda1: float | None = None,
        ks: float | None = None,
        omega: float | None = None,
        k: float | None = None,
        alpha: float | None = None,
        bumpless: bool = True,
        printed: bool = False,
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Eker2Smc(Controller):
    def __new__(
        cls,
        *,
        kp: float | None = None,
        ki: float | None = None,
        kd: float | None = None,
        beta: float | None = None,
        lambda1: float | None = None,
        ks: float | None = None,
        switching: SwitchingFunction | None = None,
        bumpless: bool = True,
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Reaching2Smc(Controller):
    def __new__(
        cls,
        *,
        reaching: ReachingLawBase,
        kp: float | None = None,
        ki: float | None = None,
        kd: float | None = None,
        beta: float | None = None,
        lambda1: float | None = None,
        ks: float | None = None,
        switching: SwitchingFunction | None = None,
        bumpless: bool = True,
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Smc(Controller):
    def __new__(
        cls,
        *,
        lc: float | None = None,
        k_sw: float | None = None,
        switching: SwitchingFunction | None = None,
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class SmcReaching(Controller):
    def __new__(
        cls,
        *,
        reaching: ReachingLawBase,
        lc: float | None = None,
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class SuperTwisting(Controller):
    def __new__(
        cls,
        *,
        lc: float | None = None,
        k1: float | None = None,
        k2: float | None = None,
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Pid(Controller):
    def __new__(
        cls,
        *,
        kp: float,
        ki: float,
        kd: float,
        n: float | None = None,
        derivative_on_error: bool = False,
        dt: float | None = None,
        u_max: float | None = None,
    ) -> Self: ...

@final
class PidZn(Controller):
    def __new__(
        cls,
        *,
        method: str = "ultimate_gain",
        k: float | None = None,
        td: float | None = None,
        t: float | None = None,
        n: float | None = None,
        derivative_on_error: bool = True,
        dt: float | None = None,
        u_max: float | None = None,
    ) -> Self: ...

# -- simulation ---------------------------------------------------------------

@final
class Scenario:
    def __new__(
        cls,
        *,
        plant: Plant | None = None,
        uncertainty: Uncertainty | None = None,
        disturbances: Any = None,
        sensor: Sensor | None = None,
        reference: Reference | None = None,
        dt: float = 0.0001,
        substeps: int | None = None,
        duration: float = 0.5,
        actuator_limit: float | None = None,
        measure_y_dot: bool = True,
    ) -> Self: ...
    @property
    def dt(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def duration(self) -> float: ...
    @property
    def actuator_limit(self) -> float | None: ...
    @property
    def measure_y_dot(self) -> bool: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def plant(self) -> Plant: ...
    @property
    def reference(self) -> Reference: ...
    @property
    def uncertainty(self) -> Uncertainty: ...
    @property
    def sensor(self) -> Sensor: ...
    @property
    def disturbances(self) -> list[Disturbance]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Scenario: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

@final
class Run:
    def signals(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def dt(self) -> float: ...
    @property
    def diverged_at(self) -> float | None: ...
    @property
    def controller_json(self) -> str: ...
    @property
    def scenario_json(self) -> str: ...
    def controller(self) -> Controller: ...
    def scenario(self) -> Scenario: ...
    def __len__(self) -> int: ...
    def metrics(
        self,
        *,
        band: float = 0.02,
        window: float | None = None,
        reaching_eps: float = 0.01,
        chattering_window: float = 0.4,
        cutoff_hz: float = 50.0,
    ) -> dict[str, float]: ...
    def to_mcap(self, path: str) -> str: ...

def simulate(controller: Controller | None = None, scenario: Scenario | None = None) -> Run: ...
def chattering_metrics(
    t: _ArrayLike,
    u: _ArrayLike,
    s: _ArrayLike | None = None,
    *,
    window_fraction: float = 0.4,
    cutoff_hz: float = 50.0,
) -> dict[str, float]: ...

@final
class Progress:
    def __new__(cls) -> Self: ...
    @property
    def done(self) -> int: ...
    def cancel(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...

# The native layer of the public `smc.montecarlo` and `smc.sweep`
# (python/smc/batch.py, which adds the defaults for `controller` and
# `scenario`, the tqdm bar, Ctrl-C, executors and the keyword grid of a
# sweep). The options they share have the same names and defaults here;
# `seed`/`start` None mean 0.
def montecarlo(
    controller: Controller,
    scenario: Scenario,
    n_runs: int,
    *,
    da_max: float = 0.0,
    db_max: float = 0.0,
    dc_max: float = 0.0,
    uncertainty: float | dict[str, float] | None = None,
    uncertainty_abs: dict[str, float] | None = None,
    seed: int | None = None,
    start: int | None = None,
    n_threads: int | None = None,
    progress: Progress | None = None,
    band: float = 0.02,
    window: float | None = None,
    reaching_eps: float = 0.01,
    t_start: float | None = None,
    t_end: float | None = None,
    disturbance_at: float | None = None,
    recovery_band: float = 0.02,
    engine: str | None = None,
) -> dict[str, npt.NDArray[Any]]: ...
def sweep(
    controller: Controller,
    scenario: Scenario,
    names: list[str],
    values: _ArrayLike,
    *,
    n_threads: int | None = None,
    progress: Progress | None = None,
    band: float = 0.02,
    window: float | None = None,
    reaching_eps: float = 0.01,
    t_start: float | None = None,
    t_end: float | None = None,
    disturbance_at: float | None = None,
    recovery_band: float = 0.02,
) -> dict[str, npt.NDArray[Any]]: ...
def run_seed(base: int, index: int) -> int: ...

# -- metrics, identification, design -----------------------------------------

@final
class Identification:
    @property
    def fopdt(self) -> Fopdt: ...
    @property
    def model(self) -> NominalModel: ...
    @property
    def two_point(self) -> Fopdt: ...
    @property
    def t_step(self) -> float: ...
    @property
    def step(self) -> float: ...
    @property
    def y0(self) -> float: ...
    @property
    def t28(self) -> float: ...
    @property
    def t63(self) -> float: ...
    @property
    def y_final(self) -> float: ...
    @property
    def rms(self) -> float: ...
    @property
    def r2(self) -> float: ...
    @property
    def samples(self) -> int: ...
    @property
    def poor(self) -> bool: ...

def rise_time(t: _ArrayLike, y: _ArrayLike, initial: float, final_value: float) -> float: ...
def settling_time(
    t: _ArrayLike, y: _ArrayLike, initial: float, final_value: float, band: float = 0.02
) -> float: ...
def overshoot_percent(y: _ArrayLike, initial: float, final_value: float) -> float: ...
def steady_state_error(t: _ArrayLike, r: _ArrayLike, y: _ArrayLike, window: float) -> float: ...
def iae(t: _ArrayLike, e: _ArrayLike) -> float: ...
def ise(t: _ArrayLike, e: _ArrayLike) -> float: ...
def itae(t: _ArrayLike, e: _ArrayLike) -> float: ...
def total_variation(u: _ArrayLike) -> float: ...
def control_energy(t: _ArrayLike, u: _ArrayLike) -> float: ...
def reaching_time(t: _ArrayLike, s: _ArrayLike, eps: float) -> float: ...
def disturbance_recovery(
    t: _ArrayLike,
    y: _ArrayLike,
    reference: float,
    t_dist: float,
    band: float = 0.02,
    *,
    band_rpm: float | None = None,
) -> dict[str, float]: ...
def identify_step(
    t: _ArrayLike,
    y: _ArrayLike,
    step: float | None = None,
    *,
    u: _ArrayLike | None = None,
    t_step: float | None = None,
) -> Identification: ...
def paper_design() -> dict[str, float]: ...
def paper_cases(horizon: float = 1.0) -> list[dict[str, Any]]: ...
def paper_controllers() -> list[tuple[str, str, str]]: ...

# -- design for any plant (issue #12) ----------------------------------------

@final
class Design:
    def __new__(
        cls,
        model: NominalModel | Fopdt,
        *,
        dt: float = 0.0001,
        u_max: float = 12.0,
        dmax: float | None = None,
        uncertainty: float | tuple[float, float, float] | None = None,
        speed: float | None = None,
        accel: float = 0.0,
        load: float = 0.0,
        bandwidth: float | None = None,
        settling_time: float | None = None,
        kd: float = 0.5,
        ratio: float = 2.0,
        margin: float = 1.2,
        alpha: float = 0.5,
        step: float = 1000.0,
    ) -> Self: ...
    @classmethod
    def paper(cls) -> Design: ...
    @property
    def gains(self) -> dict[str, float]: ...
    @property
    def model(self) -> NominalModel: ...
    @property
    def fopdt(self) -> Fopdt | None: ...
    @property
    def time_constant(self) -> float: ...
    @property
    def holds(self) -> bool: ...
    def report(self) -> dict[str, dict[str, Any]]: ...
    def prrl(self) -> Prrl2Smc: ...
    def eker(self) -> Eker2Smc: ...
    def smc(self) -> Smc: ...
    def super_twisting(self) -> SuperTwisting: ...
    def pid(self) -> PidZn: ...
    def controllers(self) -> dict[str, Controller]: ...
    def to_rust(self, controller: str = "prrl", float: str = "f32", name: str = "controller") -> str: ...

def dmax_from_uncertainty(
    model: NominalModel | Fopdt,
    uncertainty: float | tuple[float, float, float],
    speed: float,
    *,
    accel: float = 0.0,
    load: float = 0.0,
) -> float: ...
