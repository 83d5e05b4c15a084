//! Plants: the [`Plant`] trait and its three implementations.
//!
//! | plant | file | state | disturbance input `d` |
//! | --- | --- | --- | --- |
//! | [`NominalPlant`] `y'' = -(An+dA) y' - (Bn+dB) y + (Cn+dC) u + D` | `nominal.rs` | `[y krpm, y' krpm/s]` | `D`, krpm/s^2 |
//! | [`FopdtPlant`] `k e^(-Td s)/(T s + 1)` with its true dead time | `fopdt.rs` | `[y krpm]` | added to `y'`, krpm/s |
//! | [`DrivePlant`] two-inertia electromechanical drive (docs/PAPER.md, Eq. 27-30) | `drive.rs` | `[i A, wm rad/s, wL rad/s, thm rad, thL rad]` | load torque `Td_load`, N m |
//!
//! Internally each plant keeps its natural units (model units for the
//! nominal and FOPDT plants, SI for the drive); [`Plant::output`] converts
//! to the public units of this crate: speed in rpm and its derivative in
//! rpm/s.
//!
//! A new plant goes in a new file of this folder: implement
//! [`Plant::derivative`] and [`Plant::output`]; the provided
//! [`Plant::advance`] integrates it by one RK4 substep. The nominal plant,
//! linear and time-invariant, overrides it with the same RK4 substep
//! written as its linear map ([`Rk4Map`]: equal in exact arithmetic, a
//! fraction of the operations).

use nalgebra::SVector;

use crate::rk4::rk4_step;

pub mod drive;
pub mod fopdt;
pub mod nominal;

pub use drive::{DriveParams, DrivePlant};
pub use fopdt::FopdtPlant;
pub use nominal::{Deviations, NominalPlant, Rk4Map};

/// Outputs of a plant at one instant, in the public units of this crate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOutput {
    /// Output shaft speed `y`, rpm.
    pub y: f64,
    /// Its time derivative `y'`, rpm/s.
    pub y_dot: f64,
}

/// A continuous-time plant with `N` states, integrated by RK4.
///
/// The input `u` (armature voltage, V) is held constant over a substep (the
/// zero-order hold of the controller); the disturbance `d` (in the plant's
/// own unit, see the table of the module) is sampled at the start, middle
/// and end of the substep, so that RK4 stays fourth-order accurate for a
/// smooth disturbance.
pub trait Plant<const N: usize> {
    /// Names of the states in order (with their unit), for logs.
    const STATE_NAMES: [&'static str; N];

    /// The state at rest (zero speed, zero current), plant units.
    fn initial_state(&self) -> SVector<f64, N>;

    /// The state derivative `x'` for state `x`, input `u` (V) and
    /// disturbance `d` (plant unit).
    fn derivative(&self, x: &SVector<f64, N>, u: f64, d: f64) -> SVector<f64, N>;

    /// Speed (rpm) and its derivative (rpm/s) in state `x` with input `u`
    /// (V) and disturbance `d` (plant unit) acting.
    fn output(&self, x: &SVector<f64, N>, u: f64, d: f64) -> PlantOutput;

    /// Angle of the output shaft, revolutions, where the state holds it
    /// (used by the encoder model); `None` makes the simulator integrate
    /// the speed instead.
    fn angle_rev(&self, _x: &SVector<f64, N>) -> Option<f64> {
        None
    }

    /// Advances `x` by one substep of `h` (s) with input `u` (V) held and
    /// the disturbance sampled at `[t, t + h/2, t + h]`. The default is one
    /// RK4 step of [`Plant::derivative`]; plants with memory (the FOPDT's
    /// dead time) override it.
    #[inline(always)]
    fn advance(&mut self, x: &mut SVector<f64, N>, u: f64, d: [f64; 3], h: f64) {
        *x = rk4_step(x, h, |stage, xs| self.derivative(xs, u, d[stage.index()]));
    }

    /// Clears any memory of past inputs (the FOPDT's delay line).
    fn reset(&mut self) {}
}
