//! Reaching laws: the desired dynamics `s' = -rate(s)` of the sliding
//! variable while it is driven to the surface `s = 0`.
//!
//! A law is an odd function `rate(s)` with `s rate(s) > 0` for `s != 0`, in
//! units of `s` per second. The first-order SMC imposes it on `s'`
//! directly; the PRRL 2-SMC uses it in the equivalent control (docs/PAPER.md). To
//! add one, create a file here with a `Copy` struct implementing
//! [`ReachingLaw`].

use crate::real::Real;

pub mod constant_rate;
pub mod discretised;
pub mod double_power;
pub mod exponential;
#[cfg(feature = "formula")]
pub mod formula;
pub mod implicit;
pub mod power_rate;
pub mod sqrt_rate;

pub use constant_rate::ConstantRate;
pub use discretised::{Discretisation, Discretised};
pub use double_power::DoublePower;
pub use exponential::Exponential;
#[cfg(feature = "formula")]
pub use formula::FormulaRate;
pub use implicit::{
    DOUBLE_POWER_STEPS, Implicit, ImplicitRate, ImplicitSuperTwisting, SuperTwistingStep,
};
pub use power_rate::PowerRate;
pub use sqrt_rate::SqrtRate;

/// A reaching law `s' = -rate(s)`.
pub trait ReachingLaw<T: Real> {
    /// `rate(s)`: finite for finite `s`, odd, same sign as `s`.
    fn rate(&self, s: T) -> T;
}

impl<T: Real, R: ReachingLaw<T> + ?Sized> ReachingLaw<T> for &R {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        (**self).rate(s)
    }
}
