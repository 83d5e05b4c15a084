"""A closed loop run in Python (``Prrl2Smc.step`` and ``Plant.step``)
against ``smc.simulate``, and ``SimulationResult.from_arrays`` of its
record: the paper's nominal plant, the designed PRRL 2-SMC, a load step.

``simulate``'s order of events within sample ``k`` (motor-plant's
``sim`` module docs): the reference and the true output at ``t_k = k dt``
(the output with the disturbance sampled at the end of the previous
sample), the controller step on that measurement (rpm to krpm inside
``step``), a non-finite command replaced by 0, the command clamped to the
actuator limit (the controller's ``u_max`` when the scenario has none)
and told to the controller (``applied``, a no-op without an encoder
observer), then the plant integrated over ``[t_k, t_k + dt]`` in
``substeps`` RK4 substeps with the disturbance sampled at the start,
middle and end of each: ``Plant.step(u, dt, t=t_k, disturbance=...,
substeps=...)``.

The plant's integration is bit for bit ``simulate``'s, and so is the
whole loop (the controller converts rpm to krpm as ``simulate`` does).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

import smc

AMPLITUDE = -40.0
LOAD = smc.StepDisturbance(at=0.25, amplitude=AMPLITUDE)


def scenario() -> smc.Scenario:
    return smc.Scenario(disturbances=[LOAD], duration=0.4)


def run_loop(
    ctrl: smc.Controller,
    sc: smc.Scenario,
    *,
    u_given: npt.NDArray[np.float64] | None = None,
) -> dict[str, Any]:
    """The closed loop of ``simulate`` in Python, for a scenario with an
    ideal sensor and ``y'`` measured (the defaults). With ``u_given`` the
    plant is driven by those commands (the controller is stepped but its
    command replaced), which isolates the plant's integration."""
    plant = sc.plant
    plant.reset()
    ctrl.reset()
    dt, n, substeps = sc.dt, sc.n_samples, sc.substeps
    limit = sc.actuator_limit if sc.actuator_limit is not None else ctrl.u_max
    ref = sc.reference
    dist = sc.disturbances
    names = ("t", "r", "y_true", "y_dot_true", "u", "u_applied", "u_eq", "u_sw")
    names += ("s", "s_dot", "e", "e_dot", "d")
    out: dict[str, list[float]] = {k: [] for k in names}
    status: list[int] = []
    states: list[npt.NDArray[np.float64]] = []
    d_now = float(sum(float(c.eval(0.0)) for c in dist))
    y, y_dot = plant.output(0.0, d_now)
    for k in range(n):
        t = k * dt
        r, r_dot, r_ddot = ref.eval(t)
        o = ctrl.step(r, y, y_dot, r_dot=r_dot, r_ddot=r_ddot)
        u = o.u if math.isfinite(o.u) else 0.0
        u_applied = min(max(u, -limit), limit)
        if u_given is not None:
            u_applied = float(u_given[k])
        for name, v in (
            ("t", t), ("r", r), ("y_true", y), ("y_dot_true", y_dot), ("u", o.u),
            ("u_applied", u_applied), ("u_eq", o.u_eq), ("u_sw", o.u_sw), ("s", o.s),
            ("s_dot", o.s_dot), ("e", o.e), ("e_dot", o.e_dot), ("d", d_now),
        ):
            out[name].append(v)
        status.append(o.status)
        states.append(plant.state)
        y, y_dot = plant.step(u_applied, dt, t=t, disturbance=dist, substeps=substeps)
        d_now = plant.d
    arrays: dict[str, Any] = {k: np.array(v) for k, v in out.items()}
    arrays["status"] = np.array(status, dtype=np.uint8)
    arrays["states"] = np.array(states)
    return arrays


def test_plant_step_samples_the_disturbance_as_simulate_bit_for_bit() -> None:
    sc = scenario()
    res = smc.simulate(smc.Prrl2Smc(), sc)
    loop = run_loop(smc.Prrl2Smc(), sc, u_given=np.asarray(res.u_applied))
    for name in ("y_true", "y_dot_true", "d", "states", "r"):
        assert np.array_equal(loop[name], res[name]), name
    # the load step acts within the run
    assert res.d[0] == 0.0 and res.d[-1] == AMPLITUDE


def test_user_loop_follows_simulate() -> None:
    sc = scenario()
    res = smc.simulate(smc.Prrl2Smc(), sc)
    loop = run_loop(smc.Prrl2Smc(), sc)
    np.testing.assert_allclose(loop["y_true"], res.y_true, rtol=0, atol=1e-9)
    np.testing.assert_allclose(loop["u"], res.u, rtol=0, atol=1e-9)
    assert np.array_equal(loop["d"], res.d)


@pytest.mark.parametrize("float_", ["f64", "f32"])
def test_user_loop_equals_simulate_bit_for_bit(float_: str) -> None:
    """In both precisions: an f32 controller (`with_float`) steps on the
    same numbers in the user's loop as in `simulate`."""
    sc = scenario()
    res = smc.simulate(smc.Prrl2Smc().with_float(float_), sc)
    loop = run_loop(smc.Prrl2Smc().with_float(float_), sc)
    assert np.array_equal(loop["y_true"], res.y_true)
    assert np.array_equal(loop["u"], res.u)


def from_loop(loop: dict[str, Any], sc: smc.Scenario) -> smc.SimulationResult:
    return smc.SimulationResult.from_arrays(
        loop["t"], loop["r"], loop["y_true"], loop["u"],
        **{k: v for k, v in loop.items() if k not in ("t", "r", "y_true", "u")},
        controller=smc.Prrl2Smc(), scenario=sc,
    )


def test_from_arrays_of_the_loop_has_the_simulated_metrics_and_exports(tmp_path: Path) -> None:
    sc = scenario()
    res = smc.simulate(smc.Prrl2Smc(), sc)
    loop = run_loop(smc.Prrl2Smc(), sc)
    mine = from_loop(loop, sc)
    assert mine.names == res.names and mine.n_samples == res.n_samples
    assert mine.dt == res.dt and mine.state_names == res.state_names
    m_sim, m_mine = res.metrics(), mine.metrics()
    assert list(m_mine) == list(smc.METRIC_NAMES) + list(smc.CHATTERING_NAMES) == list(m_sim)
    for name in m_sim:
        a, b = m_sim[name], m_mine[name]
        assert (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-12 * max(1.0, abs(a)), name

    path = mine.to_mcap(tmp_path / "loop.mcap")
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        topics = {ch.topic for ch in reader.get_summary().channels.values()}
        n_plant = sum(1 for _, ch, _ in reader.iter_messages(topics=["/plant"]))
    assert topics == {"/reference", "/controller", "/plant", "/disturbance", "/measurement"}
    assert n_plant == mine.n_samples

    pd = pytest.importorskip("pandas")
    df = mine.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == mine.n_samples

    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    assert isinstance(mine.plot(), Figure)
    assert isinstance(smc.plot_runs({"simulate": res, "loop": mine}), Figure)


def test_from_arrays_of_a_simulated_run_is_that_run() -> None:
    """Every signal given: the same arrays, the same metrics (same code)."""
    sc = scenario()
    res = smc.simulate(smc.Prrl2Smc(), sc)
    sig = dict(res)
    again = smc.SimulationResult.from_arrays(
        sig.pop("t"), sig.pop("r"), sig.pop("y_true"), sig.pop("u"), **sig,
        state_names=res.state_names, controller=res.controller(), scenario=res.scenario(),
    )
    for name in res.names:
        assert np.array_equal(again[name], res[name]), name
        assert again[name].dtype == res[name].dtype, name
    assert again.metrics() == pytest.approx(res.metrics(), nan_ok=True, rel=0, abs=0)
    assert again.scenario().to_json() == res.scenario().to_json()


def test_from_arrays_minimal_fills_and_nan_metrics() -> None:
    """Only the required four: the fills of the docs; every metric is
    there, NaN where it reads what is absent (``s``)."""
    sc = scenario()
    res = smc.simulate(smc.Prrl2Smc(), sc)
    mine = smc.SimulationResult.from_arrays(res.t, res.r, res.y_true, res.u)
    assert mine.names == list(smc.SIGNAL_NAMES)
    assert np.array_equal(mine.u_applied, res.u) and np.array_equal(mine.y_meas, res.y_true)
    assert np.array_equal(mine.e, (res.r - res.y_true) / 1000.0)
    assert np.all(np.isnan(mine.s)) and np.all(np.isnan(mine.d)) and np.all(np.isnan(mine.r_dot))
    assert mine.status.dtype == np.uint8 and not mine.status.any()
    assert mine.states.shape == (res.n_samples, 0) and mine.state_names == []
    assert mine.dt == pytest.approx(sc.dt, rel=1e-12)
    m = mine.metrics()
    assert list(m) == list(smc.METRIC_NAMES) + list(smc.CHATTERING_NAMES)
    assert math.isnan(m["reaching_time"]) and math.isnan(m["rms_s"])
    ref = res.metrics()
    # here u_applied = u (the command never reached the actuator limit)
    assert np.array_equal(res.u, res.u_applied)
    for name in m:
        if name not in ("reaching_time", "rms_s"):
            assert m[name] == ref[name] or (math.isnan(m[name]) and math.isnan(ref[name])), name
    with pytest.raises(ValueError, match="without `controller`"):
        mine.controller()
    with pytest.raises(ValueError, match="without `scenario`"):
        mine.scenario()
    assert "arrays" in repr(mine) and mine.units()["d"] == ""


@pytest.mark.parametrize(
    ("kwargs", "exc", "name"),
    [
        ({"u": np.zeros(9)}, ValueError, "`u`"),
        ({"s": np.zeros(11)}, ValueError, "`s`"),
        ({"t": np.array([0.0, 1.0, math.nan] + [3.0] * 7)}, ValueError, "`t`"),
        ({"t": np.array([0.0, 2.0, 1.0, 3, 4, 5, 6, 7, 8, 9])}, ValueError, "`t`"),
        ({"t": np.zeros(10)}, ValueError, "`t`"),
        ({"t": np.zeros(0)}, ValueError, "`t`"),
        ({"r": np.zeros((10, 2))}, ValueError, "`r`"),
        ({"y_true": "fast"}, TypeError, "`y_true`"),
        ({"u": np.array(["a"] * 10)}, TypeError, "`u`"),
        ({"status": np.full(10, 0.5)}, ValueError, "`status`"),
        ({"status": np.full(10, 256)}, ValueError, "`status`"),
        ({"states": np.zeros((9, 2))}, ValueError, "`states`"),
        ({"states": np.zeros((10, 2, 1))}, ValueError, "`states`"),
        ({"states": np.zeros((10, 2)), "state_names": ["a"]}, ValueError, "`state_names`"),
        ({"dt": 0.0}, ValueError, "`dt`"),
    ],
)
def test_from_arrays_errors_name_the_parameter(kwargs: dict[str, Any], exc: type[Exception], name: str) -> None:
    args: dict[str, Any] = {"t": np.arange(10) * 1e-4, "r": np.ones(10), "y_true": np.zeros(10), "u": np.zeros(10)}
    args.update(kwargs)
    with pytest.raises(exc, match=name):
        smc.SimulationResult.from_arrays(**args)


def test_plant_step_disturbance_arguments() -> None:
    p = smc.NominalPlant()
    with pytest.raises(ValueError, match="`t`"):
        p.step(1.0, 1e-4, disturbance=LOAD)
    with pytest.raises(ValueError, match="`t`"):
        p.step(1.0, 1e-4, t=math.nan, disturbance=LOAD)
    with pytest.raises(ValueError, match="`d`"):
        p.step(1.0, 1e-4, t=0.0, d=1.0, disturbance=LOAD)
    with pytest.raises(TypeError, match="`disturbance`"):
        p.step(1.0, 1e-4, t=0.0, disturbance=3.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="`disturbance`"):
        p.step(1.0, 1e-4, t=0.0, disturbance=[LOAD, 3.0])  # type: ignore[list-item]
    # one disturbance or a one-element sequence: the same steps
    a, b = smc.NominalPlant(), smc.NominalPlant()
    for k in range(3000):
        ya = a.step(2.0, 1e-4, t=k * 1e-4, disturbance=LOAD, substeps=2)
        yb = b.step(2.0, 1e-4, t=k * 1e-4, disturbance=[LOAD], substeps=2)
        assert ya == yb
    assert a.d == AMPLITUDE
    a.reset()
    assert a.d == 0.0
