"""Parameter studies in Rust on all cores: a sweep of one controller's
parameters by name (:func:`sweep`, points from :func:`grid`), and a sweep
of controllers a factory makes (:func:`sweep_factory`). They run as the
Monte Carlo does (:mod:`smc.batch`): every run a pure function of its
index, in the native pool or in shards on an executor."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from typing import Any

import numpy as np
import numpy.typing as npt

from smc import _native
from smc.batch import _check_progress, _dispatch, _metric_opts
from smc.mc_results import MonteCarloResult

__all__ = ["grid", "sweep", "sweep_factory"]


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


def _integral_names(
    axes: object, kw_axes: Mapping[str, Sequence[float] | npt.ArrayLike]
) -> set[str]:
    """The names of the axes given as integers (Python or numpy ints), or
    every name when points ``(names, values)`` are integers."""
    def integral(v: object) -> bool:
        return np.asarray(v).dtype.kind in "iu"

    if isinstance(axes, tuple) and len(axes) == 2:
        names = [axes[0]] if isinstance(axes[0], str) else list(axes[0])
        return {str(n) for n in names} if integral(axes[1]) else set()
    merged = dict(axes) if isinstance(axes, Mapping) else {}
    merged.update(kw_axes)
    return {str(k) for k, v in merged.items() if integral(v)}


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
    if not axes and not kw_axes:
        raise ValueError(
            "`axes`: a sweep needs at least one axis (a mapping `axes`, keyword axes such "
            "as k=[10, 20], or points `(names, values)`)"
        )
    return grid(axes, **kw_axes)  # type: ignore[arg-type]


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
    with the point's parameters as keyword arguments, or ``factory(row)``
    with one dict when ``as_dict`` (for names that are not identifiers,
    e.g. dotted ones). A parameter is a float, or an ``int`` where its axis
    is given as integers (all the points when they are). E.g.
    ``sweep_factory(lambda bandwidth, cpr: Design(Fopdt(), dmax=5.0,
    bandwidth=bandwidth, encoder_cpr=cpr).prrl(), scen, bandwidth=[100.0,
    160.0], cpr=[1024, 4096])``: inputs of the design, not fields of the
    controller's JSON.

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
    integral = _integral_names(axes, kw_axes)
    if not as_dict:
        bad = [n for n in names if not n.isidentifier()]
        if bad:
            raise ValueError(
                f"parameter names {bad} cannot be keyword arguments; pass as_dict=True to "
                "call the factory with one dict per point"
            )
    controllers: list[_native.Controller] = []
    for i, row in enumerate(values):
        point = {n: int(v) if n in integral else float(v) for n, v in zip(names, row)}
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
