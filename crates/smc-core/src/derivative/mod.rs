//! Derivative estimation for speed-only measurement.
//!
//! Every sliding-mode law needs the acceleration `y'`. Where only the speed
//! `y` is measured, a [`DerivativeEstimator`] builds `y'` from the samples
//! of `y`, and [`WithEstimator`] plugs one in front of any [`Controller`]:
//!
//! - [`filtered::FilteredDifference`]: backward difference through an
//!   exactly discretised first-order low-pass (linear, cheap, lags by about
//!   `dt / 2 + tau`);
//! - [`levant::Levant`]: Levant's robust exact differentiator (nonlinear,
//!   exact after a finite transient for `|y''| <= L`, accuracy of the order
//!   of `L dt` when sampled).
//!
//! ```
//! use smc_core::derivative::{WithEstimator, filtered::FilteredDifference};
//! use smc_core::controller::pid::{Pid, PidConfig};
//! use smc_core::{Controller, Measurement, Reference, Status};
//!
//! let pid = Pid::new(PidConfig::new(2.0_f64, 0.0, 0.0, 1e-3, 12.0)).unwrap();
//! let est = FilteredDifference::new(1e-3, 0.0).unwrap();
//! let mut c = WithEstimator::new(pid, est);
//! let out = c.step(&Reference::constant(1.0), &Measurement::speed(0.5));
//! assert!(out.status.contains(Status::ESTIMATED_DERIVATIVE));
//! assert!((out.u - 1.0).abs() < 1e-12); // kp e = 2 * 0.5
//! ```

use crate::controller::{Controller, Measurement, Output, Reference, Status};
use crate::error::Result;
use crate::real::Real;

/// Whether `update` steps on the sample `y`: not when it is non-finite
/// (the state is kept) nor when it is the first after construction or
/// reset (it initialises `estimator`, estimate 0).
#[inline(always)]
pub(crate) fn steps_on<T: Real>(estimator: &mut impl DerivativeEstimator<T>, y: T) -> bool {
    if !y.is_finite() {
        return false;
    }
    if !estimator.is_started() {
        estimator.init(y, T::zero());
        return false;
    }
    true
}

/// `init`, `reset`, `estimate`, `is_started` and `dt` of an estimator that
/// tracks the signal in the field `$y` and its derivative in `$d`, with
/// the flag `started` and the sample period `dt`: one definition for every
/// estimator.
macro_rules! tracked_state_methods {
    ($y:ident, $d:ident) => {
        fn init(&mut self, y: T, y_dot: T) {
            if y.is_finite() {
                self.$y = y;
                self.$d = if y_dot.is_finite() { y_dot } else { T::zero() };
                self.started = true;
            }
        }

        fn reset(&mut self) {
            self.$y = T::zero();
            self.$d = T::zero();
            self.started = false;
        }

        fn estimate(&self) -> T {
            self.$d
        }

        fn is_started(&self) -> bool {
            self.started
        }

        fn dt(&self) -> T {
            self.dt
        }
    };
}
pub(crate) use tracked_state_methods;

/// The contract on non-finite samples of an estimator built as `fresh`: the
/// non-finite first sample `first` neither starts it nor moves its estimate
/// from 0; once started, each non-finite sample returns the last estimate
/// and leaves the state as it was; `reset` returns it to `fresh`. Returns
/// the reset estimator.
#[cfg(test)]
pub(crate) fn assert_non_finite_samples_keep_state<T, D>(fresh: D, first: T) -> D
where
    T: Real,
    D: DerivativeEstimator<T> + Copy + PartialEq + core::fmt::Debug,
{
    let mut d = fresh;
    assert_eq!(d.update(first), T::zero());
    assert!(!d.is_started());
    d.update(T::one());
    let last = d.update(T::c(2.0));
    let before = d;
    for bad in [T::nan(), T::infinity(), T::neg_infinity()] {
        assert_eq!(d.update(bad), last);
        assert_eq!(d, before);
    }
    d.reset();
    assert_eq!(d, fresh);
    d
}

pub mod filtered;
pub mod levant;

pub use filtered::FilteredDifference;
pub use levant::Levant;

/// An estimator of the time derivative of a sampled signal, stepped once
/// per sample at its fixed sample period.
///
/// Contract: `update` never panics; a non-finite sample leaves the state
/// untouched and returns the last estimate; the returned estimate is always
/// finite. The first sample after construction or [`reset`](Self::reset)
/// only initialises the state (estimate 0), so the start is bumpless: no
/// difference against an undefined previous sample.
pub trait DerivativeEstimator<T: Real> {
    /// Feeds the sample `y` of the current sample instant and returns the
    /// estimate of `y'` (units of `y` per second).
    fn update(&mut self, y: T) -> T;
    /// Initialises from a sample `y` and a known derivative `y_dot` (units
    /// of `y` per second; a non-finite `y_dot` is taken as 0), as the first
    /// sample would, but starting the estimate at `y_dot`. A non-finite `y`
    /// is ignored.
    fn init(&mut self, y: T, y_dot: T);
    /// Returns to the freshly built state: the next `update` initialises.
    fn reset(&mut self);
    /// The last estimate of `y'` (units of `y` per second), 0 before the
    /// first sample.
    fn estimate(&self) -> T;
    /// True once a finite sample has initialised the state.
    fn is_started(&self) -> bool;
    /// The sample period `dt`, s.
    fn dt(&self) -> T;
}

impl<T: Real, D: DerivativeEstimator<T> + ?Sized> DerivativeEstimator<T> for &mut D {
    fn update(&mut self, y: T) -> T {
        (**self).update(y)
    }
    fn init(&mut self, y: T, y_dot: T) {
        (**self).init(y, y_dot)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn estimate(&self) -> T {
        (**self).estimate()
    }
    fn is_started(&self) -> bool {
        (**self).is_started()
    }
    fn dt(&self) -> T {
        (**self).dt()
    }
}

/// A controller whose `y'` is estimated from `y` when it is not measured.
///
/// On each step:
///
/// - `y_dot: None`: the estimator is fed `y` and its estimate is passed to
///   the inner controller as `y_dot`; the output raises
///   [`Status::ESTIMATED_DERIVATIVE`]. (The flag is raised even when `y` is
///   non-finite and the inner controller faults: the `y'` it was given was
///   the estimate.)
/// - `y_dot: Some(v)`: the measurement passes through unchanged; the
///   estimator is still fed `y` so that it stays warm for a later
///   speed-only sample. If it has not started yet and `v` is finite, it is
///   initialised with `v`.
/// - A non-finite `y` is never fed to the estimator; the inner controller
///   sees it and raises [`Status::FAULT`]. A finite `y` is fed to the
///   estimator even when another input (the reference) is non-finite and
///   the inner controller faults: the estimator runs on the sample clock
///   and a skipped sample would bias its next difference.
///
/// [`reset`](Controller::reset) resets both. The sample periods of the two
/// parts are the caller's to match; [`dt`](Controller::dt) and
/// [`u_max`](Controller::u_max) are those of the inner controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WithEstimator<C, D> {
    /// The wrapped controller.
    pub inner: C,
    /// The estimator of `y'`.
    pub estimator: D,
}

impl<C, D> WithEstimator<C, D> {
    /// Wraps `inner` with `estimator`; their sample periods are the
    /// caller's to match (see [`checked`](Self::checked)). A `const fn`,
    /// for a controller in a `static` (see [`crate::const_build`]).
    pub const fn new(inner: C, estimator: D) -> Self {
        Self { inner, estimator }
    }

    /// Wraps `inner` with `estimator`, checking that their sample periods
    /// agree (to 1e-9 relative): a differentiator at another rate would
    /// scale every `y'` it gives. Error: [`Error::Inconsistent`](crate::Error::Inconsistent) naming
    /// `dt`.
    pub fn checked<T: Real>(inner: C, estimator: D) -> Result<Self>
    where
        C: Controller<T>,
        D: DerivativeEstimator<T>,
    {
        crate::error::check::same_period(
            inner.dt(),
            estimator.dt(),
            "the estimator's sample period differs from the controller's",
        )?;
        Ok(Self { inner, estimator })
    }
}

impl<T: Real, C: Controller<T>, D: DerivativeEstimator<T>> Controller<T> for WithEstimator<C, D> {
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        let y = measurement.y;
        match measurement.y_dot {
            Some(v) => {
                if y.is_finite() {
                    if !self.estimator.is_started() && v.is_finite() {
                        self.estimator.init(y, v);
                    } else {
                        self.estimator.update(y);
                    }
                }
                self.inner.step(reference, measurement)
            }
            None => {
                let y_dot = if y.is_finite() {
                    self.estimator.update(y)
                } else {
                    self.estimator.estimate()
                };
                let m = Measurement {
                    y_dot: Some(y_dot),
                    ..*measurement
                };
                let mut out = self.inner.step(reference, &m);
                out.status.insert(Status::ESTIMATED_DERIVATIVE);
                out
            }
        }
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.estimator.reset();
    }

    #[inline(always)]
    fn applied(&mut self, u: T) {
        self.inner.applied(u);
    }

    crate::controller::common::timing_of!(inner);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stand-in controller that records the measurement it was given and
    /// faults on a non-finite one, as the contract requires.
    #[derive(Debug, Clone, Copy, Default)]
    struct Probe<T> {
        seen: Option<Measurement<T>>,
        resets: u32,
    }

    impl<T: Real> Controller<T> for Probe<T> {
        fn step(&mut self, _r: &Reference<T>, m: &Measurement<T>) -> Output<T> {
            self.seen = Some(*m);
            let ok = m.y.is_finite() && m.y_dot.is_some_and(|v| v.is_finite());
            let status = if ok { Status::NONE } else { Status::FAULT };
            Output {
                status,
                ..Output::default()
            }
        }
        fn reset(&mut self) {
            self.resets += 1;
        }
        fn dt(&self) -> T {
            T::c(0.5)
        }
        fn u_max(&self) -> T {
            T::c(3.0)
        }
    }

    fn seen_y_dot<T: Real>(c: &WithEstimator<Probe<T>, FilteredDifference<T>>) -> Option<T> {
        c.inner.seen.and_then(|m| m.y_dot)
    }

    /// Plain difference at dt = 0.5: y = 1, 2, 2.5 gives y' = 0, 2, 1.
    fn wrapper<T: Real>() {
        let r = Reference::constant(T::zero());
        let est = FilteredDifference::new(T::c(0.5), T::zero()).unwrap();
        let mut c = WithEstimator::new(Probe::<T>::default(), est);
        assert_eq!(Controller::<T>::dt(&c), T::c(0.5));
        assert_eq!(Controller::<T>::u_max(&c), T::c(3.0));

        let out = c.step(&r, &Measurement::speed(T::one()));
        assert!(out.status.contains(Status::ESTIMATED_DERIVATIVE));
        assert!(!out.status.contains(Status::FAULT));
        assert_eq!(seen_y_dot(&c), Some(T::zero()));

        c.step(&r, &Measurement::speed(T::c(2.0)));
        assert_eq!(seen_y_dot(&c), Some(T::c(2.0)));

        // measured derivative passes through, the estimator keeps running
        let out = c.step(&r, &Measurement::full(T::c(2.5), T::c(7.0)));
        assert!(!out.status.contains(Status::ESTIMATED_DERIVATIVE));
        assert_eq!(seen_y_dot(&c), Some(T::c(7.0)));
        assert_eq!(c.estimator.estimate(), T::one());

        // non-finite speed: estimator untouched, inner faults, last estimate given
        let before = c.estimator;
        let out = c.step(&r, &Measurement::speed(T::nan()));
        assert!(out.status.contains(Status::FAULT));
        assert!(out.status.contains(Status::ESTIMATED_DERIVATIVE));
        assert_eq!(c.estimator, before);
        assert_eq!(seen_y_dot(&c), Some(T::one()));
        let out = c.step(&r, &Measurement::full(T::infinity(), T::one()));
        assert!(out.status.contains(Status::FAULT));
        assert_eq!(c.estimator, before);

        // recovery
        let out = c.step(&r, &Measurement::speed(T::c(3.0)));
        assert!(!out.status.contains(Status::FAULT));
        assert_eq!(seen_y_dot(&c), Some(T::one()));

        // reset resets both
        c.reset();
        assert_eq!(c.inner.resets, 1);
        assert!(!c.estimator.is_started());
        // a measured first sample initialises the estimator with its value
        c.step(&r, &Measurement::full(T::c(10.0), T::c(4.0)));
        assert_eq!(c.estimator.estimate(), T::c(4.0));
        c.step(&r, &Measurement::speed(T::c(11.0)));
        assert_eq!(seen_y_dot(&c), Some(T::c(2.0)));
    }

    crate::real::test_in_f32_and_f64! {
        wrapper_fills_and_passes_through => wrapper;
    }

    #[test]
    fn checked_compares_the_sample_periods() {
        use crate::Error;
        let pid = crate::Pid::new(crate::PidConfig::new(2.0_f64, 0.0, 0.0, 1e-3, 12.0)).unwrap();
        let same = FilteredDifference::new(1e-3, 0.0).unwrap();
        assert!(WithEstimator::checked(pid, same).is_ok());
        let other = FilteredDifference::new(1e-4, 0.0).unwrap();
        assert!(matches!(
            WithEstimator::checked(pid, other),
            Err(Error::Inconsistent { name: "dt", .. })
        ));
    }

    #[test]
    fn works_through_mut_references() {
        let mut est = FilteredDifference::new(0.5_f64, 0.0).unwrap();
        let mut probe = Probe::<f64>::default();
        {
            let mut c = WithEstimator::new(&mut probe, &mut est);
            c.step(&Reference::constant(0.0), &Measurement::speed(1.0));
            c.step(&Reference::constant(0.0), &Measurement::speed(2.0));
        }
        assert_eq!(est.estimate(), 2.0);
        assert_eq!(probe.seen.and_then(|m| m.y_dot), Some(2.0));
    }
}
