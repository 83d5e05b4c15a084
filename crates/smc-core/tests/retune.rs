//! Live re-tuning of the controllers: the command is continuous across a
//! gain change where the controller has a state that shapes it (PRRL and
//! Eker 2-SMC: the surface filter `s`; super-twisting: `v`; PID: the
//! integral), invalid gains are refused without changing anything, and a
//! saved state restores a controller.

use smc_core::controller::smc::SmcConfig;
use smc_core::switching::Tanh;
use smc_core::{
    Controller, Design, Eker2Smc, Error, Measurement, Pid, PidConfig, Reference, Smc, SuperTwisting,
};

/// Steps `c` through a slowly converging measurement for `n` samples and
/// returns the last output's command and the next measurement.
fn drive<C: Controller<f64>>(c: &mut C, n: usize) -> (f64, Measurement<f64>) {
    let r = Reference::constant(1.0);
    let mut u = 0.0;
    for k in 0..n {
        let y = 1.0 - 0.3 * (-(k as f64) * 2e-3).exp();
        u = c
            .step(
                &r,
                &Measurement::full(y, 0.6e-3 * (-(k as f64) * 2e-3).exp()),
            )
            .u;
    }
    let k = n as f64;
    let next = Measurement::full(1.0 - 0.3 * (-k * 2e-3).exp(), 0.6e-3 * (-k * 2e-3).exp());
    (u, next)
}

#[test]
fn eker_retune_is_bumpless() {
    let d = Design::<f64>::paper();
    let w = Tanh::new(d.omega).unwrap();
    let mut c = Eker2Smc::eker(d.second_order(), w).unwrap();
    let (u, next) = drive(&mut c, 500);
    // what one more sample changes without a re-tuning
    let natural = c.clone().step(&Reference::constant(1.0), &next).u - u;
    let mut cfg = c.config();
    cfg.beta *= 1.4;
    cfg.lambda1 *= 0.7;
    let w2 = Tanh::new(2.0 * d.omega).unwrap();
    // the unbumped alternative: the new gains with the old state as it is
    let mut jumpy = Eker2Smc::eker(cfg, w2).unwrap();
    jumpy.set_state(*c.state()).unwrap();
    let jump = jumpy.step(&Reference::constant(1.0), &next).u - u;
    // the 2-SMC is re-based at the last step's inputs (between steps):
    // the next command differs from the last by about one sample's change
    c.retune(cfg, smc_core::MeasuredRate, w2).unwrap();
    let after = c.step(&Reference::constant(1.0), &next).u - u;
    assert!(
        after.abs() <= 3.0 * natural.abs() + 1e-12,
        "after {after}, natural {natural}"
    );
    assert!(jump.abs() > 10.0 * after.abs(), "jump {jump} vs {after}");
}

#[test]
fn super_twisting_retune_is_bumpless() {
    let d = Design::<f64>::paper();
    let cfg = d.super_twisting();
    let mut c = SuperTwisting::new(cfg).unwrap();
    let (u, next) = drive(&mut c, 500);
    let mut new = c.config();
    assert_eq!(new, cfg);
    new.k1 *= 1.5;
    new.k2 *= 0.5;
    new.lc *= 1.2;
    c.set_config(new).unwrap();
    assert_eq!(c.config(), new);
    let after = c.step(&Reference::constant(1.0), &next).u;
    assert!((after - u).abs() < 1e-9, "{u} -> {after}");
    let mut bad = new;
    bad.k1 = -1.0;
    let before = c;
    assert_eq!(c.set_config(bad), Err(Error::NotPositive("k1")));
    assert_eq!(c, before);
}

#[test]
fn pid_retune_is_bumpless() {
    let cfg = PidConfig::new(2.0, 30.0, 0.01, 1e-4, 12.0);
    let mut c = Pid::new(cfg).unwrap();
    let (u, next) = drive(&mut c, 500);
    let new = PidConfig::new(3.0, 10.0, 0.02, 1e-4, 12.0);
    c.set_config(new).unwrap();
    let after = c.step(&Reference::constant(1.0), &next).u;
    assert!((after - u).abs() < 1e-9, "{u} -> {after}");
    // save and restore: a copy handed the state steps identically
    let saved = *c.state();
    let mut twin = Pid::new(new).unwrap();
    twin.set_state(saved).unwrap();
    let m = Measurement::full(0.99, 0.0);
    assert_eq!(
        twin.step(&Reference::constant(1.0), &m),
        c.step(&Reference::constant(1.0), &m)
    );
    let bad = smc_core::controller::pid::PidState {
        integral: f64::INFINITY,
        ..saved
    };
    assert_eq!(twin.set_state(bad), Err(Error::NonFinite("state")));
}

#[test]
fn smc_retune_takes_the_new_gains() {
    let d = Design::<f64>::paper();
    let cfg: SmcConfig<f64> = d.smc();
    let mut c = Smc::classic(cfg, d.ks, smc_core::Sign).unwrap();
    drive(&mut c, 100);
    let law = *c.law();
    let mut new = c.config();
    new.lc *= 2.0;
    c.retune(new, law).unwrap();
    assert_eq!(c.config(), new);
    let mut bad = new;
    bad.dt = 0.0;
    assert_eq!(c.retune(bad, law), Err(Error::NotPositive("dt")));
    assert_eq!(c.config(), new);
}
