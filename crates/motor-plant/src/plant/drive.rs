//! The full two-inertia electromechanical drive of docs/PAPER.md (paper Eq. 27-30,
//! with errata E5-E7): a permanent-magnet DC motor driving a load inertia
//! through a compliant shaft.
//!
//! ```text
//! La di/dt   = Va - Ra i - Km wm                       (back-EMF from wm, E5)
//! Jm dwm/dt  = Km i - Ts - Rm wm - Tcm tanh(wm / w_c)
//! JL dwL/dt  = Ts - Td_load - RL wL - TcL tanh(wL / w_c)   (load friction on wL, E6)
//! Ts         = Ksh (thm - thL) + Bsh (wm - wL)         (shaft, E7)
//! dthm/dt = wm,  dthL/dt = wL
//! ```
//!
//! State `[i (A), wm (rad/s), wL (rad/s), thm (rad), thL (rad)]`, all SI.
//! The measured output is the load speed `wL`, converted to rpm by
//! [`Plant::output`]; the disturbance input is the load torque `Td_load`
//! (N m).
//!
//! # Coulomb friction
//!
//! The discontinuous `Tc sign(w)` would make every RK4 step that crosses
//! `w = 0` first-order accurate (and chatter at rest). It is replaced by
//! `Tc tanh(w / w_c)` with a velocity scale `w_c` ([`DriveParams::w_coulomb`],
//! default 1 rad/s, about 9.5 rpm): above a few `w_c` the friction torque is
//! `Tc` to within `2 e^(-2 |w|/w_c)`, and the term is smooth, so RK4 keeps
//! its fourth order. Its stiffness `Tc / (w_c J)` (about 170 1/s with the
//! defaults) is far below the RK4 stability limit at the substeps used.
//!
//! # Default parameters and how they were chosen
//!
//! [`DriveParams::default`] is a small 12 V permanent-magnet motor with a
//! series smoothing choke in the armature circuit, driving a flywheel over
//! a steel shaft. The values follow from the paper's identified FOPDT
//! `k = 0.822 krpm/V`, `Td = 0.009 s`, `T = 0.1418 s`:
//!
//! 1. Gain: at steady state `Km (V - Km w)/Ra = (Rm + RL) w + Tcm + TcL`,
//!    so the speed per volt of a step `V` is
//!    `(Km/Ra - (Tcm + TcL)/V) / (Km^2/Ra + Rm + RL)`. With `Ra = 2 ohm`,
//!    `Km = 0.0105 N m/A` and the Coulomb torques fixed, `Rm + RL` is solved
//!    for `k = 822 rpm/V = 86.08 (rad/s)/V` at the identification step
//!    [`IDENT_STEP_V`].
//! 2. Time constants: the linear part has characteristic polynomial
//!    `La J s^2 + (La b + Ra J) s + (Ra b + Km^2)` with `J = Jm + JL`,
//!    `b = Rm + RL` (the shaft mode lies far above). Its two real poles are
//!    an electrical lag of about `La/Ra` and a mechanical one of about
//!    `J Ra / (Km^2 + Ra b)`. `La` and `JL` were then adjusted (Newton
//!    iteration on the full nonlinear model, identified with the same
//!    two-point method as [`crate::identification`]) until the
//!    identification returned the paper's `Td` and `T`; the example
//!    `calibrate_drive` repeats the calculation. From the first guess
//!    `La = 21.2 mH`, `JL = 5.2e-6`, `Rm + RL = 5.3e-6` it converges in two
//!    Newton steps to `La = 16.369 mH`, `JL = 5.988e-6 kg m^2`,
//!    `Rm + RL = 4.897e-6 N m s/rad`, rounded here to four digits. The
//!    resulting poles are an electrical lag near `La/Ra = 8.2 ms` and a
//!    mechanical one near 0.14 s.
//! 3. Shaft: `Ksh` and `Bsh` put the torsional mode at about 1940 rad/s
//!    (308 Hz) with damping ratio about 0.19, well above the closed-loop
//!    bandwidth and within RK4's stability region for substeps up to
//!    `1e-3 s` (accurate for `h <= 2e-4 s`).

use core::f64::consts::TAU;

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use super::{Plant, PlantOutput};
use crate::ParamError;
use smc_core::error::check;

/// The voltage step (V, from rest at 0 V) at which the default parameters
/// identify as the paper's FOPDT. Coulomb friction makes the identified
/// gain depend slightly on the step size.
pub const IDENT_STEP_V: f64 = 6.0;

/// rad/s per rpm.
pub const RAD_S_PER_RPM: f64 = TAU / 60.0;

/// Parameters of the two-inertia drive, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DriveParams {
    /// Armature inductance `La`, H (motor winding plus series choke).
    pub la: f64,
    /// Armature resistance `Ra`, ohm.
    pub ra: f64,
    /// Torque constant `Km`, N m/A (equal to the back-EMF constant, V s/rad).
    pub km: f64,
    /// Motor (rotor) inertia `Jm`, kg m^2.
    pub jm: f64,
    /// Motor viscous friction `Rm`, N m s/rad.
    pub rm: f64,
    /// Load inertia `JL`, kg m^2.
    pub jl: f64,
    /// Load viscous friction `RL`, N m s/rad.
    pub rl: f64,
    /// Shaft torsional stiffness `Ksh`, N m/rad.
    pub ksh: f64,
    /// Shaft torsional damping `Bsh`, N m s/rad.
    pub bsh: f64,
    /// Coulomb friction torque on the motor inertia `Tcm`, N m.
    pub tc_m: f64,
    /// Coulomb friction torque on the load inertia `TcL`, N m.
    pub tc_l: f64,
    /// Velocity scale `w_c` of the tanh-smoothed Coulomb friction, rad/s.
    pub w_coulomb: f64,
}

impl Default for DriveParams {
    fn default() -> Self {
        Self {
            la: 0.016_37,
            ra: 2.0,
            km: 0.0105,
            jm: 3.0e-6,
            rm: 1.96e-6,
            jl: 5.99e-6,
            rl: 2.94e-6,
            ksh: 7.5,
            bsh: 1.5e-3,
            tc_m: 0.3e-3,
            tc_l: 0.2e-3,
            w_coulomb: 1.0,
        }
    }
}

impl DriveParams {
    /// Checks every parameter: inductance, resistance, torque constant,
    /// inertias, stiffness and `w_coulomb` positive; frictions and damping
    /// non-negative; all finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_fields!(
            "plant", self;
            positive la,
            positive ra,
            positive km,
            positive jm,
            non_negative rm,
            positive jl,
            non_negative rl,
            positive ksh,
            non_negative bsh,
            non_negative tc_m,
            non_negative tc_l,
            positive w_coulomb,
        );
        Ok(())
    }

    /// Steady-state load speed (rpm) at constant voltage `v` (V) without
    /// load torque, for `v` large enough to overcome Coulomb friction
    /// (friction taken at its full value `Tc`).
    pub fn steady_speed_rpm(&self, v: f64) -> f64 {
        let b = self.rm + self.rl;
        let w = (self.km * v / self.ra - self.tc_m - self.tc_l) / (self.km * self.km / self.ra + b);
        w / RAD_S_PER_RPM
    }
}

/// The two-inertia drive plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrivePlant {
    p: DriveParams,
}

impl DrivePlant {
    /// A drive with validated parameters.
    pub fn new(params: &DriveParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { p: *params })
    }

    /// The parameters.
    pub fn params(&self) -> &DriveParams {
        &self.p
    }

    /// Open-loop response to a voltage step of `volts` (V) applied at
    /// `t = 0` to the drive at rest, integrated with RK4 substeps of `h` (s)
    /// for `t_end` (s) and sampled every substep: `(t s, load speed rpm)`,
    /// starting with `(0, 0)`.
    pub fn step_response(
        &self,
        volts: f64,
        h: f64,
        t_end: f64,
    ) -> Result<(Vec<f64>, Vec<f64>), ParamError> {
        check::finite("volts", volts)?;
        let h = check::positive("h", h)?;
        let t_end = check::positive("t_end", t_end)?;
        let n_f = (t_end / h).round();
        if !(1.0..=1e8).contains(&n_f) {
            return Err(ParamError::OutOfRange {
                name: "t_end",
                range: "[h, 1e8 h]",
            });
        }
        let n = n_f as usize;
        let mut plant = *self;
        let mut x = plant.initial_state();
        let mut t = Vec::with_capacity(n + 1);
        let mut y = Vec::with_capacity(n + 1);
        t.push(0.0);
        y.push(0.0);
        for k in 1..=n {
            plant.advance(&mut x, volts, [0.0; 3], h);
            t.push(k as f64 * h);
            y.push(x[2] / RAD_S_PER_RPM);
        }
        Ok((t, y))
    }

    /// Shaft torque `Ts` (N m) in state `x`.
    #[inline(always)]
    pub fn shaft_torque(&self, x: &SVector<f64, 5>) -> f64 {
        self.p.ksh * (x[3] - x[4]) + self.p.bsh * (x[1] - x[2])
    }
}

impl Plant<5> for DrivePlant {
    const STATE_NAMES: [&'static str; 5] =
        ["i_a", "w_m_rad_s", "w_l_rad_s", "th_m_rad", "th_l_rad"];

    fn initial_state(&self) -> SVector<f64, 5> {
        SVector::zeros()
    }

    #[inline(always)]
    fn derivative(&self, x: &SVector<f64, 5>, u: f64, d: f64) -> SVector<f64, 5> {
        let p = &self.p;
        let (i, wm, wl) = (x[0], x[1], x[2]);
        let ts = self.shaft_torque(x);
        let di = (u - p.ra * i - p.km * wm) / p.la;
        let dwm = (p.km * i - ts - p.rm * wm - p.tc_m * (wm / p.w_coulomb).tanh()) / p.jm;
        let dwl = (ts - d - p.rl * wl - p.tc_l * (wl / p.w_coulomb).tanh()) / p.jl;
        SVector::<f64, 5>::new(di, dwm, dwl, wm, wl)
    }

    #[inline(always)]
    fn output(&self, x: &SVector<f64, 5>, u: f64, d: f64) -> PlantOutput {
        let dx = self.derivative(x, u, d);
        PlantOutput {
            y: x[2] / RAD_S_PER_RPM,
            y_dot: dx[2] / RAD_S_PER_RPM,
        }
    }

    fn angle_rev(&self, x: &SVector<f64, 5>) -> Option<f64> {
        Some(x[4] / TAU)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step_run(h: f64, t_end: f64) -> SVector<f64, 5> {
        let mut p = DrivePlant::new(&DriveParams::default()).expect("valid");
        let mut x = p.initial_state();
        let n = (t_end / h).round() as usize;
        for _ in 0..n {
            p.advance(&mut x, IDENT_STEP_V, [0.0; 3], h);
        }
        x
    }

    #[test]
    fn rk4_converges_with_fourth_order_despite_friction() {
        // Load speed at 0.1 s from rest for h, h/2, h/4, h/8: the ratio of
        // successive differences is 2^4 for a fourth-order method.
        let hs = [4e-4, 2e-4, 1e-4, 5e-5];
        let w: Vec<f64> = hs.iter().map(|&h| step_run(h, 0.1)[2]).collect();
        let d1 = (w[0] - w[1]).abs();
        let d2 = (w[1] - w[2]).abs();
        let d3 = (w[2] - w[3]).abs();
        let o1 = (d1 / d2).log2();
        let o2 = (d2 / d3).log2();
        assert!(
            (o1 - 4.0).abs() < 0.2 && (o2 - 4.0).abs() < 0.2,
            "orders {o1} {o2}"
        );
    }

    #[test]
    fn steady_state_matches_formula() {
        let x = step_run(1e-4, 2.0);
        let rpm = x[2] / RAD_S_PER_RPM;
        let expect = DriveParams::default().steady_speed_rpm(IDENT_STEP_V);
        assert!((rpm - expect).abs() < 1e-3 * expect, "{rpm} vs {expect}");
    }

    #[test]
    fn load_torque_slows_the_load() {
        let p = DrivePlant::new(&DriveParams::default()).expect("valid");
        let x = SVector::<f64, 5>::new(0.0, 100.0, 100.0, 0.0, 0.0);
        assert!(p.derivative(&x, 0.0, 1e-3)[2] < p.derivative(&x, 0.0, 0.0)[2]);
    }

    #[test]
    fn rejects_bad_parameters() {
        let bad = DriveParams {
            jl: 0.0,
            ..DriveParams::default()
        };
        assert_eq!(
            DrivePlant::new(&bad).expect_err("jl"),
            ParamError::NotPositive("plant.jl")
        );
        let bad = DriveParams {
            rl: -1.0,
            ..DriveParams::default()
        };
        assert_eq!(
            DrivePlant::new(&bad).expect_err("rl"),
            ParamError::Negative("plant.rl")
        );
    }
}
