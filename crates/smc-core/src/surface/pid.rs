//! The PID sliding surface of the second-order SMC (Eq. 10):
//! `s' + beta s = kp e + ki int(e) + kd e'`.

use super::{SlidingSurface, Windup};
use crate::error::Result;
use crate::real::Real;

/// The PID surface. `s` is a filter state, not an algebraic function of
/// `e` (docs/PAPER.md): with `z' = e` and `sigma = kp e + ki z + kd e'`,
/// `s' = sigma - beta s`.
///
/// Discretisation at the sample period `dt`, with `e` and `e'` held over
/// the period (zero-order hold, as the controller sees them):
/// - the `beta` filter exactly: `s[k+1] = a s[k] + (1 - a)/beta sigma[k]`,
///   `a = exp(-beta dt)` (computed as `1 + expm1(-beta dt)` for accuracy
///   at small `beta dt`, by [`crate::math::exp_m1`]);
/// - the integral by the rectangle rule, `z[k+1] = z[k] + dt e[k]`, exact
///   for the held `e`.
///
/// `s'` at a sample is the filter's own derivative `sigma[k] - beta s[k]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidSurface<T> {
    pub(crate) kp: T,
    pub(crate) ki: T,
    pub(crate) kd: T,
    pub(crate) beta: T,
    pub(crate) dt: T,
    pub(crate) decay: T,
    pub(crate) gain: T,
}

/// State of [`PidSurface`]: the error integral `z` (krpm s) and the filter
/// output `s`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidSurfaceState<T> {
    /// `int(e) dt`, krpm s.
    pub z: T,
    /// The sliding variable `s`.
    pub s: T,
}

impl<T: Real> PidSurface<T> {
    /// Gains `kp, ki >= 0`, `kd > 0` (the 2-SMC divides by `kd Cn`),
    /// `beta > 0` (1/s, with `1 / beta` finite: the bumpless start divides
    /// by it), `dt > 0` (s), checked in that order; then `beta*dt`, which
    /// must be large enough that the filter's gain `(1 - exp(-beta dt)) /
    /// beta` is positive. The body is in [`crate::const_build`].
    pub fn new(kp: T, ki: T, kd: T, beta: T, dt: T) -> Result<Self> {
        T::pid_surface([kp, ki, kd], beta, dt)
    }
    /// `kp`.
    pub fn kp(&self) -> T {
        self.kp
    }
    /// `ki`.
    pub fn ki(&self) -> T {
        self.ki
    }
    /// `kd`.
    pub fn kd(&self) -> T {
        self.kd
    }
    /// `beta`, 1/s.
    pub fn beta(&self) -> T {
        self.beta
    }
    /// `sigma = kp e + ki z + kd e'`, the filter input.
    #[inline(always)]
    pub fn sigma(&self, state: &PidSurfaceState<T>, e: T, e_dot: T) -> T {
        self.kp * e + self.ki * state.z + self.kd * e_dot
    }

    /// The start on the surface: `z = -(kp e + kd e') / ki` and `s = 0`,
    /// so that `sigma = 0` and `s = s' = 0` at the first sample (with
    /// `ki = 0` there is no such `z`: `z = 0` and `s = sigma / beta`, the
    /// bumpless start of [`SlidingSurface::start`]).
    ///
    /// On the surface the integral obeys `kd z'' + kp z' + ki z = 0` with
    /// `z(0)` as set here and `z'(0) = e(0)`. For the critically damped
    /// gains of a design (`kp = 2 kd lambda`, `ki = kd lambda^2`) and a
    /// start from rest (`e'(0) = 0`) this is `z(0) = -2 e(0) / lambda`,
    /// and the error then decays as `e(0) (1 + lambda t) e^(-lambda t)`:
    /// monotonically, without the undershoot of `e^-2` (13.5 %) that
    /// `z(0) = 0` gives (`e(0) (1 - lambda t) e^(-lambda t)`), and with
    /// no reaching phase (docs/DESIGN.md).
    pub fn start_on_surface(&self, state: &mut PidSurfaceState<T>, e: T, e_dot: T) {
        if self.ki > T::zero() {
            state.z = -(self.kp * e + self.kd * e_dot) / self.ki;
            state.s = T::zero();
        } else {
            self.start(state, e, e_dot);
        }
    }
}

impl<T: Real> SlidingSurface<T> for PidSurface<T> {
    type State = PidSurfaceState<T>;

    /// Bumpless start: `z = 0` and `s = sigma / beta`, so `s' = 0`.
    fn start(&self, state: &mut Self::State, e: T, e_dot: T) {
        state.z = T::zero();
        state.s = self.sigma(state, e, e_dot) / self.beta;
    }

    #[inline(always)]
    fn evaluate(&self, state: &Self::State, e: T, e_dot: T) -> (T, T) {
        (state.s, self.sigma(state, e, e_dot) - self.beta * state.s)
    }

    #[inline(always)]
    fn advance(&self, state: &mut Self::State, e: T, e_dot: T, windup: Windup) -> bool {
        let sigma = self.sigma(state, e, e_dot);
        let (s, held_s) = windup.admit(state.s, self.decay * state.s + self.gain * sigma);
        let (z, held_z) = windup.admit(state.z, state.z + self.dt * e);
        state.s = s;
        state.z = z;
        held_s || held_z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_steps() {
        // kp=40, ki=2, kd=0.5, beta=10, dt=1e-3: a = exp(-0.01)
        let surf = PidSurface::new(40.0_f64, 2.0, 0.5, 10.0, 1e-3).unwrap();
        let a = (-0.01_f64).exp();
        let g = (1.0 - a) / 10.0;
        let mut st = PidSurfaceState::default();
        surf.start(&mut st, 1.0, 0.0);
        // sigma = 40, s = 4, s' = 0
        assert_eq!(surf.evaluate(&st, 1.0, 0.0), (4.0, 0.0));
        surf.advance(&mut st, 1.0, 0.0, Windup::FREE);
        assert!((st.z - 1e-3).abs() < 1e-18);
        assert!((st.s - (a * 4.0 + g * 40.0)).abs() < 1e-14);
        // next sample, e = 0.9, e' = -100: sigma = 36 + 0.002 - 50 = -13.998
        let (s, sd) = surf.evaluate(&st, 0.9, -100.0);
        assert!((s - 4.0).abs() < 1e-12);
        assert!((sd - (-13.998 - 40.0)).abs() < 1e-9);
    }

    #[test]
    fn start_on_surface_zeroes_sigma() {
        // kp = 2 kd lambda, ki = kd lambda^2 at lambda = 40: z(0) = -2 e0 / lambda
        let (kd, lambda) = (0.5_f64, 40.0);
        let surf =
            PidSurface::new(2.0 * kd * lambda, kd * lambda * lambda, kd, 80.0, 1e-4).unwrap();
        let mut st = PidSurfaceState { z: 7.0, s: 3.0 };
        surf.start_on_surface(&mut st, 0.5, 0.0);
        assert_eq!(st.s, 0.0);
        assert!((st.z - (-2.0 * 0.5 / lambda)).abs() < 1e-15, "{}", st.z);
        let (s, s_dot) = surf.evaluate(&st, 0.5, 0.0);
        assert_eq!(s, 0.0);
        assert!(s_dot.abs() < 1e-12, "{s_dot}");
        // with a moving error: sigma = 0 still
        surf.start_on_surface(&mut st, -0.3, 12.0);
        assert!(surf.sigma(&st, -0.3, 12.0).abs() < 1e-12);
        // ki = 0: no integral to place, the bumpless start
        let flat = PidSurface::new(40.0_f64, 0.0, 0.5, 10.0, 1e-3).unwrap();
        let mut a = PidSurfaceState::default();
        let mut b = PidSurfaceState::default();
        flat.start_on_surface(&mut a, 1.0, 0.0);
        flat.start(&mut b, 1.0, 0.0);
        assert_eq!(a, b);
    }

    #[test]
    fn exact_filter_matches_closed_form() {
        // constant sigma: s(t) = sigma/beta + (s0 - sigma/beta) e^(-beta t)
        let surf = PidSurface::new(1.0_f64, 0.0, 1.0, 5.0, 0.01).unwrap();
        let mut st = PidSurfaceState { z: 0.0, s: 0.0 };
        for _ in 0..100 {
            surf.advance(&mut st, 2.0, 0.0, Windup::FREE);
        }
        let exact = 2.0 / 5.0 * (1.0 - (-5.0_f64).exp());
        assert!((st.s - exact).abs() < 1e-14, "{} vs {exact}", st.s);
    }

    #[test]
    fn windup_holds() {
        let surf = PidSurface::new(40.0_f32, 2.0, 0.5, 10.0, 1e-3).unwrap();
        let mut st = PidSurfaceState { z: 0.5, s: 1.0 };
        let held = surf.advance(
            &mut st,
            1.0,
            0.0,
            Windup {
                hold_up: true,
                hold_down: false,
            },
        );
        assert!(held);
        assert_eq!(st, PidSurfaceState { z: 0.5, s: 1.0 });
        // decreasing motion is still admitted
        let held = surf.advance(
            &mut st,
            -1.0,
            0.0,
            Windup {
                hold_up: true,
                hold_down: false,
            },
        );
        assert!(!held);
        assert!(st.z < 0.5 && st.s < 1.0);
    }

    #[test]
    fn rejects_bad_parameters() {
        use crate::Error;
        assert_eq!(
            PidSurface::new(-1.0_f64, 2.0, 0.5, 1.0, 1e-3),
            Err(Error::Negative("kp"))
        );
        assert_eq!(
            PidSurface::new(1.0_f64, 2.0, 0.0, 1.0, 1e-3),
            Err(Error::NotPositive("kd"))
        );
        assert_eq!(
            PidSurface::new(1.0_f64, 2.0, 0.5, 0.0, 1e-3),
            Err(Error::NotPositive("beta"))
        );
        assert_eq!(
            PidSurface::new(1.0_f64, 2.0, 0.5, 1.0, f64::NAN),
            Err(Error::NonFinite("dt"))
        );
    }
}
