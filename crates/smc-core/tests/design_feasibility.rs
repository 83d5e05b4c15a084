//! The feasibility report of a design from requirements: each case a new
//! user met with a design that said it held and could not be driven, and
//! the bandwidth chosen for the user.

use smc_core::design::feasibility::{DELAY_INDEX_LIMIT, SAMPLING_LIMIT, delay_index};
use smc_core::design::{
    Bandwidth, Design, RelativeUncertainty, Requirements, dmax_from_uncertainty,
};
use smc_core::{Fopdt, NominalModel};

/// A 12 V gearmotor: 250 rpm/V, 2 ms dead time, 35 ms time constant.
fn gearmotor() -> Fopdt<f64> {
    Fopdt {
        k: 0.25,
        td: 0.002,
        t: 0.035,
    }
}

fn uncertain(rel: f64, speed: f64, dt: f64, u_max: f64, bw: Bandwidth<f64>) -> Requirements<f64> {
    let m = NominalModel::from_fopdt(&gearmotor()).unwrap();
    let u = RelativeUncertainty {
        an: rel,
        bn: rel,
        cn: rel,
    };
    let dmax = dmax_from_uncertainty(&m, u, speed, 0.0, 0.0).unwrap();
    let mut req = Requirements::new(dt, u_max, dmax, bw);
    req.speed = Some(speed);
    req.uncertainty = Some(u);
    req
}

fn failing(d: &Design<f64>) -> Vec<&'static str> {
    d.feasibility()
        .unwrap()
        .checks()
        .filter(|c| !c.holds())
        .map(|c| c.name)
        .collect()
}

#[test]
fn a_sound_design_holds() {
    // 1500 rpm at +-20 %: at most 6 V * 1.2 / 0.8 = 9 V at steady state
    let req = uncertain(0.2, 1.5, 1e-4, 12.0, Bandwidth::Lambda(40.0));
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    assert!(d.holds(), "{d}");
    let f = d.feasibility().unwrap();
    // every condition evaluated
    let names: Vec<_> = f.checks().map(|c| c.name).collect();
    assert_eq!(
        names,
        [
            "lambda1",
            "ks",
            "uncertainty",
            "speed",
            "command",
            "sampling",
            "delay"
        ]
    );
    assert_eq!(f.get("sampling").unwrap().value, 80.0 * 1e-4);
    let text = format!("{d}");
    assert!(text.contains("condition ks > Dmax/Cn"), "{text}");
    assert!(!text.contains("FAILS"), "{text}");
}

#[test]
fn an_uncertainty_typo_fails_on_the_command() {
    // 25 for 0.25: ks = 1.2 Dmax / Cn is hundreds of volts
    let req = uncertain(25.0, 2.0, 1e-4, 12.0, Bandwidth::Lambda(40.0));
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    assert!(
        d.report().unwrap().holds(),
        "the gain conditions alone hold"
    );
    assert!(d.ks > 100.0, "{}", d.ks);
    let fails = failing(&d);
    assert!(
        fails.contains(&"uncertainty") && fails.contains(&"command"),
        "{fails:?}"
    );
    assert!(!d.holds());
}

#[test]
fn an_uncertainty_that_may_flip_the_gain_fails() {
    let req = uncertain(1.5, 2.0, 1e-4, 12.0, Bandwidth::Lambda(40.0));
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    let f = d.feasibility().unwrap();
    let u = f.uncertainty.unwrap();
    assert!(!u.holds() && u.value == 1.5 && u.bound == 1.0);
    assert_eq!(f.command.unwrap().value, f64::INFINITY);
}

#[test]
fn too_small_an_input_limit_fails_on_the_command() {
    // 2000 rpm at 250 rpm/V needs 8 V at steady state alone
    let req = uncertain(0.2, 2.0, 1e-4, 5.0, Bandwidth::Lambda(40.0));
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    assert_eq!(failing(&d), ["speed", "command"]);
    let c = d.feasibility().unwrap().command.unwrap();
    assert!(c.value > 10.0 && c.bound == 5.0 / 1.2, "{c:?}");
}

#[test]
fn an_unreachable_speed_fails() {
    // 50000 rpm on the paper's 822 rpm/V motor at 12 V: about 61 V
    let m = NominalModel::<f64>::paper();
    let mut req = Requirements::new(1e-4, 12.0, 800.0, Bandwidth::Lambda(40.0));
    req.speed = Some(50.0);
    let d = Design::from_requirements(m, None, &req).unwrap();
    let s = d.feasibility().unwrap().speed.unwrap();
    assert!(!s.holds());
    assert!((s.bound - 12.0 * m.cn / m.bn).abs() < 1e-12);
    assert!((50.0 * m.bn / m.cn - 60.8).abs() < 0.1);
}

#[test]
fn a_bandwidth_beyond_the_sample_rate_fails() {
    let req = uncertain(0.2, 2.0, 1e-4, 12.0, Bandwidth::Lambda(1e6));
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    let f = d.feasibility().unwrap();
    assert!((f.sampling.value - 200.0).abs() < 1e-9, "{:?}", f.sampling);
    assert!(!f.sampling.holds() && !f.delay.holds());
    // 300 to 1000 rad/s at 2 kHz with a 2 ms dead time
    for bw in [300.0, 500.0, 1000.0] {
        let req = uncertain(0.2, 2.0, 5e-4, 12.0, Bandwidth::Lambda(bw));
        let d = Design::from_fopdt(gearmotor(), &req).unwrap();
        let fails = failing(&d);
        assert!(
            fails.contains(&"sampling") && fails.contains(&"delay"),
            "{bw}: {fails:?}"
        );
    }
}

#[test]
fn the_fastest_bandwidth_sits_on_its_bounding_condition() {
    // 2 kHz, 2 ms dead time: the command, the sampling limit
    // (omega_s dt = 0.125 at lambda = 125 rad/s) or the delay bounds it
    let req = uncertain(0.2, 1.5, 5e-4, 12.0, Bandwidth::Fastest);
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    assert!(d.holds(), "{d}");
    let bound = d.bandwidth_bound.expect("records its bound");
    let f = d.feasibility().unwrap();
    let c = f.get(bound).unwrap();
    assert!(c.margin() < 1e-9 * c.bound.abs().max(1.0), "{bound}: {c:?}");
    // a little faster fails that condition
    let mut faster = req;
    faster.bandwidth = Bandwidth::Lambda(d.lambda * 1.001);
    let f2 = Design::from_fopdt(gearmotor(), &faster).unwrap();
    assert!(!f2.feasibility().unwrap().get(bound).unwrap().holds());
    println!("2 kHz: lambda {} rad/s, bounded by {bound}", d.lambda);
    // the sampling limit, or the delay below it
    assert!(d.lambda <= SAMPLING_LIMIT / (2.0 * 5e-4) * (1.0 + 1e-12));

    // 10 kHz: the dead time's delay or the command bounds it
    let req = uncertain(0.2, 1.5, 1e-4, 12.0, Bandwidth::Fastest);
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    assert!(d.holds(), "{d}");
    let bound = d.bandwidth_bound.unwrap();
    println!("10 kHz: lambda {} rad/s, bounded by {bound}", d.lambda);
    assert!(bound == "delay" || bound == "command", "{bound}");
    assert!(
        delay_index(d.omega_s, 1e-4, Some(0.002)) <= DELAY_INDEX_LIMIT * (1.0 + 1e-12),
        "{d}"
    );
}

#[test]
fn a_design_that_cannot_hold_says_why() {
    // no bandwidth reaches 2000 rpm at 5 V
    let req = uncertain(0.2, 2.0, 1e-4, 5.0, Bandwidth::Fastest);
    let d = Design::from_fopdt(gearmotor(), &req).unwrap();
    assert!(!d.holds());
    assert_eq!(d.bandwidth_bound, Some("speed"));
    // the bandwidth still fits the sample period and the delay
    let f = d.feasibility().unwrap();
    assert!(f.sampling.holds() && f.delay.holds(), "{d}");
    assert!(d.lambda > 1.0, "{}", d.lambda);
}

#[test]
fn the_paper_preset_holds_and_has_no_envelope() {
    let d = Design::<f64>::paper();
    assert!(d.envelope.is_none() && d.bandwidth_bound.is_none());
    assert!(d.holds());
    let f = d.feasibility().unwrap();
    assert!(f.command.is_none() && f.speed.is_none() && f.uncertainty.is_none());
    assert!(!d.spec.on_surface);
}

#[test]
fn envelope_errors_name_the_parameter() {
    let m = NominalModel::<f64>::paper();
    let mut req = Requirements::new(1e-4, 12.0, 800.0, Bandwidth::Fastest);
    req.speed = Some(f64::NAN);
    assert_eq!(
        Design::from_requirements(m, None, &req).unwrap_err(),
        smc_core::Error::NonFinite("speed")
    );
    let mut req = Requirements::new(1e-4, 12.0, 800.0, Bandwidth::Lambda(40.0));
    req.dead_time = Some(-1e-3);
    assert_eq!(
        Design::from_requirements(m, None, &req).unwrap_err(),
        smc_core::Error::Negative("dead_time")
    );
    req.dead_time = None;
    req.uncertainty = Some(RelativeUncertainty {
        an: 0.1,
        bn: -0.1,
        cn: 0.1,
    });
    assert_eq!(
        Design::from_requirements(m, None, &req).unwrap_err(),
        smc_core::Error::Negative("uncertainty.bn")
    );
}
