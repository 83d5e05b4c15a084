//! A reaching law written as a formula in `s` (feature `formula`).

use super::ReachingLaw;
use crate::error::{Error, Result};
use crate::formula::{Contract, Formula, Program};
use crate::real::Real;

crate::formula::formula_member! {
    /// `rate(s)` given by a formula in `s` and named parameters, for example
    /// the adaptive power rate
    /// `k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s`; the language is
    /// that of [`crate::formula`]. Built once (parsed, compiled and checked),
    /// then evaluated without allocating and without looking up a name.
    ///
    /// The law is checked when it is built, on [`crate::formula::CHECK_GRID`]
    /// and its negatives: `rate(0) = 0`, and `rate(s)` is finite and has the
    /// sign of `s`, which is what makes `V = s^2 / 2` decrease while the law
    /// holds. Oddness is not required.
    FormulaRate: ReachingLaw::rate(s), Contract::Rate;
    /// The law `rate(s) = expr` with parameters `params` (names and values).
    /// Refused, naming `formula`, for a text or a parameter that is not
    /// valid or a law that fails its check.
    new;
    /// The law of the formula `f`.
    from_formula;
}
