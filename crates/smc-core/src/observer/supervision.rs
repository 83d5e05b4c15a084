//! Encoder supervision: the common sensor faults of a real drive told
//! apart from the physics the design allows.
//!
//! An encoder observer trusts its count. A cable that comes off freezes
//! the count (the estimate falls to 0 and the loop drives the motor to
//! full speed), a counter upset shifts it by thousands of counts (the
//! estimate swings and the command hits `+-u_max`), and swapped A/B lines
//! turn the feedback positive. [`Supervisor`] checks every count against
//! what the nominal model `y'' = -An y' - Bn y + Cn u + D` with
//! `|D| <= Dmax` and `|u| <= u_max` can do, and [`Supervised`] puts it
//! between the counter and an [`Observed`] loop.
//!
//! # Thresholds
//!
//! All follow from the design numbers ([`Limits::from_numbers`]); `c_s =
//! cpr RPM_PER_UNIT / 60` is counts per krpm per second. For the paper's
//! design (`Dmax = 800` krpm/s^2, `u_max = 12` V, `An = 118.16`,
//! `Bn = 783.58`, `Cn = 644.10`, 65,536 counts per revolution, `dt` =
//! 100 us) the values are in brackets.
//!
//! - Largest speed `y_max = (Cn u_max + Dmax) / Bn`: the steady speed of
//!   the full command aided by the largest disturbance [10.885 krpm].
//!   A count difference is plausible when
//!   `|diff| < max_step = c_s y_max dt + 1` (one count of quantisation)
//!   [1190.0 counts per sample].
//! - Largest acceleration `a_max = 2 (Cn u_max + Dmax) / An`: with
//!   `|Bn y| <= Cn u_max + Dmax`, `|y'' + An y'| <= 2 (Cn u_max + Dmax)`,
//!   so `y'` cannot leave `+-a_max` [144.36 krpm/s]. Two successive
//!   differences of the count differ by less than
//!   `max_step_change = c_s a_max dt^2 + 2` (one count of quantisation
//!   on each) [3.577 counts per sample^2]. This is what catches a count
//!   that stops dead or reverses while the shaft turns.
//! - Large command `u_large = 2 Dmax / Cn`: a command that beats the
//!   largest disturbance with the same again to spare, so the shaft
//!   accelerates at `a = Cn u_large - Dmax = Dmax` at least while it is
//!   near standstill [2.484 V].
//! - Disturbance limit `d_limit = Cn u_max + Dmax`: a residual beyond
//!   the full command's authority on top of the design's bound. `Dmax`
//!   itself is no bound in a transient: a plant whose input gain is off
//!   by `dC` adds `dC u` to the lumped disturbance, and the paper's
//!   uncertain drive (`Cn` 20 % weaker) shows estimates of 2480 krpm/s^2
//!   at full command. A swapped encoder gives a residual of about
//!   `2 Cn u + D` (the estimate accelerates against the command), beyond
//!   this limit once `|u| > (Cn u_max + 2 Dmax) / (2 Cn)`
//!   [8529 krpm/s^2; 7.24 V].
//! - Detection time `t_detect = (81 / (c_s a))^(1/3)`: under a command
//!   of at least `u_large` of one sign, a shaft at rest, whatever its
//!   initial acceleration, moves 2 counts within `t_detect` (from
//!   `theta(t) >= c_s (a t^3 / 6 - b t^2 / 2)`, whose largest excursion
//!   over `[0, T]` is smallest for `b = a T / 3`, where it is
//!   `2 c_s a T^3 / 81`), so its count leaves `+-1` of where it was
//!   [4.52 ms]; `detect_steps = ceil(t_detect / dt)` [46 samples]. Every check
//!   needs its condition to persist this long.
//!
//! # Checks
//!
//! Each count's difference to the previous count (modulo the counter)
//! is tested against `max_step` and, against the last accepted
//! difference, `max_step_change`. An implausible difference is a glitch:
//! it is ignored, the count handed on is the previous one advanced by
//! the last accepted difference (the observer keeps predicting), the
//! supervisor re-anchors on the new raw count, and
//! [`glitches`](Supervisor::glitches) counts it. A persistent jump of the
//! counter is so one glitch and nothing more. A leaky counter (up one per
//! glitch, down one per plausible difference) that reaches
//! `detect_steps` is a fault: [`SensorFault::Stuck`] when every glitch of
//! the run was a count that did not move (`|diff| <= 1`),
//! [`SensorFault::Reversed`] when every one ran against the accepted
//! motion, [`SensorFault::Implausible`] otherwise.
//!
//! The other checks use the command applied over the last period and
//! the observer's estimate:
//!
//! - [`SensorFault::Stuck`]: the count stays within `+-1` of where it was
//!   for `detect_steps` samples while the command stays at or beyond
//!   `u_large` with one sign;
//! - [`SensorFault::Reversed`]: for `detect_steps` samples the command
//!   is at or beyond `u_large` with one sign while the speed estimate and
//!   the disturbance estimate both oppose it, the latter beyond
//!   `d_limit` (the estimate runs against the command faster than any
//!   allowed disturbance could push it: A/B swapped, motor leads
//!   swapped);
//! - [`SensorFault::Disturbance`]: the disturbance estimate stays beyond
//!   `d_limit` for `detect_steps` samples.
//!
//! A fault is latched until [`clear_fault`](Supervisor::clear_fault).
//! While it is latched, [`Supervised`] gives its controller a speed of
//! NaN, so the controller's own [`FaultPolicy`](crate::FaultPolicy)
//! applies: [`Status::FAULT`], the last good command held for the
//! policy's hold, then 0 with [`Status::COASTING`].

use super::count_observer::{IDLE, MODULAR, RUNNING};
use super::counter::{Counter, Modulus, PowerOfTwo};
use super::{Encoder, EncoderObserver, Estimate, Observed};
use crate::controller::{Controller, Measurement, Output, Reference, Status};
use crate::design::Design;
#[cfg(doc)]
use crate::error::Error;
use crate::error::Result;
use crate::model::NominalModel;
use crate::real::Real;

/// A sensor fault the [`Supervisor`] detected (see the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SensorFault {
    /// The count does not move while the command must move the shaft
    /// (cable off, encoder supply lost).
    Stuck,
    /// The count keeps changing by more than the shaft can move.
    Implausible,
    /// The observer's disturbance estimate stays far beyond `Dmax`.
    Disturbance,
    /// The speed runs against a sustained large command (A/B or motor
    /// leads swapped).
    Reversed,
}

impl SensorFault {
    /// The fault's name.
    pub const fn name(self) -> &'static str {
        match self {
            SensorFault::Stuck => "stuck",
            SensorFault::Implausible => "implausible",
            SensorFault::Disturbance => "disturbance",
            SensorFault::Reversed => "reversed",
        }
    }
}

impl core::fmt::Display for SensorFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The thresholds of a [`Supervisor`] (formulas in the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits<T> {
    /// A count difference is plausible when its magnitude is below this,
    /// counts per sample.
    pub max_step: T,
    /// Two successive differences are plausible when they differ by less
    /// than this, counts per sample^2.
    pub max_step_change: T,
    /// A command at least this large (V) must move the shaft.
    pub u_large: T,
    /// A disturbance estimate beyond this (krpm/s^2) is a fault.
    pub d_limit: T,
    /// Samples a condition must persist to raise a fault.
    pub detect_steps: u16,
}

impl<T: Real> Limits<T> {
    /// The thresholds of the model `model`, disturbance bound `dmax`
    /// (krpm/s^2), input limit `u_max` (V), `encoder` and sample period
    /// `dt` (s).
    ///
    /// Errors: those of [`NominalModel::new`]; [`Error::NotPositive`]
    /// naming `dmax`, `u_max`, `dt`, `an` (the acceleration bound divides
    /// by it) or `bn` (the speed bound divides by it);
    /// [`Error::Inconsistent`] naming `u_max` when `u_large >= u_max` (no
    /// command could tell a stuck encoder from a stall), `counter_bits`
    /// (`counter_modulus` when the encoder has one) when `max_step`
    /// reaches half the counter's range, `N / 2` (a difference could not
    /// be told from an alias), `dt` when `detect_steps` would
    /// exceed `u16::MAX`.
    ///
    /// The body is [`from_numbers_const`](Limits::<f32>::from_numbers_const)'s.
    pub fn from_numbers(
        model: &NominalModel<T>,
        dmax: T,
        u_max: T,
        encoder: Encoder,
        dt: T,
    ) -> Result<Self> {
        T::supervisor_limits(model, dmax, u_max, encoder, dt)
    }

    /// The thresholds of a design (its model, `Dmax`, `u_max` and `dt`)
    /// seen through `encoder`.
    pub fn designed(design: &Design<T>, encoder: Encoder) -> Result<Self> {
        let s = &design.spec;
        Self::from_numbers(&s.model, s.dmax, s.u_max, encoder, s.dt)
    }

    /// The detection time `detect_steps dt`, s.
    pub fn detection_time(&self, dt: T) -> T {
        T::c(f64::from(self.detect_steps)) * dt
    }
}

/// The encoder supervisor (see the [module docs](self)). Allocation-free;
/// no method panics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supervisor<T> {
    limits: Limits<T>,
    /// A `2^bits` counter: the mask `2^bits - 1` and the shift that
    /// sign-extends a `bits`-bit difference; with [`MODULAR`], the
    /// modulus (and `shift` 0).
    wrap: u32,
    shift: u32,
    /// [`RUNNING`], or the bits [`IDLE`] and [`MODULAR`] (as the count
    /// observer's).
    phase: u8,
    /// The last raw count.
    prev_raw: u32,
    /// What is subtracted from a raw count to give the count handed on.
    offset: u32,
    /// The last accepted difference, counts per sample, and whether
    /// there is one yet (the first difference is checked on speed alone,
    /// so that a start on a turning shaft is no glitch).
    last_diff: i32,
    primed: bool,
    /// Leaky glitch counter, and whether every glitch of its run was a
    /// still count / ran against the accepted motion.
    level: u16,
    run_still: bool,
    run_reversed: bool,
    glitches: u32,
    /// Stuck check: the raw count the window started at, the command's
    /// sign over it, its length.
    still_at: u32,
    still_sign: i8,
    still_steps: u16,
    reversed_sign: i8,
    reversed_steps: u16,
    disturbance_steps: u16,
    fault: Option<SensorFault>,
}

impl<C, O, T> Supervised<C, O, T> {
    /// The wrapper with the applied command `u` (0 V for a fresh one).
    pub(crate) const fn from_parts(
        observed: Observed<C, O>,
        supervisor: Supervisor<T>,
        u: T,
    ) -> Self {
        Self {
            observed,
            supervisor,
            u,
        }
    }
}

/// The sign of `x` as -1, 0 or 1 (0 for NaN).
fn sign<T: Real>(x: T) -> i8 {
    if x > T::zero() {
        1
    } else if x < T::zero() {
        -1
    } else {
        0
    }
}

impl<T: Real> Supervisor<T> {
    /// A supervisor with `limits` for `encoder`'s counter. Errors:
    /// [`Error::NotPositive`] naming the field of `limits` that is not
    /// finite and positive (`detect_steps` included); those of
    /// [`Encoder::validated`].
    ///
    /// The body is [`new_const`](Supervisor::<f32>::new_const)'s.
    pub fn new(limits: Limits<T>, encoder: Encoder) -> Result<Self> {
        T::supervisor(limits, encoder)
    }

    /// The freshly built state for the configuration `limits`, `wrap`,
    /// `shift` and the counter's `phase` bits (with [`IDLE`]): what
    /// [`new`](Self::new) builds and [`reset`](Self::reset) returns to.
    pub(crate) const fn fresh(limits: Limits<T>, wrap: u32, shift: u32, phase: u8) -> Self {
        Self {
            limits,
            wrap,
            shift,
            phase,
            prev_raw: 0,
            offset: 0,
            last_diff: 0,
            primed: false,
            level: 0,
            run_still: true,
            run_reversed: true,
            glitches: 0,
            still_at: 0,
            still_sign: 0,
            still_steps: 0,
            reversed_sign: 0,
            reversed_steps: 0,
            disturbance_steps: 0,
            fault: None,
        }
    }

    /// The supervisor of a design seen through `encoder`
    /// ([`Limits::designed`]).
    pub fn designed(design: &Design<T>, encoder: Encoder) -> Result<Self> {
        Self::new(Limits::designed(design, encoder)?, encoder)
    }

    /// The supervisor from the design numbers ([`Limits::from_numbers`]).
    pub fn from_numbers(
        model: &NominalModel<T>,
        dmax: T,
        u_max: T,
        encoder: Encoder,
        dt: T,
    ) -> Result<Self> {
        Self::new(
            Limits::from_numbers(model, dmax, u_max, encoder, dt)?,
            encoder,
        )
    }

    /// The thresholds.
    pub fn limits(&self) -> Limits<T> {
        self.limits
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<SensorFault> {
        self.fault
    }

    /// Glitches ignored since construction or [`reset`](Self::reset).
    pub fn glitches(&self) -> u32 {
        self.glitches
    }

    /// Clears the latched fault and every persistence counter; the next
    /// count re-anchors as the first one does. The glitch count is kept.
    pub fn clear_fault(&mut self) {
        let glitches = self.glitches;
        self.reset();
        self.glitches = glitches;
    }

    /// Returns to the freshly built state.
    pub fn reset(&mut self) {
        *self = Self::fresh(self.limits, self.wrap, self.shift, self.phase | IDLE);
    }

    fn latch(&mut self, fault: SensorFault) {
        if self.fault.is_none() {
            self.fault = Some(fault);
        }
    }

    /// Checks the raw counter value `raw` of this sample, `u` (V) being
    /// the command applied over the last period, and returns the count to
    /// hand to the observer: `raw` re-anchored past every glitch (the
    /// previous count advanced by the last accepted difference when this
    /// difference is a glitch).
    ///
    /// On a counter with a modulus ([`Encoder::counter_modulus`]), a raw
    /// value at or beyond it is a glitch (neither still nor reversed): the
    /// count handed on is the previous one advanced by the last accepted
    /// difference, and the next difference is taken from there; before
    /// the first valid count, the value is handed on unchanged (an
    /// observer ignores it too).
    pub fn count(&mut self, raw: u32, u: T) -> u32 {
        if self.phase != RUNNING {
            return self.count_other(raw, u);
        }
        self.count_on(
            PowerOfTwo {
                mask: self.wrap,
                shift: self.shift,
            },
            raw,
            u,
        )
    }

    /// [`count`](Self::count) when not started or on a counter of another
    /// modulus. On a running counter of another modulus, the step is that
    /// of a `2^32` counter on offsets from the last raw count (through
    /// [`count`](Self::count) itself, so that its code exists once): the
    /// raw count's offset `d`, the window start's such that their
    /// difference is the modular one, no offset; the count handed on is
    /// the last one handed on moved by what that step hands on.
    #[cold]
    #[inline(never)]
    fn count_other(&mut self, raw: u32, u: T) -> u32 {
        // not started, or running on another modulus (`phase` is not
        // RUNNING): a `2^bits` counter here is one not started
        let idle = self.phase & IDLE != 0;
        let m = Modulus(self.wrap);
        let count = if self.phase & MODULAR == 0 {
            PowerOfTwo {
                mask: self.wrap,
                shift: self.shift,
            }
            .reduce(raw)
        } else {
            m.reduce(raw)
        };
        let base = self.prev_raw;
        let Some(raw) = count else {
            // no value of the counter (one glitch, the same for both):
            // before the first count, the value handed on unchanged;
            // once started, the previous count advanced by the last
            // accepted difference, and the next difference from there
            self.glitch(false, false);
            if idle {
                return raw;
            }
            let handed = m.sub(base, self.offset);
            self.prev_raw = m.advance(base, self.last_diff);
            return m.advance(handed, self.last_diff);
        };
        if idle {
            self.phase &= !IDLE;
            self.prev_raw = raw;
            self.still_at = raw;
            self.offset = 0;
            return raw;
        }
        let handed = m.sub(base, self.offset);
        let d = m.diff(raw, base);
        let still_at = self.still_at;
        let whole = PowerOfTwo::of_bits(32);
        self.phase = RUNNING;
        self.wrap = whole.mask;
        self.shift = whole.shift;
        self.prev_raw = 0;
        self.still_at = d.wrapping_sub(m.diff(raw, still_at)) as u32;
        self.offset = 0;
        let moved = self.count(d as u32, u) as i32;
        let restarted = self.still_at == d as u32;
        self.phase = MODULAR;
        self.wrap = m.0;
        self.shift = 0;
        self.prev_raw = raw;
        self.still_at = if restarted { raw } else { still_at };
        let out = m.advance(handed, moved);
        self.offset = m.sub(raw, out);
        out
    }

    /// A glitch: counted, and the leaky counter raised (a fault when it
    /// reaches the detection time); `still`: the count did not move,
    /// `reversed`: it ran against the accepted motion.
    #[inline(always)]
    fn glitch(&mut self, still: bool, reversed: bool) {
        self.glitches = self.glitches.saturating_add(1);
        self.run_still &= still;
        self.run_reversed &= reversed;
        self.level = self.level.saturating_add(1);
        if self.level >= self.limits.detect_steps {
            self.latch(if self.run_still {
                SensorFault::Stuck
            } else if self.run_reversed {
                SensorFault::Reversed
            } else {
                SensorFault::Implausible
            });
        }
    }

    /// [`count`](Self::count) once started, on the `2^bits` counter `c`.
    #[inline(always)]
    fn count_on(&mut self, c: PowerOfTwo, raw: u32, u: T) -> u32 {
        let raw = raw & c.mask;
        let d = c.diff(raw, self.prev_raw);
        self.prev_raw = raw;
        let df = T::c(f64::from(d));
        // |d - last| exact in u32 (no double arithmetic: software on a
        // single-precision FPU), rounded once
        let change = T::c(f64::from(d.abs_diff(self.last_diff)));
        let plausible = df.abs() < self.limits.max_step
            && (!self.primed || change < self.limits.max_step_change);
        if plausible {
            self.last_diff = d;
            self.primed = true;
            if self.level > 0 {
                self.level -= 1;
            }
            if self.level == 0 {
                self.run_still = true;
                self.run_reversed = true;
            }
        } else {
            self.offset = c.shift_offset(self.offset, d, self.last_diff);
            self.glitch(
                d.unsigned_abs() <= 1,
                i64::from(d) * i64::from(self.last_diff) < 0,
            );
        }
        // Stuck: a still count under a large command of one sign.
        let s = if u.abs() >= self.limits.u_large {
            sign(u)
        } else {
            0
        };
        if s == 0 || s != self.still_sign || c.diff(raw, self.still_at).unsigned_abs() > 1 {
            self.still_at = raw;
            self.still_sign = s;
            self.still_steps = 0;
        } else {
            self.still_steps = self.still_steps.saturating_add(1);
            if self.still_steps >= self.limits.detect_steps {
                self.latch(SensorFault::Stuck);
            }
        }
        c.sub(raw, self.offset)
    }

    /// Checks the observer's estimate `est` against the command `u` (V)
    /// applied over the last period; returns the latched fault.
    pub fn check(&mut self, u: T, est: &Estimate<T>) -> Option<SensorFault> {
        let beyond = est.d.abs() > self.limits.d_limit || est.d.is_nan();
        self.disturbance_steps = if beyond {
            self.disturbance_steps.saturating_add(1)
        } else {
            0
        };
        let s = if u.abs() >= self.limits.u_large {
            sign(u)
        } else {
            0
        };
        let opposes = s != 0 && sign(est.y) == -s && sign(est.d) == -s && beyond;
        if opposes && s == self.reversed_sign {
            self.reversed_steps = self.reversed_steps.saturating_add(1);
        } else {
            self.reversed_sign = if opposes { s } else { 0 };
            self.reversed_steps = u16::from(opposes);
        }
        if self.reversed_steps >= self.limits.detect_steps {
            self.latch(SensorFault::Reversed);
        }
        if self.disturbance_steps >= self.limits.detect_steps {
            self.latch(SensorFault::Disturbance);
        }
        self.fault
    }
}

/// An [`Observed`] loop behind a [`Supervisor`].
///
/// On each step with a count: the supervisor checks the count (with the
/// command applied over the last period) and the observer's last estimate
/// (one sample old: the estimate the last command was computed from);
/// while no fault is latched, the loop steps as [`Observed`] does on the
/// re-anchored count. Once a fault is latched, the inner controller gets
/// a NaN speed, so its [`FaultPolicy`](crate::FaultPolicy) decides the
/// command ([`Status::FAULT`](crate::Status::FAULT), the last good
/// command held, then 0 with [`Status::COASTING`](crate::Status::COASTING)),
/// and the observer is fed on with the re-anchored count and that
/// command. A step without a count passes through, unsupervised.
///
/// [`clear_fault`](Self::clear_fault) clears the latch and restarts the
/// loop; [`reset`](Controller::reset) resets all three.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supervised<C, O, T> {
    /// The supervised loop.
    pub observed: Observed<C, O>,
    /// The supervisor.
    pub supervisor: Supervisor<T>,
    /// The command applied over the current period, V.
    u: T,
}

impl<C, O, T: Real> Supervised<C, O, T>
where
    C: Controller<T>,
    O: EncoderObserver<T>,
{
    /// `observed` behind `supervisor`.
    pub fn new(observed: Observed<C, O>, supervisor: Supervisor<T>) -> Self {
        Self::from_parts(observed, supervisor, T::zero())
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<SensorFault> {
        self.supervisor.fault()
    }

    /// Clears the latched fault and restarts the loop: the observer
    /// re-initialises on the next count (at rest), and the controller
    /// starts bumplessly.
    pub fn clear_fault(&mut self) {
        self.supervisor.clear_fault();
        self.observed.reset();
        self.u = T::zero();
    }
}

/// One step of a supervised loop on the raw count `raw`, the controller
/// `inner` fed by `observer` as [`observed_step`](super::observed_step) feeds it, behind
/// `supervisor`, with `u` the command applied over the last period (V):
/// what [`Supervised`] does on a step with a count, for a caller that holds
/// the three apart (the specs' `AnyController`).
pub fn supervised_step<T: Real, C: Controller<T>, O: EncoderObserver<T>>(
    inner: &mut C,
    observer: &mut O,
    supervisor: &mut Supervisor<T>,
    u: T,
    reference: &Reference<T>,
    raw: u32,
    feed_forward: bool,
) -> Output<T> {
    let (r, m, flags) = supervised_inputs(observer, supervisor, u, reference, raw, feed_forward);
    let mut out = inner.step(&r, &m);
    out.status.insert(flags);
    observer.apply(out.u);
    out
}

/// The supervisor's and the observer's part of [`supervised_step`]: the
/// reference and the measurement for the controller's step, and the flags
/// to raise in its output. While no fault is latched they are those of
/// [`observed_step`](super::observed_step) (the estimate of the
/// re-anchored count, the feed-forward); once latched, a NaN speed on the
/// plain reference, the observer fed on. The controller's step is then
/// one call, so that its code exists once in the supervised loop's.
#[inline(always)]
fn supervised_inputs<T: Real, O: EncoderObserver<T>>(
    observer: &mut O,
    supervisor: &mut Supervisor<T>,
    u: T,
    reference: &Reference<T>,
    raw: u32,
    feed_forward: bool,
) -> (Reference<T>, Measurement<T>, Status) {
    let n = supervisor.count(raw, u);
    let est = observer.estimate();
    let sound = supervisor.check(u, &est).is_none();
    let est = observer.update(n);
    if sound {
        let (r, m) = super::observed_inputs(&est, reference, n, feed_forward);
        (
            r,
            m,
            Status::ESTIMATED_SPEED.union(Status::ESTIMATED_DERIVATIVE),
        )
    } else {
        let m = Measurement {
            y: T::nan(),
            y_dot: None,
            count: Some(n),
        };
        (*reference, m, Status::SENSOR_FAULT)
    }
}

impl<C, O, T: Real> Controller<T> for Supervised<C, O, T>
where
    C: Controller<T>,
    O: EncoderObserver<T>,
{
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        // One call of the controller's step for both kinds of sample (its
        // code inlined once): without a count, the plain step of
        // `Observed` on the measurement as it is (no observer, no flag,
        // the applied command kept); with one, `supervised_step`'s.
        let o = &mut self.observed;
        let (r, m, flags) = match measurement.count {
            Some(raw) => supervised_inputs(
                &mut o.observer,
                &mut self.supervisor,
                self.u,
                reference,
                raw,
                o.feed_forward,
            ),
            None => (*reference, *measurement, Status::NONE),
        };
        let mut out = o.inner.step(&r, &m);
        if measurement.count.is_some() {
            out.status.insert(flags);
            o.observer.apply(out.u);
            self.u = out.u;
        }
        out
    }

    fn applied(&mut self, u: T) {
        self.u = u;
        self.observed.applied(u);
    }

    fn reset(&mut self) {
        self.observed.reset();
        self.supervisor.reset();
        self.u = T::zero();
    }

    crate::controller::common::timing_of!(observed);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Status;
    use crate::error::Error;
    use crate::observer::ModelObserver;
    use crate::{Prrl2Smc, RPM_PER_UNIT};

    const MASK: u32 = 0xffff;

    fn enc() -> Encoder {
        Encoder::new(65_536, 16).unwrap()
    }

    fn sup<T: Real>() -> Supervisor<T> {
        Supervisor::designed(&Design::<T>::paper(), enc()).unwrap()
    }

    /// Counts per sample per krpm at the paper's rate.
    fn per_krpm() -> f64 {
        65_536.0 * RPM_PER_UNIT / 60.0 * 1e-4
    }

    /// The counter value of a shaft at `pos` counts.
    fn count_of(pos: f64) -> u32 {
        (pos.floor() as i64).rem_euclid(1 << 16) as u32
    }

    /// Feeds `counts` with command `u`; returns the sample (index) at
    /// which a fault was first latched, and the counts handed on.
    fn feed<T: Real>(
        s: &mut Supervisor<T>,
        counts: impl IntoIterator<Item = u32>,
        u: f64,
    ) -> (Option<usize>, std::vec::Vec<u32>) {
        let mut first = None;
        let mut out = std::vec::Vec::new();
        for (k, c) in counts.into_iter().enumerate() {
            out.push(s.count(c, T::c(u)));
            if first.is_none() && s.fault().is_some() {
                first = Some(k);
            }
        }
        (first, out)
    }

    /// A shaft accelerating at `a` krpm/s from `y0` krpm up to `y_top`,
    /// then at constant speed, from position `p0` counts: `n` counts.
    fn ramp(p0: f64, y0: f64, a: f64, y_top: f64, n: usize) -> std::vec::Vec<u32> {
        let (mut p, mut y) = (p0, y0);
        (0..n)
            .map(|_| {
                let c = count_of(p);
                let y1 = if (y - y_top) * a < 0.0 {
                    let y1 = y + a * 1e-4;
                    if (y1 - y_top) * a > 0.0 { y_top } else { y1 }
                } else {
                    y
                };
                p += 0.5 * (y + y1) * per_krpm();
                y = y1;
                c
            })
            .collect()
    }

    fn limits_of_the_paper<T: Real>() {
        let l = sup::<T>().limits();
        let close = |x: T, want: f64, tol: f64| (x.to_f64_lossless() - want).abs() <= tol;
        assert!(close(l.max_step, 1190.0, 0.5), "{:?}", l.max_step);
        assert!(
            close(l.max_step_change, 3.577, 1e-3),
            "{:?}",
            l.max_step_change
        );
        assert!(close(l.u_large, 2.484, 1e-3), "{:?}", l.u_large);
        assert!(close(l.d_limit, 8529.2, 0.1), "{:?}", l.d_limit);
        assert_eq!(l.detect_steps, 46);
        assert!(close(l.detection_time(T::c(1e-4)), 4.6e-3, 1e-6));
    }

    crate::real::test_in_f32_and_f64! {
        the_paper_limits => limits_of_the_paper;
    }

    #[test]
    fn errors_name_the_parameter() {
        let m = NominalModel::<f64>::paper();
        let f = |m: &NominalModel<f64>, dmax, u_max, e, dt| {
            Supervisor::from_numbers(m, dmax, u_max, e, dt).map(|_| ())
        };
        assert_eq!(
            f(&m, 0.0, 12.0, enc(), 1e-4),
            Err(Error::NotPositive("dmax"))
        );
        assert_eq!(
            f(&m, f64::NAN, 12.0, enc(), 1e-4),
            Err(Error::NonFinite("dmax"))
        );
        assert_eq!(
            f(&m, 800.0, -1.0, enc(), 1e-4),
            Err(Error::NotPositive("u_max"))
        );
        assert_eq!(
            f(&m, 800.0, 12.0, enc(), 0.0),
            Err(Error::NotPositive("dt"))
        );
        let flat = NominalModel { bn: 0.0, ..m };
        assert_eq!(
            f(&flat, 800.0, 12.0, enc(), 1e-4),
            Err(Error::NotPositive("bn"))
        );
        let bad = NominalModel { cn: -1.0, ..m };
        assert_eq!(
            f(&bad, 800.0, 12.0, enc(), 1e-4),
            Err(Error::NotPositive("cn"))
        );
        assert!(matches!(
            f(&m, 800.0, 2.0, enc(), 1e-4),
            Err(Error::Inconsistent { name: "u_max", .. })
        ));
        let narrow = Encoder::new(65_536, 8).unwrap();
        assert!(matches!(
            f(&m, 800.0, 12.0, narrow, 1e-4),
            Err(Error::Inconsistent {
                name: "counter_bits",
                ..
            })
        ));
        let l = Limits {
            detect_steps: 0,
            ..sup::<f64>().limits()
        };
        assert_eq!(
            Supervisor::new(l, enc()).err(),
            Some(Error::NotPositive("detect_steps"))
        );
        let l = Limits {
            u_large: f64::INFINITY,
            ..sup::<f64>().limits()
        };
        assert_eq!(
            Supervisor::new(l, enc()).err(),
            Some(Error::NonFinite("u_large"))
        );
    }

    /// A ramp at 0.95 of the largest acceleration up to 0.95 of the
    /// largest speed, through the counter's wrap-around (about 110 wraps),
    /// under full command: no glitch, no fault, every count handed on.
    fn clean_ramp<T: Real>() {
        let a_max = 144.36;
        for (p0, sign) in [(0.0, 1.0), (65_530.0, -1.0)] {
            let mut s = sup::<T>();
            let counts = ramp(p0, 0.0, sign * 0.95 * a_max, sign * 0.95 * 10.885, 7_000);
            let (fault, out) = feed(&mut s, counts.iter().copied(), sign * 12.0);
            assert_eq!(fault, None, "{:?} {sign}", s.fault());
            assert_eq!(s.glitches(), 0);
            assert_eq!(out, counts);
        }
    }

    crate::real::test_in_f32_and_f64! {
        no_false_trip_on_a_ramp_to_the_largest_speed_across_wrap_around => clean_ramp;
    }

    fn one_glitch<T: Real>() {
        // a one-sample spike of +30000 at 1 krpm: out and back, two glitches
        let mut s = sup::<T>();
        let clean = ramp(100.0, 1.0, 0.0, 1.0, 400);
        let mut counts = clean.clone();
        counts[200] = counts[200].wrapping_add(30_000) & MASK;
        let (fault, out) = feed(&mut s, counts.iter().copied(), 1.2);
        assert_eq!(fault, None);
        assert_eq!(s.glitches(), 2);
        for k in 0..400 {
            let dev = (out[k] as i64 - clean[k] as i64).abs();
            assert!(dev <= 2, "{k}: {} vs {}", out[k], clean[k]);
        }
        // a persistent jump: one glitch, then the counts follow offset
        let mut s = sup::<T>();
        let mut counts = ramp(100.0, 1.0, 0.0, 1.0, 400);
        for c in &mut counts[200..] {
            *c = c.wrapping_add(30_000) & MASK;
        }
        let (fault, out) = feed(&mut s, counts.iter().copied(), 1.2);
        assert_eq!((fault, s.glitches()), (None, 1));
        let d: std::vec::Vec<u32> = out
            .windows(2)
            .map(|w| w[1].wrapping_sub(w[0]) & MASK)
            .collect();
        assert!(d.iter().all(|&d| (108..=111).contains(&d)), "{d:?}");
    }

    crate::real::test_in_f32_and_f64! {
        a_glitch_is_ignored_and_counted => one_glitch;
    }

    /// 300 clean samples at 1 krpm, then `fault(k, count)` from sample 300.
    fn faulted<T: Real>(
        f: impl Fn(usize, u32, u32) -> u32,
        u: f64,
    ) -> (Supervisor<T>, Option<usize>) {
        let mut s = sup::<T>();
        let clean = ramp(0.0, 1.0, 0.0, 1.0, 600);
        let c0 = clean[300];
        let counts = clean
            .iter()
            .enumerate()
            .map(|(k, &c)| if k < 300 { c } else { f(k, c, c0) & MASK });
        let (first, _) = feed(&mut s, counts, u);
        (s, first.map(|k| k - 300))
    }

    fn count_faults<T: Real>() {
        let n = usize::from(sup::<T>().limits().detect_steps);
        // frozen at speed
        let (s, at) = faulted::<T>(|_, _, c0| c0, 1.2);
        assert_eq!(s.fault(), Some(SensorFault::Stuck));
        assert!(at.unwrap() <= n, "{at:?}");
        // mirrored at speed (A/B swapped)
        let (s, at) = faulted::<T>(|_, c, c0| c0.wrapping_sub(c.wrapping_sub(c0)), 1.2);
        assert_eq!(s.fault(), Some(SensorFault::Reversed));
        assert!(at.unwrap() <= n, "{at:?}");
        // garbage (a broken line): a pseudo-random count every sample
        let (s, at) = faulted::<T>(
            |k, _, _| {
                let x = (k as u32).wrapping_mul(0x9e37_79b9);
                let x = (x ^ (x >> 16)).wrapping_mul(0x85eb_ca6b);
                x ^ (x >> 13)
            },
            1.2,
        );
        assert_eq!(s.fault(), Some(SensorFault::Implausible));
        assert!(at.unwrap() < n + 4, "{at:?}");
        // still at standstill under a large command, and not under a small one
        let mut s = sup::<T>();
        // (sample 0 initialises, the window opens at sample 1)
        let (at, _) = feed(&mut s, core::iter::repeat_n(7, 200), 12.0);
        assert_eq!(s.fault(), Some(SensorFault::Stuck));
        assert_eq!(at, Some(n + 1));
        let mut s = sup::<T>();
        let (at, _) = feed(&mut s, core::iter::repeat_n(7, 2000), 2.0);
        assert_eq!(at, None);
        // an edge toggling by one count is still "still"
        let mut s = sup::<T>();
        let (at, _) = feed(&mut s, (0..200).map(|k| 7 + (k % 2)), -12.0);
        assert_eq!(at, Some(n + 1));
        // the command changing sign restarts the window
        let mut s = sup::<T>();
        for k in 0..400 {
            let u = if (k / 40) % 2 == 0 { 12.0 } else { -12.0 };
            s.count(7, T::c(u));
        }
        assert_eq!(s.fault(), None);
    }

    crate::real::test_in_f32_and_f64! {
        count_faults_are_detected_within_the_detection_time => count_faults;
    }

    fn estimate_faults<T: Real>() {
        let n = sup::<T>().limits().detect_steps;
        let lim = sup::<T>().limits().d_limit;
        let est = |y: f64, d: T| Estimate {
            y: T::c(y),
            y_dot: T::zero(),
            d,
        };
        // beyond the limit one sample short of the detection time: nothing
        let mut s = sup::<T>();
        for _ in 1..n {
            assert_eq!(s.check(T::c(1.0), &est(1.0, lim * T::c(1.5))), None);
        }
        assert_eq!(s.check(T::c(1.0), &est(1.0, lim * T::c(0.5))), None);
        for _ in 1..n {
            assert_eq!(s.check(T::c(1.0), &est(1.0, lim * T::c(1.5))), None);
        }
        assert_eq!(
            s.check(T::c(1.0), &est(1.0, lim * T::c(1.5))),
            Some(SensorFault::Disturbance)
        );
        // the speed and the residual against a large command: reversed
        let mut s = sup::<T>();
        let mut at = None;
        for k in 0..2 * n {
            if s.check(T::c(12.0), &est(-1.0, -lim * T::c(1.5))).is_some() && at.is_none() {
                at = Some(k);
            }
        }
        assert_eq!(s.fault(), Some(SensorFault::Reversed));
        assert_eq!(at, Some(n - 1));
        // within the limit: nothing, whatever the signs
        let mut s = sup::<T>();
        for _ in 0..10 * n {
            assert_eq!(s.check(T::c(12.0), &est(-1.0, -lim * T::c(0.9))), None);
        }
    }

    crate::real::test_in_f32_and_f64! {
        estimate_faults_are_detected_within_the_detection_time => estimate_faults;
    }

    #[test]
    fn a_fault_is_latched_until_cleared() {
        let (mut s, _) = faulted::<f64>(|_, _, c0| c0, 1.2);
        assert_eq!(s.fault(), Some(SensorFault::Stuck));
        let glitches = s.glitches();
        let clean = ramp(0.0, 1.0, 0.0, 1.0, 3000);
        let (_, _) = feed(&mut s, clean.iter().copied(), 1.2);
        assert_eq!(s.fault(), Some(SensorFault::Stuck));
        s.clear_fault();
        assert_eq!(s.fault(), None);
        assert!(s.glitches() >= glitches);
        let (at, _) = feed(&mut s, clean.iter().copied(), 1.2);
        assert_eq!(at, None);
        // a later fault latches the first
        let mut s = sup::<f64>();
        feed(&mut s, core::iter::repeat_n(7, 100), 12.0);
        for _ in 0..100 {
            s.check(
                1.0,
                &Estimate {
                    y: 1.0,
                    y_dot: 0.0,
                    d: 1e5,
                },
            );
        }
        assert_eq!(s.fault(), Some(SensorFault::Stuck));
        s.reset();
        assert_eq!((s.fault(), s.glitches()), (None, 0));
    }

    /// A shaft of `n` counts seen through a counter of `modulus` counts.
    fn modular(counts: &[i64], modulus: u32) -> std::vec::Vec<u32> {
        counts
            .iter()
            .map(|&c| c.rem_euclid(i64::from(modulus)) as u32)
            .collect()
    }

    /// A counter of any modulus is supervised as a 32-bit one: the same
    /// glitches and faults at the same samples, and the counts handed on
    /// the same modulo the counter, through a ramp across many wraps, a
    /// spike, a jump, a frozen and a mirrored count.
    fn modular_supervision<T: Real>() {
        let d = Design::<T>::paper();
        let e32 = Encoder::new(4000, 32).unwrap();
        // a ramp at 0.95 of the largest acceleration (a_max dt c_s counts
        // per sample^2) up to 0.9 of the largest speed, from `p0` counts
        let c_s = 4000.0 * RPM_PER_UNIT / 60.0 * 1e-4;
        let shaft = |p0: f64, sign: f64, n: usize| -> std::vec::Vec<i64> {
            let (mut p, mut y) = (p0, 0.0f64);
            (0..n)
                .map(|_| {
                    let c = p.floor() as i64;
                    let y1 = (y + sign * 0.95 * 144.36 * 1e-4).abs().min(0.9 * 10.885);
                    let y1 = sign * y1;
                    p += 0.5 * (y + y1) * c_s;
                    y = y1;
                    c
                })
                .collect()
        };
        type Fault = fn(usize, i64, i64) -> i64;
        let faults: [(&str, Fault); 5] = [
            ("clean", |_, c, _| c),
            ("spike", |k, c, _| if k == 3000 { c + 1500 } else { c }),
            ("jump", |k, c, _| if k >= 3000 { c - 1500 } else { c }),
            ("stuck", |k, c, c0| if k >= 3000 { c0 } else { c }),
            (
                "mirrored",
                |k, c, c0| if k >= 3000 { 2 * c0 - c } else { c },
            ),
        ];
        for modulus in [4000u32, 4001, 3 * 4000 + 7] {
            let en = Encoder::new(4000, 16).unwrap().modulo(modulus).unwrap();
            for (p0, sign) in [(0.0, 1.0), (-7.0, -1.0)] {
                let clean = shaft(p0, sign, 6000);
                for (name, f) in faults {
                    let counts: std::vec::Vec<i64> = (0..clean.len())
                        .map(|k| f(k, clean[k], clean[3000]))
                        .collect();
                    let mut a = Supervisor::<T>::designed(&d, en).unwrap();
                    let mut b = Supervisor::<T>::designed(&d, e32).unwrap();
                    let u = sign * 12.0;
                    let raw32 = counts.iter().map(|&c| c as u32);
                    let (fa, oa) = feed(&mut a, modular(&counts, modulus), u);
                    let (fb, ob) = feed(&mut b, raw32, u);
                    assert_eq!((fa, a.fault()), (fb, b.fault()), "{name} {modulus}");
                    assert_eq!(a.glitches(), b.glitches(), "{name} {modulus}");
                    let ob: std::vec::Vec<i64> = ob.iter().map(|&c| i64::from(c as i32)).collect();
                    assert_eq!(oa, modular(&ob, modulus), "{name} {modulus} {sign}");
                    let want = match name {
                        "stuck" => Some(SensorFault::Stuck),
                        "mirrored" => Some(SensorFault::Reversed),
                        _ => None,
                    };
                    assert_eq!(a.fault(), want, "{name} {modulus}");
                    if name == "clean" {
                        assert_eq!((fa, a.glitches()), (None, 0));
                        // many wraps
                        let span = (counts[5999] - counts[0]).unsigned_abs();
                        assert!(span > 20 * u64::from(modulus), "{span}");
                    }
                }
            }
        }
    }

    crate::real::test_in_f32_and_f64! {
        a_counter_of_any_modulus_is_supervised_as_a_32_bit_one => modular_supervision;
    }

    /// A raw value at or beyond the modulus is a glitch: the count handed
    /// on is the previous one advanced by the last accepted difference; a
    /// stream of them is an implausible count; before the first valid
    /// count it is handed on as it is.
    #[test]
    fn a_value_beyond_the_modulus_is_a_glitch() {
        let d = Design::<f64>::paper();
        let en = Encoder::with_modulus(4000, 4000).unwrap();
        let mut s = Supervisor::designed(&d, en).unwrap();
        assert_eq!(s.count(4000, 0.0), 4000);
        assert_eq!(s.glitches(), 1);
        // 12 counts per sample across the wrap, one bad value in 50
        let mut last = None;
        for k in 0..2000u32 {
            let good = (100 + 12 * k) % 4000;
            let raw = if k % 50 == 25 { 4000 + k } else { good };
            let out = s.count(raw, 1.0);
            assert!(out < 4000);
            if k > 0 {
                assert_eq!(out, good, "{k}");
            }
            last = Some(out);
        }
        assert_eq!(s.fault(), None);
        assert_eq!(s.glitches(), 1 + 40);
        assert!(last.is_some());
        // a stream of them
        let n = usize::from(s.limits().detect_steps);
        for k in 0..n {
            let out = s.count(u32::MAX, 1.0);
            assert!(out < 4000);
            assert_eq!(s.fault().is_some(), k + 1 >= n, "{k}");
        }
        assert_eq!(s.fault(), Some(SensorFault::Implausible));
        // the half range of the modulus bounds the speed: 2000 counts per
        // sample reaches it
        let m = NominalModel::<f64>::paper();
        let e = Encoder::with_modulus(65_536, 2000).unwrap();
        assert!(matches!(
            Supervisor::from_numbers(&m, 800.0, 12.0, e, 1e-4),
            Err(Error::Inconsistent {
                name: "counter_modulus",
                ..
            })
        ));
        let e = Encoder::with_modulus(65_536, 2400).unwrap();
        assert!(Supervisor::from_numbers(&m, 800.0, 12.0, e, 1e-4).is_ok());
    }

    /// The supervised loop: a stuck count at standstill under the
    /// controller's own large command faults it, the policy holds the
    /// command, then 0; clearing restarts the loop.
    fn supervised_loop<T: Real>() {
        let d = Design::<T>::paper();
        let ctl = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
        let obs = ModelObserver::designed(&d, enc()).unwrap();
        let mut l = Supervised::new(Observed::new(ctl, obs).unwrap(), sup::<T>());
        let r = Reference::constant(T::one());
        let m = Measurement::<T>::count(1234);
        let hold = usize::from(crate::DEFAULT_FAULT_HOLD_STEPS);
        let mut first = None;
        for k in 0..200 {
            let o = l.step(&r, &m);
            assert!(o.u.is_finite() && o.u.abs() <= d.spec.u_max);
            if o.status.is_fault() && first.is_none() {
                first = Some((k, o.u));
            }
            if let Some((k0, u0)) = first {
                assert!(o.status.is_fault() && o.status.is_sensor_fault());
                if k < k0 + hold {
                    assert_eq!(o.u, u0);
                } else {
                    assert_eq!(o.u, T::zero());
                    assert!(o.status.is_coasting());
                }
            }
        }
        let (k0, _) = first.expect("stuck detected");
        assert!(k0 < 100, "{k0}");
        assert_eq!(l.fault(), Some(SensorFault::Stuck));
        l.clear_fault();
        let o = l.step(&r, &Measurement::count(1234));
        assert!(!o.status.is_fault());
        assert!(o.status.contains(Status::ESTIMATED_SPEED));
        // a step without a count passes through
        l.reset();
        let o = l.step(&r, &Measurement::full(T::zero(), T::zero()));
        assert!(!o.status.is_fault() && !o.status.is_estimated_speed());
    }

    crate::real::test_in_f32_and_f64! {
        the_supervised_loop_coasts_through_the_fault_policy => supervised_loop;
    }
}
