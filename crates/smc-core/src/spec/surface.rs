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
    /// Start on the surface: the bumpless start also sets the error
    /// integral so that `s = s' = 0` at the first sample
    /// (`SecondOrderConfig::on_surface`; needs `ki > 0`). Default `false`
    /// (the paper's start), left out of the JSON when `false`; `true` in
    /// the controllers of a design from requirements.
    #[serde(skip_serializing_if = "core::ops::Not::not")]
    pub on_surface: bool,
}

impl Default for SurfaceSpec {
    fn default() -> Self {
        let d = design();
        Self {
            kp: d.spec.kp,
            ki: d.spec.ki,
            kd: d.spec.kd,
            beta: d.beta,
            on_surface: d.spec.on_surface,
        }
    }
}

#[cfg(test)]
mod tests {
    /// The numbers the field docs quote are the design's.
    #[test]
    fn quoted_numbers_are_the_designs() {
        let d = super::design();
        let src = include_str!("surface.rs");
        for (field, value) in [
            ("`kp` (paper: ", d.spec.kp),
            ("`ki` (paper: ", d.spec.ki),
            ("`kd` (paper: ", d.spec.kd),
            ("`beta`, 1/s (designed: ", d.beta),
        ] {
            let at = src.find(field).expect(field) + field.len();
            let quoted: f64 = src[at..].split(')').next().unwrap().parse().unwrap();
            assert_eq!(quoted, value, "{field}");
        }
    }
}
