//! The Lyapunov functions of docs/PAPER.md never rise, over random valid designs near
//! the paper's (`strategies::near_paper_design`): the nominal closed loop
//! (D = 0, no saturation) is integrated finely (RK4, zero-order hold of
//! `u`, `dt = 10 us`) for a short horizon from rest towards a random set
//! point, and
//!
//! - Eker 2-SMC (tanh):  V = kd Cn l1 s^2/2 + s'^2/2
//! - PRRL 2-SMC:         V = kd Cn l1 s^2/2 + beta k |s|^(a+1)/(a+1) + s'^2/2
//! - PRRL 2-SMC, implicit: V = kd Cn l1 s^2/2 +
//!   beta k (Q^((1+a)/a)/(1+a) + h k Q^2/2) + s'^2/2, with `k Q` the implicit rate at `s` over the
//!   sample period `h` (`smc_core::reaching::implicit`): the integral of
//!   that rate from 0 to `|s|`, since `|s| = Q^(1/a) + h k Q`. The implicit
//!   rate is odd and increasing, so the continuous-time argument holds with
//!   it in place of `k |s|^a sign(s)`;
//!
//! must not rise above its running minimum by more than `TOL * V0`, and a
//! rise above `TOL_FINE * V0` must at least halve when the same loop is run
//! again at `dt / 4` (it is a discretisation error, which vanishes with
//! `dt`; the largest rises come from the PRRL's small `alpha`, whose
//! `|s|^alpha` is steep where `s` crosses 0). In
//! continuous time `V' = -kd Cn ks s' tanh(s'/Omega)` (Eker) and that minus
//! `beta s'^2` (PRRL), both `<= 0`; the sampled loop may rise by a
//! discretisation error of order `(omega dt)` relative to V0, with
//! `omega` the fastest pole of the s-loop (here at most about 2000 rad/s,
//! so `omega dt <= 0.02`). `crates/smc-core/tests/core_lyapunov.rs` (fixed gains, 1 s) and
//! `tests/plant_lyapunov.rs` (the plant crate's loop, designed gains) check
//! the same functions; this test covers the gain space.
//!
//! Case counts: `PROPTEST_CASES` overrides the default below (CI runs
//! 10,000).

mod strategies;

use proptest::prelude::*;
use smc_core::controller::second_order::SecondOrderConfig;
use smc_core::reaching::{ImplicitRate, PowerRate};
use smc_core::switching::Tanh;
use smc_core::{
    Controller, Eker2Smc, Measurement, NominalModel, Output, Prrl2Smc, Prrl2SmcImplicit, Reference,
};
use strategies::{near_paper_design, rk4_nominal};

/// Sample period of the integration, s.
const DT: f64 = 1e-5;
/// Horizon: 30 ms, several time constants of the designed s-loop
/// (160 rad/s) and of the fastest sliding error pole (kp/kd <= 320 rad/s).
const STEPS: usize = 3000;
/// Largest admitted rise of V above its running minimum, relative to V0
/// (1e-3 was exceeded, 1.3e-3, by a design with kd near 1 and beta = 80 in a
/// 10,000-case run; every rise above `TOL_FINE` must also halve at dt / 4).
const TOL: f64 = 1e-2;
/// A rise above this (relative to V0) must be a discretisation error: it
/// must at least halve when the loop is run again at `dt / 4`.
const TOL_FINE: f64 = 1e-5;

fn config() -> ProptestConfig {
    strategies::config("tests/proptest-regressions/lyapunov_properties.txt", 1000)
}

/// Runs the loop for the horizon `STEPS * DT` and returns the largest rise
/// of V above its running minimum relative to V0, and V_end / V0.
fn rise<C: Controller<f64>>(
    mut c: C,
    r: f64,
    v: impl Fn(&Output<f64>) -> f64,
) -> Result<(f64, f64), TestCaseError> {
    let dt = c.dt();
    let steps = (STEPS as f64 * DT / dt).round() as usize;
    let m = NominalModel::<f64>::paper();
    let (mut y, mut y_dot) = (0.0, 0.0);
    let reference = Reference::constant(r);
    let (mut v0, mut v_min, mut v_last, mut worst) = (f64::NAN, f64::INFINITY, 0.0, 0.0f64);
    for k in 0..steps {
        let o = c.step(&reference, &Measurement::full(y, y_dot));
        prop_assert!(k == 0 || o.status.is_empty(), "status at {k}: {o:?}");
        let vk = v(&o);
        prop_assert!(vk.is_finite());
        if k == 0 {
            v0 = vk;
            prop_assert!(v0 > 0.0);
        } else {
            worst = worst.max((vk - v_min) / v0);
        }
        v_min = v_min.min(vk);
        v_last = vk;
        (y, y_dot) = rk4_nominal(&m, y, y_dot, o.u, dt);
    }
    Ok((worst, v_last / v0))
}

/// The assertions on one design: `run(dt)` is the loop at sample period
/// `dt`.
fn check(run: impl Fn(f64) -> Result<(f64, f64), TestCaseError>) -> Result<(), TestCaseError> {
    let (worst, ratio) = run(DT)?;
    prop_assert!(worst <= TOL, "V rose by {worst} V0");
    prop_assert!(ratio <= 1.0, "V_end / V0 = {ratio}");
    if worst > TOL_FINE {
        let (fine, _) = run(DT / 4.0)?;
        prop_assert!(
            fine <= worst / 2.0,
            "rise {worst} V0 at dt = {DT}, {fine} V0 at dt / 4: not a discretisation error"
        );
    }
    Ok(())
}

/// The Lyapunov function of the closed loop of `cfg` at the output `o`,
/// `kd Cn lambda1 s^2 / 2 + reaching + s'^2 / 2`: `reaching` is the
/// reaching term's part at `o` (0 for Eker's law).
fn lyapunov(cfg: &SecondOrderConfig<f64>, o: &Output<f64>, reaching: f64) -> f64 {
    cfg.kd * cfg.model.cn * cfg.lambda1 * o.s * o.s / 2.0 + reaching + o.s_dot * o.s_dot / 2.0
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn eker_tanh_lyapunov_does_not_rise((cfg, _k, _alpha, omega) in near_paper_design(DT),
                                        r in 0.2f64..2.0) {
        let v = |o: &Output<f64>| lyapunov(&cfg, o, 0.0);
        let build = |dt| Eker2Smc::eker(SecondOrderConfig { dt, ..cfg }, Tanh::new(omega).unwrap()).unwrap();
        check(|dt| rise(build(dt), r, v))?;
    }

    #[test]
    fn prrl_lyapunov_does_not_rise((cfg, k, alpha, omega) in near_paper_design(DT),
                                   r in 0.2f64..2.0) {
        let v = |o: &Output<f64>| {
            lyapunov(&cfg, o, cfg.beta * k * o.s.abs().powf(alpha + 1.0) / (alpha + 1.0))
        };
        let build = |dt| Prrl2Smc::prrl(SecondOrderConfig { dt, ..cfg }, k, alpha, omega).unwrap();
        check(|dt| rise(build(dt), r, v))?;
    }

    #[test]
    fn prrl_implicit_lyapunov_does_not_rise((cfg, k, alpha, omega) in near_paper_design(DT),
                                            r in 0.2f64..2.0) {
        let law = PowerRate::new(k, alpha).unwrap();
        let run = |dt: f64| {
            let v = |o: &Output<f64>| {
                let q = law.implicit_rate(o.s.abs(), dt) / k;
                let reaching = cfg.beta
                    * k
                    * (q.powf((1.0 + alpha) / alpha) / (1.0 + alpha) + dt * k * q * q / 2.0);
                lyapunov(&cfg, o, reaching)
            };
            let c = Prrl2SmcImplicit::prrl_implicit(SecondOrderConfig { dt, ..cfg }, k, alpha, omega)
                .unwrap();
            rise(c, r, v)
        };
        check(run)?;
    }
}
