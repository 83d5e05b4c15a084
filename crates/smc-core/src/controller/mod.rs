//! Controllers: the common step interface and its signal breakdown.
//!
//! Every controller runs at a fixed sample period `dt` (s). Each call of
//! [`Controller::step`] takes the reference (r, r', r'') and the
//! measurement (y and, where it is measured, y') of the current sample and
//! returns an [`Output`]: the command `u` (V, always finite and within
//! `[-u_max, u_max]`) and the terms it was built from.
//!
//! Where y' is not measured, wrap the controller in
//! [`crate::derivative::WithEstimator`], which fills it in from y. A bare
//! controller given no y' raises [`Status::FAULT`] and holds its output.

/// Reference sample: set point and its first two time derivatives, in
/// model units (krpm, krpm/s, krpm/s^2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference<T> {
    /// Set point `yr`, krpm.
    pub r: T,
    /// `yr'`, krpm/s.
    pub r_dot: T,
    /// `yr''`, krpm/s^2.
    pub r_ddot: T,
}

impl<T: crate::Real> Reference<T> {
    /// A constant set point (derivatives zero).
    pub fn constant(r: T) -> Self {
        Self {
            r,
            r_dot: T::zero(),
            r_ddot: T::zero(),
        }
    }
    /// A set point with derivatives.
    pub fn new(r: T, r_dot: T, r_ddot: T) -> Self {
        Self { r, r_dot, r_ddot }
    }
    pub(crate) fn is_finite(&self) -> bool {
        self.r.is_finite() && self.r_dot.is_finite() && self.r_ddot.is_finite()
    }
}

/// Measurement sample, in model units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement<T> {
    /// Measured speed `ym`, krpm.
    pub y: T,
    /// Measured (or estimated) acceleration `ym'`, krpm/s; `None` when only
    /// the speed is measured.
    pub y_dot: Option<T>,
    /// The raw value of the encoder's position counter at this sample,
    /// counts (wrapping), where there is one. Only an encoder observer
    /// ([`crate::observer::Observed`]) reads it; every other controller
    /// ignores it.
    pub count: Option<u32>,
}

impl<T: crate::Real> Measurement<T> {
    /// Speed and its derivative both measured.
    pub fn full(y: T, y_dot: T) -> Self {
        Self {
            y,
            y_dot: Some(y_dot),
            count: None,
        }
    }
    /// Speed only.
    pub fn speed(y: T) -> Self {
        Self {
            y,
            y_dot: None,
            count: None,
        }
    }
    /// The encoder count only: no speed (`y` is NaN, so a controller
    /// without an observer faults rather than act on a made-up speed).
    pub fn count(count: u32) -> Self {
        Self {
            y: T::nan(),
            y_dot: None,
            count: Some(count),
        }
    }
    /// The same measurement with the encoder count `count` attached.
    pub fn with_count(self, count: u32) -> Self {
        Self {
            count: Some(count),
            ..self
        }
    }
}

/// The predicates of [`Status`]: `$name(self)` is true when the flag
/// `$flag` is raised. One body for every flag.
macro_rules! flag_predicates {
    ($($(#[$doc:meta])+ $name:ident => $flag:ident;)+) => {
        $(
            $(#[$doc])+
            #[inline]
            pub const fn $name(self) -> bool {
                self.contains(Status::$flag)
            }
        )+
    };
}

/// Status flags of one step, a bit set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Status(pub u8);

impl Status {
    /// No flag raised.
    pub const NONE: Status = Status(0);
    /// The unconstrained command exceeded `u_max` and was clamped.
    pub const SATURATED: Status = Status(1);
    /// Anti-windup held at least one integrator this step.
    pub const WINDUP_HELD: Status = Status(1 << 1);
    /// An input was non-finite (or the step produced a non-finite value);
    /// the state was not updated and the last good command was held.
    pub const FAULT: Status = Status(1 << 2);
    /// y' was estimated from y by a differentiator.
    pub const ESTIMATED_DERIVATIVE: Status = Status(1 << 3);
    /// First step after construction or reset (bumpless initialisation).
    pub const STARTED: Status = Status(1 << 4);
    /// y (and y') were estimated by an encoder observer from the count.
    pub const ESTIMATED_SPEED: Status = Status(1 << 5);
    /// The fault outlasted the [`FaultPolicy`]'s hold: the command is 0
    /// (raised with [`Status::FAULT`]).
    pub const COASTING: Status = Status(1 << 6);
    /// The encoder supervision latched a sensor fault
    /// ([`Supervised`](crate::observer::Supervised); raised with
    /// [`Status::FAULT`]): the command follows the fault policy until the
    /// fault is cleared.
    pub const SENSOR_FAULT: Status = Status(1 << 7);

    /// Every flag with its name, in bit order (for [`Display`](core::fmt::Display)).
    pub const NAMES: [(Status, &'static str); 8] = [
        (Status::SATURATED, "SATURATED"),
        (Status::WINDUP_HELD, "WINDUP_HELD"),
        (Status::FAULT, "FAULT"),
        (Status::ESTIMATED_DERIVATIVE, "ESTIMATED_DERIVATIVE"),
        (Status::STARTED, "STARTED"),
        (Status::ESTIMATED_SPEED, "ESTIMATED_SPEED"),
        (Status::COASTING, "COASTING"),
        (Status::SENSOR_FAULT, "SENSOR_FAULT"),
    ];

    flag_predicates! {
        /// The command was clamped to `u_max`.
        is_saturated => SATURATED;
        /// Anti-windup held an integrator.
        is_windup_held => WINDUP_HELD;
        /// An input was non-finite: the state was kept and the command is the
        /// held one or 0 (see [`is_coasting`](Self::is_coasting)).
        is_fault => FAULT;
        /// The fault outlasted the hold of the [`FaultPolicy`]: the command is 0.
        is_coasting => COASTING;
        /// The encoder supervision latched a sensor fault.
        is_sensor_fault => SENSOR_FAULT;
        /// `y'` was estimated (by a differentiator or an observer).
        is_estimated_derivative => ESTIMATED_DERIVATIVE;
        /// `y` and `y'` came from an encoder observer.
        is_estimated_speed => ESTIMATED_SPEED;
        /// The first step after construction or reset.
        is_started => STARTED;
    }

    /// True when every flag of `other` is raised in `self`.
    #[inline]
    pub const fn contains(self, other: Status) -> bool {
        self.0 & other.0 == other.0
    }
    /// The union of two flag sets.
    #[inline]
    pub const fn union(self, other: Status) -> Status {
        Status(self.0 | other.0)
    }
    /// Raises the flags of `other`.
    #[inline]
    pub fn insert(&mut self, other: Status) {
        self.0 |= other.0;
    }
    /// True when no flag is raised.
    #[inline]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl core::fmt::Display for Status {
    /// The raised flags by name, joined by `|`; `OK` when none is raised;
    /// unknown bits as hexadecimal.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.is_empty() {
            return f.write_str("OK");
        }
        let mut first = true;
        let mut rest = self.0;
        for (flag, name) in Status::NAMES {
            if self.contains(flag) {
                if !first {
                    f.write_str("|")?;
                }
                f.write_str(name)?;
                first = false;
                rest &= !flag.0;
            }
        }
        if rest != 0 {
            if !first {
                f.write_str("|")?;
            }
            write!(f, "{rest:#04x}")?;
        }
        Ok(())
    }
}

/// What a controller outputs while its inputs stay faulted (non-finite
/// reference or measurement, or a step that cannot be computed). The state
/// is kept either way, and the first good step proceeds from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultPolicy {
    /// Hold the last good command for at most `steps` consecutive faulted
    /// steps, then output 0 ([`Status::COASTING`]). The default, with
    /// [`DEFAULT_FAULT_HOLD_STEPS`]: a glitch of one or a few samples does
    /// not drop the drive, and a lost sensor does not leave the bridge at
    /// full duty.
    HoldThenZero {
        /// Faulted steps the last command is held for.
        steps: u16,
    },
    /// Output 0 from the first faulted step.
    ZeroAtOnce,
}

/// The default hold of [`FaultPolicy::HoldThenZero`]: 10 samples (1 ms at
/// the designed 10 kHz).
pub const DEFAULT_FAULT_HOLD_STEPS: u16 = 10;

impl Default for FaultPolicy {
    fn default() -> Self {
        FaultPolicy::HoldThenZero {
            steps: DEFAULT_FAULT_HOLD_STEPS,
        }
    }
}

impl core::ops::BitOr for Status {
    type Output = Status;
    fn bitor(self, rhs: Status) -> Status {
        self.union(rhs)
    }
}

/// The breakdown of one control step, after pid-rs's `ControlOutput`: every
/// term can be logged and plotted. Fields that a controller does not have
/// (`s` of a PID, say) are zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output<T> {
    /// Command applied to the plant, V; finite and `|u| <= u_max`.
    pub u: T,
    /// Equivalent-control part before saturation, V.
    pub u_eq: T,
    /// Switching (or, for the PID, integral + derivative) part before
    /// saturation, V.
    pub u_sw: T,
    /// Sliding variable `s` at this sample.
    pub s: T,
    /// Its derivative `s'` at this sample.
    pub s_dot: T,
    /// Tracking error `e = yr - ym`, krpm.
    pub e: T,
    /// `e' = yr' - ym'`, krpm/s.
    pub e_dot: T,
    /// Flags raised by this step.
    pub status: Status,
}

/// A discrete-time controller stepped at its fixed sample period.
///
/// Contract: `step` never panics and never allocates; its `u` is finite and
/// within `[-u_max, u_max]` whatever the inputs; a step with a non-finite
/// input leaves the state as it was, raises [`Status::FAULT`] and outputs
/// what the controller's [`FaultPolicy`] says (the last good command for a
/// few steps, then 0); the next step with finite inputs proceeds normally.
pub trait Controller<T: crate::Real> {
    /// One control step at the current sample.
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T>;
    /// Returns to the state of a freshly built controller: the next step is
    /// a bumpless start again.
    fn reset(&mut self);
    /// The sample period `dt`, s.
    fn dt(&self) -> T;
    /// The input limit `u_max`, V.
    fn u_max(&self) -> T;
    /// Tells the controller the command actually applied over the coming
    /// sample period (V), where it differs from the `u` of the last step
    /// (an actuator limit below `u_max`, a bridge on a sagging bus). Only
    /// the parts that model the plant (an encoder observer) use it; the
    /// default does nothing.
    #[inline(always)]
    fn applied(&mut self, u: T) {
        let _ = u;
    }
}

impl<T: crate::Real, C: Controller<T> + ?Sized> Controller<T> for &mut C {
    fn step(&mut self, reference: &Reference<T>, measurement: &Measurement<T>) -> Output<T> {
        (**self).step(reference, measurement)
    }
    #[inline(always)]
    fn applied(&mut self, u: T) {
        (**self).applied(u)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn dt(&self) -> T {
        (**self).dt()
    }
    fn u_max(&self) -> T {
        (**self).u_max()
    }
}

pub(crate) mod common;
pub mod narrowed;
pub mod pid;
pub mod second_order;
pub mod smc;
pub mod super_twisting;

pub use narrowed::Narrowed;
pub use second_order::{
    Eker2Smc, EquivalentForm, EquivalentTerm, MeasuredRate, Prrl2Smc, Prrl2SmcImplicit,
    Prrl2SmcSqrt, ReachingTerm, SecondOrderConfig, SecondOrderSmc,
};
pub use smc::{Smc, SmcConfig};
pub use super_twisting::{SuperTwisting, SuperTwistingConfig};

#[cfg(test)]
mod status_tests {
    use super::Status;

    #[test]
    fn display_and_predicates() {
        extern crate std;
        use std::string::ToString;
        assert_eq!(Status::NONE.to_string(), "OK");
        let s = Status::SATURATED | Status::ESTIMATED_SPEED;
        assert_eq!(s.to_string(), "SATURATED|ESTIMATED_SPEED");
        assert!(s.is_saturated() && s.is_estimated_speed() && !s.is_fault());
        assert_eq!(Status(1 << 7 | 1).to_string(), "SATURATED|SENSOR_FAULT");
        assert_eq!(Status::SENSOR_FAULT.to_string(), "SENSOR_FAULT");
        let all = Status::NAMES.iter().fold(Status::NONE, |a, (f, _)| a | *f);
        assert!(
            all.is_windup_held()
                && all.is_coasting()
                && all.is_estimated_derivative()
                && all.is_started()
                && all.is_sensor_fault()
        );
        assert_eq!(all.0, 0xff);
    }
}
