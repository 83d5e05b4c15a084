//! Pieces every model-based controller of this module shares: reading and
//! checking the inputs, saturating the command, and the fault output.

use super::{FaultPolicy, Measurement, Output, Reference, Status};
use crate::error::Result;
use crate::model::NominalModel;
use crate::real::{Real, clamp_sym};

/// The checked inputs of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Inputs<T> {
    pub e: T,
    pub e_dot: T,
    pub y: T,
    pub y_dot: T,
    pub r_ddot: T,
}

impl<T: Real> Inputs<T> {
    /// The output of a step on these inputs: the command `u`, its parts
    /// `u_eq` and `u_sw`, the sliding variable `s` and its derivative,
    /// this sample's errors and `status`.
    #[inline(always)]
    pub fn output(&self, u: T, u_eq: T, u_sw: T, s: T, s_dot: T, status: Status) -> Output<T> {
        Output {
            u,
            u_eq,
            u_sw,
            s,
            s_dot,
            e: self.e,
            e_dot: self.e_dot,
            status,
        }
    }
}

/// Reads one sample; `None` when an input is non-finite or y' is missing.
#[inline(always)]
pub(crate) fn read_inputs<T: Real>(r: &Reference<T>, m: &Measurement<T>) -> Option<Inputs<T>> {
    let y_dot = m.y_dot?;
    let inp = Inputs {
        e: r.r - m.y,
        e_dot: r.r_dot - y_dot,
        y: m.y,
        y_dot,
        r_ddot: r.r_ddot,
    };
    // e and e' are finite only if r, r', y, y' are (and their differences
    // do not overflow).
    if crate::real::all_finite([inp.e, inp.e_dot, inp.r_ddot]) {
        Some(inp)
    } else {
        None
    }
}

/// `with_fault_policy` and `fault_policy` for a controller whose field
/// `faults` is its [`FaultGuard`]: one definition for every controller.
macro_rules! fault_policy_methods {
    () => {
        /// The same controller with fault policy `policy` (default
        /// [`FaultPolicy::default`](crate::FaultPolicy::default): hold the
        /// last command for
        /// [`DEFAULT_FAULT_HOLD_STEPS`](crate::DEFAULT_FAULT_HOLD_STEPS)
        /// faulted steps, then 0).
        pub const fn with_fault_policy(mut self, policy: crate::FaultPolicy) -> Self {
            self.faults = super::common::FaultGuard::new(policy);
            self
        }
        /// The fault policy.
        pub fn fault_policy(&self) -> crate::FaultPolicy {
            self.faults.policy
        }
    };
}
pub(crate) use fault_policy_methods;

/// The live re-tuning of a controller with the fields `state`, `faults`
/// and `rebase`: it becomes `$fresh` (the controller of the new
/// configuration, built first so that an error leaves it unchanged) with
/// its control state and fault count kept, and, once started, the next
/// step rebased onto the new law. One definition for every re-tunable
/// controller with a rebase.
macro_rules! retune_keeping_state {
    ($this:ident, $fresh:expr) => {{
        let fresh = $fresh;
        let (state, faults) = ($this.state, $this.faults);
        *$this = Self {
            state,
            faults,
            rebase: state.started,
            ..fresh
        };
    }};
}
pub(crate) use retune_keeping_state;

/// `Controller::reset`, `Controller::dt` and `Controller::u_max` for a
/// controller whose fields are `state` (its control state, reset to the
/// default), `faults` (its [`FaultGuard`], cleared), `plant` (its
/// [`Plant`]) and the flags `$flag` (cleared): one definition for every
/// model-based controller.
macro_rules! reset_and_timing {
    ($($flag:ident),*) => {
        fn reset(&mut self) {
            self.state = Default::default();
            self.faults.clear();
            $(self.$flag = false;)*
        }
        fn dt(&self) -> T {
            self.plant.dt
        }
        fn u_max(&self) -> T {
            self.plant.u_max
        }
    };
}
pub(crate) use reset_and_timing;

/// `Controller::dt` and `Controller::u_max` of a wrapper: those of the
/// controller in its field `$inner`. One definition for every wrapper.
macro_rules! timing_of {
    ($inner:ident) => {
        fn dt(&self) -> T {
            self.$inner.dt()
        }
        fn u_max(&self) -> T {
            self.$inner.u_max()
        }
    };
}
pub(crate) use timing_of;

/// The fault policy of a controller and its count of consecutive faulted
/// steps (kept apart from the control state, which a fault never changes).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct FaultGuard {
    pub policy: FaultPolicy,
    pub(crate) faulted: u16,
}

impl FaultGuard {
    /// A guard with `policy`, no fault counted.
    pub const fn new(policy: FaultPolicy) -> Self {
        Self { policy, faulted: 0 }
    }

    /// A good step: the count starts again.
    #[inline(always)]
    pub fn clear(&mut self) {
        self.faulted = 0;
    }

    /// The output of a faulted step: the last good command while the
    /// policy holds it, else 0 with [`Status::COASTING`]; every other field
    /// zero, and the FAULT flag. The decision is [`fault`](Self::fault),
    /// cold and out of line (one copy serves every fault path of a step);
    /// the output is assembled here, in the step, so that the step's
    /// caller receives the output of every path in registers (a cold
    /// function returning the whole output writes it to memory, and then
    /// the common path's output goes through that memory too: 21 of 298
    /// instructions per sample of the simulation loop).
    #[inline(always)]
    pub fn output<T: Real>(&mut self, last_u: T) -> Output<T> {
        let (u, status) = self.fault(last_u);
        Output {
            u,
            status,
            ..Output::default()
        }
    }

    /// The command and status of a faulted step (see
    /// [`output`](Self::output)), the count advanced.
    #[cold]
    #[inline(never)]
    fn fault<T: Real>(&mut self, last_u: T) -> (T, Status) {
        self.faulted = self.faulted.saturating_add(1);
        let hold = match self.policy {
            FaultPolicy::HoldThenZero { steps } => self.faulted <= steps,
            FaultPolicy::ZeroAtOnce => false,
        };
        if hold {
            (last_u, Status::FAULT)
        } else {
            (T::zero(), Status::FAULT.union(Status::COASTING))
        }
    }
}

/// Clamps the command. `None` for a NaN command (which a plain clamp would
/// silently map to a limit).
#[inline(always)]
pub(crate) fn saturate<T: Real>(u_raw: T, u_max: T) -> Option<(T, Status)> {
    if u_raw.is_nan() {
        return None;
    }
    let u = clamp_sym(u_raw, u_max);
    let status = if u != u_raw {
        Status::SATURATED
    } else {
        Status::NONE
    };
    Some((u, status))
}

/// Validated parameters shared by the model-based controllers. (`pub` in
/// a crate-private module: the constructor dispatch of
/// [`crate::const_build`] names it.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant<T> {
    /// The nominal model.
    pub model: NominalModel<T>,
    /// The input limit, V.
    pub u_max: T,
    /// The sample period, s.
    pub dt: T,
}

impl<T: Real> Plant<T> {
    /// The model, then `dt > 0`, then `u_max > 0`; the body is in
    /// [`crate::const_build`].
    pub(crate) fn new(model: NominalModel<T>, dt: T, u_max: T) -> Result<Self> {
        T::plant(model, dt, u_max)
    }

    /// `yr'' + An ym' + Bn ym`: the model part of `e''` (Eq. 9, D = 0).
    #[inline(always)]
    pub(crate) fn model_terms(&self, inp: &Inputs<T>) -> T {
        inp.r_ddot + self.model.an * inp.y_dot + self.model.bn * inp.y
    }
}

/// A value that is only logged, made finite: an overflow keeps its sign
/// at the largest finite magnitude, and NaN (`0 * inf` of a difference
/// quotient over a subnormal `dt`, whose true value is 0) becomes 0.
#[inline(always)]
pub(crate) fn logged<T: Real>(x: T) -> T {
    if x.is_nan() {
        T::zero()
    } else {
        clamp_sym(x, T::max_value())
    }
}
