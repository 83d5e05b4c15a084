"""Your own motor, from a step log to firmware: identify, design, verify,
export.

The README's own motor: 24 V, 125 rpm/V, 4 ms dead time, 60 ms time
constant. Its step log (1 kHz, 5 rpm of noise, 20 ms idle before a 24 V
step) is made here from a simulated FOPDT and written as CSV, then read
back as a user would read theirs. Then:

1. identify the FOPDT from the raw log, input signal included;
2. design every controller for it from requirements only (10 kHz, 24 V,
   +-20 % parameter uncertainty at 1200 rpm plus a load worth 2.9 V; the
   bandwidth is the fastest every condition allows) and print the gain
   table and every condition;
3. simulate a 0 -> 1200 rpm step and a load step on the motor (FOPDT with
   its true dead time);
4. run a Monte Carlo over +-20 % of k, Td and T and print its summary;
5. write a figure, an MCAP log and the firmware snippet.

Run: python examples/own_motor.py [--out DIR] [--runs N]
Units: speeds in rpm, voltages in V, times in s; the design's gains are in
the controllers' model units (krpm); see docs/UNITS.md.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys

import numpy as np

import smc

TRUTH = smc.Fopdt(k=0.125, td=0.004, t=0.06)  # 125 rpm/V = 0.125 krpm/V
U_MAX = 24.0  # V
SPEED = 1200.0  # rpm, the operating point
LOAD_V = 2.9  # V: the load costs 2.9 V of input at steady state
T_LOAD = 0.5  # s


def make_log(path: pathlib.Path, *, idle: float = 0.020, step: float = 24.0, noise: float = 5.0) -> None:
    """A raw open-loop step log as a motor test bench writes it: 1 kHz,
    columns t (s), u (V), y (rpm), idle before the step, noisy speed."""
    plant = smc.FopdtPlant(TRUTH.k, TRUTH.td, TRUTH.t, h=1e-4)
    rng = np.random.default_rng(2026)
    t = np.arange(0.0, 0.6, 1e-3)
    u = np.where(t >= idle - 1e-12, step, 0.0)
    y = np.empty_like(t)
    y[0] = plant.output()[0]
    for i in range(1, t.size):
        # the bench holds u[i-1] over (t[i-1], t[i]]
        y[i] = plant.step(float(u[i - 1]), 1e-3, substeps=10)[0]
    y = y + noise * rng.standard_normal(t.size)
    np.savetxt(path, np.column_stack([t, u, y]), delimiter=",", header="t_s,u_V,y_rpm", comments="")


def predicted_recovery(design: smc.Design, load: float, band: float) -> float:
    """The load's recovery in closed-loop time constants, from the surface
    (docs/DESIGN.md): a constant load `D` (krpm/s^2) leaves the error
    `(D / (omega_s lambda)) x e^(-x)`, `x = lambda t`, which is back within
    `band` (krpm) for good at the `x > 1` where it falls to the band."""
    g = design.gains
    target = band * g["omega_s"] * g["lambda"] / abs(load)
    if target >= math.exp(-1.0):
        return 0.0  # the load never moves the speed out of the band
    lo, hi = 1.0, 100.0  # x e^-x decreases on x > 1
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid * math.exp(-mid) > target else (lo, mid)
    return hi


def main(argv: list[str] | None = None) -> dict[str, float]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/own_motor"))
    ap.add_argument("--runs", type=int, default=1000)
    args = ap.parse_args(argv)
    out: pathlib.Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    numbers: dict[str, float] = {}

    # -- 0. the step log ------------------------------------------------------
    csv = out / "step_log.csv"
    make_log(csv)
    log = np.loadtxt(csv, delimiter=",", skiprows=1)
    t, u, y = log[:, 0], log[:, 1], log[:, 2]
    print(f"step log: {t.size} samples at {1.0 / (t[1] - t[0]):.0f} Hz -> {csv}")

    # -- 1. identification ----------------------------------------------------
    ident = smc.identify_step(t, y, u=u)
    f = ident.fopdt
    print(f"\nidentified: {ident}")
    for name, got, true in (("k", f.k, TRUTH.k), ("td", f.td, TRUTH.td), ("t", f.t, TRUTH.t)):
        err = got / true - 1.0
        numbers[f"ident_err_{name}"] = err
        print(f"  {name:2s} = {got:.6g} (truth {true:.6g}, error {100 * err:+.2f} %)")
    print(f"  fit: RMS {ident.rms:.2f} rpm, R^2 {ident.r2:.6f} (two-point start: {ident.two_point})")

    # -- 2. design --------------------------------------------------------------
    load = abs(smc.load_disturbance(f.nominal_model(), LOAD_V))  # krpm/s^2
    design = smc.Design(f, u_max=U_MAX, uncertainty=0.2, speed=SPEED, load=load)
    print(f"\ndesign: Dmax = {design.gains['dmax']:.1f} krpm/s^2 "
          f"(+-20 % of An, Bn and Cn at {SPEED:.0f} rpm + a {LOAD_V} V load); "
          f"bandwidth {design.gains['lambda']:.1f} rad/s, the fastest the conditions allow "
          f"(bounded by `{design.bounded_by}`)")
    print(design)
    assert design.holds, design.report()
    numbers["lambda"] = design.gains["lambda"]
    tau = design.time_constant

    # -- 3. step and load step on the motor ------------------------------------
    motor = smc.FopdtPlant(TRUTH.k, TRUTH.td, TRUTH.t)
    scen = smc.Scenario(
        plant=motor,
        reference=smc.StepReference(0.0, SPEED),
        disturbances=[smc.StepDisturbance(at=T_LOAD, amplitude=smc.load_disturbance(motor, LOAD_V))],
        duration=1.0,
    )
    runs = {label: smc.simulate(c, scen) for label, c in design.controllers().items()}
    print(f"\nstep 0 -> {SPEED:.0f} rpm, load of {LOAD_V} V at {T_LOAD} s (closed-loop time constant {1e3 * tau:.0f} ms):")
    print("| controller | settling 2 % (ms) | overshoot (%) | load: peak (rpm) | back within 1 % (ms) | in time constants |")
    print("|---|---|---|---|---|---|")
    for label, res in runs.items():
        i = int(np.searchsorted(res.t, T_LOAD))
        ts = smc.settling_time(res.t[:i], res.y_true[:i], 0.0, SPEED)
        ov = smc.overshoot(res.y_true[:i], 0.0, SPEED)
        rec = smc.disturbance_recovery(res.t, res.y_true, SPEED, T_LOAD, 0.01)
        print(f"| {label} | {1e3 * ts:.1f} | {ov:.2f} | {rec['peak_deviation']:.1f} | "
              f"{1e3 * rec['recovery_time']:.1f} | {rec['recovery_time'] / tau:.2f} |")
        if label in ("prrl", "eker"):
            numbers[f"{label}_overshoot"] = ov
        if label == "prrl":
            numbers["prrl_recovery_tau"] = rec["recovery_time"] / tau
            numbers["prrl_recovery_predicted_tau"] = predicted_recovery(design, load, 0.01 * SPEED / 1000.0)
            print(f"(PRRL: {numbers['prrl_recovery_tau']:.2f} time constants; the surface's closed form "
                  f"{numbers['prrl_recovery_predicted_tau']:.2f})")
            numbers["prrl_settling_time"] = ts

    # -- 4. Monte Carlo ---------------------------------------------------------
    mc = smc.montecarlo(
        design.prrl(), scen, args.runs, uncertainty=0.2, seed=12,
        disturbance_at=T_LOAD, recovery_band=0.01,
    )
    summary = mc.summary()
    numbers["mc_settled"] = summary.settled
    print(f"\nMonte Carlo, PRRL 2-SMC, k, Td, T each within +-20 %:\n{summary}")

    # -- 5. figure, MCAP, firmware ---------------------------------------------
    fig = smc.plot_runs(
        {"PRRL 2-SMC": runs["prrl"], "Eker 2-SMC": runs["eker"], "PID (ZN)": runs["pid"]},
        signals=("y_true", "u"),
    )
    fig.savefig(out / "own_motor.png", dpi=110)
    mcap = runs["prrl"].to_mcap(out / "own_motor_prrl.mcap")
    snippet = design.to_rust("prrl", "f32")
    (out / "own_motor_controller.rs").write_text(snippet)
    print(f"\nwrote {out / 'own_motor.png'}, {mcap}, {out / 'own_motor_controller.rs'}:\n")
    print(snippet)
    return numbers


if __name__ == "__main__":
    result = main()
    ok = (
        all(abs(result[f"ident_err_{n}"]) < 0.05 for n in ("k", "td", "t"))
        and result["prrl_recovery_tau"] <= 1.2 * result["prrl_recovery_predicted_tau"]
        and max(result["prrl_overshoot"], result["eker_overshoot"]) <= 1.0
        and result["mc_settled"] >= 0.99
        and math.isfinite(result["prrl_settling_time"])
    )
    sys.exit(0 if ok else 1)
