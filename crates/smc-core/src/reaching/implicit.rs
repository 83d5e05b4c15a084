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

use super::{ConstantRate, PowerRate, ReachingLaw};
use crate::error::Result;
use crate::real::{Real, sign};
use crate::switching::Sign;

/// The Newton iterations of the power rate law's implicit step at
/// `alpha != 1/2`. Eight bring the relative residual of
/// `q^(1/alpha) + h k q = |s|` below `1e-12` in `f64` for `alpha` in
/// `[0.01, 0.99]`, `|s|` in `[1e-15, 1e8]` and `h k` in `[1e-12, 1e6]`
/// (the tests check a grid of them; five leave residuals of `1e-5` at
/// `alpha = 0.01`).
pub const NEWTON_STEPS: usize = 8;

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
            let root = (hk * hk + T::c(4.0) * a).sqrt();
            if root.is_finite() {
                T::c(2.0) * a / (hk + root)
            } else {
                // |s| or h k beyond 1e154: the root's asymptote, the
                // smaller of its two upper bounds
                a.sqrt().min(a / hk)
            }
        } else {
            power_root(a, hk, self.alpha)
        };
        self.k * (sign(s) * q)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `alpha` values across `(0, 1)`, `1/2` included.
    const ALPHAS: [f64; 10] = [0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.95, 0.99];

    fn grid() -> impl Iterator<Item = f64> {
        (-150..=80).map(|e| 10f64.powf(f64::from(e) / 10.0))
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
            let h = 1e-3;
            assert_eq!(law.implicit_rate(0.0, h), 0.0);
            let mut prev = 0.0;
            for s in grid() {
                let r = law.implicit_rate(s, h);
                assert_eq!(law.implicit_rate(-s, h), -r, "odd at {s:e}");
                assert!(
                    r > 0.0 && r >= prev,
                    "alpha {alpha}: {r:e} after {prev:e} at {s:e}"
                );
                assert!(
                    r <= law.rate(s),
                    "alpha {alpha}: above the explicit rate at {s:e}"
                );
                prev = r;
            }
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
}
