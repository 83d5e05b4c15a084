//! The Lyapunov functions of docs/PAPER.md never increase along a finely
//! integrated closed loop of the nominal model (D = 0, no saturation):
//!
//! - Eker 2-SMC (tanh):  V = kd Cn l1 s^2/2 + s'^2/2
//! - PRRL 2-SMC:         V = kd Cn l1 s^2/2 + beta k |s|^(a+1)/(a+1) + s'^2/2
//!
//! In continuous time V' <= 0 exactly. The controller is sampled (zero-
//! order hold), so V may rise by a discretisation error that vanishes with
//! the sample period; the test bounds each rise by `tol * V0` with a `tol`
//! that shrinks with `dt`, and checks the overall decrease.

mod strategies;

use smc_core::controller::second_order::SecondOrderConfig;
use smc_core::switching::Tanh;
use smc_core::{Controller, Eker2Smc, Measurement, NominalModel, Output, Prrl2Smc, Reference};
use strategies::rk4_nominal;

const DT: f64 = 1e-5;

fn config(bumpless: bool) -> SecondOrderConfig<f64> {
    let mut c = SecondOrderConfig::paper(10.0, 0.05, 0.5, DT, 1e9);
    c.bumpless = bumpless;
    c
}

/// Runs the loop from rest towards r = 1 krpm for `t_end` and returns the
/// largest rise of V above its running minimum, relative to V0, and
/// V_end / V0.
fn run<C: Controller<f64>>(mut c: C, v: impl Fn(&Output<f64>) -> f64, t_end: f64) -> (f64, f64) {
    let m = NominalModel::<f64>::paper();
    let (mut y, mut y_dot) = (0.0, 0.0);
    let r = Reference::constant(1.0);
    let mut v_prev = f64::NAN;
    let mut v_min = f64::INFINITY;
    let mut v0 = f64::NAN;
    let mut worst_rise = 0.0f64;
    let n = (t_end / DT) as usize;
    for k in 0..n {
        let o = c.step(&r, &Measurement::full(y, y_dot));
        assert!(o.status.is_empty() || k == 0, "unexpected status {o:?}");
        let vk = v(&o);
        if k == 0 {
            v0 = vk;
        } else {
            worst_rise = worst_rise.max((vk - v_min) / v0);
        }
        v_min = v_min.min(vk);
        v_prev = vk;
        (y, y_dot) = rk4_nominal(&m, y, y_dot, o.u, DT);
    }
    (worst_rise, v_prev / v0)
}

#[test]
fn eker_tanh_lyapunov_never_increases() {
    let kd_cn_l1 = 0.5 * NominalModel::<f64>::paper().cn * 0.05;
    for bumpless in [true, false] {
        let c = Eker2Smc::eker(config(bumpless), Tanh::new(50.0).unwrap()).unwrap();
        let (rise, ratio) = run(
            c,
            |o| kd_cn_l1 * o.s * o.s / 2.0 + o.s_dot * o.s_dot / 2.0,
            1.0,
        );
        assert!(rise <= 1e-6, "V rose by {rise} V0 (bumpless {bumpless})");
        assert!(ratio < 0.5, "V did not decrease: V_end/V0 = {ratio}");
    }
}

#[test]
fn prrl_lyapunov_never_increases() {
    let (k, alpha, beta) = (20.0, 0.5, 10.0);
    let kd_cn_l1 = 0.5 * NominalModel::<f64>::paper().cn * 0.05;
    for bumpless in [true, false] {
        let c = Prrl2Smc::prrl(config(bumpless), k, alpha, 50.0).unwrap();
        let v = |o: &Output<f64>| {
            kd_cn_l1 * o.s * o.s / 2.0
                + beta * k * o.s.abs().powf(alpha + 1.0) / (alpha + 1.0)
                + o.s_dot * o.s_dot / 2.0
        };
        let (rise, ratio) = run(c, v, 1.0);
        assert!(rise <= 1e-6, "V rose by {rise} V0 (bumpless {bumpless})");
        assert!(ratio < 0.5, "V did not decrease: V_end/V0 = {ratio}");
    }
}

/// The test can fail: the paper's printed V = s^2/2 + s'^2/2 (docs/PAPER.md, E10)
/// does increase along the same loop, which is why docs/PAPER.md replaces it.
#[test]
fn printed_lyapunov_function_does_increase() {
    let c = Eker2Smc::eker(config(false), Tanh::new(50.0).unwrap()).unwrap();
    let (rise, _) = run(c, |o| o.s * o.s / 2.0 + o.s_dot * o.s_dot / 2.0, 1.0);
    assert!(
        rise > 1e-3,
        "expected the printed V to rise, worst rise {rise}"
    );
}
