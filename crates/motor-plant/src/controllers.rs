//! Controllers as plain data: the specifications of `smc-core`
//! ([`smc_core::spec`], its `serde` feature), re-exported here beside the
//! plants and scenarios they run with, so that one `use motor_plant::...`
//! path serves a simulation. The plant crate only adds [`SensorSpec`](crate::sensor::SensorSpec)'s
//! side of [`ControllerSetup::check_sensor`].

pub use smc_core::spec::*;
