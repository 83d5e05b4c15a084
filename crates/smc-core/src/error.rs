//! Typed, allocation-free parameter errors: the one error type of every
//! parameter check in the project. Every variant names the offending
//! parameter: by the symbol used in the paper and in this crate's docs
//! (`lambda1`, `dt`), or, where the data is nested (a scenario of the plant
//! crate, a controller specification), by its field path
//! (`"sensor.encoder_cpr"`).
//!
//! The [`check`] helpers are public so that the crates built on this one
//! (the plant simulator, the Python bindings) validate their own data with
//! the same rules and the same messages; `motor_plant::ParamError` is this
//! [`Error`].

use core::fmt;

/// Why a parameter was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// The parameter is NaN or infinite.
    NonFinite(&'static str),
    /// The parameter must be strictly positive.
    NotPositive(&'static str),
    /// The parameter must be non-negative.
    Negative(&'static str),
    /// The parameter lies outside its admissible open or closed interval,
    /// given in the message.
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Human-readable admissible range, e.g. `"(0, 1)"`.
        range: &'static str,
    },
    /// The parameter does not fit the rest of the configuration (another
    /// parameter, the controller it is combined with); `why` says how.
    Inconsistent {
        /// Parameter name.
        name: &'static str,
        /// What does not fit.
        why: &'static str,
    },
}

impl Error {
    /// The name of the offending parameter.
    pub fn name(&self) -> &'static str {
        match *self {
            Error::NonFinite(n)
            | Error::NotPositive(n)
            | Error::Negative(n)
            | Error::OutOfRange { name: n, .. }
            | Error::Inconsistent { name: n, .. } => n,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite(p) => write!(f, "parameter `{p}` must be finite"),
            Error::NotPositive(p) => write!(f, "parameter `{p}` must be positive"),
            Error::Negative(p) => write!(f, "parameter `{p}` must be non-negative"),
            Error::OutOfRange { name, range } => {
                write!(f, "parameter `{name}` must lie in {range}")
            }
            Error::Inconsistent { name, why } => write!(f, "parameter `{name}`: {why}"),
        }
    }
}

impl core::error::Error for Error {}

/// Result alias of this crate.
pub type Result<T> = core::result::Result<T, Error>;

/// Parameter checks shared by every constructor (of this crate and of the
/// crates built on it): each returns the value checked, or the [`Error`]
/// naming `name`.
pub mod check {
    use super::{Error, Result};
    use crate::real::Real;

    /// `x` must be finite.
    #[inline]
    pub fn finite<T: Real>(name: &'static str, x: T) -> Result<T> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(Error::NonFinite(name))
        }
    }
    /// `x` must be finite and `> 0`.
    #[inline]
    pub fn positive<T: Real>(name: &'static str, x: T) -> Result<T> {
        let x = finite(name, x)?;
        if x > T::zero() {
            Ok(x)
        } else {
            Err(Error::NotPositive(name))
        }
    }
    /// `x` must be finite and `>= 0`.
    #[inline]
    pub fn non_negative<T: Real>(name: &'static str, x: T) -> Result<T> {
        let x = finite(name, x)?;
        if x >= T::zero() {
            Ok(x)
        } else {
            Err(Error::Negative(name))
        }
    }
    /// `x` must be finite and `> 0` with a finite reciprocal; returns
    /// `1 / x`. A positive `x` so small that `1 / x` overflows is
    /// [`Error::OutOfRange`]: a controller built on it could not take a
    /// single step.
    #[inline]
    pub fn reciprocal<T: Real>(name: &'static str, x: T) -> Result<T> {
        let inv = T::one() / positive(name, x)?;
        if inv.is_finite() {
            Ok(inv)
        } else {
            Err(Error::OutOfRange {
                name,
                range: "(0, inf) with a finite reciprocal",
            })
        }
    }
    /// Two sample periods `a` and `b` (s) must agree to 1e-9 relative:
    /// the parts of a loop that are stepped together (a controller and its
    /// estimator or observer) must run at one rate. Error:
    /// [`Error::Inconsistent`] naming `dt`, with `why`.
    #[inline]
    pub fn same_period<T: Real>(a: T, b: T, why: &'static str) -> Result<()> {
        let (a, b) = (a.to_f64_lossless(), b.to_f64_lossless());
        if (a - b).abs() > 1e-9 * a.abs().max(b.abs()) {
            Err(Error::Inconsistent { name: "dt", why })
        } else {
            Ok(())
        }
    }
    /// `x` must be finite and in the open interval `(lo, hi)`.
    #[inline]
    pub fn open_interval<T: Real>(
        name: &'static str,
        x: T,
        lo: T,
        hi: T,
        range: &'static str,
    ) -> Result<T> {
        let x = finite(name, x)?;
        if x > lo && x < hi {
            Ok(x)
        } else {
            Err(Error::OutOfRange { name, range })
        }
    }
}
