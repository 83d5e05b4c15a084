//! Elementary functions of this crate's own: `tanh` where the platform's
//! is slower than a controller's step can afford (a small argument in
//! `f64`, and `f32` throughout), and `exp` and `exp_m1` as `const fn`s
//! ([`exp`](fn@exp), [`exp_m1`], [`exp_f32`], [`exp_m1_f32`]; see the
//! [`exp` module](mod@exp)), which every constructor uses for the decays of
//! its sample period, so that a controller built by the compiler in a
//! `static` is the one built at run time, on any platform.
//!
//! A `tanh` switching function (the paper's 2-SMC, Eker's) evaluates
//! `tanh(s' / omega)` once per step, and on the sliding surface `s'` is
//! small: `|s' / omega| < 0.5` for nearly all of a run. There [`tanh`]
//! is an odd polynomial ([`tanh_small_abs`], about 25 operations with no
//! branch) instead of the platform's `tanh`, which on Linux (glibc)
//! computes `expm1` and a quotient (on a Cortex-M4F the `libm` crate's
//! does the same in software). For larger `|x|` it is the platform's.
//!
//! # Accuracy
//!
//! For `|x| < 0.5`, in `f64`: at most 0.79 ulp from the true value
//! (150,000 points against a double-double reference computed without the
//! polynomial, tested below), where glibc's `tanh` errs by up to 2.1 ulp;
//! the two differ by at most 2 ulp (tested below over a dense sweep).
//! Exact at 0, -0 and subnormals; NaN for NaN; the platform's result for
//! `|x| >= 0.5`, infinities included. So a controller's command differs
//! from one computed with the platform's `tanh` by rounding only, and it
//! is the same on every platform wherever the polynomial is used.
//!
//! `f32` takes [`tanh_f32`] throughout, in `f32` arithmetic alone: on a
//! Cortex-M4F it replaces the `libm` crate's software `tanhf` (see
//! [`Real::tanh_own`]).
//!
//! The batched Monte Carlo engine of `motor-plant` evaluates the same
//! polynomial with the same coefficients in the same order
//! ([`tanh_small_abs`] is generic over the number type for that), so its
//! lanes and this scalar step give the same bits for `|x| < 0.5`.

use core::ops::{Add, Mul};

mod cbrt;
pub mod exp;
#[cfg(any(test, target_os = "none"))]
mod sqrt;
pub use cbrt::cbrt;
pub use exp::{exp, exp_f32, exp_m1, exp_m1_f32};
#[cfg(target_os = "none")]
pub(crate) use sqrt::sqrt_f32;

use crate::real::Real;

/// `|x|` below which [`tanh`] takes the polynomial [`tanh_small_abs`].
pub const TANH_SMALL: f64 = 0.5;

/// `(tanh(sqrt w) - sqrt w) / w^(3/2)` on `w` in `[0, 1/4]`: the
/// coefficients (lowest degree first) of a near-minimax polynomial of
/// degree 10 (Chebyshev fit in 60-digit arithmetic), whose truncation with
/// the coefficients rounded to `f64` errs by at most 0.05 ulp of `tanh x`.
pub const TANH_SMALL_C: [f64; 11] = [
    -0.333_333_333_333_333_3,
    0.133_333_333_333_332_3,
    -0.053_968_253_968_089_755,
    0.021_869_488_525_867_6,
    -0.008_863_235_198_659_135,
    0.003_592_121_796_949_870_4,
    -0.001_455_760_813_865_587_3,
    0.000_589_466_741_910_190_5,
    -0.000_236_353_642_941_362_44,
    0.000_088_195_803_057_450_65,
    -0.000_022_953_304_653_337_33,
];

/// `tanh(a)` for `0 <= a < 0.5` ([`TANH_SMALL`]): `a + a (w P(w))`
/// with `w = a^2` and `P` of [`TANH_SMALL_C`]; meaningless for larger `a`
/// (the caller puts the sign back).
///
/// Generic over the number type `V` (`f64`, or a SIMD vector of `f64`
/// whose `splat` is `k`), so that the scalar step and the batched engine
/// share one evaluation: Estrin's scheme (pairs, then pairs of pairs), a
/// chain of 8 dependent operations instead of Horner's 20, because the
/// control loop's critical path goes through it. The correction
/// `a w P(w)` is at most a twelfth of `a`, so its rounding errors reach the
/// result divided by 12: about half an ulp in all. Exact for 0 and
/// subnormals (`w` underflows to 0).
#[inline(always)]
pub fn tanh_small_abs<V>(a: V, k: impl Fn(f64) -> V) -> V
where
    V: Copy + Add<Output = V> + Mul<Output = V>,
{
    let c = |i: usize| k(TANH_SMALL_C[i]);
    let w = a * a;
    let w2 = w * w;
    let w4 = w2 * w2;
    let w8 = w4 * w4;
    let q0 = (c(0) + c(1) * w) + w2 * (c(2) + c(3) * w);
    let q1 = (c(4) + c(5) * w) + w2 * (c(6) + c(7) * w);
    let q2 = (c(8) + c(9) * w) + w2 * c(10);
    let p = (q0 + w4 * q1) + w8 * q2;
    a + a * (w * p)
}

/// `tanh(x)` in `f64`: the polynomial [`tanh_small_abs`] for
/// `|x| < 0.5`, else the platform's `tanh` (see the module docs for the
/// error bound).
#[inline(always)]
pub fn tanh_f64(x: f64) -> f64 {
    let a = num_traits::Float::abs(x);
    if a < TANH_SMALL {
        num_traits::Float::copysign(tanh_small_abs(a, |v| v), x)
    } else {
        num_traits::Float::tanh(x)
    }
}

/// `|x|` below which [`tanh_f32`] takes its polynomial; above it
/// `tanh x > 1/2`, so the exponential branch's `1 - 2 / (e^(2|x|) + 1)`
/// loses no bit to cancellation.
pub const TANH32_SMALL: f32 = 0.5625;

/// `(tanh(sqrt w) - sqrt w) / w^(3/2)` on `w` in `[0, 0.5625^2]`, lowest
/// degree first: a weighted least-squares fit on Chebyshev nodes (in
/// `f64`, rounded to `f32`); with [`tanh_f32`]'s evaluation the result
/// is within 0.78 ulp of `tanh x` for every `f32` below
/// [`TANH32_SMALL`].
pub const TANH32_SMALL_C: [f32; 5] = [
    -0.333_333_13,
    0.133_324_27,
    -0.053_835_12,
    0.020_999_18,
    -0.006_169_445,
];

/// `|x|` from which `tanh x` rounds to `1` in `f32` (`1 - tanh 9.1 =
/// 2.5e-8`, below half the spacing of `f32` under 1).
pub const TANH32_ONE: f32 = 9.1;

/// `tanh(x)` in `f32` arithmetic alone, for a step on a microcontroller
/// without the `libm` crate's `tanhf` (`expm1f` and a quotient in
/// software, about 80 instructions on a Cortex-M4F):
///
/// - `|x| <` [`TANH32_SMALL`]: `a + a (w P(w))`, `w = a^2`, `P` of
///   [`TANH32_SMALL_C`] (Horner);
/// - up to [`TANH32_ONE`]: `1 - 2 / (E + 1)`, `E = e^(2a) = 2^k e^r`
///   with `k` the nearest integer to `2a / ln 2`, `r = 2a - k ln 2`
///   (`ln 2` split in two so that `k ln2_hi` is exact, `|r| <= ln 2 / 2`)
///   and `e^r - 1` its Taylor polynomial to degree 7 (truncation below
///   `6e-9` relative);
/// - beyond: `1`.
///
/// The sign is put back last, so the function is odd; NaN gives NaN.
/// Within 1.42 ulp of the true value over every `f32` (checked against
/// `f64`'s `tanh`, exhaustively on the host in release, on a dense sample
/// in the tests below).
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    let a = x.abs();
    let t = if a < TANH32_SMALL {
        let w = a * a;
        let c = &TANH32_SMALL_C;
        let p = (((c[4] * w + c[3]) * w + c[2]) * w + c[1]) * w + c[0];
        a + a * (w * p)
    } else if a < TANH32_ONE {
        const INV_LN2: f32 = core::f32::consts::LOG2_E;
        // 0x3f31_7200: 16 significant bits, so k ln2_hi is exact for k < 2^8
        const LN2_HI: f32 = 0.693_145_75;
        const LN2_LO: f32 = 1.428_606_8e-6;
        let y = a + a;
        // 1 <= k <= 27: the conversion truncates a positive number
        let k = (y * INV_LN2 + 0.5) as i32;
        let kf = k as f32;
        let r = (y - kf * LN2_HI) - kf * LN2_LO;
        let q = ((((((1.0 / 5040.0) * r + 1.0 / 720.0) * r + 1.0 / 120.0) * r + 1.0 / 24.0) * r
            + 1.0 / 6.0)
            * r
            + 0.5)
            * r;
        let em1 = r + r * q;
        let scale = f32::from_bits(((k + 127) as u32) << 23);
        let e = (1.0 + em1) * scale;
        1.0 - 2.0 / (e + 1.0)
    } else if a.is_nan() {
        a
    } else {
        1.0
    };
    t.copysign(x)
}

/// `tanh(x)` by this crate's routine for `T` ([`Real::tanh_own`]): in
/// `f64` [`tanh_f64`], in `f32` [`tanh_f32`].
#[inline(always)]
pub fn tanh<T: Real>(x: T) -> T {
    x.tanh_own()
}

/// Distance between two finite `f64`s in units in the last place (0 for
/// equal bits), for the accuracy tests of this module.
#[cfg(test)]
pub(crate) fn ulps(a: f64, b: f64) -> u64 {
    let key = |v: f64| {
        let b = v.to_bits() as i64;
        if b < 0 { i64::MIN - b } else { b }
    };
    key(a).abs_diff(key(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_arguments_within_two_ulp_of_the_platform() {
        // every binade of (0, 0.5) densely, and a uniform sweep
        let mut xs = Vec::new();
        for e in -1074..=-2 {
            let lo = 2f64.powi(e);
            for j in 0..512 {
                xs.push(lo * (1.0 + j as f64 / 512.0));
            }
        }
        let n = 1_000_000;
        xs.extend((0..n).map(|i| 0.5 * (i as f64 + 0.5) / n as f64));
        let mut worst = (0, 0.0);
        for &x in xs.iter().filter(|x| **x < TANH_SMALL) {
            for x in [x, -x] {
                let d = ulps(tanh_f64(x), x.tanh());
                if d > worst.0 {
                    worst = (d, x);
                }
            }
        }
        assert!(worst.0 <= 2, "tanh({:e}): {} ulp", worst.1, worst.0);
    }

    #[test]
    fn edges_and_the_large_range_are_the_platforms() {
        for x in [0.0, -0.0, 5e-324, -5e-324, 1e-310, 1e-300] {
            assert_eq!(tanh_f64(x).to_bits(), x.to_bits(), "{x:e}");
        }
        for x in [
            0.5,
            -0.5,
            0.75,
            3.0,
            -22.0,
            1e300,
            f64::INFINITY,
            -f64::INFINITY,
        ] {
            assert_eq!(tanh_f64(x).to_bits(), x.tanh().to_bits(), "{x:e}");
        }
        assert!(tanh_f64(f64::NAN).is_nan());
        // odd, and monotone across the switch at 0.5
        let below = f64::from_bits(0.5f64.to_bits() - 1);
        assert!(tanh_f64(below) <= tanh_f64(0.5));
        assert_eq!(tanh_f64(-0.3), -tanh_f64(0.3));
        // f32 is this crate's
        assert_eq!(tanh(0.3_f32), tanh_f32(0.3));
        assert_eq!(tanh(0.3_f64), tanh_f64(0.3));
    }

    /// `tanh x` for `0 < x < 0.5` to about 100 bits, independently of the
    /// polynomial: `t / (t + 2)` with `t = expm1(2x)` summed as its Taylor
    /// series (no cancellation) in double-double arithmetic, as `(hi, lo)`.
    fn tanh_reference(x: f64) -> (f64, f64) {
        type Dd = (f64, f64);
        fn two_sum(a: f64, b: f64) -> Dd {
            let s = a + b;
            let bb = s - a;
            (s, (a - (s - bb)) + (b - bb))
        }
        fn add(a: Dd, b: Dd) -> Dd {
            let (s, e) = two_sum(a.0, b.0);
            let e = e + a.1 + b.1;
            two_sum(s, e)
        }
        fn mul_f(a: Dd, b: f64) -> Dd {
            let p = a.0 * b;
            let e = a.0.mul_add(b, -p) + a.1 * b;
            two_sum(p, e)
        }
        fn div(a: Dd, b: Dd) -> Dd {
            // long division: q1 + q2 + q3 with exact remainders
            let q1 = a.0 / b.0;
            let r = add(a, mul_neg(b, q1));
            let q2 = r.0 / b.0;
            let r = add(r, mul_neg(b, q2));
            let q3 = r.0 / b.0;
            add(two_sum(q1, q2), (q3, 0.0))
        }
        fn mul_neg(a: Dd, b: f64) -> Dd {
            let m = mul_f(a, b);
            (-m.0, -m.1)
        }
        let y = 2.0 * x; // exact
        let mut term: Dd = (y, 0.0);
        let mut t: Dd = term;
        for n in 2..40 {
            term = mul_f(term, y);
            // term / n, to double-double accuracy
            term = div(term, (n as f64, 0.0));
            t = add(t, term);
        }
        div(t, add(t, (2.0, 0.0)))
    }

    /// Error of `v` from `(hi, lo)`, in units in the last place of `v`.
    fn ulp_error(v: f64, (hi, lo): (f64, f64)) -> f64 {
        let ulp = f64::from_bits(v.to_bits() + 1) - v;
        ((v - hi) - lo).abs() / ulp
    }

    #[test]
    fn small_arguments_within_0_8_ulp_of_the_true_value() {
        // the reference checked where tanh is known: tanh(0.25) and
        // tanh(0.5) to 20 digits (exactly computable from e)
        let r = tanh_reference(0.25);
        assert!((r.0 - 0.244_918_662_403_709_13).abs() < 1e-17, "{r:?}");
        let r = tanh_reference(0.5);
        assert!((r.0 - 0.462_117_157_260_009_76).abs() < 1e-17, "{r:?}");
        let mut worst_ours = (0.0_f64, 0.0);
        let mut worst_platform = 0.0_f64;
        let n = 150_000;
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for i in 0..n {
            // uniform on (0, 0.5), and a tenth log-uniform down to 1e-8
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = if i % 10 == 0 {
                0.5 * 10f64.powf(-8.0 * u)
            } else {
                0.5 * u
            };
            if x == 0.0 || x >= TANH_SMALL {
                continue;
            }
            let r = tanh_reference(x);
            let e = ulp_error(tanh_f64(x), r);
            if e > worst_ours.0 {
                worst_ours = (e, x);
            }
            worst_platform = worst_platform.max(ulp_error(x.tanh(), r));
        }
        assert!(
            worst_ours.0 <= 0.8,
            "tanh({:e}) errs by {} ulp",
            worst_ours.1,
            worst_ours.0
        );
        // printed for the docs (--nocapture): the platform's for comparison
        println!(
            "tanh on (0, 0.5): ours within {:.3} ulp (at {:e}), the platform's within {:.3} ulp",
            worst_ours.0, worst_ours.1, worst_platform
        );
    }

    /// Distance of the f32 `v` from the true value `reference` (an f64
    /// with far more precision than f32 needs), in ulp of f32 at the
    /// reference (below 1, the spacing under 1).
    fn ulp32(v: f32, reference: f64) -> f64 {
        let rounded = reference as f32;
        let spacing = if rounded.abs() == 1.0 {
            2f64.powi(-24)
        } else {
            f64::from(f32::from_bits(rounded.abs().to_bits() + 1) - rounded.abs())
        };
        (f64::from(v) - reference).abs() / spacing
    }

    /// Every 7th f32 of (0, 10) (about 1.6e8 / 7), both signs, within
    /// 1.5 ulp of `f64`'s tanh; odd; 0, -0, subnormals, 1 beyond
    /// [`TANH32_ONE`], the infinities and NaN. (The exhaustive sweep, every
    /// f32, is this test with `TANH32_STEP=1`, in release.)
    #[test]
    fn tanh_f32_within_one_and_a_half_ulp_everywhere() {
        let step: u32 = std::env::var("TANH32_STEP")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(if cfg!(debug_assertions) { 61 } else { 7 });
        let mut worst = (0.0_f64, 0.0_f32);
        let end = 10.0_f32.to_bits();
        let mut bits = 1u32;
        while bits < end {
            let x = f32::from_bits(bits);
            let e = ulp32(tanh_f32(x), f64::from(x).tanh());
            if e > worst.0 {
                worst = (e, x);
            }
            assert_eq!(tanh_f32(-x).to_bits(), (-tanh_f32(x)).to_bits());
            bits += step;
        }
        assert!(worst.0 <= 1.5, "tanh({:e}): {} ulp", worst.1, worst.0);
        // printed for the docs (--nocapture)
        println!(
            "tanh_f32 on (0, 10), every {step}th f32: within {:.3} ulp (at {:e})",
            worst.0, worst.1
        );
        for x in [0.0_f32, -0.0, 1e-45, -1e-45, 1e-39] {
            assert_eq!(tanh_f32(x).to_bits(), x.to_bits(), "{x:e}");
        }
        for x in [9.1_f32, 20.0, 1e30, f32::MAX, f32::INFINITY] {
            assert_eq!(tanh_f32(x), 1.0);
            assert_eq!(tanh_f32(-x), -1.0);
        }
        assert!(tanh_f32(f32::NAN).is_nan());
        // the branch edges are continuous to an ulp
        for edge in [TANH32_SMALL, TANH32_ONE] {
            let below = f32::from_bits(edge.to_bits() - 1);
            let gap = tanh_f32(edge).to_bits() as i64 - tanh_f32(below).to_bits() as i64;
            assert!((0..=2).contains(&gap), "{edge}: {gap}");
        }
    }

    #[test]
    fn tanh_f32_is_monotone() {
        let mut prev = 0.0_f32;
        let end = 10.0_f32.to_bits();
        let step = if cfg!(debug_assertions) { 97 } else { 3 };
        let mut bits = 1u32;
        while bits < end {
            let t = tanh_f32(f32::from_bits(bits));
            assert!(t >= prev, "not monotone at {:e}", f32::from_bits(bits));
            prev = t;
            bits += step;
        }
    }

    #[test]
    fn monotone_over_the_polynomial() {
        let mut prev = tanh_f64(0.0);
        let n = 200_000;
        for i in 1..=n {
            let x = 0.5 * i as f64 / n as f64;
            let t = tanh_f64(x);
            assert!(t >= prev, "tanh not monotone at {x:e}");
            prev = t;
        }
    }
}
