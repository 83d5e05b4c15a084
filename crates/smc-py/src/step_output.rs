//! The breakdown of one control step, as Python sees it.

use pyo3::prelude::*;

/// The breakdown of one control step (pid-rs's `ControlOutput`): `u`,
/// `u_eq`, `u_sw` in V; `s`, `s_dot` in controller units; `e` in krpm and
/// `e_dot` in krpm/s (model units, as the controller sees them); `status`
/// the bit set of `smc_core::Status` (1 saturated, 2 windup held, 4 fault,
/// 8 estimated derivative, 16 started, 32 estimated speed, 64 coasting,
/// 128 sensor fault).
#[pyclass(module = "smc._native", frozen, get_all)]
#[derive(Debug, Clone, Copy)]
pub struct StepOutput {
    /// Command, V.
    pub u: f64,
    /// Equivalent control, V.
    pub u_eq: f64,
    /// Switching control, V.
    pub u_sw: f64,
    /// Sliding variable.
    pub s: f64,
    /// Its derivative.
    pub s_dot: f64,
    /// Error, krpm.
    pub e: f64,
    /// Error derivative, krpm/s.
    pub e_dot: f64,
    /// Status bits.
    pub status: u8,
}

impl From<smc_core::Output<f64>> for StepOutput {
    fn from(o: smc_core::Output<f64>) -> Self {
        StepOutput {
            u: o.u,
            u_eq: o.u_eq,
            u_sw: o.u_sw,
            s: o.s,
            s_dot: o.s_dot,
            e: o.e,
            e_dot: o.e_dot,
            status: o.status.0,
        }
    }
}

#[pymethods]
impl StepOutput {
    fn __repr__(&self) -> String {
        format!(
            "StepOutput(u={:?}, u_eq={:?}, u_sw={:?}, s={:?}, s_dot={:?}, e={:?}, e_dot={:?}, status={})",
            self.u, self.u_eq, self.u_sw, self.s, self.s_dot, self.e, self.e_dot, self.status
        )
    }
}
