//! Double-power reaching law
//! `s' = -k1 |s|^alpha1 sign(s) - k2 |s|^alpha2 sign(s)`.

use super::ReachingLaw;
use crate::error::{Error, Result, check};
use crate::real::{Real, signed_pow};

/// `rate(s) = k1 |s|^alpha1 sign(s) + k2 |s|^alpha2 sign(s)` with
/// `alpha1 > 1` (dominates far from the surface: faster than exponential)
/// and `0 < alpha2 < 1` (dominates near it: finite-time reaching, like the
/// power-rate law).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoublePower<T> {
    pub(crate) k1: T,
    pub(crate) alpha1: T,
    pub(crate) k2: T,
    pub(crate) alpha2: T,
}

impl<T: Real> DoublePower<T> {
    /// `k1, k2 > 0`, `alpha1 > 1`, `alpha2` in `(0, 1)`.
    pub fn new(k1: T, alpha1: T, k2: T, alpha2: T) -> Result<Self> {
        let alpha1 = check::finite("alpha1", alpha1)?;
        if alpha1 <= T::one() {
            return Err(Error::OutOfRange {
                name: "alpha1",
                range: "(1, inf)",
            });
        }
        Ok(Self {
            k1: check::positive("k1", k1)?,
            alpha1,
            k2: check::positive("k2", k2)?,
            alpha2: check::open_interval("alpha2", alpha2, T::zero(), T::one(), "(0, 1)")?,
        })
    }
}

impl<T: Real> ReachingLaw<T> for DoublePower<T> {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        self.k1 * signed_pow(s, self.alpha1) + self.k2 * signed_pow(s, self.alpha2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn values() {
        let r = DoublePower::new(1.0_f64, 2.0, 3.0, 0.5).unwrap();
        // 1*4^2 + 3*4^0.5 = 22
        assert_eq!(r.rate(4.0), 22.0);
        assert_eq!(r.rate(-4.0), -22.0);
        assert_eq!(r.rate(0.0), 0.0);
        assert_eq!(
            DoublePower::new(1.0_f64, 1.0, 1.0, 0.5),
            Err(Error::OutOfRange {
                name: "alpha1",
                range: "(1, inf)"
            })
        );
        assert_eq!(
            DoublePower::new(1.0_f32, 2.0, 1.0, 1.0),
            Err(Error::OutOfRange {
                name: "alpha2",
                range: "(0, 1)"
            })
        );
    }
}
