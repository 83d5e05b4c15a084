//! `w(x) = sign(x)`, the ideal relay (Eq. 15).

use super::SwitchingFunction;
use crate::real::{Real, sign};

/// The ideal relay `sign(x)`, with `sign(0) = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Sign;

impl<T: Real> SwitchingFunction<T> for Sign {
    #[inline(always)]
    fn eval(&self, x: T) -> T {
        sign(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn values() {
        assert_eq!(Sign.eval(3.0_f64), 1.0);
        assert_eq!(Sign.eval(-1e-30_f32), -1.0);
        assert_eq!(Sign.eval(0.0_f64), 0.0);
    }
}
