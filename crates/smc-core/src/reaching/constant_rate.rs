//! Constant-rate reaching law `s' = -eps w(s)` (Gao & Hung 1993).

use super::ReachingLaw;
use crate::error::{Result, check};
use crate::real::Real;
use crate::switching::SwitchingFunction;

/// `rate(s) = eps w(s)`: reaches `s = 0` from `s0` in `|s0| / eps` with
/// `w = sign`. Simple, but switches with the full amplitude `eps` at the
/// surface (chattering).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantRate<T, W> {
    pub(crate) eps: T,
    w: W,
}

impl<T: Real, W: SwitchingFunction<T>> ConstantRate<T, W> {
    /// `eps > 0` (units of `s` per second) and the switching function `w`.
    pub fn new(eps: T, w: W) -> Result<Self> {
        Ok(Self {
            eps: check::positive("eps", eps)?,
            w,
        })
    }
    /// The switching function `w`.
    pub fn switching(&self) -> &W {
        &self.w
    }
    /// The same rate `eps` with the switching function `v`.
    #[cfg(feature = "serde")]
    pub(crate) fn with_switching<V>(&self, v: V) -> ConstantRate<T, V> {
        ConstantRate {
            eps: self.eps,
            w: v,
        }
    }
}

impl<T: Real, W: SwitchingFunction<T>> ReachingLaw<T> for ConstantRate<T, W> {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        self.eps * self.w.eval(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::switching::{Saturation, Sign};
    #[test]
    fn values() {
        let r = ConstantRate::new(3.0_f64, Sign).unwrap();
        assert_eq!(r.rate(0.1), 3.0);
        assert_eq!(r.rate(-5.0), -3.0);
        assert_eq!(r.rate(0.0), 0.0);
        let r = ConstantRate::new(2.0_f32, Saturation::new(0.5).unwrap()).unwrap();
        assert_eq!(r.rate(0.25), 1.0);
        assert_eq!(
            ConstantRate::new(0.0_f64, Sign),
            Err(crate::Error::NotPositive("eps"))
        );
    }
}
