//! Long runs: 10^8 steps of the PRRL 2-SMC and 10^7 of every other
//! controller, closing the loop on the nominal model (semi-implicit Euler
//! at the controller's 100 us; the actuator clamps at 12 V) with seeded
//! random disturbances and set points, many of them beyond what 12 V can
//! reach, so that the command saturates for long stretches.
//!
//! Checked at every step: the command is finite and within `+-u_max`, no
//! value of the breakdown or the plant is NaN or infinite, no step faults
//! (every input is finite and moderate), and anti-windup holds: while the
//! command is clamped at `+u_max` no integrator increases, at `-u_max` none
//! decreases (after the first step, which initialises them). The
//! integrators are `z` and `s` of the PID surface (PRRL,
//! Eker), `v` of super-twisting and the PID's error integral.
//!
//! Checked over the run (no drift): the largest magnitude of each
//! integrator over the second half of the run is at most
//! `DRIFT_FACTOR` times that over the first half. The disturbance and
//! set-point processes are stationary, so a bounded integrator has about
//! the same extremes in both halves; a drifting one grows with time.
//!
//! Slow (about 10^8 closed-loop steps): ignored by default, run by
//! `cargo test -p smc-tests --release --test long_run -- --ignored`.

use motor_plant::rng::Rng;
use smc_core::switching::{Saturation, Tanh};
use smc_core::{
    Controller, Design, Eker2Smc, Measurement, NominalModel, Output, Pid, Prrl2Smc, Reference, Smc,
    Status, SuperTwisting,
};

/// Admitted growth of an integrator's extreme from the first half of the
/// run to the second.
const DRIFT_FACTOR: f64 = 1.5;

/// The integrator states of a controller, for the windup and drift checks.
trait Integrators {
    fn integrators(&self) -> [f64; 2];
}

impl<E, W> Integrators for smc_core::controller::second_order::SecondOrderSmc<f64, E, W>
where
    E: smc_core::controller::second_order::EquivalentTerm<f64>,
    W: smc_core::switching::SwitchingFunction<f64>,
{
    fn integrators(&self) -> [f64; 2] {
        let s = self.state().surface;
        [s.z, s.s]
    }
}
impl Integrators for SuperTwisting<f64> {
    fn integrators(&self) -> [f64; 2] {
        [self.state().v, 0.0]
    }
}
impl Integrators for Pid<f64> {
    fn integrators(&self) -> [f64; 2] {
        [self.state().integral, 0.0]
    }
}
impl<R> Integrators for Smc<f64, R> {
    fn integrators(&self) -> [f64; 2] {
        [0.0, 0.0]
    }
}

/// Figures of one run.
#[derive(Debug)]
struct Figures {
    steps: u64,
    saturated: u64,
    max_first: [f64; 2],
    max_second: [f64; 2],
    max_speed: f64,
}

fn run<C: Controller<f64> + Integrators>(mut c: C, steps: u64, seed: u64) -> Figures {
    let m = NominalModel::<f64>::paper();
    let dt = c.dt();
    let u_max = c.u_max();
    let mut rng = Rng::new(seed);
    let (mut y, mut y_dot) = (0.0f64, 0.0f64);
    let (mut r, mut d) = (1.0f64, 0.0f64);
    let (mut r_hold, mut d_hold) = (0u64, 0u64);
    let mut f = Figures {
        steps,
        saturated: 0,
        max_first: [0.0; 2],
        max_second: [0.0; 2],
        max_speed: 0.0,
    };
    for k in 0..steps {
        if r_hold == 0 {
            // set points every 0.1 s to 1 s; one in four beyond the 9.9
            // krpm that 12 V can hold (sustained saturation)
            r = if rng.uniform(0.0, 1.0) < 0.25 {
                rng.uniform(-20.0, 20.0)
            } else {
                rng.uniform(-3.0, 3.0)
            };
            r_hold = rng.uniform(1e3, 1e4) as u64;
        }
        if d_hold == 0 {
            // load and uncertainty: up to 1.5 Dmax, held 1 ms to 100 ms
            d = rng.uniform(-1200.0, 1200.0);
            d_hold = rng.uniform(10.0, 1e3) as u64;
        }
        r_hold -= 1;
        d_hold -= 1;
        let before = c.integrators();
        let o: Output<f64> = c.step(&Reference::constant(r), &Measurement::full(y, y_dot));
        let after = c.integrators();
        assert!(
            o.u.is_finite() && o.u.abs() <= u_max,
            "step {k}: u = {}",
            o.u
        );
        assert!(!o.status.contains(Status::FAULT), "step {k}: {o:?}");
        for v in [o.u_eq, o.u_sw, o.s, o.s_dot, o.e, o.e_dot] {
            assert!(v.is_finite(), "step {k}: non-finite breakdown {o:?}");
        }
        // (the first step initialises the state: not an integration)
        if o.status.contains(Status::SATURATED) && !o.status.contains(Status::STARTED) {
            f.saturated += 1;
            for (b, a) in before.iter().zip(&after) {
                if o.u >= u_max {
                    assert!(a <= b, "step {k}: integrator rose at +u_max: {b} -> {a}");
                } else if o.u <= -u_max {
                    assert!(a >= b, "step {k}: integrator fell at -u_max: {b} -> {a}");
                }
            }
        }
        let half = if k < steps / 2 {
            &mut f.max_first
        } else {
            &mut f.max_second
        };
        for (h, a) in half.iter_mut().zip(&after) {
            assert!(a.is_finite(), "step {k}: integrator {a}");
            *h = h.max(a.abs());
        }
        // semi-implicit Euler of y'' = -An y' - Bn y + Cn u + D
        y_dot += dt * m.accel(y, y_dot, o.u, d);
        y += dt * y_dot;
        assert!(
            y.is_finite() && y_dot.is_finite(),
            "step {k}: plant diverged"
        );
        f.max_speed = f.max_speed.max(y.abs());
    }
    for i in 0..2 {
        assert!(
            f.max_second[i] <= DRIFT_FACTOR * f.max_first[i] + 1e-12,
            "integrator {i} drifts: {f:?}"
        );
    }
    println!("{f:?}");
    f
}

fn design() -> Design<f64> {
    Design::paper()
}

#[test]
#[ignore = "slow: 10^8 steps; run with --ignored in release mode"]
fn prrl_1e8_steps() {
    let d = design();
    let c = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
    let f = run(c, 100_000_000, 1);
    assert!(f.saturated > f.steps / 100, "too little saturation: {f:?}");
}

#[test]
#[ignore = "slow: 10^7 steps each; run with --ignored in release mode"]
fn every_other_controller_1e7_steps() {
    let d = design();
    let n = 10_000_000;
    run(
        Eker2Smc::eker(d.second_order(), Tanh::new(d.omega).unwrap()).unwrap(),
        n,
        2,
    );
    run(
        Smc::classic(d.smc(), d.ks, Saturation::new(d.phi).unwrap()).unwrap(),
        n,
        3,
    );
    run(SuperTwisting::new(d.super_twisting()).unwrap(), n, 4);
    let zn =
        smc_core::tuning::ultimate_gain(&smc_core::Fopdt::paper(), smc_core::tuning::ZnRule::Pid)
            .unwrap();
    run(
        Pid::new(zn.pid_config(d.spec.dt, d.spec.u_max).unwrap()).unwrap(),
        n,
        5,
    );
}
