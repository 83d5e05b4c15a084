//! Parallel PID with a filtered derivative, output limit and anti-windup:
//! the baseline the paper compares the sliding-mode controllers against.
//!
//! ```text
//! u = kp e + ki int(e) + kd d,    d = filtered de/dt  (or -dy/dt + r')
//! ```
//!
//! Units (model units, see [`crate::model`]): `e` in krpm, `u` in V, so
//! `kp` in V/krpm, `ki` in V/(krpm s), `kd` in V s/krpm.
//!
//! **Derivative filter.** The derivative term is `kd s / (Tf s + 1)` with
//! `Tf = Td / N`, `Td = kd / kp` the derivative time and `N` the
//! (dimensionless) filter coefficient of the textbook ISA form, default 10.
//! It is discretised as in [`crate::derivative::filtered`]: the backward
//! difference through the low-pass with pole `a = exp(-dt / Tf)`. Because
//! `Tf` needs `Td`, a derivative gain `kd > 0` requires `kp > 0`.
//!
//! **Derivative on measurement** (the default, [`DerivativeOn::Measurement`])
//! differentiates `-y` and adds the reference's own `r'`:
//! `d = r' - filtered dy/dt`, so a step of the set point gives no derivative
//! kick while a ramp reference is still followed. [`DerivativeOn::Error`]
//! differentiates `e = r - y` as a whole, as in the textbook form the
//! Ziegler-Nichols rules were derived for. The measured `y'` of the
//! [`Measurement`] is not used: the PID builds its own derivative from the
//! samples (a `Some` y' is still checked for finiteness, as every input).
//!
//! **Integrator** (backward Euler): `I[k] = I[k-1] + e[k] dt`, in krpm s.
//!
//! **Anti-windup by conditional integration.** The unconstrained command
//! `v = kp e + ki I + kd d` is first formed with the updated integral. If
//! `v` exceeds `u_max` and the integral's increment `ki e dt` points the
//! same way (it would drive the command deeper into the limit), the
//! integral keeps its previous value, `v` is formed again with it, and
//! [`Status::WINDUP_HELD`] is raised. An increment that points back out of
//! the limit is always taken. Then `u = clamp(v, -u_max, u_max)`, with
//! [`Status::SATURATED`] when `|v| > u_max`.
//!
//! **Output breakdown.** `u_eq` = the proportional term `kp e`, `u_sw` = the
//! integral plus derivative terms `ki I + kd d` (both before the clamp, so
//! `u = clamp(u_eq + u_sw)`), `s = s_dot = 0`, `e`, and `e_dot = d`, the
//! filtered derivative (for [`DerivativeOn::Measurement`], `r'` minus the
//! filtered `y'`).
//!
//! **Start, faults.** The first step after construction or reset takes its
//! sample as the previous one, so the derivative starts at 0 (no kick from
//! an undefined previous sample), and raises [`Status::STARTED`]. A step
//! with any non-finite input (or an intermediate value that overflows)
//! leaves the state untouched, returns the last good `u` with zero
//! breakdown terms, and raises [`Status::FAULT`]; the next finite step
//! proceeds from the untouched state.
//! Two exceptions keep a huge but finite sample from faulting every later
//! step: a derivative that overflows (or makes the command overflow)
//! against the previous sample restarts at 0 from the current sample, as
//! the first step does; an integral that would overflow is held
//! ([`Status::WINDUP_HELD`]); and a state that overflows on finite inputs
//! restarts fresh ([`Status::STARTED`]).
//!
//! ```
//! use smc_core::controller::pid::{Pid, PidConfig};
//! use smc_core::{Controller, Measurement, Reference, Status};
//!
//! // kp = 2 V/krpm, ki = 10 V/(krpm s), dt = 1 ms, u_max = 12 V
//! let mut pid = Pid::new(PidConfig::new(2.0_f64, 10.0, 0.0, 1e-3, 12.0)).unwrap();
//! let out = pid.step(&Reference::constant(1.0), &Measurement::speed(0.0));
//! // e = 1: u = 2 * 1 + 10 * (1 * 1e-3) = 2.01
//! assert!((out.u - 2.01).abs() < 1e-12);
//! assert!(out.status.contains(Status::STARTED));
//!
//! let mut pid = Pid::new(PidConfig::new(2.0_f32, 10.0, 0.0, 1e-3, 12.0)).unwrap();
//! let out = pid.step(&Reference::constant(1.0), &Measurement::speed(0.0));
//! assert!((out.u - 2.01).abs() < 1e-6);
//! ```

use super::common::{FaultGuard, fault_policy_methods};
use super::{Controller, Measurement, Output, Reference, Status};
use crate::derivative::filtered;
use crate::error::{Error, Result, check};
use crate::real::{Real, clamp_sym};

/// What the derivative term differentiates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum DerivativeOn {
    /// The error `e = r - y`: set-point steps kick the derivative term.
    Error,
    /// The measurement: `d = r' - filtered dy/dt` (no kick on set-point
    /// steps). The default.
    #[default]
    Measurement,
}

/// Default derivative filter coefficient `N` (`Tf = Td / N`).
pub const DEFAULT_FILTER_N: f64 = 10.0;

/// Parameters of a [`Pid`]. Build with [`PidConfig::new`] and the `with_`
/// methods, or fill the fields and call [`validate`](Self::validate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidConfig<T> {
    /// Proportional gain `kp`, V/krpm, `>= 0`.
    pub kp: T,
    /// Integral gain `ki`, V/(krpm s), `>= 0`.
    pub ki: T,
    /// Derivative gain `kd`, V s/krpm, `>= 0` (and `kp > 0` if `kd > 0`).
    pub kd: T,
    /// Derivative filter coefficient `N`, dimensionless, `> 0`:
    /// `Tf = Td / N = kd / (kp N)`, s.
    pub n: T,
    /// Sample period `dt`, s, `> 0`.
    pub dt: T,
    /// Output limit `u_max`, V, `> 0`.
    pub u_max: T,
    /// What the derivative term acts on.
    pub derivative_on: DerivativeOn,
}

impl<T: Real> PidConfig<T> {
    /// A configuration with gains `kp` (V/krpm), `ki` (V/(krpm s)), `kd`
    /// (V s/krpm), sample period `dt` (s) and output limit `u_max` (V); the
    /// filter coefficient is [`DEFAULT_FILTER_N`] and the derivative acts
    /// on the measurement. Not validated until [`Pid::new`] or
    /// [`validate`](Self::validate).
    pub fn new(kp: T, ki: T, kd: T, dt: T, u_max: T) -> Self {
        Self {
            kp,
            ki,
            kd,
            n: T::c(DEFAULT_FILTER_N),
            dt,
            u_max,
            derivative_on: DerivativeOn::default(),
        }
    }

    /// The same with derivative filter coefficient `n` (dimensionless).
    pub fn with_filter(mut self, n: T) -> Self {
        self.n = n;
        self
    }

    /// The same with the derivative acting on `on`.
    pub fn with_derivative_on(mut self, on: DerivativeOn) -> Self {
        self.derivative_on = on;
        self
    }

    /// Checks every parameter.
    ///
    /// Errors: [`Error::NonFinite`] or [`Error::Negative`] naming `kp`,
    /// `ki`, `kd`; [`Error::NonFinite`] or [`Error::NotPositive`] naming
    /// `n`, `dt`, `u_max`; [`Error::Inconsistent`] when `kd > 0` with
    /// `kp = 0` (the filter time `kd / (kp N)` is undefined).
    pub fn validate(&self) -> Result<()> {
        check::non_negative("kp", self.kp)?;
        check::non_negative("ki", self.ki)?;
        check::non_negative("kd", self.kd)?;
        check::positive("n", self.n)?;
        check::positive("dt", self.dt)?;
        check::positive("u_max", self.u_max)?;
        if self.kd > T::zero() && self.kp == T::zero() {
            return Err(Error::Inconsistent {
                name: "kd",
                why: "kd > 0 needs kp > 0: the derivative filter time is Tf = kd / (kp n)",
            });
        }
        Ok(())
    }

    /// Derivative time `Td = kd / kp`, s (0 when `kd = 0`).
    pub fn td(&self) -> T {
        if self.kd > T::zero() {
            self.kd / self.kp
        } else {
            T::zero()
        }
    }

    /// Derivative filter time constant `Tf = Td / N`, s (0 when `kd = 0`:
    /// the reported `e_dot` is then the plain difference).
    pub fn tf(&self) -> T {
        self.td() / self.n
    }
}

/// The mutable state of a [`Pid`]; the [`Default`] is the state of a fresh
/// controller.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidState<T> {
    /// Integral of the error `int(e)`, krpm s.
    pub integral: T,
    /// Previous sample of the differentiated signal (`e` or `-y`), krpm.
    pub x_prev: T,
    /// Filtered derivative of that signal, krpm/s.
    pub d: T,
    /// Last command applied, V (finite, within the limit).
    pub u: T,
    /// True once a finite step has initialised the state.
    pub started: bool,
}

/// Parallel PID controller (see the [module documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid<T> {
    /// Validated parameters.
    config: PidConfig<T>,
    /// Mutable state.
    state: PidState<T>,
    /// Pole of the derivative filter, `exp(-dt / Tf)`, derived from
    /// `config`.
    a: T,
    /// Fault policy and count.
    faults: FaultGuard,
    /// Set by a re-tuning: the next good step sets the integral so that
    /// the command is continuous.
    rebase: bool,
}

impl<T: Real> Pid<T> {
    /// A PID with the validated `config` (see [`PidConfig::validate`] for
    /// the errors).
    pub fn new(config: PidConfig<T>) -> Result<Self> {
        config.validate()?;
        let a = filtered::pole(config.dt, config.tf());
        Ok(Self {
            config,
            state: PidState::default(),
            a,
            faults: FaultGuard::default(),
            rebase: false,
        })
    }

    /// Live re-tuning: new parameters, validated as by [`new`](Self::new)
    /// (on an error the controller is unchanged). Bumpless, the classic
    /// way: the next good step first sets the integral so that the new
    /// gains give the command of the last step (with `ki = 0` there is no
    /// integral to move, and `u` follows the new gains at once). The
    /// derivative filter's state is kept.
    pub fn set_config(&mut self, config: PidConfig<T>) -> Result<()> {
        super::common::retune_keeping_state!(self, Self::new(config)?);
        Ok(())
    }

    /// Restores a state saved with [`state`](Self::state). Error:
    /// [`Error::NonFinite`] naming `state` for a
    /// non-finite field.
    pub fn set_state(&mut self, state: PidState<T>) -> Result<()> {
        let ok = [state.integral, state.x_prev, state.d, state.u]
            .iter()
            .all(|v| v.is_finite());
        if !ok {
            return Err(Error::NonFinite("state"));
        }
        self.state = state;
        self.rebase = false;
        Ok(())
    }

    fault_policy_methods!();

    /// The parameters.
    pub fn config(&self) -> &PidConfig<T> {
        &self.config
    }

    /// The current state.
    pub fn state(&self) -> &PidState<T> {
        &self.state
    }

    /// The pole `exp(-dt / Tf)` of the discretised derivative filter
    /// (dimensionless, in `[0, 1)`).
    pub fn filter_pole(&self) -> T {
        self.a
    }

    /// The step from state `st` with derivative `d` (of `x`, the
    /// differentiated signal):
    /// the output and the next state, `None` when a value is not finite.
    fn attempt(
        &self,
        st: &PidState<T>,
        reference: &Reference<T>,
        e: T,
        x: T,
        d: T,
    ) -> Option<(Output<T>, PidState<T>)> {
        let c = &self.config;
        let e_dot = match c.derivative_on {
            DerivativeOn::Error => d,
            DerivativeOn::Measurement => reference.r_dot + d,
        };
        let p = c.kp * e;
        let dterm = c.kd * e_dot;
        let increment = c.ki * e * c.dt;
        let mut status = if st.started {
            Status::NONE
        } else {
            Status::STARTED
        };
        // An integral that would overflow is held (it cannot be used, and
        // faulting would keep every later step faulting).
        let i_new = st.integral + e * c.dt;
        let overflow = !i_new.is_finite();
        let i_new = if overflow { st.integral } else { i_new };
        let mut integral = i_new;
        let mut v = p + c.ki * i_new + dterm;
        let deeper =
            (v > c.u_max && increment > T::zero()) || (v < -c.u_max && increment < T::zero());
        if deeper {
            integral = st.integral;
            v = p + c.ki * integral + dterm;
        }
        if deeper || overflow {
            status.insert(Status::WINDUP_HELD);
        }
        let u_sw = c.ki * integral + dterm;
        let finite = [e, e_dot, p, u_sw, integral, v]
            .iter()
            .all(|x| x.is_finite());
        if !finite {
            return None;
        }
        if v.abs() > c.u_max {
            status.insert(Status::SATURATED);
        }
        let u = clamp_sym(v, c.u_max);
        let state = PidState {
            integral,
            x_prev: x,
            d,
            u,
            started: true,
        };
        let out = Output {
            u,
            u_eq: p,
            u_sw,
            s: T::zero(),
            s_dot: T::zero(),
            e,
            e_dot,
            status,
        };
        Some((out, state))
    }

    fn fault(&mut self) -> Output<T> {
        self.faults.output(self.state.u)
    }
}

impl<T: Real> Controller<T> for Pid<T> {
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        let y = measurement.y;
        let y_dot_ok = measurement.y_dot.is_none_or(|v| v.is_finite());
        if !reference.is_finite() || !y.is_finite() || !y_dot_ok {
            return self.fault();
        }
        let c = &self.config;
        let st = &self.state;
        let e = reference.r - y;
        let x = match c.derivative_on {
            DerivativeOn::Error => e,
            DerivativeOn::Measurement => -y,
        };
        let (x_prev, d_prev) = if st.started {
            (st.x_prev, st.d)
        } else {
            (x, T::zero())
        };
        let d = filtered::step(self.a, c.dt, x_prev, d_prev, x);
        if self.rebase {
            self.rebase = false;
            // u = kp e + ki (integral + e dt) + kd e' = last u
            if let Some(dv) = d
                && c.ki > T::zero()
            {
                let e_dot = match c.derivative_on {
                    DerivativeOn::Error => dv,
                    DerivativeOn::Measurement => reference.r_dot + dv,
                };
                let integral = (self.state.u - c.kp * e - c.kd * e_dot) / c.ki - e * c.dt;
                if integral.is_finite() {
                    self.state.integral = integral;
                }
            }
        }
        // A derivative that overflows, or makes the command overflow (the
        // previous sample was huge but finite), restarts from this sample
        // at 0, as the first step does: faulting instead would keep that
        // sample as the previous one, and every later step would fault too.
        // If the state itself overflows (an integral grown from huge but
        // finite past samples), the step restarts from a fresh state.
        let st = self.state;
        let attempt = d
            .and_then(|d| self.attempt(&st, reference, e, x, d))
            .or_else(|| self.attempt(&st, reference, e, x, T::zero()))
            .or_else(|| self.attempt(&PidState::default(), reference, e, x, T::zero()));
        match attempt {
            Some((out, state)) => {
                self.state = state;
                self.faults.clear();
                out
            }
            None => self.fault(),
        }
    }

    fn reset(&mut self) {
        self.state = PidState::default();
        self.faults.clear();
        self.rebase = false;
    }

    fn dt(&self) -> T {
        self.config.dt
    }

    fn u_max(&self) -> T {
        self.config.u_max
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close<T: Real>(got: T, want: f64, tol: f64) {
        let g = got.to_f64_lossless();
        assert!(
            (g - want).abs() <= tol * (1.0 + want.abs()),
            "got {g}, want {want} (tol {tol})"
        );
    }

    fn step<T: Real>(pid: &mut Pid<T>, r: f64, y: f64) -> Output<T> {
        pid.step(&Reference::constant(T::c(r)), &Measurement::speed(T::c(y)))
    }

    /// kp = 2, ki = 10, kd = 0.1, N = 10, dt = 0.01, u_max = 100, derivative
    /// on error. Td = 0.05, Tf = 0.005, a = exp(-2) = 0.1353352832366127.
    /// r = 1, y = 0, 0.5, 0.8:
    ///   k=0: e = 1, d = 0 (bumpless), I = 0.01,
    ///        u = 2 + 10 * 0.01 + 0 = 2.1
    ///   k=1: e = 0.5, v = (0.5 - 1)/0.01 = -50, d = (1 - a)(-50) = -43.2332358,
    ///        I = 0.015, u = 1 + 0.15 - 4.32332358 = -3.17332358
    ///   k=2: e = 0.2, v = -30, d = a (-43.2332358) - (1 - a) 30 = -31.7906,
    ///        I = 0.017, u = 0.4 + 0.17 - 3.17906 = -2.60906
    fn hand_steps<T: Real>(tol: f64) {
        let cfg = PidConfig::new(T::c(2.0), T::c(10.0), T::c(0.1), T::c(0.01), T::c(100.0))
            .with_derivative_on(DerivativeOn::Error);
        let mut pid = Pid::new(cfg).unwrap();
        let a = (-2.0_f64).exp();
        close(pid.filter_pole(), a, tol);

        let o = step(&mut pid, 1.0, 0.0);
        assert_eq!(o.status, Status::STARTED);
        close(o.u, 2.1, tol);
        close(o.u_eq, 2.0, tol);
        close(o.u_sw, 0.1, tol);
        close(o.e, 1.0, tol);
        assert_eq!(o.e_dot, T::zero());
        assert_eq!((o.s, o.s_dot), (T::zero(), T::zero()));

        let o = step(&mut pid, 1.0, 0.5);
        assert_eq!(o.status, Status::NONE);
        let d1 = (1.0 - a) * -50.0;
        close(o.e_dot, d1, tol);
        close(o.u, 1.0 + 0.15 + 0.1 * d1, tol);
        close(o.u_eq, 1.0, tol);
        close(o.u_sw, 0.15 + 0.1 * d1, tol);
        close(pid.state().integral, 0.015, tol);

        let o = step(&mut pid, 1.0, 0.8);
        let d2 = a * d1 + (1.0 - a) * -30.0;
        close(o.e_dot, d2, tol);
        close(o.u, 0.4 + 0.17 + 0.1 * d2, tol);
    }

    crate::real::test_in_f32_and_f64! {
        hand_computed_steps => hand_steps(1e-5, 1e-12);
    }

    /// Derivative on measurement: a step of r causes no kick, a change of
    /// y does. kp = 1, kd = 0.1, N = 10 (Tf = 0.01), dt = 0.01, so
    /// a = exp(-1). r: 0 -> 5 at k = 1 with y = 0: d = 0, u = 5. Then
    /// y = 0.1: dy/dt = 10, d = -(1 - a) 10 = -6.3212, u = 4.9 - 0.63212.
    /// With a ramp reference r' = 2 the reported e' adds 2.
    fn on_measurement<T: Real>(tol: f64) {
        let cfg = PidConfig::new(T::one(), T::zero(), T::c(0.1), T::c(0.01), T::c(100.0));
        assert_eq!(cfg.derivative_on, DerivativeOn::Measurement);
        let mut pid = Pid::new(cfg).unwrap();
        step(&mut pid, 0.0, 0.0);
        let o = step(&mut pid, 5.0, 0.0);
        close(o.u, 5.0, tol);
        assert_eq!(o.e_dot, T::zero());
        let o = step(&mut pid, 5.0, 0.1);
        let d = -(1.0 - (-1.0_f64).exp()) * 10.0;
        close(o.e_dot, d, tol);
        close(o.u, 4.9 + 0.1 * d, tol);
        let o = pid.step(
            &Reference::new(T::c(5.0), T::c(2.0), T::zero()),
            &Measurement::speed(T::c(0.1)),
        );
        let d = (-1.0_f64).exp() * d;
        close(o.e_dot, 2.0 + d, tol);
        close(o.u, 4.9 + 0.1 * (2.0 + d), tol);
    }

    crate::real::test_in_f32_and_f64! {
        derivative_on_measurement => on_measurement(1e-5, 1e-12);
    }

    /// kp = 1, ki = 100, dt = 0.01, u_max = 5, r = 10, y = 0: e = 10,
    /// kp e = 10 > 5 already, so the integral (increment +) never moves:
    /// u = 5, SATURATED | WINDUP_HELD. Then e = -1 (y = 11): the increment
    /// is negative and is taken: integral -0.01, v = -1 - 1 = -2 = u.
    fn windup<T: Real>(tol: f64) {
        let cfg = PidConfig::new(T::one(), T::c(100.0), T::zero(), T::c(0.01), T::c(5.0));
        let mut pid = Pid::new(cfg).unwrap();
        for k in 0..50 {
            let o = step(&mut pid, 10.0, 0.0);
            assert_eq!(o.u, T::c(5.0));
            assert!(
                o.status.contains(Status::SATURATED | Status::WINDUP_HELD),
                "{k}"
            );
            assert_eq!(pid.state().integral, T::zero());
            close(o.u_eq, 10.0, tol);
            close(o.u_sw, 0.0, tol);
        }
        let o = step(&mut pid, 10.0, 11.0);
        assert_eq!(o.status, Status::NONE);
        close(pid.state().integral, -0.01, tol);
        close(o.u, -2.0, tol);

        // The mirror image: saturated low, the integral does not go lower.
        pid.reset();
        let o = step(&mut pid, -10.0, 0.0);
        assert_eq!(o.u, T::c(-5.0));
        assert!(o.status.contains(Status::SATURATED | Status::WINDUP_HELD));
        assert_eq!(pid.state().integral, T::zero());

        // Saturated by the integral itself (kp = 0): it integrates up to the
        // limit and then stops; an increment pointing out is taken.
        let cfg = PidConfig::new(T::zero(), T::c(100.0), T::zero(), T::c(0.01), T::c(5.0));
        let mut pid = Pid::new(cfg).unwrap();
        // e = 1: each step adds 1 V; at the 6th, v = 6 > 5 and it is held at
        // I = 0.05 (u = 5, not saturated since v = 5 after the hold).
        for _ in 0..5 {
            step(&mut pid, 1.0, 0.0);
        }
        close(pid.state().integral, 0.05, tol);
        for _ in 0..20 {
            let o = step(&mut pid, 1.0, 0.0);
            assert!(o.status.contains(Status::WINDUP_HELD));
            close(o.u, 5.0, tol);
        }
        close(pid.state().integral, 0.05, tol);
        let o = step(&mut pid, 1.0, 3.0); // e = -2: increment -2 V, taken
        assert!(!o.status.contains(Status::WINDUP_HELD));
        close(o.u, 3.0, tol);
    }

    crate::real::test_in_f32_and_f64! {
        anti_windup => windup(1e-5, 1e-12);
    }

    fn faults<T: Real>() {
        let cfg = PidConfig::new(T::c(3.0), T::c(20.0), T::c(0.05), T::c(0.01), T::c(4.0));
        // held through all the faulted steps below (the default would
        // coast after 10 of them; the policy has its own tests)
        let hold = crate::FaultPolicy::HoldThenZero { steps: u16::MAX };
        let mut pid = Pid::new(cfg).unwrap().with_fault_policy(hold);
        // a fault before the first good step: u = 0, not started
        let o = step(&mut pid, f64::NAN, 0.0);
        assert_eq!(o.u, T::zero());
        assert_eq!(o.status, Status::FAULT);
        assert!(!pid.state().started);

        step(&mut pid, 1.0, 0.0);
        let good = step(&mut pid, 1.0, 0.9);
        let saved = *pid.state();
        let r = Reference::constant(T::one());
        let bads = [T::nan(), T::infinity(), T::neg_infinity()];
        for bad in bads {
            let cases = [
                (
                    Reference::new(bad, T::zero(), T::zero()),
                    Measurement::speed(T::c(0.9)),
                ),
                (
                    Reference::new(T::one(), bad, T::zero()),
                    Measurement::speed(T::c(0.9)),
                ),
                (
                    Reference::new(T::one(), T::zero(), bad),
                    Measurement::speed(T::c(0.9)),
                ),
                (r, Measurement::speed(bad)),
                (r, Measurement::full(T::c(0.9), bad)),
                (r, Measurement::full(bad, T::zero())),
            ];
            for (rr, mm) in cases {
                let o = pid.step(&rr, &mm);
                assert_eq!(o.status, Status::FAULT);
                assert_eq!(o.u, good.u);
                assert!(o.u.is_finite() && o.u.abs() <= T::c(4.0));
                assert!(o.e.is_finite() && o.u_sw.is_finite());
                assert_eq!(*pid.state(), saved);
            }
        }
        // overflow inside the step: finite inputs, non-finite e
        let o = step(&mut pid, f64::MAX, -f64::MAX);
        assert_eq!(o.status, Status::FAULT);
        assert_eq!(*pid.state(), saved);
        // recovery: as if the faulty steps never happened
        let mut twin = Pid::new(cfg).unwrap().with_fault_policy(hold);
        step(&mut twin, 1.0, 0.0);
        step(&mut twin, 1.0, 0.9);
        let o = step(&mut pid, 1.0, 0.95);
        assert_eq!(o.status, Status::NONE);
        assert_eq!(step(&mut twin, 1.0, 0.95), o);
    }

    crate::real::test_in_f32_and_f64! {
        non_finite_inputs => faults;
    }

    fn reset<T: Real>() {
        let cfg = PidConfig::new(T::c(3.0), T::c(20.0), T::c(0.05), T::c(0.01), T::c(4.0));
        let fresh = Pid::new(cfg).unwrap();
        let mut pid = fresh;
        let first = step(&mut pid, 1.0, 0.2);
        step(&mut pid, 1.0, 0.4);
        step(&mut pid, 1.0, 0.7);
        pid.reset();
        assert_eq!(pid, fresh);
        assert_eq!(step(&mut pid, 1.0, 0.2), first);
        assert_eq!(Controller::<T>::dt(&pid), T::c(0.01));
        assert_eq!(Controller::<T>::u_max(&pid), T::c(4.0));
    }

    crate::real::test_in_f32_and_f64! {
        reset_restarts => reset;
    }

    #[test]
    fn invalid_parameters() {
        let ok = PidConfig::new(1.0_f64, 1.0, 0.1, 1e-3, 12.0);
        assert_eq!(ok.validate(), Ok(()));
        let cases: [(PidConfig<f64>, Error); 12] = [
            (PidConfig { kp: -1.0, ..ok }, Error::Negative("kp")),
            (PidConfig { kp: f64::NAN, ..ok }, Error::NonFinite("kp")),
            (PidConfig { ki: -1.0, ..ok }, Error::Negative("ki")),
            (
                PidConfig {
                    ki: f64::INFINITY,
                    ..ok
                },
                Error::NonFinite("ki"),
            ),
            (PidConfig { kd: -0.1, ..ok }, Error::Negative("kd")),
            (PidConfig { kd: f64::NAN, ..ok }, Error::NonFinite("kd")),
            (ok.with_filter(0.0), Error::NotPositive("n")),
            (ok.with_filter(f64::INFINITY), Error::NonFinite("n")),
            (PidConfig { dt: 0.0, ..ok }, Error::NotPositive("dt")),
            (PidConfig { dt: f64::NAN, ..ok }, Error::NonFinite("dt")),
            (
                PidConfig { u_max: -12.0, ..ok },
                Error::NotPositive("u_max"),
            ),
            (
                PidConfig {
                    u_max: f64::INFINITY,
                    ..ok
                },
                Error::NonFinite("u_max"),
            ),
        ];
        for (cfg, err) in cases {
            assert_eq!(cfg.validate(), Err(err));
            assert_eq!(Pid::new(cfg).unwrap_err(), err);
        }
        let bad = PidConfig {
            kp: 0.0_f32,
            ..PidConfig::new(1.0, 1.0, 0.1, 1e-3, 12.0)
        };
        assert!(matches!(
            bad.validate(),
            Err(Error::Inconsistent { name: "kd", .. })
        ));
        // kp = 0 without derivative is a valid I controller
        assert!(
            PidConfig::new(0.0_f32, 1.0, 0.0, 1e-3, 12.0)
                .validate()
                .is_ok()
        );
    }

    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -1e3..1e3_f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
            1 => prop_oneof![Just(1e30), Just(-1e30), Just(f64::MAX)],
        ]
    }

    fn config() -> impl Strategy<Value = (f64, f64, f64, f64, f64, f64, bool)> {
        // kp, ki, kd, n, dt, u_max, derivative on error
        (
            0.01..100.0_f64,
            0.0..1e3_f64,
            0.0..5.0_f64,
            0.5..50.0_f64,
            1e-5..1e-1_f64,
            0.1..100.0_f64,
            any::<bool>(),
        )
    }

    fn run<T: Real>(
        (kp, ki, kd, n, dt, u_max, on_err): (f64, f64, f64, f64, f64, f64, bool),
        inputs: &[(f64, f64, f64, Option<f64>)],
    ) -> core::result::Result<(), TestCaseError> {
        let on = if on_err {
            DerivativeOn::Error
        } else {
            DerivativeOn::Measurement
        };
        let cfg = PidConfig::new(T::c(kp), T::c(ki), T::c(kd), T::c(dt), T::c(u_max))
            .with_filter(T::c(n))
            .with_derivative_on(on);
        let mut pid = Pid::new(cfg).unwrap();
        let lim = T::c(u_max);
        for &(r, r_dot, y, y_dot) in inputs {
            let m = Measurement {
                y: T::c(y),
                y_dot: y_dot.map(T::c),
                count: None,
            };
            let o = pid.step(&Reference::new(T::c(r), T::c(r_dot), T::zero()), &m);
            prop_assert!(o.u.is_finite(), "u = {:?}", o.u);
            prop_assert!(o.u.abs() <= lim, "u = {:?} > {:?}", o.u, lim);
            prop_assert!(pid.state().integral.is_finite());
            prop_assert!(pid.state().d.is_finite());
        }
        Ok(())
    }

    proptest! {
        #[test]
        fn u_finite_and_bounded(
            cfg in config(),
            inputs in prop::collection::vec(
                (value(), value(), value(), prop::option::of(value())), 1..64),
        ) {
            run::<f32>(cfg, &inputs)?;
            run::<f64>(cfg, &inputs)?;
        }
    }
}
