//! A speed loop as firmware runs it, once per timer interrupt: the
//! encoder's raw count in, a PWM duty out.
//!
//! [`SpeedLoop`] holds a controller fed by an encoder observer
//! ([`Observed`]) and adds what a drive needs around it:
//!
//! - the bus voltage: the command (V) becomes a duty `u / vbus` in
//!   `[-1, 1]`, limited by what the bus can give, and the observer is told
//!   the voltage actually applied;
//! - enable and disable: disabled, the bridge is off (duty 0) and the
//!   observer keeps tracking the shaft (told that 0 V is applied), so that
//!   enabling later starts from a warm speed estimate; enabling resets the
//!   controller, whose next step is its bumpless start;
//! - faults: the controller's [`FaultPolicy`](crate::FaultPolicy) decides
//!   what a faulted step outputs (the last command for a few steps, then
//!   0); a bus voltage that is not finite and positive turns the bridge
//!   off for that tick (duty 0, [`Status::FAULT`]).
//!
//! Gains change live through [`controller_mut`](SpeedLoop::controller_mut)
//! and the controller's own `set_config` / `retune` (bumpless).
//!
//! ```
//! use smc_core::speed_loop::SpeedLoop;
//! use smc_core::{Design, Encoder, ModelObserver, Observed, Prrl2Smc, Reference};
//!
//! // 2048-line encoder (x4) on a 16-bit timer, 24 V bus
//! let d = Design::<f32>::paper();
//! let ctl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
//! let obs = ModelObserver::designed(&d, Encoder::quadrature(2048, 16).unwrap()).unwrap();
//! let mut speed = SpeedLoop::new(Observed::new(ctl, obs).unwrap());
//!
//! // in the timer interrupt:
//! let r = Reference::constant(smc_core::rpm_to_units(1000.0_f32));
//! let tick = speed.tick(&r, 0, 24.0);
//! assert_eq!(tick.duty, 0.0); // disabled until enabled
//! speed.enable();
//! let tick = speed.tick(&r, 0, 24.0);
//! assert!(tick.duty > 0.0 && tick.duty <= 1.0);
//! assert!(tick.status.is_estimated_speed());
//! ```

use core::fmt;
use core::marker::PhantomData;

use crate::controller::second_order::SecondOrderConfig;
use crate::controller::{Controller, Measurement, Prrl2Smc, Reference, Status};
use crate::error::Result;
use crate::observer::{Encoder, EncoderObserver, ModelObserver, Observed};
use crate::real::Real;

/// What one tick of the loop gives the bridge.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tick<T> {
    /// PWM duty in `[-1, 1]` (sign: direction), `u_applied / vbus`.
    pub duty: T,
    /// The controller's command, V (before the bus limit).
    pub u: T,
    /// The voltage applied, V (the command within `[-vbus, vbus]`).
    pub u_applied: T,
    /// The speed estimate, krpm.
    pub y: T,
    /// The controller's status (and [`Status::FAULT`] for a bad bus
    /// voltage).
    pub status: Status,
}

/// A controller fed by an encoder observer, driving a bridge on a bus
/// (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLoop<T, C, O> {
    ctl: Observed<C, O>,
    enabled: bool,
    _scalar: PhantomData<T>,
}

impl<T, C, O> SpeedLoop<T, C, O> {
    /// A loop around `ctl`, disabled (duty 0 until [`enable`](Self::enable)).
    pub const fn new(ctl: Observed<C, O>) -> Self {
        Self {
            ctl,
            enabled: false,
            _scalar: PhantomData,
        }
    }

    /// True while enabled.
    pub fn is_enabled(&self) -> bool {
        self.enabled
    }

    /// The controller and its observer (for live re-tuning, logging).
    pub fn controller(&self) -> &Observed<C, O> {
        &self.ctl
    }

    /// The controller and its observer, mutable: re-tune the controller
    /// with its `set_config` / `retune` (bumpless) between ticks.
    pub fn controller_mut(&mut self) -> &mut Observed<C, O> {
        &mut self.ctl
    }
}

impl<T: Real, C: Controller<T>, O: EncoderObserver<T>> SpeedLoop<T, C, O> {
    /// Enables the bridge: the controller is reset, so its next step is
    /// its bumpless start; the observer keeps its estimate.
    pub fn enable(&mut self) {
        if !self.enabled {
            self.ctl.inner.reset();
            self.enabled = true;
        }
    }

    /// Disables the bridge (duty 0 from the next tick); the observer keeps
    /// tracking the shaft.
    pub fn disable(&mut self) {
        self.enabled = false;
    }

    /// One tick: the raw counter value `count` read this period, the bus
    /// voltage `vbus` (V); returns the duty for the coming period. Never
    /// panics; the duty is always finite and within `[-1, 1]`.
    #[inline]
    pub fn tick(&mut self, reference: &Reference<T>, count: u32, vbus: T) -> Tick<T> {
        let bus_ok = vbus.is_finite() && vbus > T::zero();
        if !self.enabled || !bus_ok {
            // bridge off: the observer tracks the coasting shaft
            let est = self.ctl.observer.update(count);
            self.ctl.observer.apply(T::zero());
            return Tick {
                y: est.y,
                status: if bus_ok { Status::NONE } else { Status::FAULT },
                ..Tick::default()
            };
        }
        let out = self.ctl.step(reference, &Measurement::count(count));
        let u_applied = crate::real::clamp_sym(out.u, vbus);
        // `out.u` is finite by the controller's contract; keep the duty so
        let u_applied = if u_applied.is_finite() {
            u_applied
        } else {
            T::zero()
        };
        self.ctl.applied(u_applied);
        let duty = crate::real::clamp_sym(u_applied / vbus, T::one());
        Tick {
            duty,
            u: out.u,
            u_applied,
            y: self.ctl.observer.estimate().y,
            status: out.status,
        }
    }
}

/// The designed PRRL 2-SMC fed by the model-based observer on the raw
/// count: the loop a [`LoopDesign`] builds.
pub type PrrlSpeedLoop<T> = SpeedLoop<T, Prrl2Smc<T>, ModelObserver<T>>;

/// Every number of a designed speed loop ([`PrrlSpeedLoop`]), in a form a
/// `const` item can hold: [`Design::loop_design`](crate::Design::loop_design)
/// gives it, [`PrrlSpeedLoop::from_design`] builds the loop at run time
/// and `PrrlSpeedLoop::<f32>::new_const` (or `::<f64>`) in a `static`,
/// the same loop bit for bit.
///
/// Its `Display` writes it as a Rust expression with every number exact
/// (each float in its shortest form that reads back to the same bits),
/// for a build script to write into `OUT_DIR` and the firmware to
/// `include!`; the crate README shows the recipe. A non-finite number is
/// written as `f32::NAN` (or the infinity), which the const constructor
/// then refuses, naming it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopDesign<T> {
    /// The 2-SMC's configuration.
    pub config: SecondOrderConfig<T>,
    /// Power-rate gain `k`.
    pub k: T,
    /// Power-rate exponent `alpha`, in `(0, 1)`.
    pub alpha: T,
    /// `tanh` width `Omega`, units of `s'`.
    pub omega: T,
    /// The observer's bandwidth, rad/s.
    pub observer_bandwidth: T,
    /// The encoder and counter the observer reads.
    pub encoder: Encoder,
}

impl<T: Real> PrrlSpeedLoop<T> {
    /// The loop of `d`, disabled: [`Prrl2Smc::prrl`] of its configuration
    /// and law, fed by [`ModelObserver::new`] of its model, encoder,
    /// sample period and bandwidth; the errors of those, in that order.
    pub fn from_design(d: &LoopDesign<T>) -> Result<Self> {
        let ctl = Prrl2Smc::prrl(d.config, d.k, d.alpha, d.omega)?;
        let c = &d.config;
        let obs = ModelObserver::new(&c.model, d.encoder, c.dt, d.observer_bandwidth)?;
        Ok(SpeedLoop::new(Observed::new(ctl, obs)?))
    }
}

impl LoopDesign<f64> {
    /// The same loop with every number the nearest `f32` (a design made
    /// in `f64`, for a single-precision target; the Python export writes
    /// this too).
    pub fn nearest_f32(&self) -> LoopDesign<f32> {
        let c = &self.config;
        LoopDesign {
            config: SecondOrderConfig {
                model: crate::NominalModel {
                    an: c.model.an as f32,
                    bn: c.model.bn as f32,
                    cn: c.model.cn as f32,
                },
                kp: c.kp as f32,
                ki: c.ki as f32,
                kd: c.kd as f32,
                beta: c.beta as f32,
                lambda1: c.lambda1 as f32,
                ks: c.ks as f32,
                dt: c.dt as f32,
                u_max: c.u_max as f32,
                bumpless: c.bumpless,
                on_surface: c.on_surface,
                form: c.form,
            },
            k: self.k as f32,
            alpha: self.alpha as f32,
            omega: self.omega as f32,
            observer_bandwidth: self.observer_bandwidth as f32,
            encoder: self.encoder,
        }
    }
}

/// A float as a Rust literal of type `ty` that reads back to its bits.
fn write_float(
    f: &mut fmt::Formatter<'_>,
    ty: &str,
    x: f64,
    exact: impl fmt::Debug,
) -> fmt::Result {
    if x.is_nan() {
        write!(f, "{ty}::NAN")
    } else if x.is_infinite() {
        let sign = if x < 0.0 { "-" } else { "" };
        write!(f, "{sign}{ty}::INFINITY")
    } else {
        write!(f, "{exact:?}")
    }
}

impl<T: Real> fmt::Display for LoopDesign<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ty = core::any::type_name::<T>();
        let c = &self.config;
        let num = |f: &mut fmt::Formatter<'_>, name: &str, x: T| -> fmt::Result {
            write!(f, " {name}: ")?;
            write_float(f, ty, x.to_f64_lossless(), x)?;
            write!(f, ",")
        };
        writeln!(f, "smc_core::speed_loop::LoopDesign {{")?;
        writeln!(f, "    config: smc_core::SecondOrderConfig {{")?;
        write!(f, "        model: smc_core::NominalModel {{")?;
        num(f, "an", c.model.an)?;
        num(f, "bn", c.model.bn)?;
        num(f, "cn", c.model.cn)?;
        write!(f, " }},\n       ")?;
        for (name, x) in [
            ("kp", c.kp),
            ("ki", c.ki),
            ("kd", c.kd),
            ("beta", c.beta),
            ("lambda1", c.lambda1),
            ("ks", c.ks),
            ("dt", c.dt),
            ("u_max", c.u_max),
        ] {
            num(f, name, x)?;
        }
        writeln!(
            f,
            "\n        bumpless: {}, on_surface: {}, form: smc_core::EquivalentForm::{:?},",
            c.bumpless, c.on_surface, c.form
        )?;
        write!(f, "    }},\n   ")?;
        for (name, x) in [
            ("k", self.k),
            ("alpha", self.alpha),
            ("omega", self.omega),
            ("observer_bandwidth", self.observer_bandwidth),
        ] {
            num(f, name, x)?;
        }
        let e = &self.encoder;
        write!(
            f,
            "\n    encoder: smc_core::Encoder {{ cpr: {}, counter_bits: {}, counter_modulus: {:?} }},\n}}",
            e.cpr, e.counter_bits, e.counter_modulus
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Design, FaultPolicy};
    extern crate std;

    type Loop = SpeedLoop<f64, Prrl2Smc<f64>, ModelObserver<f64>>;

    fn speed_loop(policy: FaultPolicy) -> Loop {
        let d = Design::<f64>::paper();
        let ctl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega)
            .unwrap()
            .with_fault_policy(policy);
        let obs = ModelObserver::designed(&d, Encoder::new(65_536, 16).unwrap()).unwrap();
        SpeedLoop::new(Observed::new(ctl, obs).unwrap())
    }

    /// The nominal model integrated over one tick (RK4) with its angle.
    fn plant(y: &mut f64, v: &mut f64, theta: &mut f64, u: f64) {
        let m = crate::NominalModel::<f64>::paper();
        let h = 1e-4;
        let f = |y: f64, v: f64| (v, m.accel(y, v, u, 0.0));
        let (k1y, k1v) = f(*y, *v);
        let (k2y, k2v) = f(*y + 0.5 * h * k1y, *v + 0.5 * h * k1v);
        let (k3y, k3v) = f(*y + 0.5 * h * k2y, *v + 0.5 * h * k2v);
        let (k4y, k4v) = f(*y + h * k3y, *v + h * k3v);
        *theta += h / 6.0
            * (*y + 2.0 * (*y + 0.5 * h * k1y) + 2.0 * (*y + 0.5 * h * k2y) + (*y + h * k3y))
            * 1000.0
            / 60.0;
        *y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
        *v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }

    fn count(theta: f64) -> u32 {
        ((theta * 65_536.0).floor() as i64 & 0xFFFF) as u32
    }

    /// The paper's design for a 16-bit, 65536-count encoder, as
    /// `Design::<f32>::paper().loop_design(..)` writes it.
    const PAPER_F32: &str = "smc_core::speed_loop::LoopDesign {
    config: smc_core::SecondOrderConfig {
        model: smc_core::NominalModel { an: 118.1633, bn: 783.57623, cn: 644.0997, },
        kp: 40.0, ki: 2.0, kd: 0.5, beta: 160.0, lambda1: 79.49081, ks: 1.4904526, dt: 0.0001, u_max: 12.0,
        bumpless: true, on_surface: false, form: smc_core::EquivalentForm::Derived,
    },
    k: 20.0, alpha: 0.5, omega: 1.5000001, observer_bandwidth: 320.0,
    encoder: smc_core::Encoder { cpr: 65536, counter_bits: 16, counter_modulus: None },
}";

    /// [`PAPER_F32`] as code, built by the compiler.
    static PAPER_LOOP: PrrlSpeedLoop<f32> = {
        use crate as smc_core;
        const D: LoopDesign<f32> = smc_core::speed_loop::LoopDesign {
            config: smc_core::SecondOrderConfig {
                model: smc_core::NominalModel {
                    an: 118.1633,
                    bn: 783.57623,
                    cn: 644.0997,
                },
                kp: 40.0,
                ki: 2.0,
                kd: 0.5,
                beta: 160.0,
                lambda1: 79.49081,
                ks: 1.4904526,
                dt: 0.0001,
                u_max: 12.0,
                bumpless: true,
                on_surface: false,
                form: smc_core::EquivalentForm::Derived,
            },
            k: 20.0,
            alpha: 0.5,
            omega: 1.5000001,
            observer_bandwidth: 320.0,
            encoder: smc_core::Encoder {
                cpr: 65536,
                counter_bits: 16,
                counter_modulus: None,
            },
        };
        match PrrlSpeedLoop::<f32>::new_const(&D) {
            Ok(l) => l,
            Err(e) => e.fail_build(),
        }
    };

    /// The loop in a `static`, from the design's written numbers, is the
    /// loop built at run time from the design, bit for bit, and steps
    /// alike.
    #[test]
    fn a_static_loop_is_the_designed_loop() {
        let enc = Encoder::new(65_536, 16).unwrap();
        let d = Design::<f32>::paper().loop_design(enc);
        assert_eq!(std::format!("{d}"), PAPER_F32);
        let mut run_time = PrrlSpeedLoop::from_design(&d).unwrap();
        let mut built = PAPER_LOOP;
        assert_eq!(built, run_time);
        let by_hand = {
            let dd = Design::<f32>::paper();
            let ctl = Prrl2Smc::prrl(dd.second_order(), dd.k, dd.alpha, dd.omega).unwrap();
            let obs = ModelObserver::designed(&dd, enc).unwrap();
            SpeedLoop::new(Observed::new(ctl, obs).unwrap())
        };
        assert_eq!(run_time, by_hand);
        built.enable();
        run_time.enable();
        let r = Reference::constant(1.0_f32);
        for k in 0..500_u32 {
            let count = (k * k / 40) & 0xFFFF;
            assert_eq!(built.tick(&r, count, 24.0), run_time.tick(&r, count, 24.0));
        }
    }

    /// `new_const` and `from_design` agree in f64, and on every refusal.
    #[test]
    fn const_and_run_time_refuse_alike() {
        let good = Design::<f64>::paper().loop_design(Encoder::quadrature(1000, 16).unwrap());
        assert_eq!(
            PrrlSpeedLoop::<f64>::new_const(&good),
            PrrlSpeedLoop::from_design(&good)
        );
        let mut bad = [good; 6];
        bad[0].k = -1.0;
        bad[1].alpha = 1.0;
        bad[2].omega = f64::NAN;
        bad[3].observer_bandwidth = 1e9;
        bad[4].encoder.cpr = 0;
        bad[5].config.lambda1 = -2.0;
        for d in &bad {
            let e = PrrlSpeedLoop::from_design(d);
            assert!(e.is_err());
            assert_eq!(PrrlSpeedLoop::<f64>::new_const(d), e);
        }
    }

    #[test]
    fn non_finite_numbers_are_written_as_constants() {
        let mut d = Design::<f64>::paper().loop_design(Encoder::new(1024, 16).unwrap());
        d.k = f64::NAN;
        d.omega = f64::NEG_INFINITY;
        let text = std::format!("{d}");
        assert!(text.contains(" k: f64::NAN,"), "{text}");
        assert!(text.contains(" omega: -f64::INFINITY,"), "{text}");
    }

    #[test]
    fn closes_the_loop_on_a_bus() {
        let mut sl = speed_loop(FaultPolicy::default());
        let r = Reference::constant(1.0);
        let (mut y, mut v, mut th) = (0.0, 0.0, 0.0);
        let vbus = 10.0; // below the controller's 12 V limit
        let mut saturated = 0;
        for k in 0..6000 {
            if k == 100 {
                sl.enable();
            }
            let t = sl.tick(&r, count(th), vbus);
            assert!(t.duty.abs() <= 1.0 && t.u_applied.abs() <= vbus);
            if k < 100 {
                assert_eq!(t.duty, 0.0);
            }
            if t.u.abs() > vbus {
                saturated += 1;
            }
            plant(&mut y, &mut v, &mut th, t.u_applied);
        }
        assert!(saturated > 0, "the bus limit was exercised");
        assert!((y - 1.0).abs() < 2e-3, "{y}");
        // the observer followed: its estimate is the speed
        assert!((sl.controller().observer.estimate().y - y).abs() < 2e-3);
    }

    #[test]
    fn faults_and_the_bus() {
        let mut sl = speed_loop(FaultPolicy::default());
        sl.enable();
        let r = Reference::constant(1.0);
        let good = sl.tick(&r, 0, 12.0);
        assert!(good.duty > 0.0);
        // a bad bus voltage: bridge off for that tick
        for vbus in [f64::NAN, 0.0, -5.0, f64::INFINITY] {
            let t = sl.tick(&r, 0, vbus);
            assert_eq!(t.duty, 0.0);
            assert!(t.status.is_fault());
        }
        // a NaN set point: held for the policy's steps, then 0
        let nan = Reference::constant(f64::NAN);
        let mut last = good;
        for _ in 0..=crate::DEFAULT_FAULT_HOLD_STEPS {
            last = sl.tick(&nan, 0, 12.0);
        }
        assert_eq!(last.duty, 0.0);
        assert!(last.status.is_coasting());
        // disable: duty 0 and the observer still runs
        sl.disable();
        assert!(!sl.is_enabled());
        let before = sl.controller().observer;
        let t = sl.tick(&r, 500, 12.0);
        assert_eq!(t.duty, 0.0);
        assert_ne!(sl.controller().observer, before);
    }
}
