//! A switching function written as a formula in `x` (feature `formula`).

use super::SwitchingFunction;
use crate::error::{Error, Result};
use crate::formula::{Contract, Formula, Program};
use crate::real::Real;

/// `w(x)` given by a formula in `x` and named parameters, for example
/// `x/sqrt(x^2 + delta^2)`; the language is that of [`crate::formula`].
///
/// Checked when it is built, on [`crate::formula::CHECK_GRID`] and its
/// negatives: `w(0) = 0`, and `w(x)` is finite, in `[-1, 1]` and never of
/// the sign opposite to `x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormulaSwitching<T> {
    program: Program<T>,
}

impl<T: Real> FormulaSwitching<T> {
    /// The function `w(x) = expr` with parameters `params`. Refused, naming
    /// `formula`, as [`crate::reaching::FormulaRate::new`] is.
    pub fn new(expr: &str, params: &[(&str, T)]) -> Result<Self> {
        Self::from_formula(&Formula::from_pairs(expr, params).map_err(Error::Formula)?)
    }

    /// The function of the formula `f`.
    pub fn from_formula(f: &Formula) -> Result<Self> {
        let program = f
            .program("x", Contract::Switching)
            .map_err(Error::Formula)?;
        Ok(Self {
            program: program.cast(),
        })
    }

    /// The compiled formula.
    pub fn program(&self) -> &Program<T> {
        &self.program
    }
}

impl<T: Real> SwitchingFunction<T> for FormulaSwitching<T> {
    #[inline]
    fn eval(&self, x: T) -> T {
        self.program.eval(x)
    }
}
