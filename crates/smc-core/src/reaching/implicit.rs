//! The implicit (backward Euler) discretisation of a reaching law.
//!
//! A controller sampled every `h` seconds that imposes `s' = -rate(s)`
//! evaluates the rate at the sample it has, the explicit (forward Euler)
//! discretisation `s+ = s - h rate(s)`. Where `rate` is steep at `s = 0`
//! (the power rate law's slope `k alpha |s|^(alpha-1)` is unbounded there,
//! the sign law's is a jump), the discrete loop overshoots the surface
//! each sample and settles into a limit cycle: numerical chattering, an
//! artefact of the discretisation, not of the law.
//!
//! The implicit discretisation evaluates the rate at the end of the step
//! instead: `s~ = s - h rate(s~)`, solved for `s~`, and the rate applied
//! over the step is `(s - s~) / h`. For an odd, increasing `rate` the
//! equation has one root, of the sign of `s` (or 0), and `|s~| <= |s|`:
//! the step never crosses the surface, and the law reaches `s = 0` exactly
//! instead of circling it.
//!
//! [`ImplicitRate::implicit_rate`] gives that rate for each law that has
//! one, and [`Implicit`] is the law discretised so at a sample period: a
//! [`ReachingLaw`] itself, so it goes wherever a law goes (the 2-SMC's
//! [`ReachingTerm`](crate::ReachingTerm), the first-order SMC), with the
//! controllers unchanged:
//!
//! - [`PowerRate`], `rate = k |s|^alpha sign(s)`. With `q = |s~|^alpha`
//!   the equation is `q^(1/alpha) + h k q = |s|`, convex and increasing in
//!   `q >= 0`, and the rate is `k q sign(s)`. At `alpha = 1/2` it is the
//!   quadratic `q^2 + h k q = |s|`, whose root is taken in the form without
//!   cancellation, `q = 2 |s| / (h k + sqrt(h^2 k^2 + 4 |s|))`. For any
//!   other `alpha`, Newton's method from `q0 = min(|s|^alpha, |s| / (h k))`
//!   (both bound the root from above, where the function is positive)
//!   decreases monotonically to the root; it runs a fixed
//!   [`NEWTON_STEPS`] iterations, so the cost does not depend on `s`.
//! - [`ConstantRate`] with [`Sign`], `rate = eps sign(s)`: the root is
//!   `s~ = 0` when `|s| <= h eps`, so the rate is `eps sat(s / (h eps))`.
//! - [`Exponential`] with [`Sign`], `rate = eps sign(s) + q s`: the root is
//!   `s~ = 0` when `|s| <= h eps` and `(s - h eps sign(s)) / (1 + h q)`
//!   otherwise, so the rate is `s / h` inside that band and
//!   `sign(s) (eps + q (|s| - h eps) / (1 + h q))` outside it (continuous
//!   at `|s| = h eps`, where both are `eps sign(s)`), in the form without
//!   the cancellation of `(s - s~) / h`.
//! - [`DoublePower`], `rate = k1 |s|^alpha1 sign(s) + k2 |s|^alpha2
//!   sign(s)`. With `q = |s~|^alpha2` the equation is
//!   `q^(1/alpha2) + h k1 q^(alpha1/alpha2) + h k2 q = |s|`, a sum of
//!   powers of `q` of exponents `>= 1`, so convex and increasing in
//!   `q >= 0`; the rate is `k1 q^(alpha1/alpha2) + k2 q` (of the sign of
//!   `s`), the law at `s~`, without cancellation. A safeguarded Newton
//!   iteration ([`DOUBLE_POWER_STEPS`] of them, a fixed count) starts at
//!   the smallest of the three single-term roots, an upper bound, and
//!   keeps a bracket of the root: a Newton step that leaves the bracket
//!   (which convexity rules out but rounding or an overflowing power may
//!   not) is replaced by a bisection of it.
//!
//! The implicit super-twisting algorithm ([`ImplicitSuperTwisting`]) is
//! the same discretisation of a two-state law; [`Discretisation`](super::Discretisation) names
//! the choice for the controllers that offer both.
//!
//! **How far from the explicit law.** With `Delta = rate(s) -
//! implicit_rate(s, h)` (same sign as `s`, never larger than `rate(s)`), the
//! mean value theorem on `|s|^alpha - (|s| - h k q)^alpha` gives
//! `|Delta| <= alpha h k^2 q^(2 - 1/alpha)`. For `alpha >= 1/2` that is at
//! most `alpha h k^2 |s|^(2 alpha - 1)`, and at `alpha = 1/2` the uniform
//! `h k^2 / 2`: at every `s` the implicit rate converges to the continuous
//! law at order 1 in `h`. For `alpha < 1/2` the convergence is of order 1
//! at every `s != 0`, and of order `alpha / (1 - alpha)` uniformly (the
//! largest gap sits at `|s|` of order `(h k)^(1/(1-alpha))`). Near the
//! surface the implicit rate's slope is `1/h` where the explicit one's is
//! unbounded; that is what removes the limit cycle.

use super::{ConstantRate, DoublePower, Exponential, PowerRate, ReachingLaw};
use crate::error::{Result, check};
use crate::real::{Real, sign, sqrt};
use crate::switching::Sign;

/// The Newton iterations of the power rate law's implicit step at
/// `alpha != 1/2`. Eight bring the relative residual of
/// `q^(1/alpha) + h k q = |s|` below `1e-12` in `f64` for `alpha` in
/// `[0.01, 0.99]`, `|s|` in `[1e-15, 1e8]` and `h k` in `[1e-12, 1e6]`
/// (the tests check a grid of them; five leave residuals of `1e-5` at
/// `alpha = 0.01`).
pub const NEWTON_STEPS: usize = 8;

/// The safeguarded Newton iterations (at most; the iteration stops where
/// a step no longer moves the iterate, which is where the remaining ones
/// would leave it) of the double-power law's implicit step. Ten bring the
/// relative residual of `q^(1/alpha2) + h k1 q^(alpha1/alpha2) + h k2 q =
/// |s|` to `1.2e-13` or below in `f64` (to `6e-5` in `f32`: the rounding
/// of `q` times the exponent `alpha1/alpha2`) for `alpha1` in
/// `[1.001, 10]`, `alpha2` in `[0.01, 0.999]`, `|s|` in `[1e-15, 1e8]` and
/// `h k1`, `h k2` in `[1e-12, 1e6]`; the tests check a grid of them. Eight
/// leave `3e-6` and nine `3e-10` where all three terms are alike at
/// `alpha2 = 0.01`, `alpha1 = 10`.
pub const DOUBLE_POWER_STEPS: usize = 10;

/// A reaching law with an implicit discretisation.
pub trait ImplicitRate<T: Real>: ReachingLaw<T> {
    /// The rate `(s - s~) / h` of the backward Euler step of
    /// `s' = -rate(s)` over `h > 0` seconds, where `s~ = s - h rate(s~)`.
    /// Odd and non-decreasing in `s`, of the sign of `s`, never larger in
    /// magnitude than [`ReachingLaw::rate`], and equal to it as `h -> 0`.
    fn implicit_rate(&self, s: T, h: T) -> T;
}

/// A reaching law `R` in its implicit discretisation at the sample period
/// `dt`: `rate(s)` is `R`'s [`ImplicitRate::implicit_rate`] over `dt`. Give
/// it the period of the controller that holds it (the specs and the Python
/// classes do).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Implicit<R, T> {
    pub(crate) law: R,
    pub(crate) dt: T,
}

impl<T: Real, R: ImplicitRate<T>> Implicit<R, T> {
    /// `law` discretised at the sample period `dt > 0` (s). The body is
    /// `new_const`'s ([`crate::const_build`]).
    pub fn new(law: R, dt: T) -> Result<Self> {
        let Implicit { law: (), dt } = T::implicit(dt)?;
        Ok(Self { law, dt })
    }
    /// The law.
    pub fn law(&self) -> &R {
        &self.law
    }
    /// The sample period, s.
    pub fn dt(&self) -> T {
        self.dt
    }
}

impl<T: Real, R: ImplicitRate<T>> ReachingLaw<T> for Implicit<R, T> {
    #[inline(always)]
    fn rate(&self, s: T) -> T {
        self.law.implicit_rate(s, self.dt)
    }
}

impl<T: Real> ImplicitRate<T> for PowerRate<T> {
    #[inline]
    fn implicit_rate(&self, s: T, h: T) -> T {
        let a = s.abs();
        let hk = h * self.k;
        let q = if self.half {
            half_root(a, hk)
        } else {
            power_root(a, hk, self.alpha)
        };
        self.k * (sign(s) * q)
    }
}

/// The root `q >= 0` of `q^2 + hk q = a` for `a >= 0`, `hk > 0`, in the
/// form without cancellation, `2 a / (hk + sqrt(hk^2 + 4 a))`.
#[inline(always)]
fn half_root<T: Real>(a: T, hk: T) -> T {
    let root = sqrt(hk * hk + T::c(4.0) * a);
    if root.is_finite() {
        T::c(2.0) * a / (hk + root)
    } else {
        // |s| or h k beyond 1e154: the root's asymptote, the
        // smaller of its two upper bounds
        sqrt(a).min(a / hk)
    }
}

/// The root `q >= 0` of `q^(1/alpha) + hk q = a` for `a >= 0`, `hk > 0`
/// and `alpha` in `(0, 1)`, by [`NEWTON_STEPS`] Newton iterations from
/// above. An iterate that would not decrease, or would be negative, is
/// not taken, so the result never undershoots the root by more than
/// rounding, is finite for finite `a`, and is 0 at `a = 0`.
#[inline]
fn power_root<T: Real>(a: T, hk: T, alpha: T) -> T {
    if a == T::zero() {
        return T::zero();
    }
    let p = T::one() / alpha;
    let mut q = a.powf(alpha).min(a / hk);
    for _ in 0..NEWTON_STEPS {
        let qp = q.powf(p - T::one());
        let f = q * qp + hk * q - a;
        let next = q - f / (p * qp + hk);
        // a decrease to a non-negative value only: past the root to
        // rounding Newton would oscillate by an ulp, and where `q^(1/alpha)`
        // overflows (`|s|` near the largest float) the step is not finite
        // and `q0 = |s|^alpha` is the root to rounding
        if next < q && next >= T::zero() {
            q = next;
        }
    }
    q
}

impl<T: Real> ImplicitRate<T> for ConstantRate<T, Sign> {
    #[inline]
    fn implicit_rate(&self, s: T, h: T) -> T {
        let width = h * self.eps;
        let x = s / width;
        self.eps * crate::real::clamp_sym(x, T::one())
    }
}

impl<T: Real> ImplicitRate<T> for Exponential<T, Sign> {
    /// `s / h` for `|s| <= h eps`, else
    /// `sign(s) (eps + q (|s| - h eps) / (1 + h q))`.
    #[inline]
    fn implicit_rate(&self, s: T, h: T) -> T {
        let a = s.abs();
        let width = h * self.eps;
        if a <= width {
            return s / h;
        }
        let hq = h * self.q;
        // q / (1 + h q), at most 1 / h; where h q overflows, 1 / h to
        // rounding
        let gain = if hq.is_finite() {
            self.q / (T::one() + hq)
        } else {
            T::one() / h
        };
        sign(s) * (self.eps + (a - width) * gain)
    }
}

impl<T: Real> ImplicitRate<T> for DoublePower<T> {
    /// `k1 q^(alpha1/alpha2) + k2 q` of the sign of `s` (at most `|s| / h`),
    /// with `q` the root of `q^(1/alpha2) + h k1 q^(alpha1/alpha2) + h k2 q
    /// = |s|`.
    #[inline]
    fn implicit_rate(&self, s: T, h: T) -> T {
        let p1 = self.alpha1 / self.alpha2;
        let q = double_power_root(
            s.abs(),
            h * self.k1,
            h * self.k2,
            T::one() / self.alpha2,
            p1,
            DOUBLE_POWER_STEPS,
        );
        let rate = self.k1 * q.powf(p1) + self.k2 * q;
        // at most |s| / h, which `s~ >= 0` implies: the rounding of a root
        // far below |s| must not carry the step across the surface
        sign(s) * rate.min(s.abs() / h)
    }
}

/// `q^p + hk1 q^p1 + hk2 q - a` and its derivative in `q`.
#[inline(always)]
fn double_power_f<T: Real>(q: T, a: T, hk1: T, hk2: T, p: T, p1: T) -> (T, T) {
    let xq = q.powf(p - T::one());
    let yq = q.powf(p1 - T::one());
    let f = q * xq + hk1 * (q * yq) + hk2 * q - a;
    let df = p * xq + p1 * hk1 * yq + hk2;
    (f, df)
}

/// The root `q >= 0` of `q^p + hk1 q^p1 + hk2 q = a` for `a >= 0`,
/// `hk1, hk2 > 0` and `p, p1 > 1` (`p = 1/alpha2`, `p1 = alpha1/alpha2`),
/// by `steps` ([`DOUBLE_POWER_STEPS`]) safeguarded Newton iterations.
///
/// The function is convex and increasing, negative at `lo` (where each
/// term is at most `a / 3`) and non-negative at `hi` (where one term alone
/// is `a`): the root lies in `[lo, hi]`, within a factor `3` of `hi` in
/// the linear term and `3^(1/p)`, `3^(1/p1)` in the others. Newton from
/// `hi` decreases monotonically to the root; each evaluation narrows the
/// bracket, and a step that would leave it (or is not finite, where a
/// power overflows) bisects it instead. The result is finite for finite
/// `a`, 0 at `a = 0`, and never below the root by more than rounding.
#[inline]
fn double_power_root<T: Real>(a: T, hk1: T, hk2: T, p: T, p1: T, steps: usize) -> T {
    if a == T::zero() {
        return T::zero();
    }
    let third = a / T::c(3.0);
    let (ip, ip1) = (T::one() / p, T::one() / p1);
    let mut hi = a.powf(ip).min(a / hk2).min((a / hk1).powf(ip1));
    let mut lo = third
        .powf(ip)
        .min(third / hk2)
        .min((third / hk1).powf(ip1))
        .min(hi);
    let mut q = hi;
    for _ in 0..steps {
        let (f, df) = double_power_f(q, a, hk1, hk2, p, p1);
        if f < T::zero() {
            lo = q;
        } else if f > T::zero() || !f.is_finite() {
            hi = q;
        } else {
            return q;
        }
        let next = q - f / df;
        if next == q {
            // converged to rounding
            return q;
        }
        q = if next >= lo && next <= hi {
            next
        } else {
            // both ends bound the root: its midpoint does too
            lo + (hi - lo) / T::c(2.0)
        };
    }
    q
}

/// The implicit (backward Euler) discretisation of the super-twisting
/// algorithm (Brogliato, Polyakov & Efimov, IEEE TAC 2020), in the sign
/// convention of [`SuperTwisting`](crate::SuperTwisting):
///
/// ```text
/// s' = -k1 |s|^(1/2) sign(s) - v,   v' = k2 sign(s)
/// ```
///
/// over a step of `h` seconds, with both right-hand sides at the end of
/// the step and `sign(0)` the interval `[-1, 1]` (the set-valued sign):
///
/// ```text
/// s~ = s - h (k1 |s~|^(1/2) sign(s~) + v+),   v+ = v + h k2 sign(s~)
/// ```
///
/// The pair has one solution, in closed form. With `z = s - h v` (the end
/// of the step under the integral term alone):
///
/// - `|z| <= h^2 k2`: `s~ = 0`, and `sign(s~) = z / (h^2 k2)` in `[-1, 1]`
///   is the value that solves the equations, so `v+ = s / h`: the step
///   lands on the surface, and the integral term takes the value that
///   holds it there.
/// - otherwise `sign(s~) = sign(z)` and `r = |s~|^(1/2)` solves the
///   quadratic `r^2 + h k1 r = |z| - h^2 k2 > 0`, taken as
///   `2 c / (h k1 + sqrt(h^2 k1^2 + 4 c))` with `c = |z| - h^2 k2`
///   (without cancellation); `v+ = v + h k2 sign(z)`.
///
/// The rate applied over the step, `(s - s~) / h`, is
/// `k1 |s~|^(1/2) sign(s~) + v+`, the law at the end of the step
/// (computed so, without the cancellation of `s - s~`). Unperturbed, the
/// discrete system reaches `s = v = 0` exactly in finitely many steps and
/// stays there; the explicit one circles it at an amplitude of order
/// `h^2 k2` in `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitSuperTwisting<T> {
    pub(crate) k1: T,
    pub(crate) k2: T,
}

/// The result of one [`ImplicitSuperTwisting::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuperTwistingStep<T> {
    /// `s~`, the end of the step (units of `s`).
    pub s_end: T,
    /// `v+`, the integral term after the step (units of `s'`, i.e. `s`
    /// per second).
    pub v: T,
    /// `(s - s~) / h = k1 |s~|^(1/2) sign(s~) + v+`, the rate imposed on
    /// `s` over the step (units of `s` per second).
    pub rate: T,
}

impl<T: Real> ImplicitSuperTwisting<T> {
    /// Gains `k1 > 0` (units of `s^(1/2)` per second) and `k2 > 0` (units
    /// of `s` per second squared), checked in that order.
    pub fn new(k1: T, k2: T) -> Result<Self> {
        Ok(Self {
            k1: check::positive("k1", k1)?,
            k2: check::positive("k2", k2)?,
        })
    }
    /// The gain of the square-root term, `k1`.
    pub fn k1(&self) -> T {
        self.k1
    }
    /// The gain of the integral term, `k2`.
    pub fn k2(&self) -> T {
        self.k2
    }
    /// The backward Euler step from `(s, v)` over `h > 0` seconds. Finite
    /// for finite inputs unless `s - h v` or `v + h k2` overflows.
    #[inline]
    pub fn step(&self, s: T, v: T, h: T) -> SuperTwistingStep<T> {
        let hk2 = h * self.k2;
        let z = s - h * v;
        let band = h * hk2;
        if z.abs() <= band {
            let rate = s / h;
            return SuperTwistingStep {
                s_end: T::zero(),
                v: rate,
                rate,
            };
        }
        let sz = sign(z);
        let r = half_root(z.abs() - band, h * self.k1);
        let v_next = v + sz * hk2;
        SuperTwistingStep {
            s_end: sz * (r * r),
            v: v_next,
            rate: sz * (self.k1 * r) + v_next,
        }
    }
    /// The integral term `v` (units of `s` per second) from which
    /// [`step`](Self::step) over `h` applies the rate `rate` at `s`:
    /// `v = rate - sign(s~) (k1 |s~|^(1/2) + h k2)` with `s~ = s - h rate`,
    /// the step's equations solved for `v`. Where the controller's gains
    /// change, it makes the command continuous.
    #[inline]
    pub fn v_for_rate(&self, s: T, rate: T, h: T) -> T {
        let s_end = s - h * rate;
        rate - sign(s_end) * (self.k1 * sqrt(s_end.abs()) + h * self.k2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `alpha` values across `(0, 1)`, `1/2` included.
    const ALPHAS: [f64; 10] = [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.95, 0.99];

    fn grid() -> impl Iterator<Item = f64> {
        (-150..=80).map(|e| 10f64.powf(f64::from(e) / 10.0))
    }

    /// The implicit rate of `law` over `h` is zero at zero, odd, positive
    /// and non-decreasing over the `grid`, and never above the explicit
    /// rate; `what` names the law in a failure.
    fn assert_odd_monotone_below<L: ImplicitRate<f64>>(
        law: &L,
        h: f64,
        what: impl core::fmt::Display,
    ) {
        assert_eq!(law.implicit_rate(0.0, h), 0.0);
        let mut prev = 0.0;
        for s in grid() {
            let r = law.implicit_rate(s, h);
            assert_eq!(law.implicit_rate(-s, h), -r, "{what}: odd at {s:e}");
            assert!(
                r > 0.0 && r >= prev,
                "{what}: {r:e} after {prev:e} at {s:e}"
            );
            assert!(r <= law.rate(s), "{what}: above the explicit rate at {s:e}");
            prev = r;
        }
    }

    /// The step solves its equation: with `q = implicit_rate(s) / k`,
    /// `q^(1/alpha) + h k q = |s|` to a relative residual of `1e-12`, over
    /// 23 decades of `s` and 18 of `h k`; and the end of the step
    /// `s - h implicit_rate(s)` lies in `[0, s]` (to rounding). (The residual is taken in
    /// `q`: `s~ = q^(1/alpha)` itself cancels to rounding in `s - h r`
    /// where it is far below `s`.)
    #[test]
    fn solves_its_equation() {
        for alpha in ALPHAS {
            for hk_e in -48..=24 {
                let hk = 10f64.powf(f64::from(hk_e) / 4.0);
                let (k, h) = (2.0, hk / 2.0);
                let law = PowerRate::new(k, alpha).unwrap();
                for s in grid() {
                    let r = law.implicit_rate(s, h);
                    let q = r / k;
                    let residual = (q.powf(1.0 / alpha) + hk * q - s).abs() / s;
                    let s_end = s - h * r;
                    assert!(
                        residual <= 1e-12,
                        "alpha {alpha}, hk {hk:e}, s {s:e}: residual {residual:e}"
                    );
                    // to the rounding of the subtraction
                    let ulp = 2.0 * f64::EPSILON * s;
                    assert!(s_end >= -ulp && s_end <= s, "crossed: {s_end:e} from {s:e}");
                }
            }
        }
    }

    /// Odd, zero at zero, of the sign of `s`, non-decreasing in `s`, and
    /// never larger than the explicit rate.
    #[test]
    fn odd_monotone_and_below_the_explicit_rate() {
        for alpha in ALPHAS {
            let law = PowerRate::new(3.0, alpha).unwrap();
            assert_odd_monotone_below(&law, 1e-3, format_args!("alpha {alpha}"));
        }
    }

    /// `|rate - implicit_rate| <= alpha h k^2 q^(2 - 1/alpha)` everywhere,
    /// which at `alpha = 1/2` is the uniform `h k^2 / 2`.
    #[test]
    fn gap_to_the_explicit_rate_is_bounded() {
        for alpha in ALPHAS {
            let (k, h) = (5.0, 1e-3);
            let law = PowerRate::new(k, alpha).unwrap();
            for s in grid() {
                let r = law.implicit_rate(s, h);
                let q = r / k;
                let bound = alpha * h * k * k * q.powf(2.0 - 1.0 / alpha);
                let gap = law.rate(s) - r;
                assert!(
                    gap <= bound * (1.0 + 1e-9) + 1e-15 * law.rate(s),
                    "alpha {alpha}, s {s:e}: gap {gap:e} > {bound:e}"
                );
                if alpha == 0.5 {
                    assert!(gap <= h * k * k / 2.0 * (1.0 + 1e-12));
                }
            }
        }
    }

    /// Order 1 in `h` at a fixed `s`: `(rate - implicit_rate) / h` tends to
    /// `alpha k^2 |s|^(2 alpha - 1)`, the first term of the expansion; the
    /// ratio to it is within `1e-3` of 1 by `h k = 1e-7`.
    #[test]
    fn converges_at_order_one() {
        for alpha in [0.2, 0.5, 0.7, 0.9] {
            let k = 4.0;
            let law = PowerRate::new(k, alpha).unwrap();
            for s in [0.01_f64, 0.3, 2.0] {
                let first = alpha * k * k * s.powf(2.0 * alpha - 1.0);
                let mut last = f64::NAN;
                for e in 1..=8 {
                    let h = 10f64.powi(-e) / 4.0;
                    let ratio = (law.rate(s) - law.implicit_rate(s, h)) / (h * first);
                    last = ratio;
                }
                assert!(
                    (last - 1.0).abs() < 1e-3,
                    "alpha {alpha}, s {s}: ratio {last}"
                );
            }
        }
    }

    /// The law alone reaches `s = 0` exactly, never changing sign: the
    /// explicit step of the same law circles the surface.
    #[test]
    fn reaches_zero_without_a_sign_change() {
        let (k, h) = (20.0, 1e-4);
        for alpha in [0.3, 0.5, 0.8] {
            let law = PowerRate::new(k, alpha).unwrap();
            let mut s: f64 = 1.0;
            let mut reached = None;
            for n in 0..100_000 {
                let next = s - h * law.implicit_rate(s, h);
                assert!(next >= 0.0, "alpha {alpha}: sign change at step {n}");
                s = next;
                if s == 0.0 {
                    reached = Some(n);
                    break;
                }
            }
            assert!(
                reached.is_some(),
                "alpha {alpha}: s = {s:e} after 1e5 steps"
            );
            // the explicit step chatters about zero: it changes sign
            let mut s: f64 = 1.0;
            let mut crossings = 0;
            for _ in 0..100_000 {
                let next = s - h * law.rate(s);
                crossings += usize::from(next * s < 0.0);
                s = next;
            }
            assert!(
                crossings > 100,
                "alpha {alpha}: explicit crossed {crossings} times"
            );
        }
    }

    /// The sign law's implicit step is `eps sat(s / (h eps))`: it lands on
    /// `s = 0` within one step from `|s| <= h eps`.
    #[test]
    fn sign_law_is_the_saturation() {
        let law = ConstantRate::new(3.0_f64, Sign).unwrap();
        let h = 1e-2;
        assert_eq!(law.implicit_rate(0.0, h), 0.0);
        assert_eq!(law.implicit_rate(1.0, h), 3.0);
        assert_eq!(law.implicit_rate(-1.0, h), -3.0);
        for s in [0.01, -0.02, 0.029] {
            let r = law.implicit_rate(s, h);
            assert!((s - h * r).abs() <= 1e-17, "{s}: {r}");
        }
    }

    /// [`Implicit`] is the implicit rate at its period; finite for every
    /// finite `s`, the largest included; `dt` checked.
    #[test]
    fn implicit_law_is_the_rate_at_its_period() {
        for alpha in [0.5, 0.3] {
            let law = PowerRate::new(20.0, alpha).unwrap();
            let imp = Implicit::new(law, 1e-4).unwrap();
            assert_eq!(imp.dt(), 1e-4);
            for s in [-3.0, -1e-9, 0.0, 2e-6, 0.7, 1e12] {
                assert_eq!(imp.rate(s), law.implicit_rate(s, 1e-4));
            }
            for s in [f64::MAX, -f64::MAX, 1e300, f64::MIN_POSITIVE] {
                let r = imp.rate(s);
                assert!(r.is_finite() && r.signum() == s.signum(), "{s:e}: {r:e}");
                assert!(r.abs() <= law.rate(s).abs(), "{s:e}: {r:e}");
            }
        }
        let law = PowerRate::new(20.0, 0.5).unwrap();
        for dt in [0.0, -1e-4, f64::NAN, f64::INFINITY] {
            assert!(Implicit::new(law, dt).is_err(), "{dt}");
        }
        assert_eq!(
            Implicit::new(law, 0.0),
            Err(crate::Error::NotPositive("dt"))
        );
    }

    /// `f32` follows `f64` to its own precision, at `alpha = 1/2` and not.
    #[test]
    fn f32_follows_f64() {
        for alpha in [0.5, 0.3, 0.8] {
            let l64 = PowerRate::new(7.0_f64, alpha).unwrap();
            let l32 = PowerRate::new(7.0_f32, alpha as f32).unwrap();
            for s in (-60..=40).map(|e| 10f64.powf(f64::from(e) / 10.0)) {
                let (r64, r32) = (
                    l64.implicit_rate(s, 1e-3),
                    l32.implicit_rate(s as f32, 1e-3),
                );
                let rel = (f64::from(r32) - r64).abs() / r64;
                assert!(rel < 1e-5, "alpha {alpha}, s {s:e}: {r32} against {r64}");
            }
        }
    }

    /// Exponents of the double-power grid.
    const ALPHA1S: [f64; 5] = [1.001, 1.5, 2.0, 5.0, 10.0];
    const ALPHA2S: [f64; 7] = [0.01, 0.03, 0.1, 0.3, 0.5, 0.9, 0.999];

    /// `q^p + hk1 q^p1 + hk2 q - a`, relative to `a`.
    fn dp_residual(q: f64, a: f64, hk1: f64, hk2: f64, p: f64, p1: f64) -> f64 {
        (q.powf(p) + hk1 * q.powf(p1) + hk2 * q - a).abs() / a
    }

    /// The double-power step solves its equation to a relative residual of
    /// `1e-12` in `f64` (in `f32` to `4 (1 + alpha1/alpha2) eps`, the
    /// rounding of `q` raised to that power) over 23 decades of `|s|` and
    /// 18 of `h k1` and `h k2`, and its end lies in `[0, s]`.
    #[test]
    fn double_power_solves_its_equation() {
        let mut worst: f64 = 0.0;
        for a1 in ALPHA1S {
            for a2 in ALPHA2S {
                for e1 in (-48..=24).step_by(6) {
                    for e2 in (-48..=24).step_by(6) {
                        let hk1 = 10f64.powf(f64::from(e1) / 4.0);
                        let hk2 = 10f64.powf(f64::from(e2) / 4.0);
                        let (p, p1) = (1.0 / a2, a1 / a2);
                        for es in (-150..=80).step_by(10) {
                            let a = 10f64.powf(f64::from(es) / 10.0);
                            let q = double_power_root(a, hk1, hk2, p, p1, DOUBLE_POWER_STEPS);
                            let res = dp_residual(q, a, hk1, hk2, p, p1);
                            worst = worst.max(res);
                            assert!(res <= 1e-12, "{a1} {a2} {hk1:e} {hk2:e} {a:e}: {res:e}");
                            let (a32, hk132, hk232, p32, p132) =
                                (a as f32, hk1 as f32, hk2 as f32, p as f32, p1 as f32);
                            let q32 =
                                double_power_root(a32, hk132, hk232, p32, p132, DOUBLE_POWER_STEPS);
                            // the f32 root's residual at the f32 parameters
                            let res = dp_residual(
                                f64::from(q32),
                                f64::from(a32),
                                f64::from(hk132),
                                f64::from(hk232),
                                f64::from(p32),
                                f64::from(p132),
                            );
                            let tol = 4.0 * (1.0 + p1) * f64::from(f32::EPSILON);
                            assert!(res <= tol, "f32 {a1} {a2} {hk1:e} {hk2:e} {a:e}: {res:e}");
                        }
                    }
                }
            }
        }
        assert!(worst > 0.0);
        let law = DoublePower::new(2.0, 1.5, 3.0, 0.5).unwrap();
        for s in grid() {
            let r = law.implicit_rate(s, 1e-3);
            let s_end = s - 1e-3 * r;
            assert!((0.0..=s).contains(&s_end), "{s:e}: {s_end:e}");
        }
    }

    /// The exponential step solves `s~ + h (eps sign(s~) + q s~) = s`,
    /// with `s~ = 0` exactly where `|s| <= h eps`; continuous at
    /// `|s| = h eps`, where the rate is `eps`.
    #[test]
    fn exponential_solves_its_equation() {
        for (eps, q) in [(2.0, 5.0), (1e-3, 1e4), (50.0, 0.1)] {
            let law = Exponential::new(eps, q, Sign).unwrap();
            for h in [1e-6, 1e-4, 1e-2, 1.0] {
                for s in grid() {
                    let r = law.implicit_rate(s, h);
                    if s <= h * eps {
                        assert_eq!(r, s / h);
                        continue;
                    }
                    let s_end = (s - h * eps) / (1.0 + h * q);
                    assert!(s_end > 0.0 && s_end <= s);
                    // the rate is the law's at the end of the step
                    let at_end = eps + q * s_end;
                    assert!((r - at_end).abs() <= 1e-14 * at_end, "{s:e}: {r} {at_end}");
                    let res = (s_end + h * r - s).abs() / s;
                    assert!(res <= 1e-14, "{eps} {q} {h} {s:e}: {res:e}");
                }
                let width = h * eps;
                let below = law.implicit_rate(width * (1.0 - 1e-12), h);
                let above = law.implicit_rate(width * (1.0 + 1e-12), h);
                assert!((below - eps).abs() <= 1e-11 * eps, "{below}");
                assert!((above - eps).abs() <= 1e-11 * eps, "{above}");
                assert_eq!(law.implicit_rate(width, h), width / h);
            }
        }
    }

    /// Odd, zero at zero, of the sign of `s`, non-decreasing and below the
    /// explicit rate, for the exponential and double-power laws.
    #[test]
    fn exponential_and_double_power_odd_monotone_below() {
        for h in [1e-5, 1e-3, 0.1] {
            assert_odd_monotone_below(
                &Exponential::new(2.0, 30.0, Sign).unwrap(),
                h,
                "exponential",
            );
            for a1 in ALPHA1S {
                for a2 in [0.01, 0.3, 0.5, 0.9] {
                    let law = DoublePower::new(3.0, a1, 7.0, a2).unwrap();
                    assert_odd_monotone_below(&law, h, "double power");
                }
            }
        }
    }

    /// Order 1 in `h` at a fixed `s`: the gap to the explicit rate halves
    /// with `h` (ratio 2 within 1e-3 at `h = 1e-7`), and for the
    /// exponential law it is `q h (q |s| + eps) / (1 + h q)`.
    #[test]
    fn exponential_and_double_power_converge_at_order_one() {
        let exp = Exponential::new(2.0, 30.0, Sign).unwrap();
        let dps = [
            DoublePower::new(3.0, 1.5, 7.0, 0.5).unwrap(),
            DoublePower::new(0.5, 3.0, 2.0, 0.2).unwrap(),
            DoublePower::new(10.0, 1.1, 1.0, 0.9).unwrap(),
        ];
        for s in [0.01_f64, 0.3, 2.0] {
            let e = |h: f64| exp.rate(s) - exp.implicit_rate(s, h);
            for h in [1e-3, 1e-5] {
                let want = 30.0 * h * (30.0 * s + 2.0) / (1.0 + h * 30.0);
                assert!((e(h) - want).abs() <= 1e-6 * want, "{s} {h}");
            }
            let h = 1e-7;
            let ratio = e(h) / e(h / 2.0);
            assert!((ratio - 2.0).abs() < 1e-3, "exponential at {s}: {ratio}");
            for dp in &dps {
                let d = |h: f64| dp.rate(s) - dp.implicit_rate(s, h);
                let ratio = d(h) / d(h / 2.0);
                assert!((ratio - 2.0).abs() < 1e-3, "{dp:?} at {s}: {ratio}");
            }
        }
    }

    /// The law alone, `s+ = s - h implicit_rate(s)`, reaches `s = 0`
    /// exactly from each start, `|s|` never increasing.
    fn reaches_zero<L: ImplicitRate<f64>>(law: &L, h: f64, strict: bool) {
        for s0 in [1.0, -3.0, 1e-6, 100.0] {
            let mut s: f64 = s0;
            for n in 0..1_000_000 {
                let next = s - h * law.implicit_rate(s, h);
                if strict {
                    assert!(next * s >= 0.0, "sign change at {n}: {s:e} -> {next:e}");
                } else {
                    // a step in the band ends within rounding of 0
                    let ulps = 4.0 * f64::EPSILON * s.abs();
                    assert!(next * s >= 0.0 || next.abs() <= ulps, "{s:e} -> {next:e}");
                }
                assert!(next.abs() <= s.abs());
                s = next;
                if s == 0.0 {
                    break;
                }
            }
            assert_eq!(s, 0.0, "from {s0}");
        }
    }

    /// Both laws reach 0 exactly: without a sign change at a period that
    /// is a power of two (where the band step `s - h (s / h)` is exact),
    /// and at another period with at most a sign change of the rounding of
    /// a step in the band.
    #[test]
    fn exponential_and_double_power_reach_zero() {
        let h = 2f64.powi(-13);
        let exp = Exponential::new(2.0, 30.0, Sign).unwrap();
        reaches_zero(&exp, h, true);
        reaches_zero(&exp, 1e-4, false);
        for (a1, a2) in [(1.5, 0.5), (3.0, 0.3), (1.2, 0.8)] {
            let law = DoublePower::new(20.0, a1, 20.0, a2).unwrap();
            reaches_zero(&law, h, true);
            reaches_zero(&law, 1e-4, false);
        }
    }

    /// `f32`: no NaN, finite where the explicit rate is, odd, within the
    /// explicit rate at the extremes of the format (zeros, subnormals,
    /// `1e38`, the largest value), and following `f64`.
    #[test]
    fn exponential_and_double_power_f32() {
        let exp = Exponential::new(2.0_f32, 5.0, Sign).unwrap();
        let dp = DoublePower::new(3.0_f32, 1.5, 2.0, 0.5).unwrap();
        let dp_steep = DoublePower::new(0.5_f32, 4.0, 2.0, 0.05).unwrap();
        let extremes = [
            0.0_f32,
            1e-45,
            f32::MIN_POSITIVE,
            1e-20,
            1.0,
            1e20,
            1e38,
            f32::MAX,
        ];
        let laws: [&dyn ImplicitRate<f32>; 3] = [&exp, &dp, &dp_steep];
        for h in [1e-6_f32, 1e-4, 1.0] {
            for x in extremes {
                for s in [x, -x] {
                    for law in laws {
                        let r = law.implicit_rate(s, h);
                        let explicit = law.rate(s);
                        assert!(!r.is_nan(), "{s:e}, {h}: NaN");
                        if explicit.is_finite() {
                            assert!(r.is_finite(), "{s:e}, {h}: {r}");
                            assert!(r.abs() <= explicit.abs(), "{s:e}, {h}: {r} > {explicit}");
                        }
                        assert!(r == 0.0 || r.signum() == s.signum(), "{s:e}: {r}");
                        assert_eq!(law.implicit_rate(-s, h), -r);
                    }
                }
            }
        }
        let exp64 = Exponential::new(2.0_f64, 5.0, Sign).unwrap();
        let dp64 = DoublePower::new(3.0_f64, 1.5, 2.0, 0.5).unwrap();
        for s in (-60..=40).map(|e| 10f64.powf(f64::from(e) / 10.0)) {
            for (r32, r64) in [
                (
                    exp.implicit_rate(s as f32, 1e-3),
                    exp64.implicit_rate(s, 1e-3),
                ),
                (
                    dp.implicit_rate(s as f32, 1e-3),
                    dp64.implicit_rate(s, 1e-3),
                ),
            ] {
                let rel = (f64::from(r32) - r64).abs() / r64;
                assert!(rel < 2e-5, "{s:e}: {r32} against {r64}");
            }
        }
    }

    /// The super-twisting step's equations solved by brute force:
    /// `g(y) = y - s + h (k1 |y|^(1/2) sign(y) + v + h k2 sign(y))` is
    /// increasing with a jump at 0; 0 is the root where the jump spans 0,
    /// else 400 bisections of `[-B, B]` find it.
    fn sta_bisection(k1: f64, k2: f64, s: f64, v: f64, h: f64) -> (f64, f64) {
        let g = |y: f64, sg: f64| y - s + h * (k1 * sign(y) * y.abs().sqrt() + v + h * k2 * sg);
        if g(0.0, -1.0) <= 0.0 && g(0.0, 1.0) >= 0.0 {
            return (0.0, s / h);
        }
        let bound = 2.0 * (s.abs() + h * v.abs() + h * h * k2) + 1.0;
        let (mut lo, mut hi) = (-bound, bound);
        for _ in 0..400 {
            let mid = lo + (hi - lo) / 2.0;
            if g(mid, sign(mid)) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let y = lo + (hi - lo) / 2.0;
        (y, v + h * k2 * sign(y))
    }

    /// The closed form is the solution of the implicit equations, with the
    /// rate `(s - s~) / h`, over a grid of `s`, `v`, `h` and gains.
    #[test]
    fn super_twisting_closed_form_matches_bisection() {
        let mut captured = 0;
        for (k1, k2) in [(30.0, 100.0), (1.0, 1.1), (4.7, 1e4)] {
            let law = ImplicitSuperTwisting::new(k1, k2).unwrap();
            for h in [1e-4, 1e-2, 0.5] {
                for s in [-50.0, -1.0, -1e-3, -1e-7, 0.0, 2e-9, 3e-5, 0.2, 7.0, 1e3] {
                    for v in [-300.0, -2.0, -1e-3, 0.0, 1e-5, 0.5, 40.0] {
                        let st = law.step(s, v, h);
                        let (y, v_next) = sta_bisection(k1, k2, s, v, h);
                        let scale = s.abs() + h * v.abs() + h * h * k2;
                        assert!(
                            (st.s_end - y).abs() <= 1e-12 * scale,
                            "{k1} {k2} {h} {s} {v}: {} vs {y}",
                            st.s_end
                        );
                        assert!((st.v - v_next).abs() <= 1e-12 * (v.abs() + h * k2 + s.abs() / h));
                        let rate = (s - st.s_end) / h;
                        let tol =
                            1e-12 * (s.abs() / h + v.abs() + h * k2 + k1 * st.s_end.abs().sqrt());
                        assert!((st.rate - rate).abs() <= tol, "{} vs {rate}", st.rate);
                        captured += usize::from(st.s_end == 0.0 && s != 0.0);
                        // inverting the rate gives the integral term back
                        let v_back = law.v_for_rate(s, st.rate, h);
                        let again = law.step(s, v_back, h);
                        assert!((again.rate - st.rate).abs() <= 1e-9 * (st.rate.abs() + h * k2));
                    }
                }
            }
        }
        assert!(captured > 10, "{captured}");
        assert_eq!(
            ImplicitSuperTwisting::new(1.0_f64, 0.0),
            Err(crate::Error::NotPositive("k2"))
        );
    }

    /// Unperturbed (`s+ = s~`), the implicit algorithm lands on `s = v = 0`
    /// exactly within finitely many steps and stays there, with finitely
    /// many sign changes of `s` on the way (the algorithm twists about the
    /// origin, in continuous time too); the explicit one keeps crossing.
    #[test]
    fn super_twisting_reaches_the_origin_exactly() {
        let l = 10.0_f64;
        let law = ImplicitSuperTwisting::new(1.5 * l.sqrt(), 1.1 * l).unwrap();
        for h in [1e-2, 1e-3] {
            for (s0, v0) in [
                (1.0, 0.0),
                (-3.0, 0.0),
                (0.5, 5.0),
                (1e-6, -2.0),
                (0.0, 1.0),
            ] {
                let (mut s, mut v) = (s0, v0);
                let mut reached = None;
                let mut changes = 0;
                for n in 0..(100.0 / h) as usize {
                    let st = law.step(s, v, h);
                    changes += usize::from(st.s_end * s < 0.0);
                    (s, v) = (st.s_end, st.v);
                    if reached.is_none() && s == 0.0 && v == 0.0 {
                        reached = Some(n);
                    }
                    if reached.is_some() {
                        assert!(s == 0.0 && v == 0.0, "left the origin at {n}");
                    }
                }
                let n = reached.unwrap_or_else(|| panic!("{h} {s0} {v0}: ({s:e}, {v:e})"));
                assert!(changes <= 4, "{h} {s0} {v0}: {changes} sign changes");
                // within a few times the continuous reaching time
                assert!((n as f64) * h < 20.0, "{h} {s0} {v0}: {n} steps");
            }
            // the explicit discretisation of the same law chatters
            let (mut s, mut v, mut crossings) = (1.0_f64, 0.0_f64, 0);
            for _ in 0..(100.0 / h) as usize {
                let next = s - h * (law.k1() * sign(s) * s.abs().sqrt() + v);
                v += h * law.k2() * sign(s);
                crossings += usize::from(next * s < 0.0);
                s = next;
            }
            assert!(crossings > 100, "explicit: {crossings}");
        }
    }

    /// With a perturbation of Lipschitz constant `L < k2` on the integral
    /// term (`v+ - h rho`, `|rho| <= L`: a disturbance of `s'` with that
    /// bound on its derivative, in the algorithm's own coordinates), `s`
    /// stays in a band of order `h^2`: at most `h^2 k2` after the
    /// transient.
    #[test]
    fn super_twisting_perturbed_band_is_order_h_squared() {
        let l = 10.0_f64;
        let law = ImplicitSuperTwisting::new(1.5 * l.sqrt(), 1.1 * l).unwrap();
        for h in [1e-2, 5e-3, 2.5e-3] {
            let (mut s, mut v) = (1.0_f64, 0.0_f64);
            let mut tail: f64 = 0.0;
            let steps = (40.0 / h) as usize;
            for n in 0..steps {
                let t = n as f64 * h;
                let rho = 0.9 * l * (3.0 * t).sin().signum() * (t.cos()).abs();
                let st = law.step(s, v, h);
                (s, v) = (st.s_end, st.v - h * rho);
                if t > 20.0 {
                    tail = tail.max(s.abs());
                }
            }
            assert!(tail <= h * h * law.k2(), "{h}: {tail:e}");
        }
    }

    /// `f32`: the step is finite and never NaN at the extremes of the
    /// format, and follows `f64`.
    #[test]
    fn super_twisting_f32() {
        let l32 = ImplicitSuperTwisting::new(30.0_f32, 100.0).unwrap();
        let l64 = ImplicitSuperTwisting::new(30.0_f64, 100.0).unwrap();
        for s in [
            0.0_f32, -0.0, 1e-45, -1e-40, 1e-20, 0.3, -7.0, 1e20, 1e38, -1e38,
        ] {
            for v in [0.0_f32, 1e-30, -2.0, 5e3, -1e30] {
                let st = l32.step(s, v, 1e-4);
                assert!(
                    st.s_end.is_finite() && st.v.is_finite() && st.rate.is_finite(),
                    "{s:e} {v:e}: {st:?}"
                );
                let st64 = l64.step(f64::from(s), f64::from(v), f64::from(1e-4_f32));
                let scale = st64.rate.abs() + f64::from(v).abs() + 1e-2;
                assert!(
                    (f64::from(st.rate) - st64.rate).abs() <= 1e-5 * scale,
                    "{s:e} {v:e}: {st:?} {st64:?}"
                );
            }
        }
    }
}
