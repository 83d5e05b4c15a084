//! A switching function written as a formula in `x` (feature `formula`).

use super::SwitchingFunction;
use crate::error::{Error, Result};
use crate::formula::{Contract, Formula, Program};
use crate::real::Real;

crate::formula::formula_member! {
    /// `w(x)` given by a formula in `x` and named parameters, for example
    /// `x/sqrt(x^2 + delta^2)`; the language is that of [`crate::formula`].
    ///
    /// Checked when it is built, on [`crate::formula::CHECK_GRID`] and its
    /// negatives: `w(0) = 0`, and `w(x)` is finite, in `[-1, 1]` and never of
    /// the sign opposite to `x`.
    FormulaSwitching: SwitchingFunction::eval(x), Contract::Switching;
    /// The function `w(x) = expr` with parameters `params`. Refused, naming
    /// `formula`, as [`crate::reaching::FormulaRate::new`] is.
    new;
    /// The function of the formula `f`.
    from_formula;
}
