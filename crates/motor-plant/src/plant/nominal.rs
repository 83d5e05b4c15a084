//! The nominal second-order plant of the paper (Eq. 1-4, 31), with
//! parameter deviations and an additive disturbance.
//!
//! ```text
//! y'' = -(An + dA) y' - (Bn + dB) y + (Cn + dC) u + D(t)
//! ```
//!
//! `y` is the speed in krpm (model units), `u` the armature voltage in V,
//! `D` in krpm/s^2. Following erratum E13 (docs/PAPER.md), `dA` multiplies the speed
//! derivative and `dB` the speed (Eq. 3; Eq. 33 prints them swapped).

use nalgebra::{SVector, Vector2};
use serde::{Deserialize, Serialize};
use smc_core::{NominalModel, RPM_PER_UNIT};

use super::{Plant, PlantOutput};
use crate::ParamError;
use smc_core::error::check;

/// Deviations of the true plant from the nominal model (docs/PAPER.md, E13).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Deviations {
    /// `dA`, added to `An`, 1/s (multiplies `y'`).
    pub da: f64,
    /// `dB`, added to `Bn`, 1/s^2 (multiplies `y`).
    pub db: f64,
    /// `dC`, added to `Cn`, krpm/(V s^2) (multiplies `u`).
    pub dc: f64,
}

impl Deviations {
    /// Checks that every deviation is finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::finite("uncertainty.da", self.da)?;
        check::finite("uncertainty.db", self.db)?;
        check::finite("uncertainty.dc", self.dc)?;
        Ok(())
    }
}

/// The nominal model with deviations: the true plant the controller sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalPlant {
    /// `An + dA`, 1/s.
    a: f64,
    /// `Bn + dB`, 1/s^2.
    b: f64,
    /// `Cn + dC`, krpm/(V s^2).
    c: f64,
}

impl NominalPlant {
    /// The plant `model` exactly (no deviation).
    pub fn new(model: &NominalModel<f64>) -> Self {
        Self {
            a: model.an,
            b: model.bn,
            c: model.cn,
        }
    }

    /// The plant `model` perturbed by `dev`. The perturbed input gain
    /// `Cn + dC` must stay positive and `An + dA`, `Bn + dB` non-negative.
    pub fn with_deviations(
        model: &NominalModel<f64>,
        dev: &Deviations,
    ) -> Result<Self, ParamError> {
        dev.validate()?;
        let a = model.an + dev.da;
        let b = model.bn + dev.db;
        let c = model.cn + dev.dc;
        if a < 0.0 {
            return Err(ParamError::Inconsistent {
                name: "uncertainty.da",
                why: "An + dA < 0",
            });
        }
        if b < 0.0 {
            return Err(ParamError::Inconsistent {
                name: "uncertainty.db",
                why: "Bn + dB < 0",
            });
        }
        if c <= 0.0 {
            return Err(ParamError::Inconsistent {
                name: "uncertainty.dc",
                why: "Cn + dC <= 0",
            });
        }
        Ok(Self { a, b, c })
    }

    /// The effective coefficients `(An + dA, Bn + dB, Cn + dC)`.
    pub fn coefficients(&self) -> (f64, f64, f64) {
        (self.a, self.b, self.c)
    }

    /// Closed-form speed (krpm) at time `t >= 0` (s) after a step of
    /// `u0` V at `t = 0` from rest with `D = 0`, for distinct real poles.
    /// Returns `None` for repeated or complex poles or `Bn + dB = 0`.
    pub fn step_response(&self, u0: f64, t: f64) -> Option<f64> {
        let disc = 0.25 * self.a * self.a - self.b;
        if disc <= 0.0 || self.b <= 0.0 {
            return None;
        }
        let r = disc.sqrt();
        let p1 = -0.5 * self.a + r; // slow pole
        let p2 = -0.5 * self.a - r; // fast pole
        let y_inf = self.c * u0 / self.b;
        // y = y_inf (1 + (p2 e^{p1 t} - p1 e^{p2 t}) / (p1 - p2))
        Some(y_inf * (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2)))
    }
}

impl Plant<2> for NominalPlant {
    const STATE_NAMES: [&'static str; 2] = ["y_krpm", "y_dot_krpm_s"];

    #[inline(always)]
    fn initial_state(&self) -> SVector<f64, 2> {
        Vector2::zeros()
    }

    #[inline(always)]
    fn derivative(&self, x: &SVector<f64, 2>, u: f64, d: f64) -> SVector<f64, 2> {
        Vector2::new(x[1], -self.a * x[1] - self.b * x[0] + self.c * u + d)
    }

    #[inline(always)]
    fn output(&self, x: &SVector<f64, 2>, _u: f64, _d: f64) -> PlantOutput {
        PlantOutput {
            y: x[0] * RPM_PER_UNIT,
            y_dot: x[1] * RPM_PER_UNIT,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviations_enter_as_in_eq3() {
        let m = NominalModel::<f64>::paper();
        let p = NominalPlant::with_deviations(
            &m,
            &Deviations {
                da: 1.0,
                db: 2.0,
                dc: 3.0,
            },
        )
        .expect("valid");
        let x = Vector2::new(0.5, 10.0);
        let dx = p.derivative(&x, 1.0, 4.0);
        let expect = -(m.an + 1.0) * 10.0 - (m.bn + 2.0) * 0.5 + (m.cn + 3.0) + 4.0;
        assert!((dx[1] - expect).abs() < 1e-12);
        assert_eq!(dx[0], 10.0);
    }

    #[test]
    fn bad_deviation_named() {
        let m = NominalModel::<f64>::paper();
        let e = NominalPlant::with_deviations(
            &m,
            &Deviations {
                da: 0.0,
                db: 0.0,
                dc: -1e4,
            },
        )
        .expect_err("Cn + dC < 0");
        assert_eq!(e.name(), "uncertainty.dc");
        let e = NominalPlant::with_deviations(
            &m,
            &Deviations {
                da: f64::NAN,
                db: 0.0,
                dc: 0.0,
            },
        )
        .expect_err("nan");
        assert_eq!(e, ParamError::NonFinite("uncertainty.da"));
    }
}
