"""The paper's figures (PNG, matplotlib with the Agg backend)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from smc.results import SimulationResult
from smc.paper.claims import _find
from smc.paper.metrics import PLANTS, PaperRun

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
