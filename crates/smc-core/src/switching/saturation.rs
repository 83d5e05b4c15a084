//! `w(x) = sat(x / phi)`: the boundary-layer approximation of `sign`.

use super::SwitchingFunction;
use crate::error::{Result, check};
use crate::real::{Real, clamp_sym};

/// Saturation `clamp(x / phi, -1, 1)`: linear inside the boundary layer
/// `|x| < phi`, equal to `sign(x)` outside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation<T> {
    inv_phi: T,
}

impl<T: Real> Saturation<T> {
    /// `phi > 0`: the boundary-layer half-width, in the units of `x`.
    pub fn new(phi: T) -> Result<Self> {
        Ok(Self {
            inv_phi: check::reciprocal("phi", phi)?,
        })
    }
    /// The reciprocal of the half-width, `1 / phi`.
    pub fn inv_phi(&self) -> T {
        self.inv_phi
    }
}

impl<T: Real> SwitchingFunction<T> for Saturation<T> {
    #[inline(always)]
    fn eval(&self, x: T) -> T {
        clamp_sym(x * self.inv_phi, T::one())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn values() {
        let w = Saturation::new(0.5_f64).unwrap();
        assert_eq!(w.eval(0.25), 0.5);
        assert_eq!(w.eval(-0.25), -0.5);
        assert_eq!(w.eval(0.75), 1.0);
        assert_eq!(w.eval(-7.0), -1.0);
        assert_eq!(
            Saturation::new(-1.0_f32),
            Err(crate::Error::NotPositive("phi"))
        );
    }
}
