//! Small controllers implementing `smc_core::Controller` for the tests,
//! and the scenarios and assertions several tests share.

#![allow(dead_code)]

pub mod monte_carlo;

use motor_plant::paper::{self, PaperCase, PaperPlant};
use motor_plant::{ParamError, Scenario, SimError};
use smc_core::{Controller, Measurement, Output, Reference, Status};

/// The paper's case `id` on `plant`, cases of `horizon` s.
pub fn paper_case(id: &str, plant: PaperPlant, horizon: f64) -> PaperCase {
    paper::cases(horizon)
        .into_iter()
        .find(|c| c.id == id && c.plant == plant)
        .unwrap_or_else(|| panic!("the paper's case {id} on {plant:?}"))
}

/// The scenario of the paper's case `id` on `plant`, cases of `horizon` s.
pub fn paper_scenario(id: &str, plant: PaperPlant, horizon: f64) -> Scenario {
    paper_case(id, plant, horizon).scenario
}

/// Asserts that `err` is the parameter error `Inconsistent` naming `name`.
pub fn assert_inconsistent(err: &SimError, name: &str) {
    assert!(
        matches!(err, SimError::Param(ParamError::Inconsistent { name: n, .. }) if *n == name),
        "{err}"
    );
}

/// A PI speed controller in model units: `u = kp e + ki int(e)`, clamped
/// to `u_max`, integrator held while saturated.
#[derive(Debug, Clone)]
pub struct Pi {
    pub kp: f64,
    pub ki: f64,
    pub dt: f64,
    pub u_max: f64,
    pub z: f64,
    /// Number of steps that were given no `y'`.
    pub no_y_dot: usize,
    pub steps: usize,
}

impl Pi {
    pub fn new(kp: f64, ki: f64, dt: f64, u_max: f64) -> Self {
        Self {
            kp,
            ki,
            dt,
            u_max,
            z: 0.0,
            no_y_dot: 0,
            steps: 0,
        }
    }
}

impl Controller<f64> for Pi {
    fn step(&mut self, r: &Reference<f64>, m: &Measurement<f64>) -> Output<f64> {
        self.steps += 1;
        if m.y_dot.is_none() {
            self.no_y_dot += 1;
        }
        let e = r.r - m.y;
        let z_new = self.z + e * self.dt;
        let raw = self.kp * e + self.ki * z_new;
        let u = raw.clamp(-self.u_max, self.u_max);
        let mut status = Status::NONE;
        if u != raw {
            status.insert(Status::SATURATED);
        } else {
            self.z = z_new;
        }
        Output {
            u,
            u_eq: self.kp * e,
            u_sw: self.ki * self.z,
            s: e,
            s_dot: r.r_dot - m.y_dot.unwrap_or(0.0),
            e,
            e_dot: r.r_dot - m.y_dot.unwrap_or(0.0),
            status,
        }
    }
    fn reset(&mut self) {
        self.z = 0.0;
        self.steps = 0;
        self.no_y_dot = 0;
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn u_max(&self) -> f64 {
        self.u_max
    }
}

/// Open loop: a constant command.
#[derive(Debug, Clone)]
pub struct Constant {
    pub u: f64,
    pub dt: f64,
}

impl Controller<f64> for Constant {
    fn step(&mut self, r: &Reference<f64>, m: &Measurement<f64>) -> Output<f64> {
        Output {
            u: self.u,
            e: r.r - m.y,
            ..Output::default()
        }
    }
    fn reset(&mut self) {}
    fn dt(&self) -> f64 {
        self.dt
    }
    fn u_max(&self) -> f64 {
        self.u.abs()
    }
}

/// A step from rest to `rpm` on the FOPDT `f` with its true dead time,
/// sampled every `dt` for `duration` s (5 substeps), `y'` not measured,
/// the speed read through an encoder of `cpr` counts on a 16-bit counter.
pub fn fopdt_step(
    f: &smc_core::Fopdt<f64>,
    rpm: f64,
    dt: f64,
    duration: f64,
    cpr: u32,
) -> Scenario {
    let mut sc = Scenario {
        plant: motor_plant::PlantSpec::Fopdt {
            k: f.k,
            td: f.td,
            t: f.t,
        },
        reference: motor_plant::reference::ReferenceSpec::Step {
            initial: 0.0,
            final_value: rpm,
            at: 0.0,
        },
        dt,
        duration,
        substeps: 5,
        measure_y_dot: false,
        ..Scenario::default()
    };
    sc.sensor.encoder_cpr = Some(cpr);
    sc.sensor.counter_bits = 16;
    sc
}

/// The FOPDT as the model a controller setup names.
pub fn fopdt_model(f: &smc_core::Fopdt<f64>) -> smc_core::spec::ModelSpec {
    smc_core::spec::ModelSpec::FromFopdt {
        k: f.k,
        td: f.td,
        t: f.t,
    }
}
