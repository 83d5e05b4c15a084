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

/// The nominal plant's substep is RK4 written as its linear map
/// (`Rk4Map`): against the four stages of `rk4_step` on the plant's
/// derivative, from random states, inputs, disturbances (zero and not) and
/// coefficients, the two agree to rounding: 1e-15 of the state's scale at
/// the substeps of the scenarios (at most 1 ms), 1e-13 at 30 ms, where
/// `|M| = h (An + dA)` reaches 10 and the terms of `P` cancel (RK4 is
/// unstable there anyway).
#[test]
fn the_map_is_the_four_stages() {
    use motor_plant::plant::{Deviations, Rk4Map};
    use motor_plant::rk4::rk4_step;
    use motor_plant::rng::Rng;
    let model = NominalModel::<f64>::paper();
    let mut rng = Rng::new(17);
    let mut worst = [0.0f64; 4];
    for case in 0..20_000 {
        let dev = Deviations {
            da: rng.uniform(-0.5, 2.0) * model.an,
            db: rng.uniform(-0.5, 2.0) * model.bn,
            dc: rng.uniform(-0.5, 2.0) * model.cn,
        };
        let mut plant = NominalPlant::with_deviations(&model, &dev).expect("valid");
        let h = [1e-4, 2.5e-5, 1e-3, 3e-2][case % 4];
        let x = nalgebra::Vector2::new(rng.uniform(-3.0, 3.0), rng.uniform(-300.0, 300.0));
        let u = rng.uniform(-24.0, 24.0);
        let d = if case % 3 == 0 {
            [0.0; 3]
        } else {
            [
                rng.uniform(-50.0, 50.0),
                rng.uniform(-50.0, 50.0),
                rng.uniform(-50.0, 50.0),
            ]
        };
        let stages = rk4_step(&x, h, |stage, xs| plant.derivative(xs, u, d[stage.index()]));
        let mut mapped = x;
        plant.advance(&mut mapped, u, d, h);
        let (a, b, c) = plant.coefficients();
        assert_eq!(
            [mapped[0], mapped[1]],
            Rk4Map::new(a, b, c, h).apply([x[0], x[1]], u, d)
        );
        let scale = x.abs().max() + stages.abs().max() + h * (u.abs() + 1.0);
        let w = &mut worst[case % 4];
        *w = w.max((mapped - stages).abs().max() / scale);
    }
    println!("map against stages, h = 0.1, 0.025, 1, 30 ms: worst {worst:?} of the scale");
    assert!(worst[..3].iter().all(|w| *w <= 1e-15), "{worst:?}");
    assert!(worst[3] <= 1e-13, "{worst:?}");
}
