//! Parameter uncertainty of the nominal plant: deviations `dA`, `dB`, `dC`
//! (docs/PAPER.md, E13: `dA` multiplies `y'`, `dB` multiplies `y`, `dC` multiplies
//! `u`), fixed or drawn uniformly within bounds from a seed.

use serde::{Deserialize, Serialize};

use crate::ParamError;
use crate::plant::{Deviations, DriveParams};
use crate::rng::Rng;
use crate::{ModelSpec, PlantSpec};

/// How the true plant deviates from the nominal model. Applies to the
/// nominal plant only; the FOPDT and drive plants are perturbed by editing
/// their parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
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
                check_fields!("uncertainty"; non_negative da_max, non_negative db_max, non_negative dc_max);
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

/// A bound on one parameter of a plant: relative (a fraction of its
/// value, `0.2` for +-20 %) or absolute (in the parameter's unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    content = "value",
    rename_all = "snake_case",
    deny_unknown_fields
)]
pub enum Bound {
    /// `value (1 + f x)`, `x` uniform in `[-1, 1]`; `f` in `[0, 1)`.
    Relative(f64),
    /// `value + a x`, `x` uniform in `[-1, 1]`; `a >= 0`.
    Absolute(f64),
}

/// Why a parameter spread was refused.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SpreadError {
    /// The plant has no parameter of that name.
    UnknownParameter {
        /// The name given.
        name: String,
        /// The plant's kind.
        plant: &'static str,
        /// Its parameters.
        known: &'static [&'static str],
    },
    /// A bound on the parameter of that name is out of range: not finite,
    /// negative, or a relative bound of 1 or more. Named
    /// `uncertainty.<name>` for a relative bound, `uncertainty_abs.<name>`
    /// for an absolute one (the Monte Carlo's arguments).
    BadBound(String, Bound),
    /// The nominal plant's model is invalid.
    Model(smc_core::Error),
}

impl core::fmt::Display for SpreadError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SpreadError::UnknownParameter { name, plant, known } => write!(
                f,
                "`uncertainty`: the {plant} plant has no parameter `{name}`; its parameters are {}",
                known.join(", ")
            ),
            SpreadError::BadBound(name, Bound::Relative(_)) => write!(
                f,
                "`uncertainty.{name}` must be a fraction in [0, 1) (a relative bound)"
            ),
            SpreadError::BadBound(name, Bound::Absolute(_)) => write!(
                f,
                "`uncertainty_abs.{name}` must be finite and non-negative (an absolute bound, in \
                 the parameter's unit)"
            ),
            SpreadError::Model(e) => write!(f, "`plant`: {e}"),
        }
    }
}

impl std::error::Error for SpreadError {}

/// The parameters of the nominal plant (its model's coefficients).
pub const NOMINAL_PARAMETERS: &[&str] = &["an", "bn", "cn"];
/// The parameters of the FOPDT plant.
pub const FOPDT_PARAMETERS: &[&str] = &["k", "td", "t"];
/// The drive's parameters: their names ([`DRIVE_PARAMETERS`]) and their
/// fields ([`drive_parameters_mut`]), from one list.
macro_rules! drive_parameters {
    ($($field:ident),+ $(,)?) => {
        /// The physical parameters of the drive.
        pub const DRIVE_PARAMETERS: &[&str] = &[$(stringify!($field)),+];

        /// Mutable access to the drive's parameters, in the order of
        /// [`DRIVE_PARAMETERS`].
        fn drive_parameters_mut(p: &mut DriveParams) -> Vec<(&'static str, &mut f64)> {
            vec![$((stringify!($field), &mut p.$field)),+]
        }
    };
}

drive_parameters!(la, ra, km, jm, rm, jl, rl, ksh, bsh, tc_m, tc_l, w_coulomb);

/// The names of `plant`'s parameters (and the plant's kind).
pub fn plant_parameters(plant: &PlantSpec) -> (&'static str, &'static [&'static str]) {
    match plant {
        PlantSpec::Nominal { .. } => ("nominal", NOMINAL_PARAMETERS),
        PlantSpec::Fopdt { .. } => ("fopdt", FOPDT_PARAMETERS),
        PlantSpec::Drive { .. } => ("drive", DRIVE_PARAMETERS),
    }
}

/// Mutable access to the parameters of `plant` by name, in the order of
/// [`plant_parameters`]; a nominal plant's model becomes its coefficients.
fn parameters_mut(plant: &mut PlantSpec) -> Result<Vec<(&'static str, &mut f64)>, SpreadError> {
    if let PlantSpec::Nominal { model } = plant {
        let m = model.model().map_err(SpreadError::Model)?;
        *model = ModelSpec::Coefficients {
            an: m.an,
            bn: m.bn,
            cn: m.cn,
        };
    }
    Ok(match plant {
        PlantSpec::Nominal {
            model: ModelSpec::Coefficients { an, bn, cn },
        } => vec![("an", an), ("bn", bn), ("cn", cn)],
        PlantSpec::Nominal { .. } => Vec::new(),
        PlantSpec::Fopdt { k, td, t } => vec![("k", k), ("td", td), ("t", t)],
        PlantSpec::Drive { params } => drive_parameters_mut(params),
    })
}

/// Checks that every name is a parameter of `plant` and every bound is in
/// range; returns the bounds in the plant's parameter order.
pub fn check_spread(
    plant: &PlantSpec,
    bounds: &[(String, Bound)],
) -> Result<Vec<(&'static str, Bound)>, SpreadError> {
    let (kind, known) = plant_parameters(plant);
    for (name, b) in bounds {
        if !known.contains(&name.as_str()) {
            return Err(SpreadError::UnknownParameter {
                name: name.clone(),
                plant: kind,
                known,
            });
        }
        let ok = match *b {
            Bound::Relative(f) => f.is_finite() && (0.0..1.0).contains(&f),
            Bound::Absolute(a) => a.is_finite() && a >= 0.0,
        };
        if !ok {
            return Err(SpreadError::BadBound(name.clone(), *b));
        }
    }
    Ok(known
        .iter()
        .filter_map(|k| {
            bounds
                .iter()
                .rev()
                .find(|(n, _)| n == k)
                .map(|(_, b)| (*k, *b))
        })
        .collect())
}

/// `plant` with each named parameter moved by `x` in `[-1, 1]` times its
/// bound: `value (1 + f x)` for a relative bound, `value + a x` for an
/// absolute one. `moves` pairs a checked bound (see [`check_spread`]) with
/// its `x`. Returns the new plant and each parameter's relative change
/// `new / old - 1`.
pub fn perturb_plant(
    plant: &PlantSpec,
    moves: &[(&'static str, Bound, f64)],
) -> Result<(PlantSpec, Vec<f64>), SpreadError> {
    let mut p = *plant;
    let mut rel = Vec::with_capacity(moves.len());
    let mut params = parameters_mut(&mut p)?;
    for &(name, b, x) in moves {
        if let Some((_, v)) = params.iter_mut().find(|(n, _)| *n == name) {
            let old = **v;
            let new = match b {
                Bound::Relative(f) => old * (1.0 + f * x),
                Bound::Absolute(a) => old + a * x,
            };
            **v = new;
            rel.push(if old != 0.0 { new / old - 1.0 } else { new });
        }
    }
    drop(params);
    Ok((p, rel))
}

/// `plant` with its parameters drawn uniformly within `bounds` (checked,
/// in the plant's parameter order) from one generator seeded with `seed`.
pub fn draw_plant(
    plant: &PlantSpec,
    bounds: &[(&'static str, Bound)],
    seed: u64,
) -> Result<(PlantSpec, Vec<f64>), SpreadError> {
    let mut rng = Rng::new(seed);
    let moves: Vec<_> = bounds
        .iter()
        .map(|&(n, b)| (n, b, rng.uniform(-1.0, 1.0)))
        .collect();
    perturb_plant(plant, &moves)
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

    #[test]
    fn spread_on_every_plant() {
        use crate::DriveParams;
        let fopdt = PlantSpec::Fopdt {
            k: 0.125,
            td: 0.004,
            t: 0.06,
        };
        let b = check_spread(
            &fopdt,
            &[
                ("t".into(), Bound::Relative(0.2)),
                ("k".into(), Bound::Absolute(0.01)),
            ],
        )
        .expect("valid");
        assert_eq!(
            b,
            vec![("k", Bound::Absolute(0.01)), ("t", Bound::Relative(0.2))]
        );
        let (p, rel) = perturb_plant(&fopdt, &[("k", b[0].1, 1.0), ("t", b[1].1, -1.0)]).unwrap();
        let PlantSpec::Fopdt { k, td, t } = p else {
            panic!("kind")
        };
        assert!((k - 0.135).abs() < 1e-15 && td == 0.004 && (t - 0.048).abs() < 1e-15);
        assert!((rel[0] - 0.08).abs() < 1e-12 && (rel[1] + 0.2).abs() < 1e-12);
        // nominal: the model becomes coefficients
        let nom = PlantSpec::default();
        let b = check_spread(&nom, &[("bn".into(), Bound::Relative(0.2))]).unwrap();
        let (p, _) = perturb_plant(&nom, &[("bn", b[0].1, 0.5)]).unwrap();
        let PlantSpec::Nominal {
            model: ModelSpec::Coefficients { an, bn, .. },
        } = p
        else {
            panic!("kind")
        };
        let m = smc_core::NominalModel::<f64>::paper();
        assert_eq!(an, m.an);
        assert!((bn / m.bn - 1.1).abs() < 1e-12);
        // drive
        let drive = PlantSpec::Drive {
            params: DriveParams::default(),
        };
        let b = check_spread(&drive, &[("jl".into(), Bound::Relative(0.3))]).unwrap();
        for seed in 0..50 {
            let (p, rel) = draw_plant(&drive, &b, seed).unwrap();
            let PlantSpec::Drive { params } = p else {
                panic!("kind")
            };
            assert!(rel[0].abs() <= 0.3);
            assert!((params.jl / DriveParams::default().jl - 1.0 - rel[0]).abs() < 1e-12);
        }
    }

    #[test]
    fn spread_errors_name_the_parameter() {
        let fopdt = PlantSpec::Fopdt {
            k: 0.125,
            td: 0.004,
            t: 0.06,
        };
        let e = check_spread(&fopdt, &[("an".into(), Bound::Relative(0.2))]).unwrap_err();
        assert!(
            e.to_string()
                .contains("no parameter `an`; its parameters are k, td, t"),
            "{e}"
        );
        for b in [
            Bound::Relative(1.0),
            Bound::Relative(-0.1),
            Bound::Absolute(f64::NAN),
        ] {
            let e = check_spread(&fopdt, &[("td".into(), b)]).unwrap_err();
            assert!(
                matches!(&e, SpreadError::BadBound(n, _) if n == "td"),
                "{e:?}"
            );
            let arg = match b {
                Bound::Relative(_) => "`uncertainty.td`",
                Bound::Absolute(_) => "`uncertainty_abs.td`",
            };
            assert!(e.to_string().starts_with(arg), "{e}");
        }
    }
}
