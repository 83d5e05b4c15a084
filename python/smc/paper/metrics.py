"""The runs of the paper's comparison and their metrics: every case with
every controller on every plant (``run_all``), and the table's metrics of
one run (``compute_metrics``)."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from smc import _native
from smc.results import SimulationResult

METRIC_COLUMNS: dict[str, str] = {
    "rise_time_ms": "rise time 10-90 % (ms)",
    "settling_time_ms": "settling time, 2 % band (ms)",
    "overshoot_pct": "overshoot (%)",
    "steady_state_error_rpm": "steady-state error (rpm)",
    "ripple_rpm": "steady speed variation, +- (rpm)",
    "peak_deviation_rpm": "peak deviation under load (rpm)",
    "recovery_time_ms": "recovery time after load, 2 % (ms)",
    "iae": "IAE (rpm s)",
    "itae": "ITAE (rpm s^2)",
    "total_variation_v": "total variation of u (V)",
    "control_energy": "control energy (V^2 s)",
    "reaching_time_ms": "reaching time, |s| <= 2 % of max |s| (ms)",
    "chattering_index_v_s": "chattering index, last 40 % (V/s)",
    "std_u_v": "std(u), last 40 % (V)",
    "rms_above_cutoff_v": "RMS of u above 50 Hz, linear trend removed, last 40 % (V)",
}

#: The plants of the comparison, in table order, with one line each.
PLANTS: dict[str, str] = {
    "nominal": "the identified second-order model, ideal sensor, acceleration measured "
    "(the paper's design case)",
    "drive": "the two-inertia drive through a 16-bit encoder, speed by the count "
    "difference per period and acceleration by the controller's filtered difference "
    "(the baseline of a bench)",
    "drive_observer": "the same drive and encoder, speed and acceleration from the "
    "model-based encoder observer fed by the raw 16-bit count and the applied voltage",
}

@dataclass
class PaperRun:
    """One simulated (scenario, plant, controller)."""

    case: str
    plant: str
    controller: str
    label: str
    result: SimulationResult
    metrics: dict[str, float] = field(default_factory=dict)


def _nan_if_error(f: Callable[[], float]) -> float:
    try:
        return float(f())
    except ValueError:
        return math.nan


def _window(res: SimulationResult, t0: float, t1: float) -> slice:
    t = res.t
    i0 = int(np.searchsorted(t, t0, side="left"))
    i1 = int(np.searchsorted(t, t1, side="left"))
    return slice(i0, max(i1, i0 + 1))


def _transient(
    res: SimulationResult, sl: slice, initial: float, final: float
) -> dict[str, float]:
    t, y = res.t[sl], res.y_true[sl]
    return {
        "rise_time_ms": 1e3 * _nan_if_error(lambda: _native.rise_time(t, y, initial, final)),
        # settling_time already measures from t[0], the start of the window
        "settling_time_ms": 1e3
        * _nan_if_error(lambda: _native.settling_time(t, y, initial, final, 0.02)),
        "overshoot_pct": _nan_if_error(lambda: _native.overshoot(y, initial, final)),
    }


def _ripple(res: SimulationResult, sl: slice) -> float:
    """Half the peak-to-peak true speed over a settled window, rpm."""
    y = res.y_true[sl]
    return float(0.5 * (np.max(y) - np.min(y)))


def compute_metrics(case: dict[str, Any], res: SimulationResult) -> dict[str, float]:
    """The table's metrics of one run (NaN where a metric does not apply).

    - ``step``, ``uncertain``: the transient of the 0 -> 1000 rpm step;
      steady-state error and speed variation over the last 20 % of the run.
    - ``square``: the transient of the first set-point change
      (1500 -> 1600 rpm at the first edge, over one half-period); the
      speed variation over the settled second half of each half-period.
    - ``load``: the initial 0 -> 1500 rpm transient; peak deviation and
      recovery time (back into a 2 % band of 1500 rpm) after the load.
    - For all: IAE and ITAE of ``r - y`` (rpm), total variation of ``u``,
      control energy, reaching time of ``|s|`` into 2 % of its largest value,
      and the chattering metrics of ``Run.metrics()`` over the last 40 % of
      the run (chattering index = total variation of ``u`` per second,
      ``std(u)``, RMS of ``u`` above 50 Hz).
    """
    t = res.t
    duration = float(t[-1] + res.dt)
    e_rpm = res.r - res.y_true
    m: dict[str, float] = dict.fromkeys(METRIC_COLUMNS, math.nan)
    cid = case["id"]
    if cid in ("step", "uncertain", "load"):
        initial, final = case["step"]
        end = case["disturbance_at"] if case["disturbance_at"] is not None else duration
        m.update(_transient(res, _window(res, 0.0, end), initial, final))
        tail = _window(res, 0.8 * end, end)
        m["steady_state_error_rpm"] = float(np.mean(e_rpm[tail]))
        m["ripple_rpm"] = _ripple(res, tail)
    if cid == "square":
        sq = json.loads(case["scenario"])["reference"]
        period, start = float(sq["period"]), float(sq["start"])
        offset, amp = float(sq["offset"]), float(sq["amplitude"])
        half = period / 2.0
        m.update(_transient(res, _window(res, start, start + half), offset, offset + amp))
        ripples = []
        edge = start
        while edge + half <= duration + 1e-12:
            ripples.append(_ripple(res, _window(res, edge + half / 2.0, edge + half)))
            edge += half
        m["ripple_rpm"] = float(max(ripples)) if ripples else math.nan
        m["steady_state_error_rpm"] = float(
            np.mean(e_rpm[_window(res, start - half / 2.0, start)])
        )
    if cid == "load" and case["disturbance_at"] is not None:
        at = float(case["disturbance_at"])
        after = _window(res, at, duration)
        m["peak_deviation_rpm"] = float(np.max(np.abs(e_rpm[after])))
        try:
            rec = _native.disturbance_recovery(t, res.y_true, case["step"][1], at, 0.02)
            m["recovery_time_ms"] = 1e3 * float(rec["recovery_time"])
        except ValueError:  # never back within the band: no recovery time
            m["recovery_time_ms"] = math.nan
    m["iae"] = _native.iae(t, e_rpm)
    m["itae"] = _native.itae(t, e_rpm)
    m["total_variation_v"] = _native.total_variation(res.u)
    m["control_energy"] = _native.control_energy(t, res.u_applied)
    s_abs = np.abs(res.s)
    if np.max(s_abs) > 0.0:
        eps = 0.02 * float(np.max(s_abs))
        m["reaching_time_ms"] = 1e3 * _nan_if_error(lambda: _native.reaching_time(t, res.s, eps))
    chatter = res.metrics()
    m["chattering_index_v_s"] = chatter["chattering_index"]
    m["std_u_v"] = chatter["std_u"]
    # a slow drift over the window (a convergence) is not chattering
    m["rms_above_cutoff_v"] = res.metrics(detrend="linear")["rms_above_cutoff"]
    return m


def _law(spec: Any) -> str:
    """A member of a family as ``Name(param=value, ...)`` from its JSON
    (``{"kind": "double_power", "k1": 2.0, ...}``), nested members too."""
    if not isinstance(spec, dict) or "kind" not in spec:
        return repr(spec)
    name = "".join(w.capitalize() for w in str(spec["kind"]).split("_"))
    args = ", ".join(
        f"{k}={_law(v) if isinstance(v, dict) else (f'{v:g}' if isinstance(v, float) else v)}"
        for k, v in spec.items()
        if k != "kind"
    )
    return f"{name}({args})" if args else name


def law_label(controller: _native.Controller) -> str:
    """A label that names the controller's law, for tables and plots: the
    family's label (``controller.label``), then the reaching law and the
    switching function of the families that take them, with their
    parameters: ``"reaching-law 2-SMC: DoublePower(k1=2, alpha1=1.5, k2=3,
    alpha2=0.5), Tanh(omega=1.5)"``. Families without a law of their own
    (the PRRL 2-SMC, the PID, ...) keep the family's label."""
    spec = json.loads(controller.to_json())["controller"]
    parts = [_law(spec[key]) for key in ("reaching", "switching") if isinstance(spec.get(key), dict)]
    return f"{controller.label}: {', '.join(parts)}" if parts else controller.label


def _extra_controllers(
    extra: Mapping[str, Any] | Sequence[Any] | None, taken: set[str]
) -> list[tuple[str, str, str]]:
    """``(id, label, setup JSON)`` of the user's controllers for
    ``run_all(extra=...)``, checked: each a ``smc.Controller`` (or a
    ``(controller, label)`` pair), each id new."""
    if extra is None:
        return []
    if isinstance(extra, Mapping):
        items = list(extra.items())
    elif isinstance(extra, Sequence) and not isinstance(extra, (str, bytes)):
        items = [(f"extra_{i + 1}", c) for i, c in enumerate(extra)]
    else:
        raise TypeError(
            "`extra` must be a mapping of id to controller or a sequence of controllers, "
            f"got {type(extra).__name__}"
        )
    out = []
    for cid, item in items:
        label = None
        if isinstance(item, tuple) and len(item) == 2:
            item, label = item
        if not isinstance(item, _native.Controller):
            raise TypeError(f"`extra[{cid!r}]` must be an smc.Controller, got {type(item).__name__}")
        if not isinstance(cid, str) or not cid.isidentifier():
            raise ValueError(f"`extra`: the id {cid!r} must be an identifier (it names files)")
        if cid in taken:
            raise ValueError(f"`extra`: the id {cid!r} is already a controller of the comparison")
        if label is not None and not isinstance(label, str):
            raise TypeError(f"`extra[{cid!r}]`: the label must be a str, got {type(label).__name__}")
        taken.add(cid)
        out.append((cid, label if label is not None else law_label(item), item.to_json()))
    return out


def load_controllers(path: str | Path) -> dict[str, tuple[_native.Controller, str | None]]:
    """The controllers of a JSON file for ``python -m smc paper
    --controllers FILE``: an object mapping each id to a setup as
    ``Controller.to_json()`` writes it, optionally with a ``"label"``
    beside its fields (or a list of such setups, ids ``extra_1``, ...).
    ``ValueError`` naming the file and the entry that does not build."""
    text = Path(path).read_text()
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"`{path}`: not JSON ({e})") from None
    if isinstance(data, list):
        data = {f"extra_{i + 1}": d for i, d in enumerate(data)}
    if not isinstance(data, dict):
        raise ValueError(f"`{path}`: must hold an object of id to setup, or a list of setups")
    out: dict[str, tuple[_native.Controller, str | None]] = {}
    for cid, setup in data.items():
        if not isinstance(setup, dict):
            raise ValueError(f"`{path}`: the entry {cid!r} must be an object (a controller setup)")
        setup = dict(setup)
        label = setup.pop("label", None)
        try:
            ctrl = _native.Controller.from_json(json.dumps(setup))
        except ValueError as e:
            raise ValueError(f"`{path}`: the entry {cid!r}: {e}") from None
        out[cid] = (ctrl, label)
    return out


def run_all(
    horizon: float = 1.0,
    *,
    progress: bool = True,
    pid_on_fopdt: bool = True,
    extra: Mapping[str, Any] | Sequence[Any] | None = None,
) -> list[PaperRun]:
    """Simulates every case with every controller.

    ``horizon`` scales the scenario durations (1: the paper's). With
    ``pid_on_fopdt`` the ZN PID also runs the step on the FOPDT plant with
    its true dead time (case ``step``, plant ``fopdt``), and once more
    without the 12 V limit (plant ``fopdt_unlimited``), where the paper's
    PID overshoot claim is checked.

    ``extra``: the user's controllers, run on every case and plant after
    the comparison's own: a mapping of id (an identifier, new) to an
    ``smc.Controller`` or a ``(controller, label)`` pair, or a sequence of
    controllers (ids ``extra_1``, ...). Each is labelled by its law
    (``law_label``) unless a label is given; on the drive-with-observer
    plant it takes the plant's encoder observer, as every controller does.
    """
    if not isinstance(horizon, (int, float)) or not math.isfinite(horizon) or horizon <= 0:
        raise ValueError(f"`horizon` must be a positive finite number, got {horizon!r}")
    cases = list(_native.paper_cases(float(horizon)))
    controllers = list(_native.paper_controllers())
    controllers += _extra_controllers(extra, {c[0] for c in controllers})
    jobs: list[tuple[dict[str, Any], str, str, str]] = [
        (case, cid, label, setup) for case in cases for cid, label, setup in controllers
    ]
    if pid_on_fopdt:
        step = next(c for c in cases if c["id"] == "step" and c["plant"] == "nominal")
        fopdt = dict(step)
        scen = json.loads(step["scenario"])
        scen["plant"] = {"kind": "fopdt", "k": 0.822, "td": 0.009, "t": 0.1418}
        scen["substeps"] = 10
        fopdt["scenario"] = json.dumps(scen)
        fopdt["plant"] = "fopdt"
        pid = next(c for c in controllers if c[0] == "pid_zn")
        jobs.append((fopdt, pid[0], pid[1], pid[2]))
        # the same loop without the 12 V limit: the linear loop that the
        # Ziegler-Nichols rules (and, presumably, the paper's figure) describe
        unlimited = dict(fopdt)
        scen = dict(scen, actuator_limit=None)
        unlimited["scenario"] = json.dumps(scen)
        unlimited["plant"] = "fopdt_unlimited"
        setup = json.loads(pid[2])
        setup["u_max"] = 1e6
        jobs.append((unlimited, pid[0], pid[1], json.dumps(setup)))
    runs: list[PaperRun] = []
    for case, cid, label, setup in _progress(jobs, progress):
        if case.get("observer"):
            # the plant's encoder observer feeds every controller
            with_obs = json.loads(setup)
            with_obs["observer"] = json.loads(case["observer"])
            setup = json.dumps(with_obs)
        controller = _native.Controller.from_json(setup)
        scenario = _native.Scenario.from_json(case["scenario"])
        res = SimulationResult(_native.simulate(controller, scenario))
        runs.append(
            PaperRun(case["id"], case["plant"], cid, label, res, compute_metrics(case, res))
        )
    return runs


def _progress(jobs: Sequence[Any], enabled: bool) -> Iterable[Any]:
    if not enabled:
        return jobs
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is an optional extra
        return jobs
    bar: Iterable[Any] = tqdm(jobs, desc="paper scenarios", unit="run", file=sys.stderr)
    return bar


# -- claims ------------------------------------------------------------------
