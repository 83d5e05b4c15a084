//! Controllers as plain data: a [`ControllerSpec`] (serde) names a
//! controller of `smc-core` and its parameters, and [`ControllerSetup::build`]
//! turns it into an [`AnyController`], one concrete type that the simulation,
//! the Python bindings and the benchmarks all step. Building from data in
//! one place is what makes a Python run and a Rust run of the same scenario
//! identical.
//!
//! Defaults (every field may be omitted in JSON) are the designed gains of
//! [`smc_core::Design::paper`]; see `smc_core::design` for the procedure.
//!
//! `AnyController` dispatches with a `match` over a closed set of variants
//! (no `dyn`, no allocation). Code that needs the last nanosecond uses the
//! concrete `smc-core` types directly, as the benchmarks do.

use serde::{Deserialize, Serialize};
use smc_core::controller::second_order::{EquivalentForm, ReachingTerm, SecondOrderSmc};
use smc_core::observer::{
    self, Encoder, EncoderObserver, Estimate, ModelObserver, TrackingObserver,
};
use smc_core::reaching::{ConstantRate, DoublePower, Exponential, PowerRate, ReachingLaw};
use smc_core::switching::{Saturation, Sign, Smooth, SwitchingFunction, Tanh};
use smc_core::tuning::{self, ZnRule};
use smc_core::{
    Controller, DerivativeEstimator, DerivativeOn, Design, Eker2Smc, Error, FilteredDifference,
    Fopdt, Levant, Measurement, Output, Pid, PidConfig, Prrl2Smc, Reference, SecondOrderConfig,
    Smc, SmcConfig, SuperTwisting, SuperTwistingConfig, WithEstimator,
};

use crate::sim::ModelSpec;

fn design() -> Design<f64> {
    Design::paper()
}

/// A switching function `w`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SwitchingSpec {
    /// `sign(x)`.
    Sign,
    /// `tanh(x / omega)`.
    Tanh {
        /// Width, units of the switched variable.
        omega: f64,
    },
    /// `sat(x / phi)`.
    Saturation {
        /// Boundary-layer half-width.
        phi: f64,
    },
    /// `x / (|x| + delta)`.
    Smooth {
        /// Width.
        delta: f64,
    },
}

/// A built switching function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnySwitching {
    /// `sign`.
    Sign(Sign),
    /// `tanh`.
    Tanh(Tanh<f64>),
    /// Saturation.
    Saturation(Saturation<f64>),
    /// Rational sigmoid.
    Smooth(Smooth<f64>),
}

impl SwitchingSpec {
    /// Validates and builds.
    pub fn build(&self) -> Result<AnySwitching, Error> {
        Ok(match *self {
            SwitchingSpec::Sign => AnySwitching::Sign(Sign),
            SwitchingSpec::Tanh { omega } => AnySwitching::Tanh(Tanh::new(omega)?),
            SwitchingSpec::Saturation { phi } => AnySwitching::Saturation(Saturation::new(phi)?),
            SwitchingSpec::Smooth { delta } => AnySwitching::Smooth(Smooth::new(delta)?),
        })
    }
}

impl SwitchingFunction<f64> for AnySwitching {
    #[inline(always)]
    fn eval(&self, x: f64) -> f64 {
        match self {
            AnySwitching::Sign(w) => w.eval(x),
            AnySwitching::Tanh(w) => w.eval(x),
            AnySwitching::Saturation(w) => w.eval(x),
            AnySwitching::Smooth(w) => w.eval(x),
        }
    }
}

/// A reaching law `s' = -rate(s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReachingSpec {
    /// `eps w(s)`.
    ConstantRate {
        /// Rate, units of `s` per second.
        eps: f64,
        /// Switching function.
        switching: SwitchingSpec,
    },
    /// `eps w(s) + q s`.
    Exponential {
        /// Rate, units of `s` per second.
        eps: f64,
        /// Proportional rate, 1/s.
        q: f64,
        /// Switching function.
        switching: SwitchingSpec,
    },
    /// `k |s|^alpha sign(s)` (Eq. 21).
    PowerRate {
        /// Gain.
        k: f64,
        /// Exponent in (0, 1).
        alpha: f64,
    },
    /// `k1 |s|^alpha1 sign(s) + k2 |s|^alpha2 sign(s)`.
    DoublePower {
        /// Far-field gain.
        k1: f64,
        /// Far-field exponent (> 1).
        alpha1: f64,
        /// Near-field gain.
        k2: f64,
        /// Near-field exponent in (0, 1).
        alpha2: f64,
    },
}

/// A built reaching law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyReaching {
    /// Constant rate.
    ConstantRate(ConstantRate<f64, AnySwitching>),
    /// Exponential.
    Exponential(Exponential<f64, AnySwitching>),
    /// Power rate.
    PowerRate(PowerRate<f64>),
    /// Double power.
    DoublePower(DoublePower<f64>),
}

impl ReachingSpec {
    /// Validates and builds.
    pub fn build(&self) -> Result<AnyReaching, Error> {
        Ok(match *self {
            ReachingSpec::ConstantRate { eps, switching } => {
                AnyReaching::ConstantRate(ConstantRate::new(eps, switching.build()?)?)
            }
            ReachingSpec::Exponential { eps, q, switching } => {
                AnyReaching::Exponential(Exponential::new(eps, q, switching.build()?)?)
            }
            ReachingSpec::PowerRate { k, alpha } => {
                AnyReaching::PowerRate(PowerRate::new(k, alpha)?)
            }
            ReachingSpec::DoublePower {
                k1,
                alpha1,
                k2,
                alpha2,
            } => AnyReaching::DoublePower(DoublePower::new(k1, alpha1, k2, alpha2)?),
        })
    }
}

impl ReachingLaw<f64> for AnyReaching {
    #[inline(always)]
    fn rate(&self, s: f64) -> f64 {
        match self {
            AnyReaching::ConstantRate(r) => r.rate(s),
            AnyReaching::Exponential(r) => r.rate(s),
            AnyReaching::PowerRate(r) => r.rate(s),
            AnyReaching::DoublePower(r) => r.rate(s),
        }
    }
}

/// The PID sliding surface `s' + beta s = kp e + ki int(e) + kd e'`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfaceSpec {
    /// `kp` (paper: 40).
    pub kp: f64,
    /// `ki` (paper: 2).
    pub ki: f64,
    /// `kd` (paper: 0.5).
    pub kd: f64,
    /// Filter pole `beta`, 1/s (designed: 160).
    pub beta: f64,
}

impl Default for SurfaceSpec {
    fn default() -> Self {
        let d = design();
        Self {
            kp: d.spec.kp,
            ki: d.spec.ki,
            kd: d.spec.kd,
            beta: d.beta,
        }
    }
}

fn d_lambda1() -> f64 {
    design().lambda1
}
fn d_ks() -> f64 {
    design().ks
}
fn d_omega() -> f64 {
    design().omega
}
fn d_k() -> f64 {
    design().k
}
fn d_alpha() -> f64 {
    design().alpha
}
fn d_true() -> bool {
    true
}
fn d_lc() -> f64 {
    design().lambda
}
fn d_k1() -> f64 {
    design().k1
}
fn d_k2() -> f64 {
    design().k2
}
fn d_tanh() -> SwitchingSpec {
    SwitchingSpec::Tanh {
        omega: design().omega,
    }
}
fn d_boundary_layer() -> SwitchingSpec {
    SwitchingSpec::Saturation { phi: design().phi }
}
fn d_pid_n() -> f64 {
    smc_core::controller::pid::DEFAULT_FILTER_N
}

/// Which Ziegler-Nichols rule set tunes a [`ControllerSpec::PidZn`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ZnMethod {
    /// Ultimate gain and period of the FOPDT (closed-loop rules).
    #[default]
    UltimateGain,
    /// Process reaction curve (open-loop rules).
    ReactionCurve,
}

/// Which controller, with its own parameters (plant model, sample period
/// and limit are in [`ControllerSetup`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// The paper's PRRL 2-SMC (derived law, `tanh` switching).
    Prrl {
        /// Surface.
        #[serde(default)]
        surface: SurfaceSpec,
        /// `lambda1`, V per unit of `s`.
        #[serde(default = "d_lambda1")]
        lambda1: f64,
        /// `ks`, V.
        #[serde(default = "d_ks")]
        ks: f64,
        /// `tanh` width `Omega`, units of `s'`.
        #[serde(default = "d_omega")]
        omega: f64,
        /// Power-rate gain `k`.
        #[serde(default = "d_k")]
        k: f64,
        /// Power-rate exponent `alpha`.
        #[serde(default = "d_alpha")]
        alpha: f64,
        /// Bumpless start.
        #[serde(default = "d_true")]
        bumpless: bool,
        /// `false`: as derived (default); `true`: as printed in Eq. 25/40
        /// without `kd Bn ym` (docs/PAPER.md, E12), for the ablation only.
        #[serde(default)]
        printed: bool,
    },
    /// Eker's 2-SMC.
    Eker {
        /// Surface.
        #[serde(default)]
        surface: SurfaceSpec,
        /// `lambda1`, V per unit of `s`.
        #[serde(default = "d_lambda1")]
        lambda1: f64,
        /// `ks`, V.
        #[serde(default = "d_ks")]
        ks: f64,
        /// Switching function on `s'` (default `tanh(s'/Omega)`, Eq. 17).
        #[serde(default = "d_tanh")]
        switching: SwitchingSpec,
        /// Bumpless start.
        #[serde(default = "d_true")]
        bumpless: bool,
    },
    /// A 2-SMC on the PID surface with any reaching law in the equivalent
    /// control (the PRRL generalised).
    Reaching2Smc {
        /// Surface.
        #[serde(default)]
        surface: SurfaceSpec,
        /// `lambda1`, V per unit of `s`.
        #[serde(default = "d_lambda1")]
        lambda1: f64,
        /// `ks`, V.
        #[serde(default = "d_ks")]
        ks: f64,
        /// Switching function on `s'`.
        #[serde(default = "d_tanh")]
        switching: SwitchingSpec,
        /// Reaching law.
        reaching: ReachingSpec,
        /// Bumpless start.
        #[serde(default = "d_true")]
        bumpless: bool,
    },
    /// First-order SMC `u = u_eq + k_sw w(s)` on `s = e' + lc e`.
    Smc {
        /// Surface slope, 1/s.
        #[serde(default = "d_lc")]
        lc: f64,
        /// Switching gain, V.
        #[serde(default = "d_ks")]
        k_sw: f64,
        /// Switching function (default: boundary layer `phi`).
        #[serde(default = "d_boundary_layer")]
        switching: SwitchingSpec,
    },
    /// First-order SMC with any reaching law.
    SmcReaching {
        /// Surface slope, 1/s.
        #[serde(default = "d_lc")]
        lc: f64,
        /// Reaching law.
        reaching: ReachingSpec,
    },
    /// Super-twisting on `s = e' + lc e`.
    SuperTwisting {
        /// Surface slope, 1/s.
        #[serde(default = "d_lc")]
        lc: f64,
        /// Square-root gain.
        #[serde(default = "d_k1")]
        k1: f64,
        /// Integral gain.
        #[serde(default = "d_k2")]
        k2: f64,
    },
    /// PID with explicit gains (V/krpm, V/(krpm s), V s/krpm).
    Pid {
        /// Proportional gain.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
        /// Derivative filter coefficient `N`.
        #[serde(default = "d_pid_n")]
        n: f64,
        /// Derivative on error or on measurement.
        #[serde(default)]
        derivative_on_error: bool,
    },
    /// PID tuned by Ziegler-Nichols from an FOPDT (default: the paper's).
    PidZn {
        /// Rule set.
        #[serde(default)]
        method: ZnMethod,
        /// FOPDT gain, krpm/V.
        #[serde(default = "fopdt_k")]
        k: f64,
        /// FOPDT dead time, s.
        #[serde(default = "fopdt_td")]
        td: f64,
        /// FOPDT time constant, s.
        #[serde(default = "fopdt_t")]
        t: f64,
        /// Derivative filter coefficient `N`.
        #[serde(default = "d_pid_n")]
        n: f64,
        /// Derivative on error (the textbook form the rules assume; the
        /// default here) or on measurement.
        #[serde(default = "d_true")]
        derivative_on_error: bool,
    },
}

fn fopdt_k() -> f64 {
    Fopdt::<f64>::paper().k
}
fn fopdt_td() -> f64 {
    Fopdt::<f64>::paper().td
}
fn fopdt_t() -> f64 {
    Fopdt::<f64>::paper().t
}

impl ControllerSpec {
    /// The paper's PRRL 2-SMC with the designed gains.
    pub fn prrl() -> Self {
        let d = design();
        ControllerSpec::Prrl {
            surface: SurfaceSpec::default(),
            lambda1: d.lambda1,
            ks: d.ks,
            omega: d.omega,
            k: d.k,
            alpha: d.alpha,
            bumpless: true,
            printed: false,
        }
    }
    /// The PRRL law exactly as printed (docs/PAPER.md, E12), for the ablation.
    pub fn prrl_printed() -> Self {
        match Self::prrl() {
            ControllerSpec::Prrl {
                surface,
                lambda1,
                ks,
                omega,
                k,
                alpha,
                bumpless,
                ..
            } => ControllerSpec::Prrl {
                surface,
                lambda1,
                ks,
                omega,
                k,
                alpha,
                bumpless,
                printed: true,
            },
            other => other,
        }
    }
    /// Eker's 2-SMC with the designed gains and the given switching.
    pub fn eker(switching: SwitchingSpec) -> Self {
        let d = design();
        ControllerSpec::Eker {
            surface: SurfaceSpec::default(),
            lambda1: d.lambda1,
            ks: d.ks,
            switching,
            bumpless: true,
        }
    }
    /// Eker's 2-SMC with `tanh(s'/Omega)` (Eq. 17).
    pub fn eker_tanh() -> Self {
        Self::eker(d_tanh())
    }
    /// First-order SMC with the designed boundary layer.
    pub fn smc() -> Self {
        ControllerSpec::Smc {
            lc: d_lc(),
            k_sw: d_ks(),
            switching: d_boundary_layer(),
        }
    }
    /// Super-twisting with the designed gains.
    pub fn super_twisting() -> Self {
        ControllerSpec::SuperTwisting {
            lc: d_lc(),
            k1: d_k1(),
            k2: d_k2(),
        }
    }
    /// PID by the Ziegler-Nichols ultimate-gain rules on the paper's FOPDT.
    pub fn pid_zn() -> Self {
        ControllerSpec::PidZn {
            method: ZnMethod::UltimateGain,
            k: fopdt_k(),
            td: fopdt_td(),
            t: fopdt_t(),
            n: d_pid_n(),
            derivative_on_error: true,
        }
    }
    /// A short label for tables and plots.
    pub fn label(&self) -> &'static str {
        match self {
            ControllerSpec::Prrl { printed: false, .. } => "PRRL 2-SMC",
            ControllerSpec::Prrl { printed: true, .. } => "PRRL 2-SMC (as printed)",
            ControllerSpec::Eker {
                switching: SwitchingSpec::Sign,
                ..
            } => "2-SMC (sign)",
            ControllerSpec::Eker { .. } => "2-SMC",
            ControllerSpec::Reaching2Smc { .. } => "reaching-law 2-SMC",
            ControllerSpec::Smc { .. } | ControllerSpec::SmcReaching { .. } => "SMC",
            ControllerSpec::SuperTwisting { .. } => "super-twisting",
            ControllerSpec::Pid { .. } => "PID",
            ControllerSpec::PidZn { .. } => "PID (ZN)",
        }
    }
}

/// How `y'` is estimated when the scenario does not measure it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum EstimatorSpec {
    /// Backward difference through a first-order low-pass.
    FilteredDifference {
        /// Filter time constant, s (0: plain difference).
        tau: f64,
    },
    /// Levant's robust exact differentiator. The gains and the substeps
    /// may be left out of the JSON form (Levant's `lambda1 = 1.5`,
    /// `lambda0 = 1.1`, one Euler step per sample).
    Levant {
        /// Lipschitz bound of `y'`, krpm/s^2.
        l: f64,
        /// Gain of the `|z0 - y|^(1/2)` term (dimensionless, > 0).
        #[serde(default = "levant_lambda1")]
        lambda1: f64,
        /// Gain of the `sign(z0 - y)` term (dimensionless, > 0).
        #[serde(default = "levant_lambda0")]
        lambda0: f64,
        /// Euler steps per sample, `1..=65535`.
        #[serde(default = "levant_substeps")]
        substeps: u16,
    },
}

fn levant_lambda1() -> f64 {
    smc_core::derivative::levant::LAMBDA1
}

fn levant_lambda0() -> f64 {
    smc_core::derivative::levant::LAMBDA0
}

fn levant_substeps() -> u16 {
    1
}

impl EstimatorSpec {
    /// Levant's differentiator with bound `l` (krpm/s^2) and the default
    /// gains and substeps.
    pub fn levant(l: f64) -> Self {
        EstimatorSpec::Levant {
            l,
            lambda1: levant_lambda1(),
            lambda0: levant_lambda0(),
            substeps: levant_substeps(),
        }
    }
}

impl Default for EstimatorSpec {
    /// A filtered difference with `tau = 1 ms`, a tenth of the sliding
    /// error time constant `kd / kp = 12.5 ms`.
    fn default() -> Self {
        EstimatorSpec::FilteredDifference { tau: 1e-3 }
    }
}

/// A built estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyEstimator {
    /// Filtered difference.
    FilteredDifference(FilteredDifference<f64>),
    /// Levant's differentiator.
    Levant(Levant<f64>),
}

impl EstimatorSpec {
    /// Validates and builds for sample period `dt`.
    pub fn build(&self, dt: f64) -> Result<AnyEstimator, Error> {
        Ok(match *self {
            EstimatorSpec::FilteredDifference { tau } => {
                AnyEstimator::FilteredDifference(FilteredDifference::new(dt, tau)?)
            }
            EstimatorSpec::Levant {
                l,
                lambda1,
                lambda0,
                substeps,
            } => AnyEstimator::Levant(Levant::with_gains(l, dt, lambda1, lambda0, substeps)?),
        })
    }
}

macro_rules! each_estimator {
    ($self:expr, $e:ident => $body:expr) => {
        match $self {
            AnyEstimator::FilteredDifference($e) => $body,
            AnyEstimator::Levant($e) => $body,
        }
    };
}

impl DerivativeEstimator<f64> for AnyEstimator {
    #[inline(always)]
    fn update(&mut self, y: f64) -> f64 {
        each_estimator!(self, e => e.update(y))
    }
    fn init(&mut self, y: f64, y_dot: f64) {
        each_estimator!(self, e => e.init(y, y_dot))
    }
    fn reset(&mut self) {
        each_estimator!(self, e => e.reset())
    }
    fn estimate(&self) -> f64 {
        each_estimator!(self, e => e.estimate())
    }
    fn is_started(&self) -> bool {
        each_estimator!(self, e => e.is_started())
    }
    fn dt(&self) -> f64 {
        each_estimator!(self, e => DerivativeEstimator::dt(e))
    }
}

/// An encoder observer that feeds the controller from the raw count (see
/// [`smc_core::observer`]). The encoder (`cpr`, `counter_bits`) is the
/// firmware's knowledge of its hardware and must match the scenario's
/// sensor (the Python API checks it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObserverSpec {
    /// Tracking observer (PLL): position, speed, acceleration, triple pole.
    Tracking {
        /// Counts per revolution (after x4 decoding).
        cpr: u32,
        /// Width of the hardware counter, bits.
        #[serde(default = "d_counter_bits")]
        counter_bits: u8,
        /// Bandwidth, rad/s; `None`: the tuning rule,
        /// `min(1000, 0.25 / dt)`.
        #[serde(default)]
        bandwidth: Option<f64>,
    },
    /// Model-based extended state observer on the setup's nominal model.
    Model {
        /// Counts per revolution (after x4 decoding).
        cpr: u32,
        /// Width of the hardware counter, bits.
        #[serde(default = "d_counter_bits")]
        counter_bits: u8,
        /// Bandwidth, rad/s; `None`: the tuning rule,
        /// `min(2 omega_s, 0.25 / dt)` with `omega_s = sqrt(kd Cn lambda1)`
        /// of a 2-SMC controller (the design's reaching bandwidth for the
        /// others).
        #[serde(default)]
        bandwidth: Option<f64>,
    },
}

fn d_counter_bits() -> u8 {
    32
}

/// A built encoder observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyObserver {
    /// Tracking observer.
    Tracking(TrackingObserver<f64>),
    /// Model-based observer.
    Model(ModelObserver<f64>),
}

impl ObserverSpec {
    /// The encoder it expects.
    pub fn encoder(&self) -> Result<Encoder, Error> {
        match *self {
            ObserverSpec::Tracking {
                cpr, counter_bits, ..
            }
            | ObserverSpec::Model {
                cpr, counter_bits, ..
            } => Encoder::new(cpr, counter_bits),
        }
    }

    /// The bandwidth given, or that of the tuning rule for sample period
    /// `dt` and reaching bandwidth `omega_s` (rad/s).
    pub fn bandwidth(&self, dt: f64, omega_s: f64) -> f64 {
        match *self {
            ObserverSpec::Tracking { bandwidth, .. } => {
                bandwidth.unwrap_or_else(|| observer::tracking::default_bandwidth(dt))
            }
            ObserverSpec::Model { bandwidth, .. } => {
                bandwidth.unwrap_or_else(|| observer::model::default_bandwidth(omega_s, dt))
            }
        }
    }

    /// Validates and builds for `model`, sample period `dt` and reaching
    /// bandwidth `omega_s`.
    pub fn build(
        &self,
        model: &smc_core::NominalModel<f64>,
        dt: f64,
        omega_s: f64,
    ) -> Result<AnyObserver, Error> {
        let enc = self.encoder()?;
        let bw = self.bandwidth(dt, omega_s);
        Ok(match self {
            ObserverSpec::Tracking { .. } => {
                AnyObserver::Tracking(TrackingObserver::new(enc, dt, bw)?)
            }
            ObserverSpec::Model { .. } => {
                AnyObserver::Model(ModelObserver::new(model, enc, dt, bw)?)
            }
        })
    }
}

macro_rules! each_observer {
    ($self:expr, $o:ident => $body:expr) => {
        match $self {
            AnyObserver::Tracking($o) => $body,
            AnyObserver::Model($o) => $body,
        }
    };
}

impl EncoderObserver<f64> for AnyObserver {
    #[inline(always)]
    fn update(&mut self, count: u32) -> Estimate<f64> {
        each_observer!(self, o => o.update(count))
    }
    #[inline(always)]
    fn apply(&mut self, u: f64) {
        each_observer!(self, o => o.apply(u))
    }
    fn init(&mut self, count: u32, y: f64) {
        each_observer!(self, o => o.init(count, y))
    }
    fn reset(&mut self) {
        each_observer!(self, o => o.reset())
    }
    fn estimate(&self) -> Estimate<f64> {
        each_observer!(self, o => o.estimate())
    }
    fn is_started(&self) -> bool {
        each_observer!(self, o => o.is_started())
    }
    fn dt(&self) -> f64 {
        each_observer!(self, o => EncoderObserver::dt(o))
    }
}

/// A controller with everything it needs: which one, the nominal model it
/// is designed on, its sample period and input limit, the estimator that
/// supplies `y'` when it is not measured, and optionally an encoder
/// observer that supplies `y` and `y'` from the raw count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSetup {
    /// Which controller.
    pub controller: ControllerSpec,
    /// The nominal model the controller uses (the true plant is the
    /// scenario's).
    pub model: ModelSpec,
    /// Sample period, s.
    pub dt: f64,
    /// Input limit, V.
    pub u_max: f64,
    /// `y'` estimator for speed-only measurement.
    pub estimator: EstimatorSpec,
    /// Encoder observer; `None`: the controller uses the sensor's speed
    /// (with an encoder, the count difference per period).
    pub observer: Option<ObserverSpec>,
}

impl Default for ControllerSetup {
    /// The paper's PRRL 2-SMC on the paper's model at 10 kHz, 12 V.
    fn default() -> Self {
        Self::new(ControllerSpec::prrl())
    }
}

impl ControllerSetup {
    /// `controller` on the paper's model, with the designed sample period,
    /// limit and the default estimator.
    pub fn new(controller: ControllerSpec) -> Self {
        let d = design();
        Self {
            controller,
            model: ModelSpec::Paper,
            dt: d.spec.dt,
            u_max: d.spec.u_max,
            estimator: EstimatorSpec::default(),
            observer: None,
        }
    }

    /// The same setup fed by the encoder observer `observer`.
    pub fn with_observer(self, observer: ObserverSpec) -> Self {
        Self {
            observer: Some(observer),
            ..self
        }
    }

    /// Checks that the encoder the observer expects is the one `sensor`
    /// has (counts per revolution and counter width): a mismatch would
    /// scale every speed estimate silently. Error naming
    /// `sensor.encoder_cpr` or `sensor.counter_bits`.
    pub fn check_sensor(
        &self,
        sensor: &crate::sensor::SensorSpec,
    ) -> Result<(), crate::ParamError> {
        let Some(obs) = &self.observer else {
            return Ok(());
        };
        let (cpr, bits) = match *obs {
            ObserverSpec::Tracking {
                cpr, counter_bits, ..
            }
            | ObserverSpec::Model {
                cpr, counter_bits, ..
            } => (cpr, counter_bits),
        };
        if sensor.encoder_cpr != Some(cpr) {
            return Err(crate::ParamError::Inconsistent {
                name: "sensor.encoder_cpr",
                why: "differs from the cpr of the controller's encoder observer (or the sensor has no encoder)",
            });
        }
        if sensor.counter_bits != bits {
            return Err(crate::ParamError::Inconsistent {
                name: "sensor.counter_bits",
                why: "differs from the counter_bits of the controller's encoder observer",
            });
        }
        Ok(())
    }

    /// The reaching bandwidth `omega_s` (rad/s) the observer's tuning rule
    /// refers to: `sqrt(kd Cn lambda1)` for a 2-SMC controller, the
    /// design's otherwise.
    fn omega_s(&self, cn: f64) -> f64 {
        let w = match &self.controller {
            ControllerSpec::Prrl {
                surface, lambda1, ..
            }
            | ControllerSpec::Eker {
                surface, lambda1, ..
            }
            | ControllerSpec::Reaching2Smc {
                surface, lambda1, ..
            } => (surface.kd * cn * lambda1).sqrt(),
            _ => design().omega_s,
        };
        if w.is_finite() && w > 0.0 {
            w
        } else {
            design().omega_s
        }
    }

    /// Validates every parameter and builds the controller.
    pub fn build(&self) -> Result<AnyController, Error> {
        let model = self.model.model()?;
        let (dt, u_max) = (self.dt, self.u_max);
        let so = |surface: &SurfaceSpec, lambda1, ks, bumpless, printed: bool| SecondOrderConfig {
            model,
            kp: surface.kp,
            ki: surface.ki,
            kd: surface.kd,
            beta: surface.beta,
            lambda1,
            ks,
            dt,
            u_max,
            bumpless,
            form: if printed {
                EquivalentForm::PrintedE12
            } else {
                EquivalentForm::Derived
            },
        };
        let inner = match &self.controller {
            ControllerSpec::Prrl {
                surface,
                lambda1,
                ks,
                omega,
                k,
                alpha,
                bumpless,
                printed,
            } => Inner::Prrl(Prrl2Smc::prrl(
                so(surface, *lambda1, *ks, *bumpless, *printed),
                *k,
                *alpha,
                *omega,
            )?),
            ControllerSpec::Eker {
                surface,
                lambda1,
                ks,
                switching,
                bumpless,
            } => Inner::Eker(Eker2Smc::eker(
                so(surface, *lambda1, *ks, *bumpless, false),
                switching.build()?,
            )?),
            ControllerSpec::Reaching2Smc {
                surface,
                lambda1,
                ks,
                switching,
                reaching,
                bumpless,
            } => Inner::Reaching2Smc(SecondOrderSmc::new(
                so(surface, *lambda1, *ks, *bumpless, false),
                ReachingTerm(reaching.build()?),
                switching.build()?,
            )?),
            ControllerSpec::Smc {
                lc,
                k_sw,
                switching,
            } => {
                let k_sw = if k_sw.is_finite() && *k_sw > 0.0 {
                    *k_sw
                } else {
                    return Err(if k_sw.is_finite() {
                        Error::NotPositive("k_sw")
                    } else {
                        Error::NonFinite("k_sw")
                    });
                };
                let law = ConstantRate::new(k_sw * model.cn, switching.build()?)?;
                Inner::Smc(Smc::new(
                    SmcConfig {
                        model,
                        lc: *lc,
                        dt,
                        u_max,
                    },
                    AnyReaching::ConstantRate(law),
                )?)
            }
            ControllerSpec::SmcReaching { lc, reaching } => Inner::Smc(Smc::new(
                SmcConfig {
                    model,
                    lc: *lc,
                    dt,
                    u_max,
                },
                reaching.build()?,
            )?),
            ControllerSpec::SuperTwisting { lc, k1, k2 } => {
                Inner::SuperTwisting(SuperTwisting::new(SuperTwistingConfig {
                    model,
                    lc: *lc,
                    k1: *k1,
                    k2: *k2,
                    dt,
                    u_max,
                })?)
            }
            ControllerSpec::Pid {
                kp,
                ki,
                kd,
                n,
                derivative_on_error,
            } => Inner::Pid(Pid::new(pid_config(
                *kp,
                *ki,
                *kd,
                *n,
                *derivative_on_error,
                dt,
                u_max,
            ))?),
            ControllerSpec::PidZn {
                method,
                k,
                td,
                t,
                n,
                derivative_on_error,
            } => {
                let f = Fopdt::new(*k, *td, *t)?;
                let gains = match method {
                    ZnMethod::UltimateGain => tuning::ultimate_gain(&f, ZnRule::Pid)?,
                    ZnMethod::ReactionCurve => tuning::reaction_curve(&f, ZnRule::Pid)?,
                }
                .parallel();
                Inner::Pid(Pid::new(pid_config(
                    gains.kp,
                    gains.ki,
                    gains.kd,
                    *n,
                    *derivative_on_error,
                    dt,
                    u_max,
                ))?)
            }
        };
        let observer = match &self.observer {
            Some(o) => Some(o.build(&model, dt, self.omega_s(model.cn))?),
            None => None,
        };
        Ok(AnyController {
            inner: WithEstimator::new(inner, self.estimator.build(dt)?),
            observer,
        })
    }
}

fn pid_config(
    kp: f64,
    ki: f64,
    kd: f64,
    n: f64,
    on_error: bool,
    dt: f64,
    u_max: f64,
) -> PidConfig<f64> {
    PidConfig::new(kp, ki, kd, dt, u_max)
        .with_filter(n)
        .with_derivative_on(if on_error {
            DerivativeOn::Error
        } else {
            DerivativeOn::Measurement
        })
}

/// The controllers an [`AnyController`] can hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inner {
    /// PRRL 2-SMC (also as printed).
    Prrl(Prrl2Smc<f64>),
    /// Eker's 2-SMC.
    Eker(Eker2Smc<f64, AnySwitching>),
    /// 2-SMC with any reaching law.
    Reaching2Smc(SecondOrderSmc<f64, ReachingTerm<AnyReaching>, AnySwitching>),
    /// First-order SMC.
    Smc(Smc<f64, AnyReaching>),
    /// Super-twisting.
    SuperTwisting(SuperTwisting<f64>),
    /// PID.
    Pid(Pid<f64>),
}

macro_rules! each_inner {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            Inner::Prrl($c) => $body,
            Inner::Eker($c) => $body,
            Inner::Reaching2Smc($c) => $body,
            Inner::Smc($c) => $body,
            Inner::SuperTwisting($c) => $body,
            Inner::Pid($c) => $body,
        }
    };
}

impl Controller<f64> for Inner {
    #[inline(always)]
    fn step(&mut self, reference: &Reference<f64>, measurement: &Measurement<f64>) -> Output<f64> {
        each_inner!(self, c => c.step(reference, measurement))
    }
    fn reset(&mut self) {
        each_inner!(self, c => c.reset())
    }
    fn dt(&self) -> f64 {
        each_inner!(self, c => c.dt())
    }
    fn u_max(&self) -> f64 {
        each_inner!(self, c => c.u_max())
    }
}

/// Any controller of `smc-core`, built from a [`ControllerSetup`], with `y'`
/// estimated when the measurement lacks it, and fed by an encoder observer
/// when it has one and the measurement carries a count (the two apart, as
/// [`smc_core::observer::observed_step`] lets them be, so that a setup
/// without an observer steps exactly as before).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnyController {
    /// The controller and its estimator.
    pub inner: WithEstimator<Inner, AnyEstimator>,
    /// The encoder observer, if any.
    pub observer: Option<AnyObserver>,
}

impl Controller<f64> for AnyController {
    #[inline(always)]
    fn step(&mut self, reference: &Reference<f64>, measurement: &Measurement<f64>) -> Output<f64> {
        match (&mut self.observer, measurement.count) {
            (Some(obs), Some(count)) => {
                observer::observed_step(&mut self.inner, obs, reference, count)
            }
            _ => self.inner.step(reference, measurement),
        }
    }
    #[inline(always)]
    fn applied(&mut self, u: f64) {
        if let Some(obs) = &mut self.observer {
            obs.apply(u);
        }
    }
    fn reset(&mut self) {
        self.inner.reset();
        if let Some(obs) = &mut self.observer {
            obs.reset();
        }
    }
    fn dt(&self) -> f64 {
        self.inner.dt()
    }
    fn u_max(&self) -> f64 {
        self.inner.u_max()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_builds_and_steps() {
        for spec in [
            ControllerSpec::prrl(),
            ControllerSpec::prrl_printed(),
            ControllerSpec::eker_tanh(),
            ControllerSpec::eker(SwitchingSpec::Sign),
            ControllerSpec::smc(),
            ControllerSpec::super_twisting(),
            ControllerSpec::pid_zn(),
        ] {
            let mut c = ControllerSetup::new(spec).build().unwrap();
            let o = c.step(&Reference::constant(1.0), &Measurement::speed(0.0));
            assert!(o.u.is_finite() && o.u.abs() <= 12.0, "{spec:?}");
            assert!(o.status.contains(smc_core::Status::ESTIMATED_DERIVATIVE));
        }
    }

    #[test]
    fn any_controller_equals_the_concrete_one() {
        let d = Design::<f64>::paper();
        let mut concrete = Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
        let mut any = ControllerSetup::default().build().unwrap();
        for k in 0..100 {
            let m = Measurement::full(0.01 * k as f64, 3.0);
            let r = Reference::constant(1.0);
            assert_eq!(any.step(&r, &m), concrete.step(&r, &m));
        }
    }

    #[test]
    fn json_round_trip_and_defaults() {
        let setup: ControllerSetup =
            serde_json::from_str(r#"{"controller": {"kind": "prrl", "k": 30.0}}"#).unwrap();
        match setup.controller {
            ControllerSpec::Prrl {
                k, alpha, surface, ..
            } => {
                assert_eq!(k, 30.0);
                assert_eq!(alpha, 0.5);
                assert_eq!(surface.beta, 160.0);
            }
            other => panic!("{other:?}"),
        }
        let text = serde_json::to_string(&ControllerSetup::new(ControllerSpec::smc())).unwrap();
        let back: ControllerSetup = serde_json::from_str(&text).unwrap();
        assert_eq!(back, ControllerSetup::new(ControllerSpec::smc()));
        assert!(
            serde_json::from_str::<ControllerSetup>(r#"{"controller": {"kind": "prrl", "kk": 1}}"#)
                .is_err()
        );
    }

    /// A Levant estimator written before its gains were part of the spec
    /// reads with Levant's defaults; explicit gains and substeps round-trip
    /// and reach the built differentiator.
    #[test]
    fn levant_estimator_gains() {
        let old: EstimatorSpec =
            serde_json::from_str(r#"{"kind": "levant", "l": 2000.0}"#).unwrap();
        assert_eq!(old, EstimatorSpec::levant(2000.0));
        let spec = EstimatorSpec::Levant {
            l: 2000.0,
            lambda1: 2.0,
            lambda0: 1.2,
            substeps: 4,
        };
        let back: EstimatorSpec =
            serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
        assert_eq!(back, spec);
        let AnyEstimator::Levant(lev) = spec.build(1e-4).unwrap() else {
            panic!("not a Levant differentiator");
        };
        assert_eq!(lev.gains(), (2.0, 1.2));
        assert_eq!(lev.substeps(), 4);
        assert_eq!(lev.lipschitz(), 2000.0);
        let zero = EstimatorSpec::Levant {
            l: 2000.0,
            lambda1: 2.0,
            lambda0: 1.2,
            substeps: 0,
        };
        assert_eq!(
            zero.build(1e-4).unwrap_err(),
            Error::OutOfRange {
                name: "substeps",
                range: "[1, 65535]"
            }
        );
    }

    #[test]
    fn bad_parameters_name_the_parameter() {
        let s = ControllerSetup {
            dt: 0.0,
            ..ControllerSetup::default()
        };
        assert_eq!(s.build().unwrap_err(), Error::NotPositive("dt"));
        let s = ControllerSetup::new(ControllerSpec::Prrl {
            surface: SurfaceSpec::default(),
            lambda1: 1.0,
            ks: 1.0,
            omega: 1.0,
            k: 1.0,
            alpha: 1.5,
            bumpless: true,
            printed: false,
        });
        assert_eq!(
            s.build().unwrap_err(),
            Error::OutOfRange {
                name: "alpha",
                range: "(0, 1)"
            }
        );
        let s = ControllerSetup::new(ControllerSpec::Smc {
            lc: 80.0,
            k_sw: f64::NAN,
            switching: SwitchingSpec::Sign,
        });
        assert_eq!(s.build().unwrap_err(), Error::NonFinite("k_sw"));
        let s = ControllerSetup {
            estimator: EstimatorSpec::levant(-1.0),
            ..ControllerSetup::default()
        };
        assert_eq!(s.build().unwrap_err(), Error::NotPositive("l"));
        let s = ControllerSetup {
            estimator: EstimatorSpec::Levant {
                l: 1.0,
                lambda1: 1.5,
                lambda0: 0.0,
                substeps: 1,
            },
            ..ControllerSetup::default()
        };
        assert_eq!(s.build().unwrap_err(), Error::NotPositive("lambda0"));
    }
}
