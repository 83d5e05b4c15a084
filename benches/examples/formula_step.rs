//! Where the time of a 2-SMC step with a formula law goes. Five
//! controllers step the recorded trajectory of the step benchmarks
//! (`smc_benches::Trajectory`), timed in turn in one process, the best of
//! `rounds` rounds of `steps` steps each (defaults 30 and 200,000):
//!
//! 0. `any_prrl`: the shipped PRRL 2-SMC as `AnyController` (what
//!    `simulate` and the Python package step);
//! 1. `any_formula`: the adaptive power rate as a formula
//!    (`smc_benches::ADAPTIVE`), as `AnyController`;
//! 2. `formula`: the same formula law in the concrete `SecondOrderSmc`;
//! 3. `rust_law`: the same law written in Rust (`smc_benches::Adaptive`,
//!    its parameters constants) in the concrete `SecondOrderSmc`;
//! 4. `prrl`: the concrete PRRL 2-SMC.
//!
//! The difference of rows 1 and 2 is the dispatch of `AnyController`
//! (compare rows 0 and 4), that of rows 2 and 3 the evaluation of a
//! compiled program against code the compiler sees, and that of rows 3
//! and 4 the law's own operations (a general power and a `tanh` against
//! the square root of the designed `alpha = 1/2`). Taking the rows in turn
//! makes a change of the machine's speed fall on all of them, so their
//! ratios vary less between runs than those of separate criterion
//! benchmarks. `ONLY=i` steps row `i` once (`steps` steps), for
//! `valgrind --tool=callgrind`: instructions per step are the difference
//! of two runs with different `steps`, over the difference of `steps`.
//!
//! `cargo run --release -p smc-benches --example formula_step -- [rounds] [steps]`

use std::hint::black_box;
use std::time::Instant;

use smc_benches::{ADAPTIVE, ADAPTIVE_PARAMS, Adaptive, Trajectory, adaptive_2smc, adaptive_setup};
use smc_core::{Controller, FormulaRate};

/// Steps `c` through `steps` samples of `tr`, cyclically; the sum of the
/// commands (so that no step is dead code).
fn run<C: Controller<f64>>(c: &mut C, tr: &Trajectory<f64>, steps: usize) -> f64 {
    let mut sum = 0.0;
    let mut i = 0;
    for _ in 0..steps {
        let out = c.step(black_box(&tr.reference[i]), black_box(&tr.measurement[i]));
        sum += out.u;
        i = if i + 1 == tr.len() { 0 } else { i + 1 };
    }
    sum
}

fn main() {
    let mut args = std::env::args().skip(1);
    let rounds: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(30);
    let steps: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(200_000);
    let tr = Trajectory::<f64>::record();
    let formula = FormulaRate::new(ADAPTIVE, &ADAPTIVE_PARAMS).expect("the formula is valid");
    let mut any_prrl = black_box(
        motor_plant::ControllerSetup::default()
            .build()
            .expect("the default controller builds"),
    );
    let mut any_formula = black_box(adaptive_setup().build().expect("the formula builds"));
    let mut concrete_formula = black_box(adaptive_2smc(formula));
    let mut rust_law = black_box(adaptive_2smc(Adaptive));
    let mut prrl = black_box(smc_benches::prrl::<f64>());
    let mut row = |k: usize| -> f64 {
        match k {
            0 => run(&mut any_prrl, &tr, steps),
            1 => run(&mut any_formula, &tr, steps),
            2 => run(&mut concrete_formula, &tr, steps),
            3 => run(&mut rust_law, &tr, steps),
            _ => run(&mut prrl, &tr, steps),
        }
    };
    if let Some(k) = std::env::var("ONLY").ok().and_then(|v| v.parse().ok()) {
        black_box(row(k));
        return;
    }
    let names = ["any_prrl", "any_formula", "formula", "rust_law", "prrl"];
    let mut best = [f64::INFINITY; 5];
    for _ in 0..rounds {
        for (k, b) in best.iter_mut().enumerate() {
            motor_plant::cpu::clear_upper_state();
            let start = Instant::now();
            black_box(row(k));
            *b = b.min(start.elapsed().as_secs_f64());
        }
    }
    println!("best of {rounds} rounds of {steps} steps, ns per step (x any_prrl):");
    for (name, b) in names.iter().zip(best) {
        let ns = b * 1e9 / steps as f64;
        println!("  {name:<12} {ns:7.2}  {:5.2}x", b / best[0]);
    }
}
