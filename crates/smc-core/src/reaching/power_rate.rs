//! Power-rate reaching law `s' = -k |s|^alpha sign(s)` (Eq. 21).

use super::ReachingLaw;
use crate::error::Result;
use crate::real::{Real, sign, signed_pow, sqrt};

/// `rate(s) = k |s|^alpha sign(s)`, `k > 0`, `0 < alpha < 1` (Eq. 21, after
/// Gao & Hung 1993): fast far from the surface, slowing near it, and
/// continuous at `s = 0` (no switching term, hence little chattering).
/// Alone it reaches `s = 0` from `s0` in the finite time
/// `|s0|^(1-alpha) / (k (1-alpha))`.
///
/// `alpha = 1/2` (the designed default) is evaluated as `sqrt(|s|)`, not
/// `powf(|s|, 0.5)`: the same number to the last bit or within one ulp
/// (a square root is correctly rounded, `powf` nearly so), at a fraction
/// of the cost, and on a Cortex-M4F without the 1.4 KB software `powf`.
/// The choice is made once, at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerRate<T> {
    pub(crate) k: T,
    pub(crate) alpha: T,
    /// `alpha == 1/2`: the rate takes a square root.
    pub(crate) half: bool,
}

impl<T: Real> PowerRate<T> {
    /// `k > 0` (units of `s^(1-alpha)`/s) and `alpha` in `(0, 1)`, checked
    /// in that order. The body is
    /// [`new_const`](PowerRate::<f32>::new_const).
    pub fn new(k: T, alpha: T) -> Result<Self> {
        T::power_rate(k, alpha)
    }
    /// The gain `k`.
    pub fn k(&self) -> T {
        self.k
    }
    /// The exponent `alpha`.
    pub fn alpha(&self) -> T {
        self.alpha
    }
    /// Finite reaching time of `s' = -rate(s)` from `s0`, s.
    pub fn reaching_time(&self, s0: T) -> T {
        let one_minus = T::one() - self.alpha;
        s0.abs().powf(one_minus) / (self.k * one_minus)
    }
}

impl<T: Real> ReachingLaw<T> for PowerRate<T> {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        if self.half {
            self.k * (sign(s) * sqrt(s.abs()))
        } else {
            self.k * signed_pow(s, self.alpha)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    /// The square root of `alpha = 1/2` agrees with the general power to
    /// within one ulp of the result, over many decades and both signs,
    /// and keeps `rate(0) = 0` and the sign.
    fn half_is_the_power<T: Real>(ulp: f64) {
        let half = PowerRate::new(T::c(3.0), T::c(0.5)).unwrap();
        for e in -300..300 {
            for m in [1.0, 1.37, 2.9, 7.77] {
                let x = m * 10f64.powi(e / 10);
                for s in [x, -x] {
                    let s = T::c(s);
                    if !s.is_finite() || s == T::zero() {
                        continue;
                    }
                    let got = half.rate(s).to_f64_lossless();
                    let want = (T::c(3.0) * signed_pow(s, T::c(0.5))).to_f64_lossless();
                    assert!(
                        (got - want).abs() <= ulp * want.abs(),
                        "s {s:?}: {got} vs {want}"
                    );
                }
            }
        }
        assert_eq!(half.rate(T::zero()), T::zero());
        assert!(half.rate(T::c(-4.0)) < T::zero());
    }

    #[test]
    fn alpha_half_takes_a_square_root() {
        half_is_the_power::<f32>(2.0 * f64::from(f32::EPSILON));
        half_is_the_power::<f64>(2.0 * f64::EPSILON);
        assert!(PowerRate::new(1.0_f64, 0.5).unwrap().half);
        assert!(!PowerRate::new(1.0_f64, 0.5000001).unwrap().half);
    }

    #[test]
    fn values() {
        let r = PowerRate::new(2.0_f64, 0.5).unwrap();
        assert_eq!(r.rate(4.0), 4.0);
        assert_eq!(r.rate(-9.0), -6.0);
        assert_eq!(r.rate(0.0), 0.0);
        // 0.25^0.5 / (2 * 0.5) = 0.5
        assert!((r.reaching_time(0.25) - 0.5).abs() < 1e-15);
        let r = PowerRate::new(1.5_f32, 0.25).unwrap();
        assert!((r.rate(16.0) - 3.0).abs() < 1e-6);
        for a in [0.0, 1.0, -0.5, 2.0] {
            assert_eq!(
                PowerRate::new(1.0_f64, a),
                Err(crate::Error::OutOfRange {
                    name: "alpha",
                    range: "(0, 1)"
                })
            );
        }
        assert_eq!(
            PowerRate::new(0.0_f64, 0.5),
            Err(crate::Error::NotPositive("k"))
        );
    }
}
