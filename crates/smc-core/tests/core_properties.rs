//! Property tests of the controllers' safety contract over random valid
//! gains, models and inputs (including NaN, +-inf, huge and subnormal
//! values): `u` is finite and `|u| <= u_max` at every step, a fault never
//! corrupts the state, and f32 agrees with f64.
//!
//! Case counts: `PROPTEST_CASES` overrides the default below.

mod strategies;

use proptest::prelude::*;
use smc_core::controller::second_order::SecondOrderConfig;
use smc_core::controller::smc::SmcConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::switching::{Sign, Tanh};
use smc_core::{
    Controller, Eker2Smc, Measurement, NominalModel, Prrl2Smc, Prrl2SmcImplicit, Reference, Smc,
    Status, SuperTwisting,
};
use strategies::{finite_input, input, prrl_law, sample, second_order_config};

fn config() -> ProptestConfig {
    strategies::config("tests/proptest-regressions/core_properties.txt", 2000)
}

/// A sample with at least one non-finite entry.
fn bad_sample() -> impl Strategy<Value = [f64; 5]> {
    (
        sample(finite_input()),
        0usize..5,
        prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    )
        .prop_map(|(mut x, i, v)| {
            x[i] = v;
            x
        })
}

fn drive<C: Controller<f64>>(c: &mut C, samples: &[[f64; 5]]) -> Result<(), TestCaseError> {
    let u_max = c.u_max();
    for x in samples {
        let r = Reference::new(x[0], x[1], x[2]);
        let m = Measurement::full(x[3], x[4]);
        let o = c.step(&r, &m);
        prop_assert!(o.u.is_finite(), "u = {} for {:?}", o.u, x);
        prop_assert!(o.u.abs() <= u_max, "|u| = {} > {u_max}", o.u.abs());
        if x.iter().any(|v| !v.is_finite()) {
            prop_assert!(o.status.contains(Status::FAULT));
        }
        for v in [o.u_eq, o.u_sw, o.s, o.s_dot, o.e, o.e_dot] {
            prop_assert!(!v.is_nan(), "NaN in breakdown {o:?}");
        }
    }
    // recovery: a finite sample after anything is a normal step
    let o = c.step(&Reference::constant(1.0), &Measurement::full(0.5, 0.0));
    prop_assert!(!o.status.contains(Status::FAULT), "no recovery: {o:?}");
    prop_assert!(o.u.is_finite() && o.u.abs() <= u_max);
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn prrl_output_is_bounded(cfg in second_order_config(), (k, alpha, omega) in prrl_law(),
                              samples in prop::collection::vec(sample(input()), 1..40)) {
        let mut c = Prrl2Smc::prrl(cfg, k, alpha, omega).unwrap();
        drive(&mut c, &samples)?;
    }

    #[test]
    fn prrl_implicit_output_is_bounded(cfg in second_order_config(),
                                       (k, alpha, omega) in prrl_law(),
                                       samples in prop::collection::vec(sample(input()), 1..40)) {
        let mut c = Prrl2SmcImplicit::prrl_implicit(cfg, k, alpha, omega).unwrap();
        drive(&mut c, &samples)?;
    }

    #[test]
    fn eker_output_is_bounded(cfg in second_order_config(), omega in 0.1f64..100.0,
                              samples in prop::collection::vec(sample(input()), 1..40)) {
        drive(&mut Eker2Smc::eker(cfg, Sign).unwrap(), &samples)?;
        drive(&mut Eker2Smc::eker(cfg, Tanh::new(omega).unwrap()).unwrap(), &samples)?;
    }

    #[test]
    fn smc_and_super_twisting_are_bounded(cfg in second_order_config(), lc in 1.0f64..500.0,
                              k_sw in 0.01f64..10.0, k1 in 0.1f64..100.0, k2 in 0.1f64..1000.0,
                              samples in prop::collection::vec(sample(input()), 1..40)) {
        let smc = SmcConfig { model: cfg.model, lc, dt: cfg.dt, u_max: cfg.u_max };
        drive(&mut Smc::classic(smc, k_sw, Sign).unwrap(), &samples)?;
        let st = SuperTwistingConfig { model: cfg.model, lc, k1, k2, dt: cfg.dt, u_max: cfg.u_max };
        drive(&mut SuperTwisting::new(st).unwrap(), &samples)?;
    }

    /// A fault leaves the controller exactly as it was: the step after it
    /// equals the step of a twin that never saw the bad sample.
    #[test]
    fn faults_do_not_corrupt_state(cfg in second_order_config(), (k, alpha, omega) in prrl_law(),
                                   before in prop::collection::vec(sample(finite_input()), 1..10),
                                   bad in bad_sample(), after in sample(finite_input())) {
        let mut a = Prrl2Smc::prrl(cfg, k, alpha, omega).unwrap();
        let mut b = a;
        let step = |c: &mut Prrl2Smc<f64>, x: &[f64; 5]| {
            c.step(&Reference::new(x[0], x[1], x[2]), &Measurement::full(x[3], x[4]))
        };
        for x in &before {
            step(&mut a, x);
            step(&mut b, x);
        }
        let o = step(&mut a, &bad);
        prop_assert!(o.status.contains(Status::FAULT));
        prop_assert_eq!(step(&mut a, &after), step(&mut b, &after));
    }

    /// f32 agrees with f64 on the first steps from the same inputs, within
    /// a first-order rounding bound (not a fitted constant):
    ///
    /// - `1e-4` of the magnitudes summed into `u` (the equivalent control
    ///   cancels large terms, so the rounding error scales with them, not
    ///   with `u`);
    /// - the f32 error of `s` and `s'` carried through the laws. `s` is built
    ///   by cancellation (`kp e + kd e'`, and `e = r - y`), so its absolute
    ///   error `ds` is bounded by `1e-6` (about 17 f32 ulps) of the
    ///   magnitudes it is built from, not of `s` itself; `s'` likewise with
    ///   `beta ds`. Through `beta k |s|^alpha sign(s)` that gives
    ///   `alpha (|s| - ds)^(alpha - 1) ds` away from 0 and the Hoelder bound
    ///   `2 ds^alpha` near it (the power law is steep at 0, which is where
    ///   the bumpless start puts `s`); through `tanh(s' / omega)` at most
    ///   `min(2, ds' / omega)`.
    ///
    /// A CI run found the case with `kp e` and `kd e'` cancelling to 3e-4
    /// of their size, which the former bound (relative to `s'` only) missed.
    #[test]
    fn f32_agrees_with_f64(cfg in second_order_config(), (k, alpha, omega) in prrl_law(),
                           samples in prop::collection::vec(sample(finite_input()), 1..4)) {
        let c32 = SecondOrderConfig::<f32> {
            model: NominalModel { an: cfg.model.an as f32, bn: cfg.model.bn as f32, cn: cfg.model.cn as f32 },
            kp: cfg.kp as f32, ki: cfg.ki as f32, kd: cfg.kd as f32, beta: cfg.beta as f32,
            lambda1: cfg.lambda1 as f32, ks: cfg.ks as f32, dt: cfg.dt as f32, u_max: cfg.u_max as f32,
            bumpless: cfg.bumpless, on_surface: cfg.on_surface, form: cfg.form,
        };
        let mut a = Prrl2Smc::prrl(cfg, k, alpha, omega).unwrap();
        let mut b = Prrl2Smc::prrl(c32, k as f32, alpha as f32, omega as f32).unwrap();
        let m = cfg.model;
        let kdcn = cfg.kd * m.cn;
        // magnitude of what `s` is built from, the largest so far (the
        // filter state carries earlier samples' rounding)
        let mut s_size = 0.0f64;
        let mut z_size = 0.0f64;
        for x in &samples {
            let x32 = x.map(|v| v as f32);
            let o64 = a.step(&Reference::new(x[0], x[1], x[2]), &Measurement::full(x[3], x[4]));
            let o32 = b.step(&Reference::new(x32[0], x32[1], x32[2]), &Measurement::full(x32[3], x32[4]));
            let [r, r_dot, r_ddot, y, y_dot] = x.map(f64::abs);
            let sigma_size = cfg.kp * (r + y) + cfg.kd * (r_dot + y_dot) + cfg.ki * z_size;
            s_size = s_size.max(sigma_size / cfg.beta + o64.s.abs());
            z_size += cfg.dt * (r + y);
            let ds = 1e-6 * s_size;
            let ds_dot = cfg.beta * ds;
            let sum = cfg.ki * (r + y) + cfg.kp * (r_dot + y_dot)
                + cfg.kd * (r_ddot + m.an * y_dot + m.bn * y);
            let summed = 1.0 + o64.u_eq.abs() + o64.u_sw.abs() + cfg.lambda1 * o64.s.abs()
                + sum / kdcn + cfg.ks * (1.0 + o64.s_dot.abs() / omega);
            let s = o64.s.abs();
            let power = if s > 2.0 * ds {
                alpha * (s - ds).powf(alpha - 1.0) * ds
            } else {
                2.0 * ds.powf(alpha)
            };
            let carried = cfg.beta * k * power / kdcn
                + cfg.lambda1 * ds
                + cfg.ks * (ds_dot / omega).min(2.0);
            let tol = 1e-4 * summed + carried;
            prop_assert!((f64::from(o32.u) - o64.u).abs() <= tol,
                "u32 = {} u64 = {} tol = {tol} (summed {summed}, carried {carried})", o32.u, o64.u);
        }
    }
}
