//! Second-order sliding mode control on the PID surface: Eker's 2-SMC
//! (Eq. 12-17) and the paper's power-rate-reaching-law 2-SMC (Eq. 21-26).
//!
//! Both share the surface `s' + beta s = kp e + ki int(e) + kd e'`
//! ([`PidSurface`]) and the switching control `u_sw = lambda1 s + ks w(s')`.
//! They differ in the damping term of the equivalent control:
//!
//! ```text
//! u_eq = [ki e + kp e' + kd (yr'' + An ym' + Bn ym) + TERM] / (kd Cn)
//!   Eker 2-SMC:  TERM = -beta s'                       (s'' = 0, D = 0)
//!   PRRL 2-SMC:  TERM = +beta k |s|^alpha sign(s)      (s' = -k|s|^alpha sign s)
//! ```
//!
//! These are the laws as they follow from the paper's derivation (docs/PAPER.md),
//! not as printed: the equivalent control comes from `s'' = 0` (the text
//! says `s' = 0`, E2); the whole bracket is divided by `kd Cn` (the printed
//! Eq. 13 closes the bracket early, E3); the smooth switching is `tanh`
//! (printed "sin", E4); and the term `kd Bn ym`, which Eq. 24, 25 and 40 drop
//! (E12), is kept. The printed PRRL law is available as
//! [`EquivalentForm::PrintedE12`] for ablation only; it is never the
//! default.
//!
//! Closed loop of the sliding variable (docs/PAPER.md):
//!
//! ```text
//! Eker:  s'' = -kd Cn (lambda1 s + ks w(s')) - kd D
//! PRRL:  s'' = -beta (s' + k|s|^alpha sign s) - kd Cn (lambda1 s + ks w(s')) - kd D
//! ```
//!
//! # Saturation and anti-windup
//! The command is clamped to `[-u_max, u_max]` (`Status::SATURATED`). While
//! clamped at `+u_max`, neither the error integral `z` nor the filter state
//! `s` may increase (at `-u_max`, decrease): conditional integration, chosen
//! because `lambda1 s`, which `z` drives through `sigma`, is the term of `u`
//! that grows without bound under windup. `Status::WINDUP_HELD` reports it.
//!
//! # Start, reset, faults
//! With `bumpless` set (the default), the first step sets `z = 0` and
//! `s = sigma / beta` so that `s' = 0`: engaging the controller on a running
//! motor does not kick. Without it, `s` starts at 0 and a reference step
//! enters as `s' = kp e(0)`. With `on_surface` as well (a design's
//! controllers), the first step sets `z = -(kp e + kd e') / ki` and `s = 0`
//! instead: the controller starts on the surface, so there is no reaching
//! phase, and with the critically damped gains of a design a step from
//! rest decays as `e(0) (1 + lambda t) e^(-lambda t)`, without overshoot
//! (docs/DESIGN.md). A step with a non-finite input (or without
//! `y'`) returns the last good command with `Status::FAULT` and leaves the
//! state untouched. A step with finite inputs on which the state overflows
//! (`z`, `s` integrated from huge but finite past samples) restarts from
//! this sample as the first step does (`Status::STARTED`), so that the
//! controller recovers instead of faulting for ever.
//!
//! # Layout
//! - this module: the configuration ([`SecondOrderConfig`],
//!   [`EquivalentForm`]), the controller type [`SecondOrderSmc`] and its
//!   state ([`SecondOrderState`]), its construction and its accessors;
//! - `laws`: the equivalent-control terms ([`MeasuredRate`],
//!   [`ReachingTerm`]), the aliases [`Prrl2Smc`], [`Prrl2SmcSqrt`],
//!   [`Prrl2SmcImplicit`], [`Eker2Smc`] and their constructors;
//! - `step`: the law and the step (saturation and anti-windup, the
//!   bumpless start, faults and the restart from a fresh state);
//! - `retune`: the live re-tuning and its bumpless rebase of `s`.

mod laws;
mod retune;
mod step;

pub use laws::{
    Eker2Smc, EquivalentTerm, MeasuredRate, Prrl2Smc, Prrl2SmcImplicit, Prrl2SmcSqrt, ReachingTerm,
};

use crate::controller::common::{FaultGuard, Inputs, Plant, fault_policy_methods};
use crate::error::Result;
use crate::model::NominalModel;
use crate::real::Real;
use crate::surface::{PidSurface, PidSurfaceState};
use crate::switching::SwitchingFunction;

/// Which model terms the equivalent control contains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EquivalentForm {
    /// `kd (yr'' + An ym' + Bn ym)`, as derived (docs/PAPER.md). The default.
    #[default]
    Derived,
    /// `kd (yr'' + An ym')`, as printed in Eq. 25/40 (drops `kd Bn ym`,
    /// docs/PAPER.md, E12). For the ablation study only.
    PrintedE12,
}

/// Parameters shared by both second-order controllers, with their units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderConfig<T> {
    /// Nominal model (An, Bn, Cn).
    pub model: NominalModel<T>,
    /// Proportional surface gain `kp`, 1/s (of `s` per krpm; `s` is in
    /// krpm/s units when `kd` is dimensionless).
    pub kp: T,
    /// Integral surface gain `ki`, 1/s^2.
    pub ki: T,
    /// Derivative surface gain `kd` (> 0).
    pub kd: T,
    /// Surface filter pole `beta`, 1/s (> 0).
    pub beta: T,
    /// Switching gain on `s`, `lambda1`, V per unit of `s`.
    pub lambda1: T,
    /// Switching gain on `w(s')`, `ks`, V.
    pub ks: T,
    /// Sample period `dt`, s.
    pub dt: T,
    /// Input limit `u_max`, V.
    pub u_max: T,
    /// Bumpless start (`s' = 0` at the first sample).
    pub bumpless: bool,
    /// With `bumpless`: start on the surface, the error integral `z` set
    /// so that `s = s' = 0` at the first sample
    /// ([`PidSurface::start_on_surface`]): no reaching phase, and with the
    /// critically damped gains of a design no overshoot of a step from
    /// rest. Needs `bumpless` and `ki > 0`. The paper's preset: `false`.
    pub on_surface: bool,
    /// Model terms of the equivalent control.
    pub form: EquivalentForm,
}

impl<T: Real> SecondOrderConfig<T> {
    /// The paper's surface gains `kp, ki, kd = 40, 2, 0.5` on the paper's
    /// model, with the given `beta`, `lambda1`, `ks`, `dt`, `u_max`,
    /// bumpless start and the derived equivalent control.
    pub fn paper(beta: T, lambda1: T, ks: T, dt: T, u_max: T) -> Self {
        Self {
            model: NominalModel::paper(),
            kp: T::c(40.0),
            ki: T::c(2.0),
            kd: T::c(0.5),
            beta,
            lambda1,
            ks,
            dt,
            u_max,
            bumpless: true,
            on_surface: false,
            form: EquivalentForm::Derived,
        }
    }
}

/// The start on the surface needs the bumpless start it refines and an
/// integral to place (`ki > 0`): [`Error::Inconsistent`](crate::Error::Inconsistent)
/// naming `on_surface` otherwise. A `const fn`, shared with the const
/// constructors.
pub(crate) const fn check_on_surface(
    on_surface: bool,
    bumpless: bool,
    ki_positive: bool,
) -> Result<()> {
    if on_surface && !bumpless {
        return Err(crate::Error::Inconsistent {
            name: "on_surface",
            why: "the start on the surface is a bumpless start: it needs bumpless = true",
        });
    }
    if on_surface && !ki_positive {
        return Err(crate::Error::Inconsistent {
            name: "on_surface",
            why: "the start on the surface places the error integral: it needs ki > 0",
        });
    }
    Ok(())
}

/// State of a [`SecondOrderSmc`]: 16 bytes in f32.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SecondOrderState<T> {
    /// Surface filter state (`z`, `s`).
    pub surface: PidSurfaceState<T>,
    /// Last command applied, V (held on a fault).
    pub last_u: T,
    /// False until the first good step.
    pub started: bool,
}

/// A second-order SMC on the PID surface, generic over its equivalent-
/// control term `E` and switching function `W`. Use the aliases
/// [`Prrl2Smc`] and [`Eker2Smc`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderSmc<T, E, W> {
    pub(crate) plant: Plant<T>,
    pub(crate) surface: PidSurface<T>,
    pub(crate) term: E,
    pub(crate) w: W,
    pub(crate) lambda1: T,
    pub(crate) ks: T,
    pub(crate) inv_kd_cn: T,
    pub(crate) bn_used: T,
    pub(crate) bumpless: bool,
    pub(crate) on_surface: bool,
    pub(crate) state: SecondOrderState<T>,
    pub(crate) faults: FaultGuard,
    /// The inputs of the last good step, for a bumpless re-tuning.
    pub(crate) last_inputs: Inputs<T>,
}

impl<T: Copy> SecondOrderSmc<T, (), ()> {
    /// The controller with its equivalent-control term and switching
    /// function: the last step of every constructor, whose checked body
    /// builds the rest.
    pub(crate) const fn with_law<E, W>(self, term: E, w: W) -> SecondOrderSmc<T, E, W> {
        SecondOrderSmc {
            plant: self.plant,
            surface: self.surface,
            term,
            w,
            lambda1: self.lambda1,
            ks: self.ks,
            inv_kd_cn: self.inv_kd_cn,
            bn_used: self.bn_used,
            bumpless: self.bumpless,
            on_surface: self.on_surface,
            state: self.state,
            faults: self.faults,
            last_inputs: self.last_inputs,
        }
    }
}

impl<T: Real, E: EquivalentTerm<T>, W: SwitchingFunction<T>> SecondOrderSmc<T, E, W> {
    /// Builds the controller from validated parameters: those of the
    /// plant (model, `dt`, `u_max`), of the surface ([`PidSurface::new`]),
    /// then `lambda1`, `ks` and `kd*cn`, then `on_surface`. The body is
    /// `new_const`'s ([`crate::const_build`]).
    pub fn new(config: SecondOrderConfig<T>, term: E, w: W) -> Result<Self> {
        Ok(T::second_order(&config)?.with_law(term, w))
    }

    /// The configuration the controller runs with (its equivalent-control
    /// term and switching function are [`term`](Self::term) and
    /// [`switching`](Self::switching)).
    pub fn config(&self) -> SecondOrderConfig<T> {
        SecondOrderConfig {
            model: self.plant.model,
            kp: self.surface.kp(),
            ki: self.surface.ki(),
            kd: self.surface.kd(),
            beta: self.surface.beta(),
            lambda1: self.lambda1,
            ks: self.ks,
            dt: self.plant.dt,
            u_max: self.plant.u_max,
            bumpless: self.bumpless,
            on_surface: self.on_surface,
            form: if self.bn_used == self.plant.model.bn {
                EquivalentForm::Derived
            } else {
                EquivalentForm::PrintedE12
            },
        }
    }

    /// The switching function.
    pub fn switching(&self) -> &W {
        &self.w
    }

    /// Restores a state saved with [`state`](Self::state) (a hand-over
    /// from another controller of the same surface, say). Error:
    /// [`Error::NonFinite`](crate::Error::NonFinite) naming `state` for a
    /// non-finite `z`, `s` or `last_u`.
    pub fn set_state(&mut self, state: SecondOrderState<T>) -> Result<()> {
        let ok =
            state.surface.z.is_finite() && state.surface.s.is_finite() && state.last_u.is_finite();
        if !ok {
            return Err(crate::Error::NonFinite("state"));
        }
        self.state = state;
        Ok(())
    }

    fault_policy_methods!();

    /// The surface.
    pub fn surface(&self) -> &PidSurface<T> {
        &self.surface
    }
    /// The nominal model.
    pub fn model(&self) -> &NominalModel<T> {
        &self.plant.model
    }
    /// `lambda1`.
    pub fn lambda1(&self) -> T {
        self.lambda1
    }
    /// `ks`, V.
    pub fn ks(&self) -> T {
        self.ks
    }
    /// The current state.
    pub fn state(&self) -> &SecondOrderState<T> {
        &self.state
    }
    /// The equivalent-control term.
    pub fn term(&self) -> &E {
        &self.term
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) fn config<T: Real>() -> SecondOrderConfig<T> {
        SecondOrderConfig::paper(T::c(10.0), T::c(0.05), T::c(0.5), T::c(1e-4), T::c(12.0))
    }
    pub(super) fn prrl<T: Real>() -> Prrl2Smc<T> {
        Prrl2Smc::prrl(config(), T::c(20.0), T::c(0.5), T::c(50.0)).unwrap()
    }
    pub(super) fn close<T: Real>(a: T, b: f64, tol: f64) -> bool {
        (a.to_f64_lossless() - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn rejects_bad_parameters() {
        use crate::Error;
        let bad = |f: fn(&mut SecondOrderConfig<f64>)| {
            let mut cfg = config::<f64>();
            f(&mut cfg);
            Prrl2Smc::prrl(cfg, 20.0, 0.5, 50.0).unwrap_err()
        };
        assert_eq!(bad(|c| c.dt = 0.0), Error::NotPositive("dt"));
        assert_eq!(bad(|c| c.u_max = -1.0), Error::NotPositive("u_max"));
        assert_eq!(bad(|c| c.u_max = f64::INFINITY), Error::NonFinite("u_max"));
        assert_eq!(bad(|c| c.beta = 0.0), Error::NotPositive("beta"));
        assert_eq!(bad(|c| c.kd = 0.0), Error::NotPositive("kd"));
        assert_eq!(bad(|c| c.lambda1 = -1.0), Error::Negative("lambda1"));
        assert_eq!(bad(|c| c.ks = f64::NAN), Error::NonFinite("ks"));
        assert_eq!(bad(|c| c.model.cn = 0.0), Error::NotPositive("cn"));
        assert_eq!(
            Prrl2Smc::prrl(config::<f64>(), 20.0, 1.0, 50.0).unwrap_err(),
            Error::OutOfRange {
                name: "alpha",
                range: "(0, 1)"
            }
        );
        assert_eq!(
            Prrl2Smc::prrl(config::<f64>(), 20.0, 0.5, 0.0).unwrap_err(),
            Error::NotPositive("omega")
        );
    }
}
