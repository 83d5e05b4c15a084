//! Arbitrary sequences of measurements and references (NaN, +-inf,
//! subnormals, huge values, repeats), resets and sample-period changes fed
//! to every controller, in f32 and f64, with or without a derivative
//! estimator, and to `motor_plant`'s data-built `AnyController`. Every
//! step is checked against the `Controller::step` contract
//! ([`crate::run_ops`]).

use crate::{AnyEst, Op, factor, run_ops};
use arbitrary::{self, Arbitrary};
use motor_plant::controllers::{
    ControllerSetup, ControllerSpec, EstimatorSpec, ReachingSpec, SurfaceSpec, SwitchingSpec,
};
use smc_core::controller::pid::{DerivativeOn, PidConfig};
use smc_core::controller::second_order::{EquivalentForm, SecondOrderConfig};
use smc_core::controller::smc::SmcConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::switching::{Saturation, Sign, Tanh};
use smc_core::{
    Controller, Design, Eker2Smc, FilteredDifference, Levant, NominalModel, Pid, Prrl2Smc, Real,
    Smc, SuperTwisting, WithEstimator,
};

/// Which controller.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Kind {
    Prrl,
    EkerSign,
    EkerTanh,
    SmcSign,
    SmcBoundaryLayer,
    SuperTwisting,
    Pid,
    PidOnError,
}

/// Which derivative estimator wraps it.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Est {
    None,
    Filtered,
    Levant,
}

/// Every parameter as the designed value times `factor(byte)`; `alpha`
/// maps its byte into (0, 1).
#[derive(Debug, Clone, Copy, Arbitrary)]
struct Params {
    an: i8,
    bn: i8,
    cn: i8,
    kp: i8,
    ki: i8,
    kd: i8,
    beta: i8,
    lambda1: i8,
    ks: i8,
    omega: i8,
    k: i8,
    alpha: u8,
    lc: i8,
    k1: i8,
    k2: i8,
    pid_kp: i8,
    pid_ki: i8,
    pid_kd: i8,
    pid_n: i8,
    dt: i8,
    u_max: i8,
    tau: i8,
    l: i8,
    bumpless: bool,
    printed: bool,
}

#[derive(Debug, Arbitrary)]
enum Case {
    Core {
        kind: Kind,
        est: Est,
        single: bool,
        params: Params,
        ops: Vec<Op>,
    },
    /// `motor_plant`'s `AnyController` (f64) from a `ControllerSetup`.
    Setup {
        which: u8,
        params: Params,
        ops: Vec<Op>,
    },
}

fn scaled<T: Real>(base: f64, b: i8) -> T {
    T::c(base * factor(b))
}

/// A bare controller of any kind in precision `T`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Bare<T> {
    Prrl(Prrl2Smc<T>),
    EkerSign(Eker2Smc<T, Sign>),
    EkerTanh(Eker2Smc<T, Tanh<T>>),
    SmcSign(Smc<T, smc_core::reaching::ConstantRate<T, Sign>>),
    SmcSat(Smc<T, smc_core::reaching::ConstantRate<T, Saturation<T>>>),
    St(SuperTwisting<T>),
    Pid(Pid<T>),
}

macro_rules! each {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            Bare::Prrl($c) => $body,
            Bare::EkerSign($c) => $body,
            Bare::EkerTanh($c) => $body,
            Bare::SmcSign($c) => $body,
            Bare::SmcSat($c) => $body,
            Bare::St($c) => $body,
            Bare::Pid($c) => $body,
        }
    };
}

impl<T: Real> Controller<T> for Bare<T> {
    fn step(
        &mut self,
        r: &smc_core::Reference<T>,
        m: &smc_core::Measurement<T>,
    ) -> smc_core::Output<T> {
        each!(self, c => c.step(r, m))
    }
    fn reset(&mut self) {
        each!(self, c => c.reset())
    }
    fn dt(&self) -> T {
        each!(self, c => c.dt())
    }
    fn u_max(&self) -> T {
        each!(self, c => c.u_max())
    }
}

fn build<T: Real>(kind: Kind, p: &Params, dt: T) -> Option<Bare<T>> {
    let d = Design::<f64>::paper();
    let paper = NominalModel::<f64>::paper();
    let model = NominalModel {
        an: scaled(paper.an, p.an),
        bn: scaled(paper.bn, p.bn),
        cn: scaled(paper.cn, p.cn),
    };
    let u_max = scaled(d.spec.u_max, p.u_max);
    let so = SecondOrderConfig {
        model,
        kp: scaled(d.spec.kp, p.kp),
        ki: scaled(d.spec.ki, p.ki),
        kd: scaled(d.spec.kd, p.kd),
        beta: scaled(d.beta, p.beta),
        lambda1: scaled(d.lambda1, p.lambda1),
        ks: scaled(d.ks, p.ks),
        dt,
        u_max,
        bumpless: p.bumpless,
        on_surface: false,
        form: if p.printed {
            EquivalentForm::PrintedE12
        } else {
            EquivalentForm::Derived
        },
    };
    let omega = scaled(d.omega, p.omega);
    let smc = SmcConfig {
        model,
        lc: scaled(d.lambda, p.lc),
        dt,
        u_max,
    };
    let pid = PidConfig::new(
        scaled(2.0, p.pid_kp),
        scaled(10.0, p.pid_ki),
        scaled(0.02, p.pid_kd),
        dt,
        u_max,
    )
    .with_filter(scaled(10.0, p.pid_n));
    let alpha = T::c((f64::from(p.alpha) + 0.5) / 256.0);
    let built = match kind {
        Kind::Prrl => Prrl2Smc::prrl(so, scaled(d.k, p.k), alpha, omega).map(Bare::Prrl),
        Kind::EkerSign => Eker2Smc::eker(so, Sign).map(Bare::EkerSign),
        Kind::EkerTanh => Tanh::new(omega)
            .and_then(|w| Eker2Smc::eker(so, w))
            .map(Bare::EkerTanh),
        Kind::SmcSign => Smc::classic(smc, scaled(d.ks, p.ks), Sign).map(Bare::SmcSign),
        Kind::SmcBoundaryLayer => Saturation::new(scaled(d.phi, p.omega))
            .and_then(|w| Smc::classic(smc, scaled(d.ks, p.ks), w))
            .map(Bare::SmcSat),
        Kind::SuperTwisting => SuperTwisting::new(SuperTwistingConfig {
            model,
            lc: smc.lc,
            k1: scaled(d.k1, p.k1),
            k2: scaled(d.k2, p.k2),
            dt,
            u_max,
        })
        .map(Bare::St),
        Kind::Pid => Pid::new(pid).map(Bare::Pid),
        Kind::PidOnError => Pid::new(pid.with_derivative_on(DerivativeOn::Error)).map(Bare::Pid),
    };
    built.ok()
}

fn estimator<T: Real>(est: Est, p: &Params, dt: T) -> Option<AnyEst<T>> {
    match est {
        Est::None => None,
        Est::Filtered => FilteredDifference::new(dt, scaled(1e-3, p.tau))
            .ok()
            .map(AnyEst::Filtered),
        Est::Levant => Levant::new(scaled(1e4, p.l), dt).ok().map(AnyEst::Levant),
    }
}

fn core_case<T: Real>(kind: Kind, est: Est, p: &Params, ops: &[Op]) {
    let dt: T = scaled(1e-4, p.dt);
    let Some(bare) = build::<T>(kind, p, dt) else {
        return;
    };
    match est {
        Est::None => run_ops(bare, dt, |dt| build::<T>(kind, p, dt), |c| *c, ops),
        _ => {
            let Some(e) = estimator::<T>(est, p, dt) else {
                return;
            };
            let wrap = |dt: T| {
                Some(WithEstimator::new(
                    build(kind, p, dt)?,
                    estimator(est, p, dt)?,
                ))
            };
            run_ops(WithEstimator::new(bare, e), dt, wrap, |c| c.inner, ops);
        }
    }
}

fn setup(which: u8, p: &Params, dt: f64) -> ControllerSetup {
    let d = Design::<f64>::paper();
    let surface = SurfaceSpec {
        kp: scaled(d.spec.kp, p.kp),
        ki: scaled(d.spec.ki, p.ki),
        kd: scaled(d.spec.kd, p.kd),
        beta: scaled(d.beta, p.beta),
        on_surface: false,
    };
    let spec = match which % 9 {
        7 => ControllerSpec::Reaching2Smc {
            surface,
            lambda1: scaled(d.lambda1, p.lambda1),
            ks: scaled(d.ks, p.ks),
            switching: SwitchingSpec::Smooth {
                delta: scaled(d.omega, p.omega),
            },
            reaching: ReachingSpec::DoublePower {
                k1: scaled(d.k, p.k),
                alpha1: 1.0 + f64::from(p.alpha) / 64.0 + 1e-3,
                k2: scaled(d.k, p.k1),
                alpha2: (f64::from(p.alpha) + 0.5) / 256.0,
            },
            bumpless: p.bumpless,
            discretisation: smc_core::Discretisation::Explicit,
        },
        8 => ControllerSpec::SmcReaching {
            lc: scaled(d.lambda, p.lc),
            reaching: ReachingSpec::Exponential {
                eps: scaled(d.ks * 644.0, p.ks),
                q: scaled(d.omega_s, p.k2),
                switching: SwitchingSpec::Tanh {
                    omega: scaled(d.phi, p.omega),
                },
            },
            discretisation: smc_core::Discretisation::Explicit,
        },
        k => crate::designed_spec(k),
    };
    ControllerSetup {
        dt,
        u_max: scaled(d.spec.u_max, p.u_max),
        estimator: if p.printed {
            EstimatorSpec::levant(scaled(1e4, p.l))
        } else {
            EstimatorSpec::FilteredDifference {
                tau: scaled(1e-3, p.tau),
            }
        },
        ..ControllerSetup::new(spec)
    }
}

/// The `step_sequence` target: decodes `data` as a [`Case`] (as
/// `fuzz_target!` does) and runs it through [`crate::run_ops`]; panics on a
/// broken contract.
pub fn step_sequence(data: &[u8]) {
    let Some(case) = crate::decode::<Case>(data) else {
        return;
    };
    crate::begin_case();
    match case {
        Case::Core {
            kind,
            est,
            single,
            params,
            ops,
        } => {
            if single {
                core_case::<f32>(kind, est, &params, &ops);
            } else {
                core_case::<f64>(kind, est, &params, &ops);
            }
        }
        Case::Setup { which, params, ops } => {
            let dt = scaled(1e-4, params.dt);
            let Ok(c) = setup(which, &params, dt).build() else {
                return;
            };
            let rebuild = |dt: f64| setup(which, &params, dt).build().ok();
            run_ops(c, dt, rebuild, |c| c.inner.inner, &ops);
        }
    }
}
