//! Per-step cost of every `smc-core` controller, reaching law and switching
//! function, in `f32` and `f64`, and the floor of the PRRL 2-SMC step: its
//! power (a square root at the designed `alpha = 1/2`) and one `tanh` on
//! the arguments the step sees. After the
//! benchmarks the binary prints the ratio PRRL step / floor from the
//! estimates of this run.
//!
//! Every benchmark replays the same recorded trajectory (see
//! `smc_benches::Trajectory`): each iteration takes the next sample through
//! `black_box`, and the controllers themselves go through `black_box` once
//! at construction, so the optimiser can neither fold an input nor a gain.
//! The replay costs the same in every benchmark; `overhead` measures it.
//! Each benchmark clears the upper halves of the vector registers before
//! it runs (`motor_plant::cpu`): left dirty by whatever ran before, they
//! make the same step take 1.5x its time.

mod common;

use std::hint::black_box;
use std::time::{Duration, SystemTime};

use criterion::measurement::WallTime;
use criterion::{Bencher, BenchmarkGroup, Criterion, criterion_group};
use smc_benches::{
    ADAPTIVE, Adaptive, Cycle, Trajectory, adaptive_2smc, adaptive_setup, estimates, floor,
    prrl_floor_params,
};
use smc_core::reaching::{ConstantRate, DoublePower, Exponential, PowerRate, ReachingLaw};
use smc_core::switching::{Saturation, Sign, Smooth, SwitchingFunction, Tanh};
use smc_core::{Controller, Design, Real};

/// Settings that keep the whole `cargo bench` within a few minutes on two
/// cores: 50 samples over 2 s after 0.5 s of warm-up per benchmark.
/// Names of the precisions, used in the group names.
trait Precision: Real {
    const NAME: &'static str;
}
impl Precision for f32 {
    const NAME: &'static str = "f32";
}
impl Precision for f64 {
    const NAME: &'static str = "f64";
}

/// `g.bench_function(id, routine)`, with the upper register state cleared
/// before each call of `routine` (`motor_plant::cpu`).
fn bench(
    g: &mut BenchmarkGroup<'_, WallTime>,
    id: &str,
    mut routine: impl FnMut(&mut Bencher<'_, WallTime>),
) {
    g.bench_function(id, |b| {
        motor_plant::cpu::clear_upper_state();
        routine(b)
    });
}

fn step<T: Real, C: Controller<T>>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    id: &str,
    controller: C,
    tr: &Trajectory<T>,
) {
    let mut c = black_box(controller);
    let mut cycle = Cycle::new(tr.len());
    bench(g, id, |b| {
        b.iter(|| {
            let i = cycle.next_index();
            c.step(black_box(&tr.reference[i]), black_box(&tr.measurement[i]))
        })
    });
}

fn steps_of<T: Precision>(c: &mut Criterion) {
    let tr = Trajectory::<T>::record();
    let mut g = c.benchmark_group(format!("step_{}", T::NAME));
    step(&mut g, "prrl", smc_benches::prrl::<T>(), &tr);
    step(
        &mut g,
        "prrl_implicit",
        smc_benches::prrl_implicit::<T>(),
        &tr,
    );
    step(&mut g, "eker_tanh", smc_benches::eker_tanh::<T>(), &tr);
    step(&mut g, "eker_sign", smc_benches::eker_sign::<T>(), &tr);
    step(&mut g, "smc", smc_benches::smc::<T>(), &tr);
    step(
        &mut g,
        "super_twisting",
        smc_benches::super_twisting::<T>(),
        &tr,
    );
    step(&mut g, "pid", smc_benches::pid::<T>(), &tr);
    g.finish();
}

/// The dispatching controller that motor-plant and the Python package
/// build from data, for comparison with the concrete type.
fn steps_any(c: &mut Criterion) {
    let tr = Trajectory::<f64>::record();
    let mut g = c.benchmark_group("step_any_f64");
    let any = motor_plant::ControllerSetup::default()
        .build()
        .expect("the default controller builds");
    step(&mut g, "prrl", any, &tr);
    // a law written as a formula (the adaptive power rate), against the
    // same law written in Rust in the same controller
    let formula = adaptive_setup().build().expect("the formula builds");
    step(&mut g, "adaptive_formula", formula, &tr);
    step(&mut g, "adaptive_rust", adaptive_2smc(Adaptive), &tr);
    g.finish();
}

/// Benchmarks `f` of `subject` (behind `black_box`) on the replayed
/// samples `xs`, one per iteration.
fn replay<T: Real, S>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    id: &str,
    subject: S,
    xs: &[T],
    f: impl Fn(&S, T) -> T,
) {
    let subject = black_box(subject);
    let mut cycle = Cycle::new(xs.len());
    bench(g, id, |b| {
        b.iter(|| f(&subject, black_box(xs[cycle.next_index()])))
    });
}

fn laws_of<T: Precision>(c: &mut Criterion) {
    let tr = Trajectory::<T>::record();
    let d = Design::<T>::paper();
    let mut g = c.benchmark_group(format!("reaching_{}", T::NAME));
    let sign_rate = ConstantRate::new(d.k, Sign).expect("k > 0");
    replay(&mut g, "constant_rate", sign_rate, &tr.s, |l, s| l.rate(s));
    let exp = Exponential::new(d.k, d.beta, Sign).expect("k, beta > 0");
    replay(&mut g, "exponential", exp, &tr.s, |l, s| l.rate(s));
    let pr = PowerRate::new(d.k, d.alpha).expect("valid");
    replay(&mut g, "power_rate", pr, &tr.s, |l, s| l.rate(s));
    let dp = DoublePower::new(d.k, T::c(1.5), d.k, d.alpha).expect("valid");
    replay(&mut g, "double_power", dp, &tr.s, |l, s| l.rate(s));
    let params = [("k", T::c(20.0)), ("phi", T::c(0.5)), ("q", T::one())];
    let formula = smc_core::FormulaRate::new(ADAPTIVE, &params).expect("valid");
    replay(&mut g, "adaptive_formula", formula, &tr.s, |l, s| l.rate(s));
    replay(&mut g, "adaptive_rust", Adaptive, &tr.s, |l, s| l.rate(s));
    g.finish();
}

fn switching_of<T: Precision>(c: &mut Criterion) {
    let tr = Trajectory::<T>::record();
    let omega = Design::<T>::paper().omega;
    let mut g = c.benchmark_group(format!("switching_{}", T::NAME));
    replay(&mut g, "sign", Sign, &tr.s_dot, |w, x| w.eval(x));
    let tanh = Tanh::new(omega).expect("omega > 0");
    replay(&mut g, "tanh", tanh, &tr.s_dot, |w, x| w.eval(x));
    let sat = Saturation::new(omega).expect("omega > 0");
    replay(&mut g, "saturation", sat, &tr.s_dot, |w, x| w.eval(x));
    let smooth = Smooth::new(omega).expect("omega > 0");
    replay(&mut g, "smooth", smooth, &tr.s_dot, |w, x| w.eval(x));
    g.finish();
}

fn floors_of<T: Precision>(c: &mut Criterion) {
    let tr = Trajectory::<T>::record();
    let (alpha, inv_omega) = black_box(prrl_floor_params::<T>());
    let mut g = c.benchmark_group(format!("floor_{}", T::NAME));
    let mut cycle = Cycle::new(tr.len());
    // The floor as the step meets it: the power and the tanh of each sample
    // have independent arguments (the replayed s and s'), and what carries
    // from one sample to the next is only a sum (the step's surface state
    // is a multiply-add of its inputs; it never waits for the power or the
    // tanh of the sample before). The iterations may overlap, as the
    // step's do.
    let mut acc = T::zero();
    bench(&mut g, "pow_tanh", |b| {
        b.iter(|| {
            let i = cycle.next_index();
            acc = acc + floor(alpha, inv_omega, black_box(tr.s[i]), black_box(tr.s_dot[i]));
            acc
        })
    });
    bench(&mut g, "powf", |b| {
        b.iter(|| black_box(tr.s[cycle.next_index()]).abs().powf(alpha))
    });
    bench(&mut g, "sqrt", |b| {
        b.iter(|| black_box(tr.s[cycle.next_index()]).abs().sqrt())
    });
    bench(&mut g, "tanh", |b| {
        b.iter(|| (black_box(tr.s_dot[cycle.next_index()]) * inv_omega).tanh())
    });
    // The replay alone: the index, two loads through black_box.
    bench(&mut g, "overhead", |b| {
        b.iter(|| {
            let i = cycle.next_index();
            black_box(tr.s[i]) + black_box(tr.s_dot[i])
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = common::config(Duration::from_secs(2), 50);
    targets = steps_of::<f32>, steps_of::<f64>, steps_any,
        laws_of::<f32>, laws_of::<f64>,
        switching_of::<f32>, switching_of::<f64>,
        floors_of::<f32>, floors_of::<f64>
}

/// The ratio of the PRRL step to its floor, from the estimates this run
/// wrote (medians, ns per step); benchmarks filtered out of this run are
/// reported as such rather than read from an older run.
fn summary(since: SystemTime) {
    println!();
    println!(
        "PRRL 2-SMC step against its floor (the power, a square root at alpha = 1/2, and one tanh), medians of this run:"
    );
    for p in ["f32", "f64"] {
        let step = estimates::read(&format!("step_{p}"), "prrl", since);
        let floor = estimates::read(&format!("floor_{p}"), "pow_tanh", since);
        let overhead = estimates::read(&format!("floor_{p}"), "overhead", since);
        let Some(s) = step else {
            println!("  {p}: not measured in this run");
            continue;
        };
        let target = if p == "f64" { " (target <= 40 ns)" } else { "" };
        println!("  {p}: PRRL step {:.2} ns{target}", s.median);
        if let Some(f) = floor {
            println!(
                "    floor: {:.2} ns; step / floor {:.2}",
                f.median,
                s.median / f.median
            );
        }
        if let Some(o) = overhead {
            println!("    replay overhead (index + loads): {:.2} ns", o.median);
        }
    }
}

fn main() {
    let since = SystemTime::now();
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary(since);
}
