//! Monte Carlo cost per run-step of a reaching law written as a formula
//! (the adaptive power rate `k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s)
//! + q*s`) on the batched engine, against the PRRL 2-SMC on the batched
//! engine (its vectorised law) and on the scalar path (`simulate` and the
//! metrics of the recorded run), measured in the same process, alternating,
//! on one thread: `runs` runs of 0.2 s with `dB`, `dC`, `dA` drawn within
//! 20 %, the best of `rounds` rounds of each.
//!
//! `cargo run --release -p motor-plant --example formula_montecarlo -- [runs] [rounds]`
//! (default 2048 runs, 5 rounds; the scalar path runs a quarter of the
//! runs). With `FORMULA_MC_EXTRA=1` it also times the power rate law at
//! `alpha = 0.3`, shipped and as a formula; `FORMULA_MC_ONLY=formula` (or
//! `prrl`) runs one configuration once, for a profiler.

use std::time::Instant;

use motor_plant::batch::{BatchSetup, LaneOutcome, lane_plant, scalar_metrics};
use motor_plant::controllers::ReachingSpec;
use motor_plant::{ControllerSetup, ControllerSpec, simulate};

#[path = "../tests/common/monte_carlo.rs"]
mod monte_carlo;

const ADAPTIVE: &str = "k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s";

fn formula_setup(expr: &str, params: &[(&str, f64)]) -> ControllerSetup {
    let reaching = ReachingSpec::formula(expr, params).expect("valid");
    ControllerSetup::new(ControllerSpec::reaching_2smc(reaching))
}

/// Seconds of the best of `rounds` calls of `f`.
fn best(rounds: usize, mut f: impl FnMut()) -> f64 {
    (0..rounds)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(2048);
    let rounds: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(5);
    let opts = monte_carlo::OPTS;
    let base = monte_carlo::base();
    let scenarios = monte_carlo::drawn(&base, runs as u64, 1000);
    let plants: Vec<_> = scenarios
        .iter()
        .map(|sc| lane_plant(sc).expect("nominal"))
        .collect();
    let prrl = ControllerSetup::default();
    let formula = formula_setup(ADAPTIVE, &[("k", 20.0), ("phi", 0.5), ("q", 1.0)]);
    let extra = std::env::var_os("FORMULA_MC_EXTRA").is_some();
    let batch = |s: &ControllerSetup| {
        BatchSetup::new(s, &base, &opts)
            .expect("valid")
            .expect("covered")
    };
    let (b_prrl, b_formula) = (batch(&prrl), batch(&formula));
    let steps = (runs * b_prrl.samples()) as f64;
    let mut out = vec![LaneOutcome::Pending; runs];
    let scalar_runs = (runs / 4).max(1);
    let scalar = |setup: &ControllerSetup| {
        let mut sum = 0.0;
        for sc in &scenarios[..scalar_runs] {
            let run = simulate(sc, &mut setup.build().expect("builds")).expect("runs");
            sum += scalar_metrics(&run, &opts)[11];
        }
        std::hint::black_box(sum);
    };
    let ns = |t: f64, n: f64| t * 1e9 / n;
    // one configuration once, for a profiler: `FORMULA_MC_ONLY=formula` or
    // `prrl`
    if let Some(only) = std::env::var_os("FORMULA_MC_ONLY") {
        let b = if only == "formula" {
            &b_formula
        } else {
            &b_prrl
        };
        b.run(&plants, &mut out);
        return;
    }
    let (mut t_f, mut t_p, mut t_s) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    // alternating, so that a change of the machine's load falls on all
    for _ in 0..rounds {
        t_f = t_f.min(best(1, || b_formula.run(&plants, &mut out)));
        t_p = t_p.min(best(1, || b_prrl.run(&plants, &mut out)));
        t_s = t_s.min(best(1, || scalar(&prrl)));
    }
    let scalar_steps = (scalar_runs * b_prrl.samples()) as f64;
    if extra {
        // the power rate law at alpha = 0.3: the shipped law's loop, and
        // its formula (one step)
        let mut p03 = ControllerSetup::default();
        if let ControllerSpec::Prrl { alpha, .. } = &mut p03.controller {
            *alpha = 0.3;
        }
        let f03 = formula_setup("k*(sign(s)*abs(s)^alpha)", &[("k", 20.0), ("alpha", 0.3)]);
        let (b03, bf03) = (batch(&p03), batch(&f03));
        let mut t = [f64::INFINITY; 2];
        for _ in 0..rounds {
            t[0] = t[0].min(best(1, || b03.run(&plants, &mut out)));
            t[1] = t[1].min(best(1, || bf03.run(&plants, &mut out)));
        }
        println!(
            "  alpha = 0.3: PRRL batched {:.2}, its formula batched {:.2}",
            ns(t[0], steps),
            ns(t[1], steps)
        );
    }
    let (f, p, s) = (ns(t_f, steps), ns(t_p, steps), ns(t_s, scalar_steps));
    println!(
        "{runs} runs of {} samples, best of {rounds} rounds, 1 thread, ns per run-step:",
        b_prrl.samples()
    );
    println!("  formula (adaptive power rate), batched: {f:.2}");
    println!("  PRRL, batched (vectorised law):         {p:.2}");
    println!("  PRRL, scalar path ({scalar_runs} runs):          {s:.2}");
    println!("  formula / batched PRRL: {:.2}x", f / p);
    println!("  formula / scalar PRRL:  {:.2}x", f / s);
}
