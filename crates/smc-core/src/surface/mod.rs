//! Sliding surfaces: where `s` comes from.

pub mod linear;
pub mod pid;
