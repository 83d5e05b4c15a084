//! Derivative estimation for speed-only measurement.

pub mod filtered;
pub mod levant;
