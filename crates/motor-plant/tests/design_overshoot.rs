//! A design from requirements steps its own nominal model without
//! overshoot: the 2-SMC controllers of a design start on the surface
//! (`SecondOrderConfig::on_surface`), so a step from rest follows the
//! critically damped error `e0 (1 + lambda t) e^(-lambda t)` of the
//! surface, which never crosses zero. With the integral started at zero
//! (the paper's start) the same gains undershoot the error by about
//! `e^-2` = 13.5 % by construction, plus what the reaching phase adds.

use motor_plant::metrics::Signal;
use motor_plant::reference::ReferenceSpec;
use motor_plant::{PlantSpec, Scenario, simulate};
use smc_core::design::{Bandwidth, Design, Requirements};
use smc_core::spec::ModelSpec;
use smc_core::{Controller, Fopdt, NominalModel};

/// The README's own motor: 125 rpm/V, 4 ms, 60 ms, 24 V; rated 2000 rpm.
fn own_motor() -> Fopdt<f64> {
    Fopdt {
        k: 0.125,
        td: 0.004,
        t: 0.06,
    }
}

fn nominal_step(f: &Fopdt<f64>, final_rpm: f64) -> Scenario {
    Scenario {
        plant: PlantSpec::Nominal {
            model: ModelSpec::FromFopdt {
                k: f.k,
                td: f.td,
                t: f.t,
            },
        },
        reference: ReferenceSpec::Step {
            initial: 0.0,
            final_value: final_rpm,
            at: 0.0,
        },
        duration: 0.5,
        actuator_limit: None,
        ..Scenario::default()
    }
}

fn overshoot<C: Controller<f64>>(sc: &Scenario, c: &mut C, final_rpm: f64) -> f64 {
    let run = simulate(sc, c).expect("runs");
    Signal::new("y", &run.y_true)
        .and_then(|y| y.overshoot(0.0, final_rpm))
        .expect("overshoot")
}

fn design(lambda: f64) -> Design<f64> {
    let req = Requirements::new(1e-4, 24.0, 100.0, Bandwidth::Lambda(lambda));
    Design::from_fopdt(own_motor(), &req).expect("design")
}

#[test]
fn designed_2smc_steps_from_5_to_100_percent_without_overshoot() {
    let f = own_motor();
    let d = design(40.0);
    assert!(d.spec.on_surface);
    for step in [100.0, 500.0, 1000.0, 2000.0] {
        let sc = nominal_step(&f, step);
        let prrl = overshoot(&sc, &mut d.prrl().unwrap(), step);
        let eker = overshoot(&sc, &mut d.eker().unwrap(), step);
        println!("{step} rpm: overshoot PRRL {prrl:.4} %, Eker {eker:.4} %");
        assert!(prrl <= 1.0, "PRRL, {step} rpm: {prrl} %");
        assert!(eker <= 1.0, "Eker, {step} rpm: {eker} %");
    }
}

#[test]
fn the_error_follows_the_critically_damped_surface() {
    // e(t) = e0 (1 + lambda t) e^(-lambda t) on the nominal model, to the
    // discretisation's O(dt)
    let f = own_motor();
    let d = design(40.0);
    let sc = nominal_step(&f, 500.0);
    let run = simulate(&sc, &mut d.prrl().unwrap()).unwrap();
    let mut worst: f64 = 0.0;
    for (t, y) in run.t.iter().zip(&run.y_true) {
        let x = d.lambda * t;
        let e = 500.0 * (1.0 + x) * (-x).exp();
        worst = worst.max((500.0 - y - e).abs());
    }
    // 0.5 % of the step (the sample period is lambda dt = 0.004 of the
    // time constant)
    assert!(worst < 2.5, "largest deviation {worst} rpm");
}

#[test]
fn started_with_a_zero_integral_the_same_gains_overshoot() {
    let f = own_motor();
    let d = design(40.0);
    let mut cfg = d.second_order();
    cfg.on_surface = false;
    let mut c = smc_core::Prrl2Smc::prrl(cfg, d.k, d.alpha, d.omega).unwrap();
    let ov = overshoot(&nominal_step(&f, 500.0), &mut c, 500.0);
    assert!(ov > 10.0, "{ov} %");
}

#[test]
fn on_surface_is_refused_without_an_integral_or_a_bumpless_start() {
    let mut cfg = design(40.0).second_order();
    cfg.ki = 0.0;
    let err = smc_core::Prrl2Smc::prrl(cfg, 20.0, 0.5, 1.0).unwrap_err();
    assert_eq!(
        err,
        smc_core::Error::Inconsistent {
            name: "on_surface",
            why: "the start on the surface places the error integral: it needs ki > 0",
        }
    );
    let mut cfg = design(40.0).second_order();
    cfg.bumpless = false;
    let err = smc_core::Eker2Smc::eker(cfg, smc_core::Sign).unwrap_err();
    assert!(matches!(
        err,
        smc_core::Error::Inconsistent {
            name: "on_surface",
            ..
        }
    ));
    // the nominal model of the design is the FOPDT's
    assert_eq!(
        design(40.0).spec.model,
        NominalModel::from_fopdt(&own_motor()).unwrap()
    );
}
