//! Switching functions `w` as data: one entry per member of
//! [`crate::switching`].

use crate::switching::{Saturation, Sign, Smooth, SwitchingFunction, Tanh};

family! {
    /// A switching function `w`.
    pub enum SwitchingSpec;
    /// A built switching function.
    pub enum AnySwitching: SwitchingFunction;
    build();
    dispatch {
        #[inline(always)]
        ref fn eval(x: f64) -> f64;
    }

    /// `sign(x)`.
    Sign => Sign = Sign, example Self::Sign;
    /// `tanh(x / omega)`.
    Tanh {
        /// Width, units of the switched variable.
        omega: f64,
    } => Tanh<f64> = Tanh::new(omega)?, example Self::Tanh { omega: 0.5 };
    /// `sat(x / phi)`.
    Saturation {
        /// Boundary-layer half-width.
        phi: f64,
    } => Saturation<f64> = Saturation::new(phi)?, example Self::Saturation { phi: 0.1 };
    /// `x / (|x| + delta)`.
    Smooth {
        /// Width.
        delta: f64,
    } => Smooth<f64> = Smooth::new(delta)?, example Self::Smooth { delta: 0.2 };
}
