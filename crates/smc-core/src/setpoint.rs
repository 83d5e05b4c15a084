//! Set-point shaping: a set point that jumps (a command from a UART, a
//! return after a fault) becomes a reference `r, r', r''` within a rate
//! and an acceleration limit, so that the controller's command follows it
//! without a jump.
//!
//! A 2-SMC's equivalent control holds `kd yr''` and the surface holds
//! `e'` and the error integral: a set-point step puts the whole step into
//! `e` at once, and the command jumps by the proportional and derivative
//! terms of the surface (15.7 V for 0 -> 2000 rpm at the paper's gains).
//! [`Shaper`] moves `r` to the set point along the fastest trajectory
//! that stays within `|r'| <= v_max` and `|r''| <= a_max` and stops at the
//! set point without passing it (a trapezoidal speed profile of `r`);
//! [`Shaped`] is a controller fed by one: it starts the trajectory at the
//! measured speed (and acceleration) on its first step after a reset, a
//! fault or a non-finite set point, so a restart is bumpless too.
//!
//! # The discrete trajectory
//!
//! Each sample `h` the shaper takes `r'' = clamp((v* - r')/h, -a_max,
//! a_max)`, then `r' += h r''` and `r += h r'`, with the rate aimed at
//!
//! ```text
//! v* = sign(e) min(v_max, |e| / (h (n + 1)) + a_max h n / 2, a_max h (n + 1)),
//! n  = floor(sqrt(1/4 + 2 |e| / (a_max h^2)) - 1/2),
//! ```
//!
//! `e` the distance to the set point: the largest rate from which braking
//! at `a_max` stops within `|e|` in this discrete scheme (a rate `v` moves
//! `h v` this sample and `h (v - j a_max h)` in the following ones, so it
//! covers `h ((m + 1) v - a_max h m (m + 1) / 2)`, `m = floor(v / (a_max
//! h))`; `n` is the number of whole braking samples that fit). Close to
//! the set point (`n = 0`) it is `|e| / h`, which lands on it. So `r`
//! never passes a set point it is heading to from rest or slower than its
//! braking rate (to rounding), and reaches it in finite time.
//!
//! # Limits from the design
//!
//! [`Shaper::designed`] takes, for a drive designed by
//! [`Design`] and set points up to `r_max` (krpm):
//!
//! - `a_max = min(Cn ks / 2, lambda v_max)`: `r''` enters the command
//!   as `r'' / Cn`, and at `Cn ks / 2` its largest change (from `+a_max`
//!   to `-a_max`) is the switching gain `ks`, the command change the
//!   design already admits per sample; and at `lambda v_max` the rate
//!   takes no less than `1/lambda`, the time constant of the error
//!   dynamics, to reach `v_max`, so that the error the unmodelled part of
//!   the plant (a dead time) leaves while `r''` jumps has settled when it
//!   jumps back (on the README's own motor, `lambda` 46 rad/s with a
//!   4 ms dead time, `Cn ks / 2` alone leaves 1.9 % overshoot on a
//!   500 rpm step, the minimum 0.16 %);
//! - `v_max` the rate whose term `An r'` still fits in the command at the
//!   top speed with the switching term, the disturbance bound and the
//!   acceleration, `An v_max + a_max = Cn (u_max - ks) - Bn r_max - Dmax`
//!   (an error naming `r_max` when nothing is left).

use crate::controller::{Controller, Measurement, Output, Reference};
use crate::design::Design;
use crate::error::{Error, Result, check};
use crate::real::{Real, clamp_sym, sign, sqrt};

/// A rate- and acceleration-limited trajectory to a set point (see the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaper<T> {
    pub(crate) v_max: T,
    pub(crate) a_max: T,
    pub(crate) dt: T,
    pub(crate) r: T,
    pub(crate) v: T,
    pub(crate) anchored: bool,
}

impl<T: Real> Shaper<T> {
    /// Rate limit `v_max > 0` (krpm/s), acceleration limit `a_max > 0`
    /// (krpm/s^2), sample period `dt > 0` (s). Not anchored: the first
    /// [`next`](Self::next) starts at the set point unless
    /// [`anchor`](Self::anchor) gives a start.
    /// The body is [`new_const`](Shaper::<f32>::new_const), its const
    /// form.
    pub fn new(v_max: T, a_max: T, dt: T) -> Result<Self> {
        T::shaper(v_max, a_max, dt)
    }

    /// The limits of the [module docs](self) for the drive of `design`
    /// and set points up to `r_max > 0` (krpm), at the design's sample
    /// period.
    pub fn designed(design: &Design<T>, r_max: T) -> Result<Self> {
        let r_max = check::positive("r_max", r_max)?;
        let m = design.spec.model;
        let a_switching = m.cn * design.ks / T::c(2.0);
        // what the command leaves for the rate and acceleration terms
        let left = m.cn * (design.spec.u_max - design.ks) - m.bn * r_max - design.spec.dmax;
        // a NaN (from a non-finite design number) is refused too
        if left.is_nan() || left <= T::zero() {
            return Err(Error::Inconsistent {
                name: "r_max",
                why: "the command has nothing left for the rate at this speed \
                      (Cn (u_max - ks) - Bn r_max - Dmax <= 0)",
            });
        }
        let lambda = design.lambda;
        let (v_max, a_max) = if m.an > T::zero() {
            // An v + a = left with a = min(a_switching, lambda v)
            let v = (left - a_switching) / m.an;
            if lambda * v >= a_switching {
                (v, a_switching)
            } else {
                let v = left / (m.an + lambda);
                (v, lambda * v)
            }
        } else {
            // no speed damping in the model: the rate costs no command;
            // the time of the acceleration limit to reach r_max, with
            // a = min(a_switching, lambda v)
            let v = (a_switching * r_max).sqrt();
            if lambda * v >= a_switching {
                (v, a_switching)
            } else {
                (lambda * r_max, lambda * lambda * r_max)
            }
        };
        Self::new(v_max, a_max, design.spec.dt)
    }

    /// The rate limit, krpm/s.
    pub fn v_max(&self) -> T {
        self.v_max
    }
    /// The acceleration limit, krpm/s^2.
    pub fn a_max(&self) -> T {
        self.a_max
    }
    /// Whether the trajectory has a start ([`anchor`](Self::anchor) or a
    /// first [`next`](Self::next)).
    pub fn is_anchored(&self) -> bool {
        self.anchored
    }

    /// Starts the trajectory at the speed `y` (krpm) with the rate `y_dot`
    /// (krpm/s, clamped to `v_max`); a non-finite value leaves it
    /// unanchored.
    pub fn anchor(&mut self, y: T, y_dot: T) {
        if y.is_finite() && y_dot.is_finite() {
            self.r = y;
            self.v = clamp_sym(y_dot, self.v_max);
            self.anchored = true;
        } else {
            self.anchored = false;
        }
    }

    /// Forgets the trajectory: the next start is a new anchor.
    pub fn unanchor(&mut self) {
        self.anchored = false;
    }

    /// The reference at the next sample on the way to `set_point`
    /// (krpm). A non-finite set point gives a non-finite `r` (for the
    /// controller's fault policy) and unanchors the trajectory.
    pub fn next(&mut self, set_point: T) -> Reference<T> {
        if !set_point.is_finite() {
            self.anchored = false;
            return Reference {
                r: set_point,
                r_dot: T::zero(),
                r_ddot: T::zero(),
            };
        }
        if !self.anchored {
            self.anchor(set_point, T::zero());
        }
        let (h, a) = (self.dt, self.a_max);
        let e = set_point - self.r;
        let dist = e.abs();
        // the largest rate that braking at `a` stops within `dist`: with
        // `n` whole braking samples, `n = floor(sqrt(1/4 + 2x) - 1/2)`,
        // `x = dist / (a h^2)` (the root taken without cancellation)
        let x = dist / (a * h * h);
        let n = (T::c(2.0) * x / (sqrt(T::c(0.25) + T::c(2.0) * x) + T::c(0.5))).floor();
        let n1 = n + T::one();
        let braking = (dist / (h * n1) + a * h * n / T::c(2.0)).min(a * h * n1);
        let aim = sign(e) * braking.min(self.v_max);
        let acc = clamp_sym((aim - self.v) / h, a);
        let v = self.v + h * acc;
        let r = self.r + h * v;
        // a trajectory pushed beyond the float range restarts at the set
        // point
        if r.is_finite() && v.is_finite() {
            (self.r, self.v) = (r, v);
            Reference {
                r,
                r_dot: v,
                r_ddot: acc,
            }
        } else {
            self.anchor(set_point, T::zero());
            Reference::constant(set_point)
        }
    }
}

/// A controller whose set point goes through a [`Shaper`]: `reference.r`
/// is the set point, and the controller steps on the shaped `r, r', r''`
/// (the reference's own derivatives are ignored). The trajectory starts at
/// the measured speed and acceleration on the first step after a
/// [`reset`](Controller::reset), a non-finite set point or a non-finite
/// measurement, so a start, a restart after a disable and the return from
/// a fault are bumpless. Put it inside an
/// [`Observed`](crate::observer::Observed) to start from the observer's
/// estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaped<C, T> {
    /// The controller.
    pub inner: C,
    /// The set-point shaper.
    pub shaper: Shaper<T>,
}

impl<C, T> Shaped<C, T> {
    /// `inner` fed through `shaper`.
    pub const fn new(inner: C, shaper: Shaper<T>) -> Self {
        Self { inner, shaper }
    }
}

impl<T: Real, C: Controller<T>> Controller<T> for Shaped<C, T> {
    #[inline]
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        if !measurement.y.is_finite() {
            self.shaper.unanchor();
            return self.inner.step(reference, measurement);
        }
        if !self.shaper.is_anchored() {
            let y_dot = measurement.y_dot.unwrap_or(T::zero());
            self.shaper.anchor(measurement.y, y_dot);
        }
        let shaped = self.shaper.next(reference.r);
        self.inner.step(&shaped, measurement)
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.shaper.unanchor();
    }
    crate::controller::common::timing_of!(inner);
    fn applied(&mut self, u: T) {
        self.inner.applied(u);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trajectory(s: &mut Shaper<f64>, target: f64, n: usize) -> Vec<Reference<f64>> {
        (0..n).map(|_| s.next(target)).collect()
    }

    /// A step is followed within the limits, without passing the set
    /// point, and reached exactly; `r'` and `r''` are the differences of
    /// `r`.
    #[test]
    fn a_step_within_the_limits_and_no_overshoot() {
        let (v_max, a_max, h) = (20.0, 500.0, 1e-4);
        for target in [2.0, 0.5, 1e-3, -1.5] {
            let mut s = Shaper::new(v_max, a_max, h).unwrap();
            s.anchor(0.0, 0.0);
            let refs = trajectory(&mut s, target, 20_000);
            let (mut r_prev, mut v_prev) = (0.0, 0.0);
            for q in &refs {
                assert!(q.r_dot.abs() <= v_max * (1.0 + 1e-12));
                assert!(q.r_ddot.abs() <= a_max * (1.0 + 1e-12));
                assert!(
                    q.r * target.signum() <= target.abs() * (1.0 + 1e-12),
                    "{q:?}"
                );
                assert!(((q.r - r_prev) / h - q.r_dot).abs() <= 1e-9 * v_max);
                assert!(((q.r_dot - v_prev) / h - q.r_ddot).abs() <= 1e-6 * a_max);
                (r_prev, v_prev) = (q.r, q.r_dot);
            }
            let last = refs.last().unwrap();
            assert!((last.r - target).abs() <= 1e-12 * target.abs(), "{last:?}");
            assert_eq!((last.r_dot, last.r_ddot), (0.0, 0.0));
        }
    }

    /// The time to the set point is that of the continuous trapezoidal
    /// profile, `|e| / v_max + v_max / a_max` (or `2 sqrt(|e| / a_max)`
    /// without reaching `v_max`), to a few samples.
    #[test]
    fn as_fast_as_the_limits_allow() {
        let (v_max, a_max, h) = (20.0, 500.0, 1e-4);
        for (target, t_opt) in [
            (2.0, 2.0 / 20.0 + 20.0 / 500.0),
            (0.2, 2.0 * (0.2f64 / 500.0).sqrt()),
        ] {
            let mut s = Shaper::new(v_max, a_max, h).unwrap();
            s.anchor(0.0, 0.0);
            let n = trajectory(&mut s, target, 30_000)
                .iter()
                .position(|q| q.r == target && q.r_dot == 0.0)
                .expect("reached");
            let t = n as f64 * h;
            assert!(
                (t - t_opt).abs() <= 5e-3 * t_opt + 5.0 * h,
                "{t} against {t_opt}"
            );
        }
    }

    /// Anchored at a moving speed, a reversal of the set point brakes at
    /// `a_max` (and may then pass the old position, never the new set
    /// point by more than the braking distance).
    #[test]
    fn anchors_and_reversals() {
        let mut s = Shaper::new(20.0, 500.0, 1e-4).unwrap();
        s.anchor(1.0, 15.0);
        let first = s.next(0.0);
        assert!(first.r_ddot == -500.0 && first.r_dot < 15.0);
        let refs = trajectory(&mut s, 0.0, 20_000);
        let low = refs.iter().map(|q| q.r).fold(f64::INFINITY, f64::min);
        assert!(low >= -1e-12, "passed the set point: {low}");
        assert_eq!(refs.last().unwrap().r, 0.0);
        // a rate beyond the limit is clamped to it
        s.anchor(0.0, 1e9);
        assert_eq!(s.next(5.0).r_dot, 20.0);
    }

    #[test]
    fn bad_inputs() {
        assert_eq!(
            Shaper::new(0.0, 1.0, 1e-4),
            Err(Error::NotPositive("v_max"))
        );
        assert_eq!(
            Shaper::new(1.0, f64::NAN, 1e-4),
            Err(Error::NonFinite("a_max"))
        );
        assert_eq!(Shaper::new(1.0, 1.0, -1.0), Err(Error::NotPositive("dt")));
        let mut s = Shaper::new(20.0, 500.0, 1e-4).unwrap();
        let q = s.next(f64::NAN);
        assert!(q.r.is_nan() && !s.is_anchored());
        // a huge set point: finite all the way
        s.anchor(0.0, 0.0);
        for _ in 0..100 {
            let q = s.next(f64::MAX);
            assert!(q.r.is_finite() && q.r_dot.is_finite() && q.r_ddot.is_finite());
        }
        s.anchor(f64::INFINITY, 0.0);
        assert!(!s.is_anchored());
    }

    /// The const constructor is the run-time one: the same value in a
    /// `const`, the same errors.
    #[test]
    fn const_construction_is_the_run_time_one() {
        const S32: Shaper<f32> = match Shaper::<f32>::new_const(20.0, 500.0, 1e-4) {
            Ok(s) => s,
            Err(e) => e.fail_build(),
        };
        assert_eq!(S32, Shaper::new(20.0_f32, 500.0, 1e-4).unwrap());
        for (v, a, h) in [(0.0, 1.0, 1e-4), (1.0, f64::NAN, 1e-4), (1.0, 1.0, -1.0)] {
            assert_eq!(Shaper::<f64>::new_const(v, a, h), Shaper::new(v, a, h));
            let (v, a, h) = (v as f32, a as f32, h as f32);
            assert_eq!(Shaper::<f32>::new_const(v, a, h), Shaper::new(v, a, h));
        }
    }

    /// The designed limits of the paper's drive, and the error naming
    /// `r_max` beyond what the command can hold.
    #[test]
    fn designed_limits() {
        let d = Design::<f64>::paper();
        let s = Shaper::designed(&d, 2.0).unwrap();
        let m = d.spec.model;
        // the paper's lambda v_max is above Cn ks / 2
        assert!((s.a_max() - m.cn * d.ks / 2.0).abs() <= 1e-12 * s.a_max());
        assert!(d.lambda * s.v_max() > s.a_max());
        let left = m.cn * (d.spec.u_max - d.ks) - m.bn * 2.0 - d.spec.dmax - s.a_max();
        assert!((s.v_max() * m.an - left).abs() <= 1e-9 * left);
        assert_eq!(Shaper::designed(&d, 9.0).unwrap_err().name(), "r_max");
        // a slow error dynamics: the acceleration limit is lambda v_max,
        // and the budget is spent on the rate and acceleration together
        let mut slow = d;
        slow.lambda = 5.0;
        let s = Shaper::designed(&slow, 2.0).unwrap();
        assert!((s.a_max() - 5.0 * s.v_max()).abs() <= 1e-12 * s.a_max());
        assert!(s.a_max() < m.cn * d.ks / 2.0);
        let left = m.cn * (d.spec.u_max - d.ks) - m.bn * 2.0 - d.spec.dmax;
        assert!((s.v_max() * m.an + s.a_max() - left).abs() <= 1e-9 * left);
        assert_eq!(Shaper::designed(&d, 0.0).unwrap_err().name(), "r_max");
        let f = Shaper::<f32>::designed(&Design::<f32>::paper(), 2.0).unwrap();
        assert!(f.a_max() > 0.0 && f.v_max() > 0.0);
    }
}
