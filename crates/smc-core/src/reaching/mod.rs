//! Reaching laws: the desired `s' = -rate(s)`.

pub mod constant_rate;
pub mod double_power;
pub mod exponential;
pub mod power_rate;
