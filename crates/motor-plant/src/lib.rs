#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

/// Checks fields with the rules of [`smc_core::error::check`], each under
/// the name `"<prefix>.<field>"`, returning early with the first error:
/// `check_fields!("reference"; finite at, positive period)` checks the
/// bindings `at` and `period`, `check_fields!("plant", self; positive la)`
/// the field `self.la`.
macro_rules! check_fields {
    ($prefix:literal; $($rule:ident $field:ident),+ $(,)?) => {
        $( smc_core::error::check::$rule(concat!($prefix, ".", stringify!($field)), $field)?; )+
    };
    ($prefix:literal, $owner:ident; $($rule:ident $field:ident),+ $(,)?) => {
        $( smc_core::error::check::$rule(concat!($prefix, ".", stringify!($field)), $owner.$field)?; )+
    };
}

pub mod batch;
pub mod controllers;
pub mod cpu;
pub mod disturbance;
pub mod export;
pub mod identification;
pub mod mcap_log;
pub mod metrics;
pub mod paper;
pub mod plant;
pub mod reference;
pub mod rk4;
pub mod rng;
pub mod scenario;
pub mod sensor;
pub mod sim;
pub mod uncertainty;

pub use controllers::{AnyController, ControllerSetup, ControllerSpec};
pub use identification::{
    Excitation, FitQuality, IdentError, IdentNotes, IdentOptions, Identified, StepFit, identify,
    identify_step, identify_with,
};
pub use plant::{DriveParams, DrivePlant, FopdtPlant, NominalPlant, Plant, PlantOutput};
pub use sim::{
    ModelSpec, PlantSpec, Record, Run, Sample, Scenario, SimError, simulate, simulate_any_into,
    simulate_built_into, simulate_into, simulate_plant, simulate_plant_into,
};
/// The parameter error of every check of this crate: smc-core's
/// [`smc_core::Error`], named for the scenario's parameters it reports.
pub use smc_core::Error as ParamError;
