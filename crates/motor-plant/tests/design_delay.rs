//! The delay condition of a design (`smc_core::design::feasibility`, the
//! small-gain index of the reaching loop against the delay the model
//! leaves out) in closed loop: on a 12 V gearmotor with a true dead time
//! of 2 ms, seen through a 4096-count encoder by the model observer, the
//! fastest design the conditions allow steps without overshoot and with a
//! calm command, and the command grows with the index past the bound:
//! twice the fastest bandwidth (index 1.9) oscillates. The `scan` test
//! (ignored; run it with `--ignored --nocapture`) prints the table of
//! docs/DESIGN.md.

mod common;

use motor_plant::controllers::{ControllerSetup, Designed};
use motor_plant::metrics::{self, ChatteringMetrics};
use motor_plant::simulate;
use smc_core::design::feasibility::delay_index;
use smc_core::design::{Bandwidth, Design, Requirements};
use smc_core::{Encoder, Fopdt};

const CPR: u32 = 4096;

fn gearmotor() -> Fopdt<f64> {
    Fopdt {
        k: 0.25,
        td: 0.002,
        t: 0.035,
    }
}

fn design(dt: f64, bandwidth: Bandwidth<f64>) -> Design<f64> {
    let mut req = Requirements::new(dt, 12.0, 50.0, bandwidth);
    req.speed = Some(0.5);
    Design::from_fopdt(gearmotor(), &req).expect("design")
}

/// The design's PRRL 2-SMC fed by the model observer.
fn prrl(d: &Design<f64>) -> ControllerSetup {
    let enc = Encoder::new(CPR, 16).unwrap();
    ControllerSetup::designed(
        d,
        common::fopdt_model(&gearmotor()),
        Designed::Prrl,
        Some(enc),
    )
    .unwrap()
}

/// Overshoot (%) and steady std(u) (V) of a 500 rpm step on the FOPDT
/// with its true dead time.
fn step(d: &Design<f64>) -> (f64, f64) {
    let sc = common::fopdt_step(&gearmotor(), 500.0, d.spec.dt, 0.6, CPR);
    let setup = prrl(d);
    setup.check_sensor(&sc.sensor).expect("matching encoder");
    let mut c = setup.build().expect("valid setup");
    let run = simulate(&sc, &mut c).expect("runs");
    let ov = metrics::Signal::new("y", &run.y_true)
        .and_then(|y| y.overshoot(0.0, 500.0))
        .unwrap();
    let std_u = ChatteringMetrics::compute(&run.t, &run.u, &run.s, 0.4, 50.0, Default::default())
        .std_u
        .unwrap();
    (ov, std_u)
}

#[test]
fn the_fastest_design_is_bounded_by_the_delay_and_does_not_ring() {
    for dt in [5e-4, 1e-4] {
        let d = design(dt, Bandwidth::Fastest);
        assert!(d.holds(), "{d}");
        let index = delay_index(d.omega_s, dt, Some(0.002));
        let (ov, std_u) = step(&d);
        println!(
            "dt {dt}: lambda {:.1} rad/s bounded by {:?}, index {index:.3}: overshoot {ov:.2} %, std(u) {std_u:.4} V",
            d.lambda, d.bandwidth_bound
        );
        assert_eq!(d.bandwidth_bound, Some("delay"));
        assert!(ov <= 1.0, "overshoot {ov} %");
        // 2 kHz: a count is 29 rpm, which the observer smooths to 0.07 V
        assert!(std_u <= 0.1, "std(u) {std_u} V");
    }
}

#[test]
fn past_the_bound_the_loop_rings() {
    for dt in [5e-4, 1e-4] {
        let fastest = design(dt, Bandwidth::Fastest);
        let d = design(dt, Bandwidth::Lambda(2.0 * fastest.lambda));
        let index = delay_index(d.omega_s, dt, Some(0.002));
        assert!(!d.holds() && index > 1.0, "{d}");
        let (ov, std_u) = step(&d);
        println!(
            "dt {dt}: lambda {:.1} rad/s, index {index:.3}: overshoot {ov:.2} %, std(u) {std_u:.4} V",
            d.lambda
        );
        let (ov0, std0) = step(&fastest);
        assert!(
            std_u > 8.0 * std0 && ov > ov0 + 5.0,
            "{ov} % {std_u} V vs {ov0} % {std0} V"
        );
    }
}

#[test]
#[ignore = "a scan for the docs: cargo test -p motor-plant --test design_delay -- --ignored --nocapture"]
fn scan() {
    for dt in [5e-4, 1e-4] {
        let fastest = design(dt, Bandwidth::Fastest);
        for r in [0.5, 0.7, 0.85, 1.0, 1.15, 1.3, 1.5, 2.0] {
            let d = design(dt, Bandwidth::Lambda(r * fastest.lambda));
            let index = delay_index(d.omega_s, dt, Some(0.002));
            let (ov, std_u) = step(&d);
            println!(
                "dt {dt}: {r} x {:.1} = {:.1} rad/s, index {index:.3}: overshoot {ov:.2} %, std(u) {std_u:.4} V",
                fastest.lambda, d.lambda
            );
        }
    }
}
