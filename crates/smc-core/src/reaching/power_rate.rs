//! Power-rate reaching law `s' = -k |s|^alpha sign(s)` (Eq. 21).

use super::ReachingLaw;
use crate::error::{Result, check};
use crate::real::{Real, signed_pow};

/// `rate(s) = k |s|^alpha sign(s)`, `k > 0`, `0 < alpha < 1` (Eq. 21, after
/// Gao & Hung 1993): fast far from the surface, slowing near it, and
/// continuous at `s = 0` (no switching term, hence little chattering).
/// Alone it reaches `s = 0` from `s0` in the finite time
/// `|s0|^(1-alpha) / (k (1-alpha))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerRate<T> {
    k: T,
    alpha: T,
}

impl<T: Real> PowerRate<T> {
    /// `k > 0` (units of `s^(1-alpha)`/s) and `alpha` in `(0, 1)`.
    pub fn new(k: T, alpha: T) -> Result<Self> {
        Ok(Self {
            k: check::positive("k", k)?,
            alpha: check::open_interval("alpha", alpha, T::zero(), T::one(), "(0, 1)")?,
        })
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
        self.k * signed_pow(s, self.alpha)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
