//! The nominal model as data.

use crate::{Fopdt, NominalModel};

/// A nominal model `Cn / (s^2 + An s + Bn)`: the one a controller is
/// designed on, or the plant of a nominal scenario.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelSpec {
    /// [`NominalModel::paper`]: computed from `(k, Td, T) = (0.822, 0.009,
    /// 0.1418)`, `An = 118.1633`.
    #[default]
    Paper,
    /// [`NominalModel::paper_printed`]: the paper's printed coefficients,
    /// `An = 118.1663` (docs/PAPER.md, E9).
    PaperPrinted,
    /// [`NominalModel::from_fopdt`] of `k` (krpm/V), `td` (s), `t` (s).
    FromFopdt {
        /// Gain, krpm/V.
        k: f64,
        /// Dead time (replaced by a lag), s.
        td: f64,
        /// Time constant, s.
        t: f64,
    },
    /// Explicit coefficients.
    Coefficients {
        /// `An`, 1/s.
        an: f64,
        /// `Bn`, 1/s^2.
        bn: f64,
        /// `Cn`, krpm/(V s^2).
        cn: f64,
    },
}

impl ModelSpec {
    /// The model, validated.
    pub fn model(&self) -> Result<NominalModel<f64>, crate::Error> {
        match *self {
            ModelSpec::Paper => Ok(NominalModel::paper()),
            ModelSpec::PaperPrinted => Ok(NominalModel::paper_printed()),
            ModelSpec::FromFopdt { k, td, t } => NominalModel::from_fopdt(&Fopdt { k, td, t }),
            ModelSpec::Coefficients { an, bn, cn } => NominalModel::new(an, bn, cn),
        }
    }
}
