//! Named, bounded proptest strategies shared by the integration tests, and
//! the small helpers they need (a reference closed loop on the nominal
//! model). Ranges are chosen to cover every physically sensible design of
//! a small DC drive, not just the paper's. Each test binary includes this
//! module (`mod strategies;`) and uses a part of it.

#![allow(dead_code)]

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use smc_core::controller::second_order::{EquivalentForm, SecondOrderConfig};
use smc_core::{Fopdt, NominalModel};

/// The configuration of a property test: `default_cases` cases unless
/// `PROPTEST_CASES` says otherwise, failures saved to and replayed from
/// `regressions` (a path relative to the crate, under
/// `tests/proptest-regressions/`).
pub fn config(regressions: &'static str, default_cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok());
    ProptestConfig {
        cases: cases.unwrap_or(default_cases),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..ProptestConfig::default()
    }
}

/// A nominal model from an FOPDT with gain 0.2-5 krpm/V, dead time 2-50 ms
/// and time constant 20 ms - 1 s.
pub fn model() -> impl Strategy<Value = NominalModel<f64>> {
    (0.2f64..5.0, 0.002f64..0.05, 0.02f64..1.0).prop_map(|(k, td, t)| {
        NominalModel::from_fopdt(&Fopdt { k, td, t }).expect("strategy yields valid FOPDT")
    })
}

/// Valid second-order SMC parameters on a random model.
pub fn second_order_config() -> impl Strategy<Value = SecondOrderConfig<f64>> {
    (
        model(),
        (0.0f64..100.0, 0.0f64..50.0, 0.05f64..5.0, 0.1f64..100.0),
        (0.0f64..1.0, 0.0f64..5.0),
        (1e-5f64..1e-2, 0.1f64..100.0),
        any::<bool>(),
        prop_oneof![
            Just(EquivalentForm::Derived),
            Just(EquivalentForm::PrintedE12)
        ],
    )
        .prop_map(|(model, surface, gains, timing, bumpless, form)| {
            second_order(model, surface, gains, timing, bumpless, form)
        })
}

/// The configuration of `model` with the surface `(kp, ki, kd, beta)`,
/// the gains `(lambda1, ks)` and the timing `(dt, u_max)`, off the
/// surface at the start.
fn second_order(
    model: NominalModel<f64>,
    (kp, ki, kd, beta): (f64, f64, f64, f64),
    (lambda1, ks): (f64, f64),
    (dt, u_max): (f64, f64),
    bumpless: bool,
    form: EquivalentForm,
) -> SecondOrderConfig<f64> {
    SecondOrderConfig {
        model,
        kp,
        ki,
        kd,
        beta,
        lambda1,
        ks,
        dt,
        u_max,
        bumpless,
        on_surface: false,
        form,
    }
}

/// Power-rate law parameters `(k, alpha)` and `tanh` width `omega`.
pub fn prrl_law() -> impl Strategy<Value = (f64, f64, f64)> {
    (0.1f64..100.0, 0.05f64..0.95, 0.1f64..100.0)
}

/// A scalar input: mostly ordinary values, sometimes huge, subnormal or
/// non-finite.
pub fn input() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        8 => -5.0f64..5.0,
        2 => -1e4f64..1e4,
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(1e300),
            Just(-1e300),
            Just(f64::MIN_POSITIVE / 4.0),
            Just(0.0),
        ],
    ]
}

/// A finite, moderate input.
pub fn finite_input() -> impl Strategy<Value = f64> + Clone {
    -5.0f64..5.0
}

/// One sample of (r, r', r'', y, y').
pub fn sample(x: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = [f64; 5]> {
    [x.clone(), x.clone(), x.clone(), x.clone(), x]
}

/// The nominal model `y'' = -An y' - Bn y + Cn u` integrated by classical
/// RK4 over `h` with `u` held: the reference plant of the core's tests
/// (the plant crate has the full-featured one; this one keeps the core's
/// tests free of it).
pub fn rk4_nominal(m: &NominalModel<f64>, y: f64, y_dot: f64, u: f64, h: f64) -> (f64, f64) {
    let f = |y: f64, v: f64| (v, m.accel(y, v, u, 0.0));
    let (k1y, k1v) = f(y, y_dot);
    let (k2y, k2v) = f(y + 0.5 * h * k1y, y_dot + 0.5 * h * k1v);
    let (k3y, k3v) = f(y + 0.5 * h * k2y, y_dot + 0.5 * h * k2v);
    let (k4y, k4v) = f(y + h * k3y, y_dot + h * k3v);
    (
        y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y),
        y_dot + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
    )
}

/// A valid PRRL / Eker 2-SMC design near the designed paper gains
/// (`smc_core::Design::paper`: beta 160, lambda1 79.5, ks 1.49, Omega 1.5,
/// k 20, alpha 0.5 on kp, ki, kd = 40, 2, 0.5), each gain within a factor
/// of about two, on the paper's model, at sample period `dt`, without an
/// input limit (`u_max = 1e9`). Returns the configuration and the
/// power-rate `(k, alpha)` and `tanh` width `omega`.
pub fn near_paper_design(
    dt: f64,
) -> impl Strategy<Value = (SecondOrderConfig<f64>, f64, f64, f64)> {
    (
        (20.0f64..80.0, 0.0f64..4.0, 0.25f64..1.0, 80.0f64..320.0),
        (40.0f64..160.0, 0.75f64..3.0, 0.75f64..3.0),
        (10.0f64..40.0, 0.3f64..0.8),
        any::<bool>(),
    )
        .prop_map(
            move |(surface, (lambda1, ks, omega), (k, alpha), bumpless)| {
                let paper = NominalModel::paper();
                let form = EquivalentForm::Derived;
                let cfg = second_order(paper, surface, (lambda1, ks), (dt, 1e9), bumpless, form);
                (cfg, k, alpha, omega)
            },
        )
}
