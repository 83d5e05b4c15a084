//! Exponential reaching law `s' = -eps w(s) - q s` (Gao & Hung 1993).

use super::ReachingLaw;
use crate::error::{Result, check};
use crate::real::Real;
use crate::switching::SwitchingFunction;

/// `rate(s) = eps w(s) + q s`: the proportional term `q s` speeds up the
/// approach from far away, so a smaller `eps` (less chattering) suffices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponential<T, W> {
    pub(crate) eps: T,
    pub(crate) q: T,
    w: W,
}

impl<T: Real, W: SwitchingFunction<T>> Exponential<T, W> {
    /// `eps > 0` (units of `s`/s), `q > 0` (1/s), switching function `w`.
    pub fn new(eps: T, q: T, w: W) -> Result<Self> {
        Ok(Self {
            eps: check::positive("eps", eps)?,
            q: check::positive("q", q)?,
            w,
        })
    }
    /// The switching function `w`.
    pub fn switching(&self) -> &W {
        &self.w
    }
    /// The same rates `eps` and `q` with the switching function `v`.
    #[cfg(feature = "serde")]
    pub(crate) fn with_switching<V>(&self, v: V) -> Exponential<T, V> {
        Exponential {
            eps: self.eps,
            q: self.q,
            w: v,
        }
    }
}

impl<T: Real, W: SwitchingFunction<T>> ReachingLaw<T> for Exponential<T, W> {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        self.eps * self.w.eval(s) + self.q * s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::switching::Sign;
    #[test]
    fn values() {
        let r = Exponential::new(2.0_f64, 10.0, Sign).unwrap();
        assert_eq!(r.rate(0.5), 7.0);
        assert_eq!(r.rate(-0.5), -7.0);
        assert_eq!(
            Exponential::new(1.0_f32, -1.0, Sign),
            Err(crate::Error::NotPositive("q"))
        );
    }
}
