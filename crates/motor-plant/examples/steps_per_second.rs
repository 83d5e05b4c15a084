//! Simulated closed-loop steps per second: nominal plant, 10 kHz control,
//! one RK4 substep, a PI controller implementing `smc_core::Controller`,
//! everything recorded. Also the two-inertia drive with 10 substeps.
//!
//! Run in release mode: `cargo run --release -p motor-plant --example steps_per_second`

use std::time::Instant;

use motor_plant::{DriveParams, PlantSpec, Scenario, simulate};
use smc_core::{Controller, Measurement, Output, Reference};

struct Pi {
    kp: f64,
    ki: f64,
    dt: f64,
    z: f64,
}

impl Controller<f64> for Pi {
    fn step(&mut self, r: &Reference<f64>, m: &Measurement<f64>) -> Output<f64> {
        let e = r.r - m.y;
        self.z += e * self.dt;
        let u = (self.kp * e + self.ki * self.z).clamp(-12.0, 12.0);
        Output {
            u,
            u_eq: self.kp * e,
            u_sw: self.ki * self.z,
            e,
            ..Output::default()
        }
    }
    fn reset(&mut self) {
        self.z = 0.0;
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn u_max(&self) -> f64 {
        12.0
    }
}

fn measure(label: &str, sc: &Scenario) {
    let mut pi = Pi {
        kp: 2.0,
        ki: 20.0,
        dt: sc.dt,
        z: 0.0,
    };
    // Warm up, then take the best of five runs.
    let _ = simulate(sc, &mut pi).expect("runs");
    let mut best = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..5 {
        let start = Instant::now();
        let run = simulate(sc, &mut pi).expect("runs");
        best = best.min(start.elapsed().as_secs_f64());
        steps = run.len();
    }
    println!(
        "{label}: {steps} steps in {:.3} ms: {:.1} M steps/s, {:.1} ns/step",
        best * 1e3,
        steps as f64 / best / 1e6,
        best / steps as f64 * 1e9
    );
}

fn main() {
    let nominal = Scenario {
        duration: 10.0,
        ..Scenario::default()
    };
    measure("nominal, 10 kHz, 1 substep", &nominal);
    let drive = Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        substeps: 10,
        duration: 2.0,
        ..Scenario::default()
    };
    measure("drive, 10 kHz, 10 substeps", &drive);
}
