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
//!
//! [`SuperTwisting::with_discretisation`] with [`Discretisation::Implicit`]
//! applies instead the backward Euler step of the law
//! ([`ImplicitSuperTwisting`]): from `(s, v)` the end of the step `s~` and
//! the integral term `v+` solve `s~ = s - dt (k1 |s~|^(1/2) sign(s~) + v+)`,
//! `v+ = v + dt k2 sign(s~)` (sign set-valued at 0), and the command is
//! `u = u_eq + (k1 |s~|^(1/2) sign(s~) + v+) / Cn`, the law at the end of
//! the step; `v` becomes `v+`. On the surface the step lands on `s = 0`
//! instead of circling it, so the command does not chatter. A disturbance
//! `d` of `s'` held over the sample is seen one step late: where the
//! explicit law's `s` circles 0 at an amplitude of order `dt^2 k2`, the
//! implicit one's settles at `s = dt d`, of order `dt` (the integral term
//! equals `d`, the rest of the law is 0 there). While anti-windup holds
//! `v`, the command of the step is still the one with `v+` (it is clamped
//! either way) and `v` keeps its value.

use super::common::{
    FaultGuard, Inputs, Plant, fault_policy_methods, logged, read_inputs, saturate,
};
use super::{Controller, Measurement, Output, Reference, Status};
use crate::error::{Result, check};
use crate::model::NominalModel;
use crate::reaching::Discretisation;
use crate::reaching::implicit::ImplicitSuperTwisting;
use crate::real::{Real, sign, sqrt};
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
    /// Forward or backward Euler step of the law.
    discretisation: Discretisation,
}

impl<T: Real> SuperTwisting<T> {
    /// Builds the controller with the explicit discretisation;
    /// `k1, k2 > 0`.
    pub fn new(config: SuperTwistingConfig<T>) -> Result<Self> {
        Self::with_discretisation(config, Discretisation::Explicit)
    }

    /// Builds the controller with the discretisation `discretisation` of
    /// its law (see the [module documentation](self)); `k1, k2 > 0`.
    /// [`Discretisation::Explicit`] is [`new`](Self::new).
    pub fn with_discretisation(
        config: SuperTwistingConfig<T>,
        discretisation: Discretisation,
    ) -> Result<Self> {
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
            discretisation,
        })
    }

    /// The discretisation of the law.
    pub fn discretisation(&self) -> Discretisation {
        self.discretisation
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
    /// an error the controller is unchanged), in the same discretisation.
    /// Bumpless: the next good step first sets the integral term `v` so
    /// that the new law gives the command of the last step, then runs the
    /// new law (`v` is the only state that shapes `u`, so it is the one
    /// moved).
    pub fn set_config(&mut self, config: SuperTwistingConfig<T>) -> Result<()> {
        super::common::retune_keeping_state!(
            self,
            Self::with_discretisation(config, self.discretisation)?
        );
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
        let (rate, v_next) = match self.discretisation {
            // `sqrt`, not `powf(.., 0.5)`: the optimiser rewrites a
            // constant-0.5 `powf` into `sqrt` in release builds only, which
            // would make debug and release results differ in the last bit.
            Discretisation::Explicit => (
                self.k1 * sign(s) * sqrt(s.abs()) + next.v,
                next.v + self.plant.dt * self.k2 * sign(s),
            ),
            Discretisation::Implicit => {
                let st = self.implicit_law().step(s, next.v, self.plant.dt);
                (st.rate, st.v)
            }
        };
        let u_sw = rate * self.inv_cn;
        let u_raw = u_eq + u_sw;
        let (u, sat) = saturate(u_raw, self.plant.u_max)?;
        status.insert(sat);
        let windup = Windup::from_command(u_raw, self.plant.u_max);
        let (v, held) = windup.admit(next.v, v_next);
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
        let out = inp.output(u, u_eq, u_sw, s, s_dot, status);
        Some((out, next))
    }

    /// The law's backward Euler step at the controller's gains.
    #[inline(always)]
    fn implicit_law(&self) -> ImplicitSuperTwisting<T> {
        ImplicitSuperTwisting {
            k1: self.k1,
            k2: self.k2,
        }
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
            // u = u_eq + rate(s, v) / Cn = last u, with the explicit
            // rate k1 sign(s) |s|^(1/2) + v or the implicit one
            let (s, _, u_eq) = self.parts(&self.state, &inp);
            let rate = (self.state.last_u - u_eq) * self.plant.model.cn;
            let v = match self.discretisation {
                Discretisation::Explicit => rate - self.k1 * sign(s) * sqrt(s.abs()),
                Discretisation::Implicit => self.implicit_law().v_for_rate(s, rate, self.plant.dt),
            };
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
    super::common::reset_and_timing!(rebase);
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

    crate::real::test_in_f32_and_f64! {
        hand_computed_steps => hand_computed(2e-5, 1e-12);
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

    /// The default is the explicit discretisation, bit for bit.
    #[test]
    fn explicit_is_the_default() {
        let mut a = SuperTwisting::new(config::<f64>()).unwrap();
        let mut b =
            SuperTwisting::with_discretisation(config::<f64>(), Discretisation::Explicit).unwrap();
        assert_eq!(a.discretisation(), Discretisation::Explicit);
        assert_eq!(Discretisation::default(), Discretisation::Explicit);
        let r = Reference::constant(1.0);
        for k in 0..50 {
            let m = Measurement::full(0.2 + 1e-3 * f64::from(k), 3.0 - 0.05 * f64::from(k));
            let (oa, ob) = (a.step(&r, &m), b.step(&r, &m));
            assert_eq!(oa.u.to_bits(), ob.u.to_bits());
            assert_eq!(a.state().v.to_bits(), b.state().v.to_bits());
        }
    }

    /// The implicit step commands `u_eq + rate / Cn` with the rate and the
    /// integral term of [`ImplicitSuperTwisting::step`] at the surface's
    /// `s`; re-tuning keeps the discretisation and is bumpless.
    #[test]
    fn implicit_step_is_the_closed_form() {
        let cfg = config::<f64>();
        let mut c = SuperTwisting::with_discretisation(cfg, Discretisation::Implicit).unwrap();
        assert_eq!(c.discretisation(), Discretisation::Implicit);
        let law = ImplicitSuperTwisting::new(cfg.k1, cfg.k2).unwrap();
        let r = Reference::constant(1.0);
        let mut v = 0.0;
        for k in 0..40 {
            // s shrinking through 0 and past it
            let m = Measurement::full(0.99 + 2e-4 * f64::from(k), 0.4 - 0.01 * f64::from(k));
            let o = c.step(&r, &m);
            let st = law.step(o.s, v, cfg.dt);
            assert!((o.u_sw - st.rate / cfg.model.cn).abs() <= 1e-12 * (1.0 + o.u_sw.abs()));
            assert_eq!(c.state().v, st.v);
            v = st.v;
        }
        // near the surface (|s - dt v| <= dt^2 k2) the rate is s / dt
        let mut c = SuperTwisting::with_discretisation(cfg, Discretisation::Implicit).unwrap();
        let m = Measurement::full(1.0 - 1e-7, 50.0 * 1e-7 - 1e-7);
        let o = c.step(&r, &m);
        assert!(
            (o.u_sw * cfg.model.cn - o.s / cfg.dt).abs() <= 1e-9,
            "{o:?}"
        );
        assert!((c.state().v - o.s / cfg.dt).abs() <= 1e-9);
        // re-tuning: the next step at the same inputs repeats the command
        let m = Measurement::full(0.7, 2.0);
        let before = c.step(&r, &m);
        let retuned = SuperTwistingConfig {
            k1: 45.0,
            k2: 300.0,
            ..cfg
        };
        c.set_config(retuned).unwrap();
        assert_eq!(c.discretisation(), Discretisation::Implicit);
        let after = c.step(&r, &m);
        assert!(
            (after.u - before.u).abs() <= 1e-9,
            "{} vs {}",
            after.u,
            before.u
        );
    }

    /// Closed loop on the surface dynamics alone, `s' = -rate + d` with the
    /// rate held over the sample: unperturbed, the implicit law lands on
    /// `s = 0` exactly and its command settles; with a constant `d` it
    /// settles at `s = dt d`, where the explicit law circles 0 at an
    /// amplitude of order `dt^2 k2` (see the module documentation).
    #[test]
    fn implicit_on_the_surface_dynamics() {
        let (k1, k2, h) = (30.0_f64, 100.0, 1e-3);
        let law = ImplicitSuperTwisting::new(k1, k2).unwrap();
        for d in [0.0, 4.0] {
            let (mut s, mut v) = (1.0_f64, 0.0_f64);
            let (mut se, mut ve) = (1.0_f64, 0.0_f64);
            let (mut tail, mut tail_e): (f64, f64) = (0.0, 0.0);
            for n in 0..20_000 {
                let st = law.step(s, v, h);
                s += h * (d - st.rate);
                v = st.v;
                let rate_e = k1 * sign(se) * se.abs().sqrt() + ve;
                ve += h * k2 * sign(se);
                se += h * (d - rate_e);
                if n > 10_000 {
                    tail = tail.max((s - h * d).abs());
                    tail_e = tail_e.max(se.abs());
                }
            }
            assert!(tail <= 1e-12, "d {d}: {tail:e}");
            assert!(
                tail_e > 1e-2 * h * h * k2 && tail_e < 10.0 * h * h * k2,
                "{tail_e:e}"
            );
        }
    }
}
