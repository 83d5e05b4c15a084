//! Set-point shaping as data: the limits of a [`Shaper`] that a
//! [`ControllerSetup`](super::ControllerSetup) puts between its set point
//! and its controller (see [`crate::setpoint`]).

use serde::{Deserialize, Serialize};

use crate::Design;
use crate::error::Error;
use crate::setpoint::Shaper;

/// The rate and acceleration limits of the set-point shaper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaperSpec {
    /// Rate limit of the reference, krpm/s (> 0).
    pub v_max: f64,
    /// Acceleration limit of the reference, krpm/s^2 (> 0).
    pub a_max: f64,
}

impl ShaperSpec {
    /// The limits [`Shaper::designed`] derives from `design` for set
    /// points up to `r_max` (krpm); the error names `r_max` when the
    /// command has nothing left for a rate at that speed.
    pub fn designed(design: &Design<f64>, r_max: f64) -> Result<Self, Error> {
        let s = Shaper::designed(design, r_max)?;
        Ok(Self {
            v_max: s.v_max(),
            a_max: s.a_max(),
        })
    }

    /// The shaper at the sample period `dt` (s); the error names `v_max`,
    /// `a_max` or `dt`.
    pub fn build(&self, dt: f64) -> Result<Shaper<f64>, Error> {
        self.build_as(dt)
    }

    /// [`build`](Self::build) in the precision `T` (each number rounded to
    /// the nearest `T`).
    pub fn build_as<T: crate::Real>(&self, dt: f64) -> Result<Shaper<T>, Error> {
        Shaper::new(T::c(self.v_max), T::c(self.a_max), T::c(dt))
    }
}
