//! A counter of any modulus in closed loop: the two-inertia drive with a
//! 1000-line encoder (4000 counts per revolution) whose timer reloads at
//! 3999, so that the count is the shaft's angle and wraps every
//! revolution, read at 10 kHz by the designed PRRL 2-SMC through the
//! model-based observer (and the supervisor): the loop runs exactly as
//! through a 16-bit counter, whose count wraps 16 times less often.

mod common;

use motor_plant::controllers::{ControllerSetup, ControllerSpec, ObserverSpec};
use motor_plant::paper::PaperPlant;
use motor_plant::sensor::SensorSpec;
use motor_plant::{Run, Scenario, simulate};
use smc_core::spec::SupervisionSpec;

const CPR: u32 = 4000;

/// The drive's step to 1000 rpm, for `duration` s, on a 4000-count encoder
/// read through a 16-bit counter that counts modulo `modulus` (`None`:
/// 65,536).
fn drive_step(modulus: Option<u32>, duration: f64) -> Scenario {
    let mut sc = common::paper_scenario("step", PaperPlant::Drive, 1.0);
    sc.duration = duration;
    sc.sensor.encoder_cpr = Some(CPR);
    sc.sensor.counter_bits = 16;
    sc.sensor.counter_modulus = modulus;
    sc
}

fn observer(modulus: Option<u32>, model: bool) -> ObserverSpec {
    if model {
        ObserverSpec::Model {
            cpr: CPR,
            counter_bits: 16,
            counter_modulus: modulus,
            bandwidth: None,
            feed_forward: false,
        }
    } else {
        ObserverSpec::Tracking {
            cpr: CPR,
            counter_bits: 16,
            counter_modulus: modulus,
            bandwidth: None,
        }
    }
}

fn run(sc: &Scenario, setup: &ControllerSetup) -> Run {
    setup.check_sensor(&sc.sensor).expect("matching encoder");
    let mut c = setup.build().expect("valid setup");
    simulate(sc, &mut c).expect("runs")
}

/// The speed the controller was fed, rpm: the set point less the error it
/// computed from the observer's estimate.
fn estimated(run: &Run) -> Vec<f64> {
    run.r
        .iter()
        .zip(&run.e)
        .map(|(r, e)| r - 1000.0 * e)
        .collect()
}

/// Modulo 4000 (about 33 wraps in 2 s at 1000 rpm) the loop is the one
/// of the 16-bit counter (2 wraps) bit for bit, with each observer,
/// supervised or not, and the observer's speed equals the true speed to
/// within a fraction of the count's resolution in steady state.
#[test]
fn modulo_cpr_tracks_1000_rpm_as_the_16_bit_counter_does() {
    let (a, b) = (drive_step(None, 2.0), drive_step(Some(CPR), 2.0));
    for model in [true, false] {
        for supervised in [false, true] {
            let setup = |m| {
                let s =
                    ControllerSetup::new(ControllerSpec::prrl()).with_observer(observer(m, model));
                if supervised {
                    s.with_supervision(SupervisionSpec::default())
                } else {
                    s
                }
            };
            let ra = run(&a, &setup(None));
            let rb = run(&b, &setup(Some(CPR)));
            let what = format!("model {model}, supervised {supervised}");
            assert_eq!(ra.len(), 20_000, "{what}");
            assert_eq!(ra.u, rb.u, "{what}");
            assert_eq!(ra.e, rb.e, "{what}");
            assert_eq!(ra.y_true, rb.y_true, "{what}");
            assert_eq!(ra.status, rb.status, "{what}");
            // the modulo counter wrapped many times; nothing tripped
            let flag = smc_core::Status::SENSOR_FAULT.0;
            assert!(rb.status.iter().all(|s| s & flag == 0), "{what}");
            let revs: f64 = rb.y_true.iter().sum::<f64>() / 60.0 * 1e-4;
            assert!(revs > 30.0, "{revs} revolutions");
            // steady state: 1000 rpm, estimated as it is
            let est = estimated(&rb);
            let w = 10_000..20_000;
            let n = w.len() as f64;
            let mean_true = rb.y_true[w.clone()].iter().sum::<f64>() / n;
            let mean_err = w.clone().map(|k| est[k] - rb.y_true[k]).sum::<f64>() / n;
            let worst = w
                .clone()
                .map(|k| (est[k] - rb.y_true[k]).abs())
                .fold(0.0, f64::max);
            assert!((mean_true - 1000.0).abs() < 1.0, "{what}: {mean_true} rpm");
            // one count per sample is 15 rpm here; the tracking observer
            // knows nothing of the plant and follows its ripple less well
            let worst_max = if model { 3.0 } else { 8.0 };
            assert!(mean_err.abs() < 0.05, "{what}: mean error {mean_err} rpm");
            assert!(worst < worst_max, "{what}: worst error {worst} rpm");
        }
    }
}

/// The sensor's raw count modulo 4000 is the 16-bit one reduced modulo
/// 4000: every value below 4000, congruent to the shaft's count.
#[test]
fn the_sensor_counts_modulo_its_modulus() {
    let spec = |m| SensorSpec {
        encoder_cpr: Some(CPR),
        counter_bits: 16,
        counter_modulus: m,
        ..SensorSpec::default()
    };
    let mut a = motor_plant::sensor::Sensor::new(&spec(None), 1e-4, 0.0, 0.0, -0.3).unwrap();
    let mut b = motor_plant::sensor::Sensor::new(&spec(Some(3)), 1e-4, 0.0, 0.0, -0.3).unwrap();
    let mut c = motor_plant::sensor::Sensor::new(&spec(Some(CPR)), 1e-4, 0.0, 0.0, -0.3).unwrap();
    for k in 0..50_000 {
        let angle = -0.3 + 0.37 * f64::from(k) * 1e-3;
        let (ra, rb, rc) = (
            a.measure(0.0, 0.0, angle),
            b.measure(0.0, 0.0, angle),
            c.measure(0.0, 0.0, angle),
        );
        let shaft = (angle * f64::from(CPR)).floor() as i64;
        assert_eq!(i64::from(ra.count.unwrap()), shaft.rem_euclid(65_536));
        assert_eq!(i64::from(rb.count.unwrap()), shaft.rem_euclid(3));
        assert_eq!(i64::from(rc.count.unwrap()), shaft.rem_euclid(4000));
        // the measured speed is the edges counted, whatever the counter
        assert_eq!(ra.y, rc.y);
    }
}

/// A counter modulus too small for the scenario's speeds (twice the peak
/// of 1000 rpm: 13.3 counts per sample) is refused naming
/// `sensor.counter_modulus`, with the numbers; an invalid one, and one
/// the observer does not share, too.
#[test]
fn a_modulus_that_aliases_or_differs_is_refused() {
    let sc = drive_step(Some(26), 0.1);
    let err = sc.validate().unwrap_err();
    common::assert_inconsistent(&err, "sensor.counter_modulus");
    let a = sc.aliasing().expect("aliases");
    let msg = a.to_string();
    for part in [
        "counter_modulus",
        "26",
        "13 counts",
        "4000",
        "2000",
        "a counter modulus of 27",
    ] {
        assert!(msg.contains(part), "{part}: {msg}");
    }
    assert!(drive_step(Some(27), 0.1).validate().is_ok());
    for bad in [0, 1, 65_537] {
        let err = drive_step(Some(bad), 0.1).validate().unwrap_err();
        assert!(err.to_string().contains("sensor.counter_modulus"), "{err}");
    }
    // the observer's counter must be the sensor's
    let sc = drive_step(Some(CPR), 0.1);
    for m in [None, Some(CPR + 1)] {
        let setup = ControllerSetup::new(ControllerSpec::prrl()).with_observer(observer(m, true));
        let err = setup.check_sensor(&sc.sensor).unwrap_err();
        assert!(err.to_string().contains("sensor.counter_modulus"), "{err}");
    }
    let setup =
        ControllerSetup::new(ControllerSpec::prrl()).with_observer(observer(Some(CPR), true));
    setup
        .check_sensor(&drive_step(None, 0.1).sensor)
        .unwrap_err();
    setup.check_sensor(&sc.sensor).expect("the same counter");
    // an observer's invalid modulus names it
    let bad = ControllerSetup::new(ControllerSpec::prrl()).with_observer(observer(Some(1), true));
    let err = bad.build().unwrap_err();
    assert!(err.to_string().contains("counter_modulus"), "{err}");
}
