//! The fault policy of every controller: a NaN set point (or a lost
//! sensor) never holds a non-zero command beyond the policy's hold, the
//! status says whether the command is held or 0, and the first good step
//! after the fault proceeds from the kept state.

mod strategies;

use proptest::prelude::*;
use smc_core::controller::smc::SmcConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::switching::Sign;
use smc_core::{
    Controller, DEFAULT_FAULT_HOLD_STEPS, Design, Eker2Smc, FaultPolicy, Measurement, Pid,
    PidConfig, Prrl2Smc, Reference, Smc, Status, SuperTwisting,
};

/// Every controller of the crate with `policy`, as trait objects of one
/// closure so that the test runs them all alike.
fn each_controller(policy: FaultPolicy, mut f: impl FnMut(&str, &mut dyn Controller<f64>)) {
    let d = Design::<f64>::paper();
    let so = d.second_order();
    let mut prrl = Prrl2Smc::prrl(so, d.k, d.alpha, d.omega)
        .unwrap()
        .with_fault_policy(policy);
    let mut eker = Eker2Smc::eker(so, Sign).unwrap().with_fault_policy(policy);
    let model = d.spec.model;
    let mut smc = Smc::classic(
        SmcConfig {
            model,
            lc: 80.0,
            dt: 1e-4,
            u_max: 12.0,
        },
        1.5,
        Sign,
    )
    .unwrap()
    .with_fault_policy(policy);
    let mut st = SuperTwisting::new(SuperTwistingConfig {
        model,
        lc: 80.0,
        k1: 500.0,
        k2: 1e5,
        dt: 1e-4,
        u_max: 12.0,
    })
    .unwrap()
    .with_fault_policy(policy);
    let mut pid = Pid::new(PidConfig::new(0.5, 20.0, 0.001, 1e-4, 12.0))
        .unwrap()
        .with_fault_policy(policy);
    assert_eq!(prrl.fault_policy(), policy);
    f("prrl", &mut prrl);
    f("eker", &mut eker);
    f("smc", &mut smc);
    f("super_twisting", &mut st);
    f("pid", &mut pid);
}

fn run(policy: FaultPolicy, good_before: usize, faults: usize, hold: usize) {
    each_controller(policy, |name, c| {
        let r = Reference::constant(1.0);
        let mut last = 0.0;
        for _ in 0..good_before {
            let o = c.step(&r, &Measurement::full(0.2, 0.0));
            assert!(!o.status.is_fault());
            last = o.u;
        }
        for k in 1..=faults {
            let o = c.step(&Reference::constant(f64::NAN), &Measurement::full(0.2, 0.0));
            assert!(o.status.is_fault(), "{name} step {k}: {o:?}");
            if k <= hold {
                assert_eq!(o.u, last, "{name}: held at faulted step {k}");
                assert!(!o.status.is_coasting());
            } else {
                assert_eq!(
                    o.u, 0.0,
                    "{name}: a non-zero command at faulted step {k} > {hold}"
                );
                assert!(o.status.is_coasting(), "{name}: {}", o.status);
            }
        }
        // the first good step proceeds and the count starts again
        let o = c.step(&r, &Measurement::full(0.2, 0.0));
        assert!(!o.status.is_fault() && o.u.is_finite(), "{name}: {o:?}");
        if hold > 0 && good_before > 0 {
            let o = c.step(&Reference::constant(f64::NAN), &Measurement::full(0.2, 0.0));
            assert!(!o.status.is_coasting(), "{name}: the count was not reset");
        }
    });
}

#[test]
fn the_default_holds_ten_steps_then_coasts() {
    assert_eq!(
        FaultPolicy::default(),
        FaultPolicy::HoldThenZero {
            steps: DEFAULT_FAULT_HOLD_STEPS
        }
    );
    run(
        FaultPolicy::default(),
        20,
        30,
        usize::from(DEFAULT_FAULT_HOLD_STEPS),
    );
}

#[test]
fn zero_at_once() {
    run(FaultPolicy::ZeroAtOnce, 20, 5, 0);
}

#[test]
fn a_lost_sensor_coasts_too() {
    each_controller(FaultPolicy::default(), |name, c| {
        let r = Reference::constant(1.0);
        for _ in 0..10 {
            c.step(&r, &Measurement::full(0.0, 0.0));
        }
        let mut o = c.step(&r, &Measurement::full(f64::NAN, 0.0));
        for _ in 0..DEFAULT_FAULT_HOLD_STEPS {
            o = c.step(&r, &Measurement::full(f64::NAN, 0.0));
        }
        assert_eq!(o.u, 0.0, "{name}");
        assert_eq!(o.status, Status::FAULT | Status::COASTING, "{name}");
        assert_eq!(o.status.to_string(), "FAULT|COASTING");
    });
}

fn config() -> ProptestConfig {
    strategies::config("tests/proptest-regressions/fault_policy.txt", 256)
}

proptest! {
    #![proptest_config(config())]

    /// Any hold, any run of faults, after any number of good steps: never
    /// a non-zero command beyond the hold.
    #[test]
    fn never_holds_beyond_the_policy(steps in 0u16..40, good in 0usize..50, faults in 0usize..80) {
        run(FaultPolicy::HoldThenZero { steps }, good, faults, usize::from(steps));
    }
}
