//! Process reaction curve identification of an FOPDT model from a sampled
//! open-loop step response.
//!
//! # Method: Smith's two-point method
//!
//! With the step of size `du` (V) applied at `t[0]` to a plant at rest at
//! `y[0]`, and `y_inf` the final value:
//!
//! ```text
//! k   = (y_inf - y[0]) / du
//! t28 = first time y reaches y[0] + 0.2835 (y_inf - y[0])
//! t63 = first time y reaches y[0] + 0.6321 (y_inf - y[0])
//! T   = 1.5 (t63 - t28)
//! Td  = t63 - T - t[0]
//! ```
//!
//! For an exact FOPDT the response reaches `1 - e^(-1/3)` (28.35 %) at
//! `Td + T/3` and `1 - e^(-1)` (63.21 %) at `Td + T`; the printed levels
//! 28.3 % and 63.2 % are these values rounded, and the code uses the exact
//! ones ([`LEVEL_28`], [`LEVEL_63`]) so that exact FOPDT data are
//! recovered without bias (with the rounded levels `Td` is biased by
//! `-0.0008 T`, over 1 % of the paper's `Td`). Crossing times
//! are found by linear interpolation between the two samples that bracket
//! the level. The final value is the mean of the samples in the last
//! [`TAIL_FRACTION`] of the record, so the record must be long enough for
//! the response to settle (about five time constants or more). Speeds are
//! in rpm; the returned [`Fopdt`] is in model units (krpm/V, s), and the
//! nominal model follows from [`NominalModel::from_fopdt`] (Eq. 42).

use core::fmt;

use smc_core::{Fopdt, NominalModel, RPM_PER_UNIT};

/// The lower level, `1 - e^(-1/3)`, reached at `Td + T/3`.
pub const LEVEL_28: f64 = 0.283_468_689_426_210_73;
/// The upper level, `1 - e^(-1)`, reached at `Td + T`.
pub const LEVEL_63: f64 = 0.632_120_558_828_557_7;

/// Fraction of the record (at its end) averaged for the final value.
pub const TAIL_FRACTION: f64 = 0.05;

/// Why an identification failed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum IdentError {
    /// Fewer than 8 samples.
    TooShort {
        /// Number of samples given.
        len: usize,
    },
    /// `t` and `y` differ in length.
    LengthMismatch {
        /// Length of `t`.
        t: usize,
        /// Length of `y`.
        y: usize,
    },
    /// A value of the named input is NaN or infinite.
    NonFinite(&'static str),
    /// `t` is not strictly increasing.
    NotMonotonic(&'static str),
    /// The step size `step` is zero.
    ZeroStep(&'static str),
    /// The response does not change (its final value equals `y[0]`).
    NoResponse,
    /// The response never reaches the named level (`"t28"` or `"t63"`).
    LevelNotReached(&'static str),
    /// The fitted parameters are not a valid FOPDT or nominal model (for
    /// example a negative dead time, or a negative gain).
    Model(smc_core::Error),
}

impl fmt::Display for IdentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdentError::TooShort { len } => {
                write!(f, "`t`, `y`: need at least 8 samples, got {len}")
            }
            IdentError::LengthMismatch { t, y } => {
                write!(f, "`t` has {t} samples but `y` has {y}")
            }
            IdentError::NonFinite(p) => write!(f, "`{p}` contains a non-finite value"),
            IdentError::NotMonotonic(p) => write!(f, "`{p}` must be strictly increasing"),
            IdentError::ZeroStep(p) => write!(f, "`{p}` must be non-zero"),
            IdentError::NoResponse => write!(f, "`y`: the response does not change"),
            IdentError::LevelNotReached(l) => write!(f, "`y` never reaches the {l} level"),
            IdentError::Model(e) => write!(f, "identified model rejected: {e}"),
        }
    }
}

impl std::error::Error for IdentError {}

impl From<smc_core::Error> for IdentError {
    fn from(e: smc_core::Error) -> Self {
        IdentError::Model(e)
    }
}

/// Result of an identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Identified {
    /// The FOPDT fit `(k krpm/V, Td s, T s)`.
    pub fopdt: Fopdt<f64>,
    /// Its nominal second-order model (Eq. 42).
    pub model: NominalModel<f64>,
    /// Time of the 28.3 % crossing, s (absolute, on the time axis of `t`).
    pub t28: f64,
    /// Time of the 63.2 % crossing, s.
    pub t63: f64,
    /// Final value used, rpm.
    pub y_final: f64,
}

/// First time `y` crosses `level` (interpolated); `rising` gives the
/// direction. `None` if it never does.
fn crossing(t: &[f64], y: &[f64], level: f64, rising: bool) -> Option<f64> {
    let reached = |v: f64| if rising { v >= level } else { v <= level };
    if reached(y[0]) {
        return Some(t[0]);
    }
    for i in 1..y.len() {
        if reached(y[i]) {
            let (y0, y1) = (y[i - 1], y[i]);
            let a = if y1 != y0 {
                (level - y0) / (y1 - y0)
            } else {
                1.0
            };
            return Some(t[i - 1] + a * (t[i] - t[i - 1]));
        }
    }
    None
}

/// Identifies an FOPDT model from the step response `y` (rpm) sampled at
/// times `t` (s) after a step of `step` V applied at `t[0]`.
pub fn identify_step(t: &[f64], y: &[f64], step: f64) -> Result<Identified, IdentError> {
    if t.len() != y.len() {
        return Err(IdentError::LengthMismatch {
            t: t.len(),
            y: y.len(),
        });
    }
    if t.len() < 8 {
        return Err(IdentError::TooShort { len: t.len() });
    }
    if !step.is_finite() {
        return Err(IdentError::NonFinite("step"));
    }
    if step == 0.0 {
        return Err(IdentError::ZeroStep("step"));
    }
    if t.iter().any(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite("t"));
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(IdentError::NonFinite("y"));
    }
    if t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(IdentError::NotMonotonic("t"));
    }
    let n = y.len();
    let tail = ((n as f64 * TAIL_FRACTION).ceil() as usize).clamp(1, n);
    let y_final = y[n - tail..].iter().sum::<f64>() / tail as f64;
    let y0 = y[0];
    let dy = y_final - y0;
    if dy == 0.0 || !dy.is_finite() {
        return Err(IdentError::NoResponse);
    }
    let rising = dy > 0.0;
    let t28 =
        crossing(t, y, y0 + LEVEL_28 * dy, rising).ok_or(IdentError::LevelNotReached("t28"))?;
    let t63 =
        crossing(t, y, y0 + LEVEL_63 * dy, rising).ok_or(IdentError::LevelNotReached("t63"))?;
    let tau = 1.5 * (t63 - t28);
    let td = t63 - tau - t[0];
    let k = dy / step / RPM_PER_UNIT;
    let fopdt = Fopdt::new(k, td, tau)?;
    let model = NominalModel::from_fopdt(&fopdt)?;
    Ok(Identified {
        fopdt,
        model,
        t28,
        t63,
        y_final,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fopdt_data(f: &Fopdt<f64>, du: f64, h: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (t_end / h) as usize + 1;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
        let y = t
            .iter()
            .map(|&t| {
                if t <= f.td {
                    0.0
                } else {
                    f.k * RPM_PER_UNIT * du * (1.0 - (-(t - f.td) / f.t).exp())
                }
            })
            .collect();
        (t, y)
    }

    #[test]
    fn exact_fopdt_within_one_percent() {
        for f in [
            Fopdt::paper(),
            Fopdt {
                k: 2.0,
                td: 0.05,
                t: 0.3,
            },
            Fopdt {
                k: 0.1,
                td: 0.2,
                t: 1.0,
            },
        ] {
            let (t, y) = fopdt_data(&f, 2.0, 1e-4, f.td + 12.0 * f.t);
            let id = identify_step(&t, &y, 2.0).expect("identifies");
            assert!((id.fopdt.k / f.k - 1.0).abs() < 0.01, "{id:?}");
            assert!((id.fopdt.td / f.td - 1.0).abs() < 0.01, "{id:?}");
            assert!((id.fopdt.t / f.t - 1.0).abs() < 0.01, "{id:?}");
        }
    }

    #[test]
    fn levels_are_exact() {
        assert!((LEVEL_28 - (1.0 - (-1.0f64 / 3.0).exp())).abs() < 1e-15);
        assert!((LEVEL_63 - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn negative_step_and_decreasing_response() {
        let f = Fopdt::paper();
        let (t, y) = fopdt_data(&f, 1.0, 1e-4, 2.0);
        let yneg: Vec<f64> = y.iter().map(|v| -v).collect();
        let id = identify_step(&t, &yneg, -1.0).expect("identifies");
        assert!((id.fopdt.k / f.k - 1.0).abs() < 0.01);
        assert!((id.fopdt.t / f.t - 1.0).abs() < 0.01);
    }

    #[test]
    fn typed_errors_name_the_input() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let y = vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 5.0, 5.0, 5.0, 5.0];
        assert_eq!(
            identify_step(&t[..9], &y, 1.0),
            Err(IdentError::LengthMismatch { t: 9, y: 10 })
        );
        assert_eq!(
            identify_step(&t[..4], &y[..4], 1.0),
            Err(IdentError::TooShort { len: 4 })
        );
        assert_eq!(
            identify_step(&t, &y, 0.0),
            Err(IdentError::ZeroStep("step"))
        );
        assert_eq!(
            identify_step(&t, &y, f64::NAN),
            Err(IdentError::NonFinite("step"))
        );
        let mut tb = t.clone();
        tb[3] = tb[2];
        assert_eq!(
            identify_step(&tb, &y, 1.0),
            Err(IdentError::NotMonotonic("t"))
        );
        let mut yb = y.clone();
        yb[2] = f64::INFINITY;
        assert_eq!(identify_step(&t, &yb, 1.0), Err(IdentError::NonFinite("y")));
        assert_eq!(
            identify_step(&t, &[1.0; 10], 1.0),
            Err(IdentError::NoResponse)
        );
        let e = identify_step(&t, &y, 1.0);
        assert!(e.is_ok(), "{e:?}");
    }
}
