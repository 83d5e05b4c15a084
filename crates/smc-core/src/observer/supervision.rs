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
//!   [4.52 ms]; `detect_steps = ceil(t_detect / dt)` [46]. Every check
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

use super::{Encoder, EncoderObserver, Estimate, Observed, observed_step};
use crate::controller::{Controller, Measurement, Output, Reference};
use crate::design::Design;
use crate::error::{Error, Result, check};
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
    /// when `max_step` reaches half the counter's range (a difference
    /// could not be told from an alias), `dt` when `detect_steps` would
    /// exceed `u16::MAX`.
    pub fn from_numbers(
        model: &NominalModel<T>,
        dmax: T,
        u_max: T,
        encoder: Encoder,
        dt: T,
    ) -> Result<Self> {
        let m = NominalModel::new(model.an, model.bn, model.cn)?;
        let dmax = check::positive("dmax", dmax)?.to_f64_lossless();
        let u_max = check::positive("u_max", u_max)?.to_f64_lossless();
        let dt = check::positive("dt", dt)?.to_f64_lossless();
        let an = check::positive("an", m.an)?.to_f64_lossless();
        let bn = check::positive("bn", m.bn)?.to_f64_lossless();
        let cn = m.cn.to_f64_lossless();
        let cs = f64::from(encoder.cpr) * crate::RPM_PER_UNIT / 60.0;
        let y_max = (cn * u_max + dmax) / bn;
        let a_max = 2.0 * (cn * u_max + dmax) / an;
        let max_step = cs * y_max * dt + 1.0;
        let max_step_change = cs * a_max * dt * dt + 2.0;
        let u_large = 2.0 * dmax / cn;
        let d_limit = cn * u_max + dmax;
        if u_large >= u_max {
            return Err(Error::Inconsistent {
                name: "u_max",
                why: "below 2 Dmax / Cn: no command tells a stuck encoder from a stall",
            });
        }
        let half_range = f64::from(1u32 << (encoder.counter_bits - 1).min(31));
        if max_step >= half_range {
            return Err(Error::Inconsistent {
                name: "counter_bits",
                why: "the counter wraps by half its range within one sample at the largest speed",
            });
        }
        let a = cn * u_large - dmax;
        let t_detect = num_traits::Float::cbrt(81.0 / (cs * a));
        let steps = num_traits::Float::ceil(t_detect / dt);
        if !(steps >= 1.0 && steps <= f64::from(u16::MAX)) {
            return Err(Error::Inconsistent {
                name: "dt",
                why: "the detection time spans more than 65535 samples",
            });
        }
        Ok(Self {
            max_step: T::c(max_step),
            max_step_change: T::c(max_step_change),
            u_large: T::c(u_large),
            d_limit: T::c(d_limit),
            detect_steps: steps as u16,
        })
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
    mask: u32,
    shift: u32,
    started: bool,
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
    /// finite and positive (`detect_steps` included).
    pub fn new(limits: Limits<T>, encoder: Encoder) -> Result<Self> {
        check::positive("max_step", limits.max_step)?;
        check::positive("max_step_change", limits.max_step_change)?;
        check::positive("u_large", limits.u_large)?;
        check::positive("d_limit", limits.d_limit)?;
        if limits.detect_steps == 0 {
            return Err(Error::NotPositive("detect_steps"));
        }
        let bits = u32::from(encoder.counter_bits);
        Ok(Self {
            limits,
            mask: if bits >= 32 {
                u32::MAX
            } else {
                (1u32 << bits) - 1
            },
            shift: 32 - bits,
            started: false,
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
        })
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
        *self = Self {
            started: false,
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
            ..*self
        };
    }

    /// The signed difference `a - b` modulo the counter.
    #[inline(always)]
    fn diff(&self, a: u32, b: u32) -> i32 {
        ((a.wrapping_sub(b) & self.mask) << self.shift) as i32 >> self.shift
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
    pub fn count(&mut self, raw: u32, u: T) -> u32 {
        let raw = raw & self.mask;
        if !self.started {
            self.started = true;
            self.prev_raw = raw;
            self.still_at = raw;
            self.offset = 0;
            return raw;
        }
        let d = self.diff(raw, self.prev_raw);
        self.prev_raw = raw;
        let df = T::c(f64::from(d));
        let change = T::c(f64::from(d) - f64::from(self.last_diff));
        let plausible = df.abs() < self.limits.max_step
            && (!self.primed || change.abs() < self.limits.max_step_change);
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
            self.glitches = self.glitches.saturating_add(1);
            self.offset = self
                .offset
                .wrapping_add(d.wrapping_sub(self.last_diff) as u32);
            self.run_still &= d.abs() <= 1;
            self.run_reversed &= i64::from(d) * i64::from(self.last_diff) < 0;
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
        // Stuck: a still count under a large command of one sign.
        let s = if u.abs() >= self.limits.u_large {
            sign(u)
        } else {
            0
        };
        if s == 0 || s != self.still_sign || self.diff(raw, self.still_at).abs() > 1 {
            self.still_at = raw;
            self.still_sign = s;
            self.still_steps = 0;
        } else {
            self.still_steps = self.still_steps.saturating_add(1);
            if self.still_steps >= self.limits.detect_steps {
                self.latch(SensorFault::Stuck);
            }
        }
        raw.wrapping_sub(self.offset) & self.mask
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
        Self {
            observed,
            supervisor,
            u: T::zero(),
        }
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

impl<C, O, T: Real> Controller<T> for Supervised<C, O, T>
where
    C: Controller<T>,
    O: EncoderObserver<T>,
{
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        let Some(raw) = measurement.count else {
            return self.observed.step(reference, measurement);
        };
        let n = self.supervisor.count(raw, self.u);
        let est = self.observed.observer.estimate();
        let out = if self.supervisor.check(self.u, &est).is_none() {
            let o = &mut self.observed;
            observed_step(&mut o.inner, &mut o.observer, reference, n, o.feed_forward)
        } else {
            let o = &mut self.observed;
            let _ = o.observer.update(n);
            let m = Measurement {
                y: T::nan(),
                y_dot: None,
                count: Some(n),
            };
            let out = o.inner.step(reference, &m);
            o.observer.apply(out.u);
            out
        };
        self.u = out.u;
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

    fn dt(&self) -> T {
        self.observed.dt()
    }

    fn u_max(&self) -> T {
        self.observed.u_max()
    }
}
