//! The encoder observers on the drive: the figures of the observer issue's
//! targets, for the count-difference baseline, the tracking observer and
//! the model-based observer. `cargo run --release -p motor-plant --example
//! observer_targets`.

use motor_plant::controllers::{ControllerSetup, ControllerSpec, ObserverSpec};
use motor_plant::metrics;
use motor_plant::paper::{self, PaperPlant};
use motor_plant::{Scenario, simulate};

fn steady(run: &motor_plant::Run) -> (f64, f64, f64) {
    let n = run.len();
    let k0 = n - (n as f64 * 0.4) as usize;
    let u = &run.u[k0..];
    let mean = u.iter().sum::<f64>() / u.len() as f64;
    let std = (u.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / u.len() as f64).sqrt();
    let tv: f64 = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    let tv_s = tv / (run.t[n - 1] - run.t[k0]);
    let err = run.y_true[k0..]
        .iter()
        .zip(&run.r[k0..])
        .map(|(y, r)| r - y)
        .sum::<f64>()
        / (n - k0) as f64;
    (std, tv_s, err)
}

fn report(label: &str, sc: &Scenario, setup: &ControllerSetup) {
    let mut c = setup.build().expect("valid");
    let run = simulate(sc, &mut c).expect("runs");
    let (std, tv, err) = steady(&run);
    let settle = metrics::settling_time(&run.t, &run.y_true, 0.0, 1000.0, 0.02).unwrap_or(f64::NAN);
    let os = metrics::overshoot_percent(&run.y_true, 0.0, 1000.0).unwrap_or(f64::NAN);
    println!(
        "{label:<28} std(u) {std:8.4} V  TV {tv:9.1} V/s  settle {:6.1} ms  overshoot {os:5.2} %  steady err {err:7.3} rpm",
        settle * 1e3
    );
}

fn main() {
    let step = paper::cases(1.0)
        .into_iter()
        .find(|c| c.id == "step" && c.plant == PaperPlant::Drive)
        .expect("the drive step");
    for (name, ctl) in [
        ("prrl", ControllerSpec::prrl()),
        ("eker", ControllerSpec::eker_tanh()),
    ] {
        for (cpr, dt, bits) in [(65_536u32, 1e-4, 16u8), (8192, 2e-4, 16)] {
            let mut sc = step.scenario.clone();
            sc.dt = dt;
            sc.sensor.encoder_cpr = Some(cpr);
            sc.sensor.counter_bits = bits;
            let base = ControllerSetup {
                dt,
                ..ControllerSetup::new(ctl)
            };
            println!("-- {name}, {cpr} counts/rev, dt {dt}");
            report("baseline (count difference)", &sc, &base);
            for bw in [200.0, 400.0, 700.0] {
                let obs = ObserverSpec::Tracking {
                    cpr,
                    counter_bits: bits,
                    bandwidth: Some(bw),
                };
                report(&format!("tracking {bw}"), &sc, &base.with_observer(obs));
            }
            for bw in [160.0, 500.0] {
                let obs = ObserverSpec::Model {
                    cpr,
                    counter_bits: bits,
                    bandwidth: Some(bw),
                };
                report(&format!("model {bw}"), &sc, &base.with_observer(obs));
            }
            for (label, obs) in [
                (
                    "tracking observer",
                    ObserverSpec::Tracking {
                        cpr,
                        counter_bits: bits,
                        bandwidth: None,
                    },
                ),
                (
                    "model observer",
                    ObserverSpec::Model {
                        cpr,
                        counter_bits: bits,
                        bandwidth: None,
                    },
                ),
            ] {
                report(label, &sc, &base.with_observer(obs));
            }
        }
    }
}
