"""The outputs of ``python -m smc paper``: the markdown tables, the CSV,
the results document, the files written (``write_outputs``) and the
command line (``main``)."""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from smc import _native
from smc.paper.claims import Claim, ObserverRow, evaluate_claims, observer_study
from smc.paper.faults import FaultRow, fault_markdown, fault_study
from smc.paper.discretisation import (
    DiscretisationRow,
    discretisation_markdown,
    discretisation_study,
    plot_discretisation,
    study_summary,
)
from smc.paper.figures import _plot_all
from smc.paper.metrics import METRIC_COLUMNS, PLANTS, PaperRun, load_controllers, run_all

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


def _discretisation_section(
    rows: Sequence[DiscretisationRow], runs: Sequence[PaperRun]
) -> str:
    if not rows:
        return "(not run)\n"
    n = study_summary(rows)
    (e10, _, _), (i10, ir10, il10), (k10, kr10, kl10) = (
        n[10, "prrl"], n[10, "prrl_implicit"], n[10, "eker"]
    )
    (e1, _, _), (i1, ir1, il1), (k1, kr1, kl1) = n[1, "prrl"], n[1, "prrl_implicit"], n[1, "eker"]
    text = f"""The nominal plant, ideal sensor, 0 -> 1000 rpm, 0.5 s, designed gains, at
10 kHz and at 1 kHz; the chattering metrics over the last 40 % of the run.
The explicit power rate law settles into a limit cycle whose amplitude
grows with the sample period (std(u) {_fmt(e10)} V at 10 kHz, {_fmt(e1)} V at
1 kHz); the implicit law has none ({_fmt(i10)} V and {_fmt(i1)} V), with
the same settling time (docs/PAPER.md, section Discretisation, derives
both). What remains of the implicit law's variation is not chattering but
the slow convergence of the surface's integral, a drift over the window:
with only the mean removed, its periodic extension is a sawtooth whose
harmonics reach above 50 Hz (RMS {_fmt(ir10)} V at 10 kHz, {_fmt(ir1)} V at
1 kHz; the 2-SMC: {_fmt(kr10)} V and {_fmt(kr1)} V), and the
"chattering frequency" is the window's lowest bin. With the least-squares
line removed (the RMS column of the Metrics table and the claims) the
implicit law's content above 50 Hz is {_fmt(il10)} V at 10 kHz and
{_fmt(il1)} V at 1 kHz, against the 2-SMC's {_fmt(kl10)} V and {_fmt(kl1)} V.
Figure `figures/u_steady_explicit_vs_implicit.png` shows the steady-state
command of both laws at both rates.
"""
    obs = {
        r.controller: r.metrics["std_u_v"]
        for r in runs
        if (r.case, r.plant) == ("step", "drive_observer")
    }
    if {"prrl", "prrl_implicit", "eker"} <= set(obs):
        text += f"""
On the drive with the model observer (the step, the Metrics table) the
command's variation is broadband estimation noise from the 16-bit count
through the observer, not a limit cycle: std(u) {_fmt(obs["prrl"])} V
explicit, {_fmt(obs["prrl_implicit"])} V implicit, {_fmt(obs["eker"])} V for the
2-SMC. The implicit step removes the discrete limit cycle but not the
noise the controller's gains pass; the 2-SMC, whose equivalent control
takes the estimated `s'` instead of a reaching law of `s`, passes
{"less" if obs["eker"] < obs["prrl_implicit"] else "more"} of it.
"""
    return text + "\n" + discretisation_markdown(rows)


def results_document(
    runs: Sequence[PaperRun],
    claims: Sequence[Claim],
    command: str,
    observers: Sequence[ObserverRow] = (),
    discretisation: Sequence[DiscretisationRow] = (),
    faults: Sequence[FaultRow] = (),
) -> str:
    design = _native.paper_design()
    gains = ", ".join(f"{k} = {v:.4g}" for k, v in design.items())
    plants = "; ".join(f"**{k}** is {v}" for k, v in PLANTS.items())
    return f"""# Results: the paper's claims on our plants

Generated by `{command}` (do not edit by hand; rerun it). The scenarios,
plants and controllers are defined in `crates/motor-plant/src/paper.rs`; the
default gains come from the design procedure of `crates/smc-core/src/design/mod.rs`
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
counting edges over each period, `y'` by the 1 ms filtered difference;
"D fed forward": the observer's disturbance estimate enters the
equivalent control as well.

{observer_markdown(observers) if observers else "(not run)"}
## Discretisation of the reaching law

{_discretisation_section(discretisation, runs)}
## Encoder faults on the drive

The drive through its 16-bit encoder at 10 kHz, the designed PRRL 2-SMC
fed by the model observer behind the encoder supervision
(`Controller.with_supervision()`: its limits from the model, `u_max`,
`Dmax` and the encoder), 0 -> 1000 rpm, and a fault of the encoder's
count from 0.2 s (`Sensor(fault=...)`). A stuck or swapped encoder latches
a sensor fault and the fault policy coasts the drive (command 0 after its
hold); a jump, a glitch burst or a short dropout is ridden through
(isolated implausible counts are re-anchored), the speed kept.

{fault_markdown(faults) if faults else "(not run)"}
## Metrics

{metrics_markdown(runs)}"""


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
    study = discretisation_study()
    (out / "discretisation.md").write_text(discretisation_markdown(study))
    faults = fault_study()
    (out / "faults.md").write_text(fault_markdown(faults))
    (out / "RESULTS.md").write_text(
        results_document(runs, claims, command, observers, study, faults)
    )
    written: dict[str, Any] = {"claims": claims, "figures": [], "mcap": []}
    if figures:
        written["figures"] = _plot_all(runs, out / "figures")
        written["figures"].append(
            plot_discretisation(study, out / "figures" / "u_steady_explicit_vs_implicit.png")
        )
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
        "--controllers",
        default=None,
        metavar="FILE",
        help="also run the controllers of this JSON file (an object of id to setup, as "
        "Controller.to_json() writes it, with an optional \"label\"), each labelled by its law",
    )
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
    extra = None
    if args.controllers:
        try:
            extra = load_controllers(args.controllers)
        except (OSError, ValueError) as e:
            parser.error(str(e))
    runs = run_all(args.horizon, progress=not args.no_progress, extra=extra)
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
