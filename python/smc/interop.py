"""Interoperability: nominal models from transfer functions (python-control
or coefficient lists) and from measured step responses.

python-control is not a dependency: a ``TransferFunction`` is read by duck
typing (``num``/``den`` attributes, or ``control.tfdata``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from smc import _native

__all__ = [
    "model_from_coefficients",
    "model_from_transfer_function",
    "identify_step_response",
    "load_disturbance",
]

_SPEED_UNITS = {"krpm": 1.0, "rpm": 1.0 / _native.RPM_PER_UNIT}


def _coefficients(name: str, value: object) -> list[float]:
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(
            f"`{name}` must be a sequence of numbers (highest power first), "
            f"not {type(value).__name__}"
        )
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"`{name}` must contain only numbers") from None
    arr = np.atleast_1d(np.squeeze(arr))
    if arr.ndim != 1:
        raise ValueError(f"`{name}` must be one-dimensional (a SISO transfer function)")
    if arr.size == 0:
        raise ValueError(f"`{name}` must not be empty")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"`{name}` must contain only finite numbers")
    # Leading zeros do not change the polynomial.
    nz = np.flatnonzero(arr)
    return [float(x) for x in arr[nz[0]:]] if nz.size else [0.0]


def model_from_coefficients(
    num: Sequence[float] | npt.ArrayLike,
    den: Sequence[float] | npt.ArrayLike,
    *,
    speed_unit: str = "krpm",
) -> _native.NominalModel:
    """The nominal model ``Cn / (s^2 + An s + Bn)`` from the coefficients of
    a transfer function from voltage (V) to speed, highest power first:
    ``num`` must be a constant ``[b0]`` and ``den`` of second order
    ``[a2, a1, a0]`` with ``a2 != 0``; the denominator is normalised to be
    monic, so ``An = a1/a2``, ``Bn = a0/a2``, ``Cn = b0/a2``. ``speed_unit``
    is the unit of the transfer function's output, ``"krpm"`` (model units,
    the default) or ``"rpm"`` (``Cn`` is then divided by 1000). The model is
    then validated (``An, Bn >= 0``, ``Cn > 0``); errors name ``num`` or
    ``den``. A steady-state gain above ``MAX_PLAUSIBLE_GAIN_KRPM_PER_V``
    (50 krpm/V) warns (``UserWarning``): it is almost surely a transfer
    function in rpm read as krpm (``speed_unit`` left at its default).
    """
    if speed_unit not in _SPEED_UNITS:
        raise ValueError("`speed_unit` must be 'krpm' or 'rpm'")
    n = _coefficients("num", num)
    d = _coefficients("den", den)
    if len(d) != 3:
        raise ValueError(
            f"`den` must be of second order (3 coefficients after leading zeros), got {len(d)}"
        )
    if len(n) != 1 or n[0] == 0.0:
        raise ValueError("`num` must be a non-zero constant: the model has no zeros")
    a2, a1, a0 = d
    an, bn, cn = a1 / a2, a0 / a2, n[0] / a2 * _SPEED_UNITS[speed_unit]
    for label, v in (("den", an), ("den", bn), ("num", cn)):
        if not math.isfinite(v):
            raise ValueError(f"`{label}`: the normalised coefficients overflow")
    try:
        model = _native.NominalModel(an, bn, cn)
    except ValueError as e:
        which = "num" if "`cn`" in str(e) else "den"
        raise ValueError(f"`{which}`: {e}") from None
    _warn_implausible_gain(model, speed_unit)
    return model


#: Largest steady-state gain (krpm/V) taken without a warning: 50 krpm/V
#: is 50,000 rpm per volt, beyond any DC motor (the same bound as the
#: native ``Fopdt``/``PidZn`` check on ``k``).
MAX_PLAUSIBLE_GAIN_KRPM_PER_V = 50.0


def _warn_implausible_gain(model: _native.NominalModel, speed_unit: str) -> None:
    if model.bn <= 0.0:
        return
    gain = model.cn / model.bn
    if gain > MAX_PLAUSIBLE_GAIN_KRPM_PER_V:
        import warnings

        hint = (
            "pass speed_unit='rpm' if the transfer function's output is in rpm"
            if speed_unit == "krpm"
            else "check the transfer function's units"
        )
        warnings.warn(
            f"the transfer function's steady-state gain is {gain:g} krpm/V "
            f"({gain * _native.RPM_PER_UNIT:g} rpm per volt) read with speed_unit={speed_unit!r}: "
            f"no DC motor is that fast; {hint} (Cn would be {_native.RPM_PER_UNIT:g} times smaller)",
            UserWarning,
            stacklevel=3,
        )


def model_from_transfer_function(tf: Any, *, speed_unit: str = "krpm") -> _native.NominalModel:
    """The nominal model of a SISO transfer function: a python-control
    ``TransferFunction`` (read through its ``num``/``den`` attributes, or
    ``control.tfdata``), or any object with ``num`` and ``den``, or a
    ``(num, den)`` pair. See :func:`model_from_coefficients` for the rules
    and ``speed_unit``."""
    if isinstance(tf, tuple) and len(tf) == 2:
        return model_from_coefficients(tf[0], tf[1], speed_unit=speed_unit)
    num = getattr(tf, "num", None)
    den = getattr(tf, "den", None)
    if (num is None or den is None) and type(tf).__module__.split(".")[0] == "control":
        try:
            import control

            num, den = control.tfdata(tf)
        except Exception:
            num = den = None
    if num is None or den is None:
        raise TypeError(
            "`tf` must be a transfer function (an object with `num` and `den`, "
            f"or a (num, den) pair), not {type(tf).__name__}"
        )
    # python-control stores SISO systems as nested lists [[array]].
    num, den = _siso("num", num), _siso("den", den)
    if getattr(tf, "dt", None) not in (None, 0):
        raise ValueError("`tf` must be a continuous-time transfer function (dt = 0)")
    return model_from_coefficients(num, den, speed_unit=speed_unit)


def _siso(name: str, x: Any) -> Any:
    while isinstance(x, (list, tuple)) and len(x) == 1 and isinstance(x[0], (list, tuple, np.ndarray)):
        x = x[0]
    if isinstance(x, (list, tuple)) and x and isinstance(x[0], (list, tuple, np.ndarray)) and len(x) > 1:
        raise ValueError(f"`{name}`: only single-input single-output transfer functions are supported")
    return x


def identify_step_response(
    t: npt.ArrayLike,
    y: npt.ArrayLike,
    step: float | None = None,
    *,
    u: npt.ArrayLike | None = None,
    t_step: float | None = None,
    edge_count_dt: float | None = None,
) -> _native.Identification:
    """Identifies an FOPDT and its nominal model (Eq. 42) from a measured
    open-loop step log, in Rust (motor-plant's identification): ``t`` in s
    (strictly increasing), ``y`` the speed in rpm, and either the logged
    input ``u`` (V) or the voltage ``step`` (V) applied at ``t_step`` (s,
    default ``t[0]``). Samples before the step are ignored for the dead
    time; Smith's two-point estimate is refined by least squares, and the
    result reports ``rms`` (rpm) and ``r2``, with a ``UserWarning`` when
    the fit is poor, the log quantised or the gain dependent on the step
    size; ``edge_count_dt`` (s) takes the half-period lag of a speed
    counted in encoder edges per period off the dead time. See
    ``smc.identify_step``."""
    return _native.identify_step(t, y, step, u=u, t_step=t_step, edge_count_dt=edge_count_dt)


def load_disturbance(plant: _native.Plant | _native.NominalModel | _native.Fopdt, volts: float) -> float:
    """The disturbance amplitude, in the unit of ``plant``'s disturbance
    input, of a load that costs ``volts`` (V) of input at steady state
    (negative for a braking load): ``-Cn volts`` krpm/s^2 for a
    ``NominalPlant`` or ``NominalModel`` (the unit of ``Design``'s
    ``load`` and ``dmax``), ``-k volts / T`` krpm/s for an ``FopdtPlant``
    or ``Fopdt``, and the load torque ``km volts / ra`` N m for a
    ``DrivePlant`` (positive: its disturbance is a load torque). One load,
    three units: use this rather than converting by hand."""
    if isinstance(volts, bool) or not isinstance(volts, (int, float)) or not math.isfinite(volts):
        raise ValueError("`volts` must be a finite number (V)")
    if isinstance(plant, _native.NominalModel):
        return -plant.cn * float(volts)
    if isinstance(plant, _native.Fopdt):
        return -plant.k * float(volts) / plant.t
    if not isinstance(plant, _native.Plant):
        raise TypeError(
            "`plant` must be a Plant, a NominalModel or an Fopdt, "
            f"not {type(plant).__name__}"
        )
    d = plant.to_dict()
    if d["kind"] == "nominal":
        return -_native.NominalModel.from_json(json.dumps(d["model"])).cn * float(volts)
    if d["kind"] == "fopdt":
        return -float(d["k"]) * float(volts) / float(d["t"])
    p = d["params"]
    return float(p["km"]) * float(volts) / float(p["ra"])
