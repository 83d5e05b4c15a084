//! Tracking observer (a phase-locked loop on the count): position, speed
//! and acceleration of a constant-acceleration model, all three poles at
//! one bandwidth.
//!
//! ODrive and moteus run the two-state version of this loop (position and
//! speed, critically damped, about 1000 rad/s). The 2-SMC also needs the
//! acceleration, so this one carries it as a third state rather than
//! differentiating the speed estimate; its error dynamics have a triple
//! pole, the discrete image `exp(-bandwidth dt)` of a critically damped
//! continuous loop at `bandwidth`. In continuous time its gains would be
//! `3 w, 3 w^2, w^3` (position, speed, acceleration per unit of position
//! error); the discrete gains are placed exactly (see [`super::count_observer`]).
//!
//! **Tuning rule.** [`DEFAULT_BANDWIDTH`] = 1000 rad/s, the drives' usual
//! choice, capped at `0.25 / dt` so that the loop stays well inside the
//! sample rate (the cap binds below 4 kHz). Quantisation noise on the
//! acceleration grows as `bandwidth^(5/2)`: the model-based observer is
//! the better source of `y'` for a sliding-mode law; this one needs no
//! model.
//!
//! **Standstill.** When the speed estimate is within half the speed
//! correction that one count of innovation causes, the reported speed is
//! 0: a shaft at rest on the edge between two counts reads as at rest,
//! not as dithering (the state itself runs on, so no bias builds up).

use super::count_observer::CountObserver;
use super::{Encoder, EncoderObserver, Estimate};
use crate::error::Result;
use crate::real::Real;

/// The default bandwidth, rad/s (before the `0.25 / dt` cap).
pub const DEFAULT_BANDWIDTH: f64 = 1000.0;

/// The default bandwidth at sample period `dt` (s): `min(1000, 0.25 / dt)`
/// rad/s.
pub fn default_bandwidth(dt: f64) -> f64 {
    DEFAULT_BANDWIDTH.min(0.25 / dt)
}

/// Tracking observer on an encoder count (see the [module docs](self)).
///
/// ```
/// use smc_core::observer::{Encoder, EncoderObserver, TrackingObserver};
/// let enc = Encoder::new(1000, 32).unwrap();
/// let mut obs = TrackingObserver::<f64>::new(enc, 1e-3, 100.0).unwrap();
/// // 6 rpm = 0.1 rev/s = 100 counts/s = 0.1 count per 1 ms sample: the
/// // count steps once every 10 samples, the estimate is smooth
/// let mut sum = 0.0;
/// for k in 0..5000u32 {
///     let est = obs.update(k / 10);
///     if k >= 4000 {
///         sum += est.y * 1000.0; // krpm -> rpm
///     }
/// }
/// assert!((sum / 1000.0 - 6.0).abs() < 0.05);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingObserver<T> {
    pub(crate) core: CountObserver<T, 3>,
    pub(crate) bandwidth: T,
    pub(crate) encoder: Encoder,
    /// Half the speed correction of one count, counts per sample.
    pub(crate) dead_band: T,
    pub(crate) standstill: bool,
}

impl<T: Real> TrackingObserver<T> {
    /// A tracking observer on `encoder` at sample period `dt` (s) with its
    /// triple pole at `bandwidth` (rad/s), with the standstill dead band.
    ///
    /// Errors: [`Error::NonFinite`](crate::Error::NonFinite) or
    /// [`Error::NotPositive`](crate::Error::NotPositive) naming `dt` or
    /// `bandwidth`; [`Error::OutOfRange`](crate::Error::OutOfRange) naming
    /// `bandwidth` when `bandwidth dt > 2`, or `dt` when it is too small
    /// for the unit conversions. The body is in [`crate::const_build`].
    pub fn new(encoder: Encoder, dt: T, bandwidth: T) -> Result<Self> {
        T::tracking_observer(encoder, dt, bandwidth)
    }

    /// [`new`](Self::new) with [`default_bandwidth`]`(dt)`.
    pub fn with_default_bandwidth(encoder: Encoder, dt: T) -> Result<Self> {
        let dt64 = crate::error::check::positive("dt", dt)?.to_f64_lossless();
        Self::new(encoder, dt, T::c(default_bandwidth(dt64)))
    }

    /// The same observer without the standstill dead band (the speed is
    /// reported as estimated, however small).
    pub fn without_dead_band(mut self) -> Self {
        self.standstill = false;
        self
    }

    /// The bandwidth, rad/s.
    pub fn bandwidth(&self) -> T {
        self.bandwidth
    }

    /// Live re-tuning: the triple pole moved to `bandwidth` (rad/s), the
    /// estimate and the dead-band choice kept. The observer becomes the
    /// one [`new`](Self::new) builds at `bandwidth` (the same gains and
    /// dead band, bit for bit) holding this one's state. On an error
    /// (those of `new`, naming `bandwidth`) nothing changes. Cheap (a
    /// closed-form pole placement and one `exp`), but it is a
    /// construction: call it between interrupts.
    pub fn set_bandwidth(&mut self, bandwidth: T) -> Result<()> {
        let mut fresh = Self::new(self.encoder, self.core.dt, bandwidth)?;
        fresh.core.take_state(&self.core);
        fresh.standstill = self.standstill;
        *self = fresh;
        Ok(())
    }

    /// The encoder.
    pub fn encoder(&self) -> Encoder {
        self.encoder
    }

    /// The correction gains `(position, speed, acceleration)` per count of
    /// innovation, in counts, counts per sample and counts per sample^2.
    pub fn gains(&self) -> [T; 3] {
        self.core.gain()
    }

    /// The dead band, krpm (0 when disabled).
    pub fn dead_band(&self) -> T {
        if self.standstill {
            self.dead_band * self.core.speed_scale()
        } else {
            T::zero()
        }
    }

    #[inline(always)]
    fn report(&self, mut e: Estimate<T>) -> Estimate<T> {
        if self.standstill && self.core.speed_counts().abs() < self.dead_band {
            e.y = T::zero();
        }
        e
    }
}

impl<T: Real> TrackingObserver<T> {
    super::count_observer::update_other!(report);
}

impl<T: Real> EncoderObserver<T> for TrackingObserver<T> {
    #[inline]
    fn update(&mut self, count: u32) -> Estimate<T> {
        if !self.core.is_running() {
            return self.update_other(count);
        }
        let e = self.core.update_running(count);
        self.report(e)
    }
    fn apply(&mut self, _u: T) {}
    fn init(&mut self, count: u32, y: T) {
        self.core.init(count, y);
    }
    fn reset(&mut self) {
        self.core.reset();
    }
    fn estimate(&self) -> Estimate<T> {
        self.report(self.core.estimate())
    }
    fn is_started(&self) -> bool {
        self.core.is_started()
    }
    fn dt(&self) -> T {
        self.core.dt()
    }
}
