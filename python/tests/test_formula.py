"""Laws written as formulas: `FormulaRate` and `FormulaSwitching` are
compiled in Rust, checked when made, round-trip through JSON and pickling,
and run in `simulate`, the Monte Carlo (both engines), sweeps by their
parameters' names, executors and the firmware export."""

from __future__ import annotations

import json
import pickle
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import smc

ADAPTIVE = "k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s"
SCEN = smc.Scenario(duration=0.2)


def adaptive(**over: float) -> smc.FormulaRate:
    params = {"k": 20.0, "phi": 0.5, "q": 1.0, **over}
    return smc.FormulaRate(ADAPTIVE, **params)


def test_rate_is_the_formula() -> None:
    law = adaptive()
    s = np.linspace(-3.0, 3.0, 601)
    a = 0.5 + 0.4 * np.tanh(np.abs(s) / 0.5)
    want = 20.0 * np.abs(s) ** a * np.sign(s) + 1.0 * s
    np.testing.assert_allclose(law.rate(s), want, rtol=1e-14, atol=0.0)
    assert law(0.0) == 0.0
    assert law.expr == ADAPTIVE
    assert law.params == {"k": 20.0, "phi": 0.5, "q": 1.0}
    # the dict form and the keywords are one law
    assert smc.FormulaRate(ADAPTIVE, params={"k": 20.0, "phi": 0.5}, q=1.0) == law


def test_json_pickle_and_repr_round_trip() -> None:
    law = adaptive()
    back = smc.ReachingLaw.from_json(law.to_json())
    assert type(back) is smc.FormulaRate and back == law
    assert pickle.loads(pickle.dumps(law)) == law
    assert eval(repr(law), vars(smc)) == law
    assert json.loads(law.to_json())["params"] == {"k": 20.0, "phi": 0.5, "q": 1.0}
    ctrl = smc.Reaching2Smc(reaching=law)
    assert smc.Controller.from_json(ctrl.to_json()).to_json() == ctrl.to_json()


@pytest.mark.parametrize(
    ("expr", "params", "match"),
    [
        ("k*abs(s)^a", {"k": 1.0}, r"unknown name `a`; the variable is `s` and the parameters are k"),
        ("k*absx(s)", {"k": 1.0}, r"unknown function `absx`"),
        ("k*s", {"k": 1.0, "q": 2.0}, r"parameter `q` does not occur in it"),
        ("-k*s", {"k": 1.0}, r"the wrong sign at ±1e-9"),
        ("s + 1", {}, r"not 0 at 0"),
        ("s*exp(s^2)", {}, r"not finite at ±1e2"),
        ("s > 0", {}, r"comparisons, conditionals"),
        ("2*(s", {}, r"formula `2\*\(s`: not a formula"),
        ("k", {"k": 1.0}, r"does not depend on its variable"),
        ("s*k", {"1k": 1.0}, r"formula parameter `1k`: a name is an identifier"),
        ("s*k", {"k": float("nan")}, r"formula parameter `k`: must be finite"),
        ("s*k", {"k": "two"}, r"formula parameter `k` must be a number"),
        ("s" + "+s" * 100, {}, r"too long"),
    ],
)
def test_refusals_name_the_formula(expr: str, params: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        smc.FormulaRate(expr, **params)  # type: ignore[arg-type]


def test_refusals_of_the_form() -> None:
    with pytest.raises(ValueError, match="given twice"):
        smc.FormulaRate("k*s", params={"k": 1.0}, k=2.0)
    with pytest.raises(ValueError, match="the variable is `x`"):
        smc.FormulaSwitching("tanh(s)")
    with pytest.raises(ValueError, match=r"outside \[-1, 1\]"):
        smc.FormulaSwitching("2*tanh(x)")
    with pytest.raises(ValueError, match="discretisation"):
        smc.Reaching2Smc(reaching=adaptive(), discretisation="implicit")
    bad = '{"kind": "formula_rate", "expr": "k*s", "params": {}}'
    with pytest.raises(ValueError, match="formula"):
        smc.ReachingLaw.from_json(bad)


def test_a_formula_of_a_shipped_law_runs_as_it() -> None:
    shipped = smc.Reaching2Smc(reaching=smc.PowerRate(k=20.0, alpha=0.3))
    formula = smc.Reaching2Smc(reaching=smc.FormulaRate("k*(sign(s)*abs(s)^alpha)", k=20.0, alpha=0.3))
    a, b = smc.simulate(shipped, SCEN), smc.simulate(formula, SCEN)
    np.testing.assert_array_equal(a.u, b.u)
    np.testing.assert_array_equal(a.y_true, b.y_true)
    w = smc.FormulaSwitching("x/(abs(x) + delta)", delta=0.2)
    a = smc.simulate(smc.Eker2Smc(switching=smc.Smooth(0.2)), SCEN)
    b = smc.simulate(smc.Eker2Smc(switching=w), SCEN)
    np.testing.assert_array_equal(a.u, b.u)


def test_user_loop_equals_simulate() -> None:
    ctrl = smc.Reaching2Smc(reaching=adaptive())
    res = smc.simulate(ctrl, smc.Scenario(duration=0.05))
    ctrl.reset()
    plant = smc.NominalPlant()
    y = y_dot = 0.0
    for k in range(len(res.t)):
        out = ctrl.step(1000.0, y, y_dot)
        assert out.u == res.u[k]
        y, y_dot = plant.step(out.u, 1e-4)


def test_monte_carlo_both_engines_agree() -> None:
    ctrl = smc.Reaching2Smc(reaching=adaptive())
    batched = smc.montecarlo(ctrl, SCEN, 40, uncertainty=0.2, seed=3, engine="batched")
    scalar = smc.montecarlo(ctrl, SCEN, 40, uncertainty=0.2, seed=3, engine="scalar")
    for name in ("settling_time", "iae", "total_variation", "steady_std_u"):
        np.testing.assert_allclose(batched[name], scalar[name], rtol=1e-9)
    assert np.all(np.isfinite(batched["iae"]))


def test_sweep_by_a_formula_parameter_on_an_executor() -> None:
    ctrl = smc.Reaching2Smc(reaching=adaptive())
    axes = {"reaching.k": [10.0, 30.0], "reaching.phi": [0.2, 1.0]}
    local = smc.sweep(ctrl, SCEN, axes)
    with ThreadPoolExecutor(2) as ex:
        sharded = smc.sweep(ctrl, SCEN, axes, executor=ex, shards=2)
    np.testing.assert_array_equal(local["iae"], sharded["iae"])
    # a point equals the controller built with its values
    one = smc.simulate(smc.Reaching2Smc(reaching=adaptive(k=30.0, phi=0.2)), SCEN).metrics()
    i = next(j for j in range(4) if local["reaching.k"][j] == 30.0 and local["reaching.phi"][j] == 0.2)
    assert local["iae"][i] == pytest.approx(one["iae"], rel=1e-12)
    with pytest.raises(ValueError, match=r"valid names: .*reaching\.k, reaching\.phi, reaching\.q"):
        smc.sweep(ctrl, SCEN, {"reaching.kk": [1.0]})


# -- sums of laws -------------------------------------------------------------


def test_a_sum_of_laws_is_their_sum() -> None:
    parts = [smc.PowerRate(20.0, 0.5), smc.Exponential(2.0, 5.0), smc.DoublePower(2.0, 1.5, 3.0, 0.3)]
    law = smc.ReachingLaw.sum(*parts, q=0.7)
    assert isinstance(law, smc.FormulaRate)
    assert law.params == {"k_1": 20.0, "eps_2": 2.0, "q_2": 5.0, "k1_3": 2.0, "alpha1_3": 1.5,
                          "k2_3": 3.0, "alpha2_3": 0.3, "q": 0.7}
    s = np.concatenate([-np.logspace(-6, 3, 50), [0.0], np.logspace(-6, 3, 50)])
    want = ((parts[0].rate(s) + parts[1].rate(s)) + parts[2].rate(s)) + 0.7 * s
    np.testing.assert_array_equal(law.rate(s), want)
    # `+` is the sum without a linear term; a sum runs as any law
    two = parts[0] + parts[1]
    np.testing.assert_array_equal(two.rate(s), parts[0].rate(s) + parts[1].rate(s))
    res = smc.sweep(smc.Reaching2Smc(reaching=law), SCEN, {"reaching.k_1": [10.0, 20.0], "reaching.q": [0.0, 2.0]})
    assert np.all(np.isfinite(res["iae"]))


def test_a_sum_with_tanh_agrees_to_rounding_and_refusals() -> None:
    tanh = smc.ConstantRate(2.0, smc.Tanh(0.3))
    law = tanh + smc.PowerRate(20.0, 0.6)
    s = np.linspace(-3.0, 3.0, 301)
    np.testing.assert_allclose(law.rate(s), tanh.rate(s) + smc.PowerRate(20.0, 0.6).rate(s), rtol=1e-14)
    linear = smc.ReachingLaw.sum(q=3.0)
    assert linear.rate(2.0) == 6.0 and linear.expr == "q*s"
    with pytest.raises(ValueError, match="`reaching`"):
        smc.ReachingLaw.sum(smc.ConstantRate(1.0, smc.FormulaSwitching("tanh(x)")))
    with pytest.raises(ValueError, match="`formula`"):
        smc.ReachingLaw.sum(smc.FormulaRate("q*s", q=2.0), q=1.0)
    with pytest.raises(ValueError, match="`q` must be finite"):
        smc.ReachingLaw.sum(tanh, q=float("inf"))
