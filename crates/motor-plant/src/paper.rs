//! The paper's test scenarios (Section 5.2) and its controllers, as data:
//! what the project's main job (`python -m smc paper`) runs, and what the
//! tests check the paper's claims on.
//!
//! Four scenarios, each on two plants:
//!
//! | id | what | reference | duration |
//! |---|---|---|---|
//! | `step` | speed command 0 -> 1000 rpm (Figs. 5, 11, 15-17) | step at 0 | 0.5 s |
//! | `square` | operation at 1500 rpm with a square-wave set-point change | 1500 rpm, then 1500 +- 100 rpm, period 0.4 s from 0.4 s | 1.6 s |
//! | `load` | load-torque step at 1500 rpm | 1500 rpm; load from 0.5 s | 1.0 s |
//! | `uncertain` | the step with the plant 20 % off its nominal model | step 0 -> 1000 rpm | 0.5 s |
//!
//! - **`nominal`**: the nominal model (computed coefficients, docs/PAPER.md, E9)
//!   with an ideal sensor and `y'` measured: the paper's design case.
//! - **`drive`**: the full two-inertia electromechanical drive (model
//!   mismatch: armature lag, shaft resonance, Coulomb friction) seen
//!   through a 16-bit encoder (65536 counts/rev, speed by counting edges
//!   over each 100 us period: 9.2 rpm resolution) with `y'` estimated by
//!   the controller's differentiator, as on a real bench.
//! - **`drive_observer`**: the same drive and encoder (its raw 16-bit
//!   count), with every controller fed by the model-based encoder observer
//!   ([`observer`]): speed and acceleration estimated from the count and
//!   the applied voltage, as a real drive would.
//!
//! The load is chosen to need the same effort on both plants: an additive
//! `D = -500` krpm/s^2 on the nominal model (an open-loop speed drop of
//! `500 / Bn` = 638 rpm), and on the drive the load torque with the same
//! open-loop drop (`T = drop * (Km^2/Ra + Rm + RL)`, about 3.7 mN m, 6 %
//! of stall torque). The uncertainty is the corner `dA = -0.2 An`,
//! `dB = +0.2 Bn`, `dC = -0.2 Cn` of the +-20 % box (a weaker plant with
//! 33 % less DC gain) on the nominal model, and on the drive the same
//! weakening by its physics: armature resistance +20 %, load inertia +20 %,
//! torque constant -20 %. Its lumped disturbance stays within the design's
//! `Dmax = 800` krpm/s^2 (`smc_core::design`).

use smc_core::{NominalModel, RPM_PER_UNIT};

use crate::controllers::{ControllerSetup, ControllerSpec, ObserverSpec};
use crate::disturbance::DisturbanceSpec;
use crate::plant::DriveParams;
use crate::reference::ReferenceSpec;
use crate::sensor::SensorSpec;
use crate::sim::{ModelSpec, PlantSpec, Scenario};
use crate::uncertainty::UncertaintySpec;

/// Encoder of the drive bench, counts per revolution (16 bit).
pub const ENCODER_CPR: u32 = 65_536;
/// Additive load disturbance of the nominal `load` scenario, krpm/s^2.
pub const LOAD_D: f64 = -500.0;
/// Relative size of the parameter uncertainty.
pub const UNCERTAINTY: f64 = 0.2;

/// Which plant a case runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PaperPlant {
    /// The nominal model, ideal sensor, `y'` measured.
    Nominal,
    /// The two-inertia drive, encoder, `y'` estimated.
    Drive,
    /// The drive and encoder, `y` and `y'` from the encoder observer.
    DriveObserver,
}

impl PaperPlant {
    /// `"nominal"`, `"drive"` or `"drive_observer"`.
    pub fn id(self) -> &'static str {
        match self {
            PaperPlant::Nominal => "nominal",
            PaperPlant::Drive => "drive",
            PaperPlant::DriveObserver => "drive_observer",
        }
    }

    /// The encoder observer this plant's controllers run with, if any.
    pub fn observer(self) -> Option<ObserverSpec> {
        match self {
            PaperPlant::DriveObserver => Some(observer()),
            PaperPlant::Nominal | PaperPlant::Drive => None,
        }
    }
}

/// Width of the drive's encoder counter: a 16-bit timer, so that the
/// observer runs across the counter's wrap-around (every 65,536 counts, one
/// revolution of the 16-bit encoder: 25 times a second at 1500 rpm).
pub const COUNTER_BITS: u8 = 16;

/// The observer of the `drive_observer` plant: the model-based observer
/// on the controller's nominal model with the bandwidth of its tuning
/// rule, on the drive's encoder.
pub fn observer() -> ObserverSpec {
    ObserverSpec::Model {
        cpr: ENCODER_CPR,
        counter_bits: COUNTER_BITS,
        counter_modulus: None,
        bandwidth: None,
        feed_forward: false,
    }
}

/// One scenario of the paper on one plant.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperCase {
    /// Scenario id: `step`, `square`, `load` or `uncertain`.
    pub id: &'static str,
    /// One-line description.
    pub title: &'static str,
    /// The plant.
    pub plant: PaperPlant,
    /// The simulation.
    pub scenario: Scenario,
    /// The set-point step `(initial, final)` the transient metrics refer
    /// to, rpm.
    pub step: (f64, f64),
    /// When the load is applied, s (the `load` scenario).
    pub disturbance_at: Option<f64>,
    /// The encoder observer the case's controllers run with (`None`: the
    /// controller uses the sensor's speed).
    pub observer: Option<ObserverSpec>,
}

/// The controllers of the comparison, in the order of the tables:
/// `(id, setup)`. The paper's six (its law in the explicit
/// discretisation it implies), then the implicit variant of each
/// sliding-mode controller that has one (`*_implicit`, docs/PAPER.md,
/// Discretisation; Eker's 2-SMC has no reaching law to discretise).
pub fn controllers() -> Vec<(&'static str, ControllerSetup)> {
    [
        ("pid_zn", ControllerSpec::pid_zn()),
        ("smc", ControllerSpec::smc()),
        ("eker", ControllerSpec::eker_tanh()),
        ("prrl", ControllerSpec::prrl()),
        ("super_twisting", ControllerSpec::super_twisting()),
        ("prrl_printed", ControllerSpec::prrl_printed()),
        ("prrl_implicit", ControllerSpec::prrl_implicit()),
        ("smc_implicit", ControllerSpec::smc().implicit()),
        (
            "super_twisting_implicit",
            ControllerSpec::super_twisting().implicit(),
        ),
    ]
    .into_iter()
    .map(|(id, spec)| (id, ControllerSetup::new(spec)))
    .collect()
}

fn base(plant: PaperPlant) -> Scenario {
    match plant {
        PaperPlant::Nominal => Scenario::default(),
        PaperPlant::Drive | PaperPlant::DriveObserver => Scenario {
            plant: PlantSpec::Drive {
                params: DriveParams::default(),
            },
            sensor: SensorSpec {
                encoder_cpr: Some(ENCODER_CPR),
                counter_bits: COUNTER_BITS,
                ..SensorSpec::default()
            },
            substeps: 10,
            measure_y_dot: false,
            ..Scenario::default()
        },
    }
}

/// The load torque of the drive with the same open-loop speed drop as
/// [`LOAD_D`] on the nominal model, N m (negative: braking).
pub fn drive_load_torque(params: &DriveParams) -> f64 {
    let bn = NominalModel::<f64>::paper().bn;
    let drop_rad_s = LOAD_D / bn * RPM_PER_UNIT * core::f64::consts::PI / 30.0;
    let damping = params.km * params.km / params.ra + params.rm + params.rl;
    // a braking torque is a positive load torque
    -drop_rad_s * damping
}

/// Every case, scenario by scenario, nominal plant first. `horizon`
/// scales every duration (1 for the paper's; the tests use shorter ones),
/// and is clamped to `[0.05, 10]`.
pub fn cases(horizon: f64) -> Vec<PaperCase> {
    let h = if horizon.is_finite() {
        horizon.clamp(0.05, 10.0)
    } else {
        1.0
    };
    let mut out = Vec::with_capacity(12);
    for plant in [
        PaperPlant::Nominal,
        PaperPlant::Drive,
        PaperPlant::DriveObserver,
    ] {
        let step = ReferenceSpec::Step {
            initial: 0.0,
            final_value: 1000.0,
            at: 0.0,
        };
        out.push(PaperCase {
            id: "step",
            title: "speed command 0 -> 1000 rpm",
            plant,
            scenario: Scenario {
                reference: step,
                duration: 0.5 * h,
                ..base(plant)
            },
            step: (0.0, 1000.0),
            disturbance_at: None,
            observer: plant.observer(),
        });
        out.push(PaperCase {
            id: "square",
            title: "1500 rpm with a +-100 rpm square-wave set-point change",
            plant,
            scenario: Scenario {
                reference: ReferenceSpec::Square {
                    offset: 1500.0,
                    amplitude: 100.0,
                    period: 0.4 * h,
                    start: 0.4 * h,
                },
                duration: 1.6 * h,
                ..base(plant)
            },
            step: (0.0, 1500.0),
            disturbance_at: None,
            observer: plant.observer(),
        });
        let at = 0.5 * h;
        let load = match plant {
            PaperPlant::Nominal => LOAD_D,
            PaperPlant::Drive | PaperPlant::DriveObserver => {
                drive_load_torque(&DriveParams::default())
            }
        };
        out.push(PaperCase {
            id: "load",
            title: "load-torque step at 1500 rpm",
            plant,
            scenario: Scenario {
                reference: ReferenceSpec::Constant { value: 1500.0 },
                disturbances: vec![DisturbanceSpec::Step {
                    at,
                    amplitude: load,
                }],
                duration: 1.0 * h,
                ..base(plant)
            },
            step: (0.0, 1500.0),
            disturbance_at: Some(at),
            observer: plant.observer(),
        });
        let mut uncertain = Scenario {
            reference: step,
            duration: 0.5 * h,
            ..base(plant)
        };
        match plant {
            PaperPlant::Nominal => {
                let m = NominalModel::<f64>::paper();
                uncertain.uncertainty = UncertaintySpec::Fixed {
                    da: -UNCERTAINTY * m.an,
                    db: UNCERTAINTY * m.bn,
                    dc: -UNCERTAINTY * m.cn,
                };
                uncertain.plant = PlantSpec::Nominal {
                    model: ModelSpec::Paper,
                };
            }
            PaperPlant::Drive | PaperPlant::DriveObserver => {
                let mut p = DriveParams::default();
                p.ra *= 1.0 + UNCERTAINTY;
                p.jl *= 1.0 + UNCERTAINTY;
                p.km *= 1.0 - UNCERTAINTY;
                uncertain.plant = PlantSpec::Drive { params: p };
            }
        }
        out.push(PaperCase {
            id: "uncertain",
            title: "speed command 0 -> 1000 rpm, plant 20 % off nominal",
            plant,
            scenario: uncertain,
            step: (0.0, 1000.0),
            disturbance_at: None,
            observer: plant.observer(),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate;

    #[test]
    fn every_case_and_controller_runs() {
        for case in cases(0.1) {
            case.scenario.validate().unwrap();
            for (id, setup) in controllers() {
                let setup = ControllerSetup {
                    observer: case.observer,
                    ..setup
                };
                setup.check_sensor(&case.scenario.sensor).unwrap();
                let mut c = setup.build().unwrap();
                let run = simulate(&case.scenario, &mut c).unwrap();
                assert_eq!(run.len(), case.scenario.samples(), "{} {id}", case.id);
                assert!(run.diverged_at.is_none(), "{} {id}", case.id);
            }
        }
    }

    #[test]
    fn load_is_equivalent_on_both_plants() {
        let p = DriveParams::default();
        let t = drive_load_torque(&p);
        assert!(t > 3e-3 && t < 4.5e-3, "{t}");
    }
}
