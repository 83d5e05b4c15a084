# Stub of the native module (crates/smc-py), checked against the built
# extension by `python -m mypy.stubtest smc._native`. The members of each
# family (between the `# -- the members of ...` markers) and their names at
# the end of `__all__` are written by `python scripts/stubgen.py` from the
# `py_family!` tables of crates/smc-py/src (as are their import lines in
# smc/__init__.py) and checked by python/tests/test_stubgen.py; the rest is
# written by hand. The
# docstrings are the extension's (the Rust doc comments), written by
# `python scripts/stub_docs.py` and checked by python/tests/test_stub_docs.py:
# edit the Rust docs, then rerun the script.
# Units: speeds in rpm at the API; controller gains and the nominal model
# in the paper's model units (krpm); voltages in V; times in s.
# (The future import lets pdoc evaluate the stub's forward references when
# it builds the API reference, scripts/python-doc.sh.)

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, disjoint_base

_Float = float
_ArrayLike = npt.ArrayLike
_FloatOrArray = float | npt.NDArray[np.float64]

__all__ = [
    # the members of the families, what `from smc._native import *` takes (scripts/stubgen.py)
    "Prrl2Smc",
    "Eker2Smc",
    "Reaching2Smc",
    "Smc",
    "SmcReaching",
    "SuperTwisting",
    "Pid",
    "PidZn",
    "FilteredDifference",
    "Levant",
    "NominalPlant",
    "FopdtPlant",
    "DrivePlant",
    "Sign",
    "Tanh",
    "Saturation",
    "Smooth",
    "FormulaSwitching",
    "ConstantRate",
    "Exponential",
    "PowerRate",
    "DoublePower",
    "FormulaRate",
    "TrackingObserver",
    "ModelObserver",
    "ConstantReference",
    "StepReference",
    "SquareReference",
    "RampReference",
    "SmoothStepReference",
    "StepDisturbance",
    "PulseDisturbance",
    "SineDisturbance",
    "NoiseDisturbance",
    "NoUncertainty",
    "FixedUncertainty",
    "UniformUncertainty",
]
__version__: str
# {base class: [(member class, example JSON), ...]} from the Rust family
# tables (smc_core::spec); not exported.
_FAMILIES: dict[str, list[tuple[str, str]]]
# The unit of each signal of SIGNAL_NAMES, in its order, from motor-plant's
# signal table (empty where it is the plant's own); not exported.
_SIGNAL_UNITS: list[str]
RPM_PER_UNIT: float
METRIC_NAMES: list[str]
MC_CHATTERING_NAMES: list[str]
SIGNAL_NAMES: list[str]
CHATTERING_NAMES: list[str]

# -- switching functions ------------------------------------------------------

@disjoint_base
class SwitchingFunction:
    """Base class of the switching functions `w(x)`: odd, into `[-1, 1]`,
    `w(0) = 0`. Call it (or `eval`) on a float or a numpy array.
    """
    def eval(self, x: _ArrayLike) -> Any:
        """`w(x)`, elementwise for an array."""
    def __call__(self, x: _ArrayLike) -> Any: ...
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> SwitchingFunction:
        """The switching function described by JSON text (as `to_json` gives)."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

# -- the members of SwitchingFunction (scripts/stubgen.py) --

@final
class Sign(SwitchingFunction):
    """The ideal relay `sign(x)` (Eq. 15), with `sign(0) = 0`."""
    def __new__(cls) -> Self: ...

@final
class Tanh(SwitchingFunction):
    """`tanh(x / omega)` (Eq. 17; the paper prints "sin", docs/PAPER.md, E4).
    `omega > 0` is the width, in the units of `x` (for the 2-SMC, `s'`).
    """
    def __new__(cls, omega: float) -> Self: ...
    @property
    def omega(self) -> float:
        """The width `omega`, units of `x`."""

@final
class Saturation(SwitchingFunction):
    """Boundary layer `clamp(x / phi, -1, 1)`; `phi > 0` in the units of `x`."""
    def __new__(cls, phi: float) -> Self: ...
    @property
    def phi(self) -> float:
        """The half-width `phi`, units of `x`."""

@final
class Smooth(SwitchingFunction):
    """Rational sigmoid `x / (|x| + delta)`; `delta > 0` in the units of `x`."""
    def __new__(cls, delta: float) -> Self: ...
    @property
    def delta(self) -> float:
        """The width `delta`, units of `x`."""

@final
class FormulaSwitching(SwitchingFunction):
    """A switching function written as a formula in `x`, for example
    `FormulaSwitching("x/sqrt(x^2 + delta^2)", delta=0.1)`. The language:
    numbers, `x`, the parameters, `+ - * / ^` (or `**`), and `abs`,
    `sign`, `sat`, `sqrt`, `cbrt`, `exp`, `ln`, `tanh`, `atan`, `min`,
    `max`, `pow`. The parameters are given as keywords or as the dict
    `params` (at most 12; every one must occur). It is compiled in Rust
    and checked when it is made: `w(0) = 0`, and over
    `x = ±1e-9 ... ±1e6` `w(x)` is finite, in `[-1, 1]` and never of the
    sign opposite to `x`.
    """
    def __new__(cls, expr: str, params: dict[str, float] | None = None, **kwargs: float) -> Self: ...
    @property
    def expr(self) -> str:
        """The formula's text."""
    @property
    def params(self) -> dict[str, float]:
        """The parameters, by name."""

# -- end of the members of SwitchingFunction --

# -- reaching laws ------------------------------------------------------------

@disjoint_base
class ReachingLaw:
    """Base class of the reaching laws `s' = -rate(s)`. `rate` (or calling the
    law) evaluates `rate(s)` on a float or a numpy array, in units of `s`
    per second.
    """
    def rate(self, s: _ArrayLike) -> Any:
        """`rate(s)`, elementwise for an array."""
    def __call__(self, s: _ArrayLike) -> Any: ...
    def __add__(self, value: ReachingLaw, /) -> FormulaRate: ...
    def __radd__(self, value: ReachingLaw, /) -> FormulaRate: ...
    @staticmethod
    def sum(*laws: ReachingLaw, q: float = 0.0) -> FormulaRate:
        """The law `rate(s) = sum_i rate_i(s) + q s` of `laws` and a linear
        term (`q` in 1/s; none when 0), as one `FormulaRate`: each shipped
        law is written as the formula of its own operations, its
        parameters named `name_i` for the `i`-th law (`k_1`, `eps_2`,
        sweepable as `reaching.k_1`), the linear gain `q`. A sum of laws
        with `Sign` or `Smooth` switching is their sum bit for bit, with
        `Tanh` or `Saturation` to rounding. A law with a formula
        switching function cannot join (write one formula instead).
        """
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> ReachingLaw:
        """The law described by JSON text (as `to_json` gives)."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

# -- the members of ReachingLaw (scripts/stubgen.py) --

@final
class ConstantRate(ReachingLaw):
    """Constant rate `rate(s) = eps w(s)` (Gao and Hung): `eps > 0`
    in units of `s` per second.
    The switching function `switching` defaults to `Sign()`.
    """
    def __new__(cls, eps: float, switching: SwitchingFunction | None = None) -> Self: ...
    @property
    def eps(self) -> float:
        """The rate `eps`, units of `s` per second."""

@final
class Exponential(ReachingLaw):
    """Exponential `rate(s) = eps w(s) + q s`: `eps > 0` (units of
    `s`/s), `q > 0` (1/s).
    The switching function `switching` defaults to `Sign()`.
    """
    def __new__(cls, eps: float, q: float, switching: SwitchingFunction | None = None) -> Self: ...
    @property
    def eps(self) -> float:
        """The rate `eps`, units of `s` per second."""
    @property
    def q(self) -> float:
        """The proportional rate `q`, 1/s."""

@final
class PowerRate(ReachingLaw):
    """The power rate law of the paper, `rate(s) = k |s|^alpha sign(s)`
    (Eq. 21): `k > 0` (units of `s^(1-alpha)` per second),
    `0 < alpha < 1`.
    Defaults: the designed `k = 20`, `alpha = 0.5` (`smc.paper_design()`).
    """
    def __new__(cls, k: float | None = None, alpha: float | None = None) -> Self: ...
    @property
    def k(self) -> float:
        """The gain `k`, units of `s^(1-alpha)` per second."""
    @property
    def alpha(self) -> float:
        """The exponent `alpha`, in (0, 1)."""
    def reaching_time(self, s0: _ArrayLike) -> Any:
        """Finite reaching time (s) of `s' = -rate(s)` from `s0`,
        `|s0|^(1-alpha) / (k (1-alpha))`; elementwise for an array.
        """

@final
class DoublePower(ReachingLaw):
    """Double power
    `rate(s) = k1 |s|^alpha1 sign(s) + k2 |s|^alpha2 sign(s)`:
    `k1, k2 > 0`, `alpha1 > 1`, `0 < alpha2 < 1`.
    """
    def __new__(cls, k1: float, alpha1: float, k2: float, alpha2: float) -> Self: ...
    @property
    def k1(self) -> float:
        """The far-field gain `k1`."""
    @property
    def alpha1(self) -> float:
        """The far-field exponent `alpha1`, above 1."""
    @property
    def k2(self) -> float:
        """The near-field gain `k2`."""
    @property
    def alpha2(self) -> float:
        """The near-field exponent `alpha2`, in (0, 1)."""

@final
class FormulaRate(ReachingLaw):
    """A reaching law written as a formula in `s`, for example the adaptive
    power rate
    `FormulaRate("k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s", k=20, phi=0.5, q=1)`.
    The language: numbers, `s`, the parameters, `+ - * / ^` (or `**`,
    right-associative; `-s^2` is `-(s^2)`), and `abs`, `sign` (0 at 0),
    `sat` (clamp to [-1, 1]), `sqrt`, `cbrt`, `exp`, `ln`, `tanh`,
    `atan`, `min`, `max`, `pow`; no comparisons or conditionals. The
    parameters are given as keywords or as the dict `params` (at most 12;
    every one must occur). It is compiled in Rust (no Python runs while
    it is evaluated), runs wherever a shipped law runs (`simulate`, the
    Monte Carlo, sweeps by `reaching.<name>`, executors, `to_rust`), and
    is checked when it is made: `rate(0) = 0`, and over
    `s = ±1e-9 ... ±1e6` `rate(s)` is finite and has the sign of `s`.
    """
    def __new__(cls, expr: str, params: dict[str, float] | None = None, **kwargs: float) -> Self: ...
    @property
    def expr(self) -> str:
        """The formula's text."""
    @property
    def params(self) -> dict[str, float]:
        """The parameters, by name."""

# -- end of the members of ReachingLaw --

@final
class CallableRate:
    """A reaching law `s' = -rate(s)` given as a Python callable `func(s) ->
    float` (`s` in the controller's units, the rate in units of `s` per
    second), for `Reaching2Smc(reaching=...)` and `SmcReaching(reaching=...)`.
    Checked when it is built as a formula law is: on a grid of `s` from
    ±1e-9 to ±1e6 and at 0 the value must be a finite float, 0 at 0, with
    the sign of `s` (`ValueError` naming `reaching` and the failing `s`).

    It is the slow path: each step calls `func` (several times the cost of
    the same law as a `FormulaRate`: `benches/callable_law.py`), and the law
    has no plain-data form. A controller holding one
    steps (`step`) and runs in `smc.simulate` (explicit discretisation, f64,
    without an encoder observer, shaper or supervision); `to_json`,
    pickling, `smc.montecarlo`, sweeps, executors and `to_rust` refuse it
    with a `ValueError` naming `reaching`. An exception raised by `func`
    during a step is raised by that `step` (or `smc.simulate`), the command
    of that step being the controller's fault output. Write the law as
    `smc.FormulaRate` to run it everywhere at native speed.
    """
    def __new__(cls, func: Callable[[float], float], *, name: str | None = None) -> Self: ...
    def rate(self, s: float) -> float:
        """`rate(s)`, by the callable."""
    @property
    def func(self) -> Callable[[float], float]:
        """The callable."""
    @property
    def name(self) -> str:
        """The law's name (the callable's `__name__` unless given)."""
    def __reduce__(self) -> tuple[Any, ...]: ...

# -- surfaces, models -------------------------------------------------------

@final
class LinearSurface:
    """The linear surface of the first-order SMC and super-twisting,
    `s = e' + lc e` (Eq. 6 as corrected by docs/PAPER.md, E1): `lc > 0` in 1/s,
    `dt > 0` the sample period in s (for the difference `s'`).
    """
    def __new__(cls, lc: float | None = None, dt: float = 0.0001) -> Self: ...
    @property
    def lc(self) -> float:
        """The slope `lc`, 1/s."""
    def s(self, e: _ArrayLike, e_dot: _ArrayLike) -> Any:
        """`s = e' + lc e` for error `e` (krpm) and `e'` (krpm/s), floats or
        arrays of one shape.
        """

@final
class PidSurface:
    """The PID surface of the 2-SMC, `s' + beta s = kp e + ki int(e) + kd e'`
    (Eq. 10), as a filter stepped once per sample (docs/PAPER.md): `kp, ki >= 0`,
    `kd > 0`, `beta > 0` (1/s), `dt > 0` (s). Errors are in krpm (model
    units). Defaults: the paper's `kp, ki, kd = 40, 2, 0.5` and the designed
    `beta = 160`.
    """
    def __new__(
        cls,
        *,
        kp: float | None = None,
        ki: float | None = None,
        kd: float | None = None,
        beta: float | None = None,
        dt: float = 0.0001,
    ) -> Self: ...
    def step(self, e: float, e_dot: float, bumpless: bool = True) -> tuple[float, float]:
        """One sample: returns `(s, s')` at this sample for error `e` (krpm) and
        `e'` (krpm/s), then advances the filter. The first sample (after
        construction or `reset`) is a bumpless start (`s' = 0`) unless
        `bumpless=False`.
        """
    def reset(self) -> None:
        """Back to the freshly built state."""
    @property
    def state(self) -> tuple[float, float]:
        """The state `(z, s)`: error integral (krpm s) and `s`."""
    @property
    def beta(self) -> float:
        """`beta`, 1/s."""

@final
class NominalModel:
    """The nominal model `Cn / (s^2 + An s + Bn)` from armature voltage (V) to
    speed in model units (krpm): `an >= 0` (1/s), `bn >= 0` (1/s^2), `cn > 0`
    (krpm/(V s^2)). `NominalModel.paper()` (the default everywhere) is
    computed from the paper's FOPDT; `paper_printed()` has the printed
    `An = 118.1663` (docs/PAPER.md, E9).
    """
    def __new__(cls, an: float, bn: float, cn: float) -> Self: ...
    @classmethod
    def paper(cls) -> NominalModel:
        """The paper's model computed from `(k, Td, T) = (0.822, 0.009, 0.1418)`."""
    @classmethod
    def paper_printed(cls) -> NominalModel:
        """The coefficients as printed in the paper (`An = 118.1663`, docs/PAPER.md, E9)."""
    @classmethod
    def from_fopdt(cls, k: float, td: float, t: float) -> NominalModel:
        """The model of an FOPDT `k e^(-td s)/(t s + 1)` with the dead time
        replaced by a lag (Eq. 42): `k` krpm/V, `td`, `t` in s.
        """
    @property
    def an(self) -> float:
        """`An`, 1/s."""
    @property
    def bn(self) -> float:
        """`Bn`, 1/s^2."""
    @property
    def cn(self) -> float:
        """`Cn`, krpm/(V s^2)."""
    def dc_gain(self) -> float:
        """Steady-state gain `Cn / Bn`, krpm/V (`inf` for `Bn = 0`)."""
    def poles(self) -> tuple[complex, complex]:
        """The poles as complex numbers."""
    def transfer_function(self) -> tuple[list[float], list[float]]:
        """`(num, den)` coefficient lists of the transfer function, highest
        power first: `([cn], [1, an, bn])`.
        """
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> NominalModel:
        """The model described by JSON text."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class Fopdt:
    """A first-order-plus-dead-time model `k e^(-td s) / (t s + 1)`: gain `k`
    (krpm/V), dead time `td` and time constant `t` (s), all positive.
    `Fopdt()` is the paper's motor (0.822, 0.009, 0.1418).
    """
    def __new__(cls, k: float | None = None, td: float | None = None, t: float | None = None) -> Self: ...
    @property
    def k(self) -> float:
        """Gain, krpm/V."""
    @property
    def td(self) -> float:
        """Dead time, s."""
    @property
    def t(self) -> float:
        """Time constant, s."""
    def nominal_model(self) -> NominalModel:
        """The nominal model with the dead time replaced by a lag (Eq. 42)."""
    def ziegler_nichols(self, method: str = "ultimate_gain") -> tuple[float, float, float]:
        """Ziegler-Nichols PID gains `(kp, ki, kd)` in the parallel form (V/krpm,
        V/(krpm s), V s/krpm); `method` is `"ultimate_gain"` or
        `"reaction_curve"`.
        """
    def ultimate_point(self) -> tuple[float, float]:
        """The ultimate point `(ku V/krpm, pu s)` of the FOPDT in a P loop."""
    def __reduce__(self) -> tuple[Any, tuple[float, float, float]]: ...
    def __eq__(self, value: object, /) -> bool: ...

# -- references, disturbances, sensor, uncertainty ---------------------------

@disjoint_base
class Reference:
    """Base class of the speed references (rpm). `eval(t)` gives
    `(r, r', r'')` in rpm, rpm/s, rpm/s^2 for a float or an array of times
    (s).
    """
    def eval(self, t: _ArrayLike) -> tuple[Any, Any, Any]:
        """`(r, r_dot, r_ddot)` at the times `t` (s; a float or a 1-D array),
        rpm, rpm/s, rpm/s^2.
        """
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> Reference:
        """The object described by JSON text (as `to_json` gives)."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

# -- the members of Reference (scripts/stubgen.py) --

@final
class ConstantReference(Reference):
    """A constant set point `value` (rpm)."""
    def __new__(cls, value: float) -> Self: ...

@final
class StepReference(Reference):
    """A step from `initial` to `final_value` (rpm) at time `at` (s). The
    default is the paper's test, 0 -> 1000 rpm at `t = 0`.
    """
    def __new__(cls, initial: float = 0.0, final_value: float = 1000.0, at: float = 0.0) -> Self: ...

@final
class SquareReference(Reference):
    """Square wave `offset +- amplitude` (rpm) of `period` (s) from `start` (s);
    the paper's test is 1500 +- 100 rpm.
    """
    def __new__(cls, offset: float, amplitude: float, period: float, start: float = 0.0) -> Self: ...

@final
class RampReference(Reference):
    """`initial` (rpm) until `at` (s), then a ramp of `slope` (rpm/s) until
    `final_value` (rpm).
    """
    def __new__(cls, initial: float, slope: float, at: float, final_value: float) -> Self: ...

@final
class SmoothStepReference(Reference):
    """A smooth transition from `initial` to `final_value` (rpm) over
    `[at, at + duration]` (s) with exact derivatives; `shape` is
    `"quintic"` (default) or `"cosine"`.
    """
    def __new__(
        cls, initial: float, final_value: float, at: float, duration: float, shape: str = "quintic"
    ) -> Self: ...

# -- end of the members of Reference --

@disjoint_base
class Disturbance:
    """Base class of the disturbance components. Amplitudes are in the plant's
    disturbance unit: `D` of the nominal model in krpm/s^2 (model units), a
    `y'` term of the FOPDT in krpm/s, the load torque of the drive in N m.
    `eval(t)` samples the component on a float or a 1-D array of times (s).
    """
    def eval(self, t: _ArrayLike) -> Any:
        """`d(t)` for a float or a 1-D array of times (s). Noise draws its
        knots in order from `t = 0`: its value at `t` costs time in
        proportion to `t * bandwidth` (an array, in any order, once for
        its largest time), with the GIL released.
        """
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> Disturbance:
        """The object described by JSON text (as `to_json` gives)."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

# -- the members of Disturbance (scripts/stubgen.py) --

@final
class StepDisturbance(Disturbance):
    """`amplitude` from time `at` (s) on."""
    def __new__(cls, at: float, amplitude: float) -> Self: ...

@final
class PulseDisturbance(Disturbance):
    """Rectangular pulses of `amplitude` and `width` (s), one per `period` (s),
    the first at `start` (s).
    """
    def __new__(cls, start: float, period: float, width: float, amplitude: float) -> Self: ...

@final
class SineDisturbance(Disturbance):
    """`amplitude sin(2 pi frequency t + phase)`: `frequency` in Hz, `phase`
    in rad.
    """
    def __new__(cls, amplitude: float, frequency: float, phase: float = 0.0) -> Self: ...

@final
class NoiseDisturbance(Disturbance):
    """Seeded band-limited Gaussian noise of time-averaged RMS `rms` and
    `bandwidth` (Hz).
    """
    def __new__(cls, rms: float, bandwidth: float, seed: int | None = None) -> Self: ...

# -- end of the members of Disturbance --

@final
class Sensor:
    """The speed sensor: Gaussian noise of RMS `noise_rms` (rpm) on the speed
    and `y_dot_noise_rms` (rpm/s) on its derivative, from `seed`; an
    optional encoder of `encoder_cpr` counts per revolution (a quadrature
    encoder of n lines decoded x4 has 4 n) read through a hardware counter
    of `counter_bits` bits (2..32, it wraps; the raw count is what an
    encoder observer is fed, the count difference per period is the
    measured speed) that counts modulo `counter_modulus` when given (an
    auto-reload register at `counter_modulus - 1`, often `encoder_cpr -
    1`; `2 <= counter_modulus <= 2^counter_bits`) rather than
    `2^counter_bits`; a delay of `delay_samples` controller samples; a
    `fault` of the encoder's count from a time on, a dict: `{"kind":
    "stuck", "at": t}` (the count freezes), `{"kind": "swapped", "at": t}`
    (A/B swapped: it runs backwards), `{"kind": "jump", "at": t, "counts":
    n}` (it jumps by `n` and stays offset), `{"kind": "glitch_burst", "at":
    t, "counts": n, "every": m, "n": j}` (`j` single-sample glitches of `n`
    counts every `m` samples) or `{"kind": "dropout", "at": t, "duration":
    d}` (it freezes for `d` s). `Sensor()` is ideal.
    """
    def __new__(
        cls,
        *,
        noise_rms: float = 0.0,
        y_dot_noise_rms: float = 0.0,
        seed: int | None = None,
        encoder_cpr: int | None = None,
        delay_samples: int | None = None,
        counter_bits: int | None = None,
        counter_modulus: int | None = None,
        fault: dict[str, Any] | None = None,
    ) -> Self: ...
    @property
    def ideal(self) -> bool:
        """True when the sensor is ideal."""
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> Sensor:
        """The object described by JSON text (as `to_json` gives)."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

@disjoint_base
class Uncertainty:
    """Base class of the parameter uncertainty of the nominal plant:
    deviations `dA` (1/s, multiplies `y'`), `dB` (1/s^2, multiplies `y`) and
    `dC` (krpm/(V s^2), multiplies `u`) added to the nominal model
    (docs/PAPER.md, E13).
    """
    def resolve(self) -> tuple[float, float, float]:
        """The deviations `(da, db, dc)` it stands for (drawn for a uniform
        one; the same seed always gives the same draw).
        """
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> Uncertainty:
        """The object described by JSON text (as `to_json` gives)."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...

# -- the members of Uncertainty (scripts/stubgen.py) --

@final
class NoUncertainty(Uncertainty):
    """The true plant is the nominal model."""
    def __new__(cls) -> Self: ...

@final
class FixedUncertainty(Uncertainty):
    """Fixed deviations `da` (1/s), `db` (1/s^2), `dc` (krpm/(V s^2))."""
    def __new__(cls, da: float = 0.0, db: float = 0.0, dc: float = 0.0) -> Self: ...

@final
class UniformUncertainty(Uncertainty):
    """Deviations drawn uniformly in `[-max, max]` (units as
    `FixedUncertainty`) from `seed`.
    """
    def __new__(
        cls, da_max: float = 0.0, db_max: float = 0.0, dc_max: float = 0.0, seed: int | None = None
    ) -> Self: ...

# -- end of the members of Uncertainty --

# -- differentiators, plants --------------------------------------------------

@disjoint_base
class Differentiator:
    """Base class of the derivative estimators (for speed-only sensing).
    `update(y)` feeds one sample and returns the estimate of `y'`, in the
    units of `y` per second; `update_many(ys)` feeds a whole 1-D array and
    returns the estimates. The first sample after construction or `reset()`
    only initialises (estimate 0). Non-finite samples are skipped (the last
    estimate is returned).

    As the `estimator=` of a controller, the sample period must be the
    controller's `dt`, and the signal is the speed in rpm (a Levant bound
    `l` is given in rpm/s^2 and converted to the controller's krpm).
    """
    def update(self, y: float) -> float:
        """Feeds sample `y` and returns the estimate of `y'`."""
    def update_many(self, ys: _ArrayLike) -> npt.NDArray[np.float64]:
        """Feeds every sample of the 1-D array `ys` in order and returns the
        estimates, one per sample.
        """
    def init(self, y: float, y_dot: float) -> None:
        """Initialises from sample `y` with a known derivative `y_dot`."""
    def reset(self) -> None:
        """Back to the freshly built state."""
    @property
    def estimate(self) -> float:
        """The last estimate (0 before the first sample)."""
    @property
    def started(self) -> bool:
        """True once a finite sample has initialised the state."""
    @property
    def dt(self) -> float:
        """The sample period, s."""

# -- the members of Differentiator (scripts/stubgen.py) --

@final
class FilteredDifference(Differentiator):
    """Backward difference through a first-order low-pass of time constant
    `tau` (s, `>= 0`; 0 is the plain difference), at sample period `dt` (s).
    """
    def __new__(cls, tau: float = 0.001, dt: float = 0.0001) -> Self: ...
    @property
    def tau(self) -> float:
        """The low-pass time constant, s."""

@final
class Levant(Differentiator):
    """Levant's robust exact differentiator for signals with `|y''| <= l`
    (units of `y` per s^2), at sample period `dt` (s), with gains
    `lambda1 = 1.5`, `lambda0 = 1.1` and `substeps` Euler steps per sample.
    """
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
    def state(self) -> tuple[float, float]:
        """The state `(z0, z1)`: estimates of `y` and `y'`."""

# -- end of the members of Differentiator --

# -- encoder observers ---------------------------------------------------------

@disjoint_base
class EncoderObserver:
    """Base class of the encoder observers: they take the raw count of an
    encoder's hardware counter (wrapping) once per sample and estimate the
    speed (rpm), its derivative (rpm/s) and, for the model-based observer,
    the lumped disturbance of the nominal model (rpm/s^2).

    As a controller's observer (`controller.with_observer(obs)`), its
    `cpr` and `counter_bits` must match the scenario's `Sensor`, its `dt`
    the controller's, and an unset `bandwidth` takes the tuning rule for
    that controller. Stepped on its own: `update(count)` returns
    `(y, y_dot, d)`, `apply(u)` gives the command (V) of the coming period,
    `update_many(counts, u=None)` runs a whole record.
    """
    def update(self, count: int) -> tuple[float, float, float]:
        """Feeds the counter value `count` (an integer in [0, 2^32)) and
        returns `(y rpm, y_dot rpm/s, d rpm/s^2)`.
        """
    def apply(self, u: float) -> None:
        """The command (V) that acts over the coming sample period (ignored by
        the tracking observer). A non-finite value, or one that by itself
        would change the speed within one sample by more than the count can
        tell from an alias (9.4e7 V for the paper's model at 10 kHz through
        65,536 counts per revolution), is a fault and counts as 0 V: the
        estimates stay finite.
        """
    def update_many(
        self, counts: _ArrayLike, u: _ArrayLike | None = None
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Runs a whole record: `counts` (1-D integers) and optionally the
        command `u` (V) applied after each count; returns the arrays
        `(y, y_dot, d)` in rpm, rpm/s, rpm/s^2.
        """
    def reset(self) -> None:
        """Back to the freshly built state."""
    @property
    def estimate(self) -> tuple[float, float, float]:
        """The last estimate `(y, y_dot, d)`, rpm, rpm/s, rpm/s^2."""
    @property
    def dt(self) -> float:
        """The sample period, s."""
    @property
    def bandwidth(self) -> float:
        """The bandwidth this observer runs at, rad/s (the rule's where none
        was given, for the paper's design).
        """
    @property
    def cpr(self) -> int:
        """Counts per revolution."""
    @property
    def counter_modulus(self) -> int | None:
        """The counter's modulus, `None` for `2^counter_bits`."""
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    def __copy__(self) -> Self:
        """A copy with the estimate as it is: its next `update` gives what the
        original's would.
        """
    def __deepcopy__(self, _memo: Any) -> Self:
        """As `__copy__`: the state is copied, not shared."""

# -- the members of EncoderObserver (scripts/stubgen.py) --

@final
class TrackingObserver(EncoderObserver):
    """Tracking observer (a phase-locked loop on the count, as ODrive and
    moteus run) with states position, speed and acceleration and a triple
    pole at `bandwidth` (rad/s; default `min(1000, 0.25/dt)`), on an
    encoder of `cpr` counts per revolution read through a `counter_bits`
    counter (that counts modulo `counter_modulus` when given: an
    auto-reload register at `counter_modulus - 1`, `2 <= counter_modulus
    <= 2^counter_bits`), at sample period `dt` (s). Knows nothing of the plant; a
    standstill dead band reports 0 rpm at rest.
    """
    def __new__(
        cls,
        cpr: int,
        *,
        counter_bits: int | None = None,
        counter_modulus: int | None = None,
        bandwidth: float | None = None,
        dt: float = 0.0001,
    ) -> Self: ...

@final
class ModelObserver(EncoderObserver):
    """Model-based extended state observer: the nominal `model` (default the
    paper's) driven by the applied command, corrected by the count, with
    the lumped disturbance as a fourth state (no speed bias from model
    mismatch), discretised exactly at `dt` (s), four poles at `bandwidth`
    (rad/s; default twice the controller's reaching bandwidth, 320 rad/s
    for the paper's design, capped at 0.25/dt), on an encoder of `cpr`
    counts per revolution read through a `counter_bits` counter (that
    counts modulo `counter_modulus` when given). As a
    controller's observer it uses the controller's model; with
    `feed_forward=True` its disturbance estimate also enters the
    controller's equivalent control (a load is then removed at the
    observer's bandwidth rather than by the surface's slow integral).
    """
    def __new__(
        cls,
        cpr: int,
        *,
        counter_bits: int | None = None,
        counter_modulus: int | None = None,
        bandwidth: float | None = None,
        dt: float = 0.0001,
        model: NominalModel | None = None,
        feed_forward: bool = False,
    ) -> Self: ...

# -- end of the members of EncoderObserver --

@disjoint_base
class Plant:
    """Base class of the plants. As a scenario's `plant` it is plain data; it
    can also be stepped from Python: `step(u, dt)` holds the voltage `u`
    (V) for `dt` seconds (RK4 in `substeps` substeps, disturbance `d` held,
    in the plant's disturbance unit, or `disturbance` sampled as `simulate`
    samples a scenario's) and returns the speed (rpm) and its derivative
    (rpm/s).
    """
    def step(
        self,
        u: float,
        dt: float,
        *,
        d: float = 0.0,
        t: float | None = None,
        disturbance: Disturbance | Sequence[Disturbance] | None = None,
        substeps: int | None = None,
    ) -> tuple[float, float]:
        """Advances by `dt` seconds with voltage `u` (V) held, in `substeps`
        RK4 substeps of `h = dt / substeps` (default 1), and returns
        `(y rpm, y_dot rpm/s)` at the end, with the disturbance there acting.

        The disturbance (the plant's unit) is either `d`, held over the
        step, or `disturbance` (a disturbance or a sequence of them, summed,
        as a scenario's `disturbances`), sampled at the start, middle and
        end of each substep exactly as `simulate` samples it: `t` (s,
        required with `disturbance`) is the time at the start of the step,
        substep `i` starts at `t + i h`, and the start of the step takes the
        sample of the end of the previous step when this step continues it
        (the same disturbance, `t` within `h / 2` of where that step ended,
        as in a loop over `t = k dt`), else `disturbance.eval(t)`. Stepping
        with `t = k dt`, `k = 0, 1, ...`, the `dt` and `substeps` of a
        scenario then integrates the plant bit for bit as `simulate` does
        (`d` gives the value `simulate` records at the next sample).
        `ValueError` naming `t` when it is missing or not finite, naming `d`
        when both `d` and `disturbance` are given.
        """
    def output(self, u: float = 0.0, d: float = 0.0) -> tuple[float, float]:
        """`(y rpm, y_dot rpm/s)` in the current state with `u` (V) and `d`
        acting.
        """
    def reset(self) -> None:
        """Back to rest (and an empty delay line)."""
    @property
    def d(self) -> float:
        """The disturbance acting in the current state (the plant's unit): the
        `d` held over the last step, or `disturbance` sampled at its end
        (what `simulate` records as `d` at the next sample); 0 at rest.
        """
    @property
    def state(self) -> npt.NDArray[np.float64]:
        """The state vector, plant units (see `state_names`)."""
    @property
    def state_names(self) -> list[str]:
        """Names (with units) of the states."""
    @property
    def parameter_names(self) -> list[str]:
        """The names of this plant's parameters that `perturbed` and the
        Monte Carlo's `uncertainty` take (`an`, `bn`, `cn` of the nominal
        plant; `k`, `td`, `t` of the FOPDT; the drive's physical ones).
        """
    def perturbed(
        self, relative: dict[str, float] | None = None, *, absolute: dict[str, float] | None = None
    ) -> Plant:
        """A copy of this plant with parameters changed: `relative` a dict of
        signed fractions (`{"k": -0.2}`: 20 % less gain), `absolute` a dict
        of signed changes in the parameters' units (`{"td": 0.001}`: 1 ms
        more dead time). Names as `parameter_names`; the result is
        validated (errors name the parameter).
        """
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> Plant:
        """The plant described by JSON text."""
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __copy__(self) -> Self:
        """A copy in the same state (and, for a FOPDT plant, with the same substep
        `h`). A plant rebuilt from a pickle or JSON starts at rest.
        """
    def __deepcopy__(self, _memo: Any) -> Self:
        """As `__copy__`: the state is copied, not shared."""

# -- the members of Plant (scripts/stubgen.py) --

@final
class NominalPlant(Plant):
    """The nominal second-order plant `y'' = -An y' - Bn y + Cn u + D` with
    `model` (default `NominalModel.paper()`); states `[y krpm, y' krpm/s]`,
    disturbance `D` in krpm/s^2.
    """
    def __new__(cls, model: NominalModel | None = None) -> Self: ...

@final
class FopdtPlant(Plant):
    """The FOPDT `k e^(-td s)/(t s + 1)` with its true dead time (default: the
    paper's motor, `k` krpm/V, `td`, `t` in s); state `[y krpm]`,
    disturbance added to `y'` in krpm/s. `h` (s) is the RK4 substep used
    when stepped from Python (the dead time is a delay line of that step); a
    scenario uses its own `dt / substeps`. `h` is not part of the plain
    data: a plant rebuilt from JSON or a pickle has the default.
    """
    def __new__(
        cls, k: float | None = None, td: float | None = None, t: float | None = None, *, h: float = 0.0001
    ) -> Self: ...

@final
class DrivePlant(Plant):
    """The two-inertia electromechanical drive (docs/PAPER.md, Eq. 27-30), SI
    parameters (defaults: the calibrated motor of motor-plant); states
    `[i A, wm rad/s, wL rad/s, thm rad, thL rad]`, disturbance = load
    torque in N m.
    """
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
    def steady_speed_rpm(self, v: float) -> float:
        """Steady-state load speed (rpm) at constant voltage `v` (V) without
        load torque.
        """

# -- end of the members of Plant --

# -- controllers --------------------------------------------------------------

@final
class StepOutput:
    """The breakdown of one control step (pid-rs's `ControlOutput`): `u`,
    `u_eq`, `u_sw` in V; `s`, `s_dot` in controller units; `e` in krpm and
    `e_dot` in krpm/s (model units, as the controller sees them); `status`
    the bit set of `smc_core::Status` (1 saturated, 2 windup held, 4 fault,
    8 estimated derivative, 16 started, 32 estimated speed, 64 coasting,
    128 sensor fault).
    """
    @property
    def u(self) -> float:
        """Command, V."""
    @property
    def u_eq(self) -> float:
        """Equivalent control, V."""
    @property
    def u_sw(self) -> float:
        """Switching control, V."""
    @property
    def s(self) -> float:
        """Sliding variable."""
    @property
    def s_dot(self) -> float:
        """Its derivative."""
    @property
    def e(self) -> float:
        """Error, krpm."""
    @property
    def e_dot(self) -> float:
        """Error derivative, krpm/s."""
    @property
    def status(self) -> int:
        """Status bits."""

@disjoint_base
class Controller:
    """Base class of the controllers. Every controller runs at the fixed
    sample period `dt` (s) and limits its command to `u_max` (V);
    `step(r, y, y_dot)` takes the reference and the measurement in rpm
    (rpm/s) and returns a `StepOutput`. Without `y_dot` the controller's
    `estimator` supplies it. `to_dict()` / `to_json()` give the plain-data
    setup of motor-plant (model units), which `smc.simulate` and the Monte
    Carlo build controllers from. `with_float("f32")` gives the same
    controller built and stepped in f32, as the f32 firmware export builds
    it.
    """
    def step(
        self,
        r: float,
        y: float,
        y_dot: float | None = None,
        *,
        r_dot: float = 0.0,
        r_ddot: float = 0.0,
    ) -> StepOutput:
        """One control step with reference `r` (rpm), `r_dot` (rpm/s),
        `r_ddot` (rpm/s^2) and measurement `y` (rpm), `y_dot` (rpm/s, or
        `None` to estimate it). A non-finite input holds the last command
        and raises the fault flag (status bit 4), as the Rust contract says.
        An exception raised by a reaching law given as a Python callable
        (`CallableRate`) is raised here.
        """
    def step_count(
        self,
        r: float,
        count: int,
        *,
        r_dot: float = 0.0,
        r_ddot: float = 0.0,
    ) -> StepOutput:
        """One step on the raw count of the encoder (`count`, the counter's
        value this sample, wrapping at its width) with the set point `r`
        (rpm, and `r_dot`, `r_ddot`): the controller's encoder observer
        (`with_observer`) estimates the speed, behind its supervision
        (`with_supervision`) if it has one. Tell it the voltage applied
        over the coming period with `applied(u)` (the command itself
        when nothing limits it). `ValueError` naming `count` without an
        observer.
        """
    def applied(self, u: float) -> None:
        """Tells the controller the voltage `u` (V) applied over the coming
        period (its encoder observer and supervision use it).
        """
    def reset(self) -> None:
        """Back to the freshly built state (the next step is a bumpless start)."""
    def with_float(self, float: str) -> Controller:
        """The same controller built in the precision `float`: `"f32"`, as
        on a microcontroller with a single-precision FPU (every number
        of the setup rounded to the nearest f32 where it reaches a
        constructor, as `to_rust("f32")` writes it, and each step's
        inputs, in krpm, rounded to f32; its outputs widened exactly),
        or `"f64"` (the default). The f32 controller steps bit for bit
        like the f32 export's; `smc.simulate` and the scalar Monte Carlo
        run it as it is (the batched engine runs f64 only and leaves it
        to the scalar path), and `to_json()` names it (`"float": "f32"`).
        `ValueError` naming `float`.
        """
    def with_supervision(self, dmax: float | None = None, *, enabled: bool = True) -> Controller:
        """The same controller with its encoder supervised
        (`smc_core::observer::supervision`): each count difference
        checked against the largest speed and acceleration the model,
        `u_max` and `dmax` allow (an isolated implausible one is a glitch:
        ignored and counted), and a stuck count, swapped A/B, persistent
        implausible counts or a disturbance estimate beyond
        `Cn u_max + dmax` latched as a fault (`fault`, status bit 128
        with the fault bit 4) that the fault policy turns into a held,
        then zero, command until `clear_fault()`. `dmax` in krpm/s^2
        (default the design's, 800). Needs an encoder observer
        (`with_observer`); `enabled=False` removes the supervision.
        """
    def set_observer_bandwidth(self, bandwidth: float) -> None:

        """Live re-tuning of the encoder observer's bandwidth (rad/s): its
        gains become those of an observer built at `bandwidth`, its
        estimate is kept (no restart), and the remaining error decays at
        the new rate; `observer` and `to_json()` show the new bandwidth.
        `ValueError` naming `bandwidth` (nothing changes), or `observer`
        when the controller has none.
        """
    def with_shaper(
        self, v_max: float | None = None, a_max: float | None = None, *, enabled: bool = True
    ) -> Controller:
        """The same controller with its set point shaped
        (`smc_core::setpoint`): it steps on a reference that moves to
        the set point `r` within the rate `v_max` (rpm/s) and the
        acceleration `a_max` (rpm/s^2) and stops there without passing
        it (`r_dot`, `r_ddot` given to `step` are then ignored); the
        trajectory starts at the measured (or, with an encoder observer,
        the estimated) speed after a reset, a fault or a non-finite set
        point, so a restart is bumpless. `Design.shaper()` gives the
        limits a design allows. `enabled=False` removes the shaping.
        `ValueError` naming `v_max` or `a_max`.
        """
    @property
    def shaper(self) -> dict[str, float] | None:
        """The set-point shaper's limits, `{"v_max": rpm/s, "a_max":
        rpm/s^2}` (as `with_shaper` takes them; `to_json()` holds them in
        krpm/s and krpm/s^2), or `None`.
        """
    @property
    def supervision(self) -> dict[str, Any] | None:
        """The encoder supervision's plain-data form (dict), or `None`."""
    @property
    def fault(self) -> str | None:
        """The latched sensor fault (`"stuck"`, `"implausible"`,
        `"disturbance"` or `"reversed"`), or `None`.
        """
    def clear_fault(self) -> None:
        """Clears the latched sensor fault and restarts the loop (the
        observer re-initialises on the next count, the controller starts
        bumplessly).
        """
    def with_observer(self, observer: EncoderObserver | None) -> Controller:
        """The same controller fed by the encoder observer `observer` (a
        `TrackingObserver` or `ModelObserver` of this controller's `dt`): in
        a simulation whose sensor has the observer's encoder, the controller
        then takes its speed and acceleration from the observer, fed with
        the raw count and the applied voltage. `None` removes it.
        """
    @property
    def observer(self) -> dict[str, Any] | None:
        """The encoder observer's plain-data form (dict), or `None`."""
    @property
    def dt(self) -> float:
        """The sample period, s."""
    @property
    def u_max(self) -> float:
        """The input limit, V."""
    @property
    def label(self) -> str:
        """A short label for tables and plots; `" (f32)"` after it for a
        controller that steps in f32.
        """
    def to_dict(self) -> dict[str, Any]:
        """The plain-data setup, as a dict (model units)."""
    def to_json(self) -> str:
        """The plain-data setup, as JSON text."""
    def to_rust(self, float: str = "f32", name: str = "controller", form: str = "fn") -> str:
        """Rust source for firmware that builds exactly this controller with
        smc-core (`motor_plant::export::to_rust` of its setup, `to_json()`):
        its law with every number written out (in `float="f32"` the nearest
        f32 of each), its `y'` estimator (stepped with
        `Measurement::speed(y)` it estimates `y'` as `step(r, y)` does here)
        and its encoder observer (stepped with `Measurement::count(n)`).
        Inputs in krpm: this class takes rpm and divides by 1000 first. In
        f64 the Rust controller steps bit for bit like this one.

        `form="fn"` (every controller): a function `name() ->
        Result<impl Controller<T>, smc_core::Error>`. `form="const"`:
        `static` items named `name` in upper case, built by the compiler
        with smc-core's const constructors (a bad number fails the build),
        which compute the decays of the sample period as the run-time build
        does; for `Prrl2Smc`, `Eker2Smc` with `Sign` or
        `Tanh`, `Reaching2Smc` with `PowerRate` and `Sign` or `Tanh`, the
        `FilteredDifference` estimator, no observer or the
        `ModelObserver`, with or without the set-point shaper. `ValueError` naming `float`, `form` (what has no
        const constructor), `name` (not an identifier, or a Rust keyword),
        the number that overflows f32, or one that f32 loses (as
        `with_float("f32")` names it: a `dt` that rounds to 0).
        """
    @classmethod
    def from_json(cls, text: str) -> Controller:
        """The controller described by JSON text (as `to_json` gives; missing
        fields take the designed defaults).
        """
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __copy__(self) -> Self:
        """A copy with the state as it is: its next `step` gives what the original's
        would. A controller rebuilt from a pickle or JSON starts at rest.
        """
    def __deepcopy__(self, _memo: Any) -> Self:
        """As `__copy__`: the state is copied, not shared."""
    @property
    def precision(self) -> str:
        """The precision the controller steps in, `"f64"` or `"f32"`
        (`with_float`; the `float` of its plain data).
        """

# -- the members of Controller (scripts/stubgen.py) --

@final
class Prrl2Smc(Controller):
    """The paper's controller: second-order SMC on the PID surface
    `s' + beta s = kp e + ki int(e) + kd e'` with the power rate reaching
    law `s' = -k |s|^alpha sign(s)` in the equivalent control and
    `u_sw = lambda1 s + ks tanh(s'/omega)` (docs/PAPER.md, derived law).

    Units (model units, errors in krpm): `kp` 1/s, `ki` 1/s^2, `kd`
    dimensionless, `beta` 1/s, `lambda1` V per unit of `s`, `ks` V, `omega`
    units of `s'`, `k` units of `s^(1-alpha)`/s, `alpha` in (0, 1); `dt` s,
    `u_max` V. `None` takes the designed default of `smc.paper_design()`
    (kp 40, ki 2, kd 0.5, beta 160, lambda1 79.49, ks 1.490, omega 1.500,
    k 20, alpha 0.5, dt 1e-4, u_max 12). `printed=True` drops the term
    `kd Bn ym` as Eq. 25/40 print it (docs/PAPER.md, E12), for ablation only.
    `bumpless=True` (default) starts with `s = sigma / beta`, `s' = 0`;
    `on_surface=True` (the controllers of an `smc.Design`; needs `ki > 0`)
    also sets the error integral so that `s = s' = 0` at the first step:
    no reaching phase, and with a design's critically damped surface a
    step from rest without overshoot (docs/DESIGN.md).
    `discretisation="implicit"` evaluates the power rate law by its
    backward Euler step (no numerical chattering; docs/PAPER.md,
    Discretisation); the default `"explicit"` is the paper's.
    """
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
        on_surface: bool = False,
        printed: bool = False,
        discretisation: str = "explicit",
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Eker2Smc(Controller):
    """Eker's second-order SMC (Eq. 12-17) on the PID surface: the equivalent
    control from `s'' = 0` and `u_sw = lambda1 s + ks w(s')` with
    `switching` `w` (default `Tanh(omega=1.5)`, Eq. 17; `Sign()` is
    Eq. 15). Units and defaults as `Prrl2Smc`. `discretisation="implicit"`
    (with `Sign()` or `Saturation`) takes the switching term's backward
    Euler step, the boundary layer widened by `dt kd Cn ks`.
    """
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
        on_surface: bool = False,
        discretisation: str = "explicit",
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Reaching2Smc(Controller):
    """A second-order SMC on the PID surface with any `reaching` law in the
    equivalent control (the PRRL generalised); `switching` on `s'` defaults
    to `Tanh(omega=1.5)`. Units and defaults as `Prrl2Smc`.
    """
    def __new__(
        cls,
        *,
        reaching: ReachingLaw | CallableRate | Callable[[float], float],
        kp: float | None = None,
        ki: float | None = None,
        kd: float | None = None,
        beta: float | None = None,
        lambda1: float | None = None,
        ks: float | None = None,
        switching: SwitchingFunction | None = None,
        bumpless: bool = True,
        on_surface: bool = False,
        discretisation: str = "explicit",
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Smc(Controller):
    """First-order (traditional) SMC on `s = e' + lc e` (Eq. 6-9, docs/PAPER.md, E1):
    `u = u_eq + k_sw w(s)` with `lc` (1/s, default 80), switching gain
    `k_sw` (V, default 1.490) and `switching` (default the boundary layer
    `Saturation(phi=6.0)`).
    """
    def __new__(
        cls,
        *,
        lc: float | None = None,
        k_sw: float | None = None,
        switching: SwitchingFunction | None = None,
        discretisation: str = "explicit",
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class SmcReaching(Controller):
    """First-order SMC on `s = e' + lc e` imposing any `reaching` law
    `s' = -rate(s)` (rate in krpm/s^2).
    """
    def __new__(
        cls,
        *,
        reaching: ReachingLaw | CallableRate | Callable[[float], float],
        lc: float | None = None,
        discretisation: str = "explicit",
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class SuperTwisting(Controller):
    """Super-twisting SMC (Levant) on `s = e' + lc e`: `lc` 1/s (default 80),
    `k1` (krpm/s^2)^(1/2) and `k2` krpm/s^3 (defaults from
    `L = Dmax omega_s`: 536.7 and 140800). `discretisation="implicit"`:
    the implicit super-twisting algorithm (docs/PAPER.md, Discretisation).
    """
    def __new__(
        cls,
        *,
        lc: float | None = None,
        k1: float | None = None,
        k2: float | None = None,
        discretisation: str = "explicit",
        model: NominalModel | None = None,
        dt: float | None = None,
        u_max: float | None = None,
        estimator: Differentiator | None = None,
    ) -> Self: ...

@final
class Pid(Controller):
    """Parallel PID `u = kp e + ki int(e) + kd d` with a filtered derivative
    (`Tf = kd / (kp n)`), output limit and conditional-integration
    anti-windup: `kp` V/krpm, `ki` V/(krpm s), `kd` V s/krpm, filter
    coefficient `n` (default 10); the derivative acts on the measurement
    unless `derivative_on_error=True`.
    """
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
    """PID tuned by Ziegler-Nichols from the FOPDT `(k krpm/V, td s, t s)`
    (default: the paper's motor); `method` is `"ultimate_gain"` (default)
    or `"reaction_curve"`; derivative on the error by default (the textbook
    form the rules assume).
    """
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

# -- end of the members of Controller --

# -- simulation ---------------------------------------------------------------

@final
class Scenario:
    """A closed-loop simulation, plain data: plant, uncertainty, disturbances,
    sensor, reference (rpm), controller sample period `dt` (s), RK4
    `substeps` per sample, `duration` (s), actuator limit (V; the default
    `None` means the controller's own `u_max` is the only limit, so the
    input limit follows the controller: a 24 V controller drives the plant
    with up to 24 V; set it to model an actuator weaker than the
    controller assumes, and compare `u` with `u_applied`) and whether `y'`
    is measured. `Scenario()` is the paper's test: nominal model,
    0 -> 1000 rpm at t = 0, 10 kHz, 0.5 s, the controller's limit (12 V for
    the defaults), ideal sensor. A sensor whose counter cannot follow the
    scenario's speeds (twice the reference's peak) is refused: the count
    would alias (`ValueError` naming `sensor.counter_bits`, or
    `sensor.counter_modulus` when the sensor has one, with the
    largest speed it follows).
    """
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
    def dt(self) -> float:
        """Controller sample period, s."""
    @property
    def substeps(self) -> int:
        """RK4 substeps per sample."""
    @property
    def duration(self) -> float:
        """Simulated time, s."""
    @property
    def actuator_limit(self) -> float | None:
        """Actuator limit, V (`None`: the controller's own `u_max` only)."""
    @property
    def measure_y_dot(self) -> bool:
        """Whether `y'` is given to the controller."""
    @property
    def n_samples(self) -> int:
        """Number of recorded samples, `round(duration / dt)`."""
    @property
    def plant(self) -> Plant:
        """The plant."""
    @property
    def reference(self) -> Reference:
        """The reference."""
    @property
    def uncertainty(self) -> Uncertainty:
        """The uncertainty."""
    @property
    def sensor(self) -> Sensor:
        """The sensor."""
    @property
    def disturbances(self) -> list[Disturbance]:
        """The disturbance components."""
    def to_dict(self) -> dict[str, Any]:
        """The plain-data form, as a dict."""
    def to_json(self) -> str:
        """The plain-data form, as JSON text."""
    @classmethod
    def from_json(cls, text: str) -> Scenario:
        """The scenario described by JSON text (missing fields take the
        defaults of `Scenario()`: a missing `actuator_limit` is `None`, the
        controller's own limit), validated.
        """
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...

@final
class Run:
    """A recorded run. When the run finishes its signal buffers are moved, not
    copied, into read-only numpy arrays (`signals()` hands out the same
    arrays on every call, so a result costs no copy and no fresh memory);
    the metrics read those arrays in place and `to_mcap` copies them back
    into a motor-plant run.
    """
    @classmethod
    def from_arrays(
        cls,
        t: _ArrayLike,
        r: _ArrayLike,
        y_true: _ArrayLike,
        u: _ArrayLike,
        *,
        r_dot: _ArrayLike | None = None,
        r_ddot: _ArrayLike | None = None,
        y_dot_true: _ArrayLike | None = None,
        y_meas: _ArrayLike | None = None,
        y_dot_meas: _ArrayLike | None = None,
        u_applied: _ArrayLike | None = None,
        u_eq: _ArrayLike | None = None,
        u_sw: _ArrayLike | None = None,
        s: _ArrayLike | None = None,
        s_dot: _ArrayLike | None = None,
        e: _ArrayLike | None = None,
        e_dot: _ArrayLike | None = None,
        status: _ArrayLike | None = None,
        d: _ArrayLike | None = None,
        states: _ArrayLike | None = None,
        state_names: list[str] | None = None,
        dt: float | None = None,
        controller: Controller | None = None,
        scenario: Scenario | None = None,
    ) -> Run:
        """A run built from arrays (a bench log, a loop of one's own), with
        everything a simulated run has: its signals, the metrics and the
        MCAP log are motor-plant's, the same code as a simulation's.

        `t` (s, finite, strictly increasing, at least one sample), `r`
        (rpm), `y_true` (rpm) and `u` (V) are required; every other signal
        of `SIGNAL_NAMES` may be given by its name (1-D, one value per
        sample, units of the signal table). Those not given are filled:
        `y_meas = y_true`, `y_dot_meas = y_dot_true`, `u_applied = u`,
        `e = (r - y_meas) / 1000` and `e_dot = (r_dot - y_dot_meas) / 1000`
        (krpm, krpm/s, as the controllers define them), `status` 0, and NaN
        for the rest (`r_dot`, `r_ddot`, `y_dot_true`, `u_eq`, `u_sw`, `s`,
        `s_dot`, `d`), so a metric that reads an absent signal (the reaching
        time and `rms_s` read `s`) is NaN. `status` holds integers in
        [0, 255]. `states` (samples x states, plant units; 1-D for one
        state) defaults to no column, `state_names` to the names of the
        `scenario`'s plant when their number matches, else `x0`, `x1`, ...
        `dt` (s) defaults to the `scenario`'s, else the mean spacing of `t`
        (NaN for one sample). `controller` and `scenario` say what produced
        the run, when known (the MCAP log's metadata holds them).

        `ValueError` naming the parameter: a signal whose length differs
        from `t`'s, a `t` not finite or not strictly increasing, an array
        of more dimensions than its signal has, a `status` value that is
        not a bit set, a `dt` not positive; `TypeError` naming it for what
        is not an array of numbers.
        """
    def signals(self) -> dict[str, npt.NDArray[Any]]:
        """Every recorded signal as a dict of read-only numpy arrays, time `t`
        first (in the order of `SIGNAL_NAMES`; only those of `record` when
        the run was simulated with it); `status` is uint8 and `states` is
        2-D (samples x states, plant units). Every call returns the same
        arrays (no copy); `.copy()` one to modify it.
        """
    @property
    def state_names(self) -> list[str]:
        """Names of the plant states (with units)."""
    @property
    def dt(self) -> float:
        """Controller sample period, s."""
    @property
    def diverged_at(self) -> float | None:
        """Time (s) of the first sample whose speed left the physical range
        (|y| <= 1e7 rpm, or not finite), if the run diverged; the run stops
        there.
        """
    @property
    def controller_json(self) -> str | None:
        """The controller setup, as JSON text (`None` for a run built from
        arrays without `controller`).
        """
    @property
    def scenario_json(self) -> str | None:
        """The scenario, as JSON text (`None` for a run built from arrays
        without `scenario`).
        """
    def controller(self) -> Controller | None:
        """A fresh controller object of the run's setup (`None` for a run
        built from arrays without `controller`).
        """
    def scenario(self) -> Scenario | None:
        """The scenario object (`None` for a run built from arrays without
        `scenario`).
        """
    def __len__(self) -> int: ...
    def metrics(
        self,
        *,
        band: float = 0.02,
        window: float | None = None,
        reaching_eps: float = 0.01,
        chattering_window: float = 0.4,
        cutoff_hz: float = 50.0,
        detrend: str = "mean",
    ) -> dict[str, float]:
        """The metrics (see `METRIC_NAMES`, then `CHATTERING_NAMES`) as a dict
        of floats, computed by motor-plant's metrics: `band` is the settling
        band (fraction of the step, default 2 %), `window` the steady-state
        window (s, default the last 10 % of the run), `reaching_eps` the
        `|s|` threshold of the reaching time; the chattering metrics are
        taken over the last `chattering_window` of the run (fraction,
        default 0.4) with the spectral cutoff `cutoff_hz` (default 50 Hz,
        above the designed loop's 25 Hz reaching bandwidth); `detrend`
        (`"mean"`, default, or `"linear"`) is what the spectral metrics
        remove first (`smc.chattering_metrics`).
        """
    def to_mcap(self, path: str) -> str:
        """Writes the run as an MCAP file with motor-plant's writer (topics
        `/reference`, `/controller`, `/plant`, `/disturbance`,
        `/measurement`; JSON messages, zstd chunks), atomically, with a
        metadata record `smc.run` holding the `controller` and `scenario`
        that produced it (their JSON, as `to_json` gives) and the
        `library` version (a run built from arrays has the entries it was
        given). Returns the path written.
        """

def simulate(
    controller: Controller | None = None,
    scenario: Scenario | None = None,
    *,
    record: Sequence[str] | None = None,
) -> Run:
    """Runs the closed loop in Rust with the GIL released: `controller`
    (default `Prrl2Smc()`) is rebuilt from its setup (the object you pass is
    not stepped) and `scenario` defaults to `Scenario()`. `record`, a list
    of names of `SIGNAL_NAMES`, records only those signals (and `t`),
    bit for bit as a full run records them: less memory and time per
    sample; the metrics need `r`, `y_true`, `u`, `u_applied` and `s`, and
    `to_mcap` every signal. Default: all. A run whose speed leaves the
    physical range (|y| <= 1e7 rpm) stops there (`diverged_at`, NaN
    metrics) and warns (`UserWarning`) with the likely cause.
    """
def chattering_metrics(
    t: _ArrayLike,
    u: _ArrayLike,
    s: _ArrayLike | None = None,
    *,
    window_fraction: float = 0.4,
    cutoff_hz: float = 50.0,
    detrend: str = "mean",
) -> dict[str, float]:
    """The chattering metrics of a recorded command (see `CHATTERING_NAMES`)
    as a dict: `t` (s, uniform), `u` (V) and optionally `s`, over the last
    `window_fraction` of the record, with the spectral cutoff `cutoff_hz`
    (Hz). For a bench log as much as for a run: `chattering_index` (V/s),
    `rms_above_cutoff` (V), `chattering_frequency` (Hz), `std_u` (V),
    `rms_s` (NaN without `s`). NaN only where a metric does not apply to
    a valid record (a constant `u` has no frequency); what the other metric
    functions refuse raises `ValueError` naming the parameter here too: a
    non-finite sample of `t`, `u` or `s`, lengths that differ, a `t` that is
    not strictly increasing or not uniform, a window of fewer than 2
    samples, a `cutoff_hz` at or above the Nyquist frequency. `detrend` is
    what the spectral metrics (`rms_above_cutoff`, `chattering_frequency`)
    remove before the DFT: `"mean"` (default) or `"linear"`, the
    least-squares line, so that a slow drift over the window (a convergence,
    not chattering) does not leak into every bin.
    """

@final
class Progress:
    """Progress and cancellation shared between Python and the Rust workers:
    `done` counts finished runs; `cancel()` makes the workers stop before
    their next run.
    """
    def __new__(cls) -> Self: ...
    @property
    def done(self) -> int:
        """Runs finished so far."""
    def cancel(self) -> None:
        """Asks the workers to stop; the running call raises
        `KeyboardInterrupt`.
        """
    @property
    def cancelled(self) -> bool:
        """True once `cancel()` was called."""

# The native layer of the public `smc.montecarlo`, `smc.sweep`,
# `smc.sweep_factory`, `smc.draw_scenarios` and `smc.draw_plants`
# (python/smc/batch.py and studies.py, which add the defaults for
# `controller` and `scenario`, the tqdm bar, Ctrl-C, executors and the grid
# of a sweep). The options they share have the same names and defaults here;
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
    cutoff_hz: float | None = None,
    engine: str | None = None,
) -> dict[str, npt.NDArray[Any]]:
    """Monte Carlo: runs `start .. start + n_runs` of `controller` on
    `scenario` with the noise re-seeded, run `i` from `run_seed(seed, i)`,
    and the plant drawn per run:

    - `uncertainty`: relative bounds on the plant's own parameters (any
      plant: `an`, `bn`, `cn` of the nominal one, `k`, `td`, `t` of the
      FOPDT, the drive's physical parameters), a fraction for all of them
      (0.2: each within +-20 %) or a dict of fractions by name;
      `uncertainty_abs`: a dict of absolute bounds in the parameters'
      units. Each parameter is drawn uniformly; columns `dev_<name>` give
      the relative change drawn.
    - `da_max`, `db_max`, `dc_max`: absolute bounds of the nominal plant's
      deviations (model units; all zero keeps the scenario's own
      uncertainty, re-seeded when it is uniform); a bound under 1 % of its
      coefficient warns.

    Metrics: over `[t_start, t_end]` (s; default the whole run, or up to
    `disturbance_at`), and with `disturbance_at` (s) the recovery after it:
    columns `peak_deviation` (rpm) and `recovery_time` (s, NaN when never
    back within `recovery_band` times the reference there). Returns a dict
    of arrays: `run`, `seed`, `da`, `db`, `dc`, the metrics, `ok`,
    `diverged`, `failed_saturated` (the run did not settle, or with
    `disturbance_at` did not recover, and the applied voltage stayed at the
    limit, the smaller of `u_max` and the actuator limit, with one sign
    over the final window of that span: the last `window` seconds, default
    its last 10 %), `sensor_fault` (the controller's encoder supervision
    latched a fault at some sample). A `disturbance_at` after the run's last sample, or a
    `t_start` at or after it, raises `ValueError`.

    Chattering (`MC_CHATTERING_NAMES`), over the steady window of the step
    metrics (the last `window` seconds of the span, default its last 10 %):
    `steady_total_variation` (V), `steady_chattering_index` (V/s),
    `steady_std_u` (V) of the command `u`, and with `cutoff_hz` (Hz, below
    the Nyquist frequency) `steady_rms_above_cutoff` (V), a spectral metric
    of the recorded command that the batched engine does not cover.

    `engine`: `"auto"` (default) runs the configurations motor-plant's
    batched engine covers on it (the runs side by side in SIMD lanes; the
    metrics agree with the scalar path's to rounding) and the others on the
    scalar path; `"batched"` insists (an error naming what is not covered),
    `"scalar"` takes the scalar path.
    """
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
    cutoff_hz: float | None = None,
) -> dict[str, npt.NDArray[Any]]:
    """Parameter sweep: one run of `scenario` per row of `values` (shape
    `(n_points, len(names))`), with the controller's parameters `names` set
    to the row. A name is plain, a numeric field of the controller
    (`"k"`, `"alpha"`, `"lambda1"`), `"u_max"` or a field of its surface
    (`"beta"`, `"kp"`), or dotted, a path into the controller's JSON
    (`to_json()`): `"reaching.k2"`, `"switching.omega"`, `"surface.kd"`,
    and from the setup's root `"estimator.tau"`, `"observer.<field>"`,
    `"model.an"`. Only numbers are sweepable (not a kind, a
    discretisation, a boolean), nor `dt`; an unknown name raises
    `ValueError` listing the valid ones. Every point is validated before
    any runs. Returns a dict of metric arrays, the chattering columns
    (`MC_CHATTERING_NAMES`), `ok`, `diverged`, `failed_saturated`, `sensor_fault` (as for
    `montecarlo`).
    """
def sweep_controllers(
    controllers: Sequence[Controller],
    scenario: Scenario,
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
    cutoff_hz: float | None = None,
    check_only: bool = False,
) -> dict[str, npt.NDArray[Any]]:
    """One run of `scenario` per controller of `controllers` (a sequence of
    controllers, built by the caller, e.g. by a factory per point of a
    grid), with the results of `sweep` (the metric arrays, the chattering
    columns, `ok`, `diverged`, `failed_saturated`, `sensor_fault`), in the order of
    `controllers`. Every controller is checked against the scenario (its
    `dt`, its sensor) before any run; an error names its index. With
    `check_only`, nothing runs: the columns of zero runs.
    """
def montecarlo_scenarios(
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
) -> list[Scenario]:
    """The scenarios of Monte Carlo runs `start .. start + n_runs`, exactly as
    `montecarlo` with the same `scenario`, spread (`da_max`, `db_max`,
    `dc_max`, `uncertainty`, `uncertainty_abs`) and `seed` runs them: run
    `i`'s plant drawn, its deviations and its noise seeded from
    `run_seed(seed, i)`. `simulate(controller, scenarios[k])` is run
    `start + k` of the Monte Carlo, bit for bit on its scalar path.
    """
def montecarlo_plants(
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
) -> list[Plant]:
    """The plants of Monte Carlo runs `start .. start + n_runs`, as
    `montecarlo` with the same arguments draws them (see
    `montecarlo_scenarios`), each on its own: a nominal plant's drawn
    deviations (`da_max`, `db_max`, `dc_max`, or the scenario's own
    uncertainty) folded into its coefficients (`NominalPlant` of a
    `NominalModel(an, bn, cn)` of the deviated values, the simulator's
    numbers bit for bit). The run's sensor noise and noise disturbances are
    seeded per run too: for a scenario with them, `montecarlo_scenarios`
    gives the whole run.
    """
def run_seed(base: int, index: int) -> int:
    """`run_seed(base, index)` for Python (documentation and tests)."""

# -- metrics, identification, design -----------------------------------------

@final
class Identification:
    """The result of a step-response identification: the least-squares FOPDT
    and its nominal model, Smith's two-point start, the step found, and
    the fit quality.
    """
    @property
    def fopdt(self) -> Fopdt:
        """The FOPDT fit (krpm/V, s, s); `td` is measured from the step."""
    @property
    def model(self) -> NominalModel:
        """Its nominal model (Eq. 42)."""
    @property
    def two_point(self) -> Fopdt:
        """Smith's two-point estimate (the least-squares start)."""
    @property
    def t_step(self) -> float:
        """Time of the step, s (on the axis of `t`)."""
    @property
    def step(self) -> float:
        """Step size, V."""
    @property
    def y0(self) -> float:
        """Initial speed, rpm (fitted)."""
    @property
    def t28(self) -> float:
        """Time of the 28.3 % crossing, s."""
    @property
    def t63(self) -> float:
        """Time of the 63.2 % crossing, s."""
    @property
    def y_final(self) -> float:
        """Final value used, rpm."""
    @property
    def rms(self) -> float:
        """RMS error of the fit, rpm."""
    @property
    def r2(self) -> float:
        """Coefficient of determination of the fit (1 is perfect)."""
    @property
    def samples(self) -> int:
        """Samples fitted (from the step on)."""
    @property
    def quantum(self) -> float | None:
        """The spacing of the log's levels, rpm, when it is quantised (at most
        half as many distinct speeds as samples from the step on, and a
        level at least 0.1 % of the step's response); `None` otherwise.
        """
    @property
    def offset_gain(self) -> float | None:
        """The plant's gain at the input's offset, `y0 / u0` (krpm/V), when
        the input steps from a non-zero `u0` and it differs from `k` by
        more than 2 % (friction: the gain depends on the step size);
        `None` otherwise.
        """
    @property
    def edge_lag(self) -> float:
        """The lag of edge counting taken off `td` (s; 0 without
        `edge_count_dt`).
        """
    @property
    def steps(self) -> int:

        """The number of steps of the input `u` when it is a staircase (two
        to eight steps, each level held for at least 8 samples), of which
        the last was fitted, from the level before it; 1 otherwise.
        """
    @property
    def poor(self) -> bool:
        """True when R^2 is below `POOR_FIT_R2` (0.99): an FOPDT does not
        describe the log.
        """

def rise_time(t: _ArrayLike, y: _ArrayLike, initial: float, final_value: float) -> float:
    """Rise time (s) from 10 % to 90 % of the step from `initial` to
    `final_value` (first crossings, interpolated); NaN when `y` never
    reaches the 90 % level (as `metrics()` reports it). Invalid input
    (lengths, non-finite samples, `final_value == initial`) raises
    `ValueError` naming the parameter.
    """
def settling_time(
    t: _ArrayLike, y: _ArrayLike, initial: float, final_value: float, band: float = 0.02
) -> float:
    """Settling time (s from `t[0]`) into the band `band * |step|` around
    `final_value`; NaN when `y` ends outside the band (it never settles,
    as `metrics()` reports it). Invalid input (lengths, non-finite
    samples, a band <= 0, `final_value == initial`) raises `ValueError`
    naming the parameter.
    """
def overshoot(y: _ArrayLike, initial: float, final_value: float) -> float:
    """Overshoot, % of the step (0 when `y` never passes `final_value`)."""
def steady_state_error(t: _ArrayLike, r: _ArrayLike, y: _ArrayLike, window: float) -> float:
    """Mean of `r - y` over the last `window` seconds."""
def iae(t: _ArrayLike, e: _ArrayLike) -> float:
    """`int |e| dt` (trapezoidal)."""
def ise(t: _ArrayLike, e: _ArrayLike) -> float:
    """`int e^2 dt` (trapezoidal)."""
def itae(t: _ArrayLike, e: _ArrayLike) -> float:
    """`int (t - t0) |e| dt` (trapezoidal)."""
def total_variation(u: _ArrayLike) -> float:
    """`sum |u[k+1] - u[k]|` (V): chattering."""
def control_energy(t: _ArrayLike, u: _ArrayLike) -> float:
    """`int u^2 dt` of the zero-order-held command (V^2 s)."""
def reaching_time(t: _ArrayLike, s: _ArrayLike, eps: float) -> float:
    """First time (s from `t[0]`) from which `|s| <= eps` holds to the end;
    NaN when `|s|` ends above `eps` (as `metrics()` reports it). Invalid
    input raises `ValueError` naming the parameter.
    """
def disturbance_recovery(
    t: _ArrayLike,
    y: _ArrayLike,
    reference: float,
    t_dist: float,
    band: float = 0.02,
    *,
    band_rpm: float | None = None,
) -> dict[str, float]:
    """Peak deviation from `reference` (rpm) after a disturbance at `t_dist`
    (s), its time, and the recovery time: the time from `t_dist` after
    which `|y - reference|` stays within the band for good. `band` is
    relative, as in `settling_time`: a fraction of `|reference|` (default
    0.02, the 2 % band); `band_rpm` gives an absolute band in rpm instead
    (and then `band` is ignored). Returns a dict `{"peak_deviation",
    "t_peak", "recovery_time", "band_rpm"}`; like the run metrics, the
    recovery time is NaN (not an error) when `y` ends outside the band.
    Bad input (lengths, non-finite values, a band <= 0, `t_dist` after the
    record, a relative band around a zero reference) raises `ValueError`
    naming the parameter.
    """
def identify_step(
    t: _ArrayLike,
    y: _ArrayLike,
    step: float | None = None,
    *,
    u: _ArrayLike | None = None,
    t_step: float | None = None,
    edge_count_dt: float | None = None,
) -> Identification:
    """Identifies an FOPDT (and its nominal model) from a measured open-loop
    step log: times `t` (s), speeds `y` (rpm), and the excitation, either
    the logged input voltage `u` (V, one per sample: the step's time and
    size are read from it) or the step size `step` (V) applied at `t_step`
    (s; default `t[0]`). Samples before the step are the idle part: they
    give the initial speed and are not taken for dead time. Smith's
    two-point estimate is refined by least squares over the whole log;
    `rms` (rpm) and `r2` report the fit. Warns (`UserWarning`) when the fit
    is poor (`r2 < 0.99`), and when the step was assumed at `t[0]` but the
    identified dead time exceeds a quarter of the time constant (the log
    probably starts before the step: pass `u` or `t_step`). Warns too when
    the log is quantised (`quantum`: the crossing times move by a level)
    and when the input steps from a non-zero offset at which the plant's
    gain differs from the step's (`offset_gain`: friction). An input `u`
    that is a staircase (steps of two sizes, say 0 -> 3 V -> 6 V, each
    level held until the speed settles) is fitted on its last step from the
    level before it (`steps`), so friction shows as that level's gain
    differing from the step's, with the same warning. `edge_count_dt`
    (s): the speed was measured by counting encoder edges per period of
    that length, whose mean over the period lags the speed by about half a
    period; that lag (`edge_lag`) is taken off the dead time.
    """
def paper_design() -> dict[str, float]:
    """The designed default parameters (`smc_core::Design::paper()`, model
    units): every controller's `None` defaults come from here.
    """
def paper_cases(horizon: float = 1.0) -> list[dict[str, Any]]:
    """Every case of the paper at `horizon` times its durations: a list of
    dicts with `id`, `title`, `plant` (`"nominal"`, `"drive"` or
    `"drive_observer"`), `scenario` (JSON of `smc.Scenario`), `step`
    (`(initial, final)` rpm), `disturbance_at` (s or `None`) and `observer`
    (JSON of the encoder observer the case's controllers run with, or
    `None`).
    """
def paper_controllers() -> list[tuple[str, str, str]]:
    """The controllers of the comparison: `(id, label, setup JSON)` in table
    order; `smc.Controller.from_json(setup)` builds each.
    """

# -- design for any plant ----------------------------------------------------

@final
class Design:
    """The gains of every controller (PRRL 2-SMC, Eker 2-SMC, first-order SMC,
    super-twisting, Ziegler-Nichols PID) designed for `model` (an
    `smc.Fopdt` or an `smc.NominalModel`) from requirements:

    - `dt` (s) the sample period and `u_max` (V) the input limit;
    - the disturbance bound: `dmax` (krpm/s^2), or the relative
      `uncertainty` it comes from (a fraction or `(an, bn, cn)`) with the
      operating `speed` (rpm), `accel` (rpm/s) and `load` (krpm/s^2), see
      `smc.dmax_from_uncertainty`;
    - the error dynamics: `bandwidth` (rad/s, the double pole `lambda` of
      the error on the surface, closed-loop time constant `1/lambda`) or
      `settling_time` (s, 2 % band: `lambda = 5.834 / settling_time`); with
      neither, the fastest bandwidth that every condition of `report()`
      allows, and `bounded_by` names the condition that bounded it;
    - the operating `speed` (rpm; default `step`): the step from rest the
      design makes within the input limit and the speed it holds;
    - `dead_time` (s): the plant's true dead time (default: an `smc.Fopdt`'s
      `td`; none for an `smc.NominalModel`);
    - `encoder_cpr`: the counts per revolution of the encoder whose count
      difference is the controllers' speed (no observer): the `y'`
      estimator's time constant `estimator_tau` is then chosen for that
      resolution (one count moves the command by at most `ks / 2`) and its
      lag checked (`estimator`: `tau omega_s < 0.6`; `estimator_damping`:
      `An tau < 4`, which an encoder too coarse for any bandwidth fails);
      default none (1 ms);
    - optional: `kd` (0.5), `ratio` (2, `omega_s / lambda`), `margin` (1.2
      on `ks > Dmax/Cn` and on the command), `alpha` (0.5), `step` (rpm,
      the reference step the reaching time refers to, default 1000).

    The surface gains are `kp = 2 kd lambda`, `ki = kd lambda^2` (both
    error poles at `-lambda`: a constant load is removed within
    `5.83 / lambda`), and the 2-SMC controllers start on the surface
    (`on_surface=True`: a step from rest without overshoot); the rest
    follows docs/DESIGN.md. `report()` evaluates every condition (the gain
    conditions, the uncertainty's sign, the operating speed and the
    worst-case command of the designed step against `u_max`, the sample
    period and the loop's delay); `holds` is true when all hold, and
    building a controller (or firmware) from a design that does not hold
    warns, naming the conditions that fail. `Design.paper()` is the
    paper's design, the defaults of every controller class. `str()`
    prints every gain as a table with the conditions.
    """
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
        dead_time: float | None = None,
        encoder_cpr: int | None = None,
        kd: float = 0.5,
        ratio: float = 2.0,
        margin: float = 1.2,
        alpha: float = 0.5,
        step: float = 1000.0,
    ) -> Self: ...
    @classmethod
    def paper(cls) -> Design:
        """The paper's design (`smc_core::Design::paper()`): the defaults of
        every controller class, bit for bit.
        """
    @property
    def gains(self) -> dict[str, float]:
        """Every designed number by name (model units; see `str()` for the
        units): the requirements (`dt`, `u_max`, `dmax`, `kp`, `ki`, `kd`)
        and the gains (`lambda`, `omega_s`, `beta`, `lambda1`, `ks`,
        `omega`, `k`, `alpha`, `phi`, `k1`, `k2`, `t_reach`) and the PID's
        `pid_kp`, `pid_ki`, `pid_kd` (absent without a PID).
        """
    @property
    def model(self) -> NominalModel:
        """The nominal model the design is for."""
    @property
    def fopdt(self) -> Fopdt | None:
        """The FOPDT the PID is tuned on (`None` without one)."""
    @property
    def time_constant(self) -> float:
        """The closed-loop time constant of the error, `1 / lambda`, s."""
    @property
    def holds(self) -> bool:
        """True when every condition of `report()` holds."""
    @property
    def bounded_by(self) -> str | None:
        """The condition that bounded the bandwidth when the design chose it
        (neither `bandwidth` nor `settling_time` given): `"command"`,
        `"delay"`, `"sampling"`, ... (or, when no bandwidth meets every
        condition, the first that fails); `None` when the bandwidth was
        given.
        """
    @property
    def estimator_tau(self) -> float:
        """The time constant (s) of the `y'` estimator (a filtered
        difference) of the design's controllers: for `encoder_cpr`, chosen
        so that one count of the count-difference speed moves the command
        by at most `ks / 2`; otherwise 1 ms.
        """
    def report(self) -> dict[str, dict[str, Any]]:
        """Every condition of the design, by name, each a dict with `rule`,
        `value`, `bound`, `margin` (how far inside the bound: positive when
        it holds) and `holds`: `lambda1` (`lambda1 > 1/(Cn kd)`), `ks`
        (`ks > Dmax/Cn`), `uncertainty` (the relative uncertainty of `Cn`
        below 1, when given), `speed` (the operating speed below
        `u_max Cn / Bn`, krpm), `command` (the worst-case command of the
        designed step, over the uncertainty box and the load, below
        `u_max / margin`, V), `sampling` (`max(lambda, omega_s) dt < 0.125`)
        and `delay` (the small-gain index of the reaching loop against the
        sampling delay and a true dead time, below 1); docs/DESIGN.md
        derives each.
        The paper's preset has no operating point: no `uncertainty`,
        `speed` or `command`.
        """
    def shaper(self, r_max: float | None = None) -> dict[str, float]:
        """The set-point shaper's limits this design allows for set points
        up to `r_max` (rpm; default the design's operating speed, 1000 rpm
        for `Design.paper()`):
        `{"v_max": rpm/s, "a_max": rpm/s^2}`, for `Controller.with_shaper`.
        `a_max = min(Cn ks / 2, lambda v_max)` (a reversal of `r''`
        changes the command by at most the switching gain `ks`, and the
        rate takes at least `1/lambda` to reach `v_max`); `v_max` is the
        rate whose `An r'` still fits in the command at `r_max` with the
        switching gain, the disturbance bound and `a_max` (docs/DESIGN.md).
        `ValueError` naming `r_max` when nothing is left for a rate at that
        speed.
        """
    def prrl(self) -> Prrl2Smc:
        """The PRRL 2-SMC of this design (an `smc.Prrl2Smc`)."""
    def prrl_implicit(self) -> Prrl2Smc:
        """The PRRL 2-SMC of this design with its power rate law in the
        implicit discretisation (`smc.Prrl2Smc(discretisation="implicit")`).
        """
    def eker(self) -> Eker2Smc:
        """Eker's 2-SMC of this design (`tanh` switching of width `omega`)."""
    def smc(self) -> Smc:
        """The first-order SMC of this design (`lc = lambda`, `k_sw = ks`,
        boundary layer `phi`).
        """
    def super_twisting(self) -> SuperTwisting:
        """The super-twisting controller of this design."""
    def pid(self) -> PidZn:
        """The Ziegler-Nichols PID of this design (an `smc.PidZn` on the
        design's FOPDT); `ValueError` naming `pid` when the model has no
        FOPDT equivalent.
        """
    def controllers(self) -> dict[str, Controller]:
        """The controllers by label: `{"prrl": ..., "eker": ..., "smc": ...,
        "super_twisting": ..., "pid": ...}` (no `"pid"` without one).
        """
    def to_rust(
        self,
        controller: str = "prrl",
        float: str = "f32",
        name: str = "controller",
        form: str = "fn",
        encoder: tuple[int, int] | tuple[int, int, int] | None = None,
    ) -> str:
        """A Rust snippet for firmware that builds this design's `controller`
        (`"prrl"`, `"prrl_implicit"`, `"eker"`, `"smc"`, `"super_twisting"` or `"pid"`: the
        object `controllers()[controller]` holds, with its `y'` estimator)
        with smc-core in `float` (`"f32"` or `"f64"`) precision: that
        controller's `to_rust(float, name, form)` (see
        `Controller.to_rust`). Given `encoder=(cpr, counter_bits)` or
        `encoder=(cpr, counter_bits, counter_modulus)`, the controller is
        fed by the model-based encoder observer at the tuning rule's
        bandwidth, as `with_observer(ModelObserver(cpr,
        counter_bits=counter_bits, counter_modulus=counter_modulus))` builds
        it. Its f64 controller steps bit
        for bit like the Python one (given inputs in krpm: the Python API
        divides rpm by 1000 first). `form="const"`: `static` items built by
        the compiler (the 2-SMC controllers `"prrl"` and `"eker"` only).
        """
    def loop_design(
        self, encoder: tuple[int, int] | tuple[int, int, int], float: str = "f32"
    ) -> str:
        """The numbers of this design's speed loop on `encoder` (`(cpr,
        counter_bits)` or `(cpr, counter_bits, counter_modulus)`) as Rust
        source: the expression `smc_core::speed_loop::LoopDesign { ... }`
        that `Design::loop_design` writes in Rust (every number exact; in
        `float="f32"` the nearest f32 of each), for firmware to build the
        loop in a `static` with `PrrlSpeedLoop::<f32>::new_const(&...)`:
        the PRRL 2-SMC fed by the model observer at the tuning rule's
        bandwidth, the controller `to_rust("prrl", encoder=encoder)` builds.
        `ValueError` naming `float` or the encoder's parameter.
        """

def dmax_from_uncertainty(
    model: NominalModel | Fopdt,
    uncertainty: float | tuple[float, float, float],
    speed: float,
    *,
    accel: float = 0.0,
    load: float = 0.0,
) -> float:
    """The disturbance bound `Dmax` (krpm/s^2, the nominal model's unit) for
    relative parameter errors `uncertainty` (a fraction, 0.2 for 20 %, or a
    triple `(an, bn, cn)`) at the operating `speed` (rpm), the largest
    acceleration `accel` (rpm/s) and a load `load` (krpm/s^2), with the
    arithmetic of docs/DESIGN.md:
    `Dmax = an An |accel| + (bn + cn) Bn |speed| + |load|` (speeds in krpm).
    """
