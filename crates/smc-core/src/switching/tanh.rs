//! `w(x) = tanh(x / Omega)` (Eq. 17; the paper prints "sin", docs/PAPER.md, E4).

use super::SwitchingFunction;
use crate::error::Result;
use crate::real::Real;

/// Hyperbolic-tangent switching `tanh(x / omega)`: slope `1/omega` at 0,
/// within 1 % of `sign(x)` for `|x| > 2.65 omega`. In `f64` the `tanh`
/// is [`crate::math::tanh`]: a polynomial where `|x| < 0.5 omega` (within
/// 2 ulp of the platform's), the platform's elsewhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tanh<T> {
    pub(crate) inv_omega: T,
}

impl<T: Real> Tanh<T> {
    /// `omega > 0` (with `1 / omega` finite): the width of the smooth region, in the units of the
    /// switched variable (for the 2-SMC, units of `s'`). The body is
    /// [`new_const`](Tanh::<f32>::new_const).
    pub fn new(omega: T) -> Result<Self> {
        T::tanh_switching(omega)
    }
    /// The width `omega`.
    pub fn omega(&self) -> T {
        T::one() / self.inv_omega
    }
}

impl<T: Real> SwitchingFunction<T> for Tanh<T> {
    #[inline(always)]
    fn eval(&self, x: T) -> T {
        crate::math::tanh(x * self.inv_omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn values() {
        let w = Tanh::new(2.0_f64).unwrap();
        // tanh(0.5) = 0.46211715726000974
        assert!((w.eval(1.0) - 0.462_117_157_260_009_7).abs() < 1e-15);
        assert_eq!(w.eval(0.0), 0.0);
        assert_eq!(w.eval(1e300), 1.0);
        let w = Tanh::new(2.0_f32).unwrap();
        assert!((w.eval(-1.0) + 0.462_117_16).abs() < 1e-6);
        assert_eq!(Tanh::new(0.0_f64), Err(crate::Error::NotPositive("omega")));
        assert_eq!(Tanh::new(f64::NAN), Err(crate::Error::NonFinite("omega")));
    }
}
