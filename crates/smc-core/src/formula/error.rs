//! Why a formula is refused: the fault and the span of the text at fault.

use super::{CHECK_GRID, MAX_CODE, MAX_NAME, MAX_PARAMS, MAX_TEXT, SLOTS};
use core::fmt;

/// Why a formula was refused. The span is the byte range of the text at
/// fault (`0..0` where the fault is not in the text).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FormulaError {
    /// What is wrong.
    pub fault: Fault,
    /// First byte of the text at fault.
    pub start: u16,
    /// One past the last byte of the text at fault.
    pub end: u16,
}

/// What is wrong with a formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Fault {
    /// Not a formula of the language (a character, a token or a parenthesis
    /// where none may be).
    Syntax,
    /// A name that is neither the variable nor a parameter.
    UnknownName,
    /// A function the language does not have.
    UnknownFunction,
    /// A function called with the wrong number of arguments.
    ArgumentCount,
    /// A comparison, a conditional, a remainder or a factorial.
    Unsupported,
    /// An operation on constants whose result is not finite.
    NonFiniteConstant,
    /// Longer than the capacity (text, operations or registers).
    TooLong,
    /// Parameter number `.0` (in the order given) has a name that is not an
    /// identifier, is too long, is the variable or repeats another.
    BadParameterName(u8),
    /// Parameter number `.0` is not finite.
    NonFiniteParameter(u8),
    /// Parameter number `.0` does not occur in the formula (a typo in its
    /// name, or in the formula).
    UnusedParameter(u8),
    /// More than [`MAX_PARAMS`] parameters.
    TooManyParameters,
    /// The formula does not depend on the variable.
    Constant,
    /// The value at the variable [`CHECK_GRID`]`[.0]` is not finite.
    NotFiniteAt(u8),
    /// A reaching law whose rate at [`CHECK_GRID`]`[.0]` does not have the
    /// sign of `s`, or a switching function whose value there opposes `x`.
    WrongSignAt(u8),
    /// The value at 0 is not finite.
    NotFiniteAtZero,
    /// The value at 0 is not 0.
    NonZeroAtZero,
    /// A switching function whose value at [`CHECK_GRID`]`[.0]` is outside
    /// `[-1, 1]`.
    UnboundedAt(u8),
}

impl FormulaError {
    /// An error of the text between `start` and `end`.
    pub const fn at(fault: Fault, start: usize, end: usize) -> Self {
        const fn clip(x: usize) -> u16 {
            if x > u16::MAX as usize {
                u16::MAX
            } else {
                x as u16
            }
        }
        Self {
            fault,
            start: clip(start),
            end: clip(end),
        }
    }
    /// An error that is not in the text.
    pub const fn whole(fault: Fault) -> Self {
        Self::at(fault, 0, 0)
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let grid = |i: u8| CHECK_GRID[usize::from(i) % CHECK_GRID.len()];
        match *self {
            Fault::Syntax => write!(f, "not a formula"),
            Fault::UnknownName => write!(f, "unknown name"),
            Fault::UnknownFunction => write!(f, "unknown function"),
            Fault::ArgumentCount => write!(f, "wrong number of arguments"),
            Fault::Unsupported => write!(
                f,
                "comparisons, conditionals, remainders and factorials are not part of a formula"
            ),
            Fault::NonFiniteConstant => write!(f, "an operation on constants is not finite"),
            Fault::TooLong => write!(
                f,
                "too long (at most {MAX_TEXT} bytes, {MAX_CODE} operations and {SLOTS} registers)"
            ),
            Fault::BadParameterName(i) => write!(
                f,
                "parameter {i}: a name is an identifier of at most {MAX_NAME} bytes, \
                 neither the variable nor another parameter's"
            ),
            Fault::NonFiniteParameter(i) => write!(f, "parameter {i} is not finite"),
            Fault::UnusedParameter(i) => write!(f, "parameter {i} does not occur in the formula"),
            Fault::TooManyParameters => write!(f, "more than {MAX_PARAMS} parameters"),
            Fault::Constant => write!(f, "the formula does not depend on its variable"),
            Fault::NotFiniteAt(i) => write!(f, "not finite at ±{:e}", grid(i)),
            Fault::NotFiniteAtZero => write!(f, "not finite at 0"),
            Fault::WrongSignAt(i) => write!(f, "the wrong sign at ±{:e}", grid(i)),
            Fault::NonZeroAtZero => write!(f, "not 0 at 0"),
            Fault::UnboundedAt(i) => write!(f, "outside [-1, 1] at ±{:e}", grid(i)),
        }
    }
}

impl fmt::Display for FormulaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.fault)?;
        if self.end > self.start {
            write!(f, " (bytes {}..{})", self.start, self.end)?;
        }
        Ok(())
    }
}
