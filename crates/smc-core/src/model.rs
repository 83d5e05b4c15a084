//! The nominal plant model `y'' = -An y' - Bn y + Cn u + D(t)`.
//!
//! Units (the paper gives none; this project's convention, see docs/PAPER.md):
//! input `u` is the armature voltage in volts, output `y` is shaft speed in
//! krpm (one model unit is [`RPM_PER_UNIT`] rpm), time in seconds. Hence
//! `An` is in 1/s, `Bn` in 1/s^2 and `Cn` in krpm/(V s^2).

use crate::error::{Result, check};
use crate::real::Real;

/// rpm per model speed unit: the model's output is in krpm, the public
/// (plant, Python) API speaks rpm.
pub const RPM_PER_UNIT: f64 = 1000.0;

/// A speed in rpm (or rpm/s, rpm/s^2) in model units (krpm, krpm/s,
/// krpm/s^2), in `f32` or `f64`.
///
/// ```
/// assert_eq!(smc_core::rpm_to_units(1500.0_f32), 1.5);
/// assert_eq!(smc_core::units_to_rpm(1.5_f64), 1500.0);
/// ```
#[inline(always)]
pub fn rpm_to_units<T: Real>(rpm: T) -> T {
    rpm / T::c(RPM_PER_UNIT)
}

/// A speed in model units (krpm, krpm/s, krpm/s^2) in rpm (rpm/s,
/// rpm/s^2), in `f32` or `f64`.
#[inline(always)]
pub fn units_to_rpm<T: Real>(units: T) -> T {
    units * T::c(RPM_PER_UNIT)
}

/// A first-order-plus-dead-time model `k e^(-Td s) / (T s + 1)`, as
/// identified from a process reaction curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fopdt<T> {
    /// Steady-state gain `k`, krpm/V.
    pub k: T,
    /// Dead time `Td`, s.
    pub td: T,
    /// Time constant `T`, s.
    pub t: T,
}

impl<T: Real> Fopdt<T> {
    /// Validated FOPDT: `k`, `td`, `t` finite and positive.
    pub fn new(k: T, td: T, t: T) -> Result<Self> {
        Ok(Self {
            k: check::positive("k", k)?,
            td: check::positive("td", td)?,
            t: check::positive("t", t)?,
        })
    }

    /// The paper's identified motor: `k = 0.822`, `Td = 0.009 s`,
    /// `T = 0.1418 s` (Section 5.1).
    pub fn paper() -> Self {
        Self {
            k: T::c(0.822),
            td: T::c(0.009),
            t: T::c(0.1418),
        }
    }
}

/// Nominal second-order model `Cn / (s^2 + An s + Bn)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalModel<T> {
    /// Speed-derivative coefficient `An`, 1/s.
    pub an: T,
    /// Speed coefficient `Bn`, 1/s^2.
    pub bn: T,
    /// Input gain `Cn`, krpm/(V s^2).
    pub cn: T,
}

impl<T: Real> NominalModel<T> {
    /// Validated model: `an`, `bn` finite and non-negative, `cn` positive
    /// (a negative input gain would flip every control law). The body is
    /// [`new_const`](NominalModel::<f32>::new_const).
    pub fn new(an: T, bn: T, cn: T) -> Result<Self> {
        T::nominal_model(an, bn, cn)
    }

    /// The model of an FOPDT fit with the dead time replaced by a lag
    /// (Eq. 42): `k / ((Td s + 1)(T s + 1))`, so
    /// `An = (Td + T)/(Td T)`, `Bn = 1/(Td T)`, `Cn = k/(Td T)`.
    pub fn from_fopdt(f: &Fopdt<T>) -> Result<Self> {
        let f = Fopdt::new(f.k, f.td, f.t)?;
        let p = f.td * f.t;
        Self::new((f.td + f.t) / p, T::one() / p, f.k / p)
    }

    /// The paper's model computed from `(k, Td, T) = (0.822, 0.009, 0.1418)`:
    /// `An = 118.1633`, `Bn = 783.5762`, `Cn = 644.0997`. This is the
    /// default of every scenario.
    pub fn paper() -> Self {
        let f = Fopdt::<f64>::paper();
        let p = f.td * f.t;
        Self {
            an: T::c((f.td + f.t) / p),
            bn: T::c(1.0 / p),
            cn: T::c(f.k / p),
        }
    }

    /// The coefficients exactly as printed in the paper, including its
    /// `An = 118.1663` (docs/PAPER.md, E9; the formula gives 118.1633).
    pub fn paper_printed() -> Self {
        Self {
            an: T::c(118.1663),
            bn: T::c(783.5762),
            cn: T::c(644.0997),
        }
    }

    /// `y''` of the model for speed `y`, its derivative `y_dot`, input `u`
    /// and lumped disturbance `d` (krpm/s^2).
    #[inline(always)]
    pub fn accel(&self, y: T, y_dot: T, u: T, d: T) -> T {
        -self.an * y_dot - self.bn * y + self.cn * u + d
    }

    /// Steady-state gain `Cn / Bn`, krpm/V (`+inf` for `Bn = 0`).
    pub fn dc_gain(&self) -> T {
        self.cn / self.bn
    }

    /// The two poles `(p1, p2)` as `(re1, re2, im)`: for an over-damped
    /// model `im = 0` and `re1 >= re2`; otherwise the pair `re1 +- j im`.
    pub fn poles(&self) -> (T, T, T) {
        let half = self.an / T::c(2.0);
        let disc = half * half - self.bn;
        if disc >= T::zero() {
            let r = disc.sqrt();
            (-half + r, -half - r, T::zero())
        } else {
            (-half, -half, (-disc).sqrt())
        }
    }
}
