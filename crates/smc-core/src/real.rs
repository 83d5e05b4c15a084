//! The scalar type every algorithm of this crate is generic over.
//!
//! One implementation serves `f32` (microcontrollers with a single-precision
//! FPU) and `f64` (simulation, analysis). [`Real`] adds to
//! [`num_traits::Float`] the one thing the algorithms need beyond it: a
//! lossless-enough way to write literals, so that code reads `T::c(0.5)`
//! instead of `T::from(0.5).unwrap()` (which would hide a panic path).

use core::fmt::Debug;
use num_traits::{Float, FloatConst};

/// A floating-point scalar: implemented for `f32` and `f64`.
pub trait Real: Float + FloatConst + Debug + Default + Send + Sync + 'static {
    /// Converts an `f64` literal or parameter to `Self` (rounding to nearest
    /// for `f32`). Never panics.
    fn c(x: f64) -> Self;
    /// Converts `self` to `f64` (exact for both implementations).
    fn to_f64_lossless(self) -> f64;
    /// `tanh(self)` by this crate's routine ([`crate::math::tanh`]): in
    /// `f64` a polynomial for `|x| < 0.5` (within 2 ulp of the
    /// platform's, and closer to the true value) and the platform's
    /// `tanh` elsewhere; in `f32` the platform's `tanhf`.
    fn tanh_own(self) -> Self;
}

impl Real for f32 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64_lossless(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn tanh_own(self) -> Self {
        Float::tanh(self)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn c(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64_lossless(self) -> f64 {
        self
    }
    #[inline(always)]
    fn tanh_own(self) -> Self {
        crate::math::tanh_f64(self)
    }
}

/// `sign(x)` with `sign(0) = 0` (the convention of the sliding-mode
/// literature; `Float::signum` returns 1 for +0).
#[inline(always)]
pub fn sign<T: Real>(x: T) -> T {
    if x > T::zero() {
        T::one()
    } else if x < T::zero() {
        -T::one()
    } else {
        T::zero()
    }
}

/// `|x|^p sign(x)`, the signed power used by the power-rate and
/// super-twisting laws. Continuous at 0 for `p > 0`; returns 0 at 0.
#[inline(always)]
pub fn signed_pow<T: Real>(x: T, p: T) -> T {
    sign(x) * x.abs().powf(p)
}

/// Clamps `x` to `[-limit, limit]`; `limit` must be non-negative. NaN stays NaN
/// (callers check finiteness separately). `Float::max` alone would not keep
/// it: `NaN.max(-limit)` is `-limit`, which made `Saturation` map a NaN
/// `s'` to -1 and a step proceed on it (found by the fuzz target
/// `construct`).
#[inline(always)]
pub fn clamp_sym<T: Real>(x: T, limit: T) -> T {
    // Comparisons, not `max`/`min`: the same value for every input (NaN
    // passes through either way; a zero keeps its sign), without the
    // library calls `fmaxf`/`fminf` that a Cortex-M4F makes for them.
    if x > limit {
        limit
    } else if x < -limit {
        -limit
    } else {
        x
    }
}
