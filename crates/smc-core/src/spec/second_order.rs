//! The 2-SMC controllers' specs (`Prrl`, `Eker`, `Reaching2Smc`) seen as
//! one: what the three share, and the law they differ in
//! ([`ControllerSpec::second_order`]), for the code that treats every 2-SMC
//! alike (the batched engine, the firmware export, the observer's tuning).

use super::controller::ControllerSpec;
use super::reaching::ReachingSpec;
use super::surface::SurfaceSpec;
use super::switching::SwitchingSpec;
use crate::reaching::Discretisation;

impl ControllerSpec {
    /// The parts of a 2-SMC controller (`Prrl`, `Eker`, `Reaching2Smc`):
    /// what the three share, and the law they differ in; `None` for the
    /// other controllers.
    pub fn second_order(&self) -> Option<SecondOrderSpec> {
        let law = match *self {
            ControllerSpec::Prrl {
                omega, k, alpha, ..
            } => SecondOrderLaw::Prrl { omega, k, alpha },
            ControllerSpec::Eker { switching, .. } => SecondOrderLaw::Eker { switching },
            ControllerSpec::Reaching2Smc {
                switching,
                reaching,
                ..
            } => SecondOrderLaw::Reaching {
                reaching,
                switching,
            },
            _ => return None,
        };
        let (ControllerSpec::Prrl {
            surface,
            lambda1,
            ks,
            bumpless,
            discretisation,
            ..
        }
        | ControllerSpec::Eker {
            surface,
            lambda1,
            ks,
            bumpless,
            discretisation,
            ..
        }
        | ControllerSpec::Reaching2Smc {
            surface,
            lambda1,
            ks,
            bumpless,
            discretisation,
            ..
        }) = *self
        else {
            return None;
        };
        Some(SecondOrderSpec {
            surface,
            lambda1,
            ks,
            bumpless,
            printed: matches!(*self, ControllerSpec::Prrl { printed: true, .. }),
            discretisation,
            law,
        })
    }
}

/// The parameters a 2-SMC controller's spec holds, from
/// [`ControllerSpec::second_order`]: the surface and switching gains every
/// 2-SMC has, and its [`SecondOrderLaw`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderSpec {
    /// Surface.
    pub surface: SurfaceSpec,
    /// `lambda1`, V per unit of `s`.
    pub lambda1: f64,
    /// `ks`, V.
    pub ks: f64,
    /// Bumpless start.
    pub bumpless: bool,
    /// The law as printed (`Prrl` only; `false` for the others).
    pub printed: bool,
    /// The discretisation of the reaching law (`Eker`: of its switching
    /// term, [`SecondOrderSpec::switching`]).
    pub discretisation: Discretisation,
    /// What the variants differ in.
    pub law: SecondOrderLaw,
}

impl SecondOrderSpec {
    /// The configuration the controller is built with on `model` at the
    /// sample period `dt` (s) and input limit `u_max` (V), in the precision
    /// `T` (each number rounded to the nearest `T`); the error names the
    /// model's invalid coefficient.
    pub fn config<T: crate::Real>(
        &self,
        model: &crate::NominalModel<f64>,
        dt: f64,
        u_max: f64,
    ) -> Result<crate::SecondOrderConfig<T>, crate::Error> {
        super::controller::second_order(
            model,
            dt,
            u_max,
            &self.surface,
            self.lambda1,
            self.ks,
            self.bumpless,
            self.printed,
        )
    }

    /// The switching function on `s'` the controller is built with, for
    /// the model's `cn` and the sample period `dt` (s): the law's, or for an
    /// implicit `Eker` its implicit form ([`SwitchingSpec::implicit`]).
    pub fn switching(&self, cn: f64, dt: f64) -> Result<SwitchingSpec, crate::Error> {
        match self.law {
            SecondOrderLaw::Eker { switching }
                if self.discretisation == Discretisation::Implicit =>
            {
                switching.implicit(dt * self.surface.kd * cn * self.ks)
            }
            law => Ok(law.switching()),
        }
    }
}

/// The law of a 2-SMC controller: how its equivalent control and
/// switching are formed.
#[allow(clippy::large_enum_variant)] // a formula law inline, as in the specs
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SecondOrderLaw {
    /// `Prrl`: the power rate law `k |s|^alpha sign(s)` in the derived
    /// form, switching `tanh(s'/omega)`.
    Prrl {
        /// `tanh` width `Omega`, units of `s'`.
        omega: f64,
        /// Power-rate gain `k`.
        k: f64,
        /// Power-rate exponent `alpha`.
        alpha: f64,
    },
    /// `Eker`: the measured `s'` in the equivalent control, and a
    /// switching function of `s'`.
    Eker {
        /// Switching function on `s'`.
        switching: SwitchingSpec,
    },
    /// `Reaching2Smc`: a reaching law in the equivalent control, and a
    /// switching function of `s'`.
    Reaching {
        /// Reaching law.
        reaching: ReachingSpec,
        /// Switching function on `s'`.
        switching: SwitchingSpec,
    },
}

impl SecondOrderLaw {
    /// The switching function on `s'` (`Prrl`: `tanh(s'/omega)`).
    pub fn switching(&self) -> SwitchingSpec {
        match *self {
            SecondOrderLaw::Prrl { omega, .. } => SwitchingSpec::Tanh { omega },
            SecondOrderLaw::Eker { switching } | SecondOrderLaw::Reaching { switching, .. } => {
                switching
            }
        }
    }

    /// The reaching law of the equivalent control (`Prrl`: the power rate
    /// law); `None` for Eker's measured `s'`.
    pub fn reaching(&self) -> Option<ReachingSpec> {
        match *self {
            SecondOrderLaw::Prrl { k, alpha, .. } => Some(ReachingSpec::PowerRate { k, alpha }),
            SecondOrderLaw::Eker { .. } => None,
            SecondOrderLaw::Reaching { reaching, .. } => Some(reaching),
        }
    }
}
