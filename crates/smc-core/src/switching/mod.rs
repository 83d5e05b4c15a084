//! Switching functions `w(x)`: sign and its continuous approximations.

pub mod saturation;
pub mod sign;
pub mod smooth;
pub mod tanh;
