//! `w(x) = x / (|x| + delta)`: a rational sigmoid, cheaper than `tanh`.

use super::SwitchingFunction;
use crate::error::{Result, check};
use crate::real::Real;

/// Rational sigmoid `x / (|x| + delta)`: slope `1/delta` at 0, reaches
/// 0.9 at `|x| = 9 delta`; never exactly `+-1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smooth<T> {
    delta: T,
}

impl<T: Real> Smooth<T> {
    /// `delta > 0`, in the units of `x`.
    pub fn new(delta: T) -> Result<Self> {
        Ok(Self {
            delta: check::positive("delta", delta)?,
        })
    }
}

impl<T: Real> SwitchingFunction<T> for Smooth<T> {
    #[inline(always)]
    fn eval(&self, x: T) -> T {
        let r = x / (x.abs() + self.delta);
        // |x| = inf gives inf/inf = NaN: the limit is sign(x).
        if r.is_nan() && !x.is_nan() {
            x.signum()
        } else {
            r
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn values() {
        let w = Smooth::new(1.0_f64).unwrap();
        assert_eq!(w.eval(1.0), 0.5);
        assert_eq!(w.eval(-3.0), -0.75);
        assert_eq!(w.eval(0.0), 0.0);
        assert_eq!(w.eval(f64::INFINITY), 1.0);
        assert_eq!(
            Smooth::new(0.0_f32),
            Err(crate::Error::NotPositive("delta"))
        );
    }
}
