//! The scalar type every algorithm of this crate is generic over.
//!
//! One implementation serves `f32` (microcontrollers with a single-precision
//! FPU) and `f64` (simulation, analysis). [`Real`] adds to
//! [`num_traits::Float`] the one thing the algorithms need beyond it: a
//! lossless-enough way to write literals, so that code reads `T::c(0.5)`
//! instead of `T::from(0.5).unwrap()` (which would hide a panic path).

use crate::const_build::dispatch::PerPrecision;
use core::fmt::Debug;
use num_traits::{Float, FloatConst};

/// A floating-point scalar: implemented for `f32` and `f64`, and sealed
/// (its supertrait `PerPrecision` takes every constructor to its body for
/// the precision, see [`crate::const_build`]).
pub trait Real:
    Float + FloatConst + Debug + Default + Send + Sync + 'static + PerPrecision
{
    /// Converts an `f64` literal or parameter to `Self` (rounding to nearest
    /// for `f32`). Never panics.
    fn c(x: f64) -> Self;
    /// Converts `self` to `f64` (exact for both implementations).
    fn to_f64_lossless(self) -> f64;
    /// `tanh(self)` by this crate's routine ([`crate::math::tanh`]): in
    /// `f64` a polynomial for `|x| < 0.5` (within 2 ulp of the
    /// platform's, and closer to the true value) and the platform's
    /// `tanh` elsewhere; in `f32` [`crate::math::tanh_f32`], in `f32`
    /// arithmetic alone.
    fn tanh_own(self) -> Self;
    /// `exp(self)` by this crate's `const` routine, the one every
    /// constructor uses: [`crate::math::exp`](fn@crate::math::exp) (correctly rounded) in
    /// `f64`, [`crate::math::exp_f32`] in `f32`.
    fn exp_own(self) -> Self;
    /// `exp(self) - 1` likewise: [`crate::math::exp_m1`] in `f64`,
    /// [`crate::math::exp_m1_f32`] in `f32`.
    fn exp_m1_own(self) -> Self;
}

/// `impl Real` for one precision: `c` and `to_f64_lossless` by the
/// conversions given (`|x| ...` of an `f64`, `|v| ...` of a `Self`),
/// `tanh_own`, `exp_own` and `exp_m1_own` by the crate's routines named.
macro_rules! impl_real {
    (
        $t:ty,
        c: |$x:ident| $c:expr,
        to_f64: |$v:ident| $to_f64:expr,
        tanh: $tanh:path,
        exp: $exp:path,
        exp_m1: $exp_m1:path $(,)?
    ) => {
        impl Real for $t {
            #[inline(always)]
            fn c($x: f64) -> Self {
                $c
            }
            #[inline(always)]
            fn to_f64_lossless(self) -> f64 {
                let $v = self;
                $to_f64
            }
            #[inline(always)]
            fn tanh_own(self) -> Self {
                $tanh(self)
            }
            #[inline]
            fn exp_own(self) -> Self {
                $exp(self)
            }
            #[inline]
            fn exp_m1_own(self) -> Self {
                $exp_m1(self)
            }
        }
    };
}

impl_real!(
    f32,
    c: |x| x as f32,
    to_f64: |v| f64::from(v),
    tanh: crate::math::tanh_f32,
    exp: crate::math::exp_f32,
    exp_m1: crate::math::exp_m1_f32,
);
impl_real!(
    f64,
    c: |x| x,
    to_f64: |v| v,
    tanh: crate::math::tanh_f64,
    exp: crate::math::exp,
    exp_m1: crate::math::exp_m1,
);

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

/// Whether every value of `xs` is finite, as one floating-point test:
/// `x - x` is `+0` for a finite `x` and NaN for an infinity or a NaN, so
/// the sum of those differences is zero exactly when all are finite. The
/// same answer as `xs.iter().all(|x| x.is_finite())`, in two instructions
/// per value and one compare; `is_finite` itself compiles on x86-64 to a
/// move into an integer register, a mask and a compare per value (about
/// 6 instructions each), which in the simulation loop came to 50 of its
/// 320 instructions per sample.
#[inline(always)]
pub fn all_finite<T: Real, const N: usize>(xs: [T; N]) -> bool {
    let mut sum = T::zero();
    for x in xs {
        // `x - x` on purpose: zero exactly when `x` is finite
        #[allow(clippy::eq_op)]
        let zero_if_finite = x - x;
        sum = sum + zero_if_finite;
    }
    sum == T::zero()
}

/// `floor(x)` as an `i32` and as a `T`, for a finite `x`: `Some` exactly
/// when `x.floor().to_i32()` is (`floor(x)` in `[-2^31, 2^31)`), with the
/// same integer, and the same number as `x.floor()` but for the sign of a
/// zero (+0 where `floor(-0)` is -0). By a truncating conversion and one
/// compare instead of `floor`, which on a target without a rounding
/// instruction (the Cortex-M4F) is a routine of integer operations
/// (about 20 instructions) before the range test. A non-finite `x` gives
/// `None`, as `floor` does.
#[inline(always)]
pub(crate) fn floor_i32<T: Real>(x: T) -> Option<(i32, T)> {
    // floor(x) >= -2^31 exactly when x >= -2^31, < 2^31 when x < 2^31
    if !(x >= T::c(-2_147_483_648.0) && x < T::c(2_147_483_648.0)) {
        return None;
    }
    // in range, the truncation toward zero is exact, and so is its
    // conversion back (beyond 2^24 in f32 the number is an integer)
    let t = x.to_i32().unwrap_or(0);
    let tf = T::c(f64::from(t));
    // a negative number with a fraction is truncated up: one less (t >
    // -2^31 there, so no overflow)
    if tf > x {
        let n = t - 1;
        Some((n, T::c(f64::from(n))))
    } else {
        Some((t, tf))
    }
}

/// `|x|^p sign(x)`, the signed power used by the power-rate and
/// super-twisting laws. Continuous at 0 for `p > 0`; returns 0 at 0.
#[inline(always)]
pub fn signed_pow<T: Real>(x: T, p: T) -> T {
    sign(x) * x.abs().powf(p)
}

/// `sqrt(x)` as a control step takes it: the platform's square root, but
/// in `f32` on a target without an operating system this crate's
/// `crate::math::sqrt_f32` (the same bits, in 36 instructions with the call on a
/// Cortex-M4F where the `libm` crate's `sqrtf` takes 51). Correctly
/// rounded either way.
#[inline(always)]
pub(crate) fn sqrt<T: Real>(x: T) -> T {
    x.sqrt_step()
}

/// The `f32` square root of [`sqrt`]: `crate::math::sqrt_f32` on a
/// target without an operating system; elsewhere the platform's (one
/// instruction on x86-64, four times faster than the routine there).
#[inline(always)]
pub(crate) fn sqrt_f32_step(x: f32) -> f32 {
    #[cfg(target_os = "none")]
    {
        crate::math::sqrt_f32(x)
    }
    #[cfg(not(target_os = "none"))]
    {
        Float::sqrt(x)
    }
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

/// Asserts `|got - want| <= tol`, `got` compared in f64.
#[cfg(test)]
pub(crate) fn assert_close<T: Real>(got: T, want: f64, tol: f64) {
    let g = got.to_f64_lossless();
    assert!((g - want).abs() <= tol, "got {g}, want {want} (tol {tol})");
}

/// Defines each `#[test] fn name` as the generic check `check` run in both
/// precisions, `check::<f32>()` then `check::<f64>()`; with
/// `check(tol32, tol64)` each run gets its precision's tolerance.
#[cfg(test)]
macro_rules! test_in_f32_and_f64 {
    ($($name:ident => $check:ident $(($tol32:expr, $tol64:expr))?;)+) => {
        $(
            #[test]
            fn $name() {
                $check::<f32>($($tol32)?);
                $check::<f64>($($tol64)?);
            }
        )+
    };
}
#[cfg(test)]
pub(crate) use test_in_f32_and_f64;

#[cfg(test)]
mod tests {
    use super::*;

    /// `all_finite` answers as `is_finite` on every class of value (zeros
    /// of both signs, subnormals, the largest values, infinities, NaNs of
    /// both signs and payloads), alone and in every pair and triple, in
    /// both precisions.
    fn all_finite_is_is_finite<T: Real>(specials: &[T]) {
        for &a in specials {
            assert_eq!(all_finite([a]), a.is_finite(), "{a:?}");
            for &b in specials {
                assert_eq!(all_finite([a, b]), a.is_finite() && b.is_finite());
                for &c in specials {
                    let want = a.is_finite() && b.is_finite() && c.is_finite();
                    assert_eq!(all_finite([a, b, c]), want, "{a:?} {b:?} {c:?}");
                }
            }
        }
        assert!(all_finite::<T, 0>([]));
    }

    /// `floor_i32` is `floor` and `to_i32`, the sign of a zero aside.
    fn floor_i32_is_floor<T: Real>(xs: &[T]) {
        for &x in xs {
            for x in [x, -x] {
                let want = x.floor().to_i32().map(|n| (n, x.floor()));
                let got = floor_i32(x);
                assert_eq!(got.map(|g| g.0), want.map(|w| w.0), "{x:?}");
                if let (Some(g), Some(w)) = (got, want) {
                    assert!(g.1 == w.1, "{x:?}");
                    assert_eq!(
                        (x - g.1 + T::zero()).to_f64_lossless().to_bits(),
                        (x - w.1).to_f64_lossless().to_bits(),
                        "{x:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn floor_i32_matches_floor() {
        let mut xs32 = std::vec![
            0.0f32,
            0.5,
            1.0,
            1.5,
            2.0,
            f32::MIN_POSITIVE,
            1e-45,
            f32::MAX,
            f32::INFINITY,
            f32::NAN
        ];
        let mut xs64 = std::vec![
            0.0f64,
            0.5,
            1.0,
            1.5,
            2.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NAN
        ];
        for p in [
            2_147_483_648.0f64,
            2_147_483_647.0,
            16_777_216.0,
            8_388_608.0,
        ] {
            for d in [-1.5, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 1.5] {
                xs64.push(p + d);
                xs32.push((p + d) as f32);
            }
            let f = p as f32;
            xs32.extend([
                f32::from_bits(f.to_bits() - 1),
                f,
                f32::from_bits(f.to_bits() + 1),
            ]);
            xs64.extend([
                f64::from_bits(p.to_bits() - 1),
                f64::from_bits(p.to_bits() + 1),
            ]);
        }
        // every f32 of a dense sweep of bit patterns
        let mut b = 0u32;
        while b < 0x7f80_0000 {
            xs32.push(f32::from_bits(b));
            b += 997;
        }
        for i in 0..200_000u64 {
            xs64.push(f64::from_bits(i.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 2));
            xs64.push((i as f64) * 0.37 - 30_000.0);
        }
        floor_i32_is_floor(&xs32);
        floor_i32_is_floor(&xs64);
        assert_eq!(floor_i32(-0.0f32).map(|g| g.0), Some(0));
        assert_eq!((-0.0f32 - floor_i32(-0.0f32).unwrap().1 + 0.0).to_bits(), 0);
    }

    #[test]
    fn all_finite_matches_is_finite() {
        all_finite_is_is_finite::<f64>(&[
            0.0,
            -0.0,
            1.0,
            -3.5e7,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            f64::from_bits(0xfff8_dead_beef_0001),
        ]);
        all_finite_is_is_finite::<f32>(&[
            0.0,
            -0.0,
            1.0,
            -3.5e7,
            f32::MIN_POSITIVE,
            1e-45,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7f80_0001),
        ]);
    }
}
