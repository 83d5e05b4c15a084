"""The result object: arrays, named access, pandas, plot."""

from __future__ import annotations

import numpy as np
import pytest

import smc


@pytest.fixture(scope="module")
def res() -> smc.SimulationResult:
    return smc.simulate(smc.Eker2Smc(switching=smc.Sign()), smc.Scenario(duration=0.05))


def test_arrays_and_named_access(res: smc.SimulationResult) -> None:
    assert res.names[0] == "t" and res.names == list(smc.SIGNAL_NAMES)
    assert res["u"] is res.u and res.u.dtype == np.float64 and res.status.dtype == np.uint8
    assert res.t.shape == (500,) and res.states.shape == (500, 2)
    np.testing.assert_allclose(res.t, np.arange(500) * 1e-4)
    assert not res.u.flags.writeable
    with pytest.raises(KeyError, match="no signal"):
        res["nope"]
    with pytest.raises(AttributeError):
        res.nope  # noqa: B018
    assert set(res) == set(smc.SIGNAL_NAMES) and len(res) == len(smc.SIGNAL_NAMES)
    assert "u" in dir(res)
    assert isinstance(res.controller(), smc.Eker2Smc) and res.scenario().duration == 0.05


def test_to_pandas(res: smc.SimulationResult) -> None:
    df = res.to_pandas()
    assert df.index.name == "t" and df.shape[0] == 500
    np.testing.assert_array_equal(df["u"].to_numpy(), res.u)
    assert [c for c in df.columns if c.startswith("state:")] == [f"state:{n}" for n in res.state_names]


def test_plot_draws_the_command_as_steps(res: smc.SimulationResult) -> None:
    fig = res.plot(signals=("y_true", "u", "u_eq"))
    axes = fig.get_axes()
    assert len(axes) == 3
    speed_lines = axes[0].get_lines()
    assert [ln.get_drawstyle() for ln in speed_lines] == ["default", "default"]  # r and y
    (u_line,) = axes[1].get_lines()
    assert u_line.get_drawstyle() == "steps-post"
    np.testing.assert_array_equal(u_line.get_ydata(), res.u)
    assert axes[2].get_lines()[0].get_drawstyle() == "steps-post"
    with pytest.raises(ValueError, match="signals"):
        res.plot(signals=("states",))


def test_native_signals_are_shared_read_only_views_of_the_run() -> None:
    """The run's buffers are moved into numpy once: every ``signals()``
    call returns the same read-only arrays, ``states`` is a C-ordered
    (samples x states) view, and writing needs an explicit copy."""
    from smc import _native

    run = _native.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.02))
    a, b = run.signals(), run.signals()
    assert list(a) == list(smc.SIGNAL_NAMES)
    assert all(a[k] is b[k] for k in a)
    for k, v in a.items():
        assert not v.flags.writeable, k
        assert len(v) == len(run) == 200, k
    assert a["states"].shape == (200, 2) and a["states"].flags.c_contiguous
    with pytest.raises(ValueError, match="read-only"):
        a["u"][0] = 0.0
    u0 = float(a["u"][0])
    c = a["u"].copy()
    c[0] = u0 + 1.0
    assert a["u"][0] == u0 and run.signals()["u"][0] == u0
    # the metrics read the same arrays: equal to the ones of the result
    m = run.metrics()
    assert m["final_speed"] == a["y_true"][-1]
    assert m["max_abs_u"] == np.abs(a["u"]).max()


def test_plot_into_given_axes_and_overlay_runs() -> None:
    from matplotlib.figure import Figure

    a = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.05))
    b = smc.simulate(smc.Eker2Smc(), smc.Scenario(duration=0.05))
    fig = Figure()
    axes = fig.subplots(2, 1)
    got = a.plot(ax=list(axes), label="A")
    assert got is fig
    b.plot(ax=list(axes), label="B", reference=False)
    assert len(axes[0].lines) == 3 and len(axes[1].lines) == 2  # r once, two runs
    one = Figure().subplots()
    a.plot(signals=("u",), ax=one)
    assert one.get_ylabel() == "u [V]"
    with pytest.raises(ValueError, match="ax"):
        a.plot(ax=one)  # two signals, one axes
    over = smc.plot_runs({"PRRL": a, "Eker": b}, signals=("y_true", "u", "d", "s"))
    labels = [ax.get_ylabel() for ax in over.axes]
    assert labels == ["y_true [rpm]", "u [V]", "d [krpm/s^2]", "s [krpm-based]"]
    assert over.axes[-1].get_xlabel() == "t [s]"
    with pytest.raises(TypeError, match="runs"):
        smc.plot_runs([1, 2])


def test_record_only_some_signals_bit_for_bit() -> None:
    """`record`: only the signals asked for (and `t`), each equal bit for
    bit to a full run's; metrics work when their inputs are recorded and
    say which are missing otherwise; to_mcap needs everything."""
    sc = smc.Scenario(duration=0.05)
    full = smc.simulate(smc.Prrl2Smc(), sc)
    part = smc.simulate(smc.Prrl2Smc(), sc, record=["y_true", "u", "states"])
    assert part.names == ["t", "y_true", "u", "states"]
    for name in part.names:
        np.testing.assert_array_equal(part[name], full[name])
    assert part.n_samples == full.n_samples
    with pytest.raises(KeyError, match="the signals are t, y_true, u, states"):
        part["s"]
    with pytest.raises(ValueError, match="metrics need"):
        part.metrics()
    enough = smc.simulate(smc.Prrl2Smc(), sc, record=["r", "y_true", "u", "u_applied", "s"])
    assert enough.metrics() == pytest.approx(full.metrics(), nan_ok=True)
    with pytest.raises(ValueError, match="record"):
        part.to_mcap("never-written.mcap")
    with pytest.raises(ValueError, match="record"):
        smc.simulate(smc.Prrl2Smc(), sc, record=["speed"])
    with pytest.raises(TypeError, match="record"):
        smc.simulate(smc.Prrl2Smc(), sc, record="u")
    assert smc.simulate(smc.Prrl2Smc(), sc, record=[]).names == ["t"]
