//! Reaching laws: the desired dynamics `s' = -rate(s)` of the sliding
//! variable while it is driven to the surface `s = 0`.
//!
//! A law is an odd function `rate(s)` with `s rate(s) > 0` for `s != 0`, in
//! units of `s` per second. The first-order SMC imposes it on `s'`
//! directly; the PRRL 2-SMC uses it in the equivalent control (docs/PAPER.md).
//!
//! # Adding a law
//!
//! A law is its file here (a `Copy` struct implementing [`ReachingLaw`],
//! with a constructor `new` that validates its parameters, taken in the
//! order of its fields) and one entry in the members' table below,
//! `reaching_table!`: the fields of its data form with their docs and
//! units, how it is built and an example. The data form
//! (`spec::ReachingSpec`, feature `serde`; JSON), the built enum and its
//! dispatch, the Python class (`crates/smc-py`: constructor, getters,
//! docstring, pickling), the firmware export (`Name::new(fields, ...)?`)
//! and the families' tests follow from the entry; then
//! `scripts/stubgen.py` writes the class into the Python stub. A field
//! named `switching` is a `spec::SwitchingSpec` (optional in Python,
//! `Sign()` by default); every other field is a number. A new law joins
//! sums of laws (`ReachingSpec::sum`) and the implicit discretisation
//! where `spec/reaching.rs` writes its formula and its implicit step;
//! until then both refuse it, naming the parameter.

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

/// The members' table of the reaching laws: one entry per law, in the
/// grammar of the spec families (`family!` in `spec/mod.rs`): its docs,
/// its data form's fields (docs, units), its built type, how it is built
/// from the fields (`T` the precision) and a valid example. Passes the
/// entries to the macro `cb` after the tokens `pre`: `spec/reaching.rs`
/// makes the spec and built enums of them, `crates/smc-py` the Python
/// classes. The docs are the Python classes' docstrings too.
#[doc(hidden)]
#[macro_export]
macro_rules! reaching_table {
    ($($cb:ident)::+ { $($pre:tt)* }) => {
        $($cb)::+! {
            $($pre)*

            /// Constant rate `rate(s) = eps w(s)` (Gao and Hung): `eps > 0`
            /// in units of `s` per second.
            ConstantRate {
                /// The rate `eps`, units of `s` per second.
                eps: f64,
                /// The switching function `w`.
                switching: $crate::spec::SwitchingSpec,
            } => $crate::reaching::ConstantRate<T, $crate::spec::AnySwitching<T>>
                = $crate::reaching::ConstantRate::new(T::c(eps), switching.build_as()?)?,
                example Self::ConstantRate { eps: 2.0, switching: $crate::spec::SwitchingSpec::Sign };

            /// Exponential `rate(s) = eps w(s) + q s`: `eps > 0` (units of
            /// `s`/s), `q > 0` (1/s).
            Exponential {
                /// The rate `eps`, units of `s` per second.
                eps: f64,
                /// The proportional rate `q`, 1/s.
                q: f64,
                /// The switching function `w`.
                switching: $crate::spec::SwitchingSpec,
            } => $crate::reaching::Exponential<T, $crate::spec::AnySwitching<T>>
                = $crate::reaching::Exponential::new(T::c(eps), T::c(q), switching.build_as()?)?,
                example Self::Exponential {
                    eps: 2.0,
                    q: 5.0,
                    switching: $crate::spec::SwitchingSpec::Tanh { omega: 0.5 },
                };

            /// The power rate law of the paper, `rate(s) = k |s|^alpha sign(s)`
            /// (Eq. 21): `k > 0` (units of `s^(1-alpha)` per second),
            /// `0 < alpha < 1`.
            PowerRate {
                /// The gain `k`, units of `s^(1-alpha)` per second.
                k: f64,
                /// The exponent `alpha`, in (0, 1).
                alpha: f64,
            } => $crate::reaching::PowerRate<T> = $crate::reaching::PowerRate::new(T::c(k), T::c(alpha))?,
                example Self::PowerRate { k: 20.0, alpha: 0.5 };

            /// Double power
            /// `rate(s) = k1 |s|^alpha1 sign(s) + k2 |s|^alpha2 sign(s)`:
            /// `k1, k2 > 0`, `alpha1 > 1`, `0 < alpha2 < 1`.
            DoublePower {
                /// The far-field gain `k1`.
                k1: f64,
                /// The far-field exponent `alpha1`, above 1.
                alpha1: f64,
                /// The near-field gain `k2`.
                k2: f64,
                /// The near-field exponent `alpha2`, in (0, 1).
                alpha2: f64,
            } => $crate::reaching::DoublePower<T>
                = $crate::reaching::DoublePower::new(T::c(k1), T::c(alpha1), T::c(k2), T::c(alpha2))?,
                example Self::DoublePower { k1: 2.0, alpha1: 1.5, k2: 3.0, alpha2: 0.5 };

            /// `rate(s)` given by a formula in `s` ([`crate::formula`]).
            FormulaRate {
                /// The formula, for example `k*abs(s)^alpha*sign(s) + q*s`.
                expr: $crate::formula::Text,
                /// Its parameters by name, `{"k": 20, ...}`.
                params: $crate::formula::Params,
            } => $crate::reaching::FormulaRate<T>
                = $crate::reaching::FormulaRate::from_formula(&$crate::spec::formula_as::<T>(expr, params)?)?,
                example Self::formula_example();
        }
    };
}
