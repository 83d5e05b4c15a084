"""The paper's comparison, end to end: ``python -m smc paper --out DIR``.

Runs every scenario of the paper (Section 5.2) on both plants with every
controller of the comparison, then writes into ``DIR``:

- ``metrics.csv`` and ``metrics.md``: one row per (scenario, plant,
  controller) with rise and settling time, overshoot, steady-state error,
  peak deviation and recovery under load, IAE, ITAE, total variation of u
  (chattering), control energy and reaching time;
- ``claims.md`` and ``claims.json``: each claim of the paper with our number
  and whether it holds, on which plant;
- ``RESULTS.md``: both tables with the set-up, as a document;
- ``figures/*.png``: the paper's figures (tracking, control effort,
  response to the speed change, control signal, phase plane, sliding
  surface, for the 2-SMC and the PRRL 2-SMC) and the combined comparisons
  of Figs. 15-17, plus every controller on the step, the load and the
  uncertain plant;
- ``mcap/*.mcap``: the log of every run (readable by the ``mcap`` reader
  and Foxglove).

The scenarios, plants and controllers are defined once, in Rust
(``motor_plant::paper``); this module runs them, measures and reports.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from smc import _native
from smc.results import SimulationResult

__all__ = [
    "METRIC_COLUMNS",
    "OBSERVER_STUDY_ENCODERS",
    "OBSERVER_TARGETS",
    "PLANTS",
    "Claim",
    "ObserverRow",
    "PaperRun",
    "evaluate_claims",
    "main",
    "observer_study",
    "run_all",
    "write_outputs",
]

#: The metric columns of the tables, with their units.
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
    "rms_above_cutoff_v": "RMS of u above 50 Hz, last 40 % (V)",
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

#: The PID overshoot the paper reports (%).
PAPER_PID_OVERSHOOT = 57.8
#: The speed variation the paper reports for the 2-SMC at 1500 rpm (rpm).
PAPER_RIPPLE_RPM = 7.0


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
        "overshoot_pct": _nan_if_error(lambda: _native.overshoot_percent(y, initial, final)),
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
    m["rms_above_cutoff_v"] = chatter["rms_above_cutoff"]
    return m


def run_all(
    horizon: float = 1.0, *, progress: bool = True, pid_on_fopdt: bool = True
) -> list[PaperRun]:
    """Simulates every case with every controller.

    ``horizon`` scales the scenario durations (1: the paper's). With
    ``pid_on_fopdt`` the ZN PID also runs the step on the FOPDT plant with
    its true dead time (case ``step``, plant ``fopdt``), and once more
    without the 12 V limit (plant ``fopdt_unlimited``), where the paper's
    PID overshoot claim is checked.
    """
    if not isinstance(horizon, (int, float)) or not math.isfinite(horizon) or horizon <= 0:
        raise ValueError(f"`horizon` must be a positive finite number, got {horizon!r}")
    cases = list(_native.paper_cases(float(horizon)))
    controllers = list(_native.paper_controllers())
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


@dataclass
class Claim:
    """One claim of the paper checked on one plant."""

    id: str
    text: str
    plant: str
    evidence: str
    holds: bool

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "text": self.text,
            "plant": self.plant,
            "evidence": self.evidence,
            "holds": self.holds,
        }


def _find(runs: Sequence[PaperRun], case: str, plant: str, controller: str) -> PaperRun | None:
    for r in runs:
        if (r.case, r.plant, r.controller) == (case, plant, controller):
            return r
    return None


def evaluate_claims(runs: Sequence[PaperRun]) -> list[Claim]:
    """Each claim of the paper, computed from the runs, per plant."""
    claims: list[Claim] = []
    for plant in PLANTS:
        prrl = _find(runs, "step", plant, "prrl")
        eker = _find(runs, "step", plant, "eker")
        smc = _find(runs, "step", plant, "smc")
        pid = _find(runs, "step", plant, "pid_zn")
        if prrl is None or eker is None or smc is None or pid is None:
            continue
        p, e = prrl.metrics, eker.metrics
        claims.append(
            Claim(
                "prrl_settles_faster",
                "PRRL 2-SMC settles faster than the 2-SMC (0 -> 1000 rpm step)",
                plant,
                f"settling {p['settling_time_ms']:.1f} ms vs {e['settling_time_ms']:.1f} ms",
                _lt(p["settling_time_ms"], e["settling_time_ms"]),
            )
        )
        claims.append(
            Claim(
                "prrl_chatters_less",
                "PRRL 2-SMC chatters less than the 2-SMC (total variation of u, step)",
                plant,
                f"TV(u) {p['total_variation_v']:.1f} V vs {e['total_variation_v']:.1f} V",
                _lt(p["total_variation_v"], e["total_variation_v"]),
            )
        )
        claims.append(
            Claim(
                "prrl_chatters_less_steady",
                "PRRL 2-SMC chatters less than the 2-SMC in steady state "
                "(std(u) and chattering index, last 40 % of the step)",
                plant,
                f"std(u) {p['std_u_v']:.4f} V vs {e['std_u_v']:.4f} V, "
                f"index {p['chattering_index_v_s']:.1f} V/s vs {e['chattering_index_v_s']:.1f} V/s",
                _lt(p["std_u_v"], e["std_u_v"])
                and _lt(p["chattering_index_v_s"], e["chattering_index_v_s"]),
            )
        )
        for name, other in (("first-order SMC", smc), ("PID", pid)):
            for ctl, run in (("2-SMC", eker), ("PRRL 2-SMC", prrl)):
                cid = f"{'prrl' if run is prrl else 'eker'}_overshoot_below_{other.controller}"
                claims.append(
                    Claim(
                        cid,
                        f"{ctl} overshoots less than the {name} (step)",
                        plant,
                        f"overshoot {run.metrics['overshoot_pct']:.2f} % vs "
                        f"{other.metrics['overshoot_pct']:.2f} %",
                        _lt(run.metrics["overshoot_pct"], other.metrics["overshoot_pct"]),
                    )
                )
        sq = _find(runs, "square", plant, "eker")
        if sq is not None:
            ripple = sq.metrics["ripple_rpm"]
            claims.append(
                Claim(
                    "eker_ripple_7rpm",
                    "2-SMC speed variations about +-7 rpm at 1500 rpm (square wave); "
                    "holds if ours are at most +-7 rpm",
                    plant,
                    f"+-{ripple:.2f} rpm (true speed, settled half-periods)",
                    bool(math.isfinite(ripple) and ripple <= PAPER_RIPPLE_RPM),
                )
            )
    for plant in (*PLANTS, "fopdt", "fopdt_unlimited"):
        pid = _find(runs, "step", plant, "pid_zn")
        if pid is None:
            continue
        os_ = pid.metrics["overshoot_pct"]
        claims.append(
            Claim(
                "pid_overshoot_57.8",
                "ZN-tuned PID overshoots by 57.8 %; holds if ours is within +-10 points",
                plant,
                f"overshoot {os_:.1f} %",
                bool(math.isfinite(os_) and abs(os_ - PAPER_PID_OVERSHOOT) <= 10.0),
            )
        )
    return claims


#: The encoders of the observer study: (counts per revolution, sample
#: period s), both read through a 16-bit counter: the paper's 16-bit
#: encoder at 10 kHz, and a 2048-line quadrature encoder at 5 kHz.
OBSERVER_STUDY_ENCODERS: tuple[tuple[int, float], ...] = ((65536, 1e-4), (8192, 2e-4))

#: The targets the model-based observer is held to on the drive (the PRRL
#: 2-SMC, 0 -> 1000 rpm): per encoder, the bounds on std(u) (V) and on the
#: steady error of the true speed (rpm).
OBSERVER_TARGETS: dict[int, tuple[float, float]] = {65536: (0.01, 0.5), 8192: (0.05, 1.0)}


@dataclass
class ObserverRow:
    """One run of the observer study."""

    cpr: int
    dt: float
    controller: str
    front: str
    metrics: dict[str, float]


def observer_study(duration: float = 0.5) -> list[ObserverRow]:
    """The drive through an encoder, 0 -> 1000 rpm, with the PRRL 2-SMC and
    the 2-SMC fed three ways: the count difference per period with the
    default filtered difference for ``y'`` (the baseline), the tracking
    observer, and the model-based observer, each with its tuning rule (no
    hand tuning), for each encoder of ``OBSERVER_STUDY_ENCODERS``."""
    rows: list[ObserverRow] = []
    for cpr, dt in OBSERVER_STUDY_ENCODERS:
        sc = _native.Scenario(
            plant=_native.DrivePlant(),
            sensor=_native.Sensor(encoder_cpr=cpr, counter_bits=16),
            dt=dt,
            substeps=10,
            duration=duration,
            measure_y_dot=False,
        )
        for cid, make in (("prrl", _native.Prrl2Smc), ("eker", _native.Eker2Smc)):
            fronts: list[tuple[str, _native.EncoderObserver | None]] = [
                ("count difference", None),
                ("tracking observer", _native.TrackingObserver(cpr, counter_bits=16, dt=dt)),
                ("model observer", _native.ModelObserver(cpr, counter_bits=16, dt=dt)),
            ]
            for front, obs in fronts:
                ctl: _native.Controller = make(dt=dt, estimator=_native.FilteredDifference(1e-3, dt))
                if obs is not None:
                    ctl = ctl.with_observer(obs)
                res = SimulationResult(_native.simulate(ctl, sc))
                m = res.metrics()
                tail = _window(res, 0.6 * duration, duration)
                m["steady_error_rpm"] = float(np.mean((res.r - res.y_true)[tail]))
                rows.append(ObserverRow(cpr, dt, cid, front, m))
    return rows


def observer_markdown(rows: Sequence[ObserverRow]) -> str:
    lines = [
        "| encoder, rate | controller | speed from | std(u) (V) | chattering index (V/s) "
        "| RMS of u above 50 Hz (V) | settling 2 % (ms) | overshoot (%) "
        "| steady error of the true speed (rpm) |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    names = {"prrl": "PRRL 2-SMC", "eker": "2-SMC"}
    for r in rows:
        m = r.metrics
        lines.append(
            f"| {r.cpr} counts/rev, {1e-3 / r.dt:.0f} kHz | {names[r.controller]} | {r.front} "
            f"| {_fmt(m['std_u'])} | {_fmt(m['chattering_index'])} | {_fmt(m['rms_above_cutoff'])} "
            f"| {_fmt(1e3 * m['settling_time'])} | {_fmt(m['overshoot'])} "
            f"| {_fmt(m['steady_error_rpm'])} |"
        )
    return "\n".join(lines) + "\n"


def _lt(a: float, b: float) -> bool:
    return bool(math.isfinite(a) and math.isfinite(b) and a < b)


# -- outputs -----------------------------------------------------------------


def _fmt(x: float) -> str:
    if not math.isfinite(x):
        return "-"
    if abs(x) >= 1000:
        return f"{x:.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.3g}"


def metrics_markdown(runs: Sequence[PaperRun]) -> str:
    cols = list(METRIC_COLUMNS)
    head = "| scenario | plant | controller | " + " | ".join(METRIC_COLUMNS[c] for c in cols) + " |"
    sep = "|---|---|---|" + "---:|" * len(cols)
    lines = [head, sep]
    for r in runs:
        lines.append(
            f"| {r.case} | {r.plant} | {r.label} | "
            + " | ".join(_fmt(r.metrics[c]) for c in cols)
            + " |"
        )
    return "\n".join(lines) + "\n"


def claims_markdown(claims: Sequence[Claim]) -> str:
    lines = ["| claim | plant | our number | holds here |", "|---|---|---|---|"]
    for c in claims:
        lines.append(f"| {c.text} | {c.plant} | {c.evidence} | {'yes' if c.holds else 'no'} |")
    return "\n".join(lines) + "\n"


def _write_csv(path: Path, runs: Sequence[PaperRun]) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scenario", "plant", "controller", "label", *METRIC_COLUMNS])
        for r in runs:
            w.writerow([r.case, r.plant, r.controller, r.label, *(r.metrics[c] for c in METRIC_COLUMNS)])


def results_document(
    runs: Sequence[PaperRun],
    claims: Sequence[Claim],
    command: str,
    observers: Sequence[ObserverRow] = (),
) -> str:
    design = _native.paper_design()
    gains = ", ".join(f"{k} = {v:.4g}" for k, v in design.items())
    plants = "; ".join(f"**{k}** is {v}" for k, v in PLANTS.items())
    return f"""# Results: the paper's claims on our plants

Generated by `{command}` (do not edit by hand; rerun it). The scenarios,
plants and controllers are defined in `crates/motor-plant/src/paper.rs`; the
default gains come from the design procedure of `crates/smc-core/src/design.rs`
(documented in `docs/DESIGN.md`): {gains}.

Plants: {plants}; **fopdt** is the FOPDT fit with its true dead time
(PID only, where the paper's PID overshoot is checked), and
**fopdt_unlimited** the same without the 12 V input limit.

## Claims

{claims_markdown(claims)}
## Encoder observers on the drive

The drive through an encoder, 0 -> 1000 rpm, 0.5 s, designed gains and the
observers' tuning rules (no hand tuning); the chattering metrics over the
last 40 % of the run (`Run.metrics()`), the steady error of the true speed
over the same window. "count difference" is the baseline: speed by
counting edges over each period, `y'` by the 1 ms filtered difference.

{observer_markdown(observers) if observers else "(not run)"}
## Metrics

{metrics_markdown(runs)}"""


def _plot_all(runs: Sequence[PaperRun], fig_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []

    def save(fig: Any, name: str) -> None:
        path = fig_dir / name
        # fixed margins: tight_layout would draw every figure twice
        fig.subplots_adjust(left=0.09, right=0.98, bottom=0.13, top=0.86, wspace=0.1, hspace=0.3)
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)

    pair = (("eker", "2-SMC"), ("prrl", "PRRL 2-SMC"))
    # the command of the PRRL 2-SMC on the drive: count difference and
    # filtered difference (left) against the encoder observer (right)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, (plant, title) in zip(
        axes, (("drive", "count difference (baseline)"), ("drive_observer", "encoder observer"))
    ):
        run = _find(runs, "step", plant, "prrl")
        if run is not None:
            _u_panel(ax, run.result)
        ax.set_title(f"PRRL 2-SMC, {title}")
    fig.suptitle("Control signal on the drive through a 16-bit encoder (0 -> 1000 rpm)")
    save(fig, "u_prrl_drive_baseline_vs_observer.png")
    for plant in PLANTS:
        # per-controller figures of the paper (Figs. 3-14): 2-SMC left, PRRL right
        panels: list[tuple[str, str, str, Callable[[Any, SimulationResult], None]]] = [
            ("tracking", "square", "Tracking at 1500 rpm", _speed_panel),
            ("control_effort", "square", "Control effort", _u_panel),
            ("speed_change", "step", "Response to speed change (0-1000 rpm)", _speed_panel),
            ("control_signal", "step", "Control signal", _u_panel),
            ("phase_plane", "step", "Phase plane", _phase_panel),
            ("sliding_surface", "step", "Sliding surface s(t)", _surface_panel),
        ]
        for name, case, title, draw in panels:
            fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
            for ax, (cid, label) in zip(axes, pair):
                run = _find(runs, case, plant, cid)
                if run is not None:
                    draw(ax, run.result)
                ax.set_title(label)
            fig.suptitle(f"{title} ({plant} plant)")
            save(fig, f"{name}_{plant}.png")
        # combined comparisons (Figs. 15-17)
        for fig_no, name, draw in (
            (15, "speed", _speed_panel),
            (16, "control_signal", _u_panel),
            (17, "phase_trajectory", _phase_panel),
        ):
            fig, ax = plt.subplots(figsize=(7, 4))
            for cid, label in pair:
                run = _find(runs, "step", plant, cid)
                if run is not None:
                    draw(ax, run.result, label=label)
            ax.set_title(f"Fig. {fig_no}: 2-SMC and PRRL 2-SMC, {name.replace('_', ' ')} ({plant})")
            ax.legend()
            save(fig, f"fig{fig_no}_{name}_{plant}.png")
        # every controller, on each scenario
        for case in ("step", "square", "load", "uncertain"):
            fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
            for r in runs:
                if (r.case, r.plant) == (case, plant):
                    _speed_panel(a1, r.result, label=r.label)
                    _u_panel(a2, r.result, label=r.label)
            a1.set_title(f"All controllers: {case} ({plant})")
            a1.legend(fontsize=7)
            save(fig, f"all_{case}_{plant}.png")
    return written


#: Lines longer than this are drawn as their min/max envelope per bin.
_MAX_POINTS = 3000


def _envelope(t: Any, y: Any) -> tuple[Any, Any]:
    """A line of at most ``2 * _MAX_POINTS`` points whose extremes are those
    of ``y``: each bin contributes its minimum and maximum, in time order,
    so chattering keeps its true amplitude in the figure."""
    n = len(t)
    if n <= 2 * _MAX_POINTS:
        return t, y
    bins = n // _MAX_POINTS
    m = (n // bins) * bins
    yb = np.asarray(y[:m]).reshape(-1, bins)
    tb = np.asarray(t[:m]).reshape(-1, bins)
    i_min, i_max = np.argmin(yb, axis=1), np.argmax(yb, axis=1)
    first = np.minimum(i_min, i_max)
    second = np.maximum(i_min, i_max)
    rows = np.arange(yb.shape[0])
    tt = np.column_stack([tb[rows, first], tb[rows, second]]).ravel()
    yy = np.column_stack([yb[rows, first], yb[rows, second]]).ravel()
    return tt, yy


def _speed_panel(ax: Any, res: SimulationResult, label: str | None = None) -> None:
    if label is None:
        ax.plot(*_envelope(res.t, res.r), "k--", lw=0.8, label="reference")
    ax.plot(*_envelope(res.t, res.y_true), lw=1.0, label=label or "speed")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("speed (rpm)")


def _u_panel(ax: Any, res: SimulationResult, label: str | None = None) -> None:
    # the command is held between samples: draw it as steps
    ax.plot(*_envelope(res.t, res.u), drawstyle="steps-post", lw=0.7, label=label or "u")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("u (V)")


def _phase_panel(ax: Any, res: SimulationResult, label: str | None = None) -> None:
    step = max(1, len(res.e) // (2 * _MAX_POINTS))
    ax.plot(res.e[::step], res.e_dot[::step], lw=0.8, label=label)
    ax.set_xlabel("e (krpm)")
    ax.set_ylabel("e' (krpm/s)")


def _surface_panel(ax: Any, res: SimulationResult, label: str | None = None) -> None:
    ax.plot(*_envelope(res.t, res.s), lw=0.8, label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("s")


def write_outputs(
    runs: Sequence[PaperRun],
    out: Path,
    *,
    figures: bool = True,
    mcap: bool = True,
    command: str = "python -m smc paper",
) -> dict[str, Any]:
    """Writes tables, claims, the results document, figures and MCAP logs."""
    out.mkdir(parents=True, exist_ok=True)
    claims = evaluate_claims(runs)
    (out / "metrics.md").write_text(metrics_markdown(runs))
    _write_csv(out / "metrics.csv", runs)
    (out / "claims.md").write_text(claims_markdown(claims))
    (out / "claims.json").write_text(json.dumps([c.to_dict() for c in claims], indent=2) + "\n")
    observers = observer_study()
    (out / "observers.md").write_text(observer_markdown(observers))
    (out / "RESULTS.md").write_text(results_document(runs, claims, command, observers))
    written: dict[str, Any] = {"claims": claims, "figures": [], "mcap": []}
    if figures:
        written["figures"] = _plot_all(runs, out / "figures")
    if mcap:
        mdir = out / "mcap"
        mdir.mkdir(parents=True, exist_ok=True)
        paths = [mdir / f"{r.case}_{r.plant}_{r.controller}.mcap" for r in runs]
        # the writer releases the GIL: one thread per core
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            list(pool.map(lambda rp: rp[0].result.to_mcap(str(rp[1])), zip(runs, paths)))
        written["mcap"] = paths
    return written


def _summary(runs: Sequence[PaperRun], claims: Sequence[Claim], out: Path, seconds: float) -> str:
    lines = [f"{len(runs)} runs in {seconds:.1f} s; results in {out}", ""]
    lines.append(f"{'step 0 -> 1000 rpm':26} {'plant':8} {'rise ms':>8} {'settle ms':>10} {'OS %':>7} {'TV(u) V':>9}")
    for r in runs:
        if r.case == "step":
            m = r.metrics
            lines.append(
                f"{r.label:26} {r.plant:8} {_fmt(m['rise_time_ms']):>8} "
                f"{_fmt(m['settling_time_ms']):>10} {_fmt(m['overshoot_pct']):>7} "
                f"{_fmt(m['total_variation_v']):>9}"
            )
    lines.append("")
    held = sum(c.holds for c in claims)
    lines.append(f"claims holding here: {held} of {len(claims)} (see claims.md)")
    for c in claims:
        lines.append(f"  [{'yes' if c.holds else ' no'}] {c.plant:8} {c.text} -- {c.evidence}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m smc paper",
        description="Reproduce the paper's comparison: every scenario, plant and controller.",
    )
    parser.add_argument("--out", default="out/paper", help="output folder (default out/paper)")
    parser.add_argument(
        "--horizon", type=float, default=1.0, help="scale of the scenario durations (default 1)"
    )
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--no-mcap", action="store_true", help="skip the MCAP logs")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--results-doc",
        default=None,
        help="also write RESULTS.md to this path and claims.json beside it (e.g. docs/RESULTS.md)",
    )
    args = parser.parse_args(argv)
    if not math.isfinite(args.horizon) or args.horizon <= 0:
        parser.error("--horizon must be a positive number")
    out = Path(args.out)
    t0 = time.perf_counter()
    runs = run_all(args.horizon, progress=not args.no_progress)
    command = "python -m smc paper" + ("" if args.horizon == 1.0 else f" --horizon {args.horizon}")
    written = write_outputs(
        runs, out, figures=not args.no_figures, mcap=not args.no_mcap, command=command
    )
    if args.results_doc:
        doc = Path(args.results_doc)
        doc.write_text((out / "RESULTS.md").read_text())
        # the claims beside the document: the tests hold us to them
        (doc.parent / "claims.json").write_text((out / "claims.json").read_text())
    print(_summary(runs, written["claims"], out, time.perf_counter() - t0))
    return 0
