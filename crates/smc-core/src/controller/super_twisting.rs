//! Super-twisting SMC (Levant 1993) on the linear surface `s = e' + lc e`.
//!
//! Not in the paper; offered as the standard continuous second-order
//! sliding algorithm to compare against. The equivalent control is that of
//! the first-order SMC; the switching part imposes on the surface
//!
//! ```text
//! s' = -k1 |s|^(1/2) sign(s) - v,   v' = k2 sign(s)       (+ disturbance)
//! u = u_eq + (k1 |s|^(1/2) sign(s) + v) / Cn
//! ```
//!
//! which reaches `s = s' = 0` in finite time when the disturbance's effect
//! on `s'` has a derivative bounded by `L` and, for instance,
//! `k1 = 1.5 sqrt(L)`, `k2 = 1.1 L` (Levant's classic choice;
//! [`SuperTwistingConfig::from_lipschitz`]). The integrator `v` (units of
//! `s'`) is discretised by the rectangle rule and is held by anti-windup
//! while the command is clamped in the direction `v` would push it. A step
//! with finite inputs on which `v` overflows restarts from a fresh state
//! (`Status::STARTED`) instead of faulting for ever.

use super::common::{
    FaultGuard, Inputs, Plant, fault_policy_methods, logged, read_inputs, saturate,
};
use super::{Controller, Measurement, Output, Reference, Status};
use crate::error::{Result, check};
use crate::model::NominalModel;
use crate::real::{Real, sign};
use crate::surface::linear::LinearSurfaceState;
use crate::surface::{LinearSurface, SlidingSurface, Windup};

/// Parameters of the super-twisting controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuperTwistingConfig<T> {
    /// Nominal model.
    pub model: NominalModel<T>,
    /// Surface slope `lc`, 1/s.
    pub lc: T,
    /// Gain of the square-root term `k1`, (krpm/s^2)^(1/2).
    pub k1: T,
    /// Gain of the integral term `k2`, krpm/s^3.
    pub k2: T,
    /// Sample period, s.
    pub dt: T,
    /// Input limit, V.
    pub u_max: T,
}

impl<T: Real> SuperTwistingConfig<T> {
    /// `k1 = 1.5 sqrt(L)`, `k2 = 1.1 L` for a perturbation of `s'` whose
    /// derivative is bounded by `lipschitz` (krpm/s^3).
    pub fn from_lipschitz(
        model: NominalModel<T>,
        lc: T,
        lipschitz: T,
        dt: T,
        u_max: T,
    ) -> Result<Self> {
        let l = check::positive("lipschitz", lipschitz)?;
        Ok(Self {
            model,
            lc,
            k1: T::c(1.5) * l.sqrt(),
            k2: T::c(1.1) * l,
            dt,
            u_max,
        })
    }
}

/// State of a [`SuperTwisting`] controller.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SuperTwistingState<T> {
    surface: LinearSurfaceState<T>,
    /// The integral term `v`, units of `s'`.
    pub v: T,
    last_u: T,
    started: bool,
}

/// Super-twisting SMC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuperTwisting<T> {
    plant: Plant<T>,
    surface: LinearSurface<T>,
    k1: T,
    k2: T,
    inv_cn: T,
    state: SuperTwistingState<T>,
    faults: FaultGuard,
    /// Set by a re-tuning: the next good step sets `v` so that the command
    /// is continuous.
    rebase: bool,
}

impl<T: Real> SuperTwisting<T> {
    /// Builds the controller; `k1, k2 > 0`.
    pub fn new(config: SuperTwistingConfig<T>) -> Result<Self> {
        let plant = Plant::new(config.model, config.dt, config.u_max)?;
        let k2 = check::positive("k2", config.k2)?;
        // the increment of `v` per sample must not overflow
        check::finite("k2*dt", k2 * plant.dt)?;
        Ok(Self {
            surface: LinearSurface::new(config.lc, config.dt)?,
            k1: check::positive("k1", config.k1)?,
            k2,
            inv_cn: check::reciprocal("cn", plant.model.cn)?,
            plant,
            state: SuperTwistingState::default(),
            faults: FaultGuard::default(),
            rebase: false,
        })
    }

    /// The configuration the controller runs with.
    pub fn config(&self) -> SuperTwistingConfig<T> {
        SuperTwistingConfig {
            model: self.plant.model,
            lc: self.surface.lc(),
            k1: self.k1,
            k2: self.k2,
            dt: self.plant.dt,
            u_max: self.plant.u_max,
        }
    }

    /// Live re-tuning: new gains, validated as by [`new`](Self::new) (on
    /// an error the controller is unchanged). Bumpless: the next good step
    /// first sets the integral term `v` so that the new law gives the
    /// command of the last step, then runs the new law (`v` is the only
    /// state that shapes `u`, so it is the one moved).
    pub fn set_config(&mut self, config: SuperTwistingConfig<T>) -> Result<()> {
        let fresh = Self::new(config)?;
        let (state, faults) = (self.state, self.faults);
        *self = Self {
            state,
            faults,
            rebase: state.started,
            ..fresh
        };
        Ok(())
    }

    /// Restores a state saved with [`state`](Self::state). Error:
    /// [`Error::NonFinite`](crate::Error::NonFinite) naming `state` for a
    /// non-finite `v`.
    pub fn set_state(&mut self, state: SuperTwistingState<T>) -> Result<()> {
        if !(state.v.is_finite() && state.last_u.is_finite()) {
            return Err(crate::Error::NonFinite("state"));
        }
        self.state = state;
        self.rebase = false;
        Ok(())
    }

    /// `(s, s', u_eq)` of the law at `state`.
    #[inline(always)]
    fn parts(&self, state: &SuperTwistingState<T>, inp: &Inputs<T>) -> (T, T, T) {
        let (s, s_dot) = self.surface.evaluate(&state.surface, inp.e, inp.e_dot);
        let u_eq = (self.surface.lc() * inp.e_dot + self.plant.model_terms(inp)) * self.inv_cn;
        (s, s_dot, u_eq)
    }
    fault_policy_methods!();
    /// The current state.
    pub fn state(&self) -> &SuperTwistingState<T> {
        &self.state
    }

    /// The step from `state`: the output and the next state, `None` when
    /// the command is NaN or `v` not finite.
    #[inline(always)]
    fn compute_from(
        &self,
        state: SuperTwistingState<T>,
        inp: &Inputs<T>,
    ) -> Option<(Output<T>, SuperTwistingState<T>)> {
        let mut next = state;
        let mut status = Status::NONE;
        if !next.started {
            self.surface.start(&mut next.surface, inp.e, inp.e_dot);
            next.v = T::zero();
            next.started = true;
            status.insert(Status::STARTED);
        }
        let (s, s_dot, u_eq) = self.parts(&next, inp);
        // `sqrt`, not `powf(.., 0.5)`: the optimiser rewrites a constant-0.5
        // `powf` into `sqrt` in release builds only, which would make debug
        // and release results differ in the last bit.
        let u_sw = (self.k1 * sign(s) * s.abs().sqrt() + next.v) * self.inv_cn;
        let u_raw = u_eq + u_sw;
        let (u, sat) = saturate(u_raw, self.plant.u_max)?;
        status.insert(sat);
        let windup = Windup::from_command(u_raw, self.plant.u_max);
        let (v, held) = windup.admit(next.v, next.v + self.plant.dt * self.k2 * sign(s));
        if held {
            status.insert(Status::WINDUP_HELD);
        }
        if !v.is_finite() {
            return None;
        }
        // `s'` is only logged; its overflow must not fault (see `Smc`).
        let s_dot = logged(s_dot);
        next.v = v;
        self.surface
            .advance(&mut next.surface, inp.e, inp.e_dot, windup);
        next.last_u = u;
        let out = Output {
            u,
            u_eq,
            u_sw,
            s,
            s_dot,
            e: inp.e,
            e_dot: inp.e_dot,
            status,
        };
        Some((out, next))
    }

    /// The step from a fresh state, for finite inputs on which `v`
    /// (integrated from huge but finite past samples) overflows: faulting
    /// instead would keep it, and every later step would fault too.
    #[cold]
    fn restart(&self, inp: &Inputs<T>) -> Option<(Output<T>, SuperTwistingState<T>)> {
        let fresh = SuperTwistingState {
            last_u: self.state.last_u,
            ..SuperTwistingState::default()
        };
        self.compute_from(fresh, inp)
    }
}

impl<T: Real> Controller<T> for SuperTwisting<T> {
    #[inline]
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        let Some(inp) = read_inputs(reference, measurement) else {
            return self.faults.output(self.state.last_u);
        };
        if self.rebase {
            // u = u_eq + (k1 sign(s) |s|^(1/2) + v) / Cn = last u
            let (s, _, u_eq) = self.parts(&self.state, &inp);
            let v = (self.state.last_u - u_eq) * self.plant.model.cn
                - self.k1 * sign(s) * s.abs().sqrt();
            if v.is_finite() {
                self.state.v = v;
            }
            self.rebase = false;
        }
        match self
            .compute_from(self.state, &inp)
            .or_else(|| self.restart(&inp))
        {
            Some((out, next)) => {
                self.state = next;
                self.faults.clear();
                out
            }
            None => self.faults.output(self.state.last_u),
        }
    }
    fn reset(&mut self) {
        self.state = SuperTwistingState::default();
        self.faults.clear();
        self.rebase = false;
    }
    super::common::plant_timing!();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config<T: Real>() -> SuperTwistingConfig<T> {
        SuperTwistingConfig {
            model: NominalModel::paper(),
            lc: T::c(50.0),
            k1: T::c(30.0),
            k2: T::c(100.0),
            dt: T::c(1e-4),
            u_max: T::c(12.0),
        }
    }

    fn hand_computed<T: Real>(tol: f64) {
        let mut c = SuperTwisting::new(config::<T>()).unwrap();
        let r = Reference::constant(T::one());
        let m = Measurement::full(T::c(0.2), T::c(3.0));
        let ok = |a: T, b: f64| (a.to_f64_lossless() - b).abs() <= tol * (1.0 + b.abs());
        // s = 37; u_sw = 30 sqrt(37) / Cn; v then = dt k2 = 0.01
        let o = c.step(&r, &m);
        assert!(ok(o.u_eq, 0.560_790_754_257_907_7));
        assert!(ok(o.u_sw, 0.283_314_654_787_101_7), "{:?}", o.u_sw);
        assert!(ok(o.u, 0.844_105_409_045_009_4));
        assert!(ok(c.state().v, 0.01));
        let o = c.step(&r, &m);
        assert!(ok(
            o.u_sw,
            0.283_314_654_787_101_7 + 0.01 / 644.099_670_897_978_4
        ));
    }

    #[test]
    fn hand_computed_f64() {
        hand_computed::<f64>(1e-12);
    }

    #[test]
    fn hand_computed_f32() {
        hand_computed::<f32>(2e-5);
    }

    #[test]
    fn anti_windup_holds_v() {
        let mut c = SuperTwisting::new(config::<f64>()).unwrap();
        let r = Reference::new(50.0, 200.0, 0.0);
        let m = Measurement::full(0.0, 0.0);
        for _ in 0..100 {
            let o = c.step(&r, &m);
            assert_eq!(o.u, 12.0);
            assert!(o.status.contains(Status::WINDUP_HELD));
        }
        assert_eq!(c.state().v, 0.0);
        assert_eq!(
            SuperTwistingConfig::from_lipschitz(
                NominalModel::<f64>::paper(),
                50.0,
                0.0,
                1e-4,
                12.0
            )
            .unwrap_err(),
            crate::Error::NotPositive("lipschitz")
        );
        let cfg = SuperTwistingConfig::from_lipschitz(
            NominalModel::<f64>::paper(),
            50.0,
            400.0,
            1e-4,
            12.0,
        )
        .unwrap();
        assert!((cfg.k1 - 30.0).abs() < 1e-12 && (cfg.k2 - 440.0).abs() < 1e-12);
    }
}
