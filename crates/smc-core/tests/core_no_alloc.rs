//! A controller step never allocates: a counting global allocator
//! (stats_alloc's instrumented system allocator) wraps this test binary,
//! and each controller is stepped through ordinary, saturated and faulted
//! samples while it counts.

use std::alloc::System;

use smc_core::controller::second_order::SecondOrderConfig;
use smc_core::controller::smc::SmcConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::switching::{Sign, Tanh};
use smc_core::{
    Controller, Eker2Smc, FilteredDifference, Levant, Measurement, NominalModel, Pid, Prrl2Smc,
    Reference, Smc, SuperTwisting, WithEstimator,
};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// The allocations and reallocations `f` makes. The counter is global,
/// and the test harness's own threads may allocate while `f` runs; that
/// noise can only add counts, so the least count over a few repetitions
/// is the count of `f` itself.
fn count_allocations(mut f: impl FnMut()) -> usize {
    (0..5)
        .map(|_| {
            let region = Region::new(GLOBAL);
            f();
            let stats = region.change();
            stats.allocations + stats.reallocations
        })
        .min()
        .unwrap_or(usize::MAX)
}

fn allocations_during<C: Controller<f64>>(c: &mut C) -> usize {
    let samples = [
        (Reference::constant(1.0), Measurement::full(0.0, 0.0)),
        (Reference::new(1.0, 5.0, -3.0), Measurement::full(0.3, 20.0)),
        (Reference::constant(1e6), Measurement::full(0.0, 0.0)),
        (Reference::constant(f64::NAN), Measurement::full(0.0, 0.0)),
        (Reference::constant(1.0), Measurement::speed(0.2)),
        (
            Reference::constant(1.0),
            Measurement::full(f64::INFINITY, 0.0),
        ),
        (Reference::constant(1.0), Measurement::count(12_345)),
        (Reference::constant(1.0), Measurement::count(u32::MAX)),
        (Reference::constant(f64::NAN), Measurement::count(7)),
    ];
    count_allocations(|| {
        for _ in 0..100 {
            for (r, m) in &samples {
                let out = c.step(r, m);
                c.applied(std::hint::black_box(out.u));
            }
        }
        c.reset();
    })
}

#[test]
fn no_controller_step_allocates() {
    let so = SecondOrderConfig::paper(10.0, 0.05, 0.5, 1e-4, 12.0);
    let model = NominalModel::paper();
    let mut prrl = Prrl2Smc::prrl(so, 20.0, 0.5, 50.0).unwrap();
    let mut eker = Eker2Smc::eker(so, Sign).unwrap();
    let mut eker_tanh = Eker2Smc::eker(so, Tanh::new(50.0).unwrap()).unwrap();
    let mut smc = Smc::classic(
        SmcConfig {
            model,
            lc: 50.0,
            dt: 1e-4,
            u_max: 12.0,
        },
        0.5,
        Sign,
    )
    .unwrap();
    let mut st = SuperTwisting::new(SuperTwistingConfig {
        model,
        lc: 50.0,
        k1: 30.0,
        k2: 100.0,
        dt: 1e-4,
        u_max: 12.0,
    })
    .unwrap();
    assert_eq!(allocations_during(&mut prrl), 0, "PRRL 2-SMC");
    assert_eq!(allocations_during(&mut eker), 0, "Eker 2-SMC (sign)");
    assert_eq!(allocations_during(&mut eker_tanh), 0, "Eker 2-SMC (tanh)");
    assert_eq!(allocations_during(&mut smc), 0, "first-order SMC");
    assert_eq!(allocations_during(&mut st), 0, "super-twisting");
    let fopdt = smc_core::Fopdt::paper();
    let zn = smc_core::tuning::ultimate_gain(&fopdt, smc_core::tuning::ZnRule::Pid).unwrap();
    let mut pid = Pid::new(zn.pid_config(1e-4, 12.0).unwrap()).unwrap();
    assert_eq!(allocations_during(&mut pid), 0, "PID");
    let mut estimated = WithEstimator::new(prrl, FilteredDifference::new(1e-4, 1e-3).unwrap());
    assert_eq!(allocations_during(&mut estimated), 0, "PRRL with estimator");
    let mut levant = WithEstimator::new(eker, Levant::new(1e4, 1e-4).unwrap());
    assert_eq!(allocations_during(&mut levant), 0, "Eker with Levant");
    let enc = smc_core::Encoder::new(65_536, 16).unwrap();
    let d = smc_core::Design::<f64>::paper();
    let model_obs = smc_core::ModelObserver::designed(&d, enc).unwrap();
    let mut observed = smc_core::Observed::new(prrl, model_obs).unwrap();
    assert_eq!(
        allocations_during(&mut observed),
        0,
        "PRRL with the model observer"
    );
    let pll = smc_core::TrackingObserver::new(enc, 1e-4, 1000.0).unwrap();
    let mut tracked = smc_core::Observed::new(eker_tanh, pll).unwrap();
    assert_eq!(
        allocations_during(&mut tracked),
        0,
        "Eker with the tracking observer"
    );
    // the counter works: a Vec allocates
    assert!(
        count_allocations(|| {
            std::hint::black_box(vec![1u8; 16]);
        }) > 0
    );
}
