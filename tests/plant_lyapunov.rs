//! The Lyapunov property of docs/PAPER.md over the real closed loop: `motor-plant`'s
//! simulation (RK4 nominal plant, zero-order hold, recorded breakdown) with
//! the PRRL 2-SMC and Eker's 2-SMC (tanh) at the designed gains, D = 0 and
//! no saturation. V is computed from the recorded `s`, `s'` of every sample.
//!
//! In continuous time V never increases. The controller is sampled, so V
//! may rise above its running minimum by a discretisation error; the test
//! requires that rise to be below 1e-4 V0 at 100 kHz, to shrink at least
//! in proportion to the sample period (from 40 us to 10 us), and V to fall
//! to below 1e-3 V0.

use motor_plant::controllers::{ControllerSetup, ControllerSpec};
use motor_plant::{Run, Scenario, simulate};
use smc_core::{Design, NominalModel};

/// A Lyapunov function `V(s, s')`.
type Lyapunov<'a> = &'a dyn Fn(f64, f64) -> f64;

fn run(spec: ControllerSpec, dt: f64) -> Run {
    let scenario = Scenario {
        dt,
        substeps: 2,
        duration: 0.5,
        actuator_limit: None,
        ..Scenario::default()
    };
    let setup = ControllerSetup {
        dt,
        u_max: 1e9,
        ..ControllerSetup::new(spec)
    };
    let run = simulate(&scenario, &mut setup.build().unwrap()).unwrap();
    assert!(
        run.status.iter().skip(1).all(|s| *s == 0),
        "flags raised: {spec:?}"
    );
    run
}

/// Largest rise of V above its running minimum, relative to V0, and
/// V_end / V0.
fn worst_rise(run: &Run, v: Lyapunov) -> (f64, f64) {
    let v0 = v(run.s[0], run.s_dot[0]);
    let mut min = v0;
    let mut worst = 0.0f64;
    for (s, sd) in run.s.iter().zip(&run.s_dot) {
        let vk = v(*s, *sd);
        worst = worst.max((vk - min) / v0);
        min = min.min(vk);
    }
    (
        worst,
        v(run.s[run.len() - 1], run.s_dot[run.len() - 1]) / v0,
    )
}

#[test]
fn prrl_and_eker_lyapunov_functions_never_increase_in_simulation() {
    let d = Design::<f64>::paper();
    let kd_cn_l1 = d.spec.kd * NominalModel::<f64>::paper().cn * d.lambda1;
    let (beta, k, a) = (d.beta, d.k, d.alpha);
    let eker = move |s: f64, sd: f64| kd_cn_l1 * s * s / 2.0 + sd * sd / 2.0;
    let prrl = move |s: f64, sd: f64| {
        kd_cn_l1 * s * s / 2.0 + beta * k * s.abs().powf(a + 1.0) / (a + 1.0) + sd * sd / 2.0
    };
    let cases: [(&str, ControllerSpec, Lyapunov); 2] = [
        ("eker", ControllerSpec::eker_tanh(), &eker),
        ("prrl", ControllerSpec::prrl(), &prrl),
    ];
    for (name, spec, v) in cases {
        let (coarse, _) = worst_rise(&run(spec, 4e-5), v);
        let (fine, ratio) = worst_rise(&run(spec, 1e-5), v);
        println!(
            "{name}: rise {coarse:.3e} V0 at 40 us, {fine:.3e} V0 at 10 us; V_end/V0 {ratio:.2e}"
        );
        assert!(fine <= 1e-4, "{name}: V rose by {fine} V0");
        assert!(
            fine <= coarse / 4.0 || fine < 1e-12,
            "{name}: rise does not vanish with dt"
        );
        assert!(ratio < 1e-3, "{name}: V_end / V0 = {ratio}");
    }
}
