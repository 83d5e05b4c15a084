//! Runs that cannot be trusted are refused or flagged: a run whose speed
//! leaves the physical range stops there with `diverged_at` set, and a
//! sensor whose counter aliases at the scenario's speeds is refused.

mod common;

use motor_plant::controllers::{ControllerSetup, ControllerSpec, ObserverSpec};
use motor_plant::reference::ReferenceSpec;
use motor_plant::sensor::SensorSpec;
use motor_plant::sim::MAX_SPEED_RPM;
use motor_plant::{DriveParams, PlantSpec, Scenario, simulate};

/// The PRRL 2-SMC at `dt = 2000 s` on the nominal plant: RK4 with a step
/// of 2000 s is unstable, the speed grows by about 1e20 per sample and
/// stays finite for 16 samples. The run stops at the first sample whose
/// speed is beyond the range, and says when.
#[test]
fn a_speed_beyond_the_physical_range_stops_the_run() {
    let sc = Scenario {
        dt: 2000.0,
        duration: 2e4,
        ..Scenario::default()
    };
    let setup = ControllerSetup {
        dt: 2000.0,
        ..ControllerSetup::new(ControllerSpec::prrl())
    };
    let run = simulate(&sc, &mut setup.build().expect("valid")).expect("runs");
    // sample 0 at rest, sample 1 already at 6.8e22 rpm
    assert_eq!(run.diverged_at, Some(2000.0), "{:?}", run.y_true);
    assert_eq!(run.len(), 1);
    assert!(run.y_true.iter().all(|y| y.abs() <= MAX_SPEED_RPM));
}

/// The bound is the documented 1e7 rpm, and a run that stays within it
/// (the paper's step) is not flagged.
#[test]
fn the_range_is_ten_million_rpm_and_a_sound_run_is_within_it() {
    assert_eq!(MAX_SPEED_RPM, 1e7);
    let run = simulate(
        &Scenario::default(),
        &mut ControllerSetup::default().build().expect("valid"),
    )
    .expect("runs");
    assert!(run.diverged_at.is_none());
    assert_eq!(run.len(), 5000);
}

fn short_counter() -> SensorSpec {
    SensorSpec {
        encoder_cpr: Some(1 << 20),
        counter_bits: 8,
        ..SensorSpec::default()
    }
}

/// The largest speed a counter of `b` bits on an encoder of `cpr` counts
/// per revolution read every `dt` follows: the count must change by less
/// than half the counter's range, `2^(b-1)` counts, per sample, so
/// `60 2^(b-1) / (cpr dt)` rpm; 73.2 rpm for 8 bits, 2^20 counts, 10 kHz.
#[test]
fn the_largest_speed_followed_is_the_closed_form() {
    let s = short_counter();
    let v = s.max_speed_rpm(1e-4).expect("an encoder");
    assert!((v - 60.0 * 128.0 / (f64::from(1u32 << 20) * 1e-4)).abs() < 1e-12);
    assert!((v - 73.242_187_5).abs() < 1e-9, "{v}");
    assert_eq!(SensorSpec::default().max_speed_rpm(1e-4), None);
    // the sensor alone decides for a given speed
    assert!(s.check_speed(1e-4, 73.0).is_ok());
    let err = s.check_speed(1e-4, 74.0).unwrap_err();
    assert_eq!(err.name(), "sensor.counter_bits");
    let a = s.aliasing(1e-4, 2000.0).expect("aliases");
    let msg = a.to_string();
    for part in ["counter_bits", "8", "1048576", "0.0001", "73.2", "2000"] {
        assert!(msg.contains(part), "{part}: {msg}");
    }
    // 2^(b-1) > 2000 * 2^20 * 1e-4 / 60 = 3495.3 counts: b = 13
    assert_eq!(a.counter_bits_needed, 13);
    assert!(s.aliasing(1e-4, 73.0).is_none());
}

/// A scenario whose sensor aliases at its speeds (twice the reference's
/// peak) is refused, naming `sensor.counter_bits`, with or without an
/// encoder observer in the controller.
#[test]
fn a_sensor_that_aliases_at_the_scenario_speeds_is_refused() {
    for plant in [
        PlantSpec::default(),
        PlantSpec::Drive {
            params: DriveParams::default(),
        },
    ] {
        let sc = Scenario {
            plant,
            sensor: short_counter(),
            measure_y_dot: false,
            ..Scenario::default()
        };
        let err = sc.validate().unwrap_err();
        common::assert_inconsistent(&err, "sensor.counter_bits");
        assert_eq!(sc.speed_to_follow_rpm(), 2000.0);
        let setup =
            ControllerSetup::new(ControllerSpec::prrl()).with_observer(ObserverSpec::Model {
                cpr: 1 << 20,
                counter_bits: 8,
                counter_modulus: None,
                bandwidth: None,
                feed_forward: false,
            });
        setup.check_sensor(&sc.sensor).expect("the same encoder");
        let err = simulate(&sc, &mut setup.build().expect("valid")).unwrap_err();
        assert!(err.to_string().contains("sensor.counter_bits"), "{err}");
    }
    // the same counter follows a set point of 30 rpm (60 rpm with the margin)
    let sc = Scenario {
        sensor: short_counter(),
        reference: ReferenceSpec::Constant { value: 30.0 },
        ..Scenario::default()
    };
    sc.validate().expect("follows 60 rpm");
    // and a 13-bit counter follows the 1000 rpm step
    let sc = Scenario {
        sensor: SensorSpec {
            counter_bits: 13,
            ..short_counter()
        },
        ..Scenario::default()
    };
    sc.validate().expect("follows 2000 rpm");
}

/// The reference's peak over every value it takes.
#[test]
fn the_speed_to_follow_is_twice_the_reference_peak() {
    let peak = |r: ReferenceSpec| {
        Scenario {
            reference: r,
            ..Scenario::default()
        }
        .speed_to_follow_rpm()
    };
    assert_eq!(peak(ReferenceSpec::Constant { value: -300.0 }), 600.0);
    assert_eq!(
        peak(ReferenceSpec::Square {
            offset: 1500.0,
            amplitude: 100.0,
            period: 0.1,
            start: 0.0
        }),
        3200.0
    );
    assert_eq!(
        peak(ReferenceSpec::Ramp {
            initial: -50.0,
            slope: 1e3,
            at: 0.0,
            final_value: 40.0
        }),
        100.0
    );
}

/// The RK4 limit is where the amplification of one step on the negative
/// real axis reaches 1, and the fastest pole of the nominal plant is the
/// larger root of `s^2 + An s + Bn`.
#[test]
fn the_rk4_limit_and_the_fastest_pole_are_the_closed_forms() {
    use motor_plant::scenario::RK4_STABILITY_LIMIT;
    let z = -RK4_STABILITY_LIMIT;
    let amp = 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
    assert!((amp.abs() - 1.0).abs() < 1e-12, "{amp}");
    let m = smc_core::NominalModel::<f64>::paper();
    let root = 0.5 * (m.an + (m.an * m.an - 4.0 * m.bn).sqrt());
    let rate = Scenario::default().fastest_plant_rate().expect("valid");
    assert!((rate / root - 1.0).abs() < 1e-12, "{rate} {root}");
    // the drive: its shaft mode, about 1940 rad/s
    let drive = Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        ..Scenario::default()
    };
    let w = drive.fastest_plant_rate().expect("valid");
    assert!((1900.0..2000.0).contains(&w), "{w}");
}
