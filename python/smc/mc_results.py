"""The results of a Monte Carlo or a sweep (:func:`smc.montecarlo`,
:func:`smc.sweep`): per-run arrays (:class:`MonteCarloResult`) and their
summary by metric and outcome (:class:`MonteCarloSummary`)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from smc.results import _Arrays, _Named

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["MonteCarloResult", "MonteCarloSummary", "METRIC_UNITS"]


class MonteCarloResult(_Arrays):
    """Per-run arrays of a Monte Carlo or a sweep: the metrics (see
    ``smc.METRIC_NAMES``), the chattering of the command over the steady
    window (see ``smc.MC_CHATTERING_NAMES``: ``steady_total_variation``,
    ``steady_chattering_index``, ``steady_std_u``, and with ``cutoff_hz``
    ``steady_rms_above_cutoff``), ``ok`` (the run could be built and simulated),
    ``diverged``, ``failed_saturated`` (the run did not settle, or did not
    recover from the disturbance, with the actuator held at its voltage
    limit: see :class:`MonteCarloSummary`), ``sensor_fault`` (the
    controller's encoder supervision latched a fault at some sample), and for a Monte Carlo ``run``, ``seed``, ``da``, ``db``,
    ``dc`` (the drawn deviations, model units), for a sweep one column per
    swept parameter."""

    __slots__ = ()
    _KIND = "column"
    _ATTRIBUTE = "column"

    def __init__(self, columns: Mapping[str, npt.NDArray[Any]]) -> None:
        super().__init__({k: np.asarray(v) for k, v in columns.items()})

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        first = next(iter(self._items.values()), None)
        return 0 if first is None else int(first.shape[0])

    def to_pandas(self) -> pd.DataFrame:
        """The columns as a DataFrame (one row per run). Requires pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover
            raise ImportError("to_pandas() needs pandas: pip install 'smc[pandas]'") from e
        return pd.DataFrame(self._items)

    def __repr__(self) -> str:
        return f"MonteCarloResult({self.n_runs} runs, columns={list(self._items)})"

    def summary(self, percentiles: Sequence[float] = (5.0, 50.0, 95.0)) -> MonteCarloSummary:
        """A step_info-like table of every metric over the runs: how many
        runs have it (``n``, the NaN-free ones), their fraction, the mean
        and the given ``percentiles`` (default 5, 50, 95), min and max;
        and the runs counted by outcome (see :class:`MonteCarloSummary`):
        settled the step, recovered from the disturbance, failed with the
        actuator saturated, diverged, not run. ``settled`` is the fraction
        of runs with a settling time (and, with a disturbance, a recovery
        time)."""
        ps = [float(p) for p in percentiles]
        if not ps or any(not (0.0 <= p <= 100.0) for p in ps):
            raise ValueError("`percentiles` must be numbers in [0, 100]")
        skip = {"run", "seed", "ok", "diverged", "failed_saturated", "sensor_fault"}
        rows: dict[str, dict[str, float]] = {}
        for name, col in self._items.items():
            if name in skip or col.dtype.kind != "f":
                continue
            if name in ("da", "db", "dc") and not np.any(col):
                continue  # no absolute deviations were drawn
            x = col[np.isfinite(col)]
            row = {"n": float(x.size), "fraction": x.size / col.size if col.size else math.nan}
            if x.size:
                row["mean"] = float(np.mean(x))
                for p, v in zip(ps, np.percentile(x, ps)):
                    row[f"p{p:g}"] = float(v)
                row["min"], row["max"] = float(np.min(x)), float(np.max(x))
            else:
                for key in ["mean", *(f"p{p:g}" for p in ps), "min", "max"]:
                    row[key] = math.nan
            rows[name] = row
        n = self.n_runs
        a = self._items

        def count(name: str) -> int | None:
            return int(np.count_nonzero(a[name])) if name in a else None

        def finite(name: str) -> npt.NDArray[np.bool_] | None:
            return np.isfinite(a[name]) if name in a else None

        settled_step = finite("settling_time")
        recovered = finite("recovery_time")
        both = settled_step if settled_step is not None else np.zeros(n, bool)
        if recovered is not None:
            both = both & recovered
        ok = count("ok")
        return MonteCarloSummary(
            rows,
            n,
            float(np.mean(both)) if n else math.nan,
            ps,
            n_settled=int(np.count_nonzero(settled_step)) if settled_step is not None else 0,
            n_recovered=int(np.count_nonzero(recovered)) if recovered is not None else None,
            n_failed_saturated=count("failed_saturated") or 0,
            n_diverged=count("diverged") or 0,
            n_not_run=n - ok if ok is not None else 0,
            n_sensor_fault=count("sensor_fault") or 0,
        )


#: Units of the metric columns, for the summary table.
METRIC_UNITS = {
    "rise_time": "s",
    "settling_time": "s",
    "overshoot": "%",
    "steady_state_error": "rpm",
    "iae": "rpm s",
    "ise": "rpm^2 s",
    "itae": "rpm s^2",
    "total_variation": "V",
    "control_energy": "V^2 s",
    "reaching_time": "s",
    "max_abs_u": "V",
    "final_speed": "rpm",
    "steady_total_variation": "V",
    "steady_chattering_index": "V/s",
    "steady_std_u": "V",
    "steady_rms_above_cutoff": "V",
    "peak_deviation": "rpm",
    "recovery_time": "s",
    "da": "1/s",
    "db": "1/s^2",
    "dc": "krpm/(V s^2)",
}


class MonteCarloSummary(_Named[Mapping[str, float]]):
    """The summary of a :class:`MonteCarloResult`: one row per metric
    (``summary["settling_time"]["p95"]``), the runs counted by outcome,
    and ``str()`` the counts over a Markdown table.

    The counts, each a number of runs out of ``n_runs``:

    - ``n_settled``: settled the step (a settling time; over
      ``[t_start, t_end]`` or up to ``disturbance_at`` when given);
    - ``n_recovered``: recovered from the disturbance (a recovery time:
      back within ``recovery_band`` for good); ``None`` without
      ``disturbance_at``;
    - ``n_failed_saturated``: did not settle or did not recover, with the
      applied voltage held at its limit (the smaller of the controller's
      ``u_max`` and the scenario's actuator limit) with one sign over the
      final window of the span that failed: the plant asked for more than
      the actuator gives (column ``failed_saturated``);
    - ``n_diverged``: the plant state became non-finite;
    - ``n_not_run``: the run could not be built or simulated (``ok``
      false: a plant draw refused);
    - ``n_sensor_fault``: the controller's encoder supervision latched a
      sensor fault (column ``sensor_fault``; 0 without supervision).

    ``settled`` is the fraction of runs that settled the step and, with a
    disturbance, also recovered from it (what every metric needs)."""

    __slots__ = (
        "n_runs",
        "settled",
        "percentiles",
        "n_settled",
        "n_recovered",
        "n_failed_saturated",
        "n_diverged",
        "n_not_run",
        "n_sensor_fault",
    )

    _KIND = "metric"

    def __init__(
        self,
        rows: dict[str, dict[str, float]],
        n_runs: int,
        settled: float,
        percentiles: list[float],
        *,
        n_settled: int = 0,
        n_recovered: int | None = None,
        n_failed_saturated: int = 0,
        n_diverged: int = 0,
        n_not_run: int = 0,
        n_sensor_fault: int = 0,
    ) -> None:
        super().__init__(rows)
        self.n_runs = n_runs
        self.settled = settled
        self.percentiles = percentiles
        self.n_settled = n_settled
        self.n_recovered = n_recovered
        self.n_failed_saturated = n_failed_saturated
        self.n_diverged = n_diverged
        self.n_not_run = n_not_run
        self.n_sensor_fault = n_sensor_fault

    def _share(self, k: int) -> str:
        pct = 100.0 * k / self.n_runs if self.n_runs else math.nan
        return f"{k} ({pct:.2f} %)"

    def outcome_lines(self) -> list[str]:
        """The counts by outcome, one line each (the head of ``str()``)."""
        lines = [f"{self.n_runs} runs", f"- settled the step: {self._share(self.n_settled)}"]
        if self.n_recovered is not None:
            lines.append(f"- recovered from the disturbance: {self._share(self.n_recovered)}")
        lines.append(
            "- failed (did not settle"
            + (" or did not recover" if self.n_recovered is not None else "")
            + f") with the actuator held at its voltage limit: {self._share(self.n_failed_saturated)}"
        )
        if self.n_diverged:
            lines.append(f"- diverged: {self._share(self.n_diverged)}")
        if self.n_not_run:
            lines.append(f"- not run (a plant draw refused): {self._share(self.n_not_run)}")
        if self.n_sensor_fault:
            lines.append(f"- sensor fault latched (encoder supervision): {self._share(self.n_sensor_fault)}")
        return lines

    def __str__(self) -> str:
        stats = ["mean", *(f"p{p:g}" for p in self.percentiles), "min", "max"]
        head = ["metric", "unit", "runs with it", *stats]
        lines = [
            *self.outcome_lines(),
            "",
            "| " + " | ".join(head) + " |",
            "|" + "---|" * len(head),
        ]
        for name, row in self._items.items():
            unit = METRIC_UNITS.get(name, "fraction" if name.startswith("dev_") else "")
            cells = [name, unit, f"{int(row['n'])}", *(f"{row[k]:.6g}" for k in stats)]
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def __repr__(self) -> str:
        rec = "" if self.n_recovered is None else f", recovered={self.n_recovered}"
        return (
            f"MonteCarloSummary({self.n_runs} runs, settled_step={self.n_settled}{rec}, "
            f"failed_saturated={self.n_failed_saturated}, settled={self.settled:.4f})"
        )
