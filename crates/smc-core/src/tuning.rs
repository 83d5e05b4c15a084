//! Ziegler-Nichols PID tuning from a first-order-plus-dead-time model
//! `k e^(-L s) / (T s + 1)` ([`Fopdt`]: `k` = gain, `L` = dead time `td`,
//! `T` = time constant `t`).
//!
//! Two rule sets (Ziegler and Nichols 1942), each for P, PI and PID,
//! returned in the standard form `(Kp, Ti, Td)` of
//! `u = Kp (e + int(e)/Ti + Td e')`:
//!
//! | rule | reaction curve (open-loop step)  | ultimate gain          |
//! |------|----------------------------------|------------------------|
//! | P    | `Kp = T/(k L)`                   | `Kp = 0.5 Ku`          |
//! | PI   | `Kp = 0.9 T/(k L)`, `Ti = L/0.3` | `0.45 Ku`, `Pu/1.2`    |
//! | PID  | `Kp = 1.2 T/(k L)`, `Ti = 2 L`, `Td = L/2` | `0.6 Ku`, `Pu/2`, `Pu/8` |
//!
//! The ultimate point is computed exactly for the FOPDT rather than by an
//! experiment: the phase-crossover frequency `wu` solves
//! `wu L + atan(wu T) = pi`, then `Ku = sqrt(1 + (wu T)^2) / k` and
//! `Pu = 2 pi / wu` (see [`ultimate_point`]).
//!
//! Units: with `k` in krpm/V and times in s, `Kp` and `Ku` are in V/krpm,
//! `Ti`, `Td`, `Pu` in s; the parallel gains are `kp` (V/krpm),
//! `ki = Kp/Ti` (V/(krpm s)), `kd = Kp Td` (V s/krpm).
//!
//! ```
//! use smc_core::Fopdt;
//! use smc_core::tuning::{ZnRule, ultimate_gain, ultimate_point};
//!
//! // The paper's motor: docs/PAPER.md gives Ku = 30.9, Pu = 35.1 ms.
//! let u = ultimate_point(&Fopdt::<f64>::paper()).unwrap();
//! assert!((u.ku - 30.9).abs() < 0.1);
//! assert!((u.pu - 0.0351).abs() < 1e-4);
//! let g = ultimate_gain(&Fopdt::<f32>::paper(), ZnRule::Pid).unwrap();
//! assert!((g.kp - 0.6 * 30.9).abs() < 0.1);
//! let p = g.parallel();
//! assert!((p.ki - g.kp / g.ti.unwrap()).abs() < 1e-3);
//! ```

use crate::controller::pid::PidConfig;
use crate::error::{Error, Result};
use crate::model::Fopdt;
use crate::real::Real;

/// Which controller a Ziegler-Nichols rule is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ZnRule {
    /// Proportional only.
    P,
    /// Proportional + integral.
    Pi,
    /// Proportional + integral + derivative.
    Pid,
}

/// Gains in the standard (ISA) form `u = Kp (e + int(e)/Ti + Td e')`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandardGains<T> {
    /// Proportional gain `Kp`, V/krpm.
    pub kp: T,
    /// Integral time `Ti`, s; `None` when there is no integral action.
    pub ti: Option<T>,
    /// Derivative time `Td`, s; 0 when there is no derivative action.
    pub td: T,
}

/// Gains in the parallel form `u = kp e + ki int(e) + kd e'`, as used by
/// [`PidConfig`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelGains<T> {
    /// Proportional gain `kp`, V/krpm.
    pub kp: T,
    /// Integral gain `ki = Kp / Ti`, V/(krpm s).
    pub ki: T,
    /// Derivative gain `kd = Kp Td`, V s/krpm.
    pub kd: T,
}

impl<T: Real> StandardGains<T> {
    /// The same gains in the parallel form (`ki = 0` without integral
    /// action).
    pub fn parallel(&self) -> ParallelGains<T> {
        let ki = match self.ti {
            Some(ti) if ti > T::zero() => self.kp / ti,
            _ => T::zero(),
        };
        ParallelGains {
            kp: self.kp,
            ki,
            kd: self.kp * self.td,
        }
    }

    /// A [`PidConfig`] with these gains, sample period `dt` (s) and output
    /// limit `u_max` (V), with the default derivative filter and derivative
    /// on the measurement (change them with the `with_` methods). Errors as
    /// [`PidConfig::validate`].
    pub fn pid_config(&self, dt: T, u_max: T) -> Result<PidConfig<T>> {
        let p = self.parallel();
        let cfg = PidConfig::new(p.kp, p.ki, p.kd, dt, u_max);
        cfg.validate()?;
        Ok(cfg)
    }
}

/// The ultimate point of a loop: the proportional gain at which it
/// oscillates, and the oscillation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UltimatePoint<T> {
    /// Ultimate gain `Ku`, V/krpm.
    pub ku: T,
    /// Ultimate period `Pu = 2 pi / wu`, s.
    pub pu: T,
    /// Phase-crossover frequency `wu`, rad/s.
    pub wu: T,
}

fn validated<T: Real>(plant: &Fopdt<T>) -> Result<Fopdt<T>> {
    Fopdt::new(plant.k, plant.td, plant.t)
}

/// Ziegler-Nichols reaction-curve (open-loop step response) rules for the
/// FOPDT `plant` (see the [module table](self)).
///
/// Errors: the plant's parameters are re-validated
/// ([`Error::NonFinite`] / [`Error::NotPositive`] naming `k`, `td`, `t`);
/// [`Error::NonFinite`] naming `kp` if the gain overflows.
///
/// ```
/// use smc_core::Fopdt;
/// use smc_core::tuning::{ZnRule, reaction_curve};
/// // T/(k L) = 0.1418 / (0.822 * 0.009) = 19.1674
/// let g = reaction_curve(&Fopdt::<f64>::paper(), ZnRule::Pid).unwrap();
/// assert!((g.kp - 1.2 * 19.167_07).abs() < 1e-3);
/// assert_eq!(g.ti, Some(2.0 * 0.009));
/// assert!((g.td - 0.0045).abs() < 1e-15);
/// ```
pub fn reaction_curve<T: Real>(plant: &Fopdt<T>, rule: ZnRule) -> Result<StandardGains<T>> {
    let f = validated(plant)?;
    let base = f.t / (f.k * f.td);
    let g = match rule {
        ZnRule::P => StandardGains {
            kp: base,
            ti: None,
            td: T::zero(),
        },
        ZnRule::Pi => StandardGains {
            kp: T::c(0.9) * base,
            ti: Some(f.td / T::c(0.3)),
            td: T::zero(),
        },
        ZnRule::Pid => StandardGains {
            kp: T::c(1.2) * base,
            ti: Some(T::c(2.0) * f.td),
            td: T::c(0.5) * f.td,
        },
    };
    if g.kp.is_finite() {
        Ok(g)
    } else {
        Err(Error::NonFinite("kp"))
    }
}

/// Maximum iterations of the safeguarded Newton solve in
/// [`ultimate_point`]; bisection alone would need about 55 for `f64`.
const MAX_ITER: usize = 100;

/// The exact ultimate point of the FOPDT `plant` under proportional
/// feedback.
///
/// The loop phase `-w L - atan(w T)` falls strictly monotonically from 0,
/// so it crosses `-pi` exactly once. In the scaled variable `x = w L` the
/// crossover solves `g(x) = x + atan(x T/L) - pi = 0`, which is bracketed
/// by `[pi/2, pi]` (`atan` lies in `[0, pi/2)`). The root is found by
/// Newton steps kept inside a shrinking bracket (a bisection step replaces
/// any Newton step that leaves it), at most 100 iterations, without panic.
/// Then `wu = x/L`, `Ku = |G(j wu)|^-1 = sqrt(1 + (wu T)^2) / k`,
/// `Pu = 2 pi / wu`.
///
/// Errors: the plant is re-validated ([`Error::NonFinite`] /
/// [`Error::NotPositive`] naming `k`, `td`, `t`); [`Error::NonFinite`]
/// naming `ku` if the result overflows (an extreme `T/L` or `k`).
pub fn ultimate_point<T: Real>(plant: &Fopdt<T>) -> Result<UltimatePoint<T>> {
    let f = validated(plant)?;
    let pi = T::PI();
    let r = f.t / f.td;
    let g = |x: T| x + (x * r).atan() - pi;
    let (mut lo, mut hi) = (T::FRAC_PI_2(), pi);
    let mut x = T::c(0.75) * pi;
    let tol = T::epsilon() * T::c(4.0);
    for _ in 0..MAX_ITER {
        let gx = g(x);
        if gx == T::zero() {
            break;
        }
        if gx < T::zero() {
            lo = x;
        } else {
            hi = x;
        }
        let xr = x * r;
        let slope = T::one() + r / (T::one() + xr * xr);
        let newton = x - gx / slope;
        let next = if newton > lo && newton < hi && newton.is_finite() {
            newton
        } else {
            T::c(0.5) * (lo + hi)
        };
        let done = (next - x).abs() <= tol * next.abs() || hi - lo <= tol * hi;
        x = next;
        if done {
            break;
        }
    }
    let wu = x / f.td;
    let wt = wu * f.t;
    let ku = (T::one() + wt * wt).sqrt() / f.k;
    let pu = T::TAU() / wu;
    if ku.is_finite() && pu.is_finite() && wu.is_finite() {
        Ok(UltimatePoint { ku, pu, wu })
    } else {
        Err(Error::NonFinite("ku"))
    }
}

impl<T: Real> UltimatePoint<T> {
    /// Ziegler-Nichols ultimate-gain rules for this point (see the
    /// [module table](self)).
    pub fn rule(&self, rule: ZnRule) -> StandardGains<T> {
        match rule {
            ZnRule::P => StandardGains {
                kp: T::c(0.5) * self.ku,
                ti: None,
                td: T::zero(),
            },
            ZnRule::Pi => StandardGains {
                kp: T::c(0.45) * self.ku,
                ti: Some(self.pu / T::c(1.2)),
                td: T::zero(),
            },
            ZnRule::Pid => StandardGains {
                kp: T::c(0.6) * self.ku,
                ti: Some(self.pu / T::c(2.0)),
                td: self.pu / T::c(8.0),
            },
        }
    }
}

/// Ziegler-Nichols ultimate-gain rules for the FOPDT `plant`, with the
/// ultimate point computed by [`ultimate_point`] (errors as there).
pub fn ultimate_gain<T: Real>(plant: &Fopdt<T>, rule: ZnRule) -> Result<StandardGains<T>> {
    Ok(ultimate_point(plant)?.rule(rule))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close<T: Real>(got: T, want: f64, rel: f64) {
        let g = got.to_f64_lossless();
        assert!(
            (g - want).abs() <= rel * want.abs().max(1e-300),
            "got {g}, want {want} (rel {rel})"
        );
    }

    /// The paper's FOPDT: docs/PAPER.md gives Ku = 30.9, Pu = 35.1 ms.
    /// Hand check: r = T/L = 15.7556; x = wL near pi/2 + 1/(r x):
    /// x = 1.6102, wu = 178.9 rad/s, wu T = 25.37, Ku = 25.39/0.822 = 30.89.
    fn paper<T: Real>(tol: f64) {
        let u = ultimate_point(&Fopdt::<T>::paper()).unwrap();
        let (ku, pu, wu) = (
            u.ku.to_f64_lossless(),
            u.pu.to_f64_lossless(),
            u.wu.to_f64_lossless(),
        );
        assert!((ku - 30.9).abs() <= 0.1, "Ku = {ku}");
        assert!((pu - 0.0351).abs() <= 1e-4, "Pu = {pu}");
        // the phase condition holds to rounding
        let (l, t) = (0.009, 0.1418);
        let phase = wu * l + (wu * t).atan();
        assert!((phase - core::f64::consts::PI).abs() < tol, "phase {phase}");
        // |G(j wu)| Ku = 1
        let mag = 0.822 / (1.0 + (wu * t).powi(2)).sqrt();
        assert!((mag * ku - 1.0).abs() < tol * 10.0);
    }

    crate::real::test_in_f32_and_f64! {
        paper_ultimate_point => paper(1e-5, 1e-13);
    }

    /// Against a plain f64 bisection (80 halvings of [pi/2, pi]) over a
    /// wide range of T/L: the bracketed Newton agrees, and never fails.
    #[test]
    fn ultimate_point_matches_bisection() {
        for &(k, td, t) in &[
            (1.0, 1.0, 1e-6),
            (1.0, 1.0, 1.0),
            (2.0, 0.1, 10.0),
            (0.5, 1e-4, 1e3),
            (3.0, 5.0, 0.01),
        ] {
            let r: f64 = t / td;
            let (mut lo, mut hi) = (core::f64::consts::FRAC_PI_2, core::f64::consts::PI);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if m + (m * r).atan() < core::f64::consts::PI {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let wu = 0.5 * (lo + hi) / td;
            let u = ultimate_point(&Fopdt { k, td, t }).unwrap();
            close(u.wu, wu, 1e-12);
            close(u.ku, (1.0 + (wu * t).powi(2)).sqrt() / k, 1e-12);
            let u32 = ultimate_point(&Fopdt {
                k: k as f32,
                td: td as f32,
                t: t as f32,
            })
            .unwrap();
            close(u32.wu, wu, 1e-5);
        }
    }

    /// Limits: T -> 0 (pure dead time) gives x -> pi, wu = pi/L, Ku = 1/k,
    /// Pu = 2L; T/L -> inf gives x -> pi/2, Pu -> 4L.
    #[test]
    fn ultimate_point_limits() {
        let u = ultimate_point(&Fopdt {
            k: 2.0,
            td: 0.5,
            t: 1e-12,
        })
        .unwrap();
        close(u.pu, 1.0, 1e-9);
        close(u.ku, 0.5, 1e-9);
        let u = ultimate_point(&Fopdt {
            k: 2.0,
            td: 0.5,
            t: 1e9,
        })
        .unwrap();
        close(u.pu, 2.0, 1e-6);
    }

    /// Asserts the P, PI and PID gains `gains` gives against `(kp, ti,
    /// td)`: `kp` of each, `ti` of PI and PID (none for P), `td` of PID
    /// (zero for the others); returns the three.
    fn assert_rule_table<T: Real>(
        gains: impl Fn(ZnRule) -> StandardGains<T>,
        (kp, ti, td): ([f64; 3], [f64; 2], f64),
        rel: f64,
    ) -> [StandardGains<T>; 3] {
        let [p, pi, pid] = [ZnRule::P, ZnRule::Pi, ZnRule::Pid].map(gains);
        close(p.kp, kp[0], rel);
        assert_eq!((p.ti, p.td), (None, T::zero()));
        close(pi.kp, kp[1], rel);
        close(pi.ti.unwrap(), ti[0], rel);
        assert_eq!(pi.td, T::zero());
        close(pid.kp, kp[2], rel);
        close(pid.ti.unwrap(), ti[1], rel);
        close(pid.td, td, rel);
        [p, pi, pid]
    }

    fn rules_ultimate<T: Real>(rel: f64) {
        let u = UltimatePoint {
            ku: T::c(30.0),
            pu: T::c(0.04),
            wu: T::c(157.0),
        };
        let want = ([15.0, 13.5, 18.0], [0.04 / 1.2, 0.02], 0.005);
        let [p, pi, pid] = assert_rule_table(|rule| u.rule(rule), want, rel);
        // parallel: ki = 18 / 0.02 = 900, kd = 18 * 0.005 = 0.09
        let g = pid.parallel();
        close(g.kp, 18.0, rel);
        close(g.ki, 900.0, rel);
        close(g.kd, 0.09, rel);
        let g = pi.parallel();
        close(g.ki, 13.5 * 1.2 / 0.04, rel);
        assert_eq!(g.kd, T::zero());
        let g = p.parallel();
        assert_eq!((g.ki, g.kd), (T::zero(), T::zero()));
    }

    /// k = 2, L = 0.5, T = 4: T/(k L) = 4.
    fn rules_reaction<T: Real>(rel: f64) {
        let f = Fopdt {
            k: T::c(2.0),
            td: T::c(0.5),
            t: T::c(4.0),
        };
        let want = ([4.0, 3.6, 4.8], [0.5 / 0.3, 1.0], 0.25);
        let [_, _, pid] = assert_rule_table(|rule| reaction_curve(&f, rule).unwrap(), want, rel);
        let g = pid.parallel();
        close(g.ki, 4.8, rel);
        close(g.kd, 1.2, rel);
    }

    #[test]
    fn rule_tables() {
        rules_ultimate::<f32>(1e-6);
        rules_ultimate::<f64>(1e-14);
        rules_reaction::<f32>(1e-6);
        rules_reaction::<f64>(1e-14);
    }

    #[test]
    fn paper_pid_config() {
        let g = ultimate_gain(&Fopdt::<f64>::paper(), ZnRule::Pid).unwrap();
        let cfg = g.pid_config(1e-4, 12.0).unwrap();
        close(cfg.kp, 0.6 * 30.89, 3e-3);
        close(cfg.td(), g.td, 1e-12);
        // Td = Pu/8 = 4.39 ms, Tf = Td/10
        close(cfg.tf(), 0.0351 / 80.0, 3e-3);
        assert_eq!(g.pid_config(0.0, 12.0), Err(Error::NotPositive("dt")));
        assert_eq!(g.pid_config(1e-4, f64::NAN), Err(Error::NonFinite("u_max")));
    }

    #[test]
    fn invalid_plant() {
        let bad = [
            (
                Fopdt {
                    k: 0.0,
                    td: 0.1,
                    t: 1.0,
                },
                Error::NotPositive("k"),
            ),
            (
                Fopdt {
                    k: 1.0,
                    td: f64::NAN,
                    t: 1.0,
                },
                Error::NonFinite("td"),
            ),
            (
                Fopdt {
                    k: 1.0,
                    td: 0.1,
                    t: -1.0,
                },
                Error::NotPositive("t"),
            ),
        ];
        for (f, err) in bad {
            assert_eq!(ultimate_point(&f), Err(err));
            assert_eq!(ultimate_gain(&f, ZnRule::Pi), Err(err));
            assert_eq!(reaction_curve(&f, ZnRule::Pid), Err(err));
        }
        let tiny = Fopdt {
            k: 1e-30_f32,
            td: 1e-30,
            t: 1e30,
        };
        assert_eq!(
            reaction_curve(&tiny, ZnRule::P),
            Err(Error::NonFinite("kp"))
        );
        assert_eq!(ultimate_point(&tiny), Err(Error::NonFinite("ku")));
    }

    /// The paper's FOPDT with its true dead time, simulated at `dt` (plant
    /// by Euler at the same step, dead time as a ring buffer of whole
    /// samples) in closed loop with `ctl`, which maps the speed `y` to the
    /// command. Returns the peak of `y` and the largest `|y - ss|` over the
    /// last quarter of the run.
    fn closed_loop(dt: f64, seconds: f64, mut ctl: impl FnMut(f64) -> f64, ss: f64) -> (f64, f64) {
        let f = Fopdt::<f64>::paper();
        const DELAY: usize = 900; // 9 ms at dt = 10 us
        let delay = (f.td / dt).round() as usize;
        assert_eq!(delay, DELAY);
        let mut buf = [0.0_f64; DELAY];
        let (mut y, mut peak, mut late) = (0.0_f64, 0.0_f64, 0.0_f64);
        let steps = (seconds / dt) as usize;
        for k in 0..steps {
            let u_delayed = buf[k % DELAY];
            buf[k % DELAY] = ctl(y);
            y += dt * (f.k * u_delayed - y) / f.t;
            peak = peak.max(y);
            if k > steps * 3 / 4 {
                late = late.max((y - ss).abs());
            }
        }
        (peak, late)
    }

    /// Proportional feedback at 0.97 Ku decays, at 1.03 Ku grows: the
    /// computed ultimate gain is the stability limit of the delayed loop.
    #[test]
    fn ultimate_gain_is_the_stability_limit() {
        let f = Fopdt::<f64>::paper();
        let u = ultimate_point(&f).unwrap();
        let late = |scale: f64| {
            let kp = scale * u.ku;
            let ss = kp * f.k / (1.0 + kp * f.k);
            closed_loop(1e-5, 1.0, |y| kp * (1.0 - y), ss).1
        };
        assert!(late(0.97) < 0.3, "{}", late(0.97));
        assert!(late(1.03) > 3.0, "{}", late(1.03));
    }

    /// The ZN ultimate-gain PID (N = 10, derivative on the measurement) on
    /// the FOPDT with its true dead time, unit step: about 65 % overshoot
    /// (65.8 % at dt = 10 us; 63-70 % over N = 5..1000 and either
    /// derivative placement). docs/PAPER.md quotes 50-65 % and the paper 57.8 %.
    #[test]
    fn zn_pid_overshoot_on_true_dead_time() {
        use crate::controller::pid::Pid;
        use crate::{Controller, Measurement, Reference};
        let g = ultimate_gain(&Fopdt::<f64>::paper(), ZnRule::Pid).unwrap();
        let mut pid = Pid::new(g.pid_config(1e-5, 1e6).unwrap()).unwrap();
        let r = Reference::constant(1.0);
        let (peak, late) = closed_loop(1e-5, 1.0, |y| pid.step(&r, &Measurement::speed(y)).u, 1.0);
        assert!((peak - 1.658).abs() < 0.01, "overshoot {}", peak - 1.0);
        assert!(late < 0.01, "not settled: {late}");
    }
}
