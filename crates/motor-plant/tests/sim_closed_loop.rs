//! Closed-loop simulation: buffers, zero-order hold, plants, validation.

mod common;

use common::{Constant, Pi};
use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::reference::ReferenceSpec;
use motor_plant::sensor::SensorSpec;
use motor_plant::uncertainty::UncertaintySpec;
use motor_plant::{
    DriveParams, ModelSpec, NominalPlant, ParamError, PlantSpec, Scenario, SimError, simulate,
};
use smc_core::NominalModel;

#[test]
fn default_scenario_records_every_buffer_with_exact_length() {
    let sc = Scenario {
        duration: 1.0,
        ..Scenario::default()
    };
    let mut pi = Pi::new(2.0, 20.0, sc.dt, 12.0);
    let run = simulate(&sc, &mut pi).expect("runs");
    let n = 10_000;
    assert_eq!(run.len(), n);
    for (name, v) in [
        ("t", &run.t),
        ("r", &run.r),
        ("r_dot", &run.r_dot),
        ("r_ddot", &run.r_ddot),
        ("y_true", &run.y_true),
        ("y_dot_true", &run.y_dot_true),
        ("y_meas", &run.y_meas),
        ("y_dot_meas", &run.y_dot_meas),
        ("u", &run.u),
        ("u_applied", &run.u_applied),
        ("u_eq", &run.u_eq),
        ("u_sw", &run.u_sw),
        ("s", &run.s),
        ("s_dot", &run.s_dot),
        ("e", &run.e),
        ("e_dot", &run.e_dot),
        ("d", &run.d),
    ] {
        assert_eq!(v.len(), n, "{name}");
        assert_eq!(v.capacity(), n, "{name} allocated with exact capacity");
    }
    assert_eq!(run.status.len(), n);
    assert_eq!(run.states.len(), 2 * n);
    assert_eq!(run.states.capacity(), 2 * n);
    assert_eq!(run.state_names, ["y_krpm", "y_dot_krpm_s"]);
    assert_eq!(pi.steps, n);
    assert_eq!(pi.no_y_dot, 0);
    // Units: the reference is recorded in rpm, e in krpm.
    assert_eq!(run.r[0], 1000.0);
    assert!((run.e[0] - 1.0).abs() < 1e-12);
    // The PI loop tracks the step.
    let y_end = *run.y_true.last().expect("non-empty");
    assert!((y_end - 1000.0).abs() < 5.0, "y_end {y_end}");
    assert!((run.state(n - 1).expect("state")[0] * 1000.0 - y_end).abs() < 1e-9);
    assert!(run.diverged_at.is_none());
}

/// The run of `sc`, sampled every 1 ms, under a constant command of 1 V.
fn one_volt(sc: &Scenario) -> motor_plant::Run {
    simulate(sc, &mut Constant { u: 1.0, dt: 1e-3 }).expect("runs")
}

#[test]
fn zero_order_hold_matches_closed_form_open_loop() {
    // A constant 1 V command from t = 0: the recorded true speed at t_k is
    // the closed-form step response of G(s) at t_k.
    let sc = Scenario {
        dt: 1e-3,
        substeps: 10,
        duration: 0.3,
        ..Scenario::default()
    };
    let run = one_volt(&sc);
    let p = NominalPlant::new(&NominalModel::paper());
    for (k, &y) in run.y_true.iter().enumerate() {
        let exact = p.step_response(1.0, run.t[k]).expect("real poles") * 1000.0;
        assert!((y - exact).abs() < 1e-6, "k {k}: {y} vs {exact}");
    }
    assert!(run.u_applied.iter().all(|&u| u == 1.0));
}

#[test]
fn actuator_limit_clamps_the_applied_voltage() {
    let sc = Scenario {
        actuator_limit: Some(3.0),
        duration: 0.05,
        ..Scenario::default()
    };
    let mut pi = Pi::new(50.0, 0.0, sc.dt, 12.0);
    let run = simulate(&sc, &mut pi).expect("runs");
    assert_eq!(run.u[0], 12.0);
    assert_eq!(run.u_applied[0], 3.0);
    assert!(run.u_applied.iter().all(|u| u.abs() <= 3.0));
}

fn realistic_drive() -> Scenario {
    Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        disturbances: vec![
            DisturbanceSpec::Step {
                at: 0.6,
                amplitude: 5e-3,
            },
            DisturbanceSpec::Noise {
                rms: 2e-4,
                bandwidth: 50.0,
                seed: 11,
            },
        ],
        sensor: SensorSpec {
            noise_rms: 1.0,
            y_dot_noise_rms: 0.0,
            seed: 3,
            encoder_cpr: Some(2048),
            delay_samples: 1,
            counter_bits: 32,
            counter_modulus: None,
            fault: None,
        },
        reference: ReferenceSpec::SmoothStep {
            initial: 0.0,
            final_value: 1500.0,
            at: 0.0,
            duration: 0.2,
            shape: Default::default(),
        },
        dt: 1e-3,
        substeps: 10,
        duration: 1.0,
        actuator_limit: Some(12.0),
        measure_y_dot: false,
        ..Scenario::default()
    }
}

#[test]
fn drive_with_encoder_noise_delay_and_load_runs_reproducibly() {
    let sc = realistic_drive();
    let mut pi = Pi::new(1.0, 10.0, 1e-3, 12.0);
    let a = simulate(&sc, &mut pi).expect("runs");
    assert_eq!(a.len(), 1000);
    assert_eq!(a.states.len(), 5 * 1000);
    assert_eq!(a.state_names.len(), 5);
    assert_eq!(pi.no_y_dot, 1000, "y' withheld from the controller");
    // The encoder quantises: measured speeds (minus noise) are multiples of
    // 60 / (cpr dt) rpm; with noise they differ from the truth.
    assert!(
        a.y_meas
            .iter()
            .zip(&a.y_true)
            .any(|(m, t)| (m - t).abs() > 1.0)
    );
    // The load step slows the load, then the PI recovers.
    let at = |t: f64| a.t.iter().position(|&x| x >= t).expect("in range");
    assert!(a.y_true[at(0.59)] > 1450.0);
    let dip = a.y_true[at(0.6)..at(0.8)]
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    assert!(dip < a.y_true[at(0.59)] - 5.0, "dip {dip}");
    // Bit-reproducible.
    let b = simulate(&sc, &mut pi).expect("runs");
    assert!(
        a.y_meas
            .iter()
            .zip(&b.y_meas)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert!(
        a.states
            .iter()
            .zip(&b.states)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    // Other seeds, other noise.
    let mut sc2 = sc.clone();
    sc2.sensor.seed = 4;
    let c = simulate(&sc2, &mut pi).expect("runs");
    assert!(a.y_meas.iter().zip(&c.y_meas).any(|(x, y)| x != y));
}

#[test]
fn fopdt_plant_shows_its_dead_time() {
    let sc = Scenario {
        plant: PlantSpec::Fopdt {
            k: 0.822,
            td: 0.009,
            t: 0.1418,
        },
        dt: 1e-3,
        substeps: 4,
        duration: 0.1,
        ..Scenario::default()
    };
    let run = one_volt(&sc);
    // Dead until 9 ms, then the FOPDT response.
    for (k, &t) in run.t.iter().enumerate() {
        let exact = if t <= 0.009 {
            0.0
        } else {
            822.0 * (1.0 - (-(t - 0.009) / 0.1418).exp())
        };
        assert!((run.y_true[k] - exact).abs() < 1e-6, "t {t}");
    }
}

#[test]
fn uncertainty_changes_the_plant() {
    let base = Scenario {
        dt: 1e-3,
        duration: 0.5,
        ..Scenario::default()
    };
    let unc = Scenario {
        uncertainty: UncertaintySpec::Fixed {
            da: 0.0,
            db: 0.0,
            dc: 100.0,
        },
        ..base.clone()
    };
    let (a, b) = (one_volt(&base), one_volt(&unc));
    let ratio = b.y_true.last().expect("ne") / a.y_true.last().expect("ne");
    let m = NominalModel::<f64>::paper();
    assert!(
        (ratio - (m.cn + 100.0) / m.cn).abs() < 1e-3,
        "ratio {ratio}"
    );
}

#[test]
fn scenario_round_trips_through_json() {
    let sc = realistic_drive();
    let text = serde_json::to_string_pretty(&sc).expect("serialises");
    let back: Scenario = serde_json::from_str(&text).expect("parses");
    assert_eq!(back, sc);
    // A partial scenario takes the defaults.
    let partial: Scenario = serde_json::from_str(
        r#"{"plant": {"kind": "nominal", "model": {"kind": "paper_printed"}},
            "reference": {"kind": "square", "offset": 1500, "amplitude": 100, "period": 0.5, "start": 0.2},
            "duration": 1.0}"#,
    )
    .expect("parses");
    assert_eq!(
        partial.plant,
        PlantSpec::Nominal {
            model: ModelSpec::PaperPrinted
        }
    );
    assert_eq!(partial.dt, 1e-4);
    assert_eq!(partial.substeps, 1);
}

fn param_err(sc: &Scenario) -> ParamError {
    let mut pi = Pi::new(1.0, 1.0, sc.dt, 12.0);
    match simulate(sc, &mut pi) {
        Err(SimError::Param(e)) => e,
        other => panic!("expected a parameter error, got {other:?}"),
    }
}

#[test]
fn bad_scenarios_give_typed_errors_naming_the_parameter() {
    let d = Scenario::default;
    assert_eq!(
        param_err(&Scenario { dt: 0.0, ..d() }),
        ParamError::NotPositive("dt")
    );
    assert_eq!(
        param_err(&Scenario { dt: -1e-3, ..d() }),
        ParamError::NotPositive("dt")
    );
    assert_eq!(
        param_err(&Scenario {
            dt: f64::NAN,
            ..d()
        }),
        ParamError::NonFinite("dt")
    );
    assert_eq!(
        param_err(&Scenario { substeps: 0, ..d() }),
        ParamError::NotPositive("substeps")
    );
    assert_eq!(
        param_err(&Scenario {
            duration: f64::INFINITY,
            ..d()
        }),
        ParamError::NonFinite("duration")
    );
    assert_eq!(
        param_err(&Scenario {
            duration: -1.0,
            ..d()
        }),
        ParamError::NotPositive("duration")
    );
    assert_eq!(
        param_err(&Scenario {
            duration: 1e-9,
            ..d()
        })
        .name(),
        "duration"
    );
    assert_eq!(
        param_err(&Scenario {
            actuator_limit: Some(-1.0),
            ..d()
        }),
        ParamError::NotPositive("actuator_limit")
    );
    assert_eq!(
        param_err(&Scenario {
            uncertainty: UncertaintySpec::Uniform {
                da_max: -1.0,
                db_max: 0.0,
                dc_max: 0.0,
                seed: 0
            },
            ..d()
        }),
        ParamError::Negative("uncertainty.da_max")
    );
    assert_eq!(
        param_err(&Scenario {
            plant: PlantSpec::Drive {
                params: DriveParams::default()
            },
            uncertainty: UncertaintySpec::Fixed {
                da: 1.0,
                db: 0.0,
                dc: 0.0
            },
            ..d()
        })
        .name(),
        "uncertainty"
    );
    assert_eq!(
        param_err(&Scenario {
            plant: PlantSpec::Drive {
                params: DriveParams {
                    km: f64::NAN,
                    ..DriveParams::default()
                }
            },
            ..d()
        }),
        ParamError::NonFinite("plant.km")
    );
    assert_eq!(
        param_err(&Scenario {
            sensor: SensorSpec {
                encoder_cpr: Some(0),
                ..SensorSpec::default()
            },
            ..d()
        }),
        ParamError::NotPositive("sensor.encoder_cpr")
    );
    assert_eq!(
        param_err(&Scenario {
            disturbances: vec![DisturbanceSpec::Sine {
                amplitude: 1.0,
                frequency: 0.0,
                phase: 0.0
            }],
            ..d()
        }),
        ParamError::NotPositive("disturbance.frequency")
    );
    assert_eq!(
        param_err(&Scenario {
            reference: ReferenceSpec::SmoothStep {
                initial: 0.0,
                final_value: 1.0,
                at: 0.0,
                duration: -1.0,
                shape: Default::default()
            },
            ..d()
        }),
        ParamError::NotPositive("reference.duration")
    );
    assert_eq!(
        param_err(&Scenario {
            plant: PlantSpec::Fopdt {
                k: 1.0,
                td: -0.1,
                t: 1.0
            },
            ..d()
        }),
        ParamError::Negative("plant.td")
    );
    // The controller's sample period must match.
    let mut pi = Pi::new(1.0, 1.0, 1e-3, 12.0);
    match simulate(&Scenario::default(), &mut pi) {
        Err(SimError::Param(e)) => assert_eq!(e.name(), "dt"),
        other => panic!("expected a dt mismatch, got {other:?}"),
    }
    // An invalid nominal model is a model error.
    let sc = Scenario {
        plant: PlantSpec::Nominal {
            model: ModelSpec::Coefficients {
                an: 1.0,
                bn: 1.0,
                cn: 0.0,
            },
        },
        ..d()
    };
    let mut pi = Pi::new(1.0, 1.0, sc.dt, 12.0);
    assert!(matches!(simulate(&sc, &mut pi), Err(SimError::Model(_))));
    // Errors display the parameter.
    let msg = SimError::Param(ParamError::NotPositive("dt")).to_string();
    assert!(msg.contains("`dt`"), "{msg}");
}
