//! Controllers as plain data: the specifications of `smc-core`
//! ([`smc_core::spec`], its `serde` feature), re-exported here where they
//! were first defined, so `motor_plant::controllers::ControllerSpec` keeps
//! working. The plant crate only adds [`SensorSpec`](crate::sensor::SensorSpec)'s
//! side of [`ControllerSetup::check_sensor`].

pub use smc_core::spec::*;
