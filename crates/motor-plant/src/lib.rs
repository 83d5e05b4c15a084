#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod error;
pub mod identification;
pub mod plant;
pub mod rk4;
pub mod rng;

pub use error::ParamError;
pub use identification::{IdentError, Identified, identify_step};
pub use plant::{DriveParams, DrivePlant, FopdtPlant, NominalPlant, Plant, PlantOutput};
