//! First-order plus dead time plant `k e^(-Td s) / (T s + 1)` with its
//! true transport delay (not the lag approximation of Eq. 42).
//!
//! State: `y`, krpm. Dynamics: `T y'(t) = k u(t - Td) - y(t)`, plus an
//! additive disturbance `d` on `y'` (krpm/s). The input history is held in
//! a ring buffer allocated once at construction, one entry per substep.
//!
//! # Dead times that are not a multiple of the substep
//!
//! Write `Td = (m + phi) h` with `m` a whole number of substeps `h` and
//! `0 <= phi < 1`. During substep `j` (interval `[j h, (j+1) h)`, input
//! `u_j` held) the delayed input is `u_{j-m-1}` for the first `phi h` and
//! `u_{j-m}` for the rest. The substep is split at that instant into two
//! RK4 steps, each of which sees a constant input, so the delay is exact
//! (not rounded to a substep) and the integration keeps its fourth order.
//! Inputs before the start are zero (the plant starts at rest).

use nalgebra::{SVector, Vector1};
use smc_core::{Fopdt, RPM_PER_UNIT};

use super::{Plant, PlantOutput};
use crate::ParamError;
use crate::rk4::{Stage, rk4_step};
use smc_core::error::check;

/// FOPDT plant with an exact transport delay.
#[derive(Debug, Clone, PartialEq)]
pub struct FopdtPlant {
    k: f64,
    tau: f64,
    td: f64,
    h: f64,
    m: usize,
    phi: f64,
    /// `u_{j-m-1} .. u_j`, ring buffer of length `m + 2`.
    history: Vec<f64>,
    write: usize,
    /// The delayed input acting at the end of the last substep, V.
    u_delayed: f64,
}

impl FopdtPlant {
    /// Builds the plant for a fixed substep `h` (s). `fopdt.k` in krpm/V,
    /// `fopdt.td` and `fopdt.t` in s; `td = 0` is allowed (no delay).
    pub fn new(fopdt: &Fopdt<f64>, h: f64) -> Result<Self, ParamError> {
        let k = check::positive("plant.k", fopdt.k)?;
        let td = check::non_negative("plant.td", fopdt.td)?;
        let tau = check::positive("plant.t", fopdt.t)?;
        let h = check::positive("h", h)?;
        let ratio = td / h;
        if ratio > 1e8 {
            return Err(ParamError::OutOfRange {
                name: "plant.td",
                range: "[0, 1e8 substeps]",
            });
        }
        // Snap ratios within rounding of an integer, so that 0.009 / 1e-4
        // is 90 substeps, not 89.999999.
        let nearest = ratio.round();
        let (m, phi) = if (ratio - nearest).abs() < 1e-9 * ratio.max(1.0) {
            (nearest as usize, 0.0)
        } else {
            (ratio.floor() as usize, ratio - ratio.floor())
        };
        Ok(Self {
            k,
            tau,
            td,
            h,
            m,
            phi,
            history: vec![0.0; m + 2],
            write: 0,
            u_delayed: 0.0,
        })
    }

    /// The substep `h` (s) the delay line was built for.
    pub fn substep(&self) -> f64 {
        self.h
    }

    /// The dead time `Td`, s.
    pub fn dead_time(&self) -> f64 {
        self.td
    }

    /// `Td = (m + phi) h`: whole substeps `m` and fraction `phi`.
    pub fn delay_split(&self) -> (usize, f64) {
        (self.m, self.phi)
    }

    #[inline(always)]
    fn rhs(&self, y: f64, u_del: f64, d: f64) -> f64 {
        (self.k * u_del - y) / self.tau + d
    }
}

/// Value at fraction `f` of a substep of a signal sampled at 0, 1/2, 1
/// (quadratic interpolation through the three samples).
#[inline(always)]
fn interp3(d: &[f64; 3], f: f64) -> f64 {
    let l0 = 2.0 * (f - 0.5) * (f - 1.0);
    let l1 = -4.0 * f * (f - 1.0);
    let l2 = 2.0 * f * (f - 0.5);
    l0 * d[0] + l1 * d[1] + l2 * d[2]
}

impl Plant<1> for FopdtPlant {
    const STATE_NAMES: [&'static str; 1] = ["y_krpm"];

    fn initial_state(&self) -> SVector<f64, 1> {
        Vector1::zeros()
    }

    /// The derivative with the delayed input that acted at the end of the
    /// last substep (the argument `u` is the undelayed input and unused).
    #[inline(always)]
    fn derivative(&self, x: &SVector<f64, 1>, _u: f64, d: f64) -> SVector<f64, 1> {
        Vector1::new(self.rhs(x[0], self.u_delayed, d))
    }

    #[inline(always)]
    fn output(&self, x: &SVector<f64, 1>, _u: f64, d: f64) -> PlantOutput {
        PlantOutput {
            y: x[0] * RPM_PER_UNIT,
            y_dot: self.rhs(x[0], self.u_delayed, d) * RPM_PER_UNIT,
        }
    }

    fn advance(&mut self, x: &mut SVector<f64, 1>, u: f64, d: [f64; 3], h: f64) {
        let len = self.history.len();
        self.history[self.write] = u;
        let cur = self.history[(self.write + len - self.m) % len]; // u_{j-m}
        let prev = self.history[(self.write + len - self.m - 1) % len]; // u_{j-m-1}
        self.write = (self.write + 1) % len;
        if self.phi == 0.0 {
            *x = rk4_step(x, h, |s, xs| {
                Vector1::new(self.rhs(xs[0], cur, d[s.index()]))
            });
        } else {
            let h1 = self.phi * h;
            let h2 = h - h1;
            let f1 = self.phi;
            // Piece 1: [0, phi h) with u_{j-m-1}; piece 2: [phi h, h) with u_{j-m}.
            *x = rk4_step(x, h1, |s, xs| {
                Vector1::new(self.rhs(xs[0], prev, interp3(&d, s.fraction() * f1)))
            });
            *x = rk4_step(x, h2, |s: Stage, xs| {
                let f = f1 + s.fraction() * (1.0 - f1);
                Vector1::new(self.rhs(xs[0], cur, interp3(&d, f)))
            });
        }
        self.u_delayed = cur;
    }

    fn reset(&mut self) {
        self.history.iter_mut().for_each(|u| *u = 0.0);
        self.write = 0;
        self.u_delayed = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact FOPDT step response (krpm) to `u0` V at t = 0.
    fn exact(f: &Fopdt<f64>, u0: f64, t: f64) -> f64 {
        if t <= f.td {
            0.0
        } else {
            f.k * u0 * (1.0 - (-(t - f.td) / f.t).exp())
        }
    }

    fn run(f: &Fopdt<f64>, h: f64, t_end: f64) -> Vec<(f64, f64)> {
        let mut p = FopdtPlant::new(f, h).expect("valid");
        let mut x = p.initial_state();
        let n = (t_end / h).round() as usize;
        let mut out = Vec::with_capacity(n);
        for j in 0..n {
            p.advance(&mut x, 1.0, [0.0; 3], h);
            out.push(((j + 1) as f64 * h, x[0]));
        }
        out
    }

    #[test]
    fn delay_multiple_of_substep_is_exact() {
        let f = Fopdt::paper();
        let p = FopdtPlant::new(&f, 1e-4).expect("valid");
        assert_eq!(p.delay_split(), (90, 0.0));
        for (t, y) in run(&f, 1e-4, 0.5) {
            assert!((y - exact(&f, 1.0, t)).abs() < 1e-9, "t {t}");
        }
    }

    #[test]
    fn fractional_delay_is_exact_not_rounded() {
        // Td = 0.00925 s with h = 1e-3: m = 9, phi = 0.25.
        let f = Fopdt {
            k: 0.822,
            td: 0.00925,
            t: 0.1418,
        };
        let p = FopdtPlant::new(&f, 1e-3).expect("valid");
        let (m, phi) = p.delay_split();
        assert_eq!(m, 9);
        assert!((phi - 0.25).abs() < 1e-9);
        for (t, y) in run(&f, 1e-3, 0.5) {
            assert!((y - exact(&f, 1.0, t)).abs() < 1e-8, "t {t}: {y}");
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let e = FopdtPlant::new(
            &Fopdt {
                k: 1.0,
                td: -1.0,
                t: 1.0,
            },
            1e-3,
        )
        .expect_err("neg");
        assert_eq!(e, ParamError::Negative("plant.td"));
        let e = FopdtPlant::new(
            &Fopdt {
                k: 1.0,
                td: 0.0,
                t: 0.0,
            },
            1e-3,
        )
        .expect_err("zero");
        assert_eq!(e, ParamError::NotPositive("plant.t"));
    }
}
