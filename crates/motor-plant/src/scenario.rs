//! The specification of a closed-loop simulation: the [`Scenario`] (plain
//! serde data: plant, uncertainty, disturbances, sensor, reference, timing,
//! actuator limit), its validation, and the [`SimError`] of a scenario that
//! cannot run. The run itself is [`crate::sim`].

use core::fmt;

use serde::{Deserialize, Serialize};
use smc_core::Fopdt;
/// The nominal model of a [`PlantSpec::Nominal`] plant (and of a
/// controller setup): [`smc_core::spec::ModelSpec`].
pub use smc_core::spec::ModelSpec;

use crate::ParamError;
use crate::disturbance::DisturbanceSpec;
use crate::plant::{DriveParams, FopdtPlant, NominalPlant};
use crate::reference::ReferenceSpec;
use crate::sensor::SensorSpec;
use crate::uncertainty::UncertaintySpec;
use smc_core::error::check;

/// Which plant a scenario simulates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantSpec {
    /// The nominal second-order model (with the scenario's uncertainty).
    Nominal {
        /// Its coefficients.
        #[serde(default)]
        model: ModelSpec,
    },
    /// FOPDT with its true transport delay.
    Fopdt {
        /// Gain, krpm/V.
        k: f64,
        /// Dead time, s.
        td: f64,
        /// Time constant, s.
        t: f64,
    },
    /// The two-inertia drive.
    Drive {
        /// Its parameters (SI).
        #[serde(default)]
        params: DriveParams,
    },
}

impl Default for PlantSpec {
    fn default() -> Self {
        PlantSpec::Nominal {
            model: ModelSpec::Paper,
        }
    }
}

/// A closed-loop simulation, plain data. Missing fields of a JSON scenario
/// take the values of [`Scenario::default`]; an unknown one, at any depth
/// (a misspelt name), is refused, naming it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// The plant.
    pub plant: PlantSpec,
    /// Deviations of the true plant from the nominal model (nominal plant
    /// only).
    pub uncertainty: UncertaintySpec,
    /// Disturbance components, summed (unit: the plant's disturbance
    /// input, see [`crate::disturbance`]).
    pub disturbances: Vec<DisturbanceSpec>,
    /// Speed sensor.
    pub sensor: SensorSpec,
    /// Speed reference (rpm).
    pub reference: ReferenceSpec,
    /// Controller sample period, s; must equal the controller's `dt()`.
    pub dt: f64,
    /// RK4 substeps of the plant per controller sample, at least 1.
    pub substeps: u32,
    /// Simulated time, s; `round(duration / dt)` samples are recorded.
    pub duration: f64,
    /// Actuator voltage limit, V: the applied voltage is clamped to
    /// `[-limit, limit]`; `None`: no limit beyond the controller's own.
    pub actuator_limit: Option<f64>,
    /// Whether the controller is given `y'` (measured) or only `y`.
    pub measure_y_dot: bool,
}

impl Default for Scenario {
    /// The paper's test: nominal model, speed step 0 -> 1000 rpm, the
    /// design's sample period and input limit as `dt` and actuator limit
    /// ([`smc_core::spec::defaults::dt`], [`u_max`](smc_core::spec::defaults::u_max):
    /// 10 kHz, 12 V), one substep, 0.5 s, `y'` measured, ideal sensor, no
    /// disturbance.
    fn default() -> Self {
        Self {
            plant: PlantSpec::default(),
            uncertainty: UncertaintySpec::None,
            disturbances: Vec::new(),
            sensor: SensorSpec::default(),
            reference: ReferenceSpec::default(),
            dt: smc_core::spec::defaults::dt(),
            substeps: 1,
            duration: 0.5,
            actuator_limit: Some(smc_core::spec::defaults::u_max()),
            measure_y_dot: true,
        }
    }
}

/// Largest number of samples of one run.
pub const MAX_SAMPLES: usize = 100_000_000;

/// The extent of RK4's stability region along the negative real axis:
/// `|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1` for real `z` in
/// `[-2.7853, 0]` (along the imaginary axis it reaches `2 sqrt 2`). A
/// substep `h` whose product with the plant's fastest pole exceeds it
/// makes the integration itself diverge.
pub const RK4_STABILITY_LIMIT: f64 = 2.785_293_563_405_282;

/// The speeds a scenario's sensor must follow, as a multiple of the
/// reference's peak: the loop's overshoot, and the rise or dip under a
/// load, stay within the reference's peak again (an overshoot of 100 %).
pub const SPEED_MARGIN: f64 = 2.0;

impl Scenario {
    /// The number of recorded samples, `round(duration / dt)`.
    pub fn samples(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// The speed (rpm) the scenario's sensor must follow: the reference's
    /// peak ([`ReferenceSpec::peak`]) times [`SPEED_MARGIN`]. A sensor
    /// whose counter cannot ([`SensorSpec::check_speed`](crate::sensor::SensorSpec::check_speed))
    /// makes the scenario invalid.
    pub fn speed_to_follow_rpm(&self) -> f64 {
        SPEED_MARGIN * self.reference.peak()
    }

    /// What aliases when the sensor is read every `dt` at the scenario's
    /// speeds ([`speed_to_follow_rpm`](Self::speed_to_follow_rpm)), with
    /// the numbers: the explanation of the error [`validate`](Self::validate)
    /// returns naming `sensor.counter_bits` (`sensor.counter_modulus` when
    /// the sensor has one). `None` when it follows them.
    pub fn aliasing(&self) -> Option<crate::sensor::Aliasing> {
        self.sensor.aliasing(self.dt, self.speed_to_follow_rpm())
    }

    /// The magnitude (1/s) of the plant's fastest pole, what bounds the
    /// RK4 step `h = dt / substeps` (stable while `h` times it is within
    /// [`RK4_STABILITY_LIMIT`]): for the nominal plant the larger root of
    /// `s^2 + (An + dA) s + (Bn + dB)` (the deviations of the scenario's
    /// uncertainty), for the FOPDT `1 / T`, for the drive the largest of
    /// its armature rate `Ra / La`, its shaft's torsional frequency
    /// `sqrt(Ksh (1/Jm + 1/JL))` and the stiffness of its smoothed Coulomb
    /// friction `(Tcm/Jm + TcL/JL) / w_c`. `None` for a plant or
    /// uncertainty that is not valid.
    pub fn fastest_plant_rate(&self) -> Option<f64> {
        let rate = match &self.plant {
            PlantSpec::Nominal { model } => {
                let m = model.model().ok()?;
                let dev = self.uncertainty.resolve().ok()?;
                let (a, b) = (m.an + dev.da, m.bn + dev.db);
                let disc = a * a - 4.0 * b;
                if disc >= 0.0 {
                    0.5 * (a.abs() + disc.sqrt())
                } else {
                    b.sqrt()
                }
            }
            PlantSpec::Fopdt { t, .. } => 1.0 / *t,
            PlantSpec::Drive { params: p } => {
                p.validate().ok()?;
                let shaft = (p.ksh * (1.0 / p.jm + 1.0 / p.jl)).sqrt();
                let friction = (p.tc_m / p.jm + p.tc_l / p.jl) / p.w_coulomb;
                (p.ra / p.la).max(shaft).max(friction)
            }
        };
        rate.is_finite().then_some(rate)
    }

    /// Checks every field; the error names the first offending parameter.
    /// Besides each field's own range, the sensor's counter must follow
    /// the scenario's speeds ([`aliasing`](Self::aliasing)).
    pub fn validate(&self) -> Result<(), SimError> {
        self.validate_except_plant()?;
        self.validate_plant()
    }

    /// Checks every field but `plant` and `uncertainty` (for a run with a
    /// plant of one's own).
    pub(crate) fn validate_except_plant(&self) -> Result<(), SimError> {
        let dt = check::positive("dt", self.dt)?;
        let duration = check::positive("duration", self.duration)?;
        if self.substeps == 0 {
            return Err(ParamError::NotPositive("substeps").into());
        }
        // at least one period (to rounding: `duration / dt` is a count of
        // samples), at most `MAX_SAMPLES` of them
        let periods = duration / dt;
        if !(periods >= 1.0 - 1e-9 && periods.round() <= MAX_SAMPLES as f64) {
            return Err(ParamError::OutOfRange {
                name: "duration",
                range: "[dt, 1e8 dt]",
            }
            .into());
        }
        if let Some(limit) = self.actuator_limit {
            check::positive("actuator_limit", limit)?;
        }
        self.reference.validate()?;
        self.sensor.validate()?;
        self.sensor.check_speed(dt, self.speed_to_follow_rpm())?;
        for d in &self.disturbances {
            d.validate()?;
        }
        Ok(())
    }

    /// Checks `plant` and `uncertainty`.
    fn validate_plant(&self) -> Result<(), SimError> {
        let dt = self.dt;
        let dev = self.uncertainty.resolve()?;
        match &self.plant {
            PlantSpec::Nominal { model } => {
                NominalPlant::with_deviations(&model.model().map_err(SimError::Model)?, &dev)?;
            }
            PlantSpec::Fopdt { k, td, t } => {
                if !self.uncertainty.is_none() {
                    return Err(not_nominal().into());
                }
                FopdtPlant::new(
                    &Fopdt {
                        k: *k,
                        td: *td,
                        t: *t,
                    },
                    dt / f64::from(self.substeps),
                )?;
            }
            PlantSpec::Drive { params } => {
                if !self.uncertainty.is_none() {
                    return Err(not_nominal().into());
                }
                params.validate()?;
            }
        }
        Ok(())
    }
}

fn not_nominal() -> ParamError {
    ParamError::Inconsistent {
        name: "uncertainty",
        why: "deviations dA, dB, dC apply to the nominal plant only",
    }
}

/// Why a simulation could not run. Both variants hold the one parameter
/// error type, [`ParamError`] (= [`smc_core::Error`]); `Model` is the one
/// raised by the nominal model of the scenario ([`ModelSpec::model`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// A scenario parameter is invalid (the error names it).
    Param(ParamError),
    /// The nominal model of the scenario is invalid.
    Model(smc_core::Error),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Param(e) => write!(f, "invalid scenario: {e}"),
            SimError::Model(e) => write!(f, "invalid plant model: {e}"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Param(e) => Some(e),
            SimError::Model(e) => Some(e),
        }
    }
}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Param(e)
    }
}
