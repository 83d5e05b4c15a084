"""Monte Carlo runs and parameter sweeps, in Rust on all cores.

Every run is a pure function of its index: run ``i`` of a Monte Carlo with
base ``seed`` draws its plant deviations and noise from
``smc.run_seed(seed, i)``. The results therefore do not depend on the
number of threads, nor on how the index range is cut into shards, so a
study that outgrows one machine can be handed to any
``concurrent.futures.Executor`` (a process pool, or a Dask cluster through
``distributed.Client.get_executor()``; Ray has no such executor):
the shards are contiguous index ranges, described by plain JSON, run by
the module-level function :func:`run_shard`, and merged in index order
into exactly what a local run returns.

Progress: with ``progress=True`` a tqdm bar follows a counter that the Rust
workers update. Ctrl-C: the Rust work runs in a helper thread while the
calling thread waits in Python; a ``KeyboardInterrupt`` there cancels the
workers (they stop before their next run) and is re-raised.
"""

from __future__ import annotations

import json
import math
import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from smc import _native
from smc.results import _Arrays, _Named

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = [
    "MonteCarloResult",
    "MonteCarloSummary",
    "montecarlo",
    "sweep",
    "sweep_factory",
    "grid",
    "draw_plants",
    "draw_scenarios",
    "run_shard",
]

_POLL_S = 0.05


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


def _check_progress(progress: object, executor: object) -> bool | _native.Progress:
    """``progress`` is a bool (a tqdm bar or none) or an ``smc.Progress``
    (the caller's own counter and cancel handle, local runs only)."""
    if isinstance(progress, _native.Progress):
        if executor is not None:
            raise TypeError(
                "`progress`: an smc.Progress counts the runs of a local call; "
                "with `executor` pass progress=True (a bar) or False"
            )
        return progress
    if not isinstance(progress, (bool, np.bool_)):
        raise TypeError(
            f"`progress` must be a bool or an smc.Progress, not {type(progress).__name__}"
        )
    return bool(progress)


def _run_in_thread(
    work: Callable[[_native.Progress], dict[str, Any]],
    total: int,
    progress: bool | _native.Progress,
    desc: str,
) -> dict[str, Any]:
    """Runs ``work`` (a native call that releases the GIL) in a helper
    thread; the calling thread polls the shared counter for the bar and is
    the one a Ctrl-C reaches. An ``smc.Progress`` given as ``progress`` is
    the counter the workers update (its ``done`` grows by one per finished
    run, its ``cancel()`` stops them), without a bar."""
    if isinstance(progress, _native.Progress):
        prog, progress = progress, False
    else:
        prog = _native.Progress()
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["result"] = work(prog)
        except BaseException as e:  # noqa: BLE001 - re-raised in the caller
            box["error"] = e

    bar = _bar(total, progress, desc)
    thread = threading.Thread(target=target, name="smc-montecarlo", daemon=True)
    thread.start()
    try:
        shown = 0
        while thread.is_alive():
            thread.join(_POLL_S)
            if bar is not None:
                done = prog.done
                bar.update(done - shown)
                shown = done
        if bar is not None:
            bar.update(prog.done - shown)
    except KeyboardInterrupt:
        prog.cancel()
        thread.join()
        raise
    finally:
        if bar is not None:
            bar.close()
    if "error" in box:
        raise box["error"]
    result: dict[str, Any] = box["result"]
    return result


def _bar(total: int, progress: bool, desc: str) -> Any:
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError as e:  # pragma: no cover
        raise ImportError("progress=True needs tqdm: pip install 'smc[progress]'") from e
    return tqdm(total=total, desc=desc, unit="run")


def _check_count(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"`{name}` must be an integer, not {type(value).__name__}")
    if value < 0:
        raise ValueError(f"`{name}` must be a non-negative integer")
    return int(value)


def _shard_ranges(n: int, shards: int) -> list[tuple[int, int]]:
    """Contiguous ``(start, count)`` ranges covering ``0..n``."""
    shards = max(1, min(shards, n)) if n else 1
    base, extra = divmod(n, shards)
    out, start = [], 0
    for k in range(shards):
        count = base + (1 if k < extra else 0)
        out.append((start, count))
        start += count
    return out


def run_shard(payload: str) -> dict[str, npt.NDArray[Any]]:
    """Runs one shard described by JSON text (as :func:`montecarlo` or
    :func:`sweep` make them for an executor) in this process and returns
    its columns. Module-level and given plain data, so it pickles for any
    executor."""
    p = json.loads(payload)
    scenario = _native.Scenario.from_json(p["scenario"])
    opts = p["metrics"]
    if p["kind"] == "controllers":
        controllers = [_native.Controller.from_json(c) for c in p["controllers"]]
        return dict(
            _native.sweep_controllers(controllers, scenario, n_threads=p["n_threads"], **opts)
        )
    controller = _native.Controller.from_json(p["controller"])
    if p["kind"] == "montecarlo":
        return dict(
            _native.montecarlo(
                controller,
                scenario,
                p["count"],
                da_max=p["da_max"],
                db_max=p["db_max"],
                dc_max=p["dc_max"],
                seed=p["seed"],
                start=p["start"],
                n_threads=p["n_threads"],
                **p.get("spread", {}),
                **opts,
            )
        )
    values = np.asarray(p["values"], dtype=np.float64).reshape(-1, len(p["names"]))
    return dict(
        _native.sweep(
            controller, scenario, p["names"], values, n_threads=p["n_threads"], **opts
        )
    )


def _merge(parts: Sequence[Mapping[str, npt.NDArray[Any]]]) -> dict[str, npt.NDArray[Any]]:
    keys = list(parts[0])
    return {k: np.concatenate([np.asarray(p[k]) for p in parts]) for k in keys}


def _run_on_executor(
    executor: Executor, payloads: list[str], counts: list[int], progress: bool, desc: str
) -> dict[str, npt.NDArray[Any]]:
    from concurrent.futures import FIRST_EXCEPTION, wait

    futures = [executor.submit(run_shard, p) for p in payloads]
    bar = _bar(sum(counts), progress, desc)
    try:
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=_POLL_S, return_when=FIRST_EXCEPTION)
            for f in done:
                exc = f.exception()
                if exc is not None:
                    raise exc
                if bar is not None:
                    bar.update(counts[futures.index(f)])
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    finally:
        if bar is not None:
            bar.close()
    return _merge([f.result() for f in futures])


def montecarlo(
    controller: _native.Controller | None = None,
    scenario: _native.Scenario | None = None,
    n_runs: int = 1000,
    *,
    da_max: float = 0.0,
    db_max: float = 0.0,
    dc_max: float = 0.0,
    uncertainty: float | Mapping[str, float] | None = None,
    uncertainty_abs: Mapping[str, float] | None = None,
    seed: int = 0,
    n_threads: int | None = None,
    progress: bool | _native.Progress = False,
    executor: Executor | None = None,
    shards: int | None = None,
    band: float = 0.02,
    window: float | None = None,
    reaching_eps: float = 0.01,
    t_start: float | None = None,
    t_end: float | None = None,
    disturbance_at: float | None = None,
    recovery_band: float = 0.02,
    cutoff_hz: float | None = None,
    engine: str = "auto",
) -> MonteCarloResult:
    """``n_runs`` closed-loop runs of ``controller`` (default ``Prrl2Smc()``)
    on ``scenario`` (default ``Scenario()``) with the plant drawn per run
    and all noise re-seeded; run ``i`` from ``run_seed(seed, i)``.

    The spread of the plant, on any plant:

    - ``uncertainty``: relative bounds on the plant's own parameters (see
      ``Plant.parameter_names``: ``an``, ``bn``, ``cn`` of a
      ``NominalPlant``, ``k``, ``td``, ``t`` of an ``FopdtPlant``, the
      physical parameters of a ``DrivePlant``), one fraction for all
      (``0.2``: each within +-20 %) or a dict of fractions by name;
    - ``uncertainty_abs``: a dict of absolute bounds (the parameters' own
      units);
    - ``da_max``, ``db_max``, ``dc_max``: the nominal plant's deviations
      drawn in ``[-da_max, da_max]`` (1/s), ``[-db_max, db_max]``
      (1/s^2), ``[-dc_max, dc_max]`` (krpm/(V s^2)), absolute bounds (one
      under 1 % of its coefficient warns: it is probably a fraction).

    The columns ``dev_<name>`` hold each run's relative change of the
    parameter. Metrics are taken over ``[t_start, t_end]`` (s; default
    the whole run, or up to ``disturbance_at``); with ``disturbance_at``
    (s) the recovery after it adds ``peak_deviation`` (rpm) and
    ``recovery_time`` (s, NaN when the speed never gets back within
    ``recovery_band`` times the reference); a ``disturbance_at`` after the
    run's last sample, or a ``t_start`` at or after it, raises
    ``ValueError``. ``failed_saturated`` marks the runs that did not
    settle (or recover) with the actuator held at its voltage limit.
    ``summary()`` counts the runs by outcome and tabulates the metrics.

    Chattering, per run, of the command ``u`` over the steady window of
    the step metrics (the last ``window`` seconds of the span, default its
    last 10 %: where the steady-state error is taken; not the last 40 % of
    ``SimulationResult.metrics()``'s ``chattering_window``):
    ``steady_total_variation`` (V), ``steady_chattering_index`` (V/s, the
    total variation per second of the window), ``steady_std_u`` (V,
    population standard deviation) and, with ``cutoff_hz`` (Hz, below the
    Nyquist frequency), ``steady_rms_above_cutoff`` (V, the RMS of the
    window's content above the cutoff, mean removed: a spectral metric of
    the recorded command, so ``cutoff_hz`` takes the scalar path, and
    ``engine="batched"`` refuses it). The batched engine streams the other
    three while the runs go.

    ``n_threads`` (default all cores) sizes the Rust pool; the result does
    not depend on it. With ``executor``, the runs are split into ``shards``
    contiguous index ranges (default: 4 per worker, or 8) submitted as
    :func:`run_shard` calls, and merged in order: the result equals a local
    run's. ``progress`` is ``True`` for a tqdm bar, or an ``smc.Progress``
    that the workers update (poll ``done`` or call ``cancel()`` from
    another thread; local runs only). ``band``, ``window``,
    ``reaching_eps`` are the metric options of ``SimulationResult.metrics``.

    ``engine``: ``"auto"`` runs the configurations the batched engine
    covers (the 2-SMCs with the power rate law, a formula law or Eker's
    term, on the nominal plant with an ideal sensor, ``y'``
    measured, no disturbance, metrics over the whole run) side by side in
    SIMD lanes, with the metrics computed while the runs go (equal to the
    scalar path's to rounding: its ``tanh`` of arguments beyond 0.5 and
    its ``|s|^alpha`` are its own, within 2 ulp), and the others on the scalar path; ``"batched"``
    insists (a ``ValueError`` naming what is not covered), ``"scalar"``
    takes the scalar path.
    """
    controller = controller if controller is not None else _native.Prrl2Smc()
    scenario = scenario if scenario is not None else _native.Scenario()
    n = _check_count("n_runs", n_runs)
    progress = _check_progress(progress, executor)
    opts = _metric_opts(
        band, window, reaching_eps, t_start, t_end, disturbance_at, recovery_band, cutoff_hz
    )
    opts["engine"] = engine
    spread = _spread(uncertainty, uncertainty_abs)

    def work(prog: _native.Progress) -> dict[str, Any]:
        return dict(
            _native.montecarlo(
                controller,
                scenario,
                n,
                da_max=da_max,
                db_max=db_max,
                dc_max=dc_max,
                seed=seed,
                n_threads=n_threads,
                progress=prog,
                **spread,
                **opts,
            )
        )

    def check() -> None:
        _native.montecarlo(
            controller, scenario, 0, da_max=da_max, db_max=db_max, dc_max=dc_max,
            seed=seed, n_threads=n_threads, **spread, **opts,
        )

    def payload(start: int, count: int) -> dict[str, Any]:
        return {
            "kind": "montecarlo",
            "controller": controller.to_json(),
            "scenario": scenario.to_json(),
            "count": count,
            "start": start,
            "seed": seed,
            "da_max": da_max,
            "db_max": db_max,
            "dc_max": dc_max,
            "spread": spread,
            "n_threads": n_threads,
            "metrics": opts,
        }

    return MonteCarloResult(
        _dispatch(n, progress, executor, shards, "Monte Carlo", work, check, payload)
    )


def _spread(
    uncertainty: float | Mapping[str, float] | None, uncertainty_abs: Mapping[str, float] | None
) -> dict[str, Any]:
    """The spread arguments of the native Monte Carlo calls, mappings as
    plain dicts."""
    return {
        "uncertainty": dict(uncertainty) if isinstance(uncertainty, Mapping) else uncertainty,
        "uncertainty_abs": dict(uncertainty_abs) if uncertainty_abs is not None else None,
    }


def _dispatch(
    n: int,
    progress: bool | _native.Progress,
    executor: Executor | None,
    shards: int | None,
    desc: str,
    work: Callable[[_native.Progress], dict[str, Any]],
    check: Callable[[], None],
    payload: Callable[[int, int], dict[str, Any]],
) -> dict[str, Any]:
    """The columns of ``n`` runs: ``work`` in a helper thread here, or,
    with ``executor``, ``check`` first (every argument validated here, so
    that a bad one raises in the caller rather than in a worker), then
    shards of contiguous ranges, each the :func:`run_shard` of the JSON of
    ``payload(start, count)``, merged in order."""
    if executor is None:
        return _run_in_thread(work, n, progress, desc)
    executor = _check_executor(executor)
    check()
    ranges = _shard_ranges(n, _default_shards(executor) if shards is None else _check_shards(shards))
    payloads = [json.dumps(payload(start, count)) for start, count in ranges]
    return _run_on_executor(executor, payloads, [c for _, c in ranges], progress is True, desc)


def _swept(
    names: list[str],
    values: npt.NDArray[np.float64],
    n: int,
    progress: bool | _native.Progress,
    executor: Executor | None,
    shards: int | None,
    work: Callable[[_native.Progress], dict[str, Any]],
    check: Callable[[], None],
    payload: Callable[[int, int], dict[str, Any]],
) -> MonteCarloResult:
    """The result of a sweep of ``n`` runs over the points ``values``: the
    points' parameters ``names`` as the first columns, then the columns of
    the runs (see :func:`_dispatch`)."""
    columns: dict[str, npt.NDArray[Any]] = {
        name: values[:, j].copy() for j, name in enumerate(names)
    }
    columns.update(_dispatch(n, progress, executor, shards, "sweep", work, check, payload))
    return MonteCarloResult(columns)


def _check_shards(shards: object) -> int:
    k = _check_count("shards", shards)
    if k < 1:
        raise ValueError("`shards` must be at least 1")
    return k


def _default_shards(executor: Executor) -> int:
    workers = getattr(executor, "_max_workers", None)
    return 4 * int(workers) if isinstance(workers, int) and workers > 0 else 8


def grid(
    axes: Mapping[str, Sequence[float] | npt.ArrayLike] | None = None,
    /,
    **kw_axes: Sequence[float] | npt.ArrayLike,
) -> tuple[list[str], npt.NDArray[np.float64]]:
    """The cartesian product of parameter axes, as ``(names, values)`` with
    one row per point (the last axis varying fastest). The axes are given
    as keywords (``grid(k=[10, 20], alpha=[0.3, 0.7])``) or as a mapping,
    whose names may be dotted paths into the controller's JSON, which
    keywords cannot spell (``grid({"reaching.k2": [1, 2], "k": [10,
    20]})``), or both (the mapping's axes first); a name given twice raises
    ``ValueError``."""
    if axes is not None and not isinstance(axes, Mapping):
        raise TypeError(
            f"grid() takes a mapping of axes (name: values), not {type(axes).__name__}"
        )
    merged: dict[str, Sequence[float] | npt.ArrayLike] = dict(axes or {})
    for k, v in kw_axes.items():
        if k in merged:
            raise ValueError(f"axis `{k}` is given twice (in the mapping and as a keyword)")
        merged[k] = v
    if not merged:
        raise ValueError("grid() needs at least one axis")
    names = list(merged)
    arrays = []
    for k, v in merged.items():
        if not isinstance(k, str):
            raise TypeError(f"axis names must be strings, not {type(k).__name__}")
        a = np.asarray(v, dtype=np.float64)
        if a.ndim != 1 or a.size == 0:
            raise ValueError(f"`{k}` must be a non-empty 1-D sequence of numbers")
        arrays.append(a)
    mesh = np.meshgrid(*arrays, indexing="ij")
    return names, np.stack([m.ravel() for m in mesh], axis=1)


def _points(
    axes: object, kw_axes: Mapping[str, Sequence[float] | npt.ArrayLike]
) -> tuple[list[str], npt.NDArray[np.float64]]:
    """The points of a sweep: a grid of ``axes`` (a mapping) and
    ``kw_axes``, or ``axes`` as ``(names, values)`` points (what
    :func:`grid` returns, or any rows)."""
    if isinstance(axes, tuple):
        if kw_axes:
            raise ValueError("give the points as `(names, values)` or as axes, not both")
        if len(axes) != 2:
            raise ValueError("points must be a pair `(names, values)`")
        names, values = axes
        names = [str(n) for n in names] if not isinstance(names, str) else [names]
        arr = np.asarray(values, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[1] != len(names):
            raise ValueError(
                f"`values` must be a 2-D array of {len(names)} columns (one per name), "
                f"not of shape {arr.shape}"
            )
        if len(set(names)) != len(names):
            raise ValueError(f"`names` has a name twice: {names}")
        return names, arr
    return grid(axes, **kw_axes)  # type: ignore[arg-type]


def _metric_opts(
    band: float,
    window: float | None,
    reaching_eps: float,
    t_start: float | None,
    t_end: float | None,
    disturbance_at: float | None,
    recovery_band: float,
    cutoff_hz: float | None,
) -> dict[str, Any]:
    return {
        "band": band,
        "window": window,
        "reaching_eps": reaching_eps,
        "t_start": t_start,
        "t_end": t_end,
        "disturbance_at": disturbance_at,
        "recovery_band": recovery_band,
        "cutoff_hz": cutoff_hz,
    }


def _check_executor(executor: object) -> Executor:
    if not isinstance(executor, Executor):
        raise TypeError(
            f"`executor` must be a concurrent.futures.Executor, not {type(executor).__name__}"
        )
    return executor


def sweep(
    controller: _native.Controller | None = None,
    scenario: _native.Scenario | None = None,
    axes: Mapping[str, Sequence[float] | npt.ArrayLike]
    | tuple[Sequence[str], npt.ArrayLike]
    | None = None,
    *,
    n_threads: int | None = None,
    progress: bool | _native.Progress = False,
    executor: Executor | None = None,
    shards: int | None = None,
    band: float = 0.02,
    window: float | None = None,
    reaching_eps: float = 0.01,
    t_start: float | None = None,
    t_end: float | None = None,
    disturbance_at: float | None = None,
    recovery_band: float = 0.02,
    cutoff_hz: float | None = None,
    **kw_axes: Sequence[float] | npt.ArrayLike,
) -> MonteCarloResult:
    """One run per point of the grid of controller parameters given as
    keyword axes, e.g. ``sweep(Prrl2Smc(), k=[10, 20, 40], alpha=[0.3,
    0.5, 0.7])`` (names as the controller's keywords; values in its
    units), or as a mapping ``axes``, whose names may be dotted paths into
    the controller's JSON (``controller.to_json()``), e.g.
    ``sweep(Reaching2Smc(reaching=DoublePower(...)), scen, {"reaching.k2":
    [1, 2, 4], "k": [10, 20]})``; ``axes`` may also be points
    ``(names, values)`` (as :func:`grid` returns them, or any rows).

    A plain name is a numeric field of the controller (``k``, ``alpha``,
    ``lambda1``), ``u_max``, or a field of its surface (``kp``, ``beta``);
    a dotted one reaches any numeric field of the setup:
    ``reaching.<field>``, ``switching.<field>``, ``surface.<field>`` inside
    the controller, and ``estimator.<field>``, ``observer.<field>``,
    ``model.<field>`` in the rest of the setup. Kinds, discretisations and
    booleans are not sweepable, nor ``dt``; an unknown name raises
    ``ValueError`` listing the valid ones. Every point is validated before
    any run. Returns the swept parameters as columns next to the metrics
    and the chattering columns (see :func:`montecarlo`). ``n_threads``,
    ``progress``, ``executor``, ``shards`` and the metric options
    (``band``, ``window``, ``reaching_eps``, ``t_start``, ``t_end``,
    ``disturbance_at``, ``recovery_band``, ``cutoff_hz``) as
    :func:`montecarlo`. For parameters no JSON field holds (a design
    input, a derived gain), :func:`sweep_factory` builds each controller
    with a function of yours.
    """
    controller = controller if controller is not None else _native.Prrl2Smc()
    scenario = scenario if scenario is not None else _native.Scenario()
    progress = _check_progress(progress, executor)
    names, values = _points(axes, kw_axes)
    opts = _metric_opts(
        band, window, reaching_eps, t_start, t_end, disturbance_at, recovery_band, cutoff_hz
    )

    def work(prog: _native.Progress) -> dict[str, Any]:
        return dict(
            _native.sweep(
                controller, scenario, names, values, n_threads=n_threads, progress=prog, **opts
            )
        )

    def check() -> None:
        _native.sweep(controller, scenario, names, values[:0], n_threads=n_threads, **opts)

    def payload(start: int, count: int) -> dict[str, Any]:
        return {
            "kind": "sweep",
            "controller": controller.to_json(),
            "scenario": scenario.to_json(),
            "names": names,
            "values": values[start : start + count].tolist(),
            "n_threads": n_threads,
            "metrics": opts,
        }

    return _swept(names, values, values.shape[0], progress, executor, shards, work, check, payload)


def sweep_factory(
    factory: Callable[..., _native.Controller],
    scenario: _native.Scenario | None = None,
    axes: Mapping[str, Sequence[float] | npt.ArrayLike]
    | tuple[Sequence[str], npt.ArrayLike]
    | None = None,
    *,
    as_dict: bool = False,
    n_threads: int | None = None,
    progress: bool | _native.Progress = False,
    executor: Executor | None = None,
    shards: int | None = None,
    band: float = 0.02,
    window: float | None = None,
    reaching_eps: float = 0.01,
    t_start: float | None = None,
    t_end: float | None = None,
    disturbance_at: float | None = None,
    recovery_band: float = 0.02,
    cutoff_hz: float | None = None,
    **kw_axes: Sequence[float] | npt.ArrayLike,
) -> MonteCarloResult:
    """One run per point of a grid (or of points ``(names, values)``),
    each with the controller ``factory`` builds for it: ``factory(**row)``
    with the point's parameters as keyword arguments (floats), or
    ``factory(row)`` with one dict when ``as_dict`` (for names that are not
    identifiers, e.g. dotted ones). E.g. ``sweep_factory(lambda omega_s,
    alpha: Prrl2Smc.design(omega_s=omega_s, alpha=alpha), scen,
    omega_s=[100, 160], alpha=[0.3, 0.5])``: a parameter of the design, not
    of the controller's JSON.

    The factory is called here, in this process, for every point first;
    each result must be a controller (``TypeError`` naming the point
    otherwise), and every controller is checked against the scenario (its
    ``dt``, its sensor) before any run. The runs then go, as for
    :func:`sweep`, through the native pool, with the same columns: the
    point's parameters, the metrics, the chattering columns, ``ok``,
    ``diverged``, ``failed_saturated``. With ``executor`` the built
    controllers travel to the workers as JSON (the factory is not called
    there, so it need not pickle). Other arguments as :func:`sweep`."""
    if not callable(factory) or isinstance(factory, _native.Controller):
        raise TypeError(
            "`factory` must be a callable mapping a point's parameters to a controller "
            f"(for one controller use smc.sweep), not {type(factory).__name__}"
        )
    scenario = scenario if scenario is not None else _native.Scenario()
    progress = _check_progress(progress, executor)
    names, values = _points(axes, kw_axes)
    if not as_dict:
        bad = [n for n in names if not n.isidentifier()]
        if bad:
            raise ValueError(
                f"parameter names {bad} cannot be keyword arguments; pass as_dict=True to "
                "call the factory with one dict per point"
            )
    controllers: list[_native.Controller] = []
    for i, row in enumerate(values):
        point = {n: float(v) for n, v in zip(names, row)}
        built = factory(point) if as_dict else factory(**point)
        if not isinstance(built, _native.Controller):
            raise TypeError(
                f"`factory` returned {type(built).__name__} for point {i} ({point}), "
                "not a controller"
            )
        controllers.append(built)
    opts = _metric_opts(
        band, window, reaching_eps, t_start, t_end, disturbance_at, recovery_band, cutoff_hz
    )

    def work(prog: _native.Progress) -> dict[str, Any]:
        return dict(
            _native.sweep_controllers(controllers, scenario, n_threads=n_threads, progress=prog, **opts)
        )

    def check() -> None:
        _native.sweep_controllers(controllers, scenario, n_threads=n_threads, check_only=True, **opts)

    def payload(start: int, count: int) -> dict[str, Any]:
        return {
            "kind": "controllers",
            "controllers": [c.to_json() for c in controllers[start : start + count]],
            "scenario": scenario.to_json(),
            "n_threads": n_threads,
            "metrics": opts,
        }

    return _swept(names, values, len(controllers), progress, executor, shards, work, check, payload)


def draw_scenarios(
    scenario: _native.Scenario | None = None,
    n_runs: int = 1000,
    *,
    da_max: float = 0.0,
    db_max: float = 0.0,
    dc_max: float = 0.0,
    uncertainty: float | Mapping[str, float] | None = None,
    uncertainty_abs: Mapping[str, float] | None = None,
    seed: int = 0,
    start: int = 0,
) -> list[_native.Scenario]:
    """The scenarios of Monte Carlo runs ``start .. start + n_runs``
    exactly as :func:`montecarlo` with the same ``scenario``, spread and
    ``seed`` runs them: the plant drawn, the nominal deviations and the
    sensor and disturbance noise seeded from ``run_seed(seed, i)``. So
    ``simulate(controller, draw_scenarios(...)[k])`` is run ``start + k``
    of the Monte Carlo: its metrics are that row's, bit for bit against
    the scalar path (``engine="scalar"``; the batched engine agrees to
    rounding)."""
    scenario = scenario if scenario is not None else _native.Scenario()
    return list(
        _native.montecarlo_scenarios(
            scenario,
            _check_count("n_runs", n_runs),
            da_max=da_max,
            db_max=db_max,
            dc_max=dc_max,
            **_spread(uncertainty, uncertainty_abs),
            seed=seed,
            start=_check_count("start", start),
        )
    )


def draw_plants(
    scenario: _native.Scenario | _native.Plant | None = None,
    n_runs: int = 1000,
    *,
    da_max: float = 0.0,
    db_max: float = 0.0,
    dc_max: float = 0.0,
    uncertainty: float | Mapping[str, float] | None = None,
    uncertainty_abs: Mapping[str, float] | None = None,
    seed: int = 0,
    start: int = 0,
) -> list[_native.Plant]:
    """The plants the Monte Carlo draws for runs ``start .. start +
    n_runs`` (same arguments as :func:`montecarlo`; ``scenario`` may be a
    plant, taken as ``Scenario(plant=...)``), each a plant object on its
    own: a nominal plant's drawn deviations are folded into its
    coefficients (a ``NominalPlant`` of ``NominalModel(an=..., bn=...,
    cn=...)``, the simulator's numbers bit for bit), so a loop of your own,
    ``simulate(controller, Scenario(plant=p, ...))`` with the rest of the
    scenario as given, runs on exactly the Monte Carlo's plants. The
    sensor and disturbance noise are re-seeded per run too: for a scenario
    with noise, :func:`draw_scenarios` gives the whole run."""
    if isinstance(scenario, _native.Plant):
        scenario = _native.Scenario(plant=scenario)
    scenario = scenario if scenario is not None else _native.Scenario()
    return list(
        _native.montecarlo_plants(
            scenario,
            _check_count("n_runs", n_runs),
            da_max=da_max,
            db_max=db_max,
            dc_max=dc_max,
            **_spread(uncertainty, uncertainty_abs),
            seed=seed,
            start=_check_count("start", start),
        )
    )
