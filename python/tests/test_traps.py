"""Traps of a design for another motor: each case is a wrong input or a
wrong number that must be refused or computed right."""

from __future__ import annotations

import copy
import inspect
import math
import pickle
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import smc

# -- exact JSON round trips ---------------------------------------------------


def _awkward_floats(n: int, seed: int = 12) -> list[float]:
    rng = np.random.default_rng(seed)
    # many decimal digits, every binade near the gains' magnitudes
    return [float(x) for x in rng.uniform(0.5, 60.0, n)]


def test_controller_json_and_pickle_round_trip_bit_for_bit() -> None:
    for k in _awkward_floats(300):
        c = smc.Prrl2Smc(k=k, lambda1=k * 3.1, beta=k + 100.0)
        for back in (smc.Controller.from_json(c.to_json()), pickle.loads(pickle.dumps(c))):
            d0, d1 = c.to_dict(), back.to_dict()
            a, b = d0["controller"], d1["controller"]
            for name in ("k", "lambda1"):
                assert math.isclose(a[name], b[name], rel_tol=0.0, abs_tol=0.0), (name, a[name], b[name])
            assert a["surface"]["beta"] == b["surface"]["beta"]


def test_a_copy_keeps_the_state_a_pickle_starts_at_rest() -> None:
    c = smc.Prrl2Smc()
    for k in range(50):
        c.step(1000.0, 10.0 * k, 100.0)
    copies = [copy.copy(c), copy.deepcopy(c)]
    rebuilt = pickle.loads(pickle.dumps(c))
    fresh = smc.Prrl2Smc()
    want = c.step(1000.0, 600.0, 100.0)
    for d in copies:
        assert type(d) is smc.Prrl2Smc and d is not c
        assert repr(d.step(1000.0, 600.0, 100.0)) == repr(want)
    assert repr(rebuilt.step(1000.0, 600.0, 100.0)) == repr(fresh.step(1000.0, 600.0, 100.0))
    # the copy's state is its own
    c.step(1000.0, 0.0, 0.0)
    assert repr(copies[0].step(1000.0, 700.0, 0.0)) == repr(copies[1].step(1000.0, 700.0, 0.0))

    f = smc.FopdtPlant(h=5e-5)
    for _ in range(400):  # past the dead time of 9 ms
        f.step(6.0, 5e-5)
    g = copy.deepcopy(f)
    assert repr(g) == repr(f) == "FopdtPlant(k=0.822, t=0.1418, td=0.009, h=5e-5)"
    assert g.step(6.0, 5e-5) == f.step(6.0, 5e-5) != (0.0, 0.0)
    assert repr(smc.FopdtPlant()) == "FopdtPlant(k=0.822, t=0.1418, td=0.009)"

    obs = smc.TrackingObserver(4096, dt=1e-3)
    for k in range(30):
        obs.update(k * 7)
    twin = copy.deepcopy(obs)
    assert twin.update(30 * 7) == obs.update(30 * 7) != (0.0, 0.0, 0.0)

    model = smc.Fopdt(0.5, 0.004, 0.05)
    assert pickle.loads(pickle.dumps(model)) == model == copy.deepcopy(model)


def test_a_repr_is_a_call_that_builds_the_object_again() -> None:
    objects = [
        smc.Exponential(1.0, 5.0),
        smc.ConstantRate(5.0, smc.Tanh(1.0)),
        smc.NominalPlant(),
        smc.NominalPlant(model=smc.NominalModel(100.0, 2000.0, 3000.0)),
        smc.NominalPlant(model=smc.NominalModel.from_fopdt(0.8, 0.01, 0.1)),
        smc.DrivePlant(jl=1e-5),
        smc.FopdtPlant(h=5e-5),
        smc.FormulaRate("k*s", k=2.0),
        smc.Sensor(noise_rms=1.0, encoder_cpr=4096),
        smc.TrackingObserver(4096, dt=1e-3),
        smc.ModelObserver(2048, counter_bits=16),
    ]
    for obj in objects:
        text = repr(obj)
        back = eval(text, vars(smc))
        assert type(back) is type(obj) and repr(back) == text, text
        assert back.to_json() == obj.to_json(), text
    assert repr(smc.TrackingObserver(4096, dt=1e-3)).endswith("dt=0.001)")


def test_noise_at_a_time_does_not_depend_on_the_order_of_the_times() -> None:
    noise = smc.NoiseDisturbance(rms=1e-3, bandwidth=200.0, seed=3)
    t = np.linspace(0.0, 2.0, 4001)
    ascending = noise.eval(t)
    np.testing.assert_array_equal(noise.eval(t[::-1]), ascending[::-1])
    shuffled = np.random.default_rng(1).permutation(t.size)
    np.testing.assert_array_equal(noise.eval(t[shuffled]), ascending[shuffled])
    assert all(noise.eval(float(t[i])) == ascending[i] for i in (0, 1, 2000, 4000))


def test_executor_shards_equal_a_local_run_bit_for_bit() -> None:
    # gains with full 17-digit mantissas travel to the shards as JSON
    k, lam, ks = _awkward_floats(3, seed=5)
    ctrl = smc.Prrl2Smc(k=k, lambda1=lam * 2.0, ks=ks / 20.0)
    scen = smc.Scenario(duration=0.05, sensor=smc.Sensor(noise_rms=3.0))
    opts = dict(da_max=5.0, db_max=50.0, dc_max=60.0, seed=3)
    local = smc.montecarlo(ctrl, scen, 16, **opts)  # type: ignore[arg-type]
    with ThreadPoolExecutor(2) as ex:
        remote = smc.montecarlo(ctrl, scen, 16, executor=ex, shards=5, **opts)  # type: ignore[arg-type]
    for name in local:
        a, b = np.asarray(local[name]), np.asarray(remote[name])
        if a.dtype.kind == "f":
            assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name
        else:
            assert np.array_equal(a, b), name


# -- disturbance_recovery: relative band like settling_time, NaN not raise ---


def _load_step(a: float = 50.0, td: float = 0.3, tau: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, 2.0, 1e-4)
    y = np.where(t < td, 1500.0, 1500.0 - a * np.exp(-(t - td) / tau))
    return t, y


def test_recovery_band_is_relative_to_the_reference_like_settling_time() -> None:
    t, y = _load_step()
    rec = smc.disturbance_recovery(t, y, 1500.0, 0.3)  # default 2 % of 1500 rpm = 30 rpm
    assert rec["band_rpm"] == pytest.approx(30.0)
    assert rec["recovery_time"] == pytest.approx(0.05 * math.log(50.0 / 30.0), abs=1e-4)
    rel = smc.disturbance_recovery(t, y, 1500.0, 0.3, 0.01)
    absolute = smc.disturbance_recovery(t, y, 1500.0, 0.3, band_rpm=15.0)
    assert rel["recovery_time"] == absolute["recovery_time"]
    with pytest.raises(ValueError, match="band_rpm"):
        smc.disturbance_recovery(t, y - 1500.0, 0.0, 0.3)


def test_recovery_is_nan_when_never_back_in_the_band() -> None:
    t = np.arange(0.0, 1.0, 1e-3)
    y = np.where(t < 0.5, 1500.0, 1400.0)  # a 100 rpm offset that stays
    rec = smc.disturbance_recovery(t, y, 1500.0, 0.5)
    assert math.isnan(rec["recovery_time"])
    assert rec["peak_deviation"] == pytest.approx(100.0)
    with pytest.raises(ValueError, match="band"):
        smc.disturbance_recovery(t, y, 1500.0, 0.5, -0.1)


# -- Progress honoured or refused ---------------------------------------------


def test_montecarlo_honours_a_progress_object() -> None:
    scen = smc.Scenario(duration=0.02)
    prog = smc.Progress()
    smc.montecarlo(smc.Prrl2Smc(), scen, 12, progress=prog, n_threads=1)
    assert prog.done == 12
    prog2 = smc.Progress()
    smc.sweep(smc.Prrl2Smc(), scen, progress=prog2, k=[10.0, 20.0, 30.0])
    assert prog2.done == 3


def test_progress_object_cancels_from_another_thread() -> None:
    prog = smc.Progress()
    timer = threading.Timer(0.3, prog.cancel)
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=0.5), 200_000, progress=prog, n_threads=1)
    timer.join()
    assert time.monotonic() - t0 < 30.0
    assert 0 < prog.done < 200_000


def test_bad_progress_is_refused_naming_it() -> None:
    with pytest.raises(TypeError, match="progress"):
        smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=0.01), 2, progress="yes")  # type: ignore[arg-type]
    with ThreadPoolExecutor(1) as ex, pytest.raises(TypeError, match="progress"):
        smc.montecarlo(smc.Prrl2Smc(), smc.Scenario(duration=0.01), 2, progress=smc.Progress(), executor=ex)


# -- signatures show their defaults ------------------------------------------


def test_no_signature_shows_an_ellipsis_default() -> None:
    bad = []
    for name in smc.__all__:
        obj = getattr(smc, name)
        if not callable(obj):
            continue
        try:
            sig = inspect.signature(obj)
        except (TypeError, ValueError):
            continue
        for p in sig.parameters.values():
            if p.default is Ellipsis:
                bad.append(f"{name}({p.name}=...)")
    assert not bad, bad
    assert inspect.signature(smc.Scenario).parameters["actuator_limit"].default is None


def test_public_and_native_batch_options_agree() -> None:
    for public, native in ((smc.montecarlo, smc._native.montecarlo), (smc.sweep, smc._native.sweep)):
        pub = inspect.signature(public).parameters
        nat = inspect.signature(native).parameters
        for name in ("band", "window", "reaching_eps", "da_max", "db_max", "dc_max", "n_threads"):
            if name in nat:
                assert name in pub, name
                assert pub[name].default == nat[name].default, name


# -- units: the 1000x mistakes -----------------------------------------------


def test_scenario_input_limit_follows_the_controller() -> None:
    ctrl = smc.Prrl2Smc(model=smc.NominalModel.from_fopdt(0.125, 0.004, 0.06), u_max=24.0)
    res = smc.simulate(ctrl, smc.Scenario(
        plant=smc.NominalPlant(smc.NominalModel.from_fopdt(0.125, 0.004, 0.06)),
        reference=smc.StepReference(0.0, 2500.0), duration=0.3,
    ))
    assert np.max(np.abs(res.u_applied)) > 12.5  # the 24 V controller gets its 24 V
    assert np.array_equal(res.u, res.u_applied)
    limited = smc.simulate(ctrl, smc.Scenario(
        plant=smc.NominalPlant(smc.NominalModel.from_fopdt(0.125, 0.004, 0.06)),
        reference=smc.StepReference(0.0, 2500.0), duration=0.3, actuator_limit=12.0,
    ))
    assert np.max(np.abs(limited.u_applied)) <= 12.0


@pytest.mark.parametrize(
    "make",
    [
        lambda: smc.PidZn(k=125.0, td=0.004, t=0.06),
        lambda: smc.Fopdt(k=125.0, td=0.004, t=0.06),
        lambda: smc.NominalModel.from_fopdt(125.0, 0.004, 0.06),
        lambda: smc.FopdtPlant(k=125.0, td=0.004, t=0.06),
    ],
)
def test_a_gain_in_rpm_per_volt_warns_naming_the_unit(make: object) -> None:
    with pytest.warns(UserWarning, match=r"krpm/V.*0\.125"):
        make()  # type: ignore[operator]


def test_a_transfer_function_in_rpm_read_as_krpm_warns() -> None:
    num, den = [125.0 / (0.004 * 0.06)], [1.0, (0.004 + 0.06) / (0.004 * 0.06), 1.0 / (0.004 * 0.06)]
    with pytest.warns(UserWarning, match="speed_unit='rpm'"):
        smc.model_from_coefficients(num, den)
    m = smc.model_from_coefficients(num, den, speed_unit="rpm")
    assert m.dc_gain() == pytest.approx(0.125)
