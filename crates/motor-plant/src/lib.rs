#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod batch;
pub mod controllers;
pub mod disturbance;
pub mod error;
pub mod identification;
pub mod mcap_log;
pub mod metrics;
pub mod paper;
pub mod plant;
pub mod reference;
pub mod rk4;
pub mod rng;
pub mod sensor;
pub mod sim;
pub mod uncertainty;

pub use controllers::{AnyController, ControllerSetup, ControllerSpec};
pub use error::ParamError;
pub use identification::{
    Excitation, FitQuality, IdentError, Identified, StepFit, identify, identify_step,
};
pub use plant::{DriveParams, DrivePlant, FopdtPlant, NominalPlant, Plant, PlantOutput};
pub use sim::{
    ModelSpec, PlantSpec, Run, Sample, Scenario, SimError, simulate, simulate_into, simulate_plant,
    simulate_plant_into,
};
