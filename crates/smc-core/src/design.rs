//! The default gains, from a design procedure rather than by trial.
//!
//! The paper gives the surface gains `kp, ki, kd = 40, 2, 0.5` and nothing
//! else. The remaining parameters follow from the closed-loop dynamics of
//! the sliding variable (docs/PAPER.md), in this order:
//!
//! 1. **Sliding error dynamics.** On `s = s' = 0` the error obeys
//!    `kd e'' + kp e' + ki e = 0`; for the paper's gains its dominant pole
//!    is `lambda = kp / kd = 80` rad/s (the other, `ki / kp`, is slow but
//!    barely excited). Time-scale separation puts the reaching dynamics
//!    `ratio` times faster: `omega_s = ratio * lambda` (default ratio 2,
//!    so 160 rad/s).
//! 2. **Stiffness** of the s-oscillator `s'' = -kd Cn lambda1 s - ...`:
//!    `kd Cn lambda1 = omega_s^2`, so `lambda1 = omega_s^2 / (kd Cn)`.
//! 3. **Robustness**: `ks = margin * Dmax / Cn` (default margin 1.2), which
//!    satisfies `ks > Dmax / Cn` of Eq. 15 (docs/PAPER.md, E8) for the stated
//!    disturbance bound `Dmax` (krpm/s^2).
//! 4. **Boundary layer**: in its linear region `ks tanh(s'/Omega)` is a
//!    damper `kd Cn ks / Omega`; critical damping of Eker's loop at
//!    `omega_s` gives `Omega = kd Cn ks / (2 omega_s)`.
//! 5. **Filter pole**: `beta = omega_s`, so the surface filter is as fast as
//!    the loop it feeds. In the PRRL loop `beta` is also the viscous damping
//!    of `s'` and the weight of the power-rate term (docs/PAPER.md).
//! 6. **Power rate law**: `alpha = 1/2` (the middle of `(0, 1)`, Gao and
//!    Hung's usual choice) and `k` such that the law alone,
//!    `s' = -k |s|^alpha sign(s)`, reaches `s = 0` in `t_reach` from the
//!    `s` of a reference step `dr` with the bumpless start
//!    (`s0 = kp dr / beta`): `k = |s0|^(1-alpha) / ((1-alpha) t_reach)`.
//!    Defaults `dr = 1` krpm, `t_reach = 50 ms`.
//! 7. **First-order SMC and super-twisting** get the same sliding error
//!    dynamics (`lc = lambda`) and robustness: the SMC's switching gain is
//!    `ks` (V) inside a boundary layer `phi = Cn ks / omega_s`, whose linear
//!    gain places the reaching pole at `omega_s`; super-twisting uses
//!    Levant's `k1 = 1.5 sqrt(L)`, `k2 = 1.1 L` with `L = Dmax omega_s`, a
//!    disturbance that may change by `Dmax` within one loop time constant.
//! 8. **Sampling and actuator**: `dt = 100 us` (10 kHz, `omega_s dt = 0.016`)
//!    and `u_max = 12 V`, the rated voltage of the motor.
//!
//! For the paper's plant and `Dmax = 800` krpm/s^2 (20 % uncertainty of
//! `Bn` and `Cn` at 1500 rpm plus a load step, see the scenarios) this
//! gives `beta = 160`, `lambda1 = 79.49`, `ks = 1.490`, `Omega = 1.500`,
//! `alpha = 0.5`, `k = 20.0`.

use crate::controller::second_order::{EquivalentForm, SecondOrderConfig};
use crate::controller::smc::SmcConfig;
use crate::controller::super_twisting::SuperTwistingConfig;
use crate::error::{Result, check};
use crate::model::NominalModel;
use crate::real::Real;

/// What the design starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignSpec<T> {
    /// Nominal model.
    pub model: NominalModel<T>,
    /// Surface gain `kp`.
    pub kp: T,
    /// Surface gain `ki`.
    pub ki: T,
    /// Surface gain `kd` (> 0).
    pub kd: T,
    /// Disturbance bound `Dmax`, krpm/s^2.
    pub dmax: T,
    /// `omega_s / lambda` (> 0), default 2.
    pub ratio: T,
    /// `ks / (Dmax / Cn)` (> 1), default 1.2.
    pub margin: T,
    /// Exponent `alpha` in (0, 1), default 0.5.
    pub alpha: T,
    /// Reference step `dr` the reaching time refers to, krpm, default 1.
    pub step: T,
    /// Reaching time of the power-rate law from that step, s, default 0.05.
    pub t_reach: T,
    /// Sample period, s, default 1e-4.
    pub dt: T,
    /// Input limit, V, default 12.
    pub u_max: T,
}

impl<T: Real> DesignSpec<T> {
    /// The paper's plant and surface gains with `Dmax = 800` krpm/s^2 and
    /// the defaults listed in the module docs.
    pub fn paper() -> Self {
        Self {
            model: NominalModel::paper(),
            kp: T::c(40.0),
            ki: T::c(2.0),
            kd: T::c(0.5),
            dmax: T::c(800.0),
            ratio: T::c(2.0),
            margin: T::c(1.2),
            alpha: T::c(0.5),
            step: T::one(),
            t_reach: T::c(0.05),
            dt: T::c(1e-4),
            u_max: T::c(12.0),
        }
    }
}

/// The designed parameters of every controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design<T> {
    /// The specification it came from.
    pub spec: DesignSpec<T>,
    /// Sliding error bandwidth `lambda = kp / kd`, rad/s.
    pub lambda: T,
    /// Reaching bandwidth `omega_s`, rad/s.
    pub omega_s: T,
    /// Surface filter pole `beta`, 1/s.
    pub beta: T,
    /// `lambda1`, V per unit of `s`.
    pub lambda1: T,
    /// `ks`, V.
    pub ks: T,
    /// `tanh` width `Omega`, units of `s'`.
    pub omega: T,
    /// Power-rate gain `k`.
    pub k: T,
    /// Power-rate exponent `alpha`.
    pub alpha: T,
    /// First-order SMC boundary layer `phi`, units of `s`.
    pub phi: T,
    /// Super-twisting gain `k1`.
    pub k1: T,
    /// Super-twisting gain `k2`.
    pub k2: T,
}

impl<T: Real> Design<T> {
    /// Runs the procedure of the module docs.
    pub fn new(spec: DesignSpec<T>) -> Result<Self> {
        let model = NominalModel::new(spec.model.an, spec.model.bn, spec.model.cn)?;
        let kp = check::positive("kp", spec.kp)?;
        check::non_negative("ki", spec.ki)?;
        let kd = check::positive("kd", spec.kd)?;
        let dmax = check::positive("dmax", spec.dmax)?;
        let ratio = check::positive("ratio", spec.ratio)?;
        let margin = check::positive("margin", spec.margin)?;
        if margin <= T::one() {
            return Err(crate::Error::OutOfRange {
                name: "margin",
                range: "(1, inf)",
            });
        }
        let alpha = check::open_interval("alpha", spec.alpha, T::zero(), T::one(), "(0, 1)")?;
        let step = check::positive("step", spec.step)?;
        let t_reach = check::positive("t_reach", spec.t_reach)?;
        check::positive("dt", spec.dt)?;
        check::positive("u_max", spec.u_max)?;
        let kd_cn = kd * model.cn;
        let lambda = kp / kd;
        let omega_s = ratio * lambda;
        let beta = omega_s;
        let ks = margin * dmax / model.cn;
        let one_minus = T::one() - alpha;
        let s0 = kp * step / beta;
        let l = dmax * omega_s;
        Ok(Self {
            spec,
            lambda,
            omega_s,
            beta,
            lambda1: omega_s * omega_s / kd_cn,
            ks,
            omega: kd_cn * ks / (T::c(2.0) * omega_s),
            k: s0.powf(one_minus) / (one_minus * t_reach),
            alpha,
            phi: model.cn * ks / omega_s,
            k1: T::c(1.5) * l.sqrt(),
            k2: T::c(1.1) * l,
        })
    }

    /// The paper's design ([`DesignSpec::paper`]).
    pub fn paper() -> Self {
        // The paper's specification is valid, so this cannot fail; the
        // fallback keeps the function panic-free all the same.
        Self::new(DesignSpec::paper()).unwrap_or_else(|_| Self::fallback())
    }

    fn fallback() -> Self {
        let spec = DesignSpec::paper();
        let z = T::zero();
        Self {
            spec,
            lambda: z,
            omega_s: z,
            beta: T::one(),
            lambda1: z,
            ks: z,
            omega: T::one(),
            k: T::one(),
            alpha: T::c(0.5),
            phi: T::one(),
            k1: T::one(),
            k2: T::one(),
        }
    }

    /// The second-order configuration (derived equivalent control, bumpless
    /// start) shared by the PRRL and Eker controllers.
    pub fn second_order(&self) -> SecondOrderConfig<T> {
        let s = &self.spec;
        SecondOrderConfig {
            model: s.model,
            kp: s.kp,
            ki: s.ki,
            kd: s.kd,
            beta: self.beta,
            lambda1: self.lambda1,
            ks: self.ks,
            dt: s.dt,
            u_max: s.u_max,
            bumpless: true,
            form: EquivalentForm::Derived,
        }
    }

    /// The first-order SMC configuration (`lc = lambda`).
    pub fn smc(&self) -> SmcConfig<T> {
        SmcConfig {
            model: self.spec.model,
            lc: self.lambda,
            dt: self.spec.dt,
            u_max: self.spec.u_max,
        }
    }

    /// The super-twisting configuration.
    pub fn super_twisting(&self) -> SuperTwistingConfig<T> {
        SuperTwistingConfig {
            model: self.spec.model,
            lc: self.lambda,
            k1: self.k1,
            k2: self.k2,
            dt: self.spec.dt,
            u_max: self.spec.u_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gains::GainReport;

    #[test]
    fn paper_design_numbers() {
        let d = Design::<f64>::paper();
        let kd_cn = 0.5 * NominalModel::<f64>::paper().cn;
        assert_eq!(d.lambda, 80.0);
        assert_eq!(d.omega_s, 160.0);
        assert_eq!(d.beta, 160.0);
        assert!((d.lambda1 - 25600.0 / kd_cn).abs() < 1e-12);
        assert!((d.lambda1 - 79.4907).abs() < 1e-3);
        assert!((d.ks - 1.2 * 800.0 / 644.0997).abs() < 1e-6);
        assert!((d.omega - 1.5).abs() < 1e-3, "{}", d.omega);
        // s0 = 40/160 = 0.25, k = 0.5 / (0.5 * 0.05) = 20
        assert!((d.k - 20.0).abs() < 1e-12);
        assert!((d.phi - 6.0).abs() < 1e-12);
        // the gain conditions hold, with the stated margin on ks
        let r = GainReport::new(d.spec.model.cn, d.spec.kd, d.lambda1, d.ks, d.spec.dmax).unwrap();
        assert!(r.holds());
        assert!((r.ks.value / r.ks.bound - 1.2).abs() < 1e-12);
        // Eker's linearised s-loop is critically damped at omega_s
        let damping = kd_cn * d.ks / d.omega;
        assert!((damping - 2.0 * d.omega_s).abs() < 1e-9);
        assert!((kd_cn * d.lambda1 - d.omega_s * d.omega_s).abs() < 1e-9);
    }

    #[test]
    fn f32_matches_f64() {
        let a = Design::<f64>::paper();
        let b = Design::<f32>::paper();
        for (x, y) in [
            (a.lambda1, b.lambda1),
            (a.ks, b.ks),
            (a.omega, b.omega),
            (a.k, b.k),
        ] {
            assert!((x - f64::from(y)).abs() <= 1e-5 * x.abs());
        }
    }

    #[test]
    fn rejects_bad_spec() {
        let mut s = DesignSpec::<f64>::paper();
        s.margin = 1.0;
        assert_eq!(
            Design::new(s).unwrap_err(),
            crate::Error::OutOfRange {
                name: "margin",
                range: "(1, inf)"
            }
        );
        let mut s = DesignSpec::<f64>::paper();
        s.dmax = 0.0;
        assert_eq!(
            Design::new(s).unwrap_err(),
            crate::Error::NotPositive("dmax")
        );
    }
}
