//! The paper's closed loop (nominal plant, PRRL 2-SMC, 10 kHz, 0.5 s) run
//! `REPS` times (first argument, default 200) through `motor_plant`, for
//! profiling (`valgrind --tool=callgrind`) and quick per-step figures.
//! The last line is JSON (best of `REPS`, ns per simulated step), read by
//! `benches/compare.py` as the native reference for the Python API:
//!
//! * `into_concrete`: `simulate_into` (reused buffers), concrete `Prrl2Smc`;
//! * `fresh_concrete`: `simulate` (fresh buffers), concrete `Prrl2Smc`;
//! * `fresh_any`: `simulate` with the `AnyController` that the Python
//!   package steps (what `smc.simulate` runs, minus the conversion);
//! * `into_any`: `simulate_into` with the `AnyController` (what every
//!   worker of `smc.montecarlo` runs per run, minus the metrics).
//!
//! `cargo run --release -p smc-benches --example sim_loop -- 200`

use std::time::Instant;

use motor_plant::{ControllerSetup, Run, Scenario};

fn best_of(reps: usize, mut f: impl FnMut() -> usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        let n = f();
        best = best.min(start.elapsed().as_secs_f64() / n as f64);
    }
    best * 1e9
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let sc = Scenario::default();
    let mut prrl = smc_benches::prrl::<f64>();
    let mut any = ControllerSetup::default()
        .build()
        .expect("the default controller builds");
    let mut run = Run::default();
    let into_concrete = best_of(reps, || {
        motor_plant::simulate_into(&sc, &mut prrl, &mut run).expect("runs");
        run.len()
    });
    let fresh_concrete = best_of(reps, || {
        motor_plant::simulate(&sc, &mut prrl).expect("runs").len()
    });
    let fresh_any = best_of(reps, || {
        motor_plant::simulate(&sc, &mut any).expect("runs").len()
    });
    let into_any = best_of(reps, || {
        motor_plant::simulate_into(&sc, &mut any, &mut run).expect("runs");
        run.len()
    });
    println!(
        "ns/step, best of {reps}: simulate_into {into_concrete:.1}, simulate {fresh_concrete:.1}, \
         simulate with AnyController {fresh_any:.1}, simulate_into with AnyController {into_any:.1}"
    );
    println!(
        "{{\"reps\": {reps}, \"into_concrete\": {into_concrete:.3}, \
         \"fresh_concrete\": {fresh_concrete:.3}, \"fresh_any\": {fresh_any:.3}, \
         \"into_any\": {into_any:.3}}}"
    );
}
