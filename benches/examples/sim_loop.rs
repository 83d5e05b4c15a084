//! The paper's closed loop (nominal plant, PRRL 2-SMC, 10 kHz, 0.5 s) run
//! `REPS` times (first argument, default 200) through `motor_plant`, for
//! profiling (`valgrind --tool=callgrind`) and a quick ns/step figure.
//!
//! `cargo run --release -p smc-benches --example sim_loop -- 200`

use std::time::Instant;

use motor_plant::{Run, Scenario};

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let sc = Scenario::default();
    let mut c = smc_benches::prrl::<f64>();
    let mut run = Run::default();
    let mut best = f64::INFINITY;
    let mut checksum = 0.0;
    for _ in 0..reps {
        let start = Instant::now();
        motor_plant::simulate_into(&sc, &mut c, &mut run).expect("runs");
        best = best.min(start.elapsed().as_secs_f64());
        checksum += run.y_true[run.len() - 1];
    }
    let fresh = Instant::now();
    let r = motor_plant::simulate(&sc, &mut c).expect("runs");
    let fresh = fresh.elapsed().as_secs_f64();
    println!(
        "simulate_into: best {:.1} ns/step over {reps} runs; simulate (fresh buffers): {:.1} ns/step; check {checksum:.6} {}",
        best / sc.samples() as f64 * 1e9,
        fresh / r.len() as f64 * 1e9,
        r.len()
    );
}
