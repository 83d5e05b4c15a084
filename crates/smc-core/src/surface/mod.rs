//! Sliding surfaces: how the sliding variable `s` is built from the
//! tracking error `e = yr - ym`.
//!
//! A surface may carry state (the PID surface is a filter). The state lives
//! in a separate `Copy` struct owned by the controller, so the surface
//! itself is configuration only.
//!
//! The controllers do not take a surface as a type parameter: each holds
//! the concrete surface its equivalent control is derived for, because
//! `u_eq` depends on the surface's gains ([`PidSurface`] in the 2-SMC
//! controllers, [`LinearSurface`] in the first-order SMC and
//! super-twisting). A new surface is a file here implementing
//! [`SlidingSurface`], plus the controller whose equivalent control it
//! needs (in `controller/`).

use crate::real::Real;

pub mod linear;
pub mod pid;

pub use linear::LinearSurface;
pub use pid::{PidSurface, PidSurfaceState};

/// Which way anti-windup forbids a surface's integrators to move this step.
///
/// Set by the controller from the sign of its saturation: when the command
/// is clamped at `+u_max`, integrators may not increase (`hold_up`); at
/// `-u_max` they may not decrease (`hold_down`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Windup {
    /// Forbid increases.
    pub hold_up: bool,
    /// Forbid decreases.
    pub hold_down: bool,
}

impl Windup {
    /// No restriction.
    pub const FREE: Windup = Windup {
        hold_up: false,
        hold_down: false,
    };

    /// From the unclamped command and the limit.
    #[inline(always)]
    pub fn from_command<T: Real>(u_raw: T, u_max: T) -> Windup {
        Windup {
            hold_up: u_raw > u_max,
            hold_down: u_raw < -u_max,
        }
    }

    /// Applies the restriction to a proposed update `old -> new`; returns
    /// the admitted value and whether it was held.
    #[inline(always)]
    pub fn admit<T: Real>(self, old: T, new: T) -> (T, bool) {
        if (self.hold_up && new > old) || (self.hold_down && new < old) {
            (old, true)
        } else {
            (new, false)
        }
    }
}

/// A sliding surface with optional internal state.
pub trait SlidingSurface<T: Real> {
    /// The surface's mutable state (`()` for algebraic surfaces).
    type State: Copy + Default;

    /// Initialises the state at the first sample so that the start is
    /// bumpless (`s' = 0` where the surface can achieve it).
    fn start(&self, state: &mut Self::State, e: T, e_dot: T);

    /// `(s, s')` at the current sample from `e` (krpm) and `e'` (krpm/s).
    fn evaluate(&self, state: &Self::State, e: T, e_dot: T) -> (T, T);

    /// Advances the state by one sample period, honouring `windup`; returns
    /// true when anti-windup held an integrator.
    fn advance(&self, state: &mut Self::State, e: T, e_dot: T, windup: Windup) -> bool;
}
