"""The cost of a reaching law written in Python (``smc.CallableRate``)
against the same law as a formula and the shipped power rate: ``smc.simulate``
of the paper's 2-SMC with the adaptive power rate
``k |s|^(0.5 + 0.4 tanh(|s|/phi)) sign(s) + q s``, 1 s at 10 kHz, best of 5
calls each, in ns per closed-loop step (the plant's RK4 step included).

    .venv/bin/python benches/callable_law.py
"""

from __future__ import annotations

import math
import time

import smc


def adaptive(s: float) -> float:
    a = 0.5 + 0.4 * math.tanh(abs(s) / 0.5)
    return 20.0 * abs(s) ** a * math.copysign(1.0, s) * (s != 0.0) + 1.0 * s


def per_step(law: object, scenario: smc.Scenario, repeats: int = 5) -> float:
    ctrl = smc.Reaching2Smc(reaching=law)
    smc.simulate(ctrl, scenario)
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        smc.simulate(ctrl, scenario)
        best = min(best, time.perf_counter() - t0)
    return best / scenario.n_samples * 1e9


def main() -> None:
    sc = smc.Scenario(duration=1.0)
    laws = [
        ("Python callable, adaptive power rate", adaptive),
        ("Python callable, q s", lambda s: 5.0 * s),
        ("FormulaRate, adaptive power rate",
         smc.FormulaRate("k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s", k=20.0, phi=0.5, q=1.0)),
        ("PowerRate(20, 0.5), shipped", smc.PowerRate(20.0, 0.5)),
    ]
    print("| law | ns per step |")
    print("| --- | ---: |")
    for label, law in laws:
        print(f"| {label} | {per_step(law, sc):.0f} |")


if __name__ == "__main__":
    main()
