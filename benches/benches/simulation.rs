//! Plant and closed-loop costs: one RK4 step of the nominal model and of
//! the two-inertia drive, one closed-loop sample (plant + PRRL 2-SMC +
//! recording) written out by hand, and whole 0.5 s runs at 10 kHz through
//! `motor_plant::simulate` (fresh buffers) and `simulate_into` (reused). The binary ends with the per-sample cost of the
//! whole runs from the estimates of this run.

mod common;

use std::hint::black_box;
use std::time::{Duration, SystemTime};

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group};
use motor_plant::{DriveParams, DrivePlant, NominalPlant, Plant, PlantSpec, Scenario};
use smc_benches::{Cycle, estimates};
use smc_core::{Controller, Measurement, NominalModel, Output, RPM_PER_UNIT, Reference};

/// Voltages replayed by the RK4 benchmarks: a deterministic sweep over
/// `[-12, 12]` V, so that every step integrates a different input.
fn voltages() -> Vec<f64> {
    (0..smc_benches::SAMPLES)
        .map(|i| 12.0 * (i as f64 * 0.37).sin())
        .collect()
}

fn rk4(c: &mut Criterion) {
    let u = voltages();
    let mut g = c.benchmark_group("rk4");
    let mut cycle = Cycle::new(u.len());

    let nominal = black_box(NominalPlant::new(&NominalModel::paper()));
    bench_rk4::<2, _, 0>(&mut g, "nominal", nominal, &u, &mut cycle, 1e-4);
    let drive =
        black_box(DrivePlant::new(&DriveParams::default()).expect("default drive is valid"));
    bench_rk4::<5, _, 2>(&mut g, "drive", drive, &u, &mut cycle, 1e-5);
    g.finish();
}

/// The benchmark `name` of one RK4 step of `dt` s of `plant` from its
/// state at rest on, on the voltages `u` in turn; the step returns the
/// state's component `OUT` (the speed).
fn bench_rk4<const N: usize, P: Plant<N>, const OUT: usize>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    mut plant: P,
    u: &[f64],
    cycle: &mut Cycle,
    dt: f64,
) {
    let mut x = plant.initial_state();
    g.bench_function(name, |b| {
        b.iter(|| {
            let ui = black_box(u[cycle.next_index()]);
            plant.advance(&mut x, ui, [0.0; 3], black_box(dt));
            x[OUT]
        })
    });
}

/// What one recorded sample holds in the hand-written loop.
#[derive(Debug, Clone, Copy, Default)]
struct Record {
    y: f64,
    y_dot: f64,
    u: f64,
    out: Output<f64>,
}

fn closed_loop_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop");
    // Plant + controller + recording into a preallocated ring of records,
    // stepping on forever (the run never restarts, so no step repeats).
    let plant = black_box(NominalPlant::new(&NominalModel::paper()));
    let mut ctl = black_box(smc_benches::prrl::<f64>());
    let mut x = plant.initial_state();
    let mut u = 0.0;
    let mut ring = vec![Record::default(); smc_benches::SAMPLES];
    let mut cycle = Cycle::new(ring.len());
    let r = black_box(Reference::constant(1.0));
    let mut plant_mut = plant;
    g.bench_function("step_nominal_prrl", |b| {
        b.iter(|| {
            let out = plant_mut.output(&x, u, 0.0);
            let m = Measurement::full(out.y / RPM_PER_UNIT, out.y_dot / RPM_PER_UNIT);
            let o = ctl.step(&r, &m);
            u = o.u.clamp(-12.0, 12.0);
            ring[cycle.next_index()] = Record {
                y: out.y,
                y_dot: out.y_dot,
                u,
                out: o,
            };
            plant_mut.advance(&mut x, u, [0.0; 3], 1e-4);
        })
    });
    // Read the records back, so that the recording cannot be elided.
    black_box(
        ring.iter()
            .map(|r| r.y + r.y_dot + r.u + r.out.s)
            .sum::<f64>(),
    );
    g.finish();
}

fn whole_runs(c: &mut Criterion) {
    let nominal = Scenario::default();
    let drive = Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        substeps: 10,
        ..Scenario::default()
    };
    let mut g = c.benchmark_group("run_0_5s");
    g.throughput(Throughput::Elements(nominal.samples() as u64));
    let mut prrl = smc_benches::prrl::<f64>();
    g.bench_function("simulate_nominal_prrl", |b| {
        b.iter(|| motor_plant::simulate(black_box(&nominal), &mut prrl).expect("runs"))
    });
    // The same run into a reused Run: no allocation, no page fault.
    let mut reused = motor_plant::Run::default();
    g.bench_function("simulate_into_nominal_prrl", |b| {
        b.iter(|| {
            motor_plant::simulate_into(black_box(&nominal), &mut prrl, &mut reused).expect("runs");
            reused.y_true[reused.len() - 1]
        })
    });
    let mut any = motor_plant::ControllerSetup::default()
        .build()
        .expect("the default controller builds");
    g.bench_function("simulate_nominal_any_prrl", |b| {
        b.iter(|| motor_plant::simulate(black_box(&nominal), &mut any).expect("runs"))
    });
    g.bench_function("simulate_drive_prrl_10_substeps", |b| {
        b.iter(|| motor_plant::simulate(black_box(&drive), &mut prrl).expect("runs"))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = common::config(Duration::from_secs(2), 50);
    targets = rk4, closed_loop_step, whole_runs
}

fn summary(since: SystemTime) {
    let n = Scenario::default().samples() as f64;
    println!();
    println!("Closed loop, nominal plant, 10 kHz, medians of this run (target <= 50 ns/step):");
    if let Some(e) = estimates::read("closed_loop", "step_nominal_prrl", since) {
        println!("  hand-written loop: {:.1} ns/step", e.median);
    }
    for id in [
        "simulate_into_nominal_prrl",
        "simulate_nominal_prrl",
        "simulate_nominal_any_prrl",
        "simulate_drive_prrl_10_substeps",
    ] {
        match estimates::read("run_0_5s", id, since) {
            Some(e) => println!(
                "  {id}: {:.3} ms per 0.5 s run, {:.1} ns/step",
                e.median * 1e-6,
                e.median / n
            ),
            None => println!("  {id}: not measured in this run"),
        }
    }
}

fn main() {
    let since = SystemTime::now();
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary(since);
}
