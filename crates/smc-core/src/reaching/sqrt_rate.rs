//! The power rate law at `alpha = 1/2`, as a type of its own:
//! `s' = -k |s|^(1/2) sign(s)`.

use super::ReachingLaw;
use crate::error::Result;
use crate::real::{Real, sign, sqrt};

/// `rate(s) = k sqrt(|s|) sign(s)`, `k > 0`: [`PowerRate`](super::PowerRate)
/// with its exponent fixed at the designed `alpha = 1/2` (Gao and Hung's
/// usual choice). The same numbers as `PowerRate::new(k, 0.5)` to the last
/// bit (both take the square root), but the exponent is part of the type,
/// so no general power is compiled into a step that uses it: on a
/// Cortex-M4F the PRRL 2-SMC built on it ([`Prrl2SmcSqrt`](crate::controller::Prrl2SmcSqrt))
/// leaves out the 1.4 KB software `powf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SqrtRate<T> {
    pub(crate) k: T,
}

impl<T: Real> SqrtRate<T> {
    /// `k > 0` (units of `s^(1/2)`/s). Error naming `k`. The body is
    /// [`new_const`](SqrtRate::<f32>::new_const).
    pub fn new(k: T) -> Result<Self> {
        T::sqrt_rate(k)
    }
    /// The gain `k`.
    pub fn k(&self) -> T {
        self.k
    }
}

impl<T: Real> ReachingLaw<T> for SqrtRate<T> {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        self.k * (sign(s) * sqrt(s.abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reaching::PowerRate;

    /// Bit for bit the general law at `alpha = 1/2`.
    fn same_as_power_rate<T: Real>() {
        let a = SqrtRate::new(T::c(20.0)).unwrap();
        let b = PowerRate::new(T::c(20.0), T::c(0.5)).unwrap();
        for e in -40..40 {
            for m in [1.0, 1.3, 7.9] {
                for sgn in [1.0, -1.0] {
                    let s = T::c(sgn * m * 10f64.powi(e));
                    assert_eq!(a.rate(s), b.rate(s), "{s:?}");
                }
            }
        }
        assert_eq!(a.rate(T::zero()), T::zero());
        assert_eq!(
            SqrtRate::new(T::zero()),
            Err(crate::Error::NotPositive("k"))
        );
    }

    #[test]
    fn equals_the_power_rate_at_one_half() {
        same_as_power_rate::<f32>();
        same_as_power_rate::<f64>();
    }
}
