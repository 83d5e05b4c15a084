//! Typed, allocation-free parameter errors shared by the modules of this
//! crate. Every variant names the offending parameter by its field path in
//! the data that was given (`"dt"`, `"sensor.encoder_cpr"`, ...).

use core::fmt;

/// Why a parameter was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParamError {
    /// The parameter is NaN or infinite.
    NonFinite(&'static str),
    /// The parameter must be strictly positive.
    NotPositive(&'static str),
    /// The parameter must be non-negative.
    Negative(&'static str),
    /// The parameter lies outside its admissible range, given in the message.
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Human-readable admissible range, e.g. `"[0, 1)"`.
        range: &'static str,
    },
    /// The parameter does not fit the rest of the configuration; the
    /// message says why.
    Inconsistent {
        /// Parameter name.
        name: &'static str,
        /// What does not fit.
        why: &'static str,
    },
}

impl ParamError {
    /// The name of the offending parameter.
    pub fn name(&self) -> &'static str {
        match *self {
            ParamError::NonFinite(n)
            | ParamError::NotPositive(n)
            | ParamError::Negative(n)
            | ParamError::OutOfRange { name: n, .. }
            | ParamError::Inconsistent { name: n, .. } => n,
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::NonFinite(p) => write!(f, "parameter `{p}` must be finite"),
            ParamError::NotPositive(p) => write!(f, "parameter `{p}` must be positive"),
            ParamError::Negative(p) => write!(f, "parameter `{p}` must be non-negative"),
            ParamError::OutOfRange { name, range } => {
                write!(f, "parameter `{name}` must lie in {range}")
            }
            ParamError::Inconsistent { name, why } => write!(f, "parameter `{name}`: {why}"),
        }
    }
}

impl std::error::Error for ParamError {}

/// Parameter checks used by every constructor and `validate()`.
pub(crate) mod check {
    use super::ParamError;

    /// `x` must be finite.
    #[inline]
    pub fn finite(name: &'static str, x: f64) -> Result<f64, ParamError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(ParamError::NonFinite(name))
        }
    }
    /// `x` must be finite and `> 0`.
    #[inline]
    pub fn positive(name: &'static str, x: f64) -> Result<f64, ParamError> {
        let x = finite(name, x)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(ParamError::NotPositive(name))
        }
    }
    /// `x` must be finite and `>= 0`.
    #[inline]
    pub fn non_negative(name: &'static str, x: f64) -> Result<f64, ParamError> {
        let x = finite(name, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(ParamError::Negative(name))
        }
    }
}
