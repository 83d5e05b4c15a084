"""Monte Carlo runs in Rust on all cores, and the machinery the parameter
studies (:mod:`smc.studies`) share with them: the progress bar, the
helper thread, the shards and the executors.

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
import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from typing import Any

import numpy as np
import numpy.typing as npt

from smc import _native
from smc.mc_results import MonteCarloResult

__all__ = [
    "montecarlo",
    "draw_plants",
    "draw_scenarios",
    "run_shard",
]

_POLL_S = 0.05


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
      units), each in place of a fraction for every parameter (a
      parameter in both dicts raises ``ValueError``);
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
    if shards is not None:
        # checked with or without an executor: a bad value is a mistake either way
        _check_shards(shards)
    if executor is None:
        return _run_in_thread(work, n, progress, desc)
    executor = _check_executor(executor)
    check()
    ranges = _shard_ranges(n, _default_shards(executor) if shards is None else _check_shards(shards))
    payloads = [json.dumps(payload(start, count)) for start, count in ranges]
    return _run_on_executor(executor, payloads, [c for _, c in ranges], progress is True, desc)


def _check_shards(shards: object) -> int:
    k = _check_count("shards", shards)
    if k < 1:
        raise ValueError("`shards` must be at least 1")
    return k


def _default_shards(executor: Executor) -> int:
    workers = getattr(executor, "_max_workers", None)
    return 4 * int(workers) if isinstance(workers, int) and workers > 0 else 8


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
