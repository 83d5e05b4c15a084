//! Regression tests of the crashes the fuzz targets (`fuzz/`) found, each
//! reduced to the inputs that triggered it. Those of `step_sequence` were
//! breaches of the recovery clause of the step contract: after a huge but
//! finite sample, the next ordinary sample faulted, and so did every later
//! one, because a faulting step keeps the state that made it fault. Those
//! of `observer_sequence` are at the end.

use smc_core::controller::pid::{DerivativeOn, PidConfig};
use smc_core::controller::smc::SmcConfig;
use smc_core::controller::super_twisting::SuperTwistingConfig;
use smc_core::reaching::ConstantRate;
use smc_core::switching::Sign;
use smc_core::{Controller, Measurement, NominalModel, Pid, Reference, Smc, Status, SuperTwisting};

/// The classic first-order SMC on the paper's model with surface gain
/// `lc`, sample period `dt`, input limit `u_max` and `sign` switching of
/// gain `k_sw`.
fn classic_smc(lc: f64, dt: f64, u_max: f64, k_sw: f64) -> Smc<f64, ConstantRate<f64, Sign>> {
    let cfg = SmcConfig {
        model: NominalModel::paper(),
        lc,
        dt,
        u_max,
    };
    Smc::classic(cfg, k_sw, Sign).unwrap()
}

fn ordinary<C: Controller<f64>>(c: &mut C) {
    for _ in 0..3 {
        let o = c.step(&Reference::constant(1.0), &Measurement::full(0.5, 0.0));
        assert!(!o.status.contains(Status::FAULT), "no recovery: {o:?}");
        assert!(o.u.is_finite() && o.u.abs() <= c.u_max());
        for v in [o.u_eq, o.u_sw, o.s, o.s_dot, o.e, o.e_dot] {
            assert!(!v.is_nan(), "NaN in {o:?}");
        }
    }
}

/// `step_sequence`: the first-order SMC at a tiny sample period saw
/// `r = -1e300`; the logged `s' = (s - s_prev) / dt` of the next sample
/// overflowed and faulted the step, and `s_prev` stayed `-1e300` for ever.
/// Fixed in `smc.rs`: the logged `s'` is saturated, not a fault.
#[test]
fn smc_recovers_after_a_huge_sample_at_a_tiny_dt() {
    let mut c = classic_smc(33_735.72, 4.87e-12, 3.79, 1.49);
    c.step(&Reference::constant(-1e300), &Measurement::full(0.0, 0.0));
    ordinary(&mut c);
}

/// The same for super-twisting, which checked its logged `s'` as well.
#[test]
fn super_twisting_recovers_after_a_huge_sample_at_a_tiny_dt() {
    let cfg = SuperTwistingConfig {
        model: NominalModel::paper(),
        lc: 80.0,
        k1: 500.0,
        k2: 1000.0,
        dt: 1e-12,
        u_max: 12.0,
    };
    let mut c = SuperTwisting::new(cfg).unwrap();
    c.step(&Reference::constant(-1e300), &Measurement::full(0.0, 0.0));
    ordinary(&mut c);
}

/// `step_sequence`: a PID (derivative on measurement) saw `y = 1e300`; the
/// next ordinary `y` made the filtered derivative, then `kd` times it,
/// overflow, and `x_prev` stayed `-1e300` for ever. Fixed in `pid.rs`: the
/// derivative restarts from the current sample.
#[test]
fn pid_recovers_after_a_huge_measurement() {
    for on in [DerivativeOn::Measurement, DerivativeOn::Error] {
        let cfg = PidConfig::new(41.07, 4.87e8, 1.73e6, 4.87e-6, 32_861.0)
            .with_filter(7.5e6)
            .with_derivative_on(on);
        let mut c = Pid::new(cfg).unwrap();
        // the first step takes its sample as the previous one: committed
        c.step(&Reference::constant(1.0), &Measurement::full(1e300, 0.0));
        let x_prev: f64 = c.state().x_prev;
        assert_eq!(x_prev.abs(), 1e300);
        ordinary(&mut c);
    }
}

/// `construct`: a PID with `ki = 0` at `dt = f64::MAX` integrated its
/// error to `f64::MAX`; the next increment overflowed and faulted every
/// step. Fixed in `pid.rs`: an integral that would overflow is held.
#[test]
fn pid_holds_an_integral_that_would_overflow() {
    let cfg = PidConfig::new(0.0, 0.0, 0.0, f64::MAX, f64::MAX);
    let mut c = Pid::new(cfg).unwrap();
    for _ in 0..3 {
        let o = c.step(&Reference::constant(1.0), &Measurement::speed(0.0));
        assert!(!o.status.contains(Status::FAULT), "{o:?}");
        assert!(c.state().integral.is_finite());
    }
    ordinary(&mut c);
}

/// `construct`: the derivative filter's pole is documented to lie in
/// `[0, 1)` but is exactly 1 when `dt / Tf` underflows (a huge `kd / kp`):
/// the derivative then never moves. Not a safety breach (the output stays
/// finite and bounded); recorded here so that a fix shows up.
#[test]
fn pid_filter_pole_at_extreme_filter_time() {
    let cfg = PidConfig::new(1.2e-131, 5e-324, 1.4e209, 20.8, 20.8).with_filter(5.1e38);
    let mut c = Pid::new(cfg).unwrap();
    let a = c.filter_pole();
    assert!((0.0..=1.0).contains(&a), "pole {a}");
    ordinary(&mut c);
}

/// `construct`: constructors accepted parameters with which no step could
/// succeed (every step faulted, for any input): a `Cn`, a switching width
/// or a surface pole `beta` (the bumpless start divides by it) whose
/// reciprocal overflows, a `kd Cn` that overflows (its
/// reciprocal then was 0 and passed the finiteness check), a super-
/// twisting `k2 dt` that overflows. They are now rejected, naming the
/// parameter.
#[test]
fn constructors_reject_parameters_no_step_can_use() {
    use smc_core::Error;
    use smc_core::controller::second_order::SecondOrderConfig;
    use smc_core::switching::{Saturation, Tanh};
    use smc_core::{Eker2Smc, Prrl2Smc};
    let tiny = |name| Error::OutOfRange {
        name,
        range: "(0, inf) with a finite reciprocal",
    };
    let model = NominalModel {
        an: 0.0,
        bn: 0.0,
        cn: 5e-324,
    };
    let smc = SmcConfig {
        model,
        lc: 1.0,
        dt: 1e-4,
        u_max: 12.0,
    };
    assert_eq!(Smc::classic(smc, 1.0, Sign).unwrap_err(), tiny("cn"));
    let st = SuperTwistingConfig {
        model,
        lc: 1.0,
        k1: 1.0,
        k2: 1.0,
        dt: 1e-4,
        u_max: 12.0,
    };
    assert_eq!(SuperTwisting::new(st).unwrap_err(), tiny("cn"));
    let st = SuperTwistingConfig {
        model: NominalModel::paper(),
        k2: 1.1e300,
        dt: 1e300,
        ..st
    };
    assert_eq!(
        SuperTwisting::new(st).unwrap_err(),
        Error::NonFinite("k2*dt")
    );
    assert_eq!(Tanh::new(1e-40_f32).unwrap_err(), tiny("omega"));
    assert_eq!(Saturation::new(5e-324_f64).unwrap_err(), tiny("phi"));
    let mut cfg = SecondOrderConfig::paper(10.0, 0.05, 0.5, 1e-4, 12.0);
    cfg.kd = 1e300;
    cfg.model.cn = 1e300;
    assert_eq!(
        Eker2Smc::eker(cfg, Sign).unwrap_err(),
        Error::NonFinite("kd*cn")
    );
    let mut sub = cfg;
    sub.beta = 2.2e-311;
    assert_eq!(Eker2Smc::eker(sub, Sign).unwrap_err(), tiny("beta"));
    // the product 1e-320 is positive (subnormal), its reciprocal overflows
    cfg.kd = 1e-160;
    cfg.model.cn = 1e-160;
    assert_eq!(
        Prrl2Smc::prrl(cfg, 20.0, 0.5, 1.0).unwrap_err(),
        tiny("kd*cn")
    );
}

/// `construct` (second run): `Saturation` mapped a NaN argument to -1,
/// because `clamp_sym` lost the NaN (`NaN.max(-1)` is -1); a step whose
/// `s'` overflowed to NaN then went on with a wrong switching term and a
/// NaN in its breakdown. Fixed in `real.rs`: `clamp_sym` keeps NaN, so the
/// step faults.
#[test]
fn saturation_keeps_nan() {
    use smc_core::switching::{Saturation, SwitchingFunction};
    let w = Saturation::new(1.0_f64).unwrap();
    assert!(w.eval(f64::NAN).is_nan());
    assert_eq!(w.eval(5.0), 1.0);
    assert!(smc_core::real::clamp_sym(f32::NAN, 1.0).is_nan());
}

/// `construct` (second run): with `w = sign`, which maps NaN to 0, a 2-SMC
/// step whose `s' = sigma - beta s` was `inf - inf` (a set point of
/// `f64::MAX` on extreme gains) went on with a NaN `s'` in its breakdown.
/// Fixed in `second_order/step.rs`: a NaN `s'` faults the step. Checked here at
/// a set point of `f64::MAX`: nothing NaN reaches the output, and the next
/// ordinary sample steps normally.
#[test]
fn second_order_faults_on_a_nan_s_dot() {
    use smc_core::Eker2Smc;
    use smc_core::controller::second_order::SecondOrderConfig;
    let mut cfg = SecondOrderConfig::paper(10.0, 0.05, 0.5, 1e-4, 12.0);
    cfg.kp = 0.8;
    let mut c = Eker2Smc::eker(cfg, Sign).unwrap();
    c.step(&Reference::constant(1.0), &Measurement::full(0.0, 0.0));
    let o = c.step(&Reference::constant(f64::MAX), &Measurement::full(0.0, 0.0));
    for v in [o.u, o.u_eq, o.u_sw, o.s, o.s_dot] {
        assert!(!v.is_nan(), "{o:?}");
    }
    assert!(o.u.abs() <= 12.0);
    ordinary(&mut c);
}

/// `observer_sequence`: two counts `2^31` apart on a 32-bit counter gave
/// the supervisor a difference of `i32::MIN`, whose `abs` overflowed (a
/// panic under overflow checks). Fixed in `supervision.rs`
/// (`unsigned_abs`): the jump is an implausible difference.
#[test]
fn supervisor_takes_a_half_range_jump() {
    use smc_core::observer::{Encoder, Supervisor};
    let d = smc_core::Design::<f64>::paper();
    let mut s = Supervisor::designed(&d, Encoder::new(4096, 32).unwrap()).unwrap();
    let _ = s.count(0, 0.0);
    let _ = s.count(0x8000_0000, 0.0);
    let _ = s.count(0, 5.0);
    assert_eq!(s.glitches(), 2);
}

/// `observer_sequence`: `init` at a finite speed whose count rate
/// overflows (`-f64::MAX` krpm) left an infinite estimate that no count
/// corrected. Fixed in `count_observer.rs`: such a speed starts at rest.
#[test]
fn observer_init_at_a_huge_speed_stays_finite() {
    use smc_core::observer::{Encoder, EncoderObserver, ModelObserver, TrackingObserver};
    let d = smc_core::Design::<f64>::paper();
    let enc = Encoder::new(65_536, 16).unwrap();
    let mut m = ModelObserver::designed(&d, enc).unwrap();
    let mut t = TrackingObserver::new(enc, 1e-4, 2000.0).unwrap();
    m.init(0, -f64::MAX);
    t.init(0, f64::MAX);
    for k in 1..50u32 {
        let (a, b) = (m.update(k * 10), t.update(k * 10));
        for v in [a.y, a.y_dot, a.d, b.y, b.y_dot] {
            assert!(v.is_finite(), "{a:?} {b:?}");
        }
    }
}

/// `observer_sequence`: `Smc::reset` kept its count of consecutive faulted
/// steps, so after a reset its first fault coasted at once. Fixed in
/// `smc.rs`: the reset clears it, as every other controller's does.
#[test]
fn smc_reset_clears_the_fault_count() {
    let mut c = classic_smc(80.0, 1e-4, 12.0, 1.5);
    let nan = Measurement::speed(f64::NAN);
    for _ in 0..50 {
        let _ = c.step(&Reference::constant(1.0), &nan);
    }
    c.reset();
    let fresh = classic_smc(80.0, 1e-4, 12.0, 1.5);
    assert_eq!(c, fresh);
    let o = c.step(&Reference::constant(1.0), &nan);
    assert!(o.status.is_fault() && !o.status.is_coasting(), "{o:?}");
}
