//! Reaching laws `s' = -rate(s)` as data: one entry per member of
//! [`crate::reaching`]. A new law is its file in `reaching/` and one entry
//! here.

use super::switching::{AnySwitching, SwitchingSpec};
use crate::reaching::{ConstantRate, DoublePower, Exponential, PowerRate, ReachingLaw};

family! {
    /// A reaching law `s' = -rate(s)`.
    pub enum ReachingSpec;
    /// A built reaching law.
    pub enum AnyReaching: ReachingLaw;
    build();
    dispatch {
        #[inline(always)]
        ref fn rate(s: f64) -> f64;
    }

    /// `eps w(s)`.
    ConstantRate {
        /// Rate, units of `s` per second.
        eps: f64,
        /// Switching function.
        switching: SwitchingSpec,
    } => ConstantRate<f64, AnySwitching> = ConstantRate::new(eps, switching.build()?)?,
        example Self::ConstantRate { eps: 2.0, switching: SwitchingSpec::Sign };
    /// `eps w(s) + q s`.
    Exponential {
        /// Rate, units of `s` per second.
        eps: f64,
        /// Proportional rate, 1/s.
        q: f64,
        /// Switching function.
        switching: SwitchingSpec,
    } => Exponential<f64, AnySwitching> = Exponential::new(eps, q, switching.build()?)?,
        example Self::Exponential { eps: 2.0, q: 5.0, switching: SwitchingSpec::Tanh { omega: 0.5 } };
    /// `k |s|^alpha sign(s)` (Eq. 21).
    PowerRate {
        /// Gain.
        k: f64,
        /// Exponent in (0, 1).
        alpha: f64,
    } => PowerRate<f64> = PowerRate::new(k, alpha)?,
        example Self::PowerRate { k: 20.0, alpha: 0.5 };
    /// `k1 |s|^alpha1 sign(s) + k2 |s|^alpha2 sign(s)`.
    DoublePower {
        /// Far-field gain.
        k1: f64,
        /// Far-field exponent (> 1).
        alpha1: f64,
        /// Near-field gain.
        k2: f64,
        /// Near-field exponent in (0, 1).
        alpha2: f64,
    } => DoublePower<f64> = DoublePower::new(k1, alpha1, k2, alpha2)?,
        example Self::DoublePower { k1: 2.0, alpha1: 1.5, k2: 3.0, alpha2: 0.5 };
}
