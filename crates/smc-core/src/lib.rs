#![doc = include_str!("../README.md")]
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod const_build;
pub mod controller;
pub mod derivative;
pub mod design;
pub mod error;
#[cfg(feature = "formula")]
pub mod formula;
pub mod gains;
pub mod math;
pub mod model;
pub mod observer;
pub mod reaching;
pub mod real;
pub mod setpoint;
#[cfg(feature = "serde")]
pub mod spec;
pub mod speed_loop;
pub mod surface;
pub mod switching;
pub mod tuning;

pub use controller::pid::{DerivativeOn, Pid, PidConfig};
pub use controller::{
    Controller, DEFAULT_FAULT_HOLD_STEPS, Eker2Smc, FaultPolicy, Measurement, Narrowed, Output,
    Prrl2Smc, Prrl2SmcImplicit, Prrl2SmcSqrt, Reference, SecondOrderConfig, Smc, SmcConfig, Status,
    SuperTwisting, SuperTwistingConfig,
};
pub use derivative::{DerivativeEstimator, FilteredDifference, Levant, WithEstimator};
pub use design::{
    Bandwidth, Design, DesignSpec, RelativeUncertainty, Requirements, dmax_from_uncertainty,
    fopdt_of,
};
pub use error::{Error, Result};
pub use gains::GainReport;
pub use model::{Fopdt, NominalModel, RPM_PER_UNIT, rpm_to_units, units_to_rpm};
pub use observer::{
    Encoder, EncoderObserver, Estimate, ModelObserver, Observed, SensorFault, Supervised,
    Supervisor, TrackingObserver,
};
pub use real::Real;
pub use setpoint::{Shaped, Shaper};
pub use speed_loop::{SpeedLoop, Tick};
// The names a firmware snippet (`smc.Design.to_rust()`, the examples) uses,
// so that `use smc_core::*;` or one `use smc_core::{..}` line is enough.
pub use controller::second_order::{
    EquivalentForm, EquivalentTerm, MeasuredRate, ReachingTerm, SecondOrderSmc,
};
pub use reaching::{
    ConstantRate, Discretisation, Discretised, DoublePower, Exponential, Implicit, ImplicitRate,
    PowerRate, ReachingLaw, SqrtRate,
};
pub use switching::{Saturation, Sign, Smooth, SwitchingFunction, Tanh};
#[cfg(feature = "formula")]
pub use {reaching::FormulaRate, switching::FormulaSwitching};
