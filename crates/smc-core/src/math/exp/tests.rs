use super::*;

mod reference;

use crate::math::ulps;

/// A function under test, with its name for the failure messages.
type Named<F> = (&'static str, fn(F) -> F);

/// Each row `(x, exp(x), exp(x) - 1)` of `table`, as bits, is what the
/// pair `funcs` (named, `exp` then `exp_m1`) gives to the bit.
fn assert_correctly_rounded<B, F>(
    table: &[(B, B, B)],
    from_bits: fn(B) -> F,
    to_bits: fn(F) -> B,
    funcs: [Named<F>; 2],
) where
    B: Copy + PartialEq + core::fmt::Debug,
    F: Copy + core::fmt::LowerExp,
{
    let [(exp_name, exp), (exp_m1_name, exp_m1)] = funcs;
    for &(x, e, em1) in table {
        let x = from_bits(x);
        assert_eq!(to_bits(exp(x)), e, "{exp_name}({x:e})");
        assert_eq!(to_bits(exp_m1(x)), em1, "{exp_m1_name}({x:e})");
    }
}

#[test]
fn f64_is_correctly_rounded_against_the_decimal_reference() {
    assert_correctly_rounded(
        reference::F64,
        f64::from_bits,
        f64::to_bits,
        [("exp", exp), ("exp_m1", exp_m1)],
    );
    assert!(reference::F64.len() > 500);
}

#[test]
fn f32_is_correctly_rounded_against_the_decimal_reference() {
    assert_correctly_rounded(
        reference::F32,
        f32::from_bits,
        f32::to_bits,
        [("exp_f32", exp_f32), ("exp_m1_f32", exp_m1_f32)],
    );
}

/// Within one ulp of the platform's functions over a wide sweep (they
/// are not correctly rounded everywhere, so equality is not expected).
#[test]
fn within_one_ulp_of_the_platform() {
    let mut x: f64 = -745.0;
    let mut equal = 0u32;
    let mut n = 0u32;
    while x < 709.0 {
        let (e, want) = (exp(x), x.exp());
        assert!(ulps(e, want) <= 1, "exp({x}): {e:e} vs {want:e}");
        let (m, want) = (exp_m1(x), x.exp_m1());
        assert!(ulps(m, want) <= 1, "exp_m1({x}): {m:e} vs {want:e}");
        equal += u32::from(m == want);
        n += 1;
        x += 0.013_7;
    }
    // and the same on the small decays a sample period gives
    let mut t = 1e-10_f64;
    while t < 3.0 {
        for x in [-t, t] {
            assert!(ulps(exp(x), x.exp()) <= 1, "exp({x})");
            assert!(ulps(exp_m1(x), x.exp_m1()) <= 1, "exp_m1({x})");
        }
        t *= 1.001;
    }
    assert!(f64::from(equal) > 0.9 * f64::from(n));
}

/// The `f32` functions round the correctly rounded `f64` result, but for
/// the rare argument near a midpoint.
#[test]
fn f32_is_the_nearest_of_the_f64_result() {
    let mut x = -17.9_f32;
    let (mut n, mut differ) = (0u32, 0u32);
    while x < 88.0 {
        let x64 = f64::from(x);
        differ += u32::from(exp_f32(x) != exp(x64) as f32);
        differ += u32::from(exp_m1_f32(x) != exp_m1(x64) as f32);
        n += 2;
        x += 0.000_913;
    }
    assert!(differ <= n / 100_000, "{differ} of {n}");
    let mut t = 1e-9_f32;
    while t < 2.0 {
        for x in [-t, t] {
            assert_eq!(exp_m1_f32(x), exp_m1(f64::from(x)) as f32, "{x:e}");
            assert_eq!(exp_f32(x), exp(f64::from(x)) as f32, "{x:e}");
        }
        t *= 1.003;
    }
}

#[test]
fn special_values() {
    for (f, at_zero) in [(exp as fn(f64) -> f64, 1.0), (exp_m1, 0.0)] {
        assert_eq!(f(0.0), at_zero);
        assert!(f(f64::NAN).is_nan());
        assert_eq!(f(f64::INFINITY), f64::INFINITY);
        assert_eq!(f(710.0), f64::INFINITY);
    }
    assert_eq!(exp_m1(-0.0).to_bits(), (-0.0_f64).to_bits());
    assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    assert_eq!(exp(-746.0), 0.0);
    assert_eq!(exp_m1(f64::NEG_INFINITY), -1.0);
    assert_eq!(exp_m1(-41.0), -1.0);
    assert_eq!(exp(709.7), 709.7_f64.exp());
    assert!(exp(-745.0) > 0.0);
    assert_eq!(exp_f32(0.0), 1.0);
    assert_eq!(exp_m1_f32(0.0), 0.0);
    assert_eq!(exp_m1_f32(-0.0).to_bits(), (-0.0_f32).to_bits());
    assert!(exp_f32(f32::NAN).is_nan() && exp_m1_f32(f32::NAN).is_nan());
    assert_eq!(exp_f32(90.0), f32::INFINITY);
    assert_eq!(exp_f32(-105.0), 0.0);
    assert_eq!(exp_m1_f32(-19.0), -1.0);
    assert_eq!(exp_m1_f32(f32::NEG_INFINITY), -1.0);
}

/// The compiler's evaluation is the run-time one, bit for bit.
#[test]
fn const_evaluation_is_the_run_time_one() {
    const AT: [f64; 4] = [-0.016, -0.032, -1e-3, 3.7];
    const E: [f64; 4] = [exp(AT[0]), exp(AT[1]), exp(AT[2]), exp(AT[3])];
    const M: [f64; 4] = [exp_m1(AT[0]), exp_m1(AT[1]), exp_m1(AT[2]), exp_m1(AT[3])];
    const M32: f32 = exp_m1_f32(-0.016);
    for i in 0..4 {
        let x = core::hint::black_box(AT[i]);
        assert_eq!(E[i].to_bits(), exp(x).to_bits());
        assert_eq!(M[i].to_bits(), exp_m1(x).to_bits());
    }
    assert_eq!(
        M32.to_bits(),
        exp_m1_f32(core::hint::black_box(-0.016)).to_bits()
    );
}
