//! The Rust side of the Python-equals-Rust test.
//!
//! Each configuration below is built here the way a Rust user builds it:
//! controllers from `smc-core`'s own constructors (`Prrl2Smc::prrl`,
//! `Eker2Smc::eker`, `Smc::classic`, `Pid` from the Ziegler-Nichols tuning,
//! `WithEstimator` for speed-only sensing) and scenarios as `motor-plant`
//! structs, then run by `motor_plant::simulate`. Nothing here goes through
//! `ControllerSpec`, JSON or the bindings. When `SMC_REFERENCE_OUT` names a
//! file, the runs are written there as JSON (serde's form of `Run`);
//! `python/tests/test_rust_equality.py` builds the same configurations
//! through the Python API (keywords, rpm) and compares every recorded
//! signal sample by sample. Without the variable the test only checks the
//! runs are complete, so that `cargo test --workspace` stays cheap.

use std::collections::BTreeMap;

use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::reference::ReferenceSpec;
use motor_plant::sensor::SensorSpec;
use motor_plant::uncertainty::UncertaintySpec;
use motor_plant::{DriveParams, PlantSpec, Run, Scenario, simulate};
use smc_core::controller::pid::{DerivativeOn, Pid};
use smc_core::switching::{Saturation, Sign};
use smc_core::tuning::{ZnRule, ultimate_gain};
use smc_core::{
    Controller, Design, Eker2Smc, Encoder, FilteredDifference, Fopdt, Levant, ModelObserver,
    Observed, Prrl2Smc, Smc, WithEstimator,
};

fn run<C: Controller<f64>>(scenario: &Scenario, mut c: C) -> Run {
    match simulate(scenario, &mut c) {
        Ok(r) => r,
        Err(e) => panic!("reference run failed: {e}"),
    }
}

fn reference_runs() -> BTreeMap<&'static str, Run> {
    let d = Design::<f64>::paper();
    let mut out = BTreeMap::new();

    // 1. The paper's controller on the paper's test.
    let prrl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).expect("prrl");
    out.insert("prrl_paper", run(&Scenario::default(), prrl));

    // 2. Eker's 2-SMC with sign switching, perturbed plant, load step,
    //    sensor noise.
    let eker = Eker2Smc::eker(d.second_order(), Sign).expect("eker");
    let s = Scenario {
        uncertainty: UncertaintySpec::Fixed {
            da: 5.0,
            db: -50.0,
            dc: 60.0,
        },
        disturbances: vec![DisturbanceSpec::Step {
            at: 0.2,
            amplitude: -300.0,
        }],
        sensor: SensorSpec {
            noise_rms: 2.0,
            seed: 7,
            ..SensorSpec::default()
        },
        duration: 0.4,
        ..Scenario::default()
    };
    out.insert("eker_sign_perturbed", run(&s, eker));

    // 3. First-order SMC, speed only, Levant differentiator (L = 2000
    //    krpm/s^2), square-wave reference, two RK4 substeps.
    let smc = Smc::classic(d.smc(), d.ks, Saturation::new(d.phi).expect("phi")).expect("smc");
    let lev = Levant::new(2000.0, d.spec.dt).expect("levant");
    let s = Scenario {
        reference: ReferenceSpec::Square {
            offset: 1500.0,
            amplitude: 100.0,
            period: 0.2,
            start: 0.1,
        },
        substeps: 2,
        duration: 0.3,
        measure_y_dot: false,
        ..Scenario::default()
    };
    out.insert("smc_levant_square", run(&s, WithEstimator::new(smc, lev)));

    // 4. PID by Ziegler-Nichols (ultimate gain, derivative on the error) on
    //    the FOPDT with its true dead time.
    let cfg = ultimate_gain(&Fopdt::<f64>::paper(), ZnRule::Pid)
        .and_then(|g| g.pid_config(d.spec.dt, d.spec.u_max))
        .expect("zn")
        .with_derivative_on(DerivativeOn::Error);
    let pid = Pid::new(cfg).expect("pid");
    let p = Fopdt::<f64>::paper();
    let s = Scenario {
        plant: PlantSpec::Fopdt {
            k: p.k,
            td: p.td,
            t: p.t,
        },
        duration: 0.3,
        ..Scenario::default()
    };
    out.insert("pid_zn_fopdt", run(&s, pid));

    // 5. PRRL on the two-inertia drive with an encoder, speed only through
    //    the default filtered difference (tau = 1 ms), four substeps.
    let prrl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).expect("prrl");
    let fd = FilteredDifference::new(d.spec.dt, 1e-3).expect("fd");
    let s = Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        sensor: SensorSpec {
            encoder_cpr: Some(2048),
            ..SensorSpec::default()
        },
        substeps: 4,
        duration: 0.25,
        measure_y_dot: false,
        ..Scenario::default()
    };
    out.insert("prrl_drive_encoder", run(&s, WithEstimator::new(prrl, fd)));

    // 6. The same drive through the raw count of a 16-bit counter, the
    //    PRRL 2-SMC fed by the model-based encoder observer at 320 rad/s.
    let prrl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).expect("prrl");
    let fd = FilteredDifference::new(d.spec.dt, 1e-3).expect("fd");
    let enc = Encoder::new(65_536, 16).expect("encoder");
    let obs = ModelObserver::new(&d.spec.model, enc, d.spec.dt, 320.0).expect("observer");
    let s = Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        sensor: SensorSpec {
            encoder_cpr: Some(65_536),
            counter_bits: 16,
            ..SensorSpec::default()
        },
        substeps: 4,
        duration: 0.25,
        measure_y_dot: false,
        ..Scenario::default()
    };
    let observed = Observed::new(WithEstimator::new(prrl, fd), obs).expect("observed");
    out.insert("prrl_drive_observer", run(&s, observed));
    out
}

#[test]
fn reference_runs_are_complete_and_written_on_request() {
    let runs = reference_runs();
    for (name, r) in &runs {
        assert!(r.diverged_at.is_none(), "{name} diverged");
        assert!(r.len() >= 2500, "{name}: {} samples", r.len());
        assert!(
            r.u.iter().all(|u| u.is_finite() && u.abs() <= 12.0),
            "{name}"
        );
    }
    if let Some(path) = std::env::var_os("SMC_REFERENCE_OUT") {
        let text = serde_json::to_string(&runs).expect("encode");
        std::fs::write(&path, text).expect("write the reference runs");
    }
}
