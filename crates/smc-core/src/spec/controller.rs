//! Controllers as data: [`ControllerSpec`] (which controller, with its own
//! parameters) and the controllers it builds, [`BareController`]; the setup
//! around it is [`ControllerSetup`](super::ControllerSetup)(super::ControllerSetup), the built
//! whole [`AnyController`](super::AnyController)(super::AnyController).

use super::defaults;
use super::reaching::{AnyReaching, ReachingSpec};
use super::surface::SurfaceSpec;
use super::switching::{AnySwitching, SwitchingSpec};
use crate::NominalModel;
use crate::controller::second_order::{EquivalentForm, ReachingTerm, SecondOrderSmc};
use crate::reaching::{Discretisation, Discretised, PowerRate};
use crate::tuning::{self, ZnRule};
use crate::{
    Controller, DerivativeOn, Eker2Smc, Error, Fopdt, Measurement, Output, Pid, PidConfig,
    Reference, SecondOrderConfig, Smc, SmcConfig, SuperTwisting, SuperTwistingConfig, Tanh,
};
use serde::{Deserialize, Serialize};

/// Which Ziegler-Nichols rule set tunes a [`ControllerSpec::PidZn`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ZnMethod {
    /// Ultimate gain and period of the FOPDT (closed-loop rules).
    #[default]
    UltimateGain,
    /// Process reaction curve (open-loop rules).
    ReactionCurve,
}

/// A reaching law of a spec in its chosen discretisation, in the
/// precision `T`.
pub type DiscretisedReaching<T = f64> = Discretised<AnyReaching<T>, T>;

/// The PRRL 2-SMC a [`ControllerSpec::Prrl`] builds: [`crate::Prrl2Smc`]
/// with its power rate law in the spec's [`Discretisation`].
pub type PrrlDiscretised<T = f64> =
    SecondOrderSmc<T, ReachingTerm<Discretised<PowerRate<T>, T>>, Tanh<T>>;

family! {
    /// Which controller, with its own parameters (plant model, sample period
    /// and limit are in [`ControllerSetup`](super::ControllerSetup)).
    pub enum ControllerSpec;
    /// The controllers an [`AnyController`](super::AnyController) can hold, built by
    /// [`ControllerSpec::build`].
    pub enum BareController: Controller;
    build(model: &NominalModel<f64>, dt: f64, u_max: f64);
    dispatch {
        #[inline(always)]
        mut fn step(reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T>;
        mut fn reset();
        ref fn dt() -> T;
        ref fn u_max() -> T;
    }

    /// The paper's PRRL 2-SMC (derived law, `tanh` switching).
    Prrl {
        /// Surface.
        #[serde(default)]
        surface: SurfaceSpec,
        /// `lambda1`, V per unit of `s`.
        #[serde(default = "defaults::lambda1")]
        lambda1: f64,
        /// `ks`, V.
        #[serde(default = "defaults::ks")]
        ks: f64,
        /// `tanh` width `Omega`, units of `s'`.
        #[serde(default = "defaults::omega")]
        omega: f64,
        /// Power-rate gain `k`.
        #[serde(default = "defaults::k")]
        k: f64,
        /// Power-rate exponent `alpha`.
        #[serde(default = "defaults::alpha")]
        alpha: f64,
        /// Bumpless start.
        #[serde(default = "defaults::yes")]
        bumpless: bool,
        /// `false`: as derived (default); `true`: as printed in Eq. 25/40
        /// without `kd Bn ym` (docs/PAPER.md, E12), for the ablation only.
        #[serde(default)]
        printed: bool,
        /// Discretisation of the reaching law (default explicit, the
        /// paper's; `implicit`: backward Euler, no numerical chattering).
        #[serde(default, skip_serializing_if = "Discretisation::is_explicit")]
        discretisation: Discretisation,
    } => PrrlDiscretised<T> = SecondOrderSmc::new(
        second_order(model, dt, u_max, &surface, lambda1, ks, bumpless, printed)?,
        ReachingTerm(Discretised::new(
            PowerRate::new(T::c(k), T::c(alpha))?,
            discretisation,
            T::c(dt),
        )?),
        Tanh::new(T::c(omega))?,
    )?,
        example Self::prrl();
    /// Eker's 2-SMC.
    Eker {
        /// Surface.
        #[serde(default)]
        surface: SurfaceSpec,
        /// `lambda1`, V per unit of `s`.
        #[serde(default = "defaults::lambda1")]
        lambda1: f64,
        /// `ks`, V.
        #[serde(default = "defaults::ks")]
        ks: f64,
        /// Switching function on `s'` (default `tanh(s'/Omega)`, Eq. 17).
        #[serde(default = "defaults::tanh")]
        switching: SwitchingSpec,
        /// Bumpless start.
        #[serde(default = "defaults::yes")]
        bumpless: bool,
        /// Discretisation of the switching term (default explicit;
        /// `implicit`: with `Sign` or `Saturation`, the boundary layer
        /// widened by `dt kd Cn ks`, [`SwitchingSpec::implicit`]).
        #[serde(default, skip_serializing_if = "Discretisation::is_explicit")]
        discretisation: Discretisation,
    } => Eker2Smc<T, AnySwitching<T>> = Eker2Smc::eker(
        second_order(model, dt, u_max, &surface, lambda1, ks, bumpless, false)?,
        eker_switching(switching, discretisation, dt * surface.kd * model.cn * ks)?.build_as()?,
    )?,
        example Self::eker_tanh();
    /// A 2-SMC on the PID surface with any reaching law in the equivalent
    /// control (the PRRL generalised).
    Reaching2Smc {
        /// Surface.
        #[serde(default)]
        surface: SurfaceSpec,
        /// `lambda1`, V per unit of `s`.
        #[serde(default = "defaults::lambda1")]
        lambda1: f64,
        /// `ks`, V.
        #[serde(default = "defaults::ks")]
        ks: f64,
        /// Switching function on `s'`.
        #[serde(default = "defaults::tanh")]
        switching: SwitchingSpec,
        /// Reaching law.
        reaching: ReachingSpec,
        /// Bumpless start.
        #[serde(default = "defaults::yes")]
        bumpless: bool,
        /// Discretisation of the reaching law (default explicit, the
        /// paper's; `implicit`: backward Euler, no numerical chattering).
        #[serde(default, skip_serializing_if = "Discretisation::is_explicit")]
        discretisation: Discretisation,
    } => SecondOrderSmc<T, ReachingTerm<DiscretisedReaching<T>>, AnySwitching<T>> = SecondOrderSmc::new(
        second_order(model, dt, u_max, &surface, lambda1, ks, bumpless, false)?,
        ReachingTerm(reaching.build_discretised_as(discretisation, dt)?),
        switching.build_as()?,
    )?,
        example Self::reaching_2smc(ReachingSpec::PowerRate { k: 20.0, alpha: 0.5 });
    /// First-order SMC `u = u_eq + k_sw w(s)` on `s = e' + lc e`.
    Smc {
        /// Surface slope, 1/s.
        #[serde(default = "defaults::lc")]
        lc: f64,
        /// Switching gain, V.
        #[serde(default = "defaults::ks")]
        k_sw: f64,
        /// Switching function (default: boundary layer `phi`).
        #[serde(default = "defaults::boundary_layer")]
        switching: SwitchingSpec,
        /// Discretisation of the reaching law (default explicit, the
        /// paper's; `implicit`: backward Euler, no numerical chattering).
        #[serde(default, skip_serializing_if = "Discretisation::is_explicit")]
        discretisation: Discretisation,
    } => Smc<T, DiscretisedReaching<T>> = first_order(model, dt, u_max, lc, k_sw, switching, discretisation)?,
        example Self::smc();
    /// First-order SMC with any reaching law.
    SmcReaching {
        /// Surface slope, 1/s.
        #[serde(default = "defaults::lc")]
        lc: f64,
        /// Reaching law.
        reaching: ReachingSpec,
        /// Discretisation of the reaching law (default explicit, the
        /// paper's; `implicit`: backward Euler, no numerical chattering).
        #[serde(default, skip_serializing_if = "Discretisation::is_explicit")]
        discretisation: Discretisation,
    } => Smc<T, DiscretisedReaching<T>> = Smc::new(
        SmcConfig { model: super::model_as(model)?, lc: T::c(lc), dt: T::c(dt), u_max: T::c(u_max) },
        reaching.build_discretised_as(discretisation, dt)?,
    )?,
        example Self::SmcReaching {
            lc: 80.0,
            reaching: ReachingSpec::Exponential { eps: 2.0, q: 5.0, switching: SwitchingSpec::Sign },
            discretisation: Discretisation::Explicit,
        };
    /// Super-twisting on `s = e' + lc e`.
    SuperTwisting {
        /// Surface slope, 1/s.
        #[serde(default = "defaults::lc")]
        lc: f64,
        /// Square-root gain.
        #[serde(default = "defaults::k1")]
        k1: f64,
        /// Integral gain.
        #[serde(default = "defaults::k2")]
        k2: f64,
        /// Discretisation (default explicit; `implicit`: the implicit
        /// super-twisting algorithm).
        #[serde(default, skip_serializing_if = "Discretisation::is_explicit")]
        discretisation: Discretisation,
    } => SuperTwisting<T> = SuperTwisting::with_discretisation(
        SuperTwistingConfig {
            model: super::model_as(model)?,
            lc: T::c(lc),
            k1: T::c(k1),
            k2: T::c(k2),
            dt: T::c(dt),
            u_max: T::c(u_max),
        },
        discretisation,
    )?,
        example Self::super_twisting();
    /// PID with explicit gains (V/krpm, V/(krpm s), V s/krpm).
    Pid {
        /// Proportional gain.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
        /// Derivative filter coefficient `N`.
        #[serde(default = "defaults::pid_n")]
        n: f64,
        /// Derivative on error or on measurement.
        #[serde(default)]
        derivative_on_error: bool,
    } => Pid<T> = Pid::new(pid_config(kp, ki, kd, n, derivative_on_error, dt, u_max))?,
        example Self::Pid { kp: 2.0, ki: 20.0, kd: 0.01, n: 10.0, derivative_on_error: false };
    /// PID tuned by Ziegler-Nichols from an FOPDT (default: the paper's).
    PidZn {
        /// Rule set.
        #[serde(default)]
        method: ZnMethod,
        /// FOPDT gain, krpm/V.
        #[serde(default = "defaults::fopdt_k")]
        k: f64,
        /// FOPDT dead time, s.
        #[serde(default = "defaults::fopdt_td")]
        td: f64,
        /// FOPDT time constant, s.
        #[serde(default = "defaults::fopdt_t")]
        t: f64,
        /// Derivative filter coefficient `N`.
        #[serde(default = "defaults::pid_n")]
        n: f64,
        /// Derivative on error (the textbook form the rules assume; the
        /// default here) or on measurement.
        #[serde(default = "defaults::yes")]
        derivative_on_error: bool,
    } => Pid<T> = pid_zn(dt, u_max, method, k, td, t, n, derivative_on_error)?,
        example Self::pid_zn();
}

impl ControllerSpec {
    /// The paper's PRRL 2-SMC with the designed gains.
    pub fn prrl() -> Self {
        ControllerSpec::Prrl {
            surface: SurfaceSpec::default(),
            lambda1: defaults::lambda1(),
            ks: defaults::ks(),
            omega: defaults::omega(),
            k: defaults::k(),
            alpha: defaults::alpha(),
            bumpless: true,
            printed: false,
            discretisation: Discretisation::Explicit,
        }
    }
    /// The paper's PRRL 2-SMC with the power rate law in its implicit
    /// discretisation ([`crate::reaching::implicit`]).
    pub fn prrl_implicit() -> Self {
        Self::prrl().implicit()
    }
    /// The discretisation of the controller's reaching law (of the
    /// super-twisting algorithm, of Eker's switching term); `None` for the
    /// PIDs.
    pub fn discretisation(&self) -> Option<Discretisation> {
        match *self {
            ControllerSpec::Prrl { discretisation, .. }
            | ControllerSpec::Reaching2Smc { discretisation, .. }
            | ControllerSpec::Smc { discretisation, .. }
            | ControllerSpec::SmcReaching { discretisation, .. }
            | ControllerSpec::SuperTwisting { discretisation, .. }
            | ControllerSpec::Eker { discretisation, .. } => Some(discretisation),
            ControllerSpec::Pid { .. } | ControllerSpec::PidZn { .. } => None,
        }
    }
    /// The same controller in the implicit discretisation (unchanged for
    /// a controller without one, [`discretisation`](Self::discretisation)
    /// `None`).
    pub fn implicit(mut self) -> Self {
        match &mut self {
            ControllerSpec::Prrl { discretisation, .. }
            | ControllerSpec::Reaching2Smc { discretisation, .. }
            | ControllerSpec::Smc { discretisation, .. }
            | ControllerSpec::SmcReaching { discretisation, .. }
            | ControllerSpec::SuperTwisting { discretisation, .. }
            | ControllerSpec::Eker { discretisation, .. } => {
                *discretisation = Discretisation::Implicit;
            }
            ControllerSpec::Pid { .. } | ControllerSpec::PidZn { .. } => {}
        }
        self
    }
    /// The PRRL law exactly as printed (docs/PAPER.md, E12), for the ablation.
    pub fn prrl_printed() -> Self {
        let mut spec = Self::prrl();
        if let ControllerSpec::Prrl { printed, .. } = &mut spec {
            *printed = true;
        }
        spec
    }
    /// Eker's 2-SMC with the designed gains and the given switching.
    pub fn eker(switching: SwitchingSpec) -> Self {
        ControllerSpec::Eker {
            surface: SurfaceSpec::default(),
            lambda1: defaults::lambda1(),
            ks: defaults::ks(),
            switching,
            bumpless: true,
            discretisation: Discretisation::Explicit,
        }
    }
    /// The 2-SMC with the designed surface and gains, `tanh(s'/Omega)`
    /// switching and `reaching` in the equivalent control (the PRRL
    /// generalised), explicit.
    pub fn reaching_2smc(reaching: ReachingSpec) -> Self {
        ControllerSpec::Reaching2Smc {
            surface: SurfaceSpec::default(),
            lambda1: defaults::lambda1(),
            ks: defaults::ks(),
            switching: defaults::tanh(),
            reaching,
            bumpless: true,
            discretisation: Discretisation::Explicit,
        }
    }
    /// Eker's 2-SMC with `tanh(s'/Omega)` (Eq. 17).
    pub fn eker_tanh() -> Self {
        Self::eker(defaults::tanh())
    }
    /// First-order SMC with the designed boundary layer.
    pub fn smc() -> Self {
        ControllerSpec::Smc {
            lc: defaults::lc(),
            k_sw: defaults::ks(),
            switching: defaults::boundary_layer(),
            discretisation: Discretisation::Explicit,
        }
    }
    /// Super-twisting with the designed gains.
    pub fn super_twisting() -> Self {
        ControllerSpec::SuperTwisting {
            lc: defaults::lc(),
            k1: defaults::k1(),
            k2: defaults::k2(),
            discretisation: Discretisation::Explicit,
        }
    }
    /// PID by the Ziegler-Nichols ultimate-gain rules on the paper's FOPDT.
    pub fn pid_zn() -> Self {
        ControllerSpec::PidZn {
            method: ZnMethod::UltimateGain,
            k: defaults::fopdt_k(),
            td: defaults::fopdt_td(),
            t: defaults::fopdt_t(),
            n: defaults::pid_n(),
            derivative_on_error: true,
        }
    }
    /// A short label for tables and plots.
    pub fn label(&self) -> &'static str {
        let implicit = Some(Discretisation::Implicit);
        match self {
            ControllerSpec::Prrl { printed: false, .. } if self.discretisation() == implicit => {
                "PRRL 2-SMC (implicit)"
            }
            ControllerSpec::Smc { .. } | ControllerSpec::SmcReaching { .. }
                if self.discretisation() == implicit =>
            {
                "SMC (implicit)"
            }
            ControllerSpec::SuperTwisting { .. } if self.discretisation() == implicit => {
                "super-twisting (implicit)"
            }
            ControllerSpec::Reaching2Smc { .. } if self.discretisation() == implicit => {
                "reaching-law 2-SMC (implicit)"
            }
            ControllerSpec::Eker { .. } if self.discretisation() == implicit => "2-SMC (implicit)",
            ControllerSpec::Prrl { printed: false, .. } => "PRRL 2-SMC",
            ControllerSpec::Prrl { printed: true, .. } => "PRRL 2-SMC (as printed)",
            ControllerSpec::Eker {
                switching: SwitchingSpec::Sign,
                ..
            } => "2-SMC (sign)",
            ControllerSpec::Eker { .. } => "2-SMC",
            ControllerSpec::Reaching2Smc { .. } => "reaching-law 2-SMC",
            ControllerSpec::Smc { .. } | ControllerSpec::SmcReaching { .. } => "SMC",
            ControllerSpec::SuperTwisting { .. } => "super-twisting",
            ControllerSpec::Pid { .. } => "PID",
            ControllerSpec::PidZn { .. } => "PID (ZN)",
        }
    }
}

/// The configuration of a 2-SMC on the PID surface, in the precision `T`.
#[allow(clippy::too_many_arguments)]
pub(super) fn second_order<T: crate::Real>(
    model: &NominalModel<f64>,
    dt: f64,
    u_max: f64,
    surface: &SurfaceSpec,
    lambda1: f64,
    ks: f64,
    bumpless: bool,
    printed: bool,
) -> Result<SecondOrderConfig<T>, Error> {
    Ok(SecondOrderConfig {
        model: super::model_as(model)?,
        kp: T::c(surface.kp),
        ki: T::c(surface.ki),
        kd: T::c(surface.kd),
        beta: T::c(surface.beta),
        lambda1: T::c(lambda1),
        ks: T::c(ks),
        dt: T::c(dt),
        u_max: T::c(u_max),
        bumpless,
        on_surface: surface.on_surface,
        form: if printed {
            EquivalentForm::PrintedE12
        } else {
            EquivalentForm::Derived
        },
    })
}

/// Eker's switching function on `s'` in the discretisation `d`: the
/// switching term enters `s''` as `kd Cn ks w(s')` (Eq. 16), so its implicit
/// step is over `width = dt kd Cn ks` ([`SwitchingSpec::implicit`]).
fn eker_switching(
    switching: SwitchingSpec,
    d: Discretisation,
    width: f64,
) -> Result<SwitchingSpec, Error> {
    match d {
        Discretisation::Explicit => Ok(switching),
        Discretisation::Implicit => switching.implicit(width),
    }
}

/// The first-order SMC `u = u_eq + k_sw w(s)`: the constant-rate law
/// `eps = k_sw Cn`, the product in `T` (as [`Smc::classic`] forms it;
/// error naming `k_sw`).
fn first_order<T: crate::Real>(
    model: &NominalModel<f64>,
    dt: f64,
    u_max: f64,
    lc: f64,
    k_sw: f64,
    switching: SwitchingSpec,
    discretisation: Discretisation,
) -> Result<Smc<T, DiscretisedReaching<T>>, Error> {
    let model = super::model_as::<T>(model)?;
    let k_sw = crate::error::check::positive("k_sw", T::c(k_sw))?;
    let law = AnyReaching::ConstantRate(crate::ConstantRate::new(
        k_sw * model.cn,
        switching.build_as()?,
    )?);
    if discretisation == Discretisation::Implicit && !law.has_implicit() {
        return Err(Error::Inconsistent {
            name: "discretisation",
            why: super::reaching::IMPLICIT_LAWS,
        });
    }
    Smc::new(
        SmcConfig {
            model,
            lc: T::c(lc),
            dt: T::c(dt),
            u_max: T::c(u_max),
        },
        Discretised::new(law, discretisation, T::c(dt))?,
    )
}

/// The PID tuned by the Ziegler-Nichols rules `method` on the FOPDT
/// `(k, td, t)`.
#[allow(clippy::too_many_arguments)]
fn pid_zn<T: crate::Real>(
    dt: f64,
    u_max: f64,
    method: ZnMethod,
    k: f64,
    td: f64,
    t: f64,
    n: f64,
    derivative_on_error: bool,
) -> Result<Pid<T>, Error> {
    let f = Fopdt::new(k, td, t)?;
    let gains = match method {
        ZnMethod::UltimateGain => tuning::ultimate_gain(&f, ZnRule::Pid)?,
        ZnMethod::ReactionCurve => tuning::reaction_curve(&f, ZnRule::Pid)?,
    }
    .parallel();
    Pid::new(pid_config(
        gains.kp,
        gains.ki,
        gains.kd,
        n,
        derivative_on_error,
        dt,
        u_max,
    ))
}

fn pid_config<T: crate::Real>(
    kp: f64,
    ki: f64,
    kd: f64,
    n: f64,
    on_error: bool,
    dt: f64,
    u_max: f64,
) -> PidConfig<T> {
    PidConfig::new(T::c(kp), T::c(ki), T::c(kd), T::c(dt), T::c(u_max))
        .with_filter(T::c(n))
        .with_derivative_on(if on_error {
            DerivativeOn::Error
        } else {
            DerivativeOn::Measurement
        })
}
