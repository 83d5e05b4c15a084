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
//!
//! **Another motor.** [`Design::from_requirements`] and
//! [`Design::from_fopdt`] run the same steps for any plant from
//! [`Requirements`] (sample period, input limit, `Dmax`, a bandwidth or a
//! settling time), with the surface gains from the requested error
//! dynamics instead of the paper's (see [`Requirements`] for the rule);
//! [`dmax_from_uncertainty`] computes `Dmax` from relative parameter
//! errors, the operating speed and a load; [`Design::report`] evaluates
//! the gain conditions and `Display` prints every gain as a table.
//! [`Design::paper`] stays the paper's preset, bit for bit.
//!
//! **Feasibility.** [`Design::feasibility`] evaluates every condition a
//! design must meet to be driven ([`feasibility`]: the gain conditions,
//! the uncertainty's sign, the operating speed and the designed step's
//! worst-case command against the input limit, the sample period and the
//! loop's delay), each a value against a bound. Given
//! [`Bandwidth::Fastest`], [`Design::from_requirements`] chooses the
//! fastest error bandwidth that every condition allows and says which
//! condition bounded it ([`Design::bandwidth_bound`]).
//!
//! **No overshoot.** The 2-SMC controllers of a design from requirements
//! start on the surface ([`SecondOrderConfig::on_surface`]): the error
//! integral is set so that `s = s' = 0` at the first sample, and a step
//! from rest then follows the critically damped error
//! `e0 (1 + lambda t) e^(-lambda t)`, which never crosses zero.

mod display;
pub mod feasibility;
mod requirements;

use crate::controller::pid::{DerivativeOn, Pid, PidConfig};
use crate::controller::second_order::{EquivalentForm, SecondOrderConfig};
use crate::controller::smc::SmcConfig;
use crate::controller::super_twisting::SuperTwistingConfig;
use crate::controller::{Eker2Smc, Prrl2Smc, Smc, SuperTwisting};
use crate::error::{Error, Result, check};
use crate::gains::GainReport;
use crate::model::{Fopdt, NominalModel};
use crate::real::Real;
use crate::switching::{Saturation, Tanh};
use crate::tuning::{ParallelGains, ZnRule, ultimate_gain};
pub use feasibility::{Check, Envelope, Feasibility};
pub use requirements::{
    Bandwidth, REACH_TIME_CONSTANTS, RelativeUncertainty, Requirements, SETTLING_2PCT_LAMBDA,
    dmax_from_uncertainty, fopdt_of,
};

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
    /// The 2-SMC controllers start on the surface
    /// ([`SecondOrderConfig::on_surface`]): `false` for the paper's
    /// preset, `true` for a design from [`Requirements`].
    pub on_surface: bool,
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
            on_surface: false,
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
    /// PID baseline: Ziegler-Nichols ultimate-gain rules on the FOPDT of
    /// the plant (parallel gains V/krpm, V/(krpm s), V s/krpm); `None`
    /// when the model has no FOPDT equivalent (complex poles or `Bn = 0`,
    /// see [`fopdt_of`]).
    pub pid: Option<ParallelGains<T>>,
    /// The FOPDT the PID was tuned on.
    pub fopdt: Option<Fopdt<T>>,
    /// What a design from requirements must hold beyond its gains
    /// ([`Feasibility`]); `None` for a design from a [`DesignSpec`] (the
    /// paper's preset).
    pub envelope: Option<Envelope<T>>,
    /// The condition that bounded the bandwidth when it was chosen
    /// ([`Bandwidth::Fastest`]): its name (`"command"`, `"delay"`,
    /// `"sampling"`, ...), or `None` when the bandwidth was given.
    pub bandwidth_bound: Option<&'static str>,
}

impl<T: Real> Design<T> {
    /// Runs the procedure of the module docs, with the sliding error
    /// bandwidth `lambda = kp / kd` (the paper's rule). The PID baseline is
    /// tuned on the FOPDT equivalent of the model ([`fopdt_of`]).
    pub fn new(spec: DesignSpec<T>) -> Result<Self> {
        let kp = check::positive("kp", spec.kp)?;
        let kd = check::positive("kd", spec.kd)?;
        let fopdt = fopdt_of(&spec.model);
        Self::with_lambda(spec, kp / kd, fopdt, None)
    }

    /// The procedure with a given sliding error bandwidth `lambda` (rad/s)
    /// and the FOPDT the PID baseline is tuned on (`None`: no PID).
    fn with_lambda(
        spec: DesignSpec<T>,
        lambda: T,
        fopdt: Option<Fopdt<T>>,
        envelope: Option<Envelope<T>>,
    ) -> Result<Self> {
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
        let lambda = check::positive("lambda", lambda)?;
        let kd_cn = kd * model.cn;
        let omega_s = ratio * lambda;
        let beta = omega_s;
        let ks = margin * dmax / model.cn;
        let one_minus = T::one() - alpha;
        let s0 = kp * step / beta;
        let l = dmax * omega_s;
        // A PID that the rules cannot tune does not block the SMC design.
        let pid = fopdt
            .and_then(|f| ultimate_gain(&f, ZnRule::Pid).ok())
            .map(|g| g.parallel());
        let d = Self {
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
            pid,
            fopdt,
            envelope,
            bandwidth_bound: None,
        };
        for (name, v) in [
            ("lambda1", d.lambda1),
            ("ks", d.ks),
            ("omega", d.omega),
            ("k", d.k),
            ("phi", d.phi),
            ("k1", d.k1),
            ("k2", d.k2),
        ] {
            check::positive(name, v)?;
        }
        Ok(d)
    }

    /// The design for any plant from [`Requirements`]: the surface gains
    /// from the requested error dynamics (the rule of [`Requirements`]),
    /// then the procedure of the module docs with `lambda` the requested
    /// bandwidth, or with [`Bandwidth::Fastest`] the fastest that every
    /// condition of [`Design::feasibility`] allows (found by bisection in
    /// `log lambda` below the sampling limit; the design records the
    /// condition that bounded it in [`Design::bandwidth_bound`]). When no
    /// bandwidth meets every condition (a speed out of reach, a command
    /// beyond the limit even at steady state, an uncertainty that may flip
    /// the gain's sign) the design is the fastest at which the sample
    /// period and the delay hold and the step's worst-case command is no
    /// larger than at the slowest bandwidth (its steady state); it does not
    /// hold, and `bandwidth_bound` names the first condition that fails. `fopdt` (when the model came from
    /// one) is what the PID baseline is tuned on, and its `Td` is the
    /// plant's dead time unless `req.dead_time` says otherwise; without it
    /// the model's FOPDT equivalent ([`fopdt_of`]) is used for the PID and
    /// the model is taken for the plant (no dead time of its own).
    pub fn from_requirements(
        model: NominalModel<T>,
        fopdt: Option<Fopdt<T>>,
        req: &Requirements<T>,
    ) -> Result<Self> {
        let model = NominalModel::new(model.an, model.bn, model.cn)?;
        let requested = req.lambda()?;
        let kd = check::positive("kd", req.kd)?;
        let given = match fopdt {
            Some(f) => Some(Fopdt::new(f.k, f.td, f.t)?),
            None => None,
        };
        let fopdt = given.or_else(|| fopdt_of(&model));
        let envelope = req.envelope(given.map(|f| f.td))?;
        let dmax = check::positive("dmax", req.dmax)?;
        let dt = check::positive("dt", req.dt)?;
        let u_max = check::positive("u_max", req.u_max)?;
        let at = |lambda: T| -> Result<Self> {
            let spec = DesignSpec {
                model,
                kp: T::c(2.0) * kd * lambda,
                ki: kd * lambda * lambda,
                kd,
                dmax,
                ratio: req.ratio,
                margin: req.margin,
                alpha: req.alpha,
                step: req.step,
                t_reach: T::c(REACH_TIME_CONSTANTS) / lambda,
                dt,
                u_max,
                on_surface: true,
            };
            Self::with_lambda(spec, lambda, fopdt, Some(envelope))
        };
        match requested {
            Some(lambda) => at(lambda),
            None => {
                let ratio = check::positive("ratio", req.ratio)?;
                Self::fastest(at, ratio, dt)
            }
        }
    }

    /// [`Bandwidth::Fastest`]: the largest `lambda` at which `at(lambda)`
    /// holds, below the sampling limit `max(lambda, omega_s) dt = 0.125`.
    fn fastest(at: impl Fn(T) -> Result<Self>, ratio: T, dt: T) -> Result<Self> {
        let top = T::c(feasibility::SAMPLING_LIMIT) / (ratio.max(T::one()) * dt);
        // from 1e-6 of the top, but with omega_s > 1 rad/s: below, the
        // gain condition lambda1 > 1/(Cn kd) (omega_s^2 > 1) fails
        let bottom = (top * T::c(1e-6))
            .max(T::c(2.0) / ratio)
            .min(T::c(0.5) * top);
        let all = |d: &Self| d.holds();
        let command = |d: &Self| {
            d.feasibility()
                .ok()
                .and_then(|f| f.command)
                .map(|c| (c.value, c.bound))
        };
        let floor = at(bottom)?;
        // Without a bandwidth that meets every condition: the fastest at
        // which the sampling and the delay hold and the bandwidth adds no
        // command beyond the floor's (its steady state, when that alone
        // exceeds the limit).
        let worst = command(&floor).map(|(v, b)| v.max(b));
        let timing = |d: &Self| {
            d.feasibility().is_ok_and(|f| {
                f.sampling.holds()
                    && f.delay.holds()
                    && match (f.command, worst) {
                        (Some(c), Some(w)) => c.value <= w,
                        _ => true,
                    }
            })
        };
        let (fits, why): (&dyn Fn(&Self) -> bool, _) = if all(&floor) {
            (&all, None)
        } else {
            let why = floor
                .feasibility()
                .ok()
                .and_then(|f| f.first_failure())
                .map(|c| c.name);
            (&timing, why)
        };
        let (mut lo, mut hi) = (bottom, top);
        for _ in 0..64 {
            let mid = (lo * hi).sqrt();
            if !(mid > lo && mid < hi) {
                break;
            }
            match at(mid) {
                Ok(d) if fits(&d) => lo = mid,
                _ => hi = mid,
            }
        }
        let mut d = at(lo)?;
        d.bandwidth_bound = why.or_else(|| {
            at(hi)
                .ok()
                .and_then(|d| d.feasibility().ok())
                .and_then(|f| f.first_failure())
                .map(|c| c.name)
                .or(Some("sampling"))
        });
        Ok(d)
    }

    /// The design for an FOPDT plant `(k krpm/V, Td s, T s)`: its nominal
    /// model (Eq. 42) and [`Design::from_requirements`], with the PID
    /// tuned on the FOPDT itself.
    pub fn from_fopdt(fopdt: Fopdt<T>, req: &Requirements<T>) -> Result<Self> {
        let model = NominalModel::from_fopdt(&fopdt)?;
        Self::from_requirements(model, Some(fopdt), req)
    }

    /// Every condition of this design, evaluated ([`feasibility`]): the
    /// gain conditions, the sampling and the delay, and for a design from
    /// requirements the uncertainty's sign, the operating speed and the
    /// worst-case command of the designed step.
    pub fn feasibility(&self) -> Result<Feasibility<T>> {
        let s = &self.spec;
        Ok(feasibility::evaluate(
            &self.report()?,
            &s.model,
            self.lambda,
            self.omega_s,
            s.dt,
            s.u_max,
            s.dmax,
            s.margin,
            self.envelope.as_ref(),
        ))
    }

    /// The time constant (s) of the `y'` estimator (a filtered
    /// difference) the design's controllers take: for a design from
    /// requirements with an `encoder_cpr`, the rule of
    /// [`feasibility::estimator_tau`] for that resolution; otherwise
    /// [`feasibility::DEFAULT_ESTIMATOR_TAU`] (1 ms).
    pub fn estimator_tau(&self) -> T {
        feasibility::estimator_tau(
            &self.spec.model,
            self.lambda,
            self.ks,
            self.spec.dt,
            self.envelope.and_then(|e| e.encoder_cpr),
        )
    }

    /// True when every condition of [`feasibility`](Self::feasibility)
    /// holds.
    pub fn holds(&self) -> bool {
        self.feasibility().is_ok_and(|f| f.holds())
    }

    /// The gain conditions `lambda1 > 1/(Cn kd)` and `ks > Dmax/Cn`
    /// evaluated for this design (which holds, and by what margin).
    pub fn report(&self) -> Result<GainReport<T>> {
        GainReport::new(
            self.spec.model.cn,
            self.spec.kd,
            self.lambda1,
            self.ks,
            self.spec.dmax,
        )
    }

    /// Every designed number by name, in model units: the requirements
    /// (`kp`, `ki`, `kd`, `dmax`, `dt`, `u_max`) and the gains (`lambda`,
    /// `omega_s`, `beta`, `lambda1`, `ks`, `omega`, `k`, `alpha`, `phi`,
    /// `k1`, `k2`); the PID's are in [`pid`](Self::pid).
    pub fn named_gains(&self) -> [(&'static str, T); 17] {
        let s = &self.spec;
        [
            ("kp", s.kp),
            ("ki", s.ki),
            ("kd", s.kd),
            ("dmax", s.dmax),
            ("dt", s.dt),
            ("u_max", s.u_max),
            ("lambda", self.lambda),
            ("omega_s", self.omega_s),
            ("beta", self.beta),
            ("lambda1", self.lambda1),
            ("ks", self.ks),
            ("omega", self.omega),
            ("k", self.k),
            ("alpha", self.alpha),
            ("phi", self.phi),
            ("k1", self.k1),
            ("k2", self.k2),
        ]
    }

    /// The closed-loop time constant of the error on the surface,
    /// `1 / lambda`, s.
    pub fn time_constant(&self) -> T {
        T::one() / self.lambda
    }

    /// The PRRL 2-SMC of this design.
    pub fn prrl(&self) -> Result<Prrl2Smc<T>> {
        Prrl2Smc::prrl(self.second_order(), self.k, self.alpha, self.omega)
    }

    /// Eker's 2-SMC of this design (`tanh` switching, width `omega`).
    pub fn eker(&self) -> Result<Eker2Smc<T, Tanh<T>>> {
        Eker2Smc::eker(self.second_order(), Tanh::new(self.omega)?)
    }

    /// The first-order SMC of this design (boundary layer `phi`, switching
    /// gain `ks`).
    pub fn first_order(&self) -> Result<Smc<T, crate::reaching::ConstantRate<T, Saturation<T>>>> {
        Smc::classic(self.smc(), self.ks, Saturation::new(self.phi)?)
    }

    /// The super-twisting controller of this design.
    pub fn super_twister(&self) -> Result<SuperTwisting<T>> {
        SuperTwisting::new(self.super_twisting())
    }

    /// The PID configuration (derivative on the error, filter `N = 10`, as
    /// the Ziegler-Nichols rules assume); error [`Error::Inconsistent`]
    /// when the design has no PID.
    pub fn pid_config(&self) -> Result<PidConfig<T>> {
        let g = self.pid.ok_or(Error::Inconsistent {
            name: "pid",
            why: "the model has no FOPDT equivalent",
        })?;
        let cfg = PidConfig::new(g.kp, g.ki, g.kd, self.spec.dt, self.spec.u_max)
            .with_derivative_on(DerivativeOn::Error);
        cfg.validate()?;
        Ok(cfg)
    }

    /// The PID baseline of this design.
    pub fn pid(&self) -> Result<Pid<T>> {
        Pid::new(self.pid_config()?)
    }

    /// The paper's design ([`DesignSpec::paper`]).
    pub fn paper() -> Self {
        // The paper's specification is valid, so this cannot fail; the
        // fallback keeps the function panic-free all the same.
        let spec = DesignSpec::paper();
        Self::with_lambda(spec, spec.kp / spec.kd, Some(Fopdt::paper()), None)
            .unwrap_or_else(|_| Self::fallback())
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
            pid: None,
            fopdt: None,
            envelope: None,
            bandwidth_bound: None,
        }
    }

    /// `exp_m1(-beta dt)`, the one number of a 2-SMC that takes a
    /// transcendental function to compute (the decay of its surface
    /// filter), as every construction computes it, run-time or `const`
    /// ([`Real::exp_m1_own`]: the same bits on every platform).
    pub fn exp_m1_beta_dt(&self) -> T {
        (-self.beta * self.spec.dt).exp_m1_own()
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
            on_surface: s.on_surface,
            form: EquivalentForm::Derived,
        }
    }

    /// Every number of the designed speed loop on `encoder`
    /// ([`crate::speed_loop::PrrlSpeedLoop`]): the
    /// [`second_order`](Self::second_order) configuration, the power rate
    /// law (`k`, `alpha`), the `tanh` width and the observer bandwidth of
    /// [`ModelObserver::designed`](crate::ModelObserver::designed). Write
    /// it out (its `Display`) to build the loop in a `static`.
    pub fn loop_design(&self, encoder: crate::Encoder) -> crate::speed_loop::LoopDesign<T> {
        let bw = crate::observer::model::default_bandwidth(
            self.omega_s.to_f64_lossless(),
            self.spec.dt.to_f64_lossless(),
        );
        crate::speed_loop::LoopDesign {
            config: self.second_order(),
            k: self.k,
            alpha: self.alpha,
            omega: self.omega,
            observer_bandwidth: T::c(bw),
            encoder,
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

    fn own_motor() -> Fopdt<f64> {
        // 125 rpm/V, 4 ms dead time, 60 ms time constant
        Fopdt {
            k: 0.125,
            td: 0.004,
            t: 0.06,
        }
    }

    #[test]
    fn requirements_rule_places_a_double_pole() {
        let req = Requirements::new(1e-4, 24.0, 2000.0, Bandwidth::Lambda(40.0));
        let d = Design::from_fopdt(own_motor(), &req).unwrap();
        let s = d.spec;
        assert_eq!(d.lambda, 40.0);
        assert_eq!(s.kp, 2.0 * 0.5 * 40.0);
        assert_eq!(s.ki, 0.5 * 1600.0);
        // kd x^2 + kp x + ki has the double root -lambda
        let disc = s.kp * s.kp - 4.0 * s.kd * s.ki;
        assert!(disc.abs() < 1e-9, "{disc}");
        assert!((s.kp / (2.0 * s.kd) - d.lambda).abs() < 1e-12);
        assert_eq!(d.omega_s, 80.0);
        assert!((s.t_reach - 0.1).abs() < 1e-15);
        let r = d.report().unwrap();
        assert!(r.holds());
        assert!((r.ks.value / r.ks.bound - 1.2).abs() < 1e-12);
        // every controller builds
        assert!(d.prrl().is_ok() && d.eker().is_ok() && d.first_order().is_ok());
        assert!(d.super_twister().is_ok() && d.pid().is_ok());
        let pid = d.pid.unwrap();
        let zn = ultimate_gain(&own_motor(), ZnRule::Pid).unwrap().parallel();
        assert_eq!(pid, zn);
        // settling time form
        let ts = Requirements::new(
            1e-4,
            24.0,
            2000.0,
            Bandwidth::SettlingTime(SETTLING_2PCT_LAMBDA / 40.0),
        );
        let d2 = Design::from_fopdt(own_motor(), &ts).unwrap();
        assert!((d2.lambda - 40.0).abs() < 1e-12);
    }

    #[test]
    fn settling_constant_is_the_two_percent_point() {
        let x = SETTLING_2PCT_LAMBDA;
        assert!(((1.0 + x) * (-x).exp() - 0.02).abs() < 1e-12);
    }

    #[test]
    fn requirements_errors_name_the_parameter() {
        let m = NominalModel::<f64>::paper();
        let bad = |b| Requirements::new(1e-4, 12.0, 800.0, b);
        assert_eq!(
            Design::from_requirements(m, None, &bad(Bandwidth::Lambda(-1.0))).unwrap_err(),
            Error::NotPositive("bandwidth")
        );
        assert_eq!(
            Design::from_requirements(m, None, &bad(Bandwidth::SettlingTime(f64::NAN)))
                .unwrap_err(),
            Error::NonFinite("settling_time")
        );
        let mut r = bad(Bandwidth::Lambda(50.0));
        r.dmax = 0.0;
        assert_eq!(
            Design::from_requirements(m, None, &r).unwrap_err(),
            Error::NotPositive("dmax")
        );
        let mut r = bad(Bandwidth::Lambda(50.0));
        r.u_max = f64::INFINITY;
        assert_eq!(
            Design::from_requirements(m, None, &r).unwrap_err(),
            Error::NonFinite("u_max")
        );
    }

    #[test]
    fn dmax_helper_reproduces_design_md() {
        let m = NominalModel::<f64>::paper();
        let rel = RelativeUncertainty {
            an: 0.2,
            bn: 0.2,
            cn: 0.2,
        };
        let d = dmax_from_uncertainty(&m, rel, 1.5, 0.0, 0.0).unwrap();
        // 0.2 * 783.6 * 1.5 = 235 twice
        assert!((d - 0.4 * m.bn * 1.5).abs() < 1e-9);
        assert!((d - 470.15).abs() < 0.01, "{d}");
        let d = dmax_from_uncertainty(&m, rel, -1.5, 10.0, -500.0).unwrap();
        assert!((d - (0.2 * m.an * 10.0 + 0.4 * m.bn * 1.5 + 500.0)).abs() < 1e-9);
        assert_eq!(
            dmax_from_uncertainty(
                &m,
                RelativeUncertainty {
                    an: 0.0,
                    bn: -0.1,
                    cn: 0.0
                },
                1.0,
                0.0,
                0.0
            ),
            Err(Error::Negative("uncertainty.bn"))
        );
    }

    #[test]
    fn fopdt_of_inverts_eq_42() {
        let f = own_motor();
        let m = NominalModel::from_fopdt(&f).unwrap();
        let g = fopdt_of(&m).unwrap();
        assert!((g.k - f.k).abs() < 1e-12 && (g.td - f.td).abs() < 1e-12);
        assert!((g.t - f.t).abs() < 1e-12);
        // complex poles: none
        assert!(fopdt_of(&NominalModel::new(1.0, 100.0, 1.0).unwrap()).is_none());
    }

    #[test]
    fn paper_preset_pid_is_the_pid_zn_default() {
        let d = Design::<f64>::paper();
        let zn = ultimate_gain(&Fopdt::paper(), ZnRule::Pid)
            .unwrap()
            .parallel();
        assert_eq!(d.pid, Some(zn));
        assert!((zn.kp - 18.53).abs() < 0.01);
        let text = std::format!("{d}");
        assert!(text.contains("| PRRL 2-SMC | k | 20 |"), "{text}");
        assert!(text.contains("condition ks > Dmax/Cn"), "{text}");
        assert!(!text.contains("FAILS"), "{text}");
    }

    #[test]
    fn paper_preset_is_bit_for_bit_the_old_procedure() {
        // the numbers as the procedure computed them before requirements
        let s = DesignSpec::<f64>::paper();
        let d = Design::<f64>::paper();
        let lambda = s.kp / s.kd;
        let omega_s = s.ratio * lambda;
        let kd_cn = s.kd * s.model.cn;
        let ks = s.margin * s.dmax / s.model.cn;
        assert_eq!(d.lambda1.to_bits(), (omega_s * omega_s / kd_cn).to_bits());
        assert_eq!(d.omega.to_bits(), (kd_cn * ks / (2.0 * omega_s)).to_bits());
        assert_eq!(d.ks.to_bits(), ks.to_bits());
        let s0: f64 = s.kp * s.step / omega_s;
        assert_eq!(d.k.to_bits(), (s0.powf(0.5) / (0.5 * s.t_reach)).to_bits());
    }
}
