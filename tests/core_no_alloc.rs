//! A controller step never allocates: a counting global allocator wraps the
//! system one in this test binary, and each controller is stepped through
//! ordinary, saturated and faulted samples with the counter armed.
//!
//! The counter is armed for the test's own thread only: other threads of
//! the process (presumably the harness's) may allocate while a test runs,
//! and a count of 4 failed this test once in a CI dry run when every
//! allocation of the process was counted.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use smc_core::controller::second_order::SecondOrderConfig;
use smc_core::controller::smc::SmcConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::switching::{Sign, Tanh};
use smc_core::{
    Controller, Eker2Smc, FilteredDifference, Levant, Measurement, NominalModel, Pid, Prrl2Smc,
    Reference, Smc, SuperTwisting, WithEstimator,
};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // const-initialised and without a destructor, so reading it from the
    // allocator never allocates
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

/// Counts the allocations `f` makes on this thread.
fn count_allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCS.load(Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    ALLOCS.load(Ordering::SeqCst) - before
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.try_with(Cell::get).unwrap_or(false) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
