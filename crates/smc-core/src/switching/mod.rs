//! Switching functions `w(x)`: the discontinuous `sign` and its continuous
//! approximations, which trade a thin boundary layer for less chattering.
//!
//! Every implementation is odd, maps into `[-1, 1]`, and maps 0 to 0. To add
//! one, create a file here with a `Copy` struct implementing
//! [`SwitchingFunction`].

use crate::real::Real;

#[cfg(feature = "formula")]
pub mod formula;
pub mod saturation;
pub mod sign;
pub mod smooth;
pub mod tanh;

#[cfg(feature = "formula")]
pub use formula::FormulaSwitching;
pub use saturation::Saturation;
pub use sign::Sign;
pub use smooth::Smooth;
pub use tanh::Tanh;

/// A switching function `w: R -> [-1, 1]`.
pub trait SwitchingFunction<T: Real> {
    /// `w(x)`. For finite `x` the result is finite and in `[-1, 1]`.
    fn eval(&self, x: T) -> T;
}

impl<T: Real, W: SwitchingFunction<T> + ?Sized> SwitchingFunction<T> for &W {
    #[inline(always)]
    fn eval(&self, x: T) -> T {
        (**self).eval(x)
    }
}
