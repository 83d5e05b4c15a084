//! Classical fixed-step fourth-order Runge-Kutta (RK4) integration over
//! nalgebra static vectors, generic over the state dimension `N`.
//!
//! One step of size `h` from `x` evaluates the right-hand side at the
//! start, twice at the midpoint and at the end of the step:
//!
//! ```text
//! k1 = f(start, x)
//! k2 = f(mid,   x + h/2 k1)
//! k3 = f(mid,   x + h/2 k2)
//! k4 = f(end,   x + h   k3)
//! x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! The right-hand side is told which of the three instants ([`Stage`]) it
//! is evaluated at, rather than the time itself, so that a caller can
//! supply inputs sampled once per instant (a disturbance at `t`, `t + h/2`
//! and `t + h`) without recomputing them for each stage. The local error
//! is `O(h^5)` and the global error `O(h^4)` for a smooth right-hand side.

use nalgebra::SVector;

/// The instant within a step at which the right-hand side is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// `t` (stage 1).
    Start = 0,
    /// `t + h/2` (stages 2 and 3).
    Mid = 1,
    /// `t + h` (stage 4).
    End = 2,
}

impl Stage {
    /// Index 0, 1, 2 of the instant, for arrays of inputs sampled at
    /// `[t, t + h/2, t + h]`.
    #[inline(always)]
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Fraction of the step, 0, 0.5 or 1.
    #[inline(always)]
    pub const fn fraction(self) -> f64 {
        match self {
            Stage::Start => 0.0,
            Stage::Mid => 0.5,
            Stage::End => 1.0,
        }
    }
}

/// One RK4 step of size `h` (s) from `x` for `x' = f(stage, x)`.
#[inline(always)]
pub fn rk4_step<const N: usize, F>(x: &SVector<f64, N>, h: f64, mut f: F) -> SVector<f64, N>
where
    F: FnMut(Stage, &SVector<f64, N>) -> SVector<f64, N>,
{
    let half = 0.5 * h;
    let k1 = f(Stage::Start, x);
    let k2 = f(Stage::Mid, &(x + k1 * half));
    let k3 = f(Stage::Mid, &(x + k2 * half));
    let k4 = f(Stage::End, &(x + k3 * h));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// Integrates the time-dependent system `x' = f(t, x)` from `(t0, x0)` over
/// `steps` RK4 steps of size `h` (s) and returns the final state.
pub fn integrate<const N: usize, F>(
    x0: SVector<f64, N>,
    t0: f64,
    h: f64,
    steps: usize,
    mut f: F,
) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let mut x = x0;
    for k in 0..steps {
        let t = t0 + k as f64 * h;
        x = rk4_step(&x, h, |stage, xs| f(t + stage.fraction() * h, xs));
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn exponential_decay_is_fourth_order() {
        // x' = -x, x(1) = e^-1.
        let err = |n: usize| {
            let x = integrate(Vector1::new(1.0), 0.0, 1.0 / n as f64, n, |_, x| -x);
            (x[0] - (-1.0f64).exp()).abs()
        };
        let order = (err(20) / err(40)).log2();
        assert!((order - 4.0).abs() < 0.1, "order {order}");
    }

    #[test]
    fn time_dependent_rhs_uses_stage_times() {
        // x' = 3 t^2 -> x(1) = 1 exactly for a cubic (RK4 is exact for it).
        let x = integrate(Vector1::new(0.0), 0.0, 0.25, 4, |t, _| {
            Vector1::new(3.0 * t * t)
        });
        assert!((x[0] - 1.0).abs() < 1e-14);
    }
}
