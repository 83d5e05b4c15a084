"""The designed numbers quoted in docstrings are the design's.

Every default of the controllers and laws comes from one place, the design
(``smc_core::Design::paper()``, read by ``smc_core::spec::defaults``); the
docstrings show its numbers for the reader. This test reads each quoted
number back and compares it, to the precision shown, with
``smc.paper_design()`` and with what the constructors actually build, so a
change of the design that leaves a docstring behind fails here."""

from __future__ import annotations

import inspect
import re

import pytest

import smc

DESIGN = smc.paper_design()

# (object, pattern whose group 1 is the number quoted, the design's value)
QUOTED = [
    *[
        (smc.Prrl2Smc, rf"\b{name} ([0-9.e-]+)[,)]", DESIGN[name])
        for name in ("kp", "ki", "kd", "beta", "lambda1", "ks", "omega", "k", "alpha", "dt", "u_max")
    ],
    (smc.Eker2Smc, r"`Tanh\(omega=([0-9.]+)\)`", DESIGN["omega"]),
    (smc.Reaching2Smc, r"`Tanh\(omega=([0-9.]+)\)`", DESIGN["omega"]),
    (smc.Smc, r"`lc` \(1/s, default ([0-9.]+)\)", DESIGN["lambda"]),
    (smc.Smc, r"`k_sw` \(V, default ([0-9.]+)\)", DESIGN["ks"]),
    (smc.Smc, r"`Saturation\(phi=([0-9.]+)\)`", DESIGN["phi"]),
    (smc.SuperTwisting, r"`lc` 1/s \(default ([0-9.]+)\)", DESIGN["lambda"]),
    (smc.SuperTwisting, r"omega_s`: ([0-9.]+) and", DESIGN["k1"]),
    (smc.SuperTwisting, r"and ([0-9.]+)\)", DESIGN["k2"]),
    (smc.PowerRate, r"`k = ([0-9.]+)`", DESIGN["k"]),
    (smc.PowerRate, r"`alpha = ([0-9.]+)`", DESIGN["alpha"]),
]


def _shown(text: str) -> float:
    """Half a unit of the last digit shown."""
    mantissa = text.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(text.lower().split("e")[1]) if "e" in text.lower() else 0
    return 0.5 * 10.0 ** (exponent - decimals)


@pytest.mark.parametrize(("obj", "pattern", "value"), QUOTED, ids=[f"{o.__name__}:{p}" for o, p, _ in QUOTED])
def test_quoted_numbers_are_the_designs(obj: type, pattern: str, value: float) -> None:
    doc = " ".join((obj.__doc__ or "").split())
    m = re.search(pattern, doc)
    assert m, f"{obj.__name__}: no {pattern!r} in its docstring"
    text = m.group(1).rstrip(".")
    assert abs(float(text) - value) <= _shown(text) * (1 + 1e-12), (obj.__name__, text, value)


def test_constructors_build_the_designs_defaults() -> None:
    c = smc.Prrl2Smc().to_dict()
    ctrl = c["controller"]
    for name in ("lambda1", "ks", "omega", "k", "alpha"):
        assert ctrl[name] == DESIGN[name], name
    assert (c["dt"], c["u_max"]) == (DESIGN["dt"], DESIGN["u_max"])
    # the scenario's sample period is the design's (its actuator limit is
    # off by default in Python: the controller's own u_max applies)
    assert smc.Scenario().dt == DESIGN["dt"]
    with_dt = (smc.Scenario, smc.LinearSurface, smc.PidSurface, smc.FilteredDifference, smc.Levant)
    for cls in (*with_dt, smc.TrackingObserver, smc.ModelObserver):
        assert inspect.signature(cls).parameters["dt"].default == DESIGN["dt"], cls
    smc_ = smc.Smc().to_dict()["controller"]
    assert (smc_["lc"], smc_["k_sw"], smc_["switching"]["phi"]) == (DESIGN["lambda"], DESIGN["ks"], DESIGN["phi"])
    st = smc.SuperTwisting().to_dict()["controller"]
    assert (st["lc"], st["k1"], st["k2"]) == (DESIGN["lambda"], DESIGN["k1"], DESIGN["k2"])
