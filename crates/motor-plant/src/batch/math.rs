//! Lane-wise elementary functions of the batched engine: `expm1`, `tanh`
//! and the power `x^p` of a positive `x`, written without branches (each
//! case is computed and selected), so that a loop over the lanes of a group
//! compiles to SIMD code.
//!
//! # Error bounds
//!
//! Against the platform's functions (`f64::exp_m1`, `f64::tanh`,
//! `f64::powf`; on Linux glibc's), measured in units in the last place of
//! the platform's result by `tests` below over a few million points (a
//! dense sweep of every binade the controllers use, random points, and the
//! edge cases 0, -0, subnormals, huge values, infinities, NaN):
//!
//! | function | domain | bound (tested) | largest seen |
//! | --- | --- | --- | --- |
//! | [`expm1`] | `[-50, 50]` | 2 ulp | 1 ulp (2.1 million points) |
//! | [`tanh`] | all `f64` | 2 ulp; exact at 0, -0, subnormals, `|x| >= 22`, inf; NaN for NaN | 2 ulp (3.5 million points) |
//! | [`tanh_small`] | `|x| < 0.5` | 2 ulp; exact at 0, -0, subnormals | 2 ulp (1.5 million points) |
//! | [`div_by`] | all `f64`, divisors tested: 1000, 3, 7, 0.1, 60, 1e-3 | bit for bit the division | equal (5 million points each) |
//! | [`pow_pos`] | `x` in `[0, inf]`, `p` in `(0, 1)` | 2 ulp; `0^p = 0`, `inf^p = inf`, subnormal `x` included | 1 ulp (0.74 million points, 49 exponents) |
//! | [`pow_pos`] | `p` in `(1, 99]`, `x^p < e^709.78` (inf above) | `2 + p/3` ulp | 2 ulp to `p = 7`, 28 at `p = 99` (25 exponents, 0.1 million points each) |
//! | [`pow_unit`] | `x` in `[2^-1000, 2^1000]` or `±0`, `p` in `(0, 1)` | 2 ulp; `(±0)^p = +0` | 1 ulp (0.83 million points at 11 exponents, 40,000 at 40 more) |
//!
//! `tanh x` for `|x| < 0.5`, where a controller's switching function
//! spends nearly all of a run, is the odd polynomial [`tanh_small`]
//! (about 25 operations), the scalar step's own
//! ([`smc_core::math::tanh_small_abs`]), so a lane and its scalar run
//! compute the same bits there. Against a 100-bit reference (150,000
//! points of `(0, 0.5)`, `smc_core::math`'s tests) it errs by at most
//! 0.79 ulp and glibc's `tanh` by up to 2.1 ulp, so the 2 ulp between
//! them are mostly the platform's. Elsewhere,
//! `tanh |x| = t / (t + 2)` with `t = expm1(2|x|) >= 0`, whose error the
//! quotient does not amplify (its relative sensitivity to `t` is
//! `2 / (t + 2) <= 1`; the `expm1(-2|x|)` form of the fdlibm family
//! amplifies it by up to 1.76), with `t` as a double-double and the
//! quotient corrected once by its exact residual (in plain `f64` it errs
//! by up to 3 ulp); 1 from `|x| = 22` on, the sign put back. The platform's
//! own `tanh` errs by up to about 2 ulp from the correctly rounded value,
//! which is where the 2 ulp between the two come from.
//!
//! `expm1` reduces `x = k ln 2 + r`, `|r| <= ln 2 / 2`, with `ln 2` split
//! into a head whose products with `k` are exact and a tail, carrying the
//! rounding error of the reduction as a correction, and evaluates
//! `expm1(r)` by its Taylor series to degree 13 (truncation below
//! `1e-17` relative); `2^k` is built from the bits of `k`.
//!
//! `pow_pos` computes `exp(p ln x)` with `ln x` in double-double
//! precision (head and tail), so that the exponent's rounding error, which
//! a plain `exp(p * ln(x))` multiplies by `|p ln x|`, stays below an ulp.
//!
//! `pow_unit` is the same `exp(p ln x)`, in double-double likewise, in
//! about 80 operations where `pow_pos` takes about 190 (with AVX-512, a
//! third of its time per vector when vectors are independent, half when
//! each waits for the last): the exact products are fused multiply-adds (its
//! error, `p ln x`'s, in one), `ln x` of the reduced significand is
//! fdlibm's polynomial of degree 7 in `f^2` (error below `2^-58.45`,
//! against 14 terms of the series) with one division, the exponential's
//! series by Estrin's scheme (a chain of 5 operations instead of 20), and
//! the range is one where no end needs a selection (`x^p` normal, `2^k`
//! one factor, no subnormal scaling). The error of `ln x` stays below
//! `2^-60` absolute, so `p ln x`'s below `2^-59`, which moves `e^(p ln x)`
//! by well under an ulp. Where a lane of a formula's power is outside
//! that range, the formula takes `pow_pos` (`super::formula`); the
//! shipped laws take `pow_pos` throughout, so their bits do not depend on
//! `pow_unit`.

use super::lane::Lane;

/// `ln 2`, head (the low 32 bits of its significand zero, so `k * LN2_HI`
/// is exact for `|k| < 2^20`).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// `ln 2 - LN2_HI`.
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// `1 / ln 2`.
const INV_LN2: f64 = core::f64::consts::LOG2_E;

/// `2^52`: added to an integral `f64` in `[0, 2^52)`, it leaves the
/// integer in the low bits of the sum (no float-to-integer conversion,
/// which AVX2 lacks for 64-bit lanes).
pub(super) const TWO52: f64 = 4_503_599_627_370_496.0;

#[inline(always)]
fn c<L: Lane>(x: f64) -> L {
    L::splat(x)
}

/// `2^k` for an integral `k` in `[-1022, 1023]`.
#[inline(always)]
fn pow2i<L: Lane>(k: L) -> L {
    (k + c(TWO52 + 1023.0)).shl52()
}

/// The Taylor coefficients `1/3!, 1/4!, ..., 1/13!` of
/// `(expm1(r) - r - r^2/2) / r^3`.
const EXPM1_TAIL: [f64; 11] = [
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `expm1(r) - r - r^2/2` divided by `r^3`, for `|r| <= ln 2 / 2`:
/// `1/6 + r/24 + ...` to degree 13 of `expm1` (Horner's scheme).
#[inline(always)]
fn expm1_tail<L: Lane>(r: L) -> L {
    const C: [f64; 11] = EXPM1_TAIL;
    let mut p: L = c(C[10]);
    for k in C[..10].iter().rev() {
        p = p * r + c(*k);
    }
    p
}

/// `e^x - 1`, lane-wise (see the module docs for its error bound). Exact
/// for 0, -0 and subnormal `x`; -1 below -40, inf above 709.78, NaN for
/// NaN.
#[inline(always)]
pub fn expm1<L: Lane>(x: L) -> L {
    // clamp the argument so that every lane computes finite intermediates;
    // the ends are selected below
    let xc = x.max(c(-40.0)).min(c(709.0));
    let k = (xc * c(INV_LN2)).round_ties_even();
    let hi = xc - k * c(LN2_HI); // exact
    let lo = k * c(LN2_LO);
    let r = hi - lo;
    // the rounding error of `hi - lo`
    let cc = (hi - r) - lo;
    let r2 = r * r;
    let half_r2 = c::<L>(0.5) * r2;
    // expm1(r + c) ~ expm1(r) + c (1 + r)
    let tail = r2 * r * expm1_tail(r) + (cc + cc * r);
    // expm1(r) = r + r^2/2 + tail, summed so that the big terms add last
    let p = r + (half_r2 + tail);
    // expm1(x) = 2^k (p + 1) - 1 = 2^k p + (2^k - 1); for k = 0 it is p
    // exactly
    let two_k = pow2i(k.min(c(1023.0)));
    let scaled = two_k * p + (two_k - c(1.0));
    let out = L::select(k.eq(c(0.0)), p, scaled);
    let out = L::select(x.lt(c(-40.0)), c(-1.0), out);
    let out = L::select(x.gt(c(709.78)), c(f64::INFINITY), out);
    // tiny: exact (r * r underflows, the series is x)
    let out = L::select(x.abs().lt(c(1e-300)), x, out);
    L::select(x.is_nan(), x, out)
}

/// `e^x - 1` of `x` in `[0, 44]` as a double-double `(hi, lo)`, with
/// an error far below an ulp of `hi` (for [`tanh`]).
#[inline(always)]
fn expm1_dd<L: Lane>(x: L) -> (L, L) {
    let k = (x * c(INV_LN2)).round_ties_even();
    let hi = x - k * c(LN2_HI); // exact
    let lo = k * c(LN2_LO);
    let r = hi - lo;
    let cc = (hi - r) - lo;
    let (rr, rr_lo) = two_prod(r, r);
    let half = c::<L>(0.5) * rr; // exact
    let tail = rr * r * expm1_tail(r) + (cc + cc * r);
    // s = r^2/2 + tail and p = r + s, each with its rounding error
    let s = half + tail;
    let s_err = (half - s) + tail;
    let p = r + s;
    let p_lo = ((r - p) + s) + (s_err + c::<L>(0.5) * rr_lo);
    // 2^k (1 + p) - 1 = 2^k p + (2^k - 1), both terms exact for k in
    // [0, 53] (and the rounding of 2^k - 1 beyond is far below p's)
    let two_k = pow2i(k);
    let a = two_k * p;
    let b = two_k - c(1.0);
    let t = a + b;
    // two-sum error (either term may be the larger)
    let bb = t - a;
    let err = (a - (t - bb)) + (b - bb);
    (t, err + two_k * p_lo)
}

/// `2^-900` and `2^1000`: the range of `|y|` where [`div_by`] corrects the
/// reciprocal product (far from underflow and overflow).
const DIV_LOW: f64 = f64::from_bits(0x07b0_0000_0000_0000);
const DIV_HIGH: f64 = f64::from_bits(0x7e70_0000_0000_0000);

/// `y / d`, correctly rounded (the bits of the division), for a constant
/// divisor given with its correctly rounded reciprocal `inv = 1 / d`,
/// without a division instruction: the product `q = y inv` is within an
/// ulp of the quotient, the residual `y - q d` is exact in one fused
/// multiply-add, and one more, `q + r inv`, rounds to the correctly
/// rounded quotient (Markstein's correction of a faithful quotient by a
/// correctly rounded reciprocal). The theorem needs the quotient and the
/// residual away from underflow and overflow, so lanes with `|y|` outside
/// `[2^-900, 2^1000]` (zeros, infinities, NaN) take the division, behind a
/// branch that the loop of a group does not take after its first samples.
/// There every lane takes the division, which is what `q` is in the
/// others: a selection by the mask would make the compiler keep the mask
/// in a packed form for it, and pack it on the common path too (about ten
/// instructions per test on AVX2, against a `vtestps`).
/// Tested against the division bit for bit (the divisor 1000 of the speed
/// units) below.
#[inline(always)]
pub fn div_by<L: Lane>(y: L, d: f64, inv: f64) -> L {
    let q = y * c(inv);
    let r = (-q).mul_add(c(d), y);
    let q = r.mul_add(c(inv), q);
    // `DIV_LOW <= |y| <= DIV_HIGH` as one comparison: the product is >= 0
    // (or +inf) inside, at most -2^47 below (a difference from DIV_LOW is
    // at least its half-ulp, 2^-953), -inf above and for infinities, NaN
    // for NaN. Two comparisons and their AND made the compiler test the
    // mask in a packed form, about ten instructions more per test on AVX2.
    let a = y.abs();
    let ordinary = ((a - c(DIV_LOW)) * (c::<L>(DIV_HIGH) - a)).ge(c(0.0));
    if L::all(ordinary) { q } else { y / c(d) }
}

/// `|x|` below which [`tanh`] takes its polynomial ([`tanh_small`]).
pub const TANH_SMALL: f64 = smc_core::math::TANH_SMALL;

/// `tanh(x)`, lane-wise (see the module docs for its error bound): the
/// polynomial [`tanh_small`] in the lanes with `|x| < 0.5`, the quotient
/// of `expm1` ([`tanh_quotient`]) in the others. When every lane is small
/// (a controller on its sliding surface: `tanh` of a small `s'`) only the
/// polynomial is computed; otherwise both, selected lane by lane, so that a
/// lane's result depends on its own argument only, never on its
/// neighbours (the grouping of runs changes no bit).
#[inline(always)]
pub fn tanh<L: Lane>(x: L) -> L {
    if L::all(x.abs().lt(c(TANH_SMALL))) {
        tanh_small(x)
    } else {
        // the same lanes as `|x| < 0.5`, by another test: the compiler
        // would otherwise keep the branch's mask for this selection, in a
        // packed form that costs the common path about ten instructions
        // (see `div_by`)
        let small = x.gt(c(-TANH_SMALL)) & x.lt(c(TANH_SMALL));
        L::select(small, tanh_small(x), tanh_quotient(x))
    }
}

/// `tanh(x)` for `|x| < 0.5` ([`TANH_SMALL`]): the polynomial of the
/// scalar step, [`smc_core::math::tanh_small_abs`] (the same coefficients
/// and operations, so the same bits as `smc_core::math::tanh` there), of
/// `|x|`, the sign put back. Exact for 0, -0 and subnormals; meaningless
/// for larger `|x|`.
#[inline(always)]
pub fn tanh_small<L: Lane>(x: L) -> L {
    smc_core::math::tanh_small_abs(x.abs(), c::<L>).copysign(x)
}

/// `tanh(x)` for any `x` as the quotient `t / (t + 2)` of
/// `t = expm1(2|x|)` (see the module docs for its error bound).
#[inline(always)]
pub fn tanh_quotient<L: Lane>(x: L) -> L {
    let a = x.abs();
    // tanh a = t / (t + 2) with t = expm1(2a) >= 0 (whose error the
    // quotient does not amplify: its relative sensitivity to t is
    // 2 / (t + 2) <= 1), t as a double-double and the quotient corrected
    // once (Newton) with its exact residual, so that the result errs by
    // about one rounding (in plain f64 it errs by up to 3 ulp)
    let (th, tl) = expm1_dd(c::<L>(2.0) * a.min(c(22.0)));
    let d = th + c(2.0);
    // two-sum error of th + 2 (either may be the larger)
    let bb = d - th;
    let d_lo = ((th - (d - bb)) + (c::<L>(2.0) - bb)) + tl;
    let rd = c::<L>(1.0) / d;
    let q0 = th * rd;
    let (pp, pe) = two_prod(q0, d);
    let rem = (((th - pp) - pe) + tl) - q0 * d_lo;
    let z = q0 + rem * rd;
    let z = L::select(a.ge(c(22.0)), c(1.0), z);
    let z = L::select(a.lt(c(2.8e-17)), a, z);
    let z = z.copysign(x);
    L::select(x.is_nan(), x, z)
}

/// Double-double `(hi, lo)` product of two `f64` (exact: `hi + lo = a b`),
/// by Dekker's splitting (no fused multiply-add, so that the fallback code
/// gives the same bits as the SIMD code).
#[inline(always)]
fn two_prod<L: Lane>(a: L, b: L) -> (L, L) {
    let p = a * b;
    let split = |v: L| {
        let t = c::<L>(134_217_729.0) * v; // 2^27 + 1
        let h = t - (t - v);
        (h, v - h)
    };
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let err = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    (p, err)
}

/// `(e, m)` with `x = m 2^e` and `m` in `[sqrt(1/2), sqrt(2))`, for a
/// normal positive `x` (exact).
#[inline(always)]
fn split_sqrt2<L: Lane>(x: L) -> (L, L) {
    let e0 = x.exponent_field() - c(TWO52 + 1023.0);
    let m0 = x.significand();
    let hi_m = m0.gt(c(core::f64::consts::SQRT_2));
    let m = L::select(hi_m, c::<L>(0.5) * m0, m0);
    let e = L::select(hi_m, e0 + c(1.0), e0);
    (e, m)
}

/// `ln x` of a normal positive `x` as a double-double `(hi, lo)`, with
/// `|lo| < ulp(hi)` and an error below `2^-62 |ln x|` (plus `2^-70` near
/// `x = 1`).
#[inline(always)]
fn ln_dd<L: Lane>(x: L) -> (L, L) {
    let (e, m) = split_sqrt2(x);
    // ln m = 2 atanh(f), f = (m - 1) / (m + 1), |f| <= 0.1716
    let num = m - c(1.0); // exact
    let den = m + c(1.0); // exact: m in [0.70, 1.42]
    let f = num / den;
    // f's rounding error: num - f den, exactly as a double-double
    let (pd, pe) = two_prod(f, den);
    let f_lo = ((num - pd) - pe) / den;
    let f2 = f * f;
    // 2 atanh(f) = 2f + 2 f^3 (1/3 + f^2/5 + ...): the series to f^29
    let mut s: L = c(1.0 / 29.0);
    let mut j = 27.0;
    while j >= 3.0 {
        s = s * f2 + c(1.0 / j);
        j -= 2.0;
    }
    let poly = c::<L>(2.0) * f * f2 * s + c::<L>(2.0) * f_lo;
    let two_f = c::<L>(2.0) * f; // exact
    // e ln2 + 2f + poly, the big terms summed exactly
    let eh = e * c(LN2_HI); // exact
    let el = e * c(LN2_LO) + poly;
    let s1 = eh + two_f;
    let bb = s1 - eh;
    let err = (eh - (s1 - bb)) + (two_f - bb);
    let lo = err + el;
    let hi = s1 + lo;
    (hi, lo - (hi - s1))
}

/// `e^(h + l)` for a double-double exponent with `|l| <= ulp(h)`, `h` in
/// `[-745, 709]`.
#[inline(always)]
fn exp_dd<L: Lane>(h: L, l: L) -> L {
    let hc = h.max(c(-745.2)).min(c(709.79));
    let k = (hc * c(INV_LN2)).round_ties_even();
    let rh = hc - k * c(LN2_HI); // exact
    let rl = l - k * c(LN2_LO);
    let r = rh + rl;
    let cc = (rh - r) + rl;
    let r2 = r * r;
    // e^r = 1 + r + r^2/2 + r^3 tail(r), and e^c ~ 1 + c
    let p = r + (c::<L>(0.5) * r2 + (r2 * r * expm1_tail(r) + (cc + cc * r)));
    let em = c::<L>(1.0) + p;
    // 2^k in two factors so that k down to -1075 stays representable
    let k1 = (k * c(0.5)).round_ties_even();
    let k2 = k - k1;
    let out = em * pow2i(k1) * pow2i(k2);
    let out = L::select(h.gt(c(709.78)), c(f64::INFINITY), out);
    L::select(h.lt(c(-745.2)), c(0.0), out)
}

/// `e^x`, lane-wise, for `x` in `[-708, 709.7]` (normal results; within
/// 2 ulp of the platform's `exp` there, tested), from the double-double
/// exponential of [`pow_pos`]; NaN for NaN.
#[inline(always)]
pub fn exp<L: Lane>(x: L) -> L {
    L::select(x.is_nan(), x, exp_dd(x, c(0.0)))
}

/// `ln x`, lane-wise, for a normal positive finite `x` (within 1 ulp of
/// the platform's `ln` there, tested): the head of the double-double
/// logarithm of [`pow_pos`]; meaningless elsewhere.
#[inline(always)]
pub fn ln_normal<L: Lane>(x: L) -> L {
    ln_dd(x).0
}

/// `x^p` for `x >= 0` (or inf) and `p` in `(0, 1)`, lane-wise (see the
/// module docs for its error bound): 0 at 0, inf at inf, NaN for NaN or a
/// negative `x`.
#[inline(always)]
pub fn pow_pos<L: Lane>(x: L, p: L) -> L {
    // subnormal x: scale by 2^64 (exact) and take 64 p ln 2 off
    let sub = x.lt(c(f64::MIN_POSITIVE));
    let xs = L::select(sub, x * c(18_446_744_073_709_551_616.0), x);
    let xs = L::select(xs.gt(c(0.0)) & xs.is_finite(), xs, c(1.0));
    let (lh, ll) = ln_dd(xs);
    // p (lh + ll) - [sub] 64 p ln 2, as a double-double
    let (ph, pl) = two_prod(p, lh);
    let pl = pl + p * ll;
    let shift = L::select(sub, c::<L>(64.0) * p, c(0.0));
    let (sh, sl) = two_prod(shift, c(LN2_HI));
    let sl = sl + shift * c(LN2_LO);
    let h0 = ph - sh;
    let c0 = ((ph - h0) - sh) + (pl - sl);
    let h = h0 + c0;
    let l = c0 - (h - h0);
    let out = exp_dd(h, l);
    let out = L::select(x.eq(c(0.0)), c(0.0), out);
    let out = L::select(x.eq(c(f64::INFINITY)), x, out);
    L::select(x.is_nan() | x.lt(c(0.0)), c(f64::NAN), out)
}

/// `2^-1000` and `2^1000`: the range of `x` where [`pow_unit`] holds
/// (with `x = 0`), far enough inside the normal numbers that `x^p` for `p`
/// in `(0, 1)` is normal and `2^k` one factor.
pub const POW_UNIT_LOW: f64 = f64::from_bits(0x0170_0000_0000_0000);
/// See [`POW_UNIT_LOW`].
pub const POW_UNIT_HIGH: f64 = f64::from_bits(0x7e70_0000_0000_0000);

/// The coefficients `Lg1..Lg7` of fdlibm's `log` (`e_log.c`): `R(z) =
/// z (Lg1 + Lg2 z + ... + Lg7 z^6)` approximates `ln((1 + f) / (1 - f)) / f
/// - 2` at `z = f^2` for `|f| <= 0.1716` within `2^-58.45`.
const LG: [f64; 7] = [
    f64::from_bits(0x3fe5_5555_5555_5593),
    f64::from_bits(0x3fd9_9999_9997_fa04),
    f64::from_bits(0x3fd2_4924_9422_9359),
    f64::from_bits(0x3fcc_71c5_1d8e_78af),
    f64::from_bits(0x3fc7_4664_96cb_03de),
    f64::from_bits(0x3fc3_9a09_d078_c69f),
    f64::from_bits(0x3fc2_f112_df3e_5244),
];

/// `ln x` of `x` in `[2^-1000, 2^1000]` ([`POW_UNIT_LOW`],
/// [`POW_UNIT_HIGH`]) as a double-double `(hi, lo)` with `|lo| <=
/// ulp(hi)`, its absolute error below `2^-60`, with fused multiply-adds
/// and fdlibm's polynomial of degree 7 in `f^2` (for [`pow_unit`]).
#[inline(always)]
fn ln_dd_unit<L: Lane>(x: L) -> (L, L) {
    let (e, m) = split_sqrt2(x);
    // ln m = 2 atanh(f) = 2f + f R(f^2), f = (m - 1) / (m + 1)
    let num = m - c(1.0); // exact
    let den = m + c(1.0); // exact: m in [0.70, 1.42]
    let rd = c::<L>(1.0) / den;
    let f = num * rd;
    // f's error, (num - f den) / den: the residual in one rounding
    let f_lo = (-f).mul_add(den, num) * rd;
    let z = f * f;
    let w = z * z;
    // fdlibm's evaluation: two chains of three in w
    let t1 = w * w.mul_add(w.mul_add(c(LG[5]), c(LG[3])), c(LG[1]));
    let t2 = z * w.mul_add(w.mul_add(w.mul_add(c(LG[6]), c(LG[4])), c(LG[2])), c(LG[0]));
    let tail = f.mul_add(t1 + t2, c::<L>(2.0) * f_lo);
    let two_f = c::<L>(2.0) * f; // exact
    // e ln2 + 2f, the big terms summed exactly (|e ln2| >= |2f| unless
    // e = 0, where the sum is exact: a fast two-sum)
    let eh = e * c(LN2_HI); // exact
    let s1 = eh + two_f;
    let err = two_f - (s1 - eh);
    let lo = err + e.mul_add(c(LN2_LO), tail);
    let hi = s1 + lo;
    (hi, lo - (hi - s1))
}

/// `e^r - 1 - r - r^2/2` divided by `r^3`, for `|r| <= ln 2 / 2`, by
/// Estrin's scheme with fused multiply-adds (the coefficients of
/// [`expm1_tail`], a chain of 5 dependent operations instead of 20).
#[inline(always)]
fn expm1_tail_estrin<L: Lane>(r: L) -> L {
    const C: [f64; 11] = EXPM1_TAIL;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let pair = |i: usize| r.mul_add(c(C[i + 1]), c(C[i]));
    let b0 = r2.mul_add(pair(2), pair(0));
    let b1 = r2.mul_add(pair(6), pair(4));
    let b2 = r2.mul_add(c(C[10]), pair(8));
    r8.mul_add(b2, r4.mul_add(b1, b0))
}

/// `e^(h + l)` for `|h| < 694` and `|l| <= ulp(h)`, with fused
/// multiply-adds (for [`pow_unit`]; the result is normal, `2^k` one
/// factor).
#[inline(always)]
fn exp_dd_unit<L: Lane>(h: L, l: L) -> L {
    let k = (h * c(INV_LN2)).round_ties_even();
    let rh = (-k).mul_add(c(LN2_HI), h); // exact
    let rl = (-k).mul_add(c(LN2_LO), l);
    let r = rh + rl;
    let cc = (rh - r) + rl;
    let r2 = r * r;
    // e^r - 1 = r + r^2/2 + r^3 tail(r), and e^cc ~ 1 + cc
    let q = (r2 * r).mul_add(expm1_tail_estrin(r), cc.mul_add(r, cc));
    let p = r + r2.mul_add(c(0.5), q);
    (c::<L>(1.0) + p) * pow2i(k)
}

/// `x^p` for `x` in `[2^-1000, 2^1000]` ([`POW_UNIT_LOW`],
/// [`POW_UNIT_HIGH`]) or `x = ±0` (`+0`), and `p` in `(0, 1)`, lane-wise
/// (see the module docs for its error bound): `exp(p ln x)` as
/// [`pow_pos`], with `ln x` and the product by `p` in double-double, in
/// fewer operations (fused multiply-adds for the exact products, fdlibm's
/// polynomial for the logarithm, Estrin's scheme for the exponential, and
/// none of the selections of the ends of the range); meaningless
/// elsewhere. On the portable baseline its fused multiply-adds are the
/// library's (as [`div_by`]'s): the same bits, slower. For a reaching law written as a formula, whose exponent is
/// a lane's value (`super::formula`); the shipped laws keep [`pow_pos`].
#[inline(always)]
pub fn pow_unit<L: Lane>(x: L, p: L) -> L {
    let zero = x.eq(c(0.0));
    let (lh, ll) = ln_dd_unit(L::select(zero, c(1.0), x));
    // p (lh + ll) as a double-double (the product's error exact in one
    // fused multiply-add)
    let h = p * lh;
    let l = p.mul_add(ll, p.mul_add(lh, -h));
    L::select(zero, c(0.0), exp_dd_unit(h, l))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Distance in ulps of `got` from `want` (0 for two NaN, huge for a
    /// mismatch of NaN or sign).
    fn ulps(got: f64, want: f64) -> u64 {
        if got.is_nan() && want.is_nan() {
            return 0;
        }
        if got.is_nan() || want.is_nan() {
            return u64::MAX;
        }
        if got == want {
            return 0;
        }
        let key = |v: f64| {
            let b = v.to_bits() as i64;
            if b < 0 { i64::MIN - b } else { b }
        };
        (key(got) as i128 - key(want) as i128).unsigned_abs() as u64
    }

    /// Edge cases and a dense sweep: every binade from 2^-1074 to the
    /// largest finite value, 64 points in each, both signs.
    fn points(lo_exp: i32, hi_exp: i32) -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1.0,
            0.5,
            22.0,
            21.999_999_999,
            44.0,
        ];
        let mut rng = Rng::new(7);
        for e in lo_exp..hi_exp {
            for _ in 0..64 {
                let m = 1.0 + rng.next_f64();
                let x = m * 2f64.powi(e);
                v.push(x);
                v.push(-x);
            }
        }
        v
    }

    /// The fixed exponents of the power tests: the paper's 1/2, values
    /// across `(0, 1)` and near its ends.
    const POW_EXPONENTS: [f64; 9] = [
        0.5,
        0.3,
        0.7,
        0.1,
        0.9,
        0.25,
        0.618_033_988_749_894_9,
        1e-3,
        0.999,
    ];

    fn worst(f: impl Fn(f64) -> f64, g: impl Fn(f64) -> f64, xs: &[f64]) -> (u64, f64) {
        let mut w = (0, 0.0);
        for &x in xs {
            let d = ulps(f(x), g(x));
            if d > w.0 {
                w = (d, x);
            }
        }
        w
    }

    #[test]
    fn expm1_within_two_ulp() {
        let mut xs: Vec<f64> = points(-1074, 6)
            .into_iter()
            .filter(|x| x.abs() <= 50.0 || !x.is_finite())
            .collect();
        let mut rng = Rng::new(11);
        xs.extend((0..1_000_000).map(|_| rng.uniform(-50.0, 50.0)));
        xs.extend((0..1_000_000).map(|_| rng.uniform(-1.0, 1.0)));
        let (d, x) = worst(expm1::<f64>, f64::exp_m1, &xs);
        println!("expm1: worst {d} ulp at {x:e} over {} points", xs.len());
        assert!(d <= 2, "expm1({x:e}): {d} ulp");
        assert_eq!(expm1::<f64>(f64::INFINITY), f64::INFINITY);
        assert_eq!(expm1::<f64>(f64::NEG_INFINITY), -1.0);
        assert_eq!(expm1::<f64>(800.0), f64::INFINITY);
        assert_eq!(expm1::<f64>(-0.0).to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn tanh_within_two_ulp() {
        let mut xs = points(-1074, 1024);
        let mut rng = Rng::new(3);
        xs.extend((0..1_000_000).map(|_| rng.uniform(-3.0, 3.0)));
        xs.extend((0..1_000_000).map(|_| rng.uniform(-25.0, 25.0)));
        xs.extend((0..200_000).map(|_| rng.uniform(-1e-3, 1e-3)));
        xs.extend((0..1_000_000).map(|_| rng.uniform(-0.5, 0.5)));
        let (d, x) = worst(tanh::<f64>, f64::tanh, &xs);
        println!("tanh: worst {d} ulp at {x:e} over {} points", xs.len());
        assert!(d <= 2, "tanh({x:e}): {d} ulp");
        for x in [0.0, -0.0, 5e-324, -5e-324, 1e-310, f64::INFINITY, -1e300] {
            assert_eq!(tanh::<f64>(x).to_bits(), x.tanh().to_bits(), "{x:e}");
        }
        assert!(tanh::<f64>(f64::NAN).is_nan());
        // each of the two forms on its own
        let small: Vec<f64> = xs
            .iter()
            .copied()
            .filter(|x| x.abs() < TANH_SMALL)
            .collect();
        assert!(small.len() > 1_500_000, "{}", small.len());
        let (d, x) = worst(tanh_small::<f64>, f64::tanh, &small);
        println!(
            "tanh_small: worst {d} ulp at {x:e} over {} points",
            small.len()
        );
        assert!(d <= 2, "tanh_small({x:e}): {d} ulp");
        // the scalar step's tanh, bit for bit, where it takes the polynomial
        for &x in &small {
            assert_eq!(
                tanh::<f64>(x).to_bits(),
                smc_core::math::tanh_f64(x).to_bits(),
                "{x:e}"
            );
        }
        let (d, x) = worst(tanh_quotient::<f64>, f64::tanh, &xs);
        println!(
            "tanh_quotient: worst {d} ulp at {x:e} over {} points",
            xs.len()
        );
        assert!(d <= 2, "tanh_quotient({x:e}): {d} ulp");
        // the vector lanes compute the same bits as the scalar ones,
        // whichever path their neighbours take
        use super::super::lane::{V, W};
        for chunk in xs.chunks_exact(W).take(100_000) {
            let v = V(core::array::from_fn(|i| chunk[i]));
            let got = tanh(v);
            for (g, x) in got.0.iter().zip(chunk) {
                assert_eq!(g.to_bits(), tanh::<f64>(*x).to_bits());
            }
        }
    }

    #[test]
    fn exp_and_ln_within_their_bounds() {
        let mut rng = Rng::new(13);
        let mut xs: Vec<f64> = points(-1074, 10)
            .into_iter()
            .filter(|x| x.abs() <= 708.0)
            .collect();
        xs.extend((0..500_000).map(|_| rng.uniform(-708.0, 709.7)));
        xs.extend((0..500_000).map(|_| rng.uniform(-2.0, 2.0)));
        xs.extend([-708.0, 709.7, 0.0, -0.0, 1.0, -1.0]);
        let (d, x) = worst(exp::<f64>, f64::exp, &xs);
        println!("exp: worst {d} ulp at {x:e} over {} points", xs.len());
        assert!(d <= 2, "exp({x:e}): {d} ulp");
        assert!(exp::<f64>(f64::NAN).is_nan());
        let mut ys: Vec<f64> = points(-1022, 1024)
            .into_iter()
            .filter(|x| x.is_finite() && *x >= f64::MIN_POSITIVE)
            .collect();
        ys.extend((0..500_000).map(|_| rng.uniform(0.5, 2.0)));
        ys.extend((0..500_000).map(|_| 10f64.powf(rng.uniform(-300.0, 300.0))));
        ys.extend([
            1.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            1.0 + f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
        ]);
        let (d, x) = worst(ln_normal::<f64>, f64::ln, &ys);
        println!("ln: worst {d} ulp at {x:e} over {} points", ys.len());
        assert!(d <= 1, "ln({x:e}): {d} ulp");
        assert_eq!(ln_normal::<f64>(1.0), 0.0);
    }

    #[test]
    fn division_by_a_constant_is_the_division() {
        let mut xs = points(-1074, 1024);
        // the ends of the corrected range and their neighbours, both signs
        for e in [DIV_LOW, DIV_HIGH] {
            for b in [e.to_bits() - 1, e.to_bits(), e.to_bits() + 1] {
                xs.extend([f64::from_bits(b), -f64::from_bits(b)]);
            }
        }
        xs.extend([
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
        ]);
        let mut rng = Rng::new(11);
        xs.extend((0..2_000_000).map(|_| rng.uniform(-5e3, 5e3)));
        xs.extend((0..2_000_000).map(|_| 10f64.powf(rng.uniform(-300.0, 300.0))));
        // consecutive doubles around multiples of the divisor
        for k in 1..200_000u64 {
            let m = (k * 997) as f64;
            let mut v = m;
            for _ in 0..4 {
                xs.push(v);
                v = f64::from_bits(v.to_bits() + 1);
            }
        }
        for d in [1000.0, 3.0, 7.0, 0.1, 60.0, 1e-3] {
            let inv = 1.0 / d;
            for &x in &xs {
                let got = div_by::<f64>(x, d, inv);
                let want = x / d;
                assert!(
                    got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                    "{x:e} / {d}: {got:e} against {want:e}"
                );
            }
            use super::super::lane::{V, W};
            for chunk in xs.chunks_exact(W).take(50_000) {
                let v = V(core::array::from_fn(|i| chunk[i]));
                for (g, x) in div_by(v, d, inv).0.iter().zip(chunk) {
                    assert_eq!(g.to_bits(), (x / d).to_bits(), "{x:e} / {d}");
                }
            }
        }
    }

    #[test]
    fn pow_within_two_ulp() {
        let mut xs: Vec<f64> = points(-1074, 1024)
            .into_iter()
            .filter(|x| x.is_nan() || *x >= 0.0)
            .collect();
        let mut rng = Rng::new(5);
        xs.extend((0..300_000).map(|_| rng.uniform(0.0, 10.0)));
        xs.extend((0..300_000).map(|_| 10f64.powf(rng.uniform(-12.0, 6.0))));
        for p in POW_EXPONENTS {
            let (d, x) = worst(|x| pow_pos::<f64>(x, p), |x| x.powf(p), &xs);
            println!(
                "pow p = {p}: worst {d} ulp at {x:e} over {} points",
                xs.len()
            );
            assert!(d <= 2, "pow({x:e}, {p}): {d} ulp");
        }
        let mut ps = Rng::new(9);
        for _ in 0..40 {
            let p = ps.uniform(0.01, 0.99);
            let (d, x) = worst(|x| pow_pos::<f64>(x, p), |x| x.powf(p), &xs[..20_000]);
            assert!(d <= 2, "pow({x:e}, {p}): {d} ulp");
        }
        assert_eq!(pow_pos::<f64>(0.0, 0.3), 0.0);
        assert_eq!(pow_pos::<f64>(f64::INFINITY, 0.3), f64::INFINITY);
        assert!(pow_pos::<f64>(f64::NAN, 0.3).is_nan());
        assert!(pow_pos::<f64>(-1.0, 0.3).is_nan());
    }

    /// [`pow_unit`] over its range (a dense sweep of every binade from
    /// `2^-1000` to `2^1000`, random points, the ends, 0 and -0), at the
    /// exponents of `pow_within_two_ulp` and random ones, and its lanes
    /// against its scalar form.
    #[test]
    fn pow_unit_within_two_ulp() {
        let mut xs: Vec<f64> = points(-1000, 1000)
            .into_iter()
            .filter(|x| (POW_UNIT_LOW..=POW_UNIT_HIGH).contains(x))
            .collect();
        let mut rng = Rng::new(15);
        xs.extend((0..300_000).map(|_| rng.uniform(0.0, 10.0)));
        xs.extend((0..300_000).map(|_| 10f64.powf(rng.uniform(-12.0, 6.0))));
        xs.extend((0..100_000).map(|_| rng.uniform(0.9, 1.1)));
        xs.extend([POW_UNIT_LOW, POW_UNIT_HIGH, 1.0, 0.0, -0.0]);
        let mut ps = POW_EXPONENTS.to_vec();
        ps.extend([f64::EPSILON, 1.0 - f64::EPSILON]);
        let mut pr = Rng::new(17);
        ps.extend((0..40).map(|_| pr.uniform(0.01, 0.99)));
        let mut all = 0;
        for (i, &p) in ps.iter().enumerate() {
            // the fixed exponents over every point, the random ones over
            // a part
            let xs = if i < 11 { &xs[..] } else { &xs[..40_000] };
            let (d, x) = worst(|x| pow_unit::<f64>(x, p), |x| x.powf(p), xs);
            all = all.max(d);
            assert!(d <= 2, "pow_unit({x:e}, {p}): {d} ulp");
        }
        println!(
            "pow_unit: worst {all} ulp over {} points, {} exponents",
            xs.len(),
            ps.len()
        );
        assert_eq!(pow_unit::<f64>(0.0, 0.3).to_bits(), 0);
        assert_eq!(pow_unit::<f64>(-0.0, 0.3).to_bits(), 0);
        use super::super::lane::{V, W};
        for chunk in xs.chunks_exact(W).take(50_000) {
            let v = V(core::array::from_fn(|i| chunk[i]));
            let p = V(core::array::from_fn(|i| 0.5 + 0.4 * (i as f64 / 8.0)));
            for (k, g) in pow_unit(v, p).0.iter().enumerate() {
                assert_eq!(g.to_bits(), pow_unit::<f64>(chunk[k], p.0[k]).to_bits());
            }
        }
    }

    /// Exponents above 1 (`1/alpha - 1` of the implicit power rate law's
    /// Newton iteration, `alpha` in `[0.01, 0.5)`), wherever `x^p` is
    /// below `e^709.78` (above it, where `powf` is still finite up to
    /// `e^709.78271`, `pow_pos` gives inf), subnormal results included:
    /// within `2 + p/3` ulp of `powf` (2 ulp up to `p = 7`, 28 at
    /// `p = 99`, growing with `p` at the same `x`, so from the rounding of
    /// `ln x` that `p` multiplies, above the bound `ln_dd` states).
    #[test]
    fn pow_above_one_within_its_bound() {
        let all: Vec<f64> = points(-1074, 1024)
            .into_iter()
            .filter(|x| *x >= 0.0)
            .collect();
        let mut rng = Rng::new(6);
        let mut ps = vec![
            1.0 / 0.3 - 1.0,
            1.0 / 0.01 - 1.0,
            1.5,
            1.0 / 0.45 - 1.0,
            7.0,
        ];
        ps.extend((0..20).map(|_| 1.0 / rng.uniform(0.01, 0.5) - 1.0));
        for p in ps {
            let xs: Vec<f64> = all
                .iter()
                .copied()
                .filter(|x| p * x.ln() < 709.78)
                .collect();
            let (d, x) = worst(|x| pow_pos::<f64>(x, p), |x| x.powf(p), &xs);
            println!(
                "pow p = {p}: worst {d} ulp at {x:e} over {} points",
                xs.len()
            );
            assert!(d as f64 <= 2.0 + p / 3.0, "pow({x:e}, {p}): {d} ulp");
        }
        assert_eq!(pow_pos::<f64>(0.0, 2.5), 0.0);
        assert_eq!(pow_pos::<f64>(1e-300, 99.0), 0.0);
        assert_eq!(pow_pos::<f64>(1e300, 99.0), f64::INFINITY);
    }
}
