//! Input types, contract checks and the bodies of the fuzz targets (one
//! module and one `pub fn <target>(data: &[u8])` each, called by the
//! target's `fuzz_target!` and by the stable replay test
//! `tests/replay.rs`).
//!
//! The contract of `construct` and `step_sequence` is the one of
//! `smc_core::Controller::step` under the default
//! [`FaultPolicy`](smc_core::FaultPolicy) (see [`run_ops`]):
//!
//! - `u` finite and `|u| <= u_max` whatever the inputs, no NaN in the
//!   breakdown;
//! - a step with a non-finite input raises `Status::FAULT`; its command
//!   is the last good command while the fault has lasted at most
//!   `DEFAULT_FAULT_HOLD_STEPS` consecutive steps, then 0 with
//!   `Status::COASTING`;
//! - a faulted step leaves the controller's control state as it was:
//!   everything but the fault policy's count of consecutive faulted
//!   steps, which is what a faulted step advances (compared as
//!   [`control_state`]);
//! - the next finite sample steps normally (no FAULT; see
//!   [`moderate_case`] for when this is asserted).
//!
//! `observer_sequence` has its own contract (see its module).

use core::fmt::Debug;

pub mod construct;
pub mod observer_sequence;
pub mod step_sequence;

pub use construct::construct;
pub use observer_sequence::observer_sequence;
pub use step_sequence::step_sequence;

use arbitrary::{self, Arbitrary, Unstructured};
use smc_core::reaching::{ConstantRate, DoublePower, Exponential, PowerRate, ReachingLaw};
use smc_core::switching::{Saturation, Sign, Smooth, SwitchingFunction, Tanh};
use smc_core::{
    Controller, DerivativeEstimator, FilteredDifference, Levant, Measurement, Output, Real,
    Reference, Status,
};

/// Decodes a fuzz input as `fuzz_target!(|case: T| ...)` does: `None`
/// for an input shorter than `T`'s size hint or one `T` cannot be built
/// from (libFuzzer's "reject"), else `T::arbitrary_take_rest`.
pub fn decode<'a, T: Arbitrary<'a>>(data: &'a [u8]) -> Option<T> {
    if data.len() < T::size_hint(0).0 {
        return None;
    }
    T::arbitrary_take_rest(Unstructured::new(data)).ok()
}

/// A scalar input in which special values are frequent: NaN, +-inf,
/// subnormals, `f64::MAX`, values that overflow `f32`, raw bit patterns,
/// and (most often) moderate values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        let tag = u8::arbitrary(u)?;
        let x = match tag & 0x0f {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::MIN_POSITIVE / 1024.0,
            3 => f64::MAX,
            4 => 1e300,
            5 => 0.0,
            6 => f64::from_bits(1),
            7 | 8 => f64::from_bits(u64::arbitrary(u)?),
            9 => {
                if tag & 0x10 == 0 {
                    // overflows to inf when converted to f32
                    f64::from(f32::MAX) * 1.5
                } else {
                    // an f32 subnormal
                    1e-40
                }
            }
            _ => f64::from(i16::arbitrary(u)?) / 1000.0,
        };
        Ok(Num(if tag & 0x80 != 0 { -x } else { x }))
    }
}

impl Num {
    /// The value in precision `T` (`as` conversion: out-of-range values
    /// become infinite in `f32`). Records whether it is moderate (see
    /// [`moderate_case`]).
    pub fn get<T: Real>(self) -> T {
        let a = self.0.abs();
        if self.0.is_finite() && a != 0.0 && !(1e-12..=1e12).contains(&a) {
            MODERATE.with(|m| m.set(false));
        }
        T::c(self.0)
    }
}

std::thread_local! {
    static MODERATE: core::cell::Cell<bool> = const { core::cell::Cell::new(true) };
}

/// The designed controller setups the targets pick from: `k` 0 to 5 the
/// PRRL, the PRRL as printed, Eker's with tanh and with sign, the SMC and
/// the super-twisting controller, any other `k` the Ziegler-Nichols PID.
pub fn designed_spec(k: u8) -> motor_plant::controllers::ControllerSpec {
    use motor_plant::controllers::{ControllerSpec, SwitchingSpec};
    match k {
        0 => ControllerSpec::prrl(),
        1 => ControllerSpec::prrl_printed(),
        2 => ControllerSpec::eker_tanh(),
        3 => ControllerSpec::eker(SwitchingSpec::Sign),
        4 => ControllerSpec::smc(),
        5 => ControllerSpec::super_twisting(),
        _ => ControllerSpec::pid_zn(),
    }
}

/// Starts a case: every parameter read with [`Num::get`] is moderate so
/// far.
pub fn begin_case() {
    MODERATE.with(|m| m.set(true));
}

/// True when every finite, non-zero parameter read since [`begin_case`]
/// lies within `[1e-12, 1e12]` in magnitude.
///
/// The recovery clause of the contract ("the next finite sample gives a
/// normal step") is asserted only then. Constructors reject what is
/// non-finite, non-positive, or has an overflowing reciprocal or product
/// that every step uses; they do not (and cannot cheaply) reject every
/// combination whose products overflow for any input, such as gains of
/// `1e300` at `dt = 1e300`. Such a controller still honours the safety
/// clauses (finite, bounded, held command), which are asserted always.
pub fn moderate_case() -> bool {
    MODERATE.with(|m| m.get())
}

/// A positive scale factor `10^(b / 16)` for a signed byte `b`: 1 for 0,
/// from `1e-8` to `~8e7`. Parameters of the stepping target are the
/// designed gains times such a factor, so every one of them is valid but
/// their range spans sixteen decades.
pub fn factor(b: i8) -> f64 {
    10f64.powf(f64::from(b) / 16.0)
}

/// `$body` on the value inside `$value`, one of the variants of the enum
/// `$enum` named, bound to `$x`: the dispatch of the run-time choices
/// below, one arm per variant.
macro_rules! dispatch {
    ($value:expr, $enum:ident { $($variant:ident),+ }, $x:ident => $body:expr) => {
        match $value {
            $($enum::$variant($x) => $body,)+
        }
    };
}

/// A switching function chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnySw<T> {
    /// `sign`.
    Sign(Sign),
    /// `tanh`.
    Tanh(Tanh<T>),
    /// Saturation.
    Sat(Saturation<T>),
    /// Rational sigmoid.
    Smooth(Smooth<T>),
}

impl<T: Real> SwitchingFunction<T> for AnySw<T> {
    fn eval(&self, x: T) -> T {
        dispatch!(self, AnySw { Sign, Tanh, Sat, Smooth }, w => w.eval(x))
    }
}

/// A reaching law chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyLaw<T> {
    /// Constant rate.
    Constant(ConstantRate<T, AnySw<T>>),
    /// Exponential.
    Exponential(Exponential<T, AnySw<T>>),
    /// Power rate.
    PowerRate(PowerRate<T>),
    /// Double power.
    DoublePower(DoublePower<T>),
}

impl<T: Real> ReachingLaw<T> for AnyLaw<T> {
    fn rate(&self, s: T) -> T {
        dispatch!(self, AnyLaw { Constant, Exponential, PowerRate, DoublePower }, r => r.rate(s))
    }
}

/// A derivative estimator chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyEst<T> {
    /// Filtered difference.
    Filtered(FilteredDifference<T>),
    /// Levant's differentiator.
    Levant(Levant<T>),
}

impl<T: Real> DerivativeEstimator<T> for AnyEst<T> {
    fn update(&mut self, y: T) -> T {
        dispatch!(self, AnyEst { Filtered, Levant }, e => e.update(y))
    }
    fn init(&mut self, y: T, y_dot: T) {
        dispatch!(self, AnyEst { Filtered, Levant }, e => e.init(y, y_dot))
    }
    fn reset(&mut self) {
        dispatch!(self, AnyEst { Filtered, Levant }, e => e.reset())
    }
    fn estimate(&self) -> T {
        dispatch!(self, AnyEst { Filtered, Levant }, e => e.estimate())
    }
    fn is_started(&self) -> bool {
        dispatch!(self, AnyEst { Filtered, Levant }, e => e.is_started())
    }
    fn dt(&self) -> T {
        dispatch!(self, AnyEst { Filtered, Levant }, e => DerivativeEstimator::dt(e))
    }
}

/// One measurement and reference sample, applied `1 + repeat` times in a
/// row (repeats drive the integrators into windup).
#[derive(Debug, Clone, Copy, Arbitrary)]
pub struct Sample {
    /// `r`.
    pub r: Num,
    /// `r'`.
    pub r_dot: Num,
    /// `r''`.
    pub r_ddot: Num,
    /// `y`.
    pub y: Num,
    /// `y'`, or speed only.
    pub y_dot: Option<Num>,
    /// Extra repetitions.
    pub repeat: u8,
}

/// One operation of a stepping sequence.
#[derive(Debug, Clone, Copy, Arbitrary)]
pub enum Op {
    /// Steps the controller.
    Step(Sample),
    /// `Controller::reset`.
    Reset,
    /// Rebuilds the controller with the sample period scaled by
    /// `factor(b)`: a sample-period change mid-sequence (a rejected period
    /// keeps the old controller).
    Rebuild(i8),
}

/// The benign sample of the recovery check.
pub fn benign<T: Real>() -> (Reference<T>, Measurement<T>) {
    (
        Reference::constant(T::one()),
        Measurement::full(T::c(0.5), T::zero()),
    )
}

/// Asserts the output part of the contract for one step.
pub fn check_output<T: Real>(o: &Output<T>, u_max: T, what: &dyn Debug) {
    assert!(
        o.u.is_finite() && o.u.abs() <= u_max,
        "u = {:?} outside +-{:?}: {what:?} -> {o:?}",
        o.u,
        u_max
    );
    for v in [o.u_eq, o.u_sw, o.s, o.s_dot, o.e, o.e_dot] {
        assert!(!v.is_nan(), "NaN in the breakdown: {what:?} -> {o:?}");
    }
}

/// The control state of a controller, as a faulted step must leave it:
/// its `Debug` form (exact for floats: the shortest form that reads back
/// to the same value; NaN equals NaN) with the value of every field
/// `faulted` masked. That field is the count of consecutive faulted steps
/// of the controller's fault guard (`FaultGuard { policy, faulted }`),
/// the one part of the controller a faulted step advances; the policy
/// itself and every other field (gains, filter states, the last command,
/// `started`, re-tuning flags) are compared. Panics when no such field is
/// found, so that a renamed field fails loudly instead of comparing the
/// count.
pub fn control_state<S: Debug>(c: &S) -> String {
    const KEY: &str = "faulted: ";
    let full = format!("{c:?}");
    let mut out = String::with_capacity(full.len());
    let mut rest = full.as_str();
    let mut found = false;
    while let Some(k) = rest.find(KEY) {
        found = true;
        out.push_str(&rest[..k + KEY.len()]);
        rest = rest[k + KEY.len()..].trim_start_matches(|ch: char| ch.is_ascii_digit());
        out.push('_');
    }
    out.push_str(rest);
    assert!(found, "no fault count `{KEY}` in {full}");
    out
}

/// Runs `ops` on `c` and checks the contract at every step (see the
/// [crate docs](crate)).
///
/// `rebuild(dt)` builds a fresh controller for sample period `dt`;
/// `core(c)` is the controller whose control state a fault must leave
/// untouched, compared as [`control_state`] (for a
/// [`smc_core::WithEstimator`] the inner controller: the estimator keeps
/// running on a finite `y`, as documented).
///
/// The COASTING clause counts consecutive faulted steps twice: since the
/// last good step, and since the last good step, reset or rebuild. A
/// faulted step may coast only when the first count exceeds the hold, and
/// must when the second does (a reset returns to the fresh controller,
/// whose count is 0).
pub fn run_ops<T, C, S>(
    mut c: C,
    base_dt: T,
    rebuild: impl Fn(T) -> Option<C>,
    core: impl Fn(&C) -> S,
    ops: &[Op],
) where
    T: Real,
    C: Controller<T> + Clone + Debug,
    S: Debug,
{
    let hold = u32::from(smc_core::DEFAULT_FAULT_HOLD_STEPS);
    let mut last_u = T::zero();
    // consecutive faulted steps: since the last good step; since the last
    // good step, reset or rebuild
    let (mut since_good, mut since_fresh) = (0u32, 0u32);
    for op in ops {
        match *op {
            Op::Reset => {
                c.reset();
                last_u = T::zero();
                since_fresh = 0;
            }
            Op::Rebuild(b) => {
                if let Some(fresh) = rebuild(base_dt * T::c(factor(b))) {
                    c = fresh;
                    last_u = T::zero();
                    (since_good, since_fresh) = (0, 0);
                }
            }
            Op::Step(x) => {
                // inputs, not parameters: `T::c`, not the recording `get`
                let r = Reference::new(T::c(x.r.0), T::c(x.r_dot.0), T::c(x.r_ddot.0));
                let m = Measurement {
                    y: T::c(x.y.0),
                    y_dot: x.y_dot.map(|v| T::c(v.0)),
                    count: None,
                };
                let bad = !(r.r.is_finite()
                    && r.r_dot.is_finite()
                    && r.r_ddot.is_finite()
                    && m.y.is_finite()
                    && m.y_dot.is_none_or(|v| v.is_finite()));
                for _ in 0..=x.repeat {
                    // formatted only when the step faults
                    let before = core(&c);
                    let o = c.step(&r, &m);
                    check_output(&o, c.u_max(), &(&r, &m));
                    if bad {
                        assert!(o.status.contains(Status::FAULT), "no FAULT: {r:?} {m:?}");
                    }
                    if o.status.contains(Status::FAULT) {
                        since_good = since_good.saturating_add(1);
                        since_fresh = since_fresh.saturating_add(1);
                        if o.status.contains(Status::COASTING) {
                            assert_eq!(o.u, T::zero(), "a coasting fault must output 0");
                            assert!(
                                since_good > hold,
                                "coasting after {since_good} faulted steps, within the hold of {hold}"
                            );
                        } else {
                            assert_eq!(o.u, last_u, "a fault must hold the last command");
                            assert!(
                                since_fresh <= hold,
                                "no COASTING after {since_fresh} faulted steps (hold {hold})"
                            );
                        }
                        assert_eq!(
                            control_state(&core(&c)),
                            control_state(&before),
                            "a fault changed the control state"
                        );
                        recovers(&c);
                    } else {
                        last_u = o.u;
                        (since_good, since_fresh) = (0, 0);
                    }
                }
            }
        }
    }
    recovers(&c);
}

/// The next finite (benign) sample after anything gives a normal step
/// (asserted for a [`moderate_case`]; the output is checked always).
pub fn recovers<T: Real, C: Controller<T> + Clone + Debug>(c: &C) {
    let mut twin = c.clone();
    let (r, m) = benign::<T>();
    let o = twin.step(&r, &m);
    check_output(&o, twin.u_max(), &"recovery");
    assert!(
        !moderate_case() || !o.status.contains(Status::FAULT),
        "no recovery after a finite sample: {o:?} from {c:?}"
    );
}
