//! `exp` and `exp(x) - 1` as `const fn`s: the numbers a constructor
//! derives from a sample period (the surface filter's `exp_m1(-beta dt)`,
//! an observer's pole `exp(-bandwidth dt)`, a low-pass pole `exp(-dt /
//! tau)`), computed by the same code whether the compiler evaluates a
//! `static` or the firmware builds a controller at run time, and the same
//! on every platform (IEEE arithmetic alone, no math library).
//!
//! # Method
//!
//! `x = k ln 2 + r` with `k` the nearest integer to `x / ln 2` and `|r| <=
//! ln 2 / 2` (`r = x` exactly when `|x| < ln 2 / 2`); `r` is halved four
//! times, `expm1` of the result summed as its Taylor series, and doubled
//! back with `expm1(2y) = expm1(y) (expm1(y) + 2)`; then `exp(x) = 2^k (1 +
//! expm1(r))` and `expm1(x) = 2^k expm1(r) + (2^k - 1)`.
//!
//! - In `f64` ([`exp`], [`exp_m1`]) every step is double-double arithmetic
//!   (a value `hi + lo` carrying about 106 bits; error-free sums and
//!   Dekker's products, no fused multiply-add), so the one rounding to
//!   `f64` at the end gives the correctly rounded result except where the
//!   true value lies within about `2^-100` (relative) of a midpoint
//!   between two `f64`s. Tested below against a 60-digit decimal
//!   reference, bit for bit. (The platform's `expm1` on Linux, glibc's,
//!   is off by one ulp on about 2 % of arguments.)
//! - In `f32` ([`exp_f32`], [`exp_m1_f32`]) the same steps run in plain
//!   `f64` (relative error below `1e-14`) and the result is rounded once
//!   to `f32`: the correctly rounded `f32` except within about `1e-14`
//!   (relative) of a midpoint between two `f32`s. Plain `f64` keeps the cost low on a single-precision FPU,
//!   where `f64` is software: about 60 `f64` operations.
//!
//! Results are exact at 0 (`exp_m1(-0) = -0`); `exp(-inf) = 0`, `exp_m1(-inf) = -1`, `+inf`
//! for an overflow, and NaN for NaN. Results in the subnormal range (`x <
//! -708.4`) are rounded twice and may be one ulp off.

/// `hi + lo`, with `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy)]
struct Dd {
    hi: f64,
    lo: f64,
}

const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };
const TWO: Dd = Dd { hi: 2.0, lo: 0.0 };
/// `ln 2` to about 107 bits.
const LN2: Dd = Dd {
    hi: core::f64::consts::LN_2,
    lo: 2.319_046_813_846_299_6e-17,
};
/// Halvings of the reduced argument before the series.
const HALVINGS: u32 = 4;
/// Terms of the series: `(ln2 / 32)^15 / 15!` is below `2^-110` of the
/// first term in double-double, and `(ln2 / 32)^9 / 9!` below `2^-60` in
/// plain `f64`.
const TERMS_DD: usize = 15;
const TERMS_F64: usize = 9;

/// `a + b` exactly.
const fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let v = s - a;
    Dd {
        hi: s,
        lo: (a - (s - v)) + (b - v),
    }
}

/// `a + b` exactly, for `|a| >= |b|` (or `a == 0`).
const fn fast_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd {
        hi: s,
        lo: b - (s - a),
    }
}

/// `a` as the sum of two halves of 26 bits each (Dekker's split).
const fn split(a: f64) -> (f64, f64) {
    let t = 134_217_729.0 * a;
    let hi = t - (t - a);
    (hi, a - hi)
}

/// `a b` exactly (for `|a b|` well inside the normal range).
const fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    Dd {
        hi: p,
        lo: ((ah * bh - p) + ah * bl + al * bh) + al * bl,
    }
}

const fn add(x: Dd, y: Dd) -> Dd {
    let s = two_sum(x.hi, y.hi);
    let t = two_sum(x.lo, y.lo);
    let u = fast_two_sum(s.hi, s.lo + t.hi);
    fast_two_sum(u.hi, u.lo + t.lo)
}

const fn neg(x: Dd) -> Dd {
    Dd {
        hi: -x.hi,
        lo: -x.lo,
    }
}

const fn mul(x: Dd, y: Dd) -> Dd {
    let p = two_prod(x.hi, y.hi);
    fast_two_sum(p.hi, p.lo + (x.hi * y.lo + x.lo * y.hi))
}

/// `x / n` for a small positive integer `n`.
const fn div_int(x: Dd, n: f64) -> Dd {
    let q1 = x.hi / n;
    let r = add(x, neg(two_prod(q1, n)));
    fast_two_sum(q1, r.hi / n)
}

/// `x 2^e` for `|e| <= 1022`, exact while the result stays normal.
const fn scale(x: Dd, e: i32) -> Dd {
    let f = pow2(e);
    Dd {
        hi: x.hi * f,
        lo: x.lo * f,
    }
}

/// `2^e` for `-1022 <= e <= 1023`.
const fn pow2(e: i32) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// `1 / n!` for `n = 0..=TERMS_DD`, by the compiler.
const INV_FACTORIAL: [Dd; TERMS_DD + 1] = {
    let mut t = [ONE; TERMS_DD + 1];
    let mut n = 1;
    while n <= TERMS_DD {
        t[n] = div_int(t[n - 1], n as f64);
        n += 1;
    }
    t
};

/// The nearest integer to `x / ln 2` (ties away from zero), for `|x| <
/// 2^40`.
const fn nearest_k(x: f64) -> i32 {
    let q = x * core::f64::consts::LOG2_E;
    (if q < 0.0 { q - 0.5 } else { q + 0.5 }) as i32
}

/// `x - k ln 2` in double-double (`x` itself for `k = 0`).
const fn reduced(x: f64, k: i32) -> Dd {
    if k == 0 {
        return Dd { hi: x, lo: 0.0 };
    }
    let kf = k as f64;
    let hi = two_prod(kf, LN2.hi);
    let lo = two_prod(kf, LN2.lo);
    add(add(Dd { hi: x, lo: 0.0 }, neg(hi)), neg(lo))
}

/// `expm1(r)` in double-double for `|r| <= ln 2 / 2` (a little beyond
/// is fine).
const fn exp_m1_reduced_dd(r: Dd) -> Dd {
    let y = scale(r, -(HALVINGS as i32));
    // y (1/1! + y (1/2! + ... + y / TERMS_DD!))
    let mut acc = INV_FACTORIAL[TERMS_DD];
    let mut n = TERMS_DD - 1;
    while n >= 1 {
        acc = add(INV_FACTORIAL[n], mul(y, acc));
        n -= 1;
    }
    let mut e = mul(y, acc);
    let mut h = 0;
    while h < HALVINGS {
        e = mul(e, add(e, TWO));
        h += 1;
    }
    e
}

/// `expm1(r)` in plain `f64` for `|r| <= ln 2 / 2`.
const fn exp_m1_reduced_f64(r: f64) -> f64 {
    let y = r / (1u32 << HALVINGS) as f64;
    let mut acc = INV_FACTORIAL[TERMS_F64].hi;
    let mut n = TERMS_F64 - 1;
    while n >= 1 {
        acc = INV_FACTORIAL[n].hi + y * acc;
        n -= 1;
    }
    let mut e = y * acc;
    let mut h = 0;
    while h < HALVINGS {
        e *= e + 2.0;
        h += 1;
    }
    e
}

/// Beyond this `exp` overflows (`ln(f64::MAX)` rounded down).
const EXP_OVERFLOW: f64 = 709.782_712_893_384;
/// Below this `exp` rounds to 0 (`ln` of half the least subnormal).
const EXP_UNDERFLOW: f64 = -745.133_219_101_941_1;
/// Below this `expm1` rounds to `-1` (`exp(-40) < 2^-57`).
const EXP_M1_MINUS_ONE: f64 = -40.0;

/// `2^k (1 + m)` rounded to `f64`, for the `k` of an argument inside the
/// range of `exp`.
const fn times_pow2(k: i32, one_plus_m: Dd) -> f64 {
    // split 2^k in two factors so that neither overflows nor underflows
    // before the result does
    if k > 1000 {
        scale(one_plus_m, k - 1000).hi * pow2(1000)
    } else if k < -1000 {
        scale(one_plus_m, k + 1000).hi * pow2(-1000)
    } else {
        scale(one_plus_m, k).hi
    }
}

/// `e^x` in `f64`, correctly rounded (see the [module docs](self)).
pub const fn exp(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x > EXP_OVERFLOW {
        return f64::INFINITY;
    }
    if x < EXP_UNDERFLOW {
        return 0.0;
    }
    let k = nearest_k(x);
    let m = exp_m1_reduced_dd(reduced(x, k));
    times_pow2(k, add(ONE, m))
}

/// `e^x - 1` in `f64`, correctly rounded (see the [module docs](self)):
/// accurate for small `|x|`, where `exp(x) - 1` loses digits.
pub const fn exp_m1(x: f64) -> f64 {
    if x.is_nan() || x == 0.0 {
        return x;
    }
    if x > EXP_OVERFLOW {
        return f64::INFINITY;
    }
    if x < EXP_M1_MINUS_ONE {
        return -1.0;
    }
    let k = nearest_k(x);
    let m = exp_m1_reduced_dd(reduced(x, k));
    if k == 0 {
        return m.hi;
    }
    if k > 1000 {
        // the `- 1` is far below the last bit
        return times_pow2(k, add(ONE, m));
    }
    // 2^k m + (2^k - 1), where 2^k - 1 is exact in double-double
    add(scale(m, k), two_sum(pow2(k), -1.0)).hi
}

/// `e^x` in `f32`: the `f32` nearest to a plain `f64` evaluation (see the
/// [module docs](self)).
pub const fn exp_f32(x: f32) -> f32 {
    let x = x as f64;
    if x.is_nan() {
        return f32::NAN;
    }
    if x > 89.0 {
        return f32::INFINITY;
    }
    if x < -104.0 {
        return 0.0;
    }
    let k = nearest_k(x);
    let r = x - k as f64 * LN2.hi - k as f64 * LN2.lo;
    ((1.0 + exp_m1_reduced_f64(r)) * pow2(k)) as f32
}

/// `e^x - 1` in `f32`: the `f32` nearest to a plain `f64` evaluation
/// (see the [module docs](self)).
pub const fn exp_m1_f32(x: f32) -> f32 {
    if x.is_nan() || x == 0.0 {
        return x;
    }
    let x = x as f64;
    if x > 89.0 {
        return f32::INFINITY;
    }
    if x < -18.0 {
        // exp(-18) < 2^-25: within half an ulp of -1 in f32
        return -1.0;
    }
    let k = nearest_k(x);
    if k == 0 {
        return exp_m1_reduced_f64(x) as f32;
    }
    let r = x - k as f64 * LN2.hi - k as f64 * LN2.lo;
    let p = pow2(k);
    (exp_m1_reduced_f64(r) * p + (p - 1.0)) as f32
}

#[cfg(test)]
mod tests;
