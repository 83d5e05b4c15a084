//! A design from requirements for another motor (125 rpm/V,
//! 4 ms dead time, 60 ms time constant, 24 V) removes a load step on the
//! FOPDT plant with its true dead time within 1 % of the speed in at most
//! five closed-loop time constants, where the paper's surface gains on the
//! same motor leave the offset for far longer.

use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::metrics::Series;
use motor_plant::reference::ReferenceSpec;
use motor_plant::{PlantSpec, Scenario, simulate};
use smc_core::design::{Bandwidth, Design, RelativeUncertainty, Requirements};
use smc_core::{Fopdt, NominalModel, Prrl2Smc, RPM_PER_UNIT, dmax_from_uncertainty};

const SPEED: f64 = 2000.0; // rpm
const T_LOAD: f64 = 0.5; // s
const LOAD_V: f64 = 2.9; // V of input the load costs

fn motor() -> Fopdt<f64> {
    Fopdt {
        k: 0.125,
        td: 0.004,
        t: 0.06,
    }
}

fn scenario() -> Scenario {
    let f = motor();
    Scenario {
        plant: PlantSpec::Fopdt {
            k: f.k,
            td: f.td,
            t: f.t,
        },
        reference: ReferenceSpec::Step {
            initial: 0.0,
            final_value: SPEED,
            at: 0.0,
        },
        // the FOPDT's disturbance adds to y' (krpm/s): -k dV / T
        disturbances: vec![DisturbanceSpec::Step {
            at: T_LOAD,
            amplitude: -f.k * LOAD_V / f.t,
        }],
        duration: 1.0,
        actuator_limit: None,
        ..Scenario::default()
    }
}

fn recovery(c: &mut Prrl2Smc<f64>) -> f64 {
    let run = simulate(&scenario(), c).expect("runs");
    Series::new(&run.t, "y", &run.y_true)
        .and_then(|y| y.disturbance_recovery(SPEED, T_LOAD, 0.01 * SPEED))
        .map_or(f64::INFINITY, |r| r.recovery_time)
}

#[test]
fn designed_prrl_removes_the_load_within_five_time_constants() {
    let f = motor();
    let model = NominalModel::from_fopdt(&f).unwrap();
    let rel = RelativeUncertainty {
        an: 0.2,
        bn: 0.2,
        cn: 0.2,
    };
    let dmax =
        dmax_from_uncertainty(&model, rel, SPEED / RPM_PER_UNIT, 0.0, model.cn * LOAD_V).unwrap();
    let req = Requirements::new(1e-4, 24.0, dmax, Bandwidth::Lambda(40.0));
    let d = Design::from_fopdt(f, &req).unwrap();
    assert!(d.report().unwrap().holds());
    let rec = recovery(&mut d.prrl().unwrap());
    println!(
        "recovery {rec} s = {} time constants",
        rec / d.time_constant()
    );
    assert!(rec <= 5.0 * d.time_constant(), "{rec}");

    // the paper's surface gains (ki = 2) with the same switching gains
    let mut cfg = d.second_order();
    cfg.on_surface = false;
    cfg.kp = 40.0;
    cfg.ki = 2.0;
    cfg.kd = 0.5;
    let mut paper_like = Prrl2Smc::prrl(cfg, d.k, d.alpha, d.omega).unwrap();
    let slow = recovery(&mut paper_like);
    assert!(slow > 5.0 * d.time_constant(), "{slow}");
}
