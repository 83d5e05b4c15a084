//! The step of the second-order SMC: the law at one state, the command
//! within `[-u_max, u_max]` under anti-windup, the bumpless start, and
//! the restart from a fresh state when the state overflows; the
//! [`Controller`] implementation.

use super::{EquivalentTerm, SecondOrderSmc, SecondOrderState};
use crate::controller::common::{Inputs, read_inputs};
use crate::controller::{Controller, Measurement, Output, Reference, Status};
use crate::real::{Real, clamp_sym};
use crate::surface::{PidSurfaceState, SlidingSurface, Windup};
use crate::switching::SwitchingFunction;

impl<T: Real, E: EquivalentTerm<T>, W: SwitchingFunction<T>> SecondOrderSmc<T, E, W> {
    /// The law at one state: `(u_eq, u_sw, s, s')` before saturation;
    /// `None` for a NaN `s'`.
    #[inline(always)]
    pub(super) fn law(
        &self,
        surface: &PidSurfaceState<T>,
        inp: &Inputs<T>,
    ) -> Option<(T, T, T, T)> {
        let (s, s_dot) = self.surface.evaluate(surface, inp.e, inp.e_dot);
        // `s'` enters the law; `sign` maps NaN to 0, so check it here
        if s_dot.is_nan() {
            return None;
        }
        let m = &self.plant.model;
        let model_terms = inp.r_ddot + m.an * inp.y_dot + self.bn_used * inp.y;
        // the switching term first: it does not wait on the reaching term,
        // so where the reaching term is a call (a law written as a
        // formula) the core computes it while the call runs
        let u_sw = self.lambda1 * s + self.ks * self.w.eval(s_dot);
        let beta = self.surface.beta();
        let numerator = self.surface.ki() * inp.e
            + self.surface.kp() * inp.e_dot
            + self.surface.kd() * model_terms
            + self.term.term(beta, s, s_dot);
        let u_eq = numerator * self.inv_kd_cn;
        Some((u_eq, u_sw, s, s_dot))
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
    crate::controller::common::reset_and_timing!();
}

#[cfg(test)]
mod tests {
    use super::super::tests::{close, config, prrl};
    use super::super::*;
    use crate::controller::{Controller, Measurement, Reference, Status};
    use crate::switching::{Sign, Tanh};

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
}
