//! A law written as a formula runs as the same law written in Rust: the
//! adaptive power rate `k |s|^a(s) sign(s) + q s`, `a(s) = 0.5 + 0.4
//! tanh(|s| / phi)`, from its formula in a setup, against a `ReachingLaw`
//! of this file, bit for bit in closed loop with a load step; and the
//! batched Monte Carlo engine runs it as the scalar path does (within the
//! engine's 1e-9 relative bound).

mod common;

use common::monte_carlo;
use motor_plant::batch::{BatchSetup, LaneOutcome, lane_plant, scalar_metrics};
use motor_plant::controllers::{ReachingSpec, SwitchingSpec};
use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::{ControllerSetup, ControllerSpec, Scenario, simulate};
use smc_core::controller::second_order::{ReachingTerm, SecondOrderSmc};
use smc_core::real::sign;
use smc_core::spec::{BareController, defaults};
use smc_core::{Discretisation, ReachingLaw, Tanh};

const ADAPTIVE: &str = "k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s";
const K: f64 = 20.0;
const PHI: f64 = 0.5;
const Q: f64 = 1.0;

/// The adaptive power rate written in Rust.
#[derive(Debug, Clone, Copy)]
struct Adaptive;

impl ReachingLaw<f64> for Adaptive {
    fn rate(&self, s: f64) -> f64 {
        let a = 0.5 + 0.4 * smc_core::math::tanh(s.abs() / PHI);
        K * s.abs().powf(a) * sign(s) + Q * s
    }
}

fn setup() -> ControllerSetup {
    let reaching = ReachingSpec::formula(ADAPTIVE, &[("k", K), ("phi", PHI), ("q", Q)]).unwrap();
    ControllerSetup::new(ControllerSpec::reaching_2smc(reaching))
}

fn scenario() -> Scenario {
    Scenario {
        duration: 0.3,
        disturbances: vec![DisturbanceSpec::Step {
            at: 0.15,
            amplitude: 1.0,
        }],
        ..Scenario::default()
    }
}

#[test]
fn the_formula_runs_as_the_law_written_in_rust() {
    let mut from_formula = setup().build().unwrap();
    let BareController::Reaching2Smc(c) = from_formula.inner.inner else {
        panic!("a reaching-law 2-SMC");
    };
    let SwitchingSpec::Tanh { omega } = defaults::tanh() else {
        panic!("the default switching is tanh");
    };
    let mut by_hand = SecondOrderSmc::new(
        c.config(),
        ReachingTerm(Adaptive),
        Tanh::new(omega).unwrap(),
    )
    .unwrap();
    let scen = scenario();
    let a = simulate(&scen, &mut from_formula).unwrap();
    let b = simulate(&scen, &mut by_hand).unwrap();
    assert!(a.len() > 2000);
    for (name, x, y) in [
        ("y", &a.y_true, &b.y_true),
        ("u", &a.u, &b.u),
        ("s", &a.s, &b.s),
    ] {
        for (k, (p, q)) in x.iter().zip(y).enumerate() {
            assert_eq!(p.to_bits(), q.to_bits(), "{name}[{k}]: {p} vs {q}");
        }
    }
    // the law is not the power rate law: the runs differ from the PRRL's
    let prrl = simulate(&scen, &mut ControllerSetup::default().build().unwrap()).unwrap();
    assert!(prrl.u.iter().zip(&a.u).any(|(p, q)| p != q));
}

#[test]
fn the_batched_engine_runs_the_formula_as_the_scalar_path() {
    let opts = monte_carlo::OPTS;
    let base = monte_carlo::base();
    let s = setup();
    let b = BatchSetup::new(&s, &base, &opts).unwrap().expect("covered");
    let scens = monte_carlo::drawn(&base, 16, 100);
    let plants: Vec<_> = scens.iter().map(|sc| lane_plant(sc).unwrap()).collect();
    let mut out = vec![LaneOutcome::Pending; plants.len()];
    b.run(&plants, &mut out);
    for (sc, o) in scens.iter().zip(out) {
        let run = simulate(sc, &mut s.build().unwrap()).unwrap();
        let want = scalar_metrics(&run, &opts);
        let LaneOutcome::Done { metrics, .. } = o else {
            panic!("lane {o:?}");
        };
        // the law on the vectors (its tanh and power the lane-wise ones)
        // and the rest of the lane (the vector tanh of the switching) agree
        // within the engine's bound (batch_agreement.rs)
        for (g, w) in metrics.iter().zip(want) {
            let same = g == &w || (g.is_nan() && w.is_nan());
            assert!(same || (g - w).abs() <= 1e-9 * w.abs(), "{g} vs {w}");
        }
    }
    // the implicit discretisation of a formula does not exist
    let mut implicit = s;
    if let ControllerSpec::Reaching2Smc { discretisation, .. } = &mut implicit.controller {
        *discretisation = Discretisation::Implicit;
    }
    assert_eq!(implicit.build().unwrap_err().name(), "discretisation");
}
