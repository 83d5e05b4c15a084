//! Filtered backward difference: `(y[k] - y[k-1]) / dt` through a
//! first-order low-pass `1 / (tau s + 1)`.
//!
//! The low-pass is discretised exactly at the sample period: with
//! `a = exp(-dt / tau)` its pole maps to `z = a`, and the filtered estimate
//! obeys
//!
//! ```text
//! v[k] = (y[k] - y[k-1]) / dt
//! d[k] = a d[k-1] + (1 - a) v[k]
//! ```
//!
//! The current raw difference `v[k]` enters without an extra sample of
//! delay, so a ramp of slope `m` gives `d[k] -> m` geometrically with ratio
//! `a`, and `tau = 0` (`a = 0`) is the plain backward difference. The
//! difference itself lags the true derivative by half a sample (`dt / 2`),
//! the low-pass by about `tau` more.

use super::DerivativeEstimator;
use crate::error::Result;
use crate::real::Real;

/// The pole `a = exp(-dt / tau)` of the exactly discretised low-pass
/// ([`Real::exp_own`], the constructors' `exp`); `tau = 0` gives `a = 0`
/// (no filtering). `dt > 0`, `tau >= 0` are the caller's to check.
#[inline]
pub(crate) fn pole<T: Real>(dt: T, tau: T) -> T {
    if tau > T::zero() {
        (-dt / tau).exp_own()
    } else {
        T::zero()
    }
}

/// One step of the filtered difference: the new estimate from the previous
/// sample `x_prev`, the previous estimate `d_prev` and the sample `x`.
/// Returns `None` when the result is not finite (an overflow of the
/// difference), so that the caller can keep its state.
#[inline]
pub(crate) fn step<T: Real>(a: T, dt: T, x_prev: T, d_prev: T, x: T) -> Option<T> {
    let v = (x - x_prev) / dt;
    let d = a * d_prev + (T::one() - a) * v;
    if d.is_finite() { Some(d) } else { None }
}

/// Backward difference through a first-order low-pass of time constant
/// `tau`, discretised exactly (see the [module documentation](self)).
///
/// ```
/// use smc_core::derivative::{DerivativeEstimator, filtered::FilteredDifference};
/// // dt = 0.1 s, tau = 0.1 s: a = exp(-1) = 0.367879...
/// let mut d = FilteredDifference::<f64>::new(0.1, 0.1).unwrap();
/// assert_eq!(d.update(0.0), 0.0); // first sample: bumpless, estimate 0
/// // v = (1 - 0)/0.1 = 10, d = (1 - a) 10 = 6.321206
/// assert!((d.update(1.0) - 6.321_205_588).abs() < 1e-8);
///
/// let mut d = FilteredDifference::<f32>::new(0.1, 0.1).unwrap();
/// d.update(0.0);
/// assert!((d.update(1.0) - 6.321_206).abs() < 1e-5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredDifference<T> {
    pub(crate) dt: T,
    pub(crate) tau: T,
    pub(crate) a: T,
    pub(crate) y_prev: T,
    pub(crate) d: T,
    pub(crate) started: bool,
}

impl<T: Real> FilteredDifference<T> {
    /// A filtered difference at sample period `dt` (s, `> 0`) with low-pass
    /// time constant `tau` (s, `>= 0`; `0` is the plain difference).
    ///
    /// Errors: [`Error::NonFinite`](crate::Error::NonFinite),
    /// [`Error::NotPositive`](crate::Error::NotPositive) naming `dt`;
    /// [`Error::NonFinite`](crate::Error::NonFinite),
    /// [`Error::Negative`](crate::Error::Negative) naming `tau`.
    ///
    /// The body is [`new_const`](FilteredDifference::<f32>::new_const)'s,
    /// given the pole this build computes.
    pub fn new(dt: T, tau: T) -> Result<Self> {
        T::filtered_difference(dt, tau)
    }

    /// The low-pass time constant `tau`, s.
    pub fn tau(&self) -> T {
        self.tau
    }

    /// The discrete pole `a = exp(-dt / tau)` (dimensionless, in `[0, 1)`).
    pub fn pole(&self) -> T {
        self.a
    }
}

impl<T: Real> DerivativeEstimator<T> for FilteredDifference<T> {
    /// Feeds the sample `y` and returns the estimate of `y'` (units of `y`
    /// per second). The first sample after construction or reset only
    /// initialises (estimate 0). A non-finite `y`, or a difference that
    /// overflows, leaves the state untouched and returns the last estimate.
    fn update(&mut self, y: T) -> T {
        if super::steps_on(self, y)
            && let Some(d) = step(self.a, self.dt, self.y_prev, self.d, y)
        {
            self.y_prev = y;
            self.d = d;
        }
        self.d
    }

    super::tracked_state_methods!(y_prev, d);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Error;
    use crate::real::assert_close as close;

    /// dt = 0.1, tau = 0.1, a = exp(-1) = 0.36787944117144233.
    /// y = 0, 1, 3, 3:
    ///   k=0: init, d = 0
    ///   k=1: v = 10, d = (1 - a) 10                 = 6.321205588285577
    ///   k=2: v = 20, d = a 6.3212055883 + (1-a) 20  = 14.967852755
    ///   k=3: v = 0,  d = a 14.967852755             = 5.506343...
    fn hand_steps<T: Real>(tol: f64) {
        let mut f = FilteredDifference::<T>::new(T::c(0.1), T::c(0.1)).unwrap();
        close(f.pole(), 0.367_879_441_171_442_33, tol);
        assert!(!f.is_started());
        close(f.update(T::zero()), 0.0, 0.0);
        assert!(f.is_started());
        close(f.update(T::one()), 6.321_205_588_285_577, tol * 10.0);
        let d2 = 0.367_879_441_171_442_33 * 6.321_205_588_285_577
            + (1.0 - 0.367_879_441_171_442_33) * 20.0;
        close(f.update(T::c(3.0)), d2, tol * 30.0);
        close(
            f.update(T::c(3.0)),
            0.367_879_441_171_442_33 * d2,
            tol * 30.0,
        );
        close(f.estimate(), 0.367_879_441_171_442_33 * d2, tol * 30.0);
    }

    crate::real::test_in_f32_and_f64! {
        hand_computed_steps => hand_steps(1e-6, 1e-13);
    }

    /// tau = 0 is the plain backward difference: y = 1, 1.5, 1.25 at
    /// dt = 0.5 gives 0, 1, -0.5 exactly.
    fn plain<T: Real>() {
        let mut f = FilteredDifference::<T>::new(T::c(0.5), T::zero()).unwrap();
        assert_eq!(f.pole(), T::zero());
        assert_eq!(f.update(T::one()), T::zero());
        assert_eq!(f.update(T::c(1.5)), T::one());
        assert_eq!(f.update(T::c(1.25)), T::c(-0.5));
    }

    crate::real::test_in_f32_and_f64! {
        plain_difference => plain;
    }

    /// A ramp of slope 3 starting at an offset: the first estimate is 0
    /// (no spike from the offset), then d[k] = 3 (1 - a^k) -> 3.
    fn ramp<T: Real>(tol: f64) {
        let dt = 1e-3;
        let mut f = FilteredDifference::<T>::new(T::c(dt), T::c(5e-3)).unwrap();
        let a = (-0.2_f64).exp();
        for k in 0..200 {
            let y = T::c(100.0 + 3.0 * dt * k as f64);
            let d = f.update(y);
            if k == 0 {
                assert_eq!(d, T::zero());
            } else {
                close(d, 3.0 * (1.0 - a.powi(k)), tol);
            }
        }
        close(f.estimate(), 3.0, tol);
    }

    #[test]
    fn ramp_converges_to_slope() {
        // f32: y ~ 100 with ulp ~ 7.6e-6, divided by dt = 1e-3.
        ramp::<f32>(2e-2);
        ramp::<f64>(1e-8);
    }

    fn faults<T: Real>() {
        let fresh = FilteredDifference::<T>::new(T::c(0.1), T::c(0.2)).unwrap();
        let mut f = crate::derivative::assert_non_finite_samples_keep_state(fresh, T::nan());
        // an overflowing difference keeps the state
        let mut g = FilteredDifference::<T>::new(T::c(0.1), T::zero()).unwrap();
        g.update(-T::max_value());
        assert_eq!(g.update(T::max_value()), T::zero());
        // init with a given value: the estimate starts there
        f.init(T::one(), T::c(4.0));
        assert_eq!(f.estimate(), T::c(4.0));
        assert!(f.is_started());
    }

    crate::real::test_in_f32_and_f64! {
        non_finite_samples_keep_state => faults;
    }

    #[test]
    fn invalid_parameters() {
        assert_eq!(
            FilteredDifference::new(0.0, 0.1).unwrap_err(),
            Error::NotPositive("dt")
        );
        assert_eq!(
            FilteredDifference::new(-1.0_f32, 0.1).unwrap_err(),
            Error::NotPositive("dt")
        );
        assert_eq!(
            FilteredDifference::new(f64::NAN, 0.1).unwrap_err(),
            Error::NonFinite("dt")
        );
        assert_eq!(
            FilteredDifference::new(0.1, -0.1).unwrap_err(),
            Error::Negative("tau")
        );
        assert_eq!(
            FilteredDifference::new(0.1_f32, f32::INFINITY).unwrap_err(),
            Error::NonFinite("tau")
        );
    }
}
