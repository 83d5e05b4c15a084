//! What a design is asked for: the sample period, the input limit, the
//! disturbance bound and how fast the error must decay ([`Requirements`],
//! [`Bandwidth`]), and the helpers that turn a plant's uncertainty and an
//! FOPDT into them ([`dmax_from_uncertainty`], [`fopdt_of`]).

use crate::design::Envelope;
#[cfg(doc)]
use crate::design::{Design, Feasibility};
use crate::error::{Result, check};
use crate::model::{Fopdt, NominalModel};
use crate::real::Real;

/// Closed-loop time constants `1/lambda` the power-rate law is given to
/// reach the surface from a reference step: `t_reach = 4 / lambda` (the
/// paper's 50 ms at `lambda = 80`).
pub const REACH_TIME_CONSTANTS: f64 = 4.0;

/// `(1 + x) e^(-x) = 0.02` at `x = 5.8339`: the 2 % settling time of the
/// critically damped error dynamics is `5.8339 / lambda`.
pub const SETTLING_2PCT_LAMBDA: f64 = 5.833_921_701_917_39;

/// How fast the speed error on the sliding surface must decay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bandwidth<T> {
    /// The double pole `lambda` of the error dynamics, rad/s (the
    /// closed-loop time constant is `1/lambda`).
    Lambda(T),
    /// The 2 % settling time of the error on the surface, s:
    /// `lambda = 5.8339 / t_s` ([`SETTLING_2PCT_LAMBDA`]).
    SettlingTime(T),
    /// The fastest `lambda` that every condition of the design's
    /// [`Feasibility`] allows (chosen by [`Design::from_requirements`],
    /// which records the condition that bounded it).
    Fastest,
}

/// What a design for any plant is asked to achieve: the rule
/// [`Design::from_requirements`] applies.
///
/// **Surface gains from the error dynamics.** On the sliding surface
/// (`s = s' = 0`) the error obeys `kd e'' + kp e' + ki e = 0`. The design
/// puts both roots at `-lambda` (critical damping, the fastest decay for
/// the bandwidth without oscillation): `kp = 2 kd lambda`,
/// `ki = kd lambda^2`; with the start on the surface the error of a step
/// from rest is `e0 (1 + lambda t) e^(-lambda t)`, which never crosses
/// zero (with the integral started at zero it would undershoot by
/// `e^-2`, module docs). A constant load then leaves no
/// offset: its error decays as `(1 + lambda t) e^(-lambda t)`, within 2 %
/// after `5.834 / lambda` (the paper's `ki = 2` instead leaves a mode at
/// `ki/kp = 0.05/s`, a 20 s time constant). `kd` (default 0.5, the
/// paper's) only scales `s`. The remaining gains follow the module docs
/// with this `lambda`: `omega_s = ratio lambda`, `beta = omega_s`,
/// `lambda1`, `ks = margin Dmax / Cn`, `Omega`, `k` with
/// `t_reach = 4 / lambda`, first-order SMC and super-twisting on
/// `lc = lambda`, PID by Ziegler-Nichols on the plant's FOPDT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Requirements<T> {
    /// Sample period, s.
    pub dt: T,
    /// Input limit, V.
    pub u_max: T,
    /// Disturbance bound `Dmax`, krpm/s^2 (see [`dmax_from_uncertainty`]).
    pub dmax: T,
    /// Requested error dynamics.
    pub bandwidth: Bandwidth<T>,
    /// Surface gain `kd` (> 0), default 0.5.
    pub kd: T,
    /// `omega_s / lambda`, default 2.
    pub ratio: T,
    /// `ks / (Dmax / Cn)` (> 1), default 1.2.
    pub margin: T,
    /// Power-rate exponent in (0, 1), default 0.5.
    pub alpha: T,
    /// Reference step the reaching time refers to, krpm (default 1).
    pub step: T,
    /// The operating (rated) speed, krpm: the largest step from rest the
    /// design makes within the input limit, and the speed it holds
    /// (default `None`: `step`).
    pub speed: Option<T>,
    /// The relative uncertainty `dmax` was computed from
    /// ([`dmax_from_uncertainty`]); the worst-case command is then taken
    /// over this box (default `None`: `dmax` stands for everything).
    pub uncertainty: Option<RelativeUncertainty<T>>,
    /// With `uncertainty`: the load on top of it, krpm/s^2 (default 0).
    pub load: T,
    /// The plant's true dead time, s (default `None`;
    /// [`Design::from_fopdt`] takes the FOPDT's `Td`).
    pub dead_time: Option<T>,
    /// The counts per revolution of the encoder whose count difference
    /// measures the speed, when the controller reads it without an
    /// observer (default `None`): the design then chooses the `y'`
    /// estimator's time constant for that resolution
    /// ([`Design::estimator_tau`]) and checks its lag (`estimator`).
    pub encoder_cpr: Option<u32>,
}

impl<T: Real> Requirements<T> {
    /// Requirements with the defaults of the other fields.
    pub fn new(dt: T, u_max: T, dmax: T, bandwidth: Bandwidth<T>) -> Self {
        Self {
            dt,
            u_max,
            dmax,
            bandwidth,
            kd: T::c(0.5),
            ratio: T::c(2.0),
            margin: T::c(1.2),
            alpha: T::c(0.5),
            step: T::one(),
            speed: None,
            uncertainty: None,
            load: T::zero(),
            dead_time: None,
            encoder_cpr: None,
        }
    }

    /// The requested `lambda`, rad/s (checked: finite, positive); `None`
    /// for [`Bandwidth::Fastest`].
    pub fn lambda(&self) -> Result<Option<T>> {
        match self.bandwidth {
            Bandwidth::Lambda(l) => check::positive("bandwidth", l).map(Some),
            Bandwidth::SettlingTime(ts) => {
                let ts = check::positive("settling_time", ts)?;
                check::positive("settling_time", T::c(SETTLING_2PCT_LAMBDA) / ts).map(Some)
            }
            Bandwidth::Fastest => Ok(None),
        }
    }

    /// The validated [`Envelope`] of these requirements, with `dead_time`
    /// when the requirements give none (an FOPDT's `Td`). Errors name
    /// `speed`, `uncertainty.an` (`.bn`, `.cn`), `load` or `dead_time`.
    pub fn envelope(&self, dead_time: Option<T>) -> Result<Envelope<T>> {
        let speed = check::positive("speed", self.speed.unwrap_or(self.step).abs())?;
        let uncertainty = match self.uncertainty {
            Some(u) => Some(RelativeUncertainty {
                an: check::non_negative("uncertainty.an", u.an)?,
                bn: check::non_negative("uncertainty.bn", u.bn)?,
                cn: check::non_negative("uncertainty.cn", u.cn)?,
            }),
            None => None,
        };
        let dead_time = match self.dead_time.or(dead_time) {
            Some(td) => Some(check::non_negative("dead_time", td)?),
            None => None,
        };
        if self.encoder_cpr == Some(0) {
            return Err(crate::Error::NotPositive("encoder_cpr"));
        }
        Ok(Envelope {
            speed,
            uncertainty,
            load: check::finite("load", self.load)?.abs(),
            dead_time,
            encoder_cpr: self.encoder_cpr,
        })
    }
}

/// Relative uncertainty of the nominal coefficients: the true `An`, `Bn`,
/// `Cn` lie within `(1 +- an)`, `(1 +- bn)`, `(1 +- cn)` times the nominal
/// ones (e.g. 0.2 for 20 %).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RelativeUncertainty<T> {
    /// Fraction of `An`.
    pub an: T,
    /// Fraction of `Bn`.
    pub bn: T,
    /// Fraction of `Cn`.
    pub cn: T,
}

/// The disturbance bound the design must reject, with the arithmetic of
/// docs/DESIGN.md: at the operating speed `speed` (krpm) the plant needs
/// `u = Bn speed / Cn` (V), so an error `dB` of `Bn` contributes
/// `rel.bn Bn speed`, an error of `Cn` at that voltage
/// `rel.cn Cn u = rel.cn Bn speed`, an error of `An` at the largest
/// acceleration `accel` (krpm/s) `rel.an An accel`, and a load `load`
/// (krpm/s^2, as a lumped disturbance of the model) adds `|load|`:
///
/// `Dmax = rel.an An |accel| + (rel.bn + rel.cn) Bn |speed| + |load|`.
///
/// For the paper (20 % of `Bn` and `Cn` at 1.5 krpm, no load) this is
/// 470.1 krpm/s^2; its 800 also covers the load step of 500.
pub fn dmax_from_uncertainty<T: Real>(
    model: &NominalModel<T>,
    rel: RelativeUncertainty<T>,
    speed: T,
    accel: T,
    load: T,
) -> Result<T> {
    let model = NominalModel::new(model.an, model.bn, model.cn)?;
    let ra = check::non_negative("uncertainty.an", rel.an)?;
    let rb = check::non_negative("uncertainty.bn", rel.bn)?;
    let rc = check::non_negative("uncertainty.cn", rel.cn)?;
    let speed = check::finite("speed", speed)?.abs();
    let accel = check::finite("accel", accel)?.abs();
    let load = check::finite("load", load)?.abs();
    check::finite(
        "dmax",
        ra * model.an * accel + (rb + rc) * model.bn * speed + load,
    )
}

/// The FOPDT equivalent of a nominal model (Eq. 42 read backwards): the
/// model `Cn / ((s + p1)(s + p2))` with real poles `p1 >= p2 > 0` is
/// `k / ((Td s + 1)(T s + 1))` with `T = 1/p2` (the slow pole), `Td = 1/p1`
/// (the fast one, standing for the dead time) and `k = Cn / Bn`. `None`
/// for complex poles or `Bn = 0`.
pub fn fopdt_of<T: Real>(model: &NominalModel<T>) -> Option<Fopdt<T>> {
    let (re1, re2, im) = model.poles();
    if im != T::zero() || re1 >= T::zero() || re2 >= T::zero() {
        return None;
    }
    // re1 >= re2: re1 is the slow pole
    Fopdt::new(model.cn / model.bn, -T::one() / re2, -T::one() / re1).ok()
}
