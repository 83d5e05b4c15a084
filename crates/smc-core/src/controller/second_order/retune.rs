//! Live re-tuning of the second-order SMC: new gains validated as by
//! [`SecondOrderSmc::new`], taken over bumplessly by moving the surface
//! filter state `s` to the root of `u(s) = last_u` at the last step's
//! inputs; prepared on a copy ([`SecondOrderSmc::retuned`]) and taken
//! over ([`SecondOrderSmc::adopt`]) for a controller stepped in an
//! interrupt.

use super::{EquivalentTerm, SecondOrderConfig, SecondOrderSmc, SecondOrderState};
use crate::controller::common::Inputs;
use crate::error::Result;
use crate::real::Real;
use crate::surface::PidSurfaceState;
use crate::switching::SwitchingFunction;

/// The most doublings of the step from `s` with which a re-tuning's
/// rebase looks for a bracket of its root (the first step is the bound of
/// `SecondOrderSmc::rebase_search`, which brackets it for every shipped law
/// with `lambda1 > 0`).
const REBASE_MAX_DOUBLINGS: u32 = 256;
/// The most law evaluations of a re-tuning's rebase in all: the start,
/// the doublings, and 63 within the bracket.
const REBASE_MAX_EVALS: u32 = 1 + REBASE_MAX_DOUBLINGS + 63;

impl<T: Real, E: EquivalentTerm<T>, W: SwitchingFunction<T>> SecondOrderSmc<T, E, W> {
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
}

#[cfg(test)]
mod tests {
    use super::super::tests::{config, prrl};
    use super::super::*;
    use super::REBASE_MAX_EVALS;
    use crate::controller::{Controller, Measurement, Output, Reference, Status};
    use crate::model::NominalModel;
    use crate::reaching::Implicit;
    use crate::switching::{Sign, SwitchingFunction, Tanh};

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
}
