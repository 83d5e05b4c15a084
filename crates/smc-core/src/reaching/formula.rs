//! A reaching law written as a formula in `s` (feature `formula`).

use super::ReachingLaw;
use crate::error::{Error, Result};
use crate::formula::{Contract, Formula, Program};
use crate::real::Real;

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormulaRate<T> {
    program: Program<T>,
}

impl<T: Real> FormulaRate<T> {
    /// The law `rate(s) = expr` with parameters `params` (names and values).
    /// Refused, naming `formula`, for a text or a parameter that is not
    /// valid or a law that fails its check.
    pub fn new(expr: &str, params: &[(&str, T)]) -> Result<Self> {
        Self::from_formula(&Formula::from_pairs(expr, params).map_err(Error::Formula)?)
    }

    /// The law of the formula `f`.
    pub fn from_formula(f: &Formula) -> Result<Self> {
        let program = f.program("s", Contract::Rate).map_err(Error::Formula)?;
        Ok(Self {
            program: program.cast(),
        })
    }

    /// The compiled formula.
    pub fn program(&self) -> &Program<T> {
        &self.program
    }
}

impl<T: Real> ReachingLaw<T> for FormulaRate<T> {
    #[inline]
    fn rate(&self, s: T) -> T {
        self.program.eval(s)
    }
}
