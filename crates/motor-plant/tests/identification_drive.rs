//! Identifying the full drive's step response returns the paper's FOPDT.

use motor_plant::plant::drive::IDENT_STEP_V;
use motor_plant::{DriveParams, DrivePlant, identify_step};
use smc_core::{Fopdt, NominalModel};

#[test]
fn default_drive_identifies_as_the_paper_within_5_percent() {
    let plant = DrivePlant::new(&DriveParams::default()).expect("valid defaults");
    let (t, y) = plant
        .step_response(IDENT_STEP_V, 5e-5, 2.0)
        .expect("valid run");
    let id = identify_step(&t, &y, IDENT_STEP_V).expect("identifies");
    let paper = Fopdt::<f64>::paper();
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    println!("identified {:?}", id.fopdt);
    assert!(rel(id.fopdt.k, paper.k) < 0.05, "k {}", id.fopdt.k);
    assert!(rel(id.fopdt.td, paper.td) < 0.05, "Td {}", id.fopdt.td);
    assert!(rel(id.fopdt.t, paper.t) < 0.05, "T {}", id.fopdt.t);
    // The calibration is in fact much tighter than the 5 % demanded.
    assert!(rel(id.fopdt.k, paper.k) < 0.005);
    assert!(rel(id.fopdt.td, paper.td) < 0.005);
    assert!(rel(id.fopdt.t, paper.t) < 0.005);
    // And the nominal model follows from it.
    let m = NominalModel::<f64>::paper();
    assert!(rel(id.model.an, m.an) < 0.01 && rel(id.model.bn, m.bn) < 0.01);
}

#[test]
fn drive_step_response_validates_inputs() {
    let plant = DrivePlant::new(&DriveParams::default()).expect("valid defaults");
    assert!(plant.step_response(1.0, 0.0, 1.0).is_err());
    assert!(plant.step_response(f64::NAN, 1e-4, 1.0).is_err());
    assert!(plant.step_response(1.0, 1e-4, -1.0).is_err());
}
