//! First-order (traditional) SMC on the linear surface `s = e' + lc e`
//! (Eq. 6-9, with the surface as corrected by docs/PAPER.md, E1).
//!
//! From `s' = e'' + lc e'` and Eq. 9, imposing a reaching law
//! `s' = -rate(s)` with `D = 0` gives
//!
//! ```text
//! u = u_eq + u_sw,  u_eq = (lc e' + yr'' + An ym' + Bn ym) / Cn,
//!                   u_sw = rate(s) / Cn
//! ```
//!
//! With the constant-rate law `rate(s) = eps w(s)` this is the classic
//! `u = u_eq + K w(s)` with `K = eps / Cn` (V); [`Smc::classic`] takes `K`.
//! The law has no integrator, so saturation needs no anti-windup: the
//! command is simply clamped (`Status::SATURATED`). Faults as for every
//! controller of this crate: the last good command is held.

use super::common::{FaultGuard, Plant, fault_policy_methods, logged, read_inputs, saturate};
use super::{Controller, Measurement, Output, Reference, Status};
use crate::error::{Result, check};
use crate::model::NominalModel;
use crate::reaching::{ConstantRate, ReachingLaw};
use crate::real::Real;
use crate::surface::linear::LinearSurfaceState;
use crate::surface::{LinearSurface, SlidingSurface, Windup};
use crate::switching::SwitchingFunction;

/// Parameters of the first-order SMC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmcConfig<T> {
    /// Nominal model.
    pub model: NominalModel<T>,
    /// Surface slope `lc`, 1/s.
    pub lc: T,
    /// Sample period, s.
    pub dt: T,
    /// Input limit, V.
    pub u_max: T,
}

/// State of an [`Smc`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SmcState<T> {
    surface: LinearSurfaceState<T>,
    last_u: T,
    started: bool,
}

/// First-order SMC with reaching law `R`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smc<T, R> {
    plant: Plant<T>,
    surface: LinearSurface<T>,
    law: R,
    inv_cn: T,
    state: SmcState<T>,
    faults: FaultGuard,
}

impl<T: Real, R: ReachingLaw<T>> Smc<T, R> {
    /// Builds the controller with reaching law `law` (rate in units of `s`
    /// per second, i.e. krpm/s^2).
    pub fn new(config: SmcConfig<T>, law: R) -> Result<Self> {
        let plant = Plant::new(config.model, config.dt, config.u_max)?;
        let surface = LinearSurface::new(config.lc, config.dt)?;
        let inv_cn = check::reciprocal("cn", plant.model.cn)?;
        Ok(Self {
            plant,
            surface,
            law,
            inv_cn,
            state: SmcState::default(),
            faults: FaultGuard::default(),
        })
    }
    fault_policy_methods!();
    /// The surface.
    pub fn surface(&self) -> &LinearSurface<T> {
        &self.surface
    }
    /// The reaching law.
    pub fn law(&self) -> &R {
        &self.law
    }
    /// The configuration the controller runs with.
    pub fn config(&self) -> SmcConfig<T> {
        SmcConfig {
            model: self.plant.model,
            lc: self.surface.lc(),
            dt: self.plant.dt,
            u_max: self.plant.u_max,
        }
    }
    /// Live re-tuning: a new configuration and reaching law, validated as
    /// by [`new`](Self::new) (on an error the controller is unchanged); the
    /// state and the fault policy are kept. Not bumpless: the first-order
    /// SMC has no state that shapes `u` (`s = e' + lc e` is algebraic), so
    /// the command follows the new gains at once.
    pub fn retune(&mut self, config: SmcConfig<T>, law: R) -> Result<()> {
        let fresh = Self::new(config, law)?;
        *self = Self {
            state: self.state,
            faults: self.faults,
            ..fresh
        };
        Ok(())
    }
}

impl<T: Real, W: SwitchingFunction<T>> Smc<T, ConstantRate<T, W>> {
    /// The classic law `u = u_eq + k_sw w(s)` with switching gain
    /// `k_sw > 0` in volts.
    pub fn classic(config: SmcConfig<T>, k_sw: T, w: W) -> Result<Self> {
        let k_sw = check::positive("k_sw", k_sw)?;
        let cn = NominalModel::new(config.model.an, config.model.bn, config.model.cn)?.cn;
        Self::new(config, ConstantRate::new(k_sw * cn, w)?)
    }
}

impl<T: Real, R: ReachingLaw<T>> Controller<T> for Smc<T, R> {
    #[inline]
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        let Some(inp) = read_inputs(reference, measurement) else {
            return self.faults.output(self.state.last_u);
        };
        let mut next = self.state;
        let mut status = Status::NONE;
        if !next.started {
            self.surface.start(&mut next.surface, inp.e, inp.e_dot);
            next.started = true;
            status.insert(Status::STARTED);
        }
        let (s, s_dot) = self.surface.evaluate(&next.surface, inp.e, inp.e_dot);
        let u_eq = (self.surface.lc() * inp.e_dot + self.plant.model_terms(&inp)) * self.inv_cn;
        let u_sw = self.law.rate(s) * self.inv_cn;
        let u_raw = u_eq + u_sw;
        let Some((u, sat)) = saturate(u_raw, self.plant.u_max) else {
            return self.faults.output(self.state.last_u);
        };
        // `s'` is only logged: its overflow (after a huge but finite
        // sample, say) must not fault the step, or the state that caused it
        // would never be replaced and every later step would fault too.
        let s_dot = logged(s_dot);
        status.insert(sat);
        self.surface
            .advance(&mut next.surface, inp.e, inp.e_dot, Windup::FREE);
        next.last_u = u;
        self.state = next;
        self.faults.clear();
        inp.output(u, u_eq, u_sw, s, s_dot, status)
    }
    super::common::reset_and_timing!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::switching::Sign;

    fn config<T: Real>() -> SmcConfig<T> {
        SmcConfig {
            model: NominalModel::paper(),
            lc: T::c(50.0),
            dt: T::c(1e-4),
            u_max: T::c(12.0),
        }
    }

    fn hand_computed<T: Real>(tol: f64) {
        let mut c = Smc::classic(config::<T>(), T::c(0.5), Sign).unwrap();
        // e = 0.8, e' = -3: s = -3 + 50*0.8 = 37
        // u_eq = (50*(-3) + An*3 + Bn*0.2)/Cn = 0.5607907542579077, u_sw = 0.5
        let o = c.step(
            &Reference::constant(T::one()),
            &Measurement::full(T::c(0.2), T::c(3.0)),
        );
        let ok = |a: T, b: f64| (a.to_f64_lossless() - b).abs() <= tol * (1.0 + b.abs());
        assert!(ok(o.s, 37.0) && ok(o.s_dot, 0.0));
        assert!(ok(o.u_eq, 0.560_790_754_257_907_7), "{:?}", o.u_eq);
        assert!(ok(o.u_sw, 0.5));
        assert!(ok(o.u, 1.060_790_754_257_907_6));
    }

    crate::real::test_in_f32_and_f64! {
        hand_computed_steps => hand_computed(2e-5, 1e-12);
    }

    #[test]
    fn faults_and_saturation() {
        let mut c = Smc::classic(config::<f64>(), 0.5, Sign).unwrap();
        let o = c.step(
            &Reference::new(1.0, 200.0, 0.0),
            &Measurement::full(0.0, 0.0),
        );
        assert_eq!(o.u, 12.0);
        assert!(o.status.contains(Status::SATURATED));
        let o = c.step(&Reference::constant(f64::NAN), &Measurement::full(0.0, 0.0));
        assert_eq!(o.u, 12.0);
        assert!(o.status.contains(Status::FAULT));
        let o = c.step(&Reference::constant(0.0), &Measurement::speed(0.0));
        assert!(o.status.contains(Status::FAULT));
        let o = c.step(&Reference::constant(0.0), &Measurement::full(0.0, 0.0));
        assert_eq!(o.u, 0.0);
        assert!(o.status.is_empty());
        assert_eq!(
            Smc::classic(config::<f64>(), 0.0, Sign).unwrap_err(),
            crate::Error::NotPositive("k_sw")
        );
    }
}
