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

/// The loop sampled at the controller's period (zero-order hold), the
/// plant integrated by RK4 in 10 us substeps, from rest towards 1 krpm for
/// `t_end`: the largest rise of V above its running minimum over the last
/// half of the run, relative to V at its start (where the loop is near the
/// surface and only a limit cycle can keep V from settling).
fn run_sampled<C: Controller<f64>>(mut c: C, v: impl Fn(&Output<f64>) -> f64, t_end: f64) -> f64 {
    let m = NominalModel::<f64>::paper();
    let (mut y, mut y_dot) = (0.0, 0.0);
    let r = Reference::constant(1.0);
    let dt = c.dt();
    let substeps = (dt / DT).round() as usize;
    let n = (t_end / dt).round() as usize;
    let (mut v_half, mut v_min, mut worst) = (f64::NAN, f64::INFINITY, 0.0f64);
    for k in 0..n {
        let o = c.step(&r, &Measurement::full(y, y_dot));
        let vk = v(&o);
        if k == n / 2 {
            v_half = vk;
        }
        if k >= n / 2 {
            worst = worst.max(vk - v_min);
            v_min = v_min.min(vk);
        }
        for _ in 0..substeps {
            (y, y_dot) = rk4_nominal(&m, y, y_dot, o.u, dt / substeps as f64);
        }
    }
    worst / v_half
}

/// At 1 kHz, the designed gains: the explicit PRRL's V keeps rising
/// above its running minimum in steady state (the limit cycle of
/// docs/PAPER.md, Discretisation: V returns to its level every period),
/// while the implicit law's V settles.
#[test]
fn implicit_lyapunov_settles_where_the_explicit_one_cycles() {
    let d = smc_core::Design::<f64>::paper();
    let cfg = SecondOrderConfig {
        dt: 1e-3,
        u_max: 1e9,
        ..d.second_order()
    };
    let kd_cn_l1 = cfg.kd * cfg.model.cn * cfg.lambda1;
    let (beta, k, alpha) = (cfg.beta, d.k, d.alpha);
    let law = smc_core::PowerRate::new(k, alpha).unwrap();
    let explicit = Prrl2Smc::prrl(cfg, k, alpha, d.omega).unwrap();
    let v = |o: &Output<f64>| {
        kd_cn_l1 * o.s * o.s / 2.0
            + beta * k * o.s.abs().powf(alpha + 1.0) / (alpha + 1.0)
            + o.s_dot * o.s_dot / 2.0
    };
    let rise_explicit = run_sampled(explicit, v, 0.5);
    let implicit = smc_core::Prrl2SmcImplicit::prrl_implicit(cfg, k, alpha, d.omega).unwrap();
    let v_implicit = |o: &Output<f64>| {
        use smc_core::ImplicitRate;
        let q = law.implicit_rate(o.s.abs(), cfg.dt) / k;
        kd_cn_l1 * o.s * o.s / 2.0
            + beta * k * (q.powf((1.0 + alpha) / alpha) / (1.0 + alpha) + cfg.dt * k * q * q / 2.0)
            + o.s_dot * o.s_dot / 2.0
    };
    let rise_implicit = run_sampled(implicit, v_implicit, 0.5);
    println!("explicit {rise_explicit:e}, implicit {rise_implicit:e}");
    assert!(
        rise_explicit > 0.5,
        "explicit: V rose by {rise_explicit} V(t/2)"
    );
    assert!(
        rise_implicit < 1e-3,
        "implicit: V rose by {rise_implicit} V(t/2)"
    );
}
