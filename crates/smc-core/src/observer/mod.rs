//! Speed and acceleration from an incremental encoder's count.
//!
//! A drive seen through an encoder does not measure speed: it reads a
//! position counter once per sample. Dividing the count difference by the
//! sample period resolves only `60 / (cpr dt)` rpm (9.2 rpm for 65,536
//! counts per revolution at 10 kHz), and differentiating that again for
//! the `y'` every sliding-mode law needs amplifies the quantisation by
//! `1 / dt` once more: the command chatters. Real drives run an observer
//! on the count instead. This module has two, both fed by the raw counter
//! value, both implementing [`EncoderObserver`]:
//!
//! - [`TrackingObserver`]: a tracking loop (a phase-locked loop on the
//!   count, as ODrive and moteus run) with states position, speed and
//!   acceleration and all three poles at one bandwidth; it knows nothing of
//!   the plant;
//! - [`ModelObserver`]: an extended state observer on the nominal model
//!   `y'' = -An y' - Bn y + Cn u + D`, driven by the command actually
//!   applied and corrected by the count, with the lumped disturbance `D` as
//!   a fourth state, so that model mismatch (friction, the shaft, the
//!   armature lag) does not bias the speed estimate. It gives `y'` without
//!   differentiating anything.
//!
//! Both are discretised exactly at the sample period and place the poles
//! of their error dynamics at `exp(-bandwidth dt)` (see [`count_observer`]
//! for the state scaling, the wrap-around of the counter and the glitch
//! limit).
//! [`Observed`] puts one in front of any [`Controller`]: the controller
//! gets the observer's speed and acceleration, and the observer gets the
//! command the controller produced (or the one actually applied, through
//! [`Controller::applied`]).
//!
//! ```
//! use smc_core::observer::{Encoder, ModelObserver, Observed};
//! use smc_core::{Controller, Design, Measurement, Prrl2Smc, Reference, Status};
//!
//! let d = Design::<f32>::paper();
//! let ctl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
//! let encoder = Encoder::new(8192, 16).unwrap(); // 2048 lines x4, 16-bit timer
//! let obs = ModelObserver::designed(&d, encoder).unwrap();
//! let mut loop_ = Observed::new(ctl, obs).unwrap();
//! let out = loop_.step(&Reference::constant(1.0), &Measurement::count(0));
//! assert!(out.status.contains(Status::ESTIMATED_SPEED));
//! assert!(out.u > 0.0 && out.u <= 12.0);
//! loop_.applied(out.u); // what the bridge really applied, if it differs
//! ```

use crate::controller::{Controller, Measurement, Output, Reference, Status};
use crate::error::{Error, Result, check};
use crate::real::Real;

pub mod count_observer;
pub(crate) mod counter;
pub(crate) mod linalg;
pub mod model;
pub mod supervision;
pub mod tracking;

pub use model::ModelObserver;
pub use supervision::{Limits, SensorFault, Supervised, Supervisor};
pub use tracking::TrackingObserver;

/// An incremental encoder as a timer sees it: `cpr` counts per revolution
/// of the measured shaft (a quadrature encoder of `n` lines decoded x4
/// gives `4 n`) into a hardware counter of `counter_bits` bits. The
/// counter wraps modulo `2^counter_bits` (a free-running timer), or modulo
/// `counter_modulus` when that is given (a timer whose auto-reload
/// register is set to `counter_modulus - 1`, often `cpr - 1` so that the
/// count is the shaft's angle).
///
/// Every consumer of the count (the observers, the [`Supervisor`], the
/// simulated sensor) takes the difference of two counts modulo the
/// counter's [`modulus`](Self::modulus), read as signed in `[-N/2, N/2)`
/// ([`difference`](Self::difference)), so the counter may wrap any number
/// of times. A `2^bits` counter (also a `counter_modulus` equal to
/// `2^counter_bits`) is computed with a mask and a sign-extending shift,
/// which ignores the bits of a raw value above the counter's width; any
/// other modulus (a power of two below the width too) with compares and
/// adds. With a `counter_modulus` below `2^counter_bits`, a raw value at
/// or beyond it is no count the counter can hold: an observer does not
/// start on it and, once started, takes the count its prediction expects
/// instead; the supervisor takes it for a glitch.
///
/// ```
/// use smc_core::observer::Encoder;
///
/// // a 1000-line encoder decoded x4 on a 16-bit timer reloading at 3999
/// let enc = Encoder::quadrature(1000, 16).unwrap().modulo(4000).unwrap();
/// assert_eq!(enc.modulus(), 4000);
/// assert_eq!(enc.difference(3, 3998), Some(5)); // across the wrap
/// assert_eq!(enc.difference(4000, 0), None); // no value of this counter
/// assert_eq!(Encoder::new(4000, 16).unwrap().difference(3, 3998), Some(-3995));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Encoder {
    /// Counts per revolution (after quadrature decoding), `>= 1`.
    pub cpr: u32,
    /// Width of the hardware counter, bits, `2..=32`.
    pub counter_bits: u8,
    /// The counter's modulus when it is not `2^counter_bits`, in
    /// `[2, 2^counter_bits]`; `None`: `2^counter_bits`.
    pub counter_modulus: Option<u32>,
}

impl Encoder {
    /// A validated encoder on a counter of `2^counter_bits` counts.
    /// Errors: [`Error::NotPositive`] naming `cpr`, [`Error::OutOfRange`]
    /// naming `counter_bits`.
    pub const fn new(cpr: u32, counter_bits: u8) -> Result<Self> {
        Self {
            cpr,
            counter_bits,
            counter_modulus: None,
        }
        .validated()
    }

    /// A validated encoder of `cpr` counts per revolution on a 32-bit
    /// counter that counts modulo `modulus` (`Encoder::new(cpr,
    /// 32)?.modulo(modulus)`). Errors: those of [`new`](Self::new) and
    /// [`modulo`](Self::modulo).
    pub const fn with_modulus(cpr: u32, modulus: u32) -> Result<Self> {
        Self {
            cpr,
            counter_bits: 32,
            counter_modulus: Some(modulus),
        }
        .validated()
    }

    /// The same encoder on a counter that counts modulo `modulus` (an
    /// auto-reload register at `modulus - 1`) instead of
    /// `2^counter_bits`. Error: [`Error::OutOfRange`] naming
    /// `counter_modulus` unless `2 <= modulus <= 2^counter_bits` (the
    /// counter holds values up to `modulus - 1`).
    pub const fn modulo(self, modulus: u32) -> Result<Self> {
        Self {
            counter_modulus: Some(modulus),
            ..self
        }
        .validated()
    }

    /// This encoder if its fields are valid (see [`new`](Self::new) and
    /// [`modulo`](Self::modulo)).
    pub const fn validated(self) -> Result<Self> {
        if self.cpr == 0 {
            return Err(Error::NotPositive("cpr"));
        }
        if self.counter_bits < 2 || self.counter_bits > 32 {
            return Err(Error::OutOfRange {
                name: "counter_bits",
                range: "[2, 32]",
            });
        }
        if let Some(n) = self.counter_modulus
            && (n < 2 || (n as u64) > (1u64 << self.counter_bits))
        {
            return Err(Error::OutOfRange {
                name: "counter_modulus",
                range: "[2, 2^counter_bits]",
            });
        }
        Ok(self)
    }

    /// A quadrature encoder of `lines` lines per revolution decoded x4
    /// (`cpr = 4 lines`) into a counter of `counter_bits` bits.
    pub const fn quadrature(lines: u32, counter_bits: u8) -> Result<Self> {
        match lines.checked_mul(4) {
            Some(cpr) if lines > 0 => Self::new(cpr, counter_bits),
            Some(_) => Err(Error::NotPositive("lines")),
            None => Err(Error::OutOfRange {
                name: "lines",
                range: "[1, 2^30)",
            }),
        }
    }

    /// The number of values of the counter, `N`: `counter_modulus`, or
    /// `2^counter_bits` (`counter_bits` clamped to `[2, 32]`).
    pub const fn modulus(&self) -> u64 {
        match self.counter_modulus {
            Some(n) => n as u64,
            None => {
                let bits = if self.counter_bits < 2 {
                    2
                } else if self.counter_bits > 32 {
                    32
                } else {
                    self.counter_bits
                };
                1u64 << bits
            }
        }
    }

    /// Half the counter's range, `N / 2` counts: a count that moves by
    /// this much or more between two reads cannot be told from an alias.
    pub const fn half_range(&self) -> f64 {
        self.modulus() as f64 / 2.0
    }

    /// The signed difference `a - b` of two counter values modulo the
    /// counter, in `[-N/2, N/2)` (`N` the [`modulus`](Self::modulus));
    /// `None` when either is no value of a counter with a
    /// `counter_modulus` (at or beyond it). The high bits of a value
    /// beyond `2^counter_bits` are ignored on a counter without one.
    pub fn difference(&self, a: u32, b: u32) -> Option<i32> {
        use counter::Counter;
        match counter::of(self) {
            Ok(p) => Some(p.diff(p.reduce(a)?, p.reduce(b)?)),
            Err(m) => Some(m.diff(m.reduce(a)?, m.reduce(b)?)),
        }
    }

    /// One count per sample period, in krpm: the resolution of a speed
    /// computed by differencing the count at sample period `dt` (s).
    pub const fn speed_resolution(&self, dt: f64) -> f64 {
        60.0 / ((self.cpr as f64) * dt * crate::RPM_PER_UNIT)
    }
}

/// An observer's estimate, in model units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate<T> {
    /// Speed `y`, krpm.
    pub y: T,
    /// Acceleration `y'`, krpm/s.
    pub y_dot: T,
    /// Lumped disturbance `D` of the nominal model, krpm/s^2 (0 for an
    /// observer without a disturbance state).
    pub d: T,
}

/// An observer of speed and acceleration fed by an encoder's raw count,
/// stepped once per sample at its fixed sample period.
///
/// Contract: no method panics or allocates; every estimate is finite
/// whatever the counts (wrap-around, glitches of any size, values beyond
/// a counter modulus); the first count after construction or
/// [`reset`](Self::reset) only initialises (the shaft taken at rest at
/// that count: estimate 0; a value beyond a counter modulus is no count
/// and initialises nothing).
pub trait EncoderObserver<T: Real> {
    /// Feeds the counter value read at this sample (modulo
    /// [`Encoder::modulus`]) and returns the estimate.
    fn update(&mut self, count: u32) -> Estimate<T>;
    /// The command (V) that will act over the coming sample period. The
    /// tracking observer ignores it. A command that is not finite, or that
    /// by itself would change the speed within one sample by more than the
    /// innovation limit (half the counter range or half a revolution per
    /// sample: a speed the count cannot tell from an alias, so no count
    /// could correct it; 9.4e7 V for the paper's model at 10 kHz through
    /// 65,536 counts per revolution), is a fault and is taken as 0 V, so
    /// the estimates stay finite whatever the command.
    fn apply(&mut self, u: T);
    /// Starts at the counter value `count` with a known speed `y` (krpm; a
    /// non-finite `y` is taken as 0) instead of at rest (a `count` beyond
    /// a counter modulus starts nothing: the observer is reset).
    fn init(&mut self, count: u32, y: T);
    /// Returns to the freshly built state.
    fn reset(&mut self);
    /// The last estimate (zero before the first count).
    fn estimate(&self) -> Estimate<T>;
    /// True once a count has initialised the state.
    fn is_started(&self) -> bool;
    /// The sample period `dt`, s.
    fn dt(&self) -> T;
}

impl<T: Real, O: EncoderObserver<T> + ?Sized> EncoderObserver<T> for &mut O {
    fn update(&mut self, count: u32) -> Estimate<T> {
        (**self).update(count)
    }
    fn apply(&mut self, u: T) {
        (**self).apply(u)
    }
    fn init(&mut self, count: u32, y: T) {
        (**self).init(count, y)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn estimate(&self) -> Estimate<T> {
        (**self).estimate()
    }
    fn is_started(&self) -> bool {
        (**self).is_started()
    }
    fn dt(&self) -> T {
        (**self).dt()
    }
}

/// The error of a wrapper whose observer runs at another rate than its
/// controller.
pub(crate) const PERIODS_DIFFER: &str =
    "the observer's sample period differs from the controller's";

/// `exp(-bandwidth dt)` in `f64`: the discrete pole of an observer's
/// error modes, as every construction computes it ([`crate::math::exp`](fn@crate::math::exp)).
pub(crate) fn discrete_pole<T: Real>(bandwidth: T, dt: T) -> f64 {
    crate::math::exp(-bandwidth.to_f64_lossless() * dt.to_f64_lossless())
}

/// A controller fed by an encoder observer.
///
/// On each step with a count (`measurement.count = Some(n)`): the observer
/// takes `n`, the inner controller gets its speed and acceleration as the
/// measurement `(y, y')` (the measured `y` and `y'` are not used), the
/// output raises [`Status::ESTIMATED_SPEED`] and
/// [`Status::ESTIMATED_DERIVATIVE`], and the command is handed to the
/// observer as the one that will act over the coming period. Where the
/// actuator applies something else (a bridge limited by its bus voltage),
/// call [`Controller::applied`] with that value before the next step.
///
/// A step without a count passes the measurement to the inner controller
/// unchanged and leaves the observer as it was.
///
/// **Disturbance feed-forward** ([`with_feed_forward`](Self::with_feed_forward),
/// off by default): the observer's estimate `D^` of the lumped disturbance
/// enters the equivalent control of the model-based controllers (2-SMC,
/// PRRL 2-SMC, first-order SMC, super-twisting) as the known part of `D`:
/// the model terms `yr'' + An ym' + Bn ym` of `e''` become
/// `yr'' + An ym' + Bn ym - D^` (passed as the reference's `r_ddot`, the
/// only place those controllers read it; the PID does not use it). The
/// sliding dynamics then see `D - D^` instead of `D`, so the gain condition
/// `ks > Dmax / Cn` is needed only for the estimation error: for a
/// constant load, zero once the observer has converged (at its bandwidth),
/// and a transient of the size of the load's step otherwise. The designed
/// `ks` (for the whole `Dmax`) is kept, so the margin grows. Without it, a
/// load is removed by the surface's integral alone (`ki`, slow with the
/// paper's gains). The price: `D^` is the estimate the count's
/// quantisation reaches most, so the command is noisier (on the paper's
/// drive, std(u) 0.015 V against 0.002 V in steady state).
///
/// [`reset`](Controller::reset) resets both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observed<C, O> {
    /// The wrapped controller.
    pub inner: C,
    /// The observer.
    pub observer: O,
    /// Whether the disturbance estimate is fed forward (see above).
    pub feed_forward: bool,
}

impl<C, O> Observed<C, O> {
    /// `inner` fed by `observer`; their sample periods must agree (to
    /// 1e-9 relative). Error: [`Error::Inconsistent`] naming `dt`.
    pub fn new<T: Real>(inner: C, observer: O) -> Result<Self>
    where
        C: Controller<T>,
        O: EncoderObserver<T>,
    {
        check::same_period(inner.dt(), observer.dt(), PERIODS_DIFFER)?;
        Ok(Self::unchecked(inner, observer))
    }

    /// `inner` fed by `observer`, the periods checked by the caller.
    pub(crate) const fn unchecked(inner: C, observer: O) -> Self {
        Self {
            inner,
            observer,
            feed_forward: false,
        }
    }

    /// The same wrapper with the disturbance feed-forward on or off.
    pub fn with_feed_forward(self, on: bool) -> Self {
        Self {
            feed_forward: on,
            ..self
        }
    }
}

/// The reference and the measurement of a step on the estimate `est` of
/// the counter value `count`: `y`, `y'` estimated, and with `feed_forward`
/// the estimated disturbance `d` taken off `r''`. Shared by
/// [`observed_step`] and the supervised step.
#[inline(always)]
pub(crate) fn observed_inputs<T: Real>(
    est: &Estimate<T>,
    reference: &Reference<T>,
    count: u32,
    feed_forward: bool,
) -> (Reference<T>, Measurement<T>) {
    let m = Measurement {
        y: est.y,
        y_dot: Some(est.y_dot),
        count: Some(count),
    };
    let r = if feed_forward {
        Reference {
            r_ddot: reference.r_ddot - est.d,
            ..*reference
        }
    } else {
        *reference
    };
    (r, m)
}

/// One step of `inner` fed by `observer` with the counter value `count`,
/// with the disturbance estimate fed forward when `feed_forward` (what
/// [`Observed`] does on a step with a count; exposed for containers that
/// hold the two apart).
#[inline(always)]
pub fn observed_step<T: Real, C: Controller<T> + ?Sized, O: EncoderObserver<T> + ?Sized>(
    inner: &mut C,
    observer: &mut O,
    reference: &Reference<T>,
    count: u32,
    feed_forward: bool,
) -> Output<T> {
    let est = observer.update(count);
    let (r, m) = observed_inputs(&est, reference, count, feed_forward);
    let mut out = inner.step(&r, &m);
    out.status
        .insert(Status::ESTIMATED_SPEED.union(Status::ESTIMATED_DERIVATIVE));
    observer.apply(out.u);
    out
}

impl<T: Real, C: Controller<T>, O: EncoderObserver<T>> Controller<T> for Observed<C, O> {
    #[inline]
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        match measurement.count {
            Some(n) => observed_step(
                &mut self.inner,
                &mut self.observer,
                reference,
                n,
                self.feed_forward,
            ),
            None => self.inner.step(reference, measurement),
        }
    }

    fn applied(&mut self, u: T) {
        self.observer.apply(u);
        self.inner.applied(u);
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.observer.reset();
    }

    crate::controller::common::timing_of!(inner);
}

#[cfg(test)]
mod tests;
