"""The discretisation study of the paper runner: the PRRL 2-SMC with its
power rate law explicit (the paper's) and implicit (backward Euler), with
the 2-SMC beside them, on the nominal plant at two sample rates
(``discretisation_study``), its table (``discretisation_markdown``) and its
figure of the steady-state command (``plot_discretisation``)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from smc import _native
from smc.results import SimulationResult

#: The sample periods of the study (s): the paper's 10 kHz, and 1 kHz,
#: where the explicit law's limit cycle is ten times larger.
DISCRETISATION_STUDY_DT: tuple[float, ...] = (1e-4, 1e-3)

#: The controllers of the study: (id, label, discretisation or None).
DISCRETISATION_STUDY_CONTROLLERS: tuple[tuple[str, str, str | None], ...] = (
    ("prrl", "PRRL 2-SMC, explicit", "explicit"),
    ("prrl_implicit", "PRRL 2-SMC, implicit", "implicit"),
    ("eker", "2-SMC", None),
)


@dataclass
class DiscretisationRow:
    """One run of the discretisation study."""

    dt: float
    controller: str
    label: str
    metrics: dict[str, float]
    result: SimulationResult


def discretisation_study(duration: float = 0.5) -> list[DiscretisationRow]:
    """The nominal plant, ideal sensor, 0 -> 1000 rpm over ``duration`` s,
    at each period of ``DISCRETISATION_STUDY_DT``, with each controller of
    ``DISCRETISATION_STUDY_CONTROLLERS`` at its designed defaults; the
    chattering metrics over the last 40 % of the run (``Run.metrics()``)."""
    rows: list[DiscretisationRow] = []
    for dt in DISCRETISATION_STUDY_DT:
        scenario = _native.Scenario(dt=dt, duration=duration)
        for cid, label, disc in DISCRETISATION_STUDY_CONTROLLERS:
            ctl: _native.Controller = (
                _native.Prrl2Smc(dt=dt, discretisation=disc)
                if disc is not None
                else _native.Eker2Smc(dt=dt)
            )
            res = SimulationResult(_native.simulate(ctl, scenario))
            m = res.metrics()
            linear = res.metrics(detrend="linear")
            m["rms_above_cutoff_linear"] = linear["rms_above_cutoff"]
            m["chattering_frequency_linear"] = linear["chattering_frequency"]
            rows.append(DiscretisationRow(dt, cid, label, m, res))
    return rows


def _fmt(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{x:.3g}"


def discretisation_markdown(rows: Sequence[DiscretisationRow]) -> str:
    """The study as a markdown table: the spectral metrics with the mean
    removed and with the linear trend removed."""
    lines = [
        "| rate | controller | std(u) (V) | RMS of u above 50 Hz (V) "
        "| the same, linear trend removed (V) | chattering index (V/s) "
        "| chattering frequency (Hz) | the same, linear trend removed (Hz) "
        "| settling 2 % (ms) | overshoot (%) |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        m = r.metrics
        lines.append(
            f"| {1e-3 / r.dt:.0f} kHz | {r.label} | {_fmt(m['std_u'])} "
            f"| {_fmt(m['rms_above_cutoff'])} | {_fmt(m['rms_above_cutoff_linear'])} "
            f"| {_fmt(m['chattering_index'])} | {_fmt(m['chattering_frequency'])} "
            f"| {_fmt(m['chattering_frequency_linear'])} | {_fmt(1e3 * m['settling_time'])} "
            f"| {_fmt(m['overshoot'])} |"
        )
    return "\n".join(lines) + "\n"


def plot_discretisation(rows: Sequence[DiscretisationRow], path: Path) -> Path:
    """The steady-state command (last 40 % of the run) of the explicit and
    the implicit PRRL 2-SMC, one panel per sample rate, in mV about the
    implicit law's final value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rates = sorted({r.dt for r in rows})
    fig, axes = plt.subplots(1, len(rates), figsize=(10, 3.6), sharey=True)
    for ax, dt in zip(np.atleast_1d(axes), rates):
        runs = {r.controller: r for r in rows if r.dt == dt}
        ref = runs["prrl_implicit"].result
        u_ref = float(np.asarray(ref.u)[-1])
        for cid in ("prrl", "prrl_implicit"):
            run = runs[cid]
            t = np.asarray(run.result.t)
            u = np.asarray(run.result.u)
            tail = t >= 0.6 * t[-1]
            ax.plot(t[tail], 1e3 * (u[tail] - u_ref), lw=0.7, label=run.label)
        ax.set_title(f"{1e-3 / dt:.0f} kHz")
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=8, loc="upper right")
    np.atleast_1d(axes)[0].set_ylabel("u - u_final (mV)")
    fig.suptitle("Steady-state command, nominal plant, 0 -> 1000 rpm: explicit against implicit")
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.13, top=0.86, wspace=0.1)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def study_summary(
    rows: Sequence[DiscretisationRow],
) -> dict[tuple[int, str], tuple[float, float, float]]:
    """The study's numbers by (rate in kHz, controller id): std(u), the
    RMS of u above 50 Hz and the same with the linear trend removed, V; for
    the results document's text."""
    return {
        (round(1e-3 / r.dt), r.controller): (
            r.metrics["std_u"],
            r.metrics["rms_above_cutoff"],
            r.metrics["rms_above_cutoff_linear"],
        )
        for r in rows
    }
