//! The PID sliding surface as data.

use super::design;

/// The PID sliding surface `s' + beta s = kp e + ki int(e) + kd e'`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfaceSpec {
    /// `kp` (paper: 40).
    pub kp: f64,
    /// `ki` (paper: 2).
    pub ki: f64,
    /// `kd` (paper: 0.5).
    pub kd: f64,
    /// Filter pole `beta`, 1/s (designed: 160).
    pub beta: f64,
}

impl Default for SurfaceSpec {
    fn default() -> Self {
        let d = design();
        Self {
            kp: d.spec.kp,
            ki: d.spec.ki,
            kd: d.spec.kd,
            beta: d.beta,
        }
    }
}
