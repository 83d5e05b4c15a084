//! Parameter uncertainty of the nominal plant: deviations `dA`, `dB`, `dC`
//! (docs/PAPER.md, E13: `dA` multiplies `y'`, `dB` multiplies `y`, `dC` multiplies
//! `u`), fixed or drawn uniformly within bounds from a seed.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check};
use crate::plant::Deviations;
use crate::rng::Rng;

/// How the true plant deviates from the nominal model. Applies to the
/// nominal plant only; the FOPDT and drive plants are perturbed by editing
/// their parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum UncertaintySpec {
    /// The true plant is the nominal model.
    #[default]
    None,
    /// Fixed deviations.
    Fixed {
        /// `dA`, 1/s.
        da: f64,
        /// `dB`, 1/s^2.
        db: f64,
        /// `dC`, krpm/(V s^2).
        dc: f64,
    },
    /// Each deviation drawn uniformly in `[-max, max]`, in the order `dA`,
    /// `dB`, `dC`, from one generator seeded with `seed`.
    Uniform {
        /// Bound on `|dA|`, 1/s.
        da_max: f64,
        /// Bound on `|dB|`, 1/s^2.
        db_max: f64,
        /// Bound on `|dC|`, krpm/(V s^2).
        dc_max: f64,
        /// Seed of the draw.
        seed: u64,
    },
}

impl UncertaintySpec {
    /// True for [`UncertaintySpec::None`].
    pub fn is_none(&self) -> bool {
        matches!(self, UncertaintySpec::None)
    }

    /// The deviations this specification stands for (drawing them for
    /// `Uniform`; the same seed always gives the same draw).
    pub fn resolve(&self) -> Result<Deviations, ParamError> {
        match *self {
            UncertaintySpec::None => Ok(Deviations::default()),
            UncertaintySpec::Fixed { da, db, dc } => {
                let d = Deviations { da, db, dc };
                d.validate()?;
                Ok(d)
            }
            UncertaintySpec::Uniform {
                da_max,
                db_max,
                dc_max,
                seed,
            } => {
                let da_max = check::non_negative("uncertainty.da_max", da_max)?;
                let db_max = check::non_negative("uncertainty.db_max", db_max)?;
                let dc_max = check::non_negative("uncertainty.dc_max", dc_max)?;
                let mut rng = Rng::new(seed);
                Ok(Deviations {
                    da: rng.uniform(-da_max, da_max),
                    db: rng.uniform(-db_max, db_max),
                    dc: rng.uniform(-dc_max, dc_max),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_within_bounds_and_reproducible() {
        let spec = |seed| UncertaintySpec::Uniform {
            da_max: 10.0,
            db_max: 50.0,
            dc_max: 30.0,
            seed,
        };
        let a = spec(5).resolve().expect("valid");
        let b = spec(5).resolve().expect("valid");
        let c = spec(6).resolve().expect("valid");
        assert_eq!(a, b);
        assert_ne!(a, c);
        for s in 0..200 {
            let d = spec(s).resolve().expect("valid");
            assert!(d.da.abs() <= 10.0 && d.db.abs() <= 50.0 && d.dc.abs() <= 30.0);
        }
    }

    #[test]
    fn negative_bound_is_named() {
        let e = UncertaintySpec::Uniform {
            da_max: 1.0,
            db_max: -1.0,
            dc_max: 0.0,
            seed: 0,
        }
        .resolve()
        .expect_err("negative");
        assert_eq!(e, ParamError::Negative("uncertainty.db_max"));
    }
}
