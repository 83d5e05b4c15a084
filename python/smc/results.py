"""The result of a closed-loop simulation: time-indexed numpy arrays with
named access, metrics, and export to pandas, MCAP and matplotlib.

Units: time in s; references and speeds in rpm (``r``, ``y_true``,
``y_meas``), their derivatives in rpm/s and rpm/s^2; the commands ``u``,
``u_applied``, ``u_eq``, ``u_sw`` in V; the controller's own breakdown
``s``, ``s_dot``, ``e`` (krpm), ``e_dot`` (krpm/s) in model units, as the
controller saw them; ``status`` the bit set of ``smc_core::Status``;
``d`` the disturbance in the plant's unit; ``states`` (samples x states)
in plant units (see ``state_names``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

import numpy as np
import numpy.typing as npt

from smc import _native

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["SimulationResult", "plot_runs", "simulate"]


_V = TypeVar("_V")


def _recorded(value: _V | None, what: str) -> _V:
    """``value``, the run's record of ``what``; ``ValueError`` when the run
    has none (a result built from arrays without it, or a run of a
    controller whose law is a Python callable, which has no plain data)."""
    if value is None:
        raise ValueError(
            f"this result has no `{what}`: it was built from arrays without `{what}`, or its "
            "controller's law is a Python callable (CallableRate), which has no plain-data form"
        )
    return value


class _Named(Mapping[str, _V]):
    """A read-only mapping from names; a missing name is a ``KeyError``
    that lists the names there are (``_KIND`` says what an entry is
    called)."""

    __slots__ = ("_items",)
    #: What an entry is called in the error messages.
    _KIND: ClassVar[str] = "entry"

    def __init__(self, items: Mapping[str, _V]) -> None:
        self._items = items

    def __getitem__(self, name: str) -> _V:
        try:
            return self._items[name]
        except KeyError:
            raise KeyError(f"no {self._KIND} {name!r}; the {self._KIND}s are {', '.join(self._items)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)


class _Arrays(_Named[npt.NDArray[Any]]):
    """The result mapping shared by ``SimulationResult`` (its signals) and
    ``smc.MonteCarloResult`` (its columns): read-only, from names to numpy
    arrays, each also an attribute; a missing name is a ``KeyError`` (an
    ``AttributeError`` as an attribute) that lists the names there are."""

    __slots__ = ()
    #: What a missing attribute is said not to be.
    _ATTRIBUTE: ClassVar[str] = "entry"

    def __getattr__(self, name: str) -> npt.NDArray[Any]:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._items[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no {self._ATTRIBUTE} {name!r}") from None

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._items))


class SimulationResult(_Arrays):
    """A recorded closed-loop run: simulated (``smc.simulate``) or built
    from arrays (:meth:`from_arrays`: a bench log, a loop of one's own).

    Signals are numpy arrays of one entry per controller sample, ``t``
    first (see ``names``); access them as ``res["u"]`` or ``res.u``. The
    object is a read-only mapping from signal names to arrays.
    """

    __slots__ = ("_run",)
    _KIND = "signal"
    _ATTRIBUTE = "signal or attribute"

    def __init__(self, run: _native.Run) -> None:
        if not isinstance(run, _native.Run):
            raise TypeError(f"`run` must be an smc._native.Run, not {type(run).__name__}")
        self._run = run
        signals = run.signals()
        for a in signals.values():
            a.setflags(write=False)
        super().__init__(signals)

    @classmethod
    def from_arrays(
        cls,
        t: npt.ArrayLike,
        r: npt.ArrayLike,
        y_true: npt.ArrayLike,
        u: npt.ArrayLike,
        *,
        r_dot: npt.ArrayLike | None = None,
        r_ddot: npt.ArrayLike | None = None,
        y_dot_true: npt.ArrayLike | None = None,
        y_meas: npt.ArrayLike | None = None,
        y_dot_meas: npt.ArrayLike | None = None,
        u_applied: npt.ArrayLike | None = None,
        u_eq: npt.ArrayLike | None = None,
        u_sw: npt.ArrayLike | None = None,
        s: npt.ArrayLike | None = None,
        s_dot: npt.ArrayLike | None = None,
        e: npt.ArrayLike | None = None,
        e_dot: npt.ArrayLike | None = None,
        status: npt.ArrayLike | None = None,
        d: npt.ArrayLike | None = None,
        states: npt.ArrayLike | None = None,
        state_names: Sequence[str] | None = None,
        dt: float | None = None,
        controller: _native.Controller | None = None,
        scenario: _native.Scenario | None = None,
    ) -> SimulationResult:
        """A result built from arrays (a bench log, a run of one's own loop)
        with everything a simulated one has: ``metrics()``, ``plot()``,
        ``to_pandas()``, ``to_mcap()`` and :func:`plot_runs`. The run is
        built in Rust as a motor-plant run, so the metrics and the MCAP log
        are the same code as a simulation's.

        ``t`` (s, finite, strictly increasing), ``r`` (rpm), ``y_true``
        (rpm) and ``u`` (V) are required; any other signal of
        ``SIGNAL_NAMES`` may be given by name (1-D, one value per sample,
        the units of the module docs). Those not given are filled:
        ``y_meas = y_true``, ``y_dot_meas = y_dot_true``,
        ``u_applied = u``, ``e = (r - y_meas) / 1000`` and
        ``e_dot = (r_dot - y_dot_meas) / 1000`` (krpm, krpm/s, as the
        controllers define them), ``status`` 0, NaN for the rest (``r_dot``,
        ``r_ddot``, ``y_dot_true``, ``u_eq``, ``u_sw``, ``s``, ``s_dot``,
        ``d``). ``metrics()`` returns every metric, NaN where one is
        undefined: without ``s`` the reaching time and ``rms_s`` are NaN.
        ``states`` (samples x states, plant units) defaults to no column;
        ``state_names`` to the names of ``scenario``'s plant when their
        number matches, else ``x0``, ``x1``, ...; ``dt`` (s) to
        ``scenario.dt``, else the mean spacing of ``t``. ``controller`` and
        ``scenario`` record what produced the run, when known: then
        ``controller()`` and ``scenario()`` return them and the MCAP log's
        metadata holds them.

        Raises ``ValueError`` naming the parameter for a signal whose
        length differs from ``t``'s, a ``t`` that is not finite or not
        strictly increasing, an array of the wrong number of dimensions, a
        ``status`` outside the bit sets [0, 255], a ``dt`` that is not
        positive; ``TypeError`` naming it for what is not an array of
        numbers.
        """
        return cls(
            _native.Run.from_arrays(
                t,
                r,
                y_true,
                u,
                r_dot=r_dot,
                r_ddot=r_ddot,
                y_dot_true=y_dot_true,
                y_meas=y_meas,
                y_dot_meas=y_dot_meas,
                u_applied=u_applied,
                u_eq=u_eq,
                u_sw=u_sw,
                s=s,
                s_dot=s_dot,
                e=e,
                e_dot=e_dot,
                status=status,
                d=d,
                states=states,
                state_names=None if state_names is None else list(state_names),
                dt=dt,
                controller=controller,
                scenario=scenario,
            )
        )

    def __repr__(self) -> str:
        n = self.n_samples
        return (
            f"SimulationResult({self._label()}, {n} samples, dt={self.dt} s, "
            f"signals={list(self._items)})"
        )

    def _label(self) -> str:
        """The controller's label, ``"arrays"`` for a result built from
        arrays without a controller."""
        c = self._run.controller()
        return "arrays" if c is None else c.label

    # -- metadata ----------------------------------------------------------
    @property
    def names(self) -> list[str]:
        """The signal names, time ``t`` first."""
        return list(self._items)

    @property
    def n_samples(self) -> int:
        """Number of recorded samples."""
        return len(self._run)

    @property
    def dt(self) -> float:
        """Controller sample period, s."""
        return self._run.dt

    @property
    def state_names(self) -> list[str]:
        """Names (with units) of the columns of ``states``."""
        return self._run.state_names

    @property
    def diverged_at(self) -> float | None:
        """Time (s) of the first sample whose speed left the physical range
        (``|y| <= 1e7 rpm``, or not finite), if the run diverged; the run
        stops there and ``simulate`` warned."""
        return self._run.diverged_at

    @property
    def native(self) -> _native.Run:
        """The native run."""
        return self._run

    def controller(self) -> _native.Controller:
        """A fresh controller of the setup that produced the run.

        Raises ``ValueError`` for a result built from arrays without
        ``controller``."""
        return _recorded(self._run.controller(), "controller")

    def scenario(self) -> _native.Scenario:
        """The scenario that was simulated.

        Raises ``ValueError`` for a result built from arrays without
        ``scenario``."""
        return _recorded(self._run.scenario(), "scenario")

    # -- analysis and export ---------------------------------------------
    def metrics(
        self,
        *,
        band: float = 0.02,
        window: float | None = None,
        reaching_eps: float = 0.01,
        chattering_window: float = 0.4,
        cutoff_hz: float = 50.0,
        detrend: str = "mean",
    ) -> dict[str, float]:
        """Step-response and effort metrics, computed in Rust by motor-plant.

        ``rise_time`` (s, 10-90 %), ``settling_time`` (s, into ``band`` of
        the step), ``overshoot`` (%), ``steady_state_error`` (rpm, mean of
        ``r - y`` over the last ``window`` s, default the last 10 %), the
        error integrals ``iae`` (rpm s), ``ise`` (rpm^2 s), ``itae``
        (rpm s^2) of ``r - y_true``, ``total_variation`` of ``u`` (V),
        ``control_energy`` of ``u_applied`` (V^2 s), ``reaching_time`` of
        ``|s| <= reaching_eps`` (s), ``max_abs_u`` (V), ``final_speed``
        (rpm). The step runs from the first true speed to the last
        reference value. A metric that does not apply is NaN. Each of the
        ten from ``rise_time`` to ``reaching_time`` is what the function of
        its name gives on the run's arrays (``smc.overshoot(y_true,
        y_true[0], r[-1])``, ``smc.iae(t, r - y_true)``, ...), NaN where
        that function raises and for a diverged run.

        The chattering metrics (``CHATTERING_NAMES``) over the last
        ``chattering_window`` of the run (fraction, default 0.4):
        ``chattering_index`` (total variation of ``u`` per second, V/s),
        ``rms_above_cutoff`` (RMS of ``u`` above ``cutoff_hz``, V),
        ``chattering_frequency`` (dominant frequency of ``u``, Hz),
        ``std_u`` (V) and ``rms_s`` (RMS of ``s``). ``detrend`` is what the
        spectral two remove first: ``"mean"`` (default) or ``"linear"`` (the
        least-squares line, so that a slow drift is not counted as content
        at every harmonic of the window; ``smc.chattering_metrics``).
        """
        return self._run.metrics(
            band=band,
            window=window,
            reaching_eps=reaching_eps,
            chattering_window=chattering_window,
            cutoff_hz=cutoff_hz,
            detrend=detrend,
        )

    def to_pandas(self) -> pd.DataFrame:
        """The signals as a DataFrame indexed by time ``t`` (s), one column
        per signal and one ``state:<name>`` column per plant state.
        Requires pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the env
            raise ImportError("to_pandas() needs pandas: pip install 'smc[pandas]'") from e
        cols: dict[str, npt.NDArray[Any]] = {
            k: v for k, v in self._items.items() if k not in ("t", "states")
        }
        states = self._items["states"]
        for j, name in enumerate(self.state_names):
            cols[f"state:{name}"] = states[:, j]
        return pd.DataFrame(cols, index=pd.Index(self._items["t"], name="t"))

    def to_mcap(self, path: str | os.PathLike[str]) -> str:
        """Writes the run as an MCAP file with motor-plant's Rust writer
        (topics ``/reference``, ``/controller``, ``/plant``,
        ``/disturbance``, ``/measurement``; JSON messages with JSON
        schemas; zstd chunks; written atomically). Returns the path.

        Raises ``TypeError`` naming ``path`` unless it is a ``str`` or an
        ``os.PathLike`` of ``str``."""
        try:
            name = os.fspath(path)
        except TypeError:
            raise TypeError(
                f"parameter `path`: expected a str or os.PathLike, got {type(path).__name__}"
            ) from None
        if not isinstance(name, str):
            raise TypeError(f"parameter `path`: expected a str path, got {type(name).__name__}")
        return self._run.to_mcap(name)

    def plot(
        self,
        *,
        signals: tuple[str, ...] = ("y_true", "u"),
        figsize: tuple[float, float] | None = None,
        ax: Any = None,
        label: str | None = None,
        reference: bool = True,
    ) -> Figure:
        """Plots the speed against the reference and the command, sharing
        the time axis, and returns the matplotlib figure. Commands (``u``,
        ``u_applied``, ``u_eq``, ``u_sw``) are drawn as steps
        (``drawstyle="steps-post"``): the controller holds them over each
        sample, and steps show chattering honestly. Every axis is labelled
        with its unit. Requires matplotlib.

        ``ax``: draw into existing axes instead of a new figure, one
        ``Axes`` per signal (a single ``Axes`` for one signal); the
        figure returned is theirs. Call it again with the same axes to
        overlay runs (``label`` names this run in the legend, default the
        controller's label; ``reference=False`` skips redrawing ``r``), or
        use :func:`plot_runs`."""
        try:
            from matplotlib.figure import Figure
        except ImportError as e:  # pragma: no cover - depends on the env
            raise ImportError("plot() needs matplotlib: pip install 'smc[plot]'") from e
        for s in signals:
            if s not in self._items or s == "states":
                raise ValueError(f"`signals`: no 1-D signal {s!r}")
        if ax is None:
            fig = Figure(figsize=figsize or (7.0, 2.2 * len(signals)))
            axes = list(fig.subplots(len(signals), 1, sharex=True, squeeze=False)[:, 0])
            own = True
        else:
            axes = list(ax) if isinstance(ax, (list, tuple, np.ndarray)) else [ax]
            if len(axes) != len(signals) or not all(hasattr(a, "plot") for a in axes):
                raise ValueError(
                    f"`ax` must be one matplotlib Axes per signal ({len(signals)}), got {len(axes)}"
                )
            fig = axes[0].figure
            own = False
        t = self._items["t"]
        name_of_run = label if label is not None else self._label()
        steps = {"u", "u_applied", "u_eq", "u_sw", "status"}
        units = self.units()
        for a, name in zip(axes, signals):
            if reference and name in ("y_true", "y_meas"):
                a.plot(t, self._items["r"], color="0.5", lw=1.0, ls="--", label="r")
            a.plot(
                t,
                self._items[name],
                drawstyle="steps-post" if name in steps else "default",
                lw=1.0,
                label=f"{name} ({name_of_run})",
            )
            unit = units.get(name)
            a.set_ylabel(f"{name} [{unit}]" if unit else name)
            a.grid(True, alpha=0.3)
            a.legend(loc="best", fontsize="small")
        axes[-1].set_xlabel("t [s]")
        if own:
            fig.tight_layout()
        return fig

    def units(self) -> dict[str, str]:
        """The unit of every 1-D signal (``d`` in the plant's disturbance
        unit: krpm/s^2 for the nominal plant, krpm/s for the FOPDT, N m of
        load torque for the drive; empty for a result built from arrays
        without ``scenario``)."""
        sc = self._run.scenario()
        plant = "" if sc is None else type(sc.plant).__name__
        d_unit = {"NominalPlant": "krpm/s^2", "FopdtPlant": "krpm/s", "DrivePlant": "N m"}.get(plant, "")
        # the units of motor-plant's signal table, in the order of SIGNAL_NAMES
        units = dict(zip(_native.SIGNAL_NAMES, _native._SIGNAL_UNITS, strict=True))
        del units["states"]
        units["d"] = d_unit
        return units


def plot_runs(
    runs: Any,
    *,
    signals: tuple[str, ...] = ("y_true", "u"),
    labels: Any = None,
    figsize: tuple[float, float] | None = None,
) -> Figure:
    """Overlays several runs (a sequence of :class:`SimulationResult`, or a
    mapping label -> result) on shared axes, one per signal, with units on
    every axis; the reference is drawn once. Returns the figure."""
    try:
        from matplotlib.figure import Figure
    except ImportError as e:  # pragma: no cover - depends on the env
        raise ImportError("plot_runs() needs matplotlib: pip install 'smc[plot]'") from e
    if isinstance(runs, Mapping):
        labels, runs = list(runs.keys()), list(runs.values())
    runs = list(runs)
    if not runs or not all(isinstance(r, SimulationResult) for r in runs):
        raise TypeError("`runs` must be a non-empty sequence (or mapping) of SimulationResult")
    if labels is None:
        labels = [None] * len(runs)
    labels = list(labels)
    if len(labels) != len(runs):
        raise ValueError(f"`labels` has {len(labels)} entries for {len(runs)} runs")
    fig = Figure(figsize=figsize or (7.0, 2.2 * len(signals)))
    axes = list(fig.subplots(len(signals), 1, sharex=True, squeeze=False)[:, 0])
    for i, (res, lab) in enumerate(zip(runs, labels)):
        res.plot(signals=signals, ax=axes, label=lab, reference=(i == 0))
    fig.tight_layout()
    return fig


def simulate(
    controller: _native.Controller | None = None,
    scenario: _native.Scenario | None = None,
    *,
    record: Sequence[str] | None = None,
) -> SimulationResult:
    """Runs the closed loop in Rust (motor-plant's ``simulate``, the GIL
    released) and returns a :class:`SimulationResult`.

    ``controller`` defaults to ``Prrl2Smc()`` (the paper's controller with
    the designed gains) and ``scenario`` to ``Scenario()`` (the paper's
    0 -> 1000 rpm step on the nominal model, 0.5 s at 10 kHz). The
    controller object is not stepped: a fresh one is built from its setup,
    exactly as the Rust crates build it.

    ``record`` (names of ``SIGNAL_NAMES``; default all) records only those
    signals and the time ``t``, bit for bit as a full run does: less memory
    and a little less time per sample. ``metrics()`` needs ``r``,
    ``y_true``, ``u``, ``u_applied`` and ``s``; ``to_mcap`` every signal.
    """
    if record is not None:
        if isinstance(record, str):
            raise TypeError("`record` must be a sequence of signal names, not a string")
        record = list(record)
    return SimulationResult(_native.simulate(controller, scenario, record=record))
