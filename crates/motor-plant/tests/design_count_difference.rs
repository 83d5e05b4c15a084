//! A design for a speed measured as an encoder's count difference (no
//! observer): on a 12 V gearmotor read at 2 kHz through a 4096-count
//! encoder, one count per sample is 29 rpm. Told the encoder
//! (`Requirements::encoder_cpr`), the design chooses the `y'` estimator's
//! time constant so that one count moves the command by at most `ks / 2`
//! (`Design::estimator_tau`), and the designed PRRL 2-SMC steps 100, 500
//! and 2000 rpm within 1 % overshoot; with the default 1 ms estimator the
//! 100 rpm step overshoots by more.

mod common;

use motor_plant::controllers::{ControllerSetup, Designed, EstimatorSpec};
use motor_plant::metrics;
use motor_plant::simulate;
use smc_core::design::feasibility::{
    DEFAULT_ESTIMATOR_TAU, ESTIMATOR_DAMPING_LIMIT, ESTIMATOR_LAG_LIMIT,
};
use smc_core::design::{
    Bandwidth, Design, RelativeUncertainty, Requirements, dmax_from_uncertainty,
};
use smc_core::{Fopdt, NominalModel};

const CPR: u32 = 4096;
const DT: f64 = 5e-4;

fn gearmotor() -> Fopdt<f64> {
    Fopdt {
        k: 0.25,
        td: 0.002,
        t: 0.035,
    }
}

/// The design of `f` from requirements only: sample period `dt` (s),
/// input limit `u_max` (V), relative uncertainty `rel` of every
/// coefficient at the operating `speed` (krpm), the fastest bandwidth, and
/// the encoder of `cpr` counts when given.
fn designed(
    f: Fopdt<f64>,
    dt: f64,
    u_max: f64,
    rel: f64,
    speed: f64,
    cpr: Option<u32>,
) -> Design<f64> {
    let model = NominalModel::from_fopdt(&f).unwrap();
    let rel = RelativeUncertainty {
        an: rel,
        bn: rel,
        cn: rel,
    };
    let dmax = dmax_from_uncertainty(&model, rel, speed, 0.0, 0.0).unwrap();
    let mut req = Requirements::new(dt, u_max, dmax, Bandwidth::Fastest);
    req.speed = Some(speed);
    req.uncertainty = Some(rel);
    req.encoder_cpr = cpr;
    Design::from_fopdt(f, &req).unwrap()
}

/// The gearmotor at 2 kHz: 12 V, 10 % uncertainty at 2000 rpm, the
/// encoder when `encoder` is set.
fn design(encoder: Option<u32>) -> Design<f64> {
    designed(gearmotor(), DT, 12.0, 0.1, 2.0, encoder)
}

/// The design's PRRL 2-SMC on the count difference, its `y'` estimator's
/// time constant `tau`.
fn prrl(d: &Design<f64>, tau: f64) -> ControllerSetup {
    let setup =
        ControllerSetup::designed(d, common::fopdt_model(&gearmotor()), Designed::Prrl, None);
    ControllerSetup {
        estimator: EstimatorSpec::FilteredDifference { tau },
        ..setup.unwrap()
    }
}

/// Overshoot (%) of the true speed on a step to `rpm`, the speed measured
/// as the count difference.
fn overshoot(setup: &ControllerSetup, rpm: f64) -> f64 {
    let sc = common::fopdt_step(&gearmotor(), rpm, DT, 0.8, CPR);
    let mut c = setup.build().expect("valid setup");
    let run = simulate(&sc, &mut c).expect("runs");
    metrics::Signal::new("y", &run.y_true)
        .and_then(|y| y.overshoot(0.0, rpm))
        .unwrap()
}

#[test]
fn the_estimator_is_chosen_for_the_count_and_the_steps_do_not_overshoot() {
    let d = design(Some(CPR));
    assert!(d.holds(), "{d}");
    let tau = d.estimator_tau();
    // the rule, from the design's numbers
    let m = &d.spec.model;
    let q = 0.06 / (f64::from(CPR) * DT);
    let want = 2.0 * q * (m.an + 6.0 * d.lambda) / (m.cn * d.ks);
    assert_eq!(tau, want.max(DEFAULT_ESTIMATOR_TAU));
    assert!(tau > 4.0 * DEFAULT_ESTIMATOR_TAU, "{tau}");
    let check = d
        .feasibility()
        .unwrap()
        .estimator
        .expect("an encoder was given");
    assert!(check.holds() && check.value == tau * d.omega_s);
    assert_eq!(check.bound, ESTIMATOR_LAG_LIMIT);
    // the encoder changes the estimator only, not the gains
    let plain = design(None);
    assert_eq!(plain.lambda, d.lambda);
    assert_eq!(plain.estimator_tau(), DEFAULT_ESTIMATOR_TAU);
    let f = plain.feasibility().unwrap();
    assert!(f.estimator.is_none() && f.estimator_damping.is_none());
    let designed =
        ControllerSetup::designed(&d, common::fopdt_model(&gearmotor()), Designed::Prrl, None);
    assert_eq!(designed.unwrap(), prrl(&d, tau));
    for rpm in [100.0, 500.0, 2000.0] {
        let ov = overshoot(&prrl(&d, tau), rpm);
        println!("{rpm} rpm: overshoot {ov:.3} % (tau {:.2} ms)", tau * 1e3);
        assert!(ov <= 1.0, "{rpm} rpm: {ov} %");
    }
    let ov = overshoot(&prrl(&d, DEFAULT_ESTIMATOR_TAU), 100.0);
    assert!(ov > 2.0, "with 1 ms: {ov} %");
}

/// The README's own motor (24 V, 125 rpm/V, 4 ms, 60 ms) at 10 kHz, 20 %
/// uncertainty at 1200 rpm, read through an encoder of `cpr` counts.
fn own_motor(cpr: u32) -> (Fopdt<f64>, Design<f64>) {
    let f = Fopdt {
        k: 0.125,
        td: 0.004,
        t: 0.06,
    };
    (f, designed(f, 1e-4, 24.0, 0.2, 1.2, Some(cpr)))
}

#[test]
fn the_estimators_lag_bounds_the_design() {
    // a 16384-count encoder: 37 rpm per count at 10 kHz; the lag at the
    // reaching bandwidth bounds it, and the steps stay within 1 %
    let (f, d) = own_motor(16_384);
    assert!(d.holds(), "{d}");
    assert_eq!(d.bandwidth_bound, Some("estimator"), "{d}");
    let e = d.feasibility().unwrap().estimator.unwrap();
    assert!(e.margin() >= 0.0 && e.margin() < 1e-6, "{e:?}");
    let setup =
        ControllerSetup::designed(&d, common::fopdt_model(&f), Designed::Prrl, None).unwrap();
    for rpm in [100.0, 500.0, 1200.0] {
        let sc = common::fopdt_step(&f, rpm, 1e-4, 0.8, 16_384);
        let run = simulate(&sc, &mut setup.build().unwrap()).unwrap();
        let ov = metrics::Signal::new("y", &run.y_true)
            .and_then(|y| y.overshoot(0.0, rpm))
            .unwrap();
        assert!(ov <= 1.0, "{rpm} rpm: {ov} %");
    }
    // 4000 counts (150 rpm per count): the estimator the noise needs lags
    // the model's damping term too much at any bandwidth; the design says
    // so (at the bound, its lag alone overshoots a step by 21 %)
    let (_, coarse) = own_motor(4000);
    assert!(!coarse.holds(), "{coarse}");
    let f = coarse.feasibility().unwrap();
    assert!(f.estimator_damping.unwrap().value > 2.0 * ESTIMATOR_DAMPING_LIMIT);
    let failing = f.first_failure().map(|c| c.name);
    assert!(
        matches!(failing, Some("estimator" | "estimator_damping")),
        "{failing:?}"
    );
    // at the slowest bandwidth only the damping term's bound fails
    assert_eq!(coarse.bandwidth_bound, Some("estimator_damping"));
}

#[test]
fn a_zero_count_encoder_is_refused() {
    let f = gearmotor();
    let mut req = Requirements::new(DT, 12.0, 50.0, Bandwidth::Lambda(40.0));
    req.encoder_cpr = Some(0);
    assert_eq!(
        Design::from_fopdt(f, &req).unwrap_err(),
        smc_core::Error::NotPositive("encoder_cpr")
    );
}
