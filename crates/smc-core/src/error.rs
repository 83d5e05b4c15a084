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
    /// A law's formula (the parameter `formula`) is refused: the fault and
    /// the byte span of the text at fault.
    #[cfg(feature = "formula")]
    Formula(crate::formula::FormulaError),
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
            #[cfg(feature = "formula")]
            Error::Formula(_) => "formula",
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
            #[cfg(feature = "formula")]
            Error::Formula(e) => write!(f, "parameter `formula`: {e}"),
        }
    }
}

impl core::error::Error for Error {}

/// Result alias of this crate.
pub type Result<T> = core::result::Result<T, Error>;

/// Parameter checks shared by every constructor (of this crate and of the
/// crates built on it): each returns the value checked, or the [`Error`]
/// naming `name`.
///
/// Each rule has one body, a `const fn` over `f64` (which holds every
/// `f32` exactly, so a comparison gives the same answer in either
/// precision): the generic checks call it, and so do the constructors of
/// [`crate::const_build`], which run in `const` context where the
/// generic ones cannot.
pub mod check {
    use super::{Error, Result};
    use crate::real::Real;

    /// `x` must be finite.
    #[inline]
    pub fn finite<T: Real>(name: &'static str, x: T) -> Result<T> {
        finite_f64(name, x.to_f64_lossless()).map(|()| x)
    }
    /// `x` must be finite and `> 0`.
    #[inline]
    pub fn positive<T: Real>(name: &'static str, x: T) -> Result<T> {
        positive_f64(name, x.to_f64_lossless()).map(|()| x)
    }
    /// `x` must be finite and `>= 0`.
    #[inline]
    pub fn non_negative<T: Real>(name: &'static str, x: T) -> Result<T> {
        non_negative_f64(name, x.to_f64_lossless()).map(|()| x)
    }
    /// `x` must be finite and `> 0` with a finite reciprocal; returns
    /// `1 / x`. A positive `x` so small that `1 / x` overflows is
    /// [`Error::OutOfRange`]: a controller built on it could not take a
    /// single step.
    #[inline]
    pub fn reciprocal<T: Real>(name: &'static str, x: T) -> Result<T> {
        let inv = T::one() / positive(name, x)?;
        finite_reciprocal_f64(name, inv.to_f64_lossless()).map(|()| inv)
    }
    /// Two sample periods `a` and `b` (s) must agree to 1e-9 relative:
    /// the parts of a loop that are stepped together (a controller and its
    /// estimator or observer) must run at one rate. Error:
    /// [`Error::Inconsistent`] naming `dt`, with `why`.
    #[inline]
    pub fn same_period<T: Real>(a: T, b: T, why: &'static str) -> Result<()> {
        same_period_f64(a.to_f64_lossless(), b.to_f64_lossless(), why)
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
        let (lo, hi) = (lo.to_f64_lossless(), hi.to_f64_lossless());
        open_interval_f64(name, x.to_f64_lossless(), lo, hi, range).map(|()| x)
    }

    /// The rule of [`finite`].
    pub(crate) const fn finite_f64(name: &'static str, x: f64) -> Result<()> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(Error::NonFinite(name))
        }
    }
    /// The rule of [`positive`].
    pub(crate) const fn positive_f64(name: &'static str, x: f64) -> Result<()> {
        match finite_f64(name, x) {
            Ok(()) if x > 0.0 => Ok(()),
            Ok(()) => Err(Error::NotPositive(name)),
            Err(e) => Err(e),
        }
    }
    /// The rule of [`non_negative`].
    pub(crate) const fn non_negative_f64(name: &'static str, x: f64) -> Result<()> {
        match finite_f64(name, x) {
            Ok(()) if x >= 0.0 => Ok(()),
            Ok(()) => Err(Error::Negative(name)),
            Err(e) => Err(e),
        }
    }
    /// The second half of [`reciprocal`]: `inv = 1 / x`, computed in the
    /// precision of `x`, must be finite.
    pub(crate) const fn finite_reciprocal_f64(name: &'static str, inv: f64) -> Result<()> {
        if inv.is_finite() {
            Ok(())
        } else {
            Err(Error::OutOfRange {
                name,
                range: "(0, inf) with a finite reciprocal",
            })
        }
    }
    /// The rule of [`same_period`].
    pub(crate) const fn same_period_f64(a: f64, b: f64, why: &'static str) -> Result<()> {
        if (a - b).abs() > 1e-9 * a.abs().max(b.abs()) {
            Err(Error::Inconsistent { name: "dt", why })
        } else {
            Ok(())
        }
    }
    /// The rule of [`open_interval`].
    pub(crate) const fn open_interval_f64(
        name: &'static str,
        x: f64,
        lo: f64,
        hi: f64,
        range: &'static str,
    ) -> Result<()> {
        match finite_f64(name, x) {
            Ok(()) if x > lo && x < hi => Ok(()),
            Ok(()) => Err(Error::OutOfRange { name, range }),
            Err(e) => Err(e),
        }
    }
}
