//! Set-point shaping in closed loop: the paper's two-inertia drive through
//! its 16-bit encoder at 10 kHz, the designed PRRL 2-SMC fed by the model
//! observer, and a set point from a UART: 0 -> 2000 rpm (and 0 -> 500 rpm)
//! at 50 ms, a step in one tick. Through the designed [`Shaper`] (inside
//! the observer, so it starts from the estimate) no tick changes the
//! command by more than the design's switching gain `ks`, and the speed
//! passes the set point by at most 1 %.

mod common;

use motor_plant::paper::{self, PaperPlant};
use motor_plant::reference::ReferenceSpec;
use motor_plant::{Run, Scenario, simulate};
use smc_core::observer::{Encoder, ModelObserver, Observed};
use smc_core::{Controller, Design, Prrl2Smc, Shaped, Shaper};

/// The drive and encoder of the paper's `drive_observer` plant, with the
/// UART set point: 0, then `sp` rpm from 50 ms.
fn scenario(sp: f64) -> Scenario {
    let base = common::paper_scenario("step", PaperPlant::DriveObserver, 1.0);
    Scenario {
        reference: ReferenceSpec::Step {
            initial: 0.0,
            final_value: sp,
            at: 0.05,
        },
        duration: 0.4,
        ..base
    }
}

fn prrl(d: &Design<f64>) -> Prrl2Smc<f64> {
    Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap()
}

fn observer(d: &Design<f64>) -> ModelObserver<f64> {
    let enc = Encoder::new(paper::ENCODER_CPR, paper::COUNTER_BITS).unwrap();
    ModelObserver::designed(d, enc).unwrap()
}

/// The largest change of the command from one tick to the next, V, and
/// the largest excursion of the true speed past the set point, % of it.
fn measures(run: &Run, sp: f64) -> (f64, f64) {
    let du = run
        .u
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let over = run.y_true.iter().map(|y| y - sp).fold(0.0, f64::max) / sp * 100.0;
    (du, over)
}

fn run_of<C: Controller<f64>>(sp: f64, mut c: C) -> Run {
    simulate(&scenario(sp), &mut c).expect("runs")
}

#[test]
fn shaped_set_point_steps_without_a_jump_or_overshoot() {
    let d = Design::<f64>::paper();
    for sp in [2000.0, 500.0] {
        let plain = run_of(sp, Observed::new(prrl(&d), observer(&d)).unwrap());
        let shaper = Shaper::designed(&d, 2.0).unwrap();
        let shaped = run_of(
            sp,
            Observed::new(Shaped::new(prrl(&d), shaper), observer(&d)).unwrap(),
        );
        let (du_plain, over_plain) = measures(&plain, sp);
        let (du, over) = measures(&shaped, sp);
        println!("{sp} rpm unshaped: largest |du| {du_plain:.3} V, overshoot {over_plain:.2} %");
        println!("{sp} rpm shaped:   largest |du| {du:.3} V, overshoot {over:.2} %");
        assert!(
            du <= d.ks,
            "a tick changed the command by {du} V (ks = {})",
            d.ks
        );
        assert!(du < du_plain, "{du} against {du_plain} unshaped");
        assert!(over <= 1.0, "overshoot {over} %");
        let last = *shaped.y_true.last().unwrap();
        assert!((last - sp).abs() <= 0.01 * sp, "{last}");
    }
}
