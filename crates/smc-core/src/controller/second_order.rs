//! Second-order sliding mode control on the PID surface: Eker's 2-SMC
//! (Eq. 12-17) and the paper's power-rate-reaching-law 2-SMC (Eq. 21-26).
//!
//! Both share the surface `s' + beta s = kp e + ki int(e) + kd e'`
//! ([`PidSurface`]) and the switching control `u_sw = lambda1 s + ks w(s')`.
//! They differ in the damping term of the equivalent control:
//!
//! ```text
//! u_eq = [ki e + kp e' + kd (yr'' + An ym' + Bn ym) + TERM] / (kd Cn)
//!   Eker 2-SMC:  TERM = -beta s'                       (s'' = 0, D = 0)
//!   PRRL 2-SMC:  TERM = +beta k |s|^alpha sign(s)      (s' = -k|s|^alpha sign s)
//! ```
//!
//! These are the laws as they follow from the paper's derivation (docs/PAPER.md),
//! not as printed: the equivalent control comes from `s'' = 0` (the text
//! says `s' = 0`, E2); the whole bracket is divided by `kd Cn` (the printed
//! Eq. 13 closes the bracket early, E3); the smooth switching is `tanh`
//! (printed "sin", E4); and the term `kd Bn ym`, which Eq. 24, 25 and 40 drop
//! (E12), is kept. The printed PRRL law is available as
//! [`EquivalentForm::PrintedE12`] for ablation only; it is never the
//! default.
//!
//! Closed loop of the sliding variable (docs/PAPER.md):
//!
//! ```text
//! Eker:  s'' = -kd Cn (lambda1 s + ks w(s')) - kd D
//! PRRL:  s'' = -beta (s' + k|s|^alpha sign s) - kd Cn (lambda1 s + ks w(s')) - kd D
//! ```
//!
//! # Saturation and anti-windup
//! The command is clamped to `[-u_max, u_max]` (`Status::SATURATED`). While
//! clamped at `+u_max`, neither the error integral `z` nor the filter state
//! `s` may increase (at `-u_max`, decrease): conditional integration, chosen
//! because `lambda1 s`, which `z` drives through `sigma`, is the term of `u`
//! that grows without bound under windup. `Status::WINDUP_HELD` reports it.
//!
//! # Start, reset, faults
//! With `bumpless` set (the default), the first step sets `z = 0` and
//! `s = sigma / beta` so that `s' = 0`: engaging the controller on a running
//! motor does not kick. Without it, `s` starts at 0 and a reference step
//! enters as `s' = kp e(0)`. With `on_surface` as well (a design's
//! controllers), the first step sets `z = -(kp e + kd e') / ki` and `s = 0`
//! instead: the controller starts on the surface, so there is no reaching
//! phase, and with the critically damped gains of a design a step from
//! rest decays as `e(0) (1 + lambda t) e^(-lambda t)`, without overshoot
//! (docs/DESIGN.md). A step with a non-finite input (or without
//! `y'`) returns the last good command with `Status::FAULT` and leaves the
//! state untouched. A step with finite inputs on which the state overflows
//! (`z`, `s` integrated from huge but finite past samples) restarts from
//! this sample as the first step does (`Status::STARTED`), so that the
//! controller recovers instead of faulting for ever.

use super::common::{FaultGuard, Inputs, Plant, fault_policy_methods, read_inputs};
use super::{Controller, Measurement, Output, Reference, Status};
use crate::error::Result;
use crate::model::NominalModel;
use crate::reaching::{Implicit, PowerRate, ReachingLaw, SqrtRate};
use crate::real::{Real, clamp_sym};
use crate::surface::{PidSurface, PidSurfaceState, SlidingSurface, Windup};
use crate::switching::{Sign, SwitchingFunction, Tanh};

/// Which model terms the equivalent control contains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EquivalentForm {
    /// `kd (yr'' + An ym' + Bn ym)`, as derived (docs/PAPER.md). The default.
    #[default]
    Derived,
    /// `kd (yr'' + An ym')`, as printed in Eq. 25/40 (drops `kd Bn ym`,
    /// docs/PAPER.md, E12). For the ablation study only.
    PrintedE12,
}

/// The damping term of the equivalent control; see the module docs.
pub trait EquivalentTerm<T: Real> {
    /// The term added inside the bracket of `u_eq`, given `beta`, `s`, `s'`.
    fn term(&self, beta: T, s: T, s_dot: T) -> T;
}

/// Eker's term `-beta s'`, from `s'' = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MeasuredRate;

impl<T: Real> EquivalentTerm<T> for MeasuredRate {
    #[inline(always)]
    fn term(&self, beta: T, _s: T, s_dot: T) -> T {
        -beta * s_dot
    }
}

/// The reaching-law term `beta rate(s)`, from `s'' = 0` and
/// `s' = -rate(s)` (Eq. 23 with the PRRL; any [`ReachingLaw`] works).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachingTerm<R>(pub R);

impl<T: Real, R: ReachingLaw<T>> EquivalentTerm<T> for ReachingTerm<R> {
    #[inline(always)]
    fn term(&self, beta: T, s: T, _s_dot: T) -> T {
        beta * self.0.rate(s)
    }
}

/// Parameters shared by both second-order controllers, with their units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderConfig<T> {
    /// Nominal model (An, Bn, Cn).
    pub model: NominalModel<T>,
    /// Proportional surface gain `kp`, 1/s (of `s` per krpm; `s` is in
    /// krpm/s units when `kd` is dimensionless).
    pub kp: T,
    /// Integral surface gain `ki`, 1/s^2.
    pub ki: T,
    /// Derivative surface gain `kd` (> 0).
    pub kd: T,
    /// Surface filter pole `beta`, 1/s (> 0).
    pub beta: T,
    /// Switching gain on `s`, `lambda1`, V per unit of `s`.
    pub lambda1: T,
    /// Switching gain on `w(s')`, `ks`, V.
    pub ks: T,
    /// Sample period `dt`, s.
    pub dt: T,
    /// Input limit `u_max`, V.
    pub u_max: T,
    /// Bumpless start (`s' = 0` at the first sample).
    pub bumpless: bool,
    /// With `bumpless`: start on the surface, the error integral `z` set
    /// so that `s = s' = 0` at the first sample
    /// ([`PidSurface::start_on_surface`]): no reaching phase, and with the
    /// critically damped gains of a design no overshoot of a step from
    /// rest. Needs `bumpless` and `ki > 0`. The paper's preset: `false`.
    pub on_surface: bool,
    /// Model terms of the equivalent control.
    pub form: EquivalentForm,
}

impl<T: Real> SecondOrderConfig<T> {
    /// The paper's surface gains `kp, ki, kd = 40, 2, 0.5` on the paper's
    /// model, with the given `beta`, `lambda1`, `ks`, `dt`, `u_max`,
    /// bumpless start and the derived equivalent control.
    pub fn paper(beta: T, lambda1: T, ks: T, dt: T, u_max: T) -> Self {
        Self {
            model: NominalModel::paper(),
            kp: T::c(40.0),
            ki: T::c(2.0),
            kd: T::c(0.5),
            beta,
            lambda1,
            ks,
            dt,
            u_max,
            bumpless: true,
            on_surface: false,
            form: EquivalentForm::Derived,
        }
    }
}

/// The start on the surface needs the bumpless start it refines and an
/// integral to place (`ki > 0`): [`Error::Inconsistent`](crate::Error::Inconsistent)
/// naming `on_surface` otherwise. A `const fn`, shared with the const
/// constructors.
pub(crate) const fn check_on_surface(
    on_surface: bool,
    bumpless: bool,
    ki_positive: bool,
) -> Result<()> {
    if on_surface && !bumpless {
        return Err(crate::Error::Inconsistent {
            name: "on_surface",
            why: "the start on the surface is a bumpless start: it needs bumpless = true",
        });
    }
    if on_surface && !ki_positive {
        return Err(crate::Error::Inconsistent {
            name: "on_surface",
            why: "the start on the surface places the error integral: it needs ki > 0",
        });
    }
    Ok(())
}

/// State of a [`SecondOrderSmc`]: 16 bytes in f32.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SecondOrderState<T> {
    /// Surface filter state (`z`, `s`).
    pub surface: PidSurfaceState<T>,
    /// Last command applied, V (held on a fault).
    pub last_u: T,
    /// False until the first good step.
    pub started: bool,
}

/// The most doublings of the step from `s` with which a re-tuning's
/// rebase looks for a bracket of its root (the first step is the bound of
/// `SecondOrderSmc::rebase_search`, which brackets it for every shipped law
/// with `lambda1 > 0`).
const REBASE_MAX_DOUBLINGS: u32 = 256;
/// The most law evaluations of a re-tuning's rebase in all: the start,
/// the doublings, and 63 within the bracket.
const REBASE_MAX_EVALS: u32 = 1 + REBASE_MAX_DOUBLINGS + 63;

/// A second-order SMC on the PID surface, generic over its equivalent-
/// control term `E` and switching function `W`. Use the aliases
/// [`Prrl2Smc`] and [`Eker2Smc`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderSmc<T, E, W> {
    pub(crate) plant: Plant<T>,
    pub(crate) surface: PidSurface<T>,
    pub(crate) term: E,
    pub(crate) w: W,
    pub(crate) lambda1: T,
    pub(crate) ks: T,
    pub(crate) inv_kd_cn: T,
    pub(crate) bn_used: T,
    pub(crate) bumpless: bool,
    pub(crate) on_surface: bool,
    pub(crate) state: SecondOrderState<T>,
    pub(crate) faults: FaultGuard,
    /// The inputs of the last good step, for a bumpless re-tuning.
    pub(crate) last_inputs: Inputs<T>,
}

impl<T: Copy> SecondOrderSmc<T, (), ()> {
    /// The controller with its equivalent-control term and switching
    /// function: the last step of every constructor, whose checked body
    /// builds the rest.
    pub(crate) const fn with_law<E, W>(self, term: E, w: W) -> SecondOrderSmc<T, E, W> {
        SecondOrderSmc {
            plant: self.plant,
            surface: self.surface,
            term,
            w,
            lambda1: self.lambda1,
            ks: self.ks,
            inv_kd_cn: self.inv_kd_cn,
            bn_used: self.bn_used,
            bumpless: self.bumpless,
            on_surface: self.on_surface,
            state: self.state,
            faults: self.faults,
            last_inputs: self.last_inputs,
        }
    }
}

/// The paper's controller: 2-SMC with the power rate reaching law and
/// `tanh` switching.
pub type Prrl2Smc<T> = SecondOrderSmc<T, ReachingTerm<PowerRate<T>>, Tanh<T>>;

/// The paper's controller at the designed `alpha = 1/2`, with the
/// exponent in the type ([`SqrtRate`]): the same numbers as [`Prrl2Smc`]
/// at `alpha = 0.5`, bit for bit, without a general power in its step (the
/// smaller firmware).
pub type Prrl2SmcSqrt<T> = SecondOrderSmc<T, ReachingTerm<SqrtRate<T>>, Tanh<T>>;

/// The paper's controller with the power rate law in its implicit
/// (backward Euler) discretisation: no numerical chattering in steady
/// state ([`crate::reaching::implicit`]).
pub type Prrl2SmcImplicit<T> = SecondOrderSmc<T, ReachingTerm<Implicit<PowerRate<T>, T>>, Tanh<T>>;

/// Eker's 2-SMC with switching function `W` ([`Sign`], Eq. 15, or
/// [`Tanh`], Eq. 17).
pub type Eker2Smc<T, W = Sign> = SecondOrderSmc<T, MeasuredRate, W>;

impl<T: Real, E: EquivalentTerm<T>, W: SwitchingFunction<T>> SecondOrderSmc<T, E, W> {
    /// Builds the controller from validated parameters: those of the
    /// plant (model, `dt`, `u_max`), of the surface ([`PidSurface::new`]),
    /// then `lambda1`, `ks` and `kd*cn`, then `on_surface`. The body is
    /// `new_const`'s ([`crate::const_build`]).
    pub fn new(config: SecondOrderConfig<T>, term: E, w: W) -> Result<Self> {
        Ok(T::second_order(&config)?.with_law(term, w))
    }

    /// The configuration the controller runs with (its equivalent-control
    /// term and switching function are [`term`](Self::term) and
    /// [`switching`](Self::switching)).
    pub fn config(&self) -> SecondOrderConfig<T> {
        SecondOrderConfig {
            model: self.plant.model,
            kp: self.surface.kp(),
            ki: self.surface.ki(),
            kd: self.surface.kd(),
            beta: self.surface.beta(),
            lambda1: self.lambda1,
            ks: self.ks,
            dt: self.plant.dt,
            u_max: self.plant.u_max,
            bumpless: self.bumpless,
            on_surface: self.on_surface,
            form: if self.bn_used == self.plant.model.bn {
                EquivalentForm::Derived
            } else {
                EquivalentForm::PrintedE12
            },
        }
    }

    /// The switching function.
    pub fn switching(&self) -> &W {
        &self.w
    }

    /// Live re-tuning: new gains (and term and switching function),
    /// validated as by [`new`](Self::new), whose errors name the parameter;
    /// on an error the controller is unchanged. The state is kept (the
    /// error integral `z` too), and the change is bumpless: the surface
    /// filter state `s` is moved to the value at which the new law, at the
    /// inputs of the last step, gives the command of the last step, so
    /// that the next command differs from the last only by what one sample
    /// of motion changes. A controller that has not started yet simply
    /// starts with the new gains. The fault policy is kept. The work is
    /// done here, between steps, so that the step itself carries no code
    /// for it.
    ///
    /// # Cost
    /// The construction of [`new`](Self::new) (one `exp_m1`), then the
    /// rebase: a root of `u(s) - last_u`, bracketed by one law evaluation
    /// at a bound (see `rebase_search` in the source) and found by regula
    /// falsi with the Anderson-Bjorck rule; a handful of law evaluations
    /// (3 to 10 mostly, at most 18 in this module's tests over every
    /// shipped law family in f32 and f64; at a jump of the law, where no
    /// `s` gives the last command, 41 in f32 and 89 in f64; at most 320 by
    /// construction). On the Cortex-M4F of `tests/embedded` (f32, the
    /// `RETUNE_*` cases, a re-tune of `lambda1` in the closed loop), a
    /// re-tune executes about 2,900 instructions for the PRRL 2-SMC,
    /// 1,500 for its implicit form and 760 for Eker's with `sign`, and
    /// its code with the functions it calls is 5.5 KB for the PRRL 2-SMC
    /// (the libm functions shared with the step included; 2.2 KB of it
    /// the construction, 3.3 KB the rebase). A controller stepped in an
    /// interrupt is re-tuned without a critical section around this work
    /// by [`retuned`](Self::retuned) on a copy, outside the interrupt,
    /// and [`adopt`](Self::adopt), a comparison and a copy, in the
    /// critical section.
    pub fn retune(&mut self, config: SecondOrderConfig<T>, term: E, w: W) -> Result<()> {
        *self = self.retuned(config, term, w)?;
        Ok(())
    }

    /// [`retune`](Self::retune) with new gains only (the same term and
    /// switching function).
    pub fn set_config(&mut self, config: SecondOrderConfig<T>) -> Result<()>
    where
        E: Clone,
        W: Clone,
    {
        self.retune(config, self.term.clone(), self.w.clone())
    }

    /// The controller that [`retune`](Self::retune) makes of this one,
    /// this one unchanged: the re-tuning prepared, to be taken over by
    /// [`adopt`](Self::adopt). For firmware that steps the controller in
    /// an interrupt: copy the controller in a critical section (a few
    /// dozen words), call `retuned` on the copy outside it, then
    /// [`adopt`](Self::adopt) the result in a critical section; when the
    /// interrupt has stepped the controller in between, `adopt` refuses
    /// and the copy is taken again.
    ///
    /// ```
    /// # use smc_core::{Controller, Design, Measurement, Prrl2Smc, Reference};
    /// let d = Design::<f32>::paper();
    /// let mut c = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
    /// c.step(&Reference::constant(1.0), &Measurement::full(0.2, 0.0));
    /// // outside the interrupt
    /// let snapshot = c; // in a critical section
    /// let mut cfg = snapshot.config();
    /// cfg.lambda1 *= 1.5;
    /// let prepared = snapshot.retuned_config(cfg).unwrap();
    /// // in a critical section: taken over unless c stepped since the copy
    /// assert!(c.adopt(prepared));
    /// assert_eq!(c.lambda1(), cfg.lambda1);
    /// ```
    pub fn retuned(&self, config: SecondOrderConfig<T>, term: E, w: W) -> Result<Self> {
        let mut next = self.rebuilt(config, term, w)?;
        if next.state.started
            && let Some(st) = next.rebased(&next.last_inputs)
        {
            next.state = st;
        }
        Ok(next)
    }

    /// [`retuned`](Self::retuned) with new gains only (the same term and
    /// switching function).
    pub fn retuned_config(&self, config: SecondOrderConfig<T>) -> Result<Self>
    where
        E: Clone,
        W: Clone,
    {
        self.retuned(config, self.term.clone(), self.w.clone())
    }

    /// Takes over `prepared`, a [`retuned`](Self::retuned) copy of this
    /// controller, if this one has not stepped since the copy (its error
    /// integral, last command, start flag and the inputs of its last step
    /// are those `prepared` was rebased on): then `true`. Otherwise `false`
    /// and this controller unchanged (prepare again from a fresh copy).
    /// The fault count of this controller is kept. The cost: a comparison
    /// of eight numbers and a copy of the controller.
    pub fn adopt(&mut self, prepared: Self) -> bool {
        let (a, b) = (&self.state, &prepared.state);
        let same = a.started == b.started
            && a.last_u == b.last_u
            && a.surface.z == b.surface.z
            && self.last_inputs == prepared.last_inputs;
        if same {
            *self = Self {
                faults: self.faults,
                ..prepared
            };
        }
        same
    }

    /// The controller of the new configuration with this one's state,
    /// fault count and last inputs, not yet rebased: the one
    /// [`new`](Self::new) builds, without computing the surface filter's
    /// decay again when `beta` and `dt` are unchanged.
    fn rebuilt(&self, config: SecondOrderConfig<T>, term: E, w: W) -> Result<Self> {
        Ok(Self {
            state: self.state,
            faults: self.faults,
            last_inputs: self.last_inputs,
            ..T::second_order_on(&config, &self.surface)?.with_law(term, w)
        })
    }

    /// Restores a state saved with [`state`](Self::state) (a hand-over
    /// from another controller of the same surface, say). Error:
    /// [`Error::NonFinite`](crate::Error::NonFinite) naming `state` for a
    /// non-finite `z`, `s` or `last_u`.
    pub fn set_state(&mut self, state: SecondOrderState<T>) -> Result<()> {
        let ok =
            state.surface.z.is_finite() && state.surface.s.is_finite() && state.last_u.is_finite();
        if !ok {
            return Err(crate::Error::NonFinite("state"));
        }
        self.state = state;
        Ok(())
    }

    fault_policy_methods!();

    /// The surface.
    pub fn surface(&self) -> &PidSurface<T> {
        &self.surface
    }
    /// The nominal model.
    pub fn model(&self) -> &NominalModel<T> {
        &self.plant.model
    }
    /// `lambda1`.
    pub fn lambda1(&self) -> T {
        self.lambda1
    }
    /// `ks`, V.
    pub fn ks(&self) -> T {
        self.ks
    }
    /// The current state.
    pub fn state(&self) -> &SecondOrderState<T> {
        &self.state
    }
    /// The equivalent-control term.
    pub fn term(&self) -> &E {
        &self.term
    }

    /// The law at one state: `(u_eq, u_sw, s, s')` before saturation;
    /// `None` for a NaN `s'`.
    #[inline(always)]
    fn law(&self, surface: &PidSurfaceState<T>, inp: &Inputs<T>) -> Option<(T, T, T, T)> {
        let (s, s_dot) = self.surface.evaluate(surface, inp.e, inp.e_dot);
        // `s'` enters the law; `sign` maps NaN to 0, so check it here
        if s_dot.is_nan() {
            return None;
        }
        let m = &self.plant.model;
        let model_terms = inp.r_ddot + m.an * inp.y_dot + self.bn_used * inp.y;
        let beta = self.surface.beta();
        let numerator = self.surface.ki() * inp.e
            + self.surface.kp() * inp.e_dot
            + self.surface.kd() * model_terms
            + self.term.term(beta, s, s_dot);
        let u_eq = numerator * self.inv_kd_cn;
        let u_sw = self.lambda1 * s + self.ks * self.w.eval(s_dot);
        Some((u_eq, u_sw, s, s_dot))
    }

    /// For a re-tuning: the state with `s` moved so that the law gives the
    /// last command at `inp`, `u(s) = last_u` (`z` kept); `None` when no
    /// such `s` is found (the state is then kept as it is). Once per
    /// re-tuning, never from a step. See [`rebase_search`](Self::rebase_search).
    fn rebased(&self, inp: &Inputs<T>) -> Option<SecondOrderState<T>> {
        let s = self.rebase_search(inp).0?;
        let mut st = self.state;
        st.surface.s = s;
        Some(st)
    }

    /// The root of `f(s) = u(s) - last_u` for [`rebased`](Self::rebased),
    /// and the number of law evaluations it took.
    ///
    /// With `z` held, `s' = sigma - beta s`, and the law is
    /// `u(s) = C + lambda1 s + TERM(s) / (kd Cn) + ks w(sigma - beta s)`:
    /// `lambda1 s` grows without bound, the term of every shipped law is
    /// non-decreasing in `s` (Eker's `beta^2 s - beta sigma`, the reaching
    /// law's `beta rate(s)`), and `ks w` changes by at most `2 ks`
    /// (`|w| <= 1`). So from `f(s0) < 0`, `f(s0 + (2 ks - f(s0)) / lambda1)
    /// >= 0`: one evaluation there brackets a root (mirrored for
    /// `f(s0) > 0`). When that does not bracket (`lambda1 = 0`, or a term
    /// that is not monotone), the step is doubled until it does, as far as
    /// [`REBASE_MAX_DOUBLINGS`] doublings. Within the bracket the root is
    /// found by regula falsi with the Anderson-Bjorck rule (when the same
    /// end is replaced twice in a row, the weight of the end kept is scaled
    /// by `1 - f_new / f_replaced`, or halved when that is not positive),
    /// and by the midpoint when the same end has been replaced three
    /// times in a row (where regula falsi creeps) or the interpolated
    /// point is not strictly inside: the bracket is kept, so the search
    /// cannot leave it. It stops at an `s` whose `|f|` is at the rounding
    /// of the law's terms, `eps (|u_eq| + |u_sw| + |last_u|)`; or, the end
    /// whose command is the closer taken, when the
    /// bracket is as narrow as `eps (|a| + |b| + w0)` (`w0` its width when
    /// found: a root at a jump of the law, which `sign` in the term makes,
    /// has no `s` closer), or after [`REBASE_MAX_EVALS`] evaluations in
    /// all. A law that is non-finite or has a NaN `s'` at a probed `s`
    /// gives `None`, as does a bracket not found.
    fn rebase_search(&self, inp: &Inputs<T>) -> (Option<T>, u32) {
        /// A bracket end: `s`, `f(s)`, and the weight regula falsi uses
        /// for `f(s)` (scaled down by the Anderson-Bjorck rule).
        #[derive(Clone, Copy)]
        struct End<T> {
            s: T,
            f: T,
            w: T,
        }
        let target = self.state.last_u;
        let s0 = self.state.surface.s;
        let half = T::c(0.5);
        // the ends with f < 0 and f > 0 seen so far, the side replaced
        // last (-1, +1; 0 before any)
        let (mut neg, mut pos): (Option<End<T>>, Option<End<T>>) = (None, None);
        let mut last_side = 0i8;
        // how often in a row the same end was replaced; the bracket's
        // width when it was found
        let (mut streak, mut width0) = (0u32, T::zero());
        let (mut dir, mut step) = (T::zero(), T::zero());
        let mut doublings = 0u32;
        let mut x = s0;
        let mut evals = 0u32;
        while evals < REBASE_MAX_EVALS {
            evals += 1;
            // the one evaluation of the law
            let surface = PidSurfaceState {
                s: x,
                ..self.state.surface
            };
            let Some((u_eq, u_sw, _, _)) = self.law(&surface, inp) else {
                return (None, evals);
            };
            let fx = u_eq + u_sw - target;
            if !fx.is_finite() {
                return (None, evals);
            }
            if fx.abs() <= T::epsilon() * (u_eq.abs() + u_sw.abs() + target.abs()) {
                return (Some(x), evals);
            }
            if evals == 1 {
                // step against the sign of f, first as far as the bound
                dir = if fx > T::zero() { -T::one() } else { T::one() };
                let bound = (self.ks + self.ks + fx.abs()) / self.lambda1;
                step = if bound.is_finite() && bound > T::zero() {
                    bound
                } else {
                    s0.abs().max(T::c(1e-6))
                };
            }
            let side = if fx > T::zero() { 1 } else { -1 };
            let new = End { s: x, f: fx, w: fx };
            // Anderson-Bjorck: the end kept a second time weighs less
            let (kept, replaced) = if side > 0 {
                (&mut neg, pos)
            } else {
                (&mut pos, neg)
            };
            if side == last_side {
                streak += 1;
                if let (Some(k), Some(r)) = (kept, replaced) {
                    let m = T::one() - fx / r.f;
                    k.w = k.w * if m > T::zero() { m } else { half };
                }
            } else {
                streak = 0;
            }
            if side > 0 {
                pos = Some(new);
            } else {
                neg = Some(new);
            }
            last_side = side;
            x = match (neg, pos) {
                (Some(n), Some(p)) => {
                    let (a, b) = if n.s < p.s { (n.s, p.s) } else { (p.s, n.s) };
                    if width0 == T::zero() {
                        width0 = b - a;
                    }
                    if b - a <= T::epsilon() * (a.abs() + b.abs() + width0) {
                        break;
                    }
                    let mid = a * half + b * half;
                    let t = n.w / (n.w - p.w);
                    let rf = n.s + t * (p.s - n.s);
                    if streak < 2 && rf > a && rf < b {
                        rf
                    } else if mid > a && mid < b {
                        mid
                    } else {
                        break;
                    }
                }
                _ => {
                    if doublings >= REBASE_MAX_DOUBLINGS {
                        return (None, evals);
                    }
                    let s1 = s0 + dir * step;
                    step = step + step;
                    doublings += 1;
                    s1
                }
            };
        }
        match (neg, pos) {
            (Some(n), Some(p)) => (Some(if n.f.abs() <= p.f.abs() { n.s } else { p.s }), evals),
            _ => (None, evals),
        }
    }

    /// The step from surface state `surface` (`status` so far): on
    /// success the new state is stored and the output returned; `None`,
    /// with nothing changed, for a NaN `s'` or command or a non-finite
    /// next state. The common sample (command within the limits) runs
    /// straight through; a saturated one takes [`saturated`]
    /// (Self::saturated), out of line. The next state is chosen by a
    /// branch on the command, not selected by it, so that on a processor
    /// that speculates it stays off the critical path of the square root
    /// and the `tanh` of the law. Inlined into [`run`](Self::run), its one
    /// caller, which saves a call and the trip of the command through
    /// memory (on the Cortex-M4F of `tests/embedded`, 19 instructions of
    /// 244 per step with the call). Inlining changes no result (Rust
    /// neither contracts nor reorders floating-point operations).
    #[inline(always)]
    fn attempt(
        &mut self,
        surface: PidSurfaceState<T>,
        mut status: Status,
        inp: &Inputs<T>,
    ) -> Option<Output<T>> {
        let (u_eq, u_sw, s, s_dot) = self.law(&surface, inp)?;
        let u_raw = u_eq + u_sw;
        let u_max = self.plant.u_max;
        let (u, next) = if u_raw <= u_max && u_raw >= -u_max {
            let mut next = surface;
            self.surface
                .advance(&mut next, inp.e, inp.e_dot, Windup::FREE);
            (u_raw, next)
        } else if u_raw.is_nan() {
            return None;
        } else {
            let (u, sat, next) = self.saturated(surface, inp.e, inp.e_dot, u_raw);
            status.insert(sat);
            (u, next)
        };
        if !crate::real::all_finite([next.s, next.z]) {
            return None;
        }
        self.state = SecondOrderState {
            surface: next,
            last_u: u,
            started: true,
        };
        self.last_inputs = *inp;
        self.faults.clear();
        Some(inp.output(u, u_eq, u_sw, s, s_dot, status))
    }

    /// The step on checked inputs: the law (one attempt) from the current
    /// state, or from the start state when `fresh` or not started; should
    /// that fail, once more from a fresh state ([`retry`](Self::retry)).
    /// The law is inlined here, at one place, and the output is written
    /// straight to the caller's (no `Option` of it to copy, no inputs
    /// stored for a call). On a bare-metal target (`target_os = "none"`)
    /// out of line, so that it exists once in the firmware however many
    /// callers the step has; the second attempt calls it again through
    /// the cold `retry` rather than in a loop, which would have the
    /// optimiser peel the loop (the law twice) or hoist the parameters'
    /// loads out of it (spilled to the stack on every step).
    #[cfg_attr(target_os = "none", inline(never))]
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn run(&mut self, inp: &Inputs<T>, fresh: bool) -> Output<T> {
        let fresh = fresh || !self.state.started;
        let (surface, status) = if fresh {
            (self.started_state(inp.e, inp.e_dot), Status::STARTED)
        } else {
            (self.state.surface, Status::NONE)
        };
        if let Some(out) = self.attempt(surface, status, inp) {
            return out;
        }
        if fresh {
            return self.faults.output(self.state.last_u);
        }
        self.retry(inp)
    }

    /// The second attempt of a step, from a fresh state, as after
    /// [`reset`](Controller::reset) (`Status::STARTED`): a state that would
    /// overflow (`z`, `s` integrated from huge but finite past samples) or
    /// a NaN command must not fault every later step too. Cold.
    #[cold]
    #[inline(never)]
    fn retry(&mut self, inp: &Inputs<T>) -> Output<T> {
        self.run(inp, true)
    }

    /// The bumpless (or zero) initial surface state for the first sample.
    /// Cold: once per start.
    #[cold]
    #[inline(never)]
    fn started_state(&self, e: T, e_dot: T) -> PidSurfaceState<T> {
        let mut surface = PidSurfaceState::default();
        if self.on_surface {
            self.surface.start_on_surface(&mut surface, e, e_dot);
        } else if self.bumpless {
            self.surface.start(&mut surface, e, e_dot);
        }
        surface
    }

    /// A command outside `[-u_max, u_max]` (not NaN): the clamped command,
    /// its status and the next surface state under anti-windup. Out of
    /// line: the transient's path, not the steady state's.
    #[cold]
    #[inline(never)]
    fn saturated(
        &self,
        surface: PidSurfaceState<T>,
        e: T,
        e_dot: T,
        u_raw: T,
    ) -> (T, Status, PidSurfaceState<T>) {
        let u_max = self.plant.u_max;
        let u = clamp_sym(u_raw, u_max);
        let mut status = Status::SATURATED;
        let mut next = surface;
        let windup = Windup::from_command(u_raw, u_max);
        if self.surface.advance(&mut next, e, e_dot, windup) {
            status.insert(Status::WINDUP_HELD);
        }
        (u, status, next)
    }
}

impl<T: Real> Prrl2Smc<T> {
    /// The PRRL 2-SMC with reaching gain `k > 0`, exponent `alpha` in
    /// `(0, 1)` and `tanh` width `omega > 0` (units of `s'`).
    pub fn prrl(config: SecondOrderConfig<T>, k: T, alpha: T, omega: T) -> Result<Self> {
        Self::new(
            config,
            ReachingTerm(PowerRate::new(k, alpha)?),
            Tanh::new(omega)?,
        )
    }
}

impl<T: Real> Prrl2Smc<T> {
    /// [`retune`](SecondOrderSmc::retune) of the PRRL 2-SMC: new gains,
    /// reaching gain `k`, exponent `alpha` and `tanh` width `omega`,
    /// validated as by [`prrl`](Self::prrl); bumpless.
    pub fn retune_prrl(
        &mut self,
        config: SecondOrderConfig<T>,
        k: T,
        alpha: T,
        omega: T,
    ) -> Result<()> {
        self.retune(
            config,
            ReachingTerm(PowerRate::new(k, alpha)?),
            Tanh::new(omega)?,
        )
    }
}

impl<T: Real> Prrl2SmcImplicit<T> {
    /// The PRRL 2-SMC with the power rate law in its implicit
    /// discretisation at the controller's sample period
    /// ([`Implicit`]); the parameters as for
    /// [`Prrl2Smc::prrl`].
    pub fn prrl_implicit(config: SecondOrderConfig<T>, k: T, alpha: T, omega: T) -> Result<Self> {
        let law = Implicit::new(PowerRate::new(k, alpha)?, config.dt)?;
        Self::new(config, ReachingTerm(law), Tanh::new(omega)?)
    }
}

impl<T: Real> Prrl2SmcSqrt<T> {
    /// The PRRL 2-SMC at `alpha = 1/2` with reaching gain `k > 0` and
    /// `tanh` width `omega > 0`.
    pub fn prrl_sqrt(config: SecondOrderConfig<T>, k: T, omega: T) -> Result<Self> {
        Self::new(config, ReachingTerm(SqrtRate::new(k)?), Tanh::new(omega)?)
    }
}

impl<T: Real, W: SwitchingFunction<T>> Eker2Smc<T, W> {
    /// Eker's 2-SMC with switching function `w`.
    pub fn eker(config: SecondOrderConfig<T>, w: W) -> Result<Self> {
        Self::new(config, MeasuredRate, w)
    }
}

impl<T: Real, E: EquivalentTerm<T>, W: SwitchingFunction<T>> Controller<T>
    for SecondOrderSmc<T, E, W>
{
    /// One sample: the law (one attempt) from the current
    /// state (or, at the first sample, from the start state), and, should
    /// that fail, once more from a fresh state, as after
    /// [`reset`](Controller::reset) (`Status::STARTED`): a state that
    /// would overflow (`z`, `s` integrated from huge but finite past
    /// samples) or a NaN command must not fault every later step too.
    /// Only when the fresh state fails as well is the step a fault.
    /// Inlined into its caller off bare metal (as its `attempt`
    /// is into it): in the simulation loop that saves the call and the
    /// trip of the output through memory, 68 to 64 ns per closed-loop
    /// step (`benches/examples/sim_loop.rs`, recording y and u).
    #[cfg_attr(target_os = "none", inline)]
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        match read_inputs(reference, measurement) {
            Some(inp) => self.run(&inp, false),
            None => self.faults.output(self.state.last_u),
        }
    }
    super::common::reset_and_timing!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::switching::Tanh;

    fn config<T: Real>() -> SecondOrderConfig<T> {
        SecondOrderConfig::paper(T::c(10.0), T::c(0.05), T::c(0.5), T::c(1e-4), T::c(12.0))
    }
    fn prrl<T: Real>() -> Prrl2Smc<T> {
        Prrl2Smc::prrl(config(), T::c(20.0), T::c(0.5), T::c(50.0)).unwrap()
    }
    fn close<T: Real>(a: T, b: f64, tol: f64) -> bool {
        (a.to_f64_lossless() - b).abs() <= tol * (1.0 + b.abs())
    }

    /// Expected values computed by hand (in f64, see the formulas in the
    /// module docs) for: e = 1, e' = 0 at start, then y = 0.01, y' = 2.
    fn prrl_two_steps<T: Real>(tol: f64) {
        let mut c = prrl::<T>();
        let r = Reference::constant(T::one());
        let o = c.step(&r, &Measurement::full(T::zero(), T::zero()));
        // bumpless: s = kp e / beta = 4, s' = 0
        assert!(close(o.s, 4.0, tol) && close(o.s_dot, 0.0, tol));
        // u_eq = (ki e + beta k sqrt(4)) / (kd Cn) = 402 / 322.0498354...
        assert!(close(o.u_eq, 1.248_254_014_598_540_1, tol), "{:?}", o.u_eq);
        assert!(close(o.u_sw, 0.2, tol));
        assert!(close(o.u, 1.448_254_014_598_54, tol));
        assert!(o.status.contains(Status::STARTED));
        assert!(!o.status.contains(Status::SATURATED));
        let o = c.step(&r, &Measurement::full(T::c(0.01), T::c(2.0)));
        assert!(close(o.s, 4.0, tol));
        assert!(close(o.s_dot, -1.3998, tol));
        assert!(close(o.u_eq, 1.378_858_579_075_426, tol), "{:?}", o.u_eq);
        assert!(close(o.u_sw, 0.186_005_655_952_715_73, tol));
        assert!(close(o.u, 1.564_864_235_028_141_6, tol));
        assert!(o.status.is_empty());
    }

    crate::real::test_in_f32_and_f64! {
        prrl_hand_computed => prrl_two_steps(2e-5, 1e-12);
    }

    #[test]
    fn eker_and_printed_hand_computed() {
        let r = Reference::constant(1.0_f64);
        let mut eker = Eker2Smc::eker(config::<f64>(), Tanh::new(50.0).unwrap()).unwrap();
        eker.step(&r, &Measurement::full(0.0, 0.0));
        let o = eker.step(&r, &Measurement::full(0.01, 2.0));
        assert!(close(o.u_eq, 0.180_280_106_082_725_13, 1e-12), "{}", o.u_eq);
        assert!(close(o.u, 0.366_285_762_035_440_83, 1e-12));
        let mut cfg = config::<f64>();
        cfg.form = EquivalentForm::PrintedE12;
        let mut printed = Prrl2Smc::prrl(cfg, 20.0, 0.5, 50.0).unwrap();
        printed.step(&r, &Measurement::full(0.0, 0.0));
        let o = printed.step(&r, &Measurement::full(0.01, 2.0));
        assert!(close(o.u_eq, 1.366_693_128_953_771_4, 1e-12), "{}", o.u_eq);
        // Eker with sign: u_sw = lambda1 s + ks sign(s')
        let mut eker = Eker2Smc::eker(config::<f64>(), Sign).unwrap();
        eker.step(&r, &Measurement::full(0.0, 0.0));
        let o = eker.step(&r, &Measurement::full(0.01, 2.0));
        assert!(close(o.u_sw, 0.05 * 4.0 - 0.5, 1e-12));
    }

    #[test]
    fn non_bumpless_start_enters_with_s_dot_kp_e() {
        let mut cfg = config::<f64>();
        cfg.bumpless = false;
        let mut c = Prrl2Smc::prrl(cfg, 20.0, 0.5, 50.0).unwrap();
        let o = c.step(&Reference::constant(1.0), &Measurement::full(0.0, 0.0));
        assert_eq!(o.s, 0.0);
        assert!(close(o.s_dot, 40.0, 1e-15));
    }

    #[test]
    fn saturation_and_anti_windup() {
        let mut c = prrl::<f64>();
        // a 100 krpm step demands far more than 12 V
        let r = Reference::constant(100.0);
        let m = Measurement::full(0.0, 0.0);
        let o = c.step(&r, &m);
        assert_eq!(o.u, 12.0);
        assert!(o.status.contains(Status::SATURATED | Status::WINDUP_HELD));
        let held = *c.state();
        for _ in 0..1000 {
            let o = c.step(&r, &m);
            assert_eq!(o.u, 12.0);
        }
        // e > 0 drives z and s up; both held at their values
        assert_eq!(c.state().surface.z, held.surface.z);
        assert!(c.state().surface.s <= held.surface.s);
        // once the error reverses, the integrators move down again at once
        c.step(&Reference::constant(0.0), &Measurement::full(1.0, 0.0));
        assert!(c.state().surface.z < held.surface.z);
        assert!(c.state().surface.s < held.surface.s);
    }

    #[test]
    fn faults_hold_the_last_command_and_recover() {
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for x in bad {
            let mut c = prrl::<f64>();
            let r = Reference::constant(1.0);
            let good = c.step(&r, &Measurement::full(0.0, 0.0));
            let before = *c.state();
            let inputs = [
                (Reference::constant(x), Measurement::full(0.0, 0.0)),
                (Reference::new(1.0, x, 0.0), Measurement::full(0.0, 0.0)),
                (Reference::new(1.0, 0.0, x), Measurement::full(0.0, 0.0)),
                (r, Measurement::full(x, 0.0)),
                (r, Measurement::full(0.0, x)),
                (r, Measurement::speed(0.0)),
            ];
            for (ri, mi) in inputs {
                let o = c.step(&ri, &mi);
                assert_eq!(o.u, good.u);
                assert!(o.status.contains(Status::FAULT));
                assert!(o.s.is_finite() && o.u_eq.is_finite());
                assert_eq!(*c.state(), before);
            }
            let o = c.step(&r, &Measurement::full(0.0, 0.0));
            assert!(!o.status.contains(Status::FAULT));
            assert!(o.u.is_finite());
        }
    }

    /// A closed loop on the nominal model (RK4, one step per sample) to a
    /// steady state at 1 krpm under a constant load, then new gains: the
    /// command is continuous across the change (to rounding), the error
    /// integral is kept, and the loop goes on to the set point with the
    /// new gains. Without the rebase (the new controller handed the old
    /// state as it is) the command jumps.
    fn retune_is_bumpless<T: Real>(tol: f64) {
        let d = crate::Design::<T>::paper();
        let mut c = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
        assert_eq!(d.spec.model, NominalModel::paper());
        let (mut y, mut v) = (T::zero(), T::zero());
        let load = T::c(-300.0);
        let step = |c: &mut Prrl2Smc<T>, y: &mut T, v: &mut T| plant_step(c, y, v, load);
        let mut last = Output::default();
        for _ in 0..3000 {
            last = step(&mut c, &mut y, &mut v);
        }
        let mut new_cfg = c.config();
        assert_eq!(new_cfg, d.second_order());
        new_cfg.kp = T::c(55.0);
        new_cfg.lambda1 = new_cfg.lambda1 * T::c(1.5);
        new_cfg.ks = new_cfg.ks * T::c(0.8);
        // the unbumped alternative: a new controller with the old state
        let mut jumpy = Prrl2Smc::prrl(new_cfg, d.k * T::c(1.3), d.alpha, d.omega).unwrap();
        jumpy.set_state(*c.state()).unwrap();
        let (mut yj, mut vj) = (y, v);
        let jump = step(&mut jumpy, &mut yj, &mut vj).u - last.u;

        let z = c.state().surface.z;
        c.retune_prrl(new_cfg, d.k * T::c(1.3), d.alpha, d.omega)
            .unwrap();
        assert_eq!(c.config(), new_cfg);
        assert_eq!(c.state().surface.z, z, "the integral is kept by the retune");
        let after = step(&mut c, &mut y, &mut v);
        let du = (after.u - last.u).to_f64_lossless().abs();
        // the rebase solves u(s) = last u at the last step's inputs: the
        // next command differs by one sample of motion only (at this steady
        // state, below 1e-4 V), where keeping the old state jumps by 0.22 V
        assert!(du < tol, "bumpless: |du| = {du} V");
        assert!(
            jump.to_f64_lossless().abs() > 100.0 * du.max(1e-6),
            "the unbumped jump {jump:?} vs {du}"
        );
        for _ in 0..5000 {
            last = step(&mut c, &mut y, &mut v);
        }
        assert!((y - T::one()).abs() < T::c(5e-3), "{y:?} {last:?}");
        // a bad configuration is refused and changes nothing
        let before = c;
        let mut bad = new_cfg;
        bad.kd = T::zero();
        assert_eq!(c.set_config(bad), Err(crate::Error::NotPositive("kd")));
        assert_eq!(c, before);
        assert_eq!(
            c.set_state(SecondOrderState {
                last_u: T::nan(),
                ..*c.state()
            }),
            Err(crate::Error::NonFinite("state"))
        );
    }

    crate::real::test_in_f32_and_f64! {
        live_retune_is_bumpless => retune_is_bumpless(1e-4, 1e-4);
    }

    /// The most law evaluations a rebase takes in the tests below.
    const REBASE_EVALS_BOUND: u32 = 18;

    /// One closed-loop sample on the nominal model (RK4, one step per
    /// sample) at 1 krpm under the load `load`.
    fn plant_step<T: Real, C: Controller<T>>(
        c: &mut C,
        y: &mut T,
        v: &mut T,
        load: T,
    ) -> Output<T> {
        let m = NominalModel::<T>::paper();
        let h = c.dt();
        let o = c.step(&Reference::constant(T::one()), &Measurement::full(*y, *v));
        let f = |y: T, v: T| (v, m.accel(y, v, o.u, load));
        let (k1y, k1v) = f(*y, *v);
        let half = h * T::c(0.5);
        let (k2y, k2v) = f(*y + half * k1y, *v + half * k1v);
        let (k3y, k3v) = f(*y + half * k2y, *v + half * k2v);
        let (k4y, k4v) = f(*y + h * k3y, *v + h * k3v);
        let sixth = h / T::c(6.0);
        *y = *y + sixth * (k1y + T::c(2.0) * k2y + T::c(2.0) * k3y + k4y);
        *v = *v + sixth * (k1v + T::c(2.0) * k2v + T::c(2.0) * k3v + k4v);
        o
    }

    /// The re-tunings every law is checked with: `lambda1` alone (up,
    /// down, to 0), `lambda1` and `ks`, and the surface (`kp`, `beta`).
    fn retunings<T: Real>(c: SecondOrderConfig<T>) -> [SecondOrderConfig<T>; 6] {
        // (`lambda1 = 0` leaves a root only where the term grows without
        // bound in `s`: the callers of a bounded law skip it)
        let with = |f: &dyn Fn(&mut SecondOrderConfig<T>)| {
            let mut n = c;
            f(&mut n);
            n
        };
        [
            with(&|n| n.lambda1 = n.lambda1 * T::c(1.5)),
            with(&|n| n.lambda1 = n.lambda1 * T::c(0.3)),
            with(&|n| n.lambda1 = T::zero()),
            with(&|n| {
                n.lambda1 = n.lambda1 * T::c(2.0);
                n.ks = n.ks * T::c(3.0);
            }),
            with(&|n| n.ks = T::zero()),
            with(&|n| {
                n.kp = n.kp * T::c(1.3);
                n.beta = n.beta * T::c(1.2);
            }),
        ]
    }

    /// `c` (a law with its term and switching function) driven from rest
    /// in closed loop and re-tuned at samples of the transient
    /// (saturated), of the approach and of the steady state: after each
    /// re-tuning the new law at the last step's inputs gives the last
    /// command to `8 eps (|u_eq| + |u_sw| + |u|)` (the rounding of the
    /// law's terms), in at most [`REBASE_EVALS_BOUND`] law evaluations;
    /// and `retune`, `retuned` + `adopt` and `set_config` agree.
    fn check_rebase<T: Real, E: EquivalentTerm<T> + Clone, W: SwitchingFunction<T> + Clone>(
        mut c: SecondOrderSmc<T, E, W>,
        what: &str,
    ) -> u32 {
        let bounded = what.starts_with("constant rate");
        let (mut y, mut v) = (T::zero(), T::zero());
        let mut most = 0;
        let mut done = 0;
        for at in [3, 40, 400, 3000] {
            while done < at {
                plant_step(&mut c, &mut y, &mut v, T::c(-300.0));
                done += 1;
            }
            for cfg in retunings(c.config()) {
                if bounded && cfg.lambda1 == T::zero() {
                    continue;
                }
                let next = c.rebuilt(cfg, c.term.clone(), c.w.clone()).unwrap();
                let (found, evals) = next.rebase_search(&next.last_inputs);
                assert!(found.is_some(), "{what} at {at}: no root for {cfg:?}");
                assert!(
                    evals <= REBASE_EVALS_BOUND,
                    "{what} at {at}: {evals} law evaluations for {cfg:?}"
                );
                most = most.max(evals);
                let mut r = c.clone();
                r.set_config(cfg).unwrap();
                let (u_eq, u_sw, _, _) = r.law(&r.state.surface, &r.last_inputs).unwrap();
                let u = c.state.last_u;
                let tol = T::c(8.0) * T::epsilon() * (u_eq.abs() + u_sw.abs() + u.abs());
                assert!(
                    (u_eq + u_sw - u).abs() <= tol,
                    "{what} at {at}: u {:?} vs last {u:?} for {cfg:?}",
                    u_eq + u_sw
                );
                assert_eq!(r.state.surface.s, found.unwrap());
                assert_eq!(r.state.surface.z, c.state.surface.z);
                let mut a = c.clone();
                assert!(a.adopt(c.retuned_config(cfg).unwrap()));
                assert_eq!(a.state, r.state, "{what}: retuned + adopt is retune");
                assert_eq!(a.config(), r.config());
            }
        }
        most
    }

    fn rebase_every_law<T: Real>() {
        use crate::reaching::{ConstantRate, DoublePower, Exponential};
        use crate::switching::{Saturation, Smooth};
        let cfg = crate::Design::<T>::paper().second_order();
        let d = crate::Design::<T>::paper();
        let (k, alpha, omega) = (d.k, d.alpha, d.omega);
        let tanh = Tanh::new(omega).unwrap();
        let mut most = [0u32; 12];
        most[0] = check_rebase(Prrl2Smc::prrl(cfg, k, alpha, omega).unwrap(), "PRRL");
        most[1] = check_rebase(
            Prrl2Smc::prrl(cfg, k, T::c(0.7), omega).unwrap(),
            "PRRL alpha 0.7",
        );
        most[2] = check_rebase(Prrl2SmcSqrt::prrl_sqrt(cfg, k, omega).unwrap(), "PRRL sqrt");
        most[3] = check_rebase(
            Prrl2SmcImplicit::prrl_implicit(cfg, k, alpha, omega).unwrap(),
            "PRRL implicit",
        );
        most[4] = check_rebase(Eker2Smc::eker(cfg, Sign).unwrap(), "Eker sign");
        most[5] = check_rebase(Eker2Smc::eker(cfg, tanh).unwrap(), "Eker tanh");
        let reaching = |law| SecondOrderSmc::new(cfg, ReachingTerm(law), tanh).unwrap();
        most[6] = check_rebase(
            reaching(ConstantRate::new(T::c(5.0), Saturation::new(T::c(0.01)).unwrap()).unwrap()),
            "constant rate, saturation",
        );
        most[7] = check_rebase(
            SecondOrderSmc::new(
                cfg,
                ReachingTerm(
                    Exponential::new(T::c(2.0), T::c(30.0), Saturation::new(T::c(0.1)).unwrap())
                        .unwrap(),
                ),
                Smooth::new(T::c(5.0)).unwrap(),
            )
            .unwrap(),
            "exponential, smooth switching",
        );
        most[8] = check_rebase(
            SecondOrderSmc::new(
                cfg,
                ReachingTerm(DoublePower::new(T::c(2.0), T::c(1.5), k, T::c(0.5)).unwrap()),
                tanh,
            )
            .unwrap(),
            "double power",
        );
        most[9] = check_rebase(
            SecondOrderSmc::new(
                cfg,
                ReachingTerm(
                    Implicit::new(
                        DoublePower::new(T::c(2.0), T::c(1.5), k, T::c(0.5)).unwrap(),
                        cfg.dt,
                    )
                    .unwrap(),
                ),
                tanh,
            )
            .unwrap(),
            "implicit double power",
        );
        let mut printed = cfg;
        printed.form = EquivalentForm::PrintedE12;
        most[10] = check_rebase(
            Prrl2Smc::prrl(printed, k, alpha, omega).unwrap(),
            "PRRL printed",
        );
        let mut on = cfg;
        on.on_surface = true;
        most[11] = check_rebase(
            Prrl2Smc::prrl(on, k, alpha, omega).unwrap(),
            "PRRL on surface",
        );
        std::eprintln!("law evaluations per rebase, most: {most:?}");
    }

    crate::real::test_in_f32_and_f64! {
        rebase_gives_the_last_command_for_every_law => rebase_every_law;
    }

    /// A last command inside a jump of the law (the constant rate law's
    /// `eps sign(s)` in the term, a jump of `2 beta eps / (kd Cn)` at
    /// `s = 0`): no `s` gives it, and the rebase takes the end of the
    /// narrowest bracket whose command is the closer, in a bounded number
    /// of evaluations.
    fn rebase_at_a_jump<T: Real>(most_evals: u32) {
        use crate::reaching::ConstantRate;
        // u(s) = C + lambda1 s + beta eps sign(s) / (kd Cn), increasing
        let mut cfg = crate::Design::<T>::paper().second_order();
        cfg.ks = T::zero();
        cfg.lambda1 = T::one();
        let eps = T::c(5.0);
        let law = ReachingTerm(ConstantRate::new(eps, Sign).unwrap());
        let mut c = SecondOrderSmc::new(cfg, law, Sign).unwrap();
        let (mut y, mut v) = (T::zero(), T::zero());
        for _ in 0..400 {
            plant_step(&mut c, &mut y, &mut v, T::c(-300.0));
        }
        // a last command a quarter of the jump above its middle, u(0)
        let jump = T::c(2.0) * cfg.beta * eps / (cfg.kd * cfg.model.cn);
        let mut at0 = c.state;
        at0.surface.s = T::zero();
        let (u_eq, u_sw, _, _) = c.law(&at0.surface, &c.last_inputs).unwrap();
        let st = SecondOrderState {
            last_u: u_eq + u_sw + jump * T::c(0.25),
            ..c.state
        };
        c.set_state(st).unwrap();
        let mut new_cfg = cfg;
        new_cfg.kp = new_cfg.kp * T::c(1.1);
        let next = c.rebuilt(new_cfg, c.term, c.w).unwrap();
        let (found, evals) = next.rebase_search(&next.last_inputs);
        let s = found.unwrap();
        assert!(evals <= most_evals, "{evals}");
        // at the jump: s within rounding of 0, the command within the jump
        assert!(
            s.abs() <= T::epsilon() * (st.surface.s.abs() + T::one()),
            "{s:?}"
        );
        let mut r = c;
        r.set_config(new_cfg).unwrap();
        let (u_eq, u_sw, _, _) = r.law(&r.state.surface, &r.last_inputs).unwrap();
        let miss = (u_eq + u_sw - st.last_u).abs();
        assert!(
            miss > jump * T::c(0.2) && miss <= jump * T::c(0.5),
            "{miss:?} {jump:?}"
        );
    }

    crate::real::test_in_f32_and_f64! {
        rebase_at_a_jump_takes_the_closer_end => rebase_at_a_jump(48, 96);
    }

    /// A rebase without a root to find keeps the state: the law's command
    /// bounded below the target (no `lambda1`, no `s` in the term: a
    /// constant rate law, `ks` = 0 would make `u` constant in `s`).
    #[test]
    fn rebase_without_a_root_keeps_the_state() {
        use crate::reaching::ConstantRate;
        let mut cfg = config::<f64>();
        cfg.lambda1 = 0.0;
        cfg.ks = 0.0;
        let law = ReachingTerm(ConstantRate::new(1.0, Sign).unwrap());
        let mut c = SecondOrderSmc::new(cfg, law, Sign).unwrap();
        let r = Reference::constant(1.0);
        c.step(&r, &Measurement::full(0.0, 0.0));
        c.step(&r, &Measurement::full(0.01, 2.0));
        let before = *c.state();
        // u(s) takes two values (the sign of s): a last command between
        // them has no root
        let mut st = before;
        st.last_u += 1e-3;
        c.set_state(st).unwrap();
        let (found, evals) = c.rebase_search(&c.last_inputs);
        assert_eq!(found, None);
        assert!(evals <= REBASE_MAX_EVALS);
        let mut cfg2 = cfg;
        cfg2.kp = 41.0;
        c.set_config(cfg2).unwrap();
        assert_eq!(c.state().surface, st.surface);
    }

    /// `adopt` refuses a prepared re-tuning once the controller has
    /// stepped since the copy, and keeps the controller as it is.
    #[test]
    fn adopt_refuses_a_stale_preparation() {
        let mut c = prrl::<f64>();
        let r = Reference::constant(1.0);
        c.step(&r, &Measurement::full(0.0, 0.0));
        let snapshot = c;
        let mut cfg = snapshot.config();
        cfg.lambda1 = 0.2;
        let prepared = snapshot.retuned_config(cfg).unwrap();
        c.step(&r, &Measurement::full(0.01, 2.0));
        let before = c;
        assert!(!c.adopt(prepared));
        assert_eq!(c, before);
        // a faulted step changes no state: the preparation still holds
        let prepared = c.retuned_config(cfg).unwrap();
        let o = c.step(&Reference::constant(f64::NAN), &Measurement::full(0.0, 0.0));
        assert!(o.status.contains(Status::FAULT));
        let faults = c.faults;
        assert!(c.adopt(prepared));
        assert_eq!(c.lambda1(), 0.2);
        assert_eq!(c.faults, faults);
    }

    #[test]
    fn huge_finite_inputs_stay_bounded() {
        let mut c = prrl::<f32>();
        for y in [3e38_f32, -3e38, 1e30, f32::MIN_POSITIVE / 2.0] {
            let o = c.step(
                &Reference::new(-3e38, 3e38, 3e38),
                &Measurement::full(y, -y),
            );
            assert!(o.u.is_finite() && o.u.abs() <= 12.0, "{o:?}");
        }
    }

    #[test]
    fn fault_before_start_defers_bumpless_start() {
        let mut c = prrl::<f64>();
        let o = c.step(&Reference::constant(f64::NAN), &Measurement::full(0.0, 0.0));
        assert_eq!(o.u, 0.0);
        assert!(!c.state().started);
        let o = c.step(&Reference::constant(1.0), &Measurement::full(0.0, 0.0));
        assert!(o.status.contains(Status::STARTED));
        assert!(close(o.s, 4.0, 1e-15));
    }

    #[test]
    fn reset_restarts() {
        let mut c = prrl::<f64>();
        let r = Reference::constant(1.0);
        let first = c.step(&r, &Measurement::full(0.0, 0.0));
        c.step(&r, &Measurement::full(0.2, 5.0));
        c.reset();
        assert_eq!(c.step(&r, &Measurement::full(0.0, 0.0)), first);
    }

    #[test]
    fn rejects_bad_parameters() {
        use crate::Error;
        let bad = |f: fn(&mut SecondOrderConfig<f64>)| {
            let mut cfg = config::<f64>();
            f(&mut cfg);
            Prrl2Smc::prrl(cfg, 20.0, 0.5, 50.0).unwrap_err()
        };
        assert_eq!(bad(|c| c.dt = 0.0), Error::NotPositive("dt"));
        assert_eq!(bad(|c| c.u_max = -1.0), Error::NotPositive("u_max"));
        assert_eq!(bad(|c| c.u_max = f64::INFINITY), Error::NonFinite("u_max"));
        assert_eq!(bad(|c| c.beta = 0.0), Error::NotPositive("beta"));
        assert_eq!(bad(|c| c.kd = 0.0), Error::NotPositive("kd"));
        assert_eq!(bad(|c| c.lambda1 = -1.0), Error::Negative("lambda1"));
        assert_eq!(bad(|c| c.ks = f64::NAN), Error::NonFinite("ks"));
        assert_eq!(bad(|c| c.model.cn = 0.0), Error::NotPositive("cn"));
        assert_eq!(
            Prrl2Smc::prrl(config::<f64>(), 20.0, 1.0, 50.0).unwrap_err(),
            Error::OutOfRange {
                name: "alpha",
                range: "(0, 1)"
            }
        );
        assert_eq!(
            Prrl2Smc::prrl(config::<f64>(), 20.0, 0.5, 0.0).unwrap_err(),
            Error::NotPositive("omega")
        );
    }
}
