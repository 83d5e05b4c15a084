//! The nominal second-order plant of the paper (Eq. 1-4, 31), with
//! parameter deviations and an additive disturbance.
//!
//! ```text
//! y'' = -(An + dA) y' - (Bn + dB) y + (Cn + dC) u + D(t)
//! ```
//!
//! `y` is the speed in krpm (model units), `u` the armature voltage in V,
//! `D` in krpm/s^2. Following erratum E13 (docs/PAPER.md), `dA` multiplies the speed
//! derivative and `dB` the speed (Eq. 3; Eq. 33 prints them swapped).

use nalgebra::{SVector, Vector2};
use serde::{Deserialize, Serialize};
use smc_core::{NominalModel, RPM_PER_UNIT};

use super::{Plant, PlantOutput};
use crate::ParamError;

/// Deviations of the true plant from the nominal model (docs/PAPER.md, E13).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Deviations {
    /// `dA`, added to `An`, 1/s (multiplies `y'`).
    pub da: f64,
    /// `dB`, added to `Bn`, 1/s^2 (multiplies `y`).
    pub db: f64,
    /// `dC`, added to `Cn`, krpm/(V s^2) (multiplies `u`).
    pub dc: f64,
}

impl Deviations {
    /// Checks that every deviation is finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_fields!("uncertainty", self; finite da, finite db, finite dc);
        Ok(())
    }
}

/// The nominal model with deviations: the true plant the controller sees.
///
/// Equality compares the three coefficients (not the cached RK4 map).
#[derive(Debug, Clone, Copy)]
pub struct NominalPlant {
    /// `An + dA`, 1/s.
    a: f64,
    /// `Bn + dB`, 1/s^2.
    b: f64,
    /// `Cn + dC`, krpm/(V s^2).
    c: f64,
    /// The RK4 substep as a linear map, for the last substep length.
    map: Rk4Map,
}

impl PartialEq for NominalPlant {
    fn eq(&self, o: &Self) -> bool {
        (self.a, self.b, self.c) == (o.a, o.b, o.c)
    }
}

/// One classical RK4 substep of the nominal plant
/// `y'' = -a y' - b y + c u + D`, i.e. `x' = A x + B u + E D` with
/// `x = (y, y')`, `A = [[0, 1], [-b, -a]]`, `B = (0, c)`, `E = (0, 1)`, as
/// the linear map it is.
///
/// On a linear time-invariant plant with the input held over the substep
/// and the disturbance sampled at `t`, `t + h/2`, `t + h` (as
/// [`Plant::advance`] does), the four stages of RK4 compose, with
/// `M = h A`, to
///
/// ```text
/// x+ = P x + Q u + D0 D(t) + Dm D(t + h/2) + D1 D(t + h)
/// P  = I + M + M^2/2 + M^3/6 + M^4/24        (Taylor's polynomial of e^M)
/// Q  = h (I + M/2 + M^2/6 + M^3/24) B
/// D0 = h/6 (I + M + M^2/2 + M^3/4) E,  Dm = h/6 (4 I + 2 M + M^2/2) E,  D1 = h/6 E
/// ```
///
/// exactly (expand the stages; tests/rk4_nominal.rs checks it against the
/// stage-by-stage [`crate::rk4::rk4_step`] to 1e-15). The same step in 6
/// multiplications and 4 additions, with a chain of 2 dependent operations
/// instead of 13: the loop of a closed-loop run is bound by that chain (the
/// controller's step, then the plant's), so this is most of what a run of
/// the nominal plant costs less than the stages (BENCHMARKS.md, "RK4 map"). It rounds
/// differently from the stages (about 1e-16 relative per substep).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Map {
    /// The substep `h` (s) the map is for (NaN: none yet).
    pub h: f64,
    /// `P`, by rows.
    pub p: [[f64; 2]; 2],
    /// `Q`.
    pub q: [f64; 2],
    /// `D0`, `Dm`, `D1`: the disturbance at `t`, `t + h/2`, `t + h`.
    pub d: [[f64; 2]; 3],
}

impl Rk4Map {
    /// No map (its `h` is NaN, so that any substep recomputes it).
    pub const NONE: Self = Self {
        h: f64::NAN,
        p: [[0.0; 2]; 2],
        q: [0.0; 2],
        d: [[0.0; 2]; 3],
    };

    /// The map of a substep `h` (s) of the plant with coefficients
    /// `(a, b, c)` = `(An + dA, Bn + dB, Cn + dC)`.
    pub fn new(a: f64, b: f64, c: f64, h: f64) -> Self {
        type M2 = [[f64; 2]; 2];
        let mul = |x: &M2, y: &M2| -> M2 {
            core::array::from_fn(|i| {
                core::array::from_fn(|k| x[i][0] * y[0][k] + x[i][1] * y[1][k])
            })
        };
        let m: M2 = [[0.0, h], [-b * h, -a * h]];
        let m2 = mul(&m, &m);
        let m3 = mul(&m2, &m);
        let m4 = mul(&m3, &m);
        let id = |i: usize, k: usize| if i == k { 1.0 } else { 0.0 };
        let p = core::array::from_fn(|i| {
            core::array::from_fn(|k| {
                id(i, k) + m[i][k] + m2[i][k] / 2.0 + m3[i][k] / 6.0 + m4[i][k] / 24.0
            })
        });
        // the second columns (B = c E, E = (0, 1))
        let s = |i: usize| id(i, 1) + m[i][1] / 2.0 + m2[i][1] / 6.0 + m3[i][1] / 24.0;
        let r1 = |i: usize| id(i, 1) + m[i][1] + m2[i][1] / 2.0 + m3[i][1] / 4.0;
        let r2 = |i: usize| 4.0 * id(i, 1) + 2.0 * m[i][1] + m2[i][1] / 2.0;
        let h6 = h / 6.0;
        Self {
            h,
            p,
            q: [h * c * s(0), h * c * s(1)],
            d: [
                [h6 * r1(0), h6 * r1(1)],
                [h6 * r2(0), h6 * r2(1)],
                [0.0, h6],
            ],
        }
    }

    /// `x+` from `x` with the input `u` held and the disturbance `d` at
    /// `t`, `t + h/2`, `t + h` (its terms skipped when all three are 0).
    #[inline(always)]
    pub fn apply(&self, x: [f64; 2], u: f64, d: [f64; 3]) -> [f64; 2] {
        let p = &self.p;
        let mut x0 = (p[0][0] * x[0] + p[0][1] * x[1]) + self.q[0] * u;
        let mut x1 = (p[1][0] * x[0] + p[1][1] * x[1]) + self.q[1] * u;
        if d != [0.0; 3] {
            let e = &self.d;
            x0 += (e[0][0] * d[0] + e[1][0] * d[1]) + e[2][0] * d[2];
            x1 += (e[0][1] * d[0] + e[1][1] * d[1]) + e[2][1] * d[2];
        }
        [x0, x1]
    }
}

impl NominalPlant {
    /// The plant `model` exactly (no deviation).
    pub fn new(model: &NominalModel<f64>) -> Self {
        Self {
            a: model.an,
            b: model.bn,
            c: model.cn,
            map: Rk4Map::NONE,
        }
    }

    /// The plant `model` perturbed by `dev`. The perturbed input gain
    /// `Cn + dC` must stay positive and `An + dA`, `Bn + dB` non-negative.
    pub fn with_deviations(
        model: &NominalModel<f64>,
        dev: &Deviations,
    ) -> Result<Self, ParamError> {
        dev.validate()?;
        let a = model.an + dev.da;
        let b = model.bn + dev.db;
        let c = model.cn + dev.dc;
        if a < 0.0 {
            return Err(ParamError::Inconsistent {
                name: "uncertainty.da",
                why: "An + dA < 0",
            });
        }
        if b < 0.0 {
            return Err(ParamError::Inconsistent {
                name: "uncertainty.db",
                why: "Bn + dB < 0",
            });
        }
        if c <= 0.0 {
            return Err(ParamError::Inconsistent {
                name: "uncertainty.dc",
                why: "Cn + dC <= 0",
            });
        }
        Ok(Self {
            a,
            b,
            c,
            map: Rk4Map::NONE,
        })
    }

    /// The effective coefficients `(An + dA, Bn + dB, Cn + dC)`.
    pub fn coefficients(&self) -> (f64, f64, f64) {
        (self.a, self.b, self.c)
    }

    /// Closed-form speed (krpm) at time `t >= 0` (s) after a step of
    /// `u0` V at `t = 0` from rest with `D = 0`, for distinct real poles.
    /// Returns `None` for repeated or complex poles or `Bn + dB = 0`.
    pub fn step_response(&self, u0: f64, t: f64) -> Option<f64> {
        let disc = 0.25 * self.a * self.a - self.b;
        if disc <= 0.0 || self.b <= 0.0 {
            return None;
        }
        let r = disc.sqrt();
        let p1 = -0.5 * self.a + r; // slow pole
        let p2 = -0.5 * self.a - r; // fast pole
        let y_inf = self.c * u0 / self.b;
        // y = y_inf (1 + (p2 e^{p1 t} - p1 e^{p2 t}) / (p1 - p2))
        Some(y_inf * (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2)))
    }
}

impl Plant<2> for NominalPlant {
    const STATE_NAMES: [&'static str; 2] = ["y_krpm", "y_dot_krpm_s"];

    #[inline(always)]
    fn initial_state(&self) -> SVector<f64, 2> {
        Vector2::zeros()
    }

    #[inline(always)]
    fn derivative(&self, x: &SVector<f64, 2>, u: f64, d: f64) -> SVector<f64, 2> {
        Vector2::new(x[1], -self.a * x[1] - self.b * x[0] + self.c * u + d)
    }

    #[inline(always)]
    fn output(&self, x: &SVector<f64, 2>, _u: f64, _d: f64) -> PlantOutput {
        PlantOutput {
            y: x[0] * RPM_PER_UNIT,
            y_dot: x[1] * RPM_PER_UNIT,
        }
    }

    /// One RK4 substep as its linear map ([`Rk4Map`]), computed for the
    /// first substep and again whenever `h` changes.
    #[inline(always)]
    fn advance(&mut self, x: &mut SVector<f64, 2>, u: f64, d: [f64; 3], h: f64) {
        if self.map.h != h {
            self.map = Rk4Map::new(self.a, self.b, self.c, h);
        }
        let [x0, x1] = self.map.apply([x[0], x[1]], u, d);
        *x = Vector2::new(x0, x1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's plant with the deviations `da`, `db`, `dc`.
    fn deviated(da: f64, db: f64, dc: f64) -> Result<NominalPlant, ParamError> {
        NominalPlant::with_deviations(&NominalModel::paper(), &Deviations { da, db, dc })
    }

    #[test]
    fn deviations_enter_as_in_eq3() {
        let m = NominalModel::<f64>::paper();
        let p = deviated(1.0, 2.0, 3.0).expect("valid");
        let x = Vector2::new(0.5, 10.0);
        let dx = p.derivative(&x, 1.0, 4.0);
        let expect = -(m.an + 1.0) * 10.0 - (m.bn + 2.0) * 0.5 + (m.cn + 3.0) + 4.0;
        assert!((dx[1] - expect).abs() < 1e-12);
        assert_eq!(dx[0], 10.0);
    }

    #[test]
    fn bad_deviation_named() {
        let e = deviated(0.0, 0.0, -1e4).expect_err("Cn + dC < 0");
        assert_eq!(e.name(), "uncertainty.dc");
        let e = deviated(f64::NAN, 0.0, 0.0).expect_err("nan");
        assert_eq!(e, ParamError::NonFinite("uncertainty.da"));
    }
}
