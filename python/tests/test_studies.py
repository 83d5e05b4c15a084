"""Studies over any parameter: dotted sweep names, sweeps over built
controllers, the chattering columns of the Monte Carlo and sweeps, and the
Monte Carlo's drawn plants on their own."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import smc

SCEN = smc.Scenario(duration=0.2)
STEADY = ["steady_total_variation", "steady_chattering_index", "steady_std_u"]


def reaching_double_power() -> smc.Controller:
    return smc.Reaching2Smc(reaching=smc.DoublePower(k1=10.0, alpha1=1.5, k2=5.0, alpha2=0.5))


# -- dotted names -------------------------------------------------------------


def test_dotted_names_reach_nested_fields() -> None:
    ctrl = reaching_double_power()
    assert '"k2"' in ctrl.to_json()
    res = smc.sweep(ctrl, SCEN, {"reaching.k2": [2.0, 8.0], "surface.beta": [120.0, 160.0]})
    assert res.n_runs == 4
    np.testing.assert_array_equal(res["reaching.k2"], [2.0, 2.0, 8.0, 8.0])
    assert res["ok"].all()
    # each point equals a run of the controller built with that value
    import json

    spec = json.loads(ctrl.to_json())
    spec["controller"]["reaching"]["k2"] = 8.0
    spec["controller"]["surface"]["beta"] = 120.0
    one = smc.simulate(smc.Controller.from_json(json.dumps(spec)), SCEN).metrics()
    assert res["settling_time"][2] == one["settling_time"]
    assert res["iae"][2] == one["iae"]


def test_switching_and_estimator_fields() -> None:
    res = smc.sweep(smc.Eker2Smc(), SCEN, {"switching.omega": [1.0, 3.0]})
    assert res["ok"].all() and res["iae"][0] != res["iae"][1]
    speed_only = smc.Scenario(duration=0.2, measure_y_dot=False)
    res = smc.sweep(smc.Prrl2Smc(), speed_only, {"estimator.tau": [5e-4, 2e-3]})
    assert res["ok"].all() and res["iae"][0] != res["iae"][1]


def test_plain_names_and_keywords_unchanged() -> None:
    a = smc.sweep(smc.Prrl2Smc(), SCEN, k=[10.0, 20.0], beta=[160.0])
    b = smc.sweep(smc.Prrl2Smc(), SCEN, {"k": [10.0, 20.0], "surface.beta": [160.0]})
    for name in smc.METRIC_NAMES:
        np.testing.assert_array_equal(a[name], b[name])
    # mapping and keywords together, the mapping's axes first
    names, values = smc.grid({"reaching.k2": [1.0, 2.0]}, k=[10.0, 20.0, 30.0])
    assert names == ["reaching.k2", "k"] and values.shape == (6, 2)
    assert smc.grid(k=[1.0, 2.0])[0] == ["k"]


def test_points_instead_of_a_grid() -> None:
    pts = (["k", "alpha"], [[10.0, 0.3], [20.0, 0.7]])
    res = smc.sweep(smc.Prrl2Smc(), SCEN, pts)
    assert res.n_runs == 2
    np.testing.assert_array_equal(res["alpha"], [0.3, 0.7])


def test_unknown_name_lists_the_valid_ones() -> None:
    with pytest.raises(ValueError) as e:
        smc.sweep(reaching_double_power(), SCEN, k2=[1.0])
    msg = str(e.value)
    assert "`k2` is not a numeric parameter of this controller; valid names:" in msg
    for name in ("lambda1", "u_max", "kp", "reaching.k2", "reaching.alpha1", "estimator.tau"):
        assert name in msg
    assert "reaching.kind" not in msg and "dt" not in msg.split("valid names:")[1].split(", ")


@pytest.mark.parametrize(
    ("name", "what"),
    [
        ("bumpless", "a boolean"),
        ("reaching.kind", "a kind"),
        ("surface", "a group of parameters"),
        ("estimator.kind", "a kind"),
        ("kind", "a kind"),
    ],
)
def test_non_numeric_fields_refused(name: str, what: str) -> None:
    with pytest.raises(ValueError, match="cannot be swept") as e:
        smc.sweep(reaching_double_power(), SCEN, {name: [1.0]})
    assert what in str(e.value) and "valid names:" in str(e.value)


def test_dt_and_twice_refused() -> None:
    with pytest.raises(ValueError, match="`dt` cannot be swept"):
        smc.sweep(smc.Prrl2Smc(), SCEN, {"dt": [1e-4]})
    with pytest.raises(ValueError, match="twice"):
        smc.grid({"k": [1.0]}, k=[2.0])


def test_two_names_of_one_field_refused() -> None:
    for a, b in [("kp", "surface.kp"), ("k", "controller.k")]:
        with pytest.raises(ValueError, match=f"`{a}` and `{b}` are the same parameter"):
            smc.sweep(smc.Prrl2Smc(), SCEN, {a: [1.0], b: [80.0]})


def test_model_coefficients_sweep_on_the_paper_model() -> None:
    paper = smc.NominalModel.paper()
    res = smc.sweep(smc.Prrl2Smc(), SCEN, {"model.an": [100.0, paper.an]})
    explicit = smc.Prrl2Smc(model=smc.NominalModel(an=100.0, bn=paper.bn, cn=paper.cn))
    assert res["iae"][0] == smc.simulate(explicit, SCEN).metrics()["iae"]
    # the paper's own coefficients: the paper's controller, bit for bit
    assert res["iae"][1] == smc.simulate(smc.Prrl2Smc(), SCEN).metrics()["iae"]


def test_names_validated_before_any_run_with_an_executor() -> None:
    with ThreadPoolExecutor(2) as ex, pytest.raises(ValueError, match="valid names"):
        smc.sweep(smc.Prrl2Smc(), SCEN, {"reaching.k9": [1.0, 2.0]}, executor=ex)


def test_dotted_sweep_on_an_executor_equals_local() -> None:
    axes = {"reaching.k2": [2.0, 8.0], "reaching.k1": [10.0, 20.0]}
    ctrl = smc.Reaching2Smc(reaching=smc.DoublePower(k1=10.0, alpha1=1.5, k2=5.0, alpha2=0.5))
    local = smc.sweep(ctrl, SCEN, axes)
    with ThreadPoolExecutor(2) as ex:
        sharded = smc.sweep(ctrl, SCEN, axes, executor=ex, shards=3)
    for name in ("iae", *STEADY):
        np.testing.assert_array_equal(local[name], sharded[name])


# -- factory ------------------------------------------------------------------


def test_factory_equals_the_sweep() -> None:
    by_name = smc.sweep(smc.Prrl2Smc(), SCEN, k=[10.0, 20.0], alpha=[0.3, 0.7])
    built = smc.sweep_factory(
        lambda k, alpha: smc.Prrl2Smc(k=k, alpha=alpha), SCEN, k=[10.0, 20.0], alpha=[0.3, 0.7]
    )
    for name in (*smc.METRIC_NAMES, *STEADY, "k", "alpha"):
        np.testing.assert_array_equal(by_name[name], built[name])


def test_factory_with_a_dict_and_dotted_names() -> None:
    def make(p: dict[str, float]) -> smc.Controller:
        return smc.Reaching2Smc(reaching=smc.DoublePower(k1=10.0, alpha1=1.5, k2=p["reaching.k2"], alpha2=0.5))

    res = smc.sweep_factory(make, SCEN, {"reaching.k2": [2.0, 8.0]}, as_dict=True)
    ref = smc.sweep(reaching_double_power(), SCEN, {"reaching.k2": [2.0, 8.0]})
    np.testing.assert_array_equal(res["iae"], ref["iae"])
    with pytest.raises(ValueError, match="as_dict"):
        smc.sweep_factory(make, SCEN, {"reaching.k2": [2.0]})


def test_factory_gets_ints_for_an_axis_of_integers() -> None:
    seen: list[tuple[type, type]] = []

    def make(bandwidth: float, cpr: int) -> smc.Controller:
        seen.append((type(bandwidth), type(cpr)))
        design = smc.Design(smc.Fopdt(), dmax=5.0, bandwidth=bandwidth, encoder_cpr=cpr)
        return design.prrl()

    with pytest.warns(UserWarning, match="does not hold"):
        res = smc.sweep_factory(make, SCEN, bandwidth=[100.0, 160.0], cpr=[1024, 4096])
    assert seen == [(float, int)] * 4
    assert list(res["cpr"]) == [1024, 4096, 1024, 4096]


def test_factory_checked_before_any_run() -> None:
    calls: list[float] = []

    def bad(k: float) -> object:
        calls.append(k)
        return smc.Prrl2Smc(k=k) if k < 30 else "not a controller"

    with pytest.raises(TypeError, match=r"point 1 .* not a controller"):
        smc.sweep_factory(bad, SCEN, k=[10.0, 40.0])  # type: ignore[arg-type]
    assert calls == [10.0, 40.0]
    # a controller of another dt: refused, naming its index, before any run
    prog = smc.Progress()
    with pytest.raises(ValueError, match=r"`controllers\[1\]`.*dt"):
        smc.sweep_factory(
            lambda k: smc.Prrl2Smc(k=k, dt=1e-4 if k < 30 else 2e-4),
            SCEN,
            k=[10.0, 40.0],
            progress=prog,
        )
    assert prog.done == 0
    with pytest.raises(TypeError, match="callable"):
        smc.sweep_factory(smc.Prrl2Smc(), SCEN, k=[1.0])  # type: ignore[arg-type]


def test_factory_on_an_executor() -> None:
    make = lambda k: smc.Prrl2Smc(k=k)  # noqa: E731 - a lambda need not pickle
    local = smc.sweep_factory(make, SCEN, k=[10.0, 20.0, 30.0])
    with ThreadPoolExecutor(2) as ex:
        sharded = smc.sweep_factory(make, SCEN, k=[10.0, 20.0, 30.0], executor=ex, shards=2)
    for name in ("iae", "settling_time", *STEADY):
        np.testing.assert_array_equal(local[name], sharded[name])


# -- chattering columns -------------------------------------------------------


def _offline(run: smc.SimulationResult, window: float | None = None) -> dict[str, float]:
    t, u = np.asarray(run["t"]), np.asarray(run["u"])
    w = window if window is not None else 0.1 * (t[-1] - t[0])
    sel = t >= t[-1] - w
    uw, tw = u[sel], t[sel]
    tv = float(np.sum(np.abs(np.diff(uw))))
    return {
        "steady_total_variation": tv,
        "steady_chattering_index": tv / (tw[-1] - tw[0]),
        "steady_std_u": float(np.std(uw)),
    }


@pytest.mark.parametrize("engine", ["scalar", "batched"])
def test_chattering_columns_equal_the_recorded_runs(engine: str) -> None:
    scen = smc.Scenario(duration=0.2)
    ctrl = smc.Eker2Smc(switching=smc.Sign())
    res = smc.montecarlo(ctrl, scen, 6, uncertainty=0.2, seed=5, engine=engine)
    assert list(smc.MC_CHATTERING_NAMES[:3]) == STEADY
    assert "steady_rms_above_cutoff" not in res
    scens = smc.draw_scenarios(scen, 6, uncertainty=0.2, seed=5)
    for i, s in enumerate(scens):
        want = _offline(smc.simulate(ctrl, s))
        for name, v in want.items():
            assert res[name][i] == pytest.approx(v, rel=1e-9), name


def test_chattering_rms_above_cutoff_takes_the_scalar_path() -> None:
    res = smc.montecarlo(smc.Prrl2Smc(), SCEN, 4, uncertainty=0.2, seed=1, cutoff_hz=50.0)
    assert np.isfinite(res["steady_rms_above_cutoff"]).all()
    run = smc.simulate(smc.Prrl2Smc(), smc.draw_scenarios(SCEN, 1, uncertainty=0.2, seed=1)[0])
    t, u = np.asarray(run["t"]), np.asarray(run["u"])
    sel = t >= t[-1] - 0.1 * t[-1]
    want = smc.chattering_metrics(t[sel], u[sel], window_fraction=1.0, cutoff_hz=50.0)
    assert res["steady_rms_above_cutoff"][0] == pytest.approx(want["rms_above_cutoff"], rel=1e-12)
    with pytest.raises(ValueError, match="cutoff_hz"):
        smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, cutoff_hz=50.0, engine="batched")
    with pytest.raises(ValueError, match="Nyquist"):
        smc.montecarlo(smc.Prrl2Smc(), SCEN, 2, cutoff_hz=6000.0)
    with pytest.raises(ValueError, match="cutoff_hz"):
        smc.sweep(smc.Prrl2Smc(), SCEN, k=[1.0], cutoff_hz=-1.0)


def test_chattering_in_sweeps_and_summary() -> None:
    res = smc.sweep(smc.Prrl2Smc(), SCEN, k=[10.0, 20.0], window=0.05)
    run = smc.simulate(smc.Prrl2Smc(k=20.0), SCEN)
    for name, v in _offline(run, window=0.05).items():
        assert res[name][1] == pytest.approx(v, rel=1e-12)
    text = str(smc.montecarlo(smc.Prrl2Smc(), SCEN, 4, uncertainty=0.1).summary())
    for name in STEADY:
        assert f"| {name} |" in text
    assert "| steady_chattering_index | V/s |" in text


# -- drawn plants -------------------------------------------------------------


@pytest.mark.parametrize(
    "spread",
    [{"uncertainty": 0.2}, {"da_max": 5.0, "db_max": 50.0, "dc_max": 100.0}, {"uncertainty": {"cn": 0.3}}],
)
def test_drawn_plants_are_the_monte_carlos(spread: dict[str, object]) -> None:
    ctrl = smc.Prrl2Smc()
    res = smc.montecarlo(ctrl, SCEN, 5, seed=9, engine="scalar", **spread)  # type: ignore[arg-type]
    plants = smc.draw_plants(SCEN, 3, seed=9, start=2, **spread)  # type: ignore[arg-type]
    assert len(plants) == 3 and all(isinstance(p, smc.NominalPlant) for p in plants)
    for k, p in enumerate(plants):
        m = smc.simulate(ctrl, smc.Scenario(duration=0.2, plant=p)).metrics()
        for name in smc.METRIC_NAMES:
            a, b = res[name][2 + k], m[name]
            assert a == b or (np.isnan(a) and np.isnan(b)), name


def test_drawn_scenarios_carry_the_noise() -> None:
    noisy = smc.Scenario(duration=0.2, sensor=smc.Sensor(noise_rms=2.0))
    ctrl = smc.Prrl2Smc()
    res = smc.montecarlo(ctrl, noisy, 3, uncertainty=0.1, seed=4)
    for k, s in enumerate(smc.draw_scenarios(noisy, 3, uncertainty=0.1, seed=4)):
        m = smc.simulate(ctrl, s).metrics()
        assert res["iae"][k] == m["iae"]
        assert res["steady_std_u"][k] == pytest.approx(_offline(smc.simulate(ctrl, s))["steady_std_u"], rel=1e-12)


def test_draw_plants_of_a_plant_and_bad_arguments() -> None:
    fopdt = smc.FopdtPlant(k=1.0, td=0.01, t=0.1)
    ps = smc.draw_plants(fopdt, 2, uncertainty=0.1, seed=1)
    assert all(isinstance(p, smc.FopdtPlant) for p in ps) and ps[0].to_json() != ps[1].to_json()
    with pytest.raises(TypeError, match="n_runs"):
        smc.draw_plants(SCEN, 1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="nominal"):
        smc.draw_plants(fopdt, 2, da_max=1.0)
