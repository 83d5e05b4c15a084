#![doc = include_str!("../README.md")]
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod controller;
pub mod derivative;
pub mod design;
pub mod error;
pub mod gains;
pub mod model;
pub mod observer;
pub mod reaching;
pub mod real;
pub mod surface;
pub mod switching;
pub mod tuning;

pub use controller::pid::{DerivativeOn, Pid, PidConfig};
pub use controller::{
    Controller, Eker2Smc, Measurement, Output, Prrl2Smc, Reference, SecondOrderConfig, Smc,
    SmcConfig, Status, SuperTwisting, SuperTwistingConfig,
};
pub use derivative::{DerivativeEstimator, FilteredDifference, Levant, WithEstimator};
pub use design::{
    Bandwidth, Design, DesignSpec, RelativeUncertainty, Requirements, dmax_from_uncertainty,
    fopdt_of,
};
pub use error::{Error, Result};
pub use gains::GainReport;
pub use model::{Fopdt, NominalModel, RPM_PER_UNIT};
pub use observer::{Encoder, EncoderObserver, Estimate, ModelObserver, Observed, TrackingObserver};
pub use real::Real;
// The names a firmware snippet exported by `smc.Design.to_rust()` uses.
pub use controller::second_order::EquivalentForm;
pub use switching::{Saturation, Tanh};
