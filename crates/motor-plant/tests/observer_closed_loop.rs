//! The encoder observers in closed loop on the two-inertia drive through a
//! 16-bit encoder (the paper's `drive` plant): the targets of the observer
//! work, asserted, for the designed PRRL 2-SMC with the model-based
//! observer at 10 kHz and, with the same rules, for a 2048-line encoder
//! (8192 counts/rev) at 5 kHz. The figures themselves are in
//! docs/RESULTS.md (`python -m smc paper`, its observer study).

mod common;

use motor_plant::controllers::{ControllerSetup, ControllerSpec, Float, ObserverSpec};
use motor_plant::metrics::{self, ChatteringMetrics};
use motor_plant::paper::PaperPlant;
use motor_plant::{Run, Scenario, simulate};

fn drive_step(cpr: u32, dt: f64) -> Scenario {
    let mut sc = common::paper_scenario("step", PaperPlant::Drive, 1.0);
    sc.dt = dt;
    sc.sensor.encoder_cpr = Some(cpr);
    sc
}

fn run(sc: &Scenario, setup: &ControllerSetup) -> Run {
    setup.check_sensor(&sc.sensor).expect("matching encoder");
    let mut c = setup.build().expect("valid setup");
    simulate(sc, &mut c).expect("runs")
}

fn steady(run: &Run) -> ChatteringMetrics {
    ChatteringMetrics::compute(&run.t, &run.u, &run.s, 0.4, 50.0, Default::default())
}

/// The mean of `r - y_true` (rpm) over the last `fraction` of the run.
fn steady_error(run: &Run, fraction: f64) -> f64 {
    let w = metrics::steady_window(&run.t, fraction).unwrap();
    let n = w.len() as f64;
    run.r[w.clone()]
        .iter()
        .zip(&run.y_true[w])
        .map(|(r, y)| r - y)
        .sum::<f64>()
        / n
}

/// The model observer on the encoder of `sc`, its disturbance estimate
/// fed forward or not.
fn model_observer(sc: &Scenario, feed_forward: bool) -> ObserverSpec {
    ObserverSpec::Model {
        cpr: sc.sensor.encoder_cpr.unwrap(),
        counter_bits: sc.sensor.counter_bits,
        counter_modulus: None,
        bandwidth: None,
        feed_forward,
    }
}

#[test]
fn prrl_with_the_model_observer_meets_the_targets() {
    let sc = drive_step(65_536, 1e-4);
    let base = ControllerSetup::new(ControllerSpec::prrl());
    let baseline = run(&sc, &base);
    let observed = run(&sc, &base.with_observer(model_observer(&sc, false)));
    let (b, o) = (steady(&baseline), steady(&observed));
    let std_u = o.std_u.unwrap();
    let index = o.chattering_index.unwrap();
    assert!(std_u <= 0.01, "std(u) {std_u} V");
    assert!(index <= 100.0, "chattering index {index} V/s");
    // the baseline chatters: the observer is what makes the difference
    assert!(b.std_u.unwrap() > 50.0 * std_u, "{b:?} vs {o:?}");
    let y = metrics::Series::new(&observed.t, "y", &observed.y_true).unwrap();
    let settle = y.settling_time(0.0, 1000.0, 0.02).unwrap();
    let overshoot = y.signal().overshoot(0.0, 1000.0).unwrap();
    let err = steady_error(&observed, 0.4);
    assert!(settle <= 0.055, "settling {settle} s");
    assert!(overshoot <= 1.0, "overshoot {overshoot} %");
    assert!(err.abs() <= 0.5, "steady error of the true speed {err} rpm");
    // every step was fed by the observer
    let flag = smc_core::Status::ESTIMATED_SPEED.0;
    assert!(observed.status.iter().all(|s| s & flag == flag));
}

#[test]
fn same_rules_at_5_khz_with_a_2048_line_encoder() {
    let sc = drive_step(8192, 2e-4);
    let setup = ControllerSetup {
        dt: 2e-4,
        ..ControllerSetup::new(ControllerSpec::prrl())
    }
    .with_observer(model_observer(&sc, false));
    let observed = run(&sc, &setup);
    let std_u = steady(&observed).std_u.unwrap();
    let err = steady_error(&observed, 0.4);
    assert!(std_u <= 0.05, "std(u) {std_u} V");
    assert!(err.abs() <= 1.0, "steady error {err} rpm");
}

#[test]
fn load_step_on_the_drive_is_rejected() {
    let case = common::paper_case("load", PaperPlant::DriveObserver, 1.0);
    let setup = ControllerSetup {
        observer: case.observer,
        ..ControllerSetup::new(ControllerSpec::prrl())
    };
    let r = run(&case.scenario, &setup);
    let at = case.disturbance_at.unwrap();
    let rec = metrics::Series::new(&r.t, "y", &r.y_true)
        .and_then(|y| y.disturbance_recovery(1500.0, at, 0.02 * 1500.0))
        .expect("recovers");
    assert!(rec.recovery_time.is_finite(), "{rec:?}");
    let end = *r.y_true.last().unwrap();
    assert!((end - 1500.0).abs() <= 0.02 * 1500.0, "{end}");
}

#[test]
fn a_mismatched_encoder_is_refused() {
    let sc = drive_step(65_536, 1e-4);
    for (cpr, counter_bits, name) in [
        (8192, 16, "sensor.encoder_cpr"),
        (65_536, 32, "sensor.counter_bits"),
    ] {
        let observer = ObserverSpec::Model {
            cpr,
            counter_bits,
            counter_modulus: None,
            bandwidth: None,
            feed_forward: false,
        };
        let setup = ControllerSetup::new(ControllerSpec::prrl()).with_observer(observer);
        let err = setup.check_sensor(&sc.sensor).unwrap_err();
        assert!(err.to_string().contains(name), "{err}");
        // the entry points that take a built controller refuse it too,
        // before anything runs, in either precision
        let mut run = motor_plant::Run::default();
        let mut built = setup.build().expect("valid");
        let err = motor_plant::simulate_any_into(&sc, &mut built, &mut run).unwrap_err();
        assert!(err.to_string().contains(name), "{err}");
        for float in [Float::F64, Float::F32] {
            let mut any = setup.with_float(float).build_any().expect("valid");
            let err = motor_plant::simulate_built_into(&sc, &mut any, &mut run).unwrap_err();
            assert!(err.to_string().contains(name), "{err}");
        }
        assert!(run.t.is_empty(), "nothing ran");
    }
    // a sensor without an encoder
    let setup = ControllerSetup::new(ControllerSpec::prrl()).with_observer(ObserverSpec::Model {
        cpr: 65_536,
        counter_bits: 16,
        counter_modulus: None,
        bandwidth: None,
        feed_forward: false,
    });
    let plain = motor_plant::Scenario::default();
    let mut built = setup.build().expect("valid");
    let err = motor_plant::simulate_any_into(&plain, &mut built, &mut motor_plant::Run::default())
        .unwrap_err();
    assert!(err.to_string().contains("sensor.encoder_cpr"), "{err}");
}

/// The disturbance feed-forward removes the load at the observer's
/// bandwidth: on the drive's load step, the PRRL 2-SMC without it still
/// carries an offset at the end of the run (the paper's `ki = 2` integral
/// is slow), with it the true speed is back at the set point.
#[test]
fn disturbance_feed_forward_removes_the_load_offset() {
    let case = common::paper_case("load", PaperPlant::DriveObserver, 1.0);
    let offset = |ff: bool| {
        let sc = &case.scenario;
        let setup =
            ControllerSetup::new(ControllerSpec::prrl()).with_observer(model_observer(sc, ff));
        let r = run(sc, &setup);
        let err = steady_error(&r, 0.1);
        let rec = metrics::Series::new(&r.t, "y", &r.y_true)
            .and_then(|y| y.disturbance_recovery(1500.0, case.disturbance_at.unwrap(), 3.0))
            .ok();
        (err, rec)
    };
    let (plain, plain_rec) = offset(false);
    let (ff, ff_rec) = offset(true);
    println!("load offset {plain} rpm -> {ff} rpm; recovery {plain_rec:?} -> {ff_rec:?}");
    assert!(plain.abs() > 2.0, "{plain}");
    assert!(ff.abs() < 0.5, "{ff}");
    // back within 0.2 % (3 rpm) with the feed-forward; never without
    assert!(plain_rec.is_none(), "{plain_rec:?}");
    let rec = ff_rec.expect("recovers with the feed-forward");
    assert!(rec.recovery_time < 0.1, "{rec:?}");
}
