//! The cube root as a `const fn`, for the supervisor's detection time
//! (`crate::observer::Limits`), computed by the same code in a `static`
//! and at run time.

/// The cube root of `x` in `f64` as a `const fn`: a first guess from the
/// exponent's bits, refined by Newton's method to within one ulp of the
/// true value (tested against the platform's `cbrt`). Exact at 0 and for
/// the infinities; NaN for NaN; odd.
pub const fn cbrt(x: f64) -> f64 {
    if x.is_nan() || x == 0.0 || x.is_infinite() {
        return x;
    }
    let (a, neg) = if x < 0.0 { (-x, true) } else { (x, false) };
    // scale a subnormal into the normal range first (2^54, undone by 2^18)
    let (a, undo) = if a < f64::MIN_POSITIVE {
        (a * 18_014_398_509_481_984.0, 1.0 / 262_144.0)
    } else {
        (a, 1.0)
    };
    // a third of the exponent, with the bias kept: within 10 % of the root
    let mut y = f64::from_bits(a.to_bits() / 3 + 0x2A9F_7893_782D_A1CE);
    let mut i = 0;
    while i < 6 {
        y -= (y * y * y - a) / (3.0 * y * y);
        i += 1;
    }
    let y = y * undo;
    if neg { -y } else { y }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::ulps;
    #[test]
    fn cbrt_within_one_ulp_of_the_platform() {
        let mut x = 1e-310_f64;
        while x < 1e300 {
            for v in [x, -x] {
                let (got, want) = (cbrt(v), v.cbrt());
                assert!(ulps(got, want) <= 1, "cbrt({v:e}): {got:e} vs {want:e}");
            }
            x *= 1.013_7;
        }
        for v in [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            8.0,
            27.0,
            -64.0,
        ] {
            assert_eq!(cbrt(v).to_bits(), v.cbrt().to_bits(), "{v}");
        }
        assert!(cbrt(f64::NAN).is_nan());
        const C: f64 = cbrt(81.0 / 3.7);
        assert_eq!(
            C.to_bits(),
            cbrt(core::hint::black_box(81.0 / 3.7)).to_bits()
        );
    }
}
