//! The built controller of a setup: [`AnyController`], one concrete type
//! over every controller of the spec family, its `y'` estimator, encoder
//! observer, supervision and set-point shaper, in either precision.

use super::controller::BareController;
use super::estimator::AnyEstimator;
use super::observer::AnyObserver;
use crate::observer::{self, EncoderObserver};
use crate::setpoint::{Shaped, Shaper};
use crate::{Controller, Error, Measurement, Output, Reference, WithEstimator};

/// Any controller of `smc-core`, built from a [`ControllerSetup`](super::ControllerSetup), with `y'`
/// estimated when the measurement lacks it, and fed by an encoder observer
/// when it has one and the measurement carries a count (the two apart, as
/// [`crate::observer::observed_step`] lets them be, so that a setup
/// without an observer steps exactly as before).
///
/// In the precision `T`: `f64` ([`ControllerSetup::build`](super::ControllerSetup::build)) or `f32`, the
/// controller the `f32` firmware export builds
/// ([`ControllerSetup::build_as`](super::ControllerSetup::build_as)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnyController<T: crate::Real = f64> {
    /// The controller and its estimator.
    pub inner: WithEstimator<BareController<T>, AnyEstimator<T>>,
    /// The encoder observer, if any.
    pub observer: Option<AnyObserver<T>>,
    /// Whether the observer's disturbance estimate is fed forward.
    pub feed_forward: bool,
    /// The encoder supervision, if any (with an observer).
    pub supervisor: Option<observer::Supervisor<T>>,
    /// The set-point shaper, if any: it sits between the observer and the
    /// controller, as [`Shaped`] inside [`Observed`](observer::Observed),
    /// so it starts from the estimate.
    pub shaper: Option<Shaper<T>>,
    /// The command applied over the current period, V (what the
    /// supervisor checks the next count against).
    pub u_applied: T,
}

impl<T: crate::Real> AnyController<T> {
    /// Checks that the encoder its observer reads, if it has one, is the
    /// one `sensor` has ([`check_encoder`](super::check_encoder)).
    pub fn check_sensor<S: super::EncoderSensor + ?Sized>(&self, sensor: &S) -> Result<(), Error> {
        match &self.observer {
            Some(obs) => super::check_encoder(obs.encoder(), sensor),
            None => Ok(()),
        }
    }

    /// The latched sensor fault of the supervision, if any.
    pub fn fault(&self) -> Option<observer::SensorFault> {
        self.supervisor.and_then(|s| s.fault())
    }
    /// Clears the supervision's latched fault and restarts the loop (as
    /// [`Supervised::clear_fault`](observer::Supervised::clear_fault)).
    pub fn clear_fault(&mut self) {
        if let Some(s) = &mut self.supervisor {
            s.clear_fault();
            self.inner.reset();
            if let Some(sh) = &mut self.shaper {
                sh.unanchor();
            }
            if let Some(obs) = &mut self.observer {
                obs.reset();
            }
            self.u_applied = T::zero();
        }
    }

    /// Live re-tuning of the encoder observer's bandwidth (rad/s, rounded
    /// to the nearest `T`), its estimate kept
    /// ([`AnyObserver::set_bandwidth`]). Errors: naming `bandwidth`
    /// (nothing changes), or `observer` when there is none.
    pub fn set_observer_bandwidth(&mut self, bandwidth: f64) -> Result<(), Error> {
        match &mut self.observer {
            Some(obs) => obs.set_bandwidth(T::c(bandwidth)),
            None => Err(Error::Inconsistent {
                name: "observer",
                why: "the controller has no encoder observer to re-tune",
            }),
        }
    }

    /// The inner controller alone, where stepping it gives the outputs of
    /// stepping the whole: `y_dot_measured` says the caller gives `y'` at
    /// every sample, so the estimator passes the measurement through and
    /// its state reaches no output (see [`WithEstimator`]), and the setup
    /// has no encoder observer. `None` otherwise. Stepping the inner
    /// controller alone leaves the estimator as it is, not fed; and
    /// [`applied`](Controller::applied) reaches the inner controller
    /// directly, where the whole passes it to the observer only (no
    /// controller of [`BareController`] uses it). A loop that checks this once
    /// saves the estimator, the observer check and a level of dispatch per
    /// sample (motor-plant's `simulate_any_into`).
    pub fn measured_inner(&mut self, y_dot_measured: bool) -> Option<&mut BareController<T>> {
        if y_dot_measured && self.observer.is_none() && self.shaper.is_none() {
            Some(&mut self.inner.inner)
        } else {
            None
        }
    }
}

/// One step of the stack `inner` behind the encoder observer and its
/// supervision, when the setup has them and the measurement carries a
/// count (as [`AnyController::step`] runs it, with or without the shaper
/// in `inner`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_stack<T: crate::Real, C: Controller<T>>(
    inner: &mut C,
    observer: &mut Option<AnyObserver<T>>,
    supervisor: &mut Option<observer::Supervisor<T>>,
    u_applied: &mut T,
    feed_forward: bool,
    reference: &Reference<T>,
    measurement: &Measurement<T>,
) -> Output<T> {
    match (observer, measurement.count) {
        (Some(obs), Some(count)) => match supervisor {
            None => observer::observed_step(inner, obs, reference, count, feed_forward),
            Some(sup) => {
                let out = observer::supervision::supervised_step(
                    inner,
                    obs,
                    sup,
                    *u_applied,
                    reference,
                    count,
                    feed_forward,
                );
                *u_applied = out.u;
                out
            }
        },
        _ => inner.step(reference, measurement),
    }
}

impl<T: crate::Real> Controller<T> for AnyController<T> {
    #[inline(always)]
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        let Self {
            inner,
            observer,
            feed_forward,
            supervisor,
            shaper,
            u_applied,
        } = self;
        match shaper {
            None => step_stack(
                inner,
                observer,
                supervisor,
                u_applied,
                *feed_forward,
                reference,
                measurement,
            ),
            Some(sh) => {
                let mut shaped = Shaped::new(inner, *sh);
                let out = step_stack(
                    &mut shaped,
                    observer,
                    supervisor,
                    u_applied,
                    *feed_forward,
                    reference,
                    measurement,
                );
                *sh = shaped.shaper;
                out
            }
        }
    }
    #[inline(always)]
    fn applied(&mut self, u: T) {
        if let Some(obs) = &mut self.observer {
            obs.apply(u);
        }
        self.u_applied = u;
    }
    fn reset(&mut self) {
        self.inner.reset();
        if let Some(obs) = &mut self.observer {
            obs.reset();
        }
        if let Some(sup) = &mut self.supervisor {
            sup.reset();
        }
        if let Some(sh) = &mut self.shaper {
            sh.unanchor();
        }
        self.u_applied = T::zero();
    }
    fn dt(&self) -> T {
        self.inner.dt()
    }
    fn u_max(&self) -> T {
        self.inner.u_max()
    }
}
