#![doc = include_str!("../README.md")]
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod controller;
pub mod derivative;
pub mod error;
pub mod gains;
pub mod model;
pub mod reaching;
pub mod real;
pub mod surface;
pub mod switching;
pub mod tuning;

pub use controller::{Controller, Measurement, Output, Reference, Status};
pub use error::{Error, Result};
pub use model::{Fopdt, NominalModel, RPM_PER_UNIT};
pub use real::Real;
