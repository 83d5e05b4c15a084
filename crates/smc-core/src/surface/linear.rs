//! The linear surface `s = e' + lc e` of the first-order SMC (Eq. 6 for
//! n = 2, as corrected by docs/PAPER.md, E1).

use super::{SlidingSurface, Windup};
use crate::error::{Result, check};
use crate::real::Real;

/// `s = e' + lc e`. On `s = 0` the error decays as `e^(-lc t)`.
///
/// `s'` needs `e''`, which is not measured; [`SlidingSurface::evaluate`]
/// reports the backward difference of `s` over one sample (0 at the first
/// sample) for logging. The control laws never use it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSurface<T> {
    lc: T,
    inv_dt: T,
}

/// State of [`LinearSurface`]: the previous `s`, for the logged `s'`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearSurfaceState<T> {
    s_prev: T,
}

impl<T: Real> LinearSurface<T> {
    /// `lc > 0` (1/s), sample period `dt > 0` (s).
    pub fn new(lc: T, dt: T) -> Result<Self> {
        Ok(Self {
            lc: check::positive("lc", lc)?,
            inv_dt: T::one() / check::positive("dt", dt)?,
        })
    }
    /// The slope `lc`, 1/s.
    pub fn lc(&self) -> T {
        self.lc
    }
    /// `s = e' + lc e`.
    #[inline(always)]
    pub fn s(&self, e: T, e_dot: T) -> T {
        e_dot + self.lc * e
    }
}

impl<T: Real> SlidingSurface<T> for LinearSurface<T> {
    type State = LinearSurfaceState<T>;

    fn start(&self, state: &mut Self::State, e: T, e_dot: T) {
        state.s_prev = self.s(e, e_dot);
    }

    #[inline(always)]
    fn evaluate(&self, state: &Self::State, e: T, e_dot: T) -> (T, T) {
        let s = self.s(e, e_dot);
        (s, (s - state.s_prev) * self.inv_dt)
    }

    #[inline(always)]
    fn advance(&self, state: &mut Self::State, e: T, e_dot: T, _windup: Windup) -> bool {
        state.s_prev = self.s(e, e_dot);
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn values() {
        let surf = LinearSurface::new(50.0_f64, 1e-3).unwrap();
        let mut st = LinearSurfaceState::default();
        surf.start(&mut st, 0.1, -2.0);
        // s = -2 + 50*0.1 = 3, s' = 0 at start
        assert_eq!(surf.evaluate(&st, 0.1, -2.0), (3.0, 0.0));
        surf.advance(&mut st, 0.1, -2.0, Windup::FREE);
        // next: s = -1 + 50*0.08 = 3 - ... = 3.0 -> 3.0; use another value
        let (s, sd) = surf.evaluate(&st, 0.08, -1.0);
        assert!((s - 3.0).abs() < 1e-12);
        assert!(sd.abs() < 1e-9);
        let (s, sd) = surf.evaluate(&st, 0.0, 1.0);
        assert_eq!(s, 1.0);
        assert!((sd - (1.0 - 3.0) / 1e-3).abs() < 1e-9);
        assert_eq!(
            LinearSurface::new(0.0_f32, 1e-3),
            Err(crate::Error::NotPositive("lc"))
        );
        assert_eq!(
            LinearSurface::new(1.0_f32, 0.0),
            Err(crate::Error::NotPositive("dt"))
        );
    }
}
