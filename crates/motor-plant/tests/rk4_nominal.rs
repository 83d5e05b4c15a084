//! RK4 open-loop step response of the nominal model against the closed form
//! of `G(s) = Cn / (s^2 + An s + Bn)`.

use motor_plant::{NominalPlant, Plant};
use smc_core::NominalModel;

/// Largest |RK4 - exact| (krpm) over a run of `t_end` s at step `h`, for a
/// 1 V step from rest, and the final value `Cn/Bn`.
fn max_error(h: f64, t_end: f64) -> (f64, f64) {
    let model = NominalModel::<f64>::paper();
    let mut plant = NominalPlant::new(&model);
    let mut x = plant.initial_state();
    let n = (t_end / h).round() as usize;
    let mut worst = 0.0f64;
    for k in 1..=n {
        plant.advance(&mut x, 1.0, [0.0; 3], h);
        let exact = plant
            .step_response(1.0, k as f64 * h)
            .expect("distinct real poles");
        worst = worst.max((x[0] - exact).abs());
    }
    (worst, model.dc_gain())
}

#[test]
fn agrees_with_closed_form_to_1e9_of_final_value() {
    let (err, y_inf) = max_error(1e-4, 1.0);
    assert!(
        err <= 1e-9 * y_inf,
        "max error {err:e} krpm, final value {y_inf}"
    );
}

#[test]
fn observed_order_is_four() {
    let hs = [1e-3, 5e-4, 2.5e-4, 1.25e-4];
    let errs: Vec<f64> = hs.iter().map(|&h| max_error(h, 0.2).0).collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() <= 0.2,
            "observed order {order}, errors {errs:?}"
        );
    }
}

#[test]
fn closed_form_is_the_step_response_of_g() {
    // y(0) = 0, y'(0) = 0 and y(inf) = Cn/Bn: checks the reference itself.
    let model = NominalModel::<f64>::paper();
    let p = NominalPlant::new(&model);
    let y0 = p.step_response(1.0, 0.0).expect("real poles");
    let eps = 1e-7;
    let slope = p.step_response(1.0, eps).expect("real poles") / eps;
    let y_inf = p.step_response(1.0, 10.0).expect("real poles");
    assert!(y0.abs() < 1e-15);
    assert!(slope.abs() < 1e-3);
    assert!((y_inf - model.dc_gain()).abs() < 1e-12);
}
