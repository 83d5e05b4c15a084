//! The implicit discretisation of the power rate law in the PRRL 2-SMC,
//! in closed loop on the paper's nominal plant: the steady command is
//! calm where the explicit law's limit cycles, at 10 kHz and at 1 kHz, for
//! the same settling, and the disturbance rejection costs what the
//! discretisation's `O(dt)` says.

use motor_plant::Scenario;
use motor_plant::metrics::{ChatteringMetrics, DEFAULT_CUTOFF_HZ, DEFAULT_WINDOW_FRACTION, Series};
use motor_plant::paper::{PaperPlant, cases};
use motor_plant::simulate;
use smc_core::controller::second_order::SecondOrderConfig;
use smc_core::{Design, Eker2Smc, Prrl2Smc, Prrl2SmcImplicit, Tanh};

/// What the comparison reads off a run.
#[derive(Debug, Clone, Copy)]
struct Figures {
    std_u: f64,
    rms_above: f64,
    /// The dominant frequency of the steady command, Hz.
    frequency: f64,
    settling: f64,
    /// Largest `|r - y|` after `from`, rpm.
    peak_error: f64,
    /// Mean `|r - y|` over the last 10 % of the run, rpm.
    steady_error: f64,
}

fn figures(sc: &Scenario, c: &mut impl smc_core::Controller<f64>, from: f64) -> Figures {
    let run = simulate(sc, c).expect("runs");
    let ch = ChatteringMetrics::compute(
        &run.t,
        &run.u,
        &run.s,
        DEFAULT_WINDOW_FRACTION,
        DEFAULT_CUTOFF_HZ,
        Default::default(),
    );
    let y = Series::new(&run.t, "y", &run.y_true).expect("series");
    let settling = y.settling_time(0.0, 1000.0, 0.02).unwrap_or(f64::NAN);
    let n = run.t.len();
    let err = |i: usize| (run.r[i] - run.y_true[i]).abs();
    let peak_error = (0..n)
        .filter(|&i| run.t[i] >= from)
        .map(err)
        .fold(0.0, f64::max);
    let tail = n - n / 10;
    let steady_error = (tail..n).map(err).sum::<f64>() / (n - tail) as f64;
    Figures {
        std_u: ch.std_u.expect("std_u"),
        rms_above: ch.rms_above_cutoff.expect("rms"),
        frequency: ch.chattering_frequency.unwrap_or(f64::NAN),
        settling,
        peak_error,
        steady_error,
    }
}

fn config(dt: f64) -> (Design<f64>, SecondOrderConfig<f64>) {
    let d = Design::<f64>::paper();
    (
        d,
        SecondOrderConfig {
            dt,
            ..d.second_order()
        },
    )
}

fn explicit(dt: f64) -> Prrl2Smc<f64> {
    let (d, c) = config(dt);
    Prrl2Smc::prrl(c, d.k, d.alpha, d.omega).expect("explicit")
}

fn implicit(dt: f64) -> Prrl2SmcImplicit<f64> {
    let (d, c) = config(dt);
    Prrl2SmcImplicit::prrl_implicit(c, d.k, d.alpha, d.omega).expect("implicit")
}

fn eker(dt: f64) -> Eker2Smc<f64, Tanh<f64>> {
    let (d, c) = config(dt);
    Eker2Smc::eker(c, Tanh::new(d.omega).expect("tanh")).expect("eker")
}

fn case(id: &str, dt: f64) -> (Scenario, f64) {
    let c = cases(1.0)
        .into_iter()
        .find(|c| c.id == id && c.plant == PaperPlant::Nominal)
        .expect("case");
    (
        Scenario { dt, ..c.scenario },
        c.disturbance_at.unwrap_or(0.0),
    )
}

#[test]
#[ignore = "prints the comparison table"]
fn table() {
    for dt in [1e-4, 2e-4, 5e-4, 1e-3] {
        for id in ["step", "load", "uncertain"] {
            let (sc, from) = case(id, dt);
            let e = figures(&sc, &mut explicit(dt), from);
            let i = figures(&sc, &mut implicit(dt), from);
            let k = figures(&sc, &mut eker(dt), from);
            println!("dt {dt:e} {id}:\n  explicit {e:?}\n  implicit {i:?}\n  eker     {k:?}");
        }
    }
}

/// The 0 -> 1000 rpm step: the implicit law's steady std(u) is below
/// 1e-5 V at 10 kHz and at 1 kHz, where the explicit law's limit cycle
/// leaves 6 mV and 58 mV (growing with the period); the settling time
/// within 1 % of the explicit law's.
#[test]
fn steady_command_is_calm_at_the_same_settling() {
    for (dt, explicit_at_least) in [(1e-4, 5e-3), (1e-3, 5e-2)] {
        let (sc, _) = case("step", dt);
        let e = figures(&sc, &mut explicit(dt), 0.0);
        let i = figures(&sc, &mut implicit(dt), 0.0);
        assert!(e.std_u > explicit_at_least, "dt {dt}: explicit {e:?}");
        assert!(i.std_u < 1e-5, "dt {dt}: implicit {i:?}");
        assert!(i.rms_above < 1e-5, "dt {dt}: implicit {i:?}");
        let ratio = i.settling / e.settling;
        assert!(
            (ratio - 1.0).abs() < 0.01,
            "dt {dt}: settling {i:?} against {e:?}"
        );
    }
}

/// Against Eker's 2-SMC at 1 kHz the implicit PRRL's command above 50 Hz
/// is the calmer (Eker's own discrete switching chatters there); at
/// 10 kHz both are below 1e-6 V and Eker's is the lower.
#[test]
fn against_eker() {
    let (sc, _) = case("step", 1e-3);
    let i = figures(&sc, &mut implicit(1e-3), 0.0);
    let k = figures(&sc, &mut eker(1e-3), 0.0);
    assert!(i.rms_above < k.rms_above / 10.0, "{i:?} against {k:?}");
    let (sc, _) = case("step", 1e-4);
    let i = figures(&sc, &mut implicit(1e-4), 0.0);
    let k = figures(&sc, &mut eker(1e-4), 0.0);
    assert!(
        i.rms_above < 1e-6 && k.rms_above < i.rms_above,
        "{i:?} against {k:?}"
    );
}

/// The price is `O(dt)` in disturbance rejection: on the plant 20 % off
/// its model (steady error) and under the load step (peak deviation),
/// within 1.05x of the explicit law at 10 kHz and 1.3x at 1 kHz.
#[test]
fn robustness_costs_order_dt() {
    for (dt, bound) in [(1e-4, 1.05), (1e-3, 1.3)] {
        let (sc, _) = case("uncertain", dt);
        let e = figures(&sc, &mut explicit(dt), 0.0);
        let i = figures(&sc, &mut implicit(dt), 0.0);
        let r = i.steady_error / e.steady_error;
        assert!(
            r >= 1.0 && r <= bound,
            "dt {dt} uncertain: {r} ({i:?} against {e:?})"
        );
        let (sc, from) = case("load", dt);
        let e = figures(&sc, &mut explicit(dt), from);
        let i = figures(&sc, &mut implicit(dt), from);
        let r = i.peak_error / e.peak_error;
        assert!(
            r >= 1.0 && r <= bound,
            "dt {dt} load: {r} ({i:?} against {e:?})"
        );
    }
}

/// The explicit law's limit cycle is where the delay's negative damping
/// `K(A) h` of the power term's spring meets the loop's damping
/// (docs/PAPER.md, "Discretisation"): `K = D / h` with
/// `D = beta + kd Cn ks / Omega`, so the frequency `sqrt(K) / (2 pi)` is
/// 350 Hz at 10 kHz and falls as `h^(-1/2)`, and the command's amplitude
/// `K A / (kd Cn)`, with `c beta k A^(-1/2) = K`, grows as `h`.
#[test]
fn explicit_limit_cycle_is_the_describing_function_balance() {
    // the describing function of |x|^(1/2) sign(x): K(A) = c A^(-1/2)
    let c = 1.113;
    for dt in [1e-4, 1e-3] {
        let (d, so) = config(dt);
        let damping = so.beta + so.kd * so.model.cn * so.ks / d.omega;
        let (sc, _) = case("step", dt);
        let e = figures(&sc, &mut explicit(dt), 0.0);
        let k = damping / dt;
        let predicted_hz = k.sqrt() / (2.0 * std::f64::consts::PI);
        let a = (c * so.beta * d.k / k).powi(2);
        let predicted_rms = k * a / (so.kd * so.model.cn) / std::f64::consts::SQRT_2;
        let (fr, ur) = (e.frequency / predicted_hz, e.std_u / predicted_rms);
        assert!(
            (0.9..1.1).contains(&fr),
            "dt {dt}: {} Hz against {predicted_hz}",
            e.frequency
        );
        assert!(
            (0.9..1.15).contains(&ur),
            "dt {dt}: {} V against {predicted_rms}",
            e.std_u
        );
    }
}
