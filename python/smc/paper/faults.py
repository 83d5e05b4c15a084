"""The encoder-fault study of the paper runner: the drive through its
16-bit encoder at 10 kHz, the designed PRRL 2-SMC fed by the model
observer behind the encoder supervision, 0 -> 1000 rpm, and a fault of the
count from 0.2 s (``fault_study``), with its table (``fault_markdown``):
what the supervision detects, how soon, how fast the motor turns, and
what the command is at the end."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from smc import _native
from smc.results import SimulationResult

#: When the faults start, s.
FAULT_AT = 0.2

#: The faults of the study: (label, the sensor's ``fault`` dict).
FAULTS: tuple[tuple[str, dict[str, Any] | None], ...] = (
    ("none", None),
    ("stuck (cable off)", {"kind": "stuck", "at": FAULT_AT}),
    ("A/B swapped", {"kind": "swapped", "at": FAULT_AT}),
    ("+30000-count jump", {"kind": "jump", "at": FAULT_AT, "counts": 30000}),
    (
        "glitch burst (5 x 20000 counts, every 20 samples)",
        {"kind": "glitch_burst", "at": FAULT_AT, "counts": 20000, "every": 20, "n": 5},
    ),
    ("dropout (2 ms)", {"kind": "dropout", "at": FAULT_AT, "duration": 0.002}),
)

#: Status bits (``smc_core::Status``).
_FAULT, _SENSOR_FAULT = 4, 128


@dataclass
class FaultRow:
    """One run of the fault study."""

    label: str
    fault: str | None
    detected_ms: float
    peak_rpm: float
    final_u: float
    result: SimulationResult


def fault_study(duration: float = 0.5) -> list[FaultRow]:
    """Runs each fault of ``FAULTS`` on the paper's ``drive_observer`` step
    (set point 1000 rpm) with the supervised PRRL 2-SMC; ``detected_ms`` is
    the time from the fault to the first sample the supervision flags
    (NaN when it flags none), ``peak_rpm`` the largest true speed after the
    fault, ``final_u`` the last command (V)."""
    case = next(
        c for c in _native.paper_cases(1.0) if c["id"] == "step" and c["plant"] == "drive_observer"
    )
    rows: list[FaultRow] = []
    for label, fault in FAULTS:
        scenario = json.loads(case["scenario"])
        scenario["duration"] = duration
        if fault is not None:
            scenario["sensor"]["fault"] = fault
        setup = json.loads(_native.Prrl2Smc().to_json())
        setup["observer"] = json.loads(case["observer"])
        ctl = _native.Controller.from_json(json.dumps(setup)).with_supervision()
        res = SimulationResult(
            _native.simulate(ctl, _native.Scenario.from_json(json.dumps(scenario)))
        )
        t = np.asarray(res.t)
        status = np.asarray(res.status).astype(int)
        after = t >= FAULT_AT
        flagged = np.flatnonzero(after & ((status & _SENSOR_FAULT) != 0))
        detected = 1e3 * (t[flagged[0]] - FAULT_AT) if flagged.size else float("nan")
        peak = float(np.max(np.asarray(res.y_true)[after]))
        rows.append(FaultRow(label, ctl.fault, detected, peak, float(res.u[-1]), res))
    return rows


def _fmt(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{x:.3g}"


def fault_markdown(rows: Sequence[FaultRow]) -> str:
    """The study as a markdown table."""
    lines = [
        "| encoder fault from 0.2 s | fault raised | detected after (ms) "
        "| largest true speed after it (rpm) | final command (V) |",
        "|---|---|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r.label} | {r.fault or '-'} | {_fmt(r.detected_ms)} "
            f"| {r.peak_rpm:.1f} | {_fmt(r.final_u)} |"
        )
    return "\n".join(lines) + "\n"
