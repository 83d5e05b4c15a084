//! A controller with everything it needs, as data: [`ControllerSetup`]
//! (the controller's spec, its model, sample period, limit, estimator,
//! observer, supervision, shaper and precision), what it builds in its
//! precision ([`AnyFloat`]), and the sensor it is checked against
//! ([`EncoderSensor`]).

use super::any_controller::AnyController;
use super::controller::ControllerSpec;
use super::estimator::EstimatorSpec;
use super::model::ModelSpec;
use super::observer::{ObserverSpec, SupervisionSpec};
use super::setpoint::ShaperSpec;
use super::{defaults, design};
use crate::observer::{self, Encoder};
use crate::{Controller, Error, Measurement, Narrowed, Output, Reference, WithEstimator};
use serde::{Deserialize, Serialize};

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
    /// Encoder supervision (needs an observer); `None`: unsupervised.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supervision: Option<SupervisionSpec>,
    /// Set-point shaping: the controller steps on a rate- and
    /// acceleration-limited trajectory to the reference's `r` (its own
    /// derivatives are then ignored); `None`: on the reference as given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shaper: Option<ShaperSpec>,
    /// The precision the controller steps in (default `f64`; JSON names it
    /// only when it is `f32`): [`build_any`](Self::build_any) builds it so.
    #[serde(skip_serializing_if = "Float::is_f64")]
    pub float: Float,
}

/// The floating-point precision of a built controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Float {
    /// `f64`, the simulation's precision.
    #[default]
    F64,
    /// `f32`, as on a microcontroller with a single-precision FPU: every
    /// number of the setup rounded to the nearest `f32`, and each step's
    /// inputs too ([`Narrowed`]).
    F32,
}

impl Float {
    /// `"f32"` or `"f64"`; otherwise an error naming `float`.
    pub fn parse(text: &str) -> Result<Self, Error> {
        match text {
            "f32" => Ok(Float::F32),
            "f64" => Ok(Float::F64),
            _ => Err(Error::Inconsistent {
                name: "float",
                why: "must be 'f32' or 'f64'",
            }),
        }
    }
    /// The Rust type's name, `"f32"` or `"f64"`.
    pub fn ty(self) -> &'static str {
        match self {
            Float::F32 => "f32",
            Float::F64 => "f64",
        }
    }
    /// Whether this is `f64` (the default).
    pub fn is_f64(&self) -> bool {
        *self == Float::F64
    }
}

/// A controller built in its setup's precision ([`ControllerSetup::float`]),
/// stepped in `f64` by the simulation: the `f32` one through [`Narrowed`]
/// (each input rounded to the nearest `f32`, each output widened exactly).
// held inline like the `Any*` families: no heap in `no_std`
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyFloat {
    /// Built in `f64`.
    F64(AnyController<f64>),
    /// Built in `f32`.
    F32(Narrowed<AnyController<f32>>),
}

impl AnyFloat {
    /// Checks that the encoder its observer reads, if it has one, is the
    /// one `sensor` has ([`check_encoder`]).
    pub fn check_sensor<S: EncoderSensor + ?Sized>(&self, sensor: &S) -> Result<(), Error> {
        match self {
            AnyFloat::F64(c) => c.check_sensor(sensor),
            AnyFloat::F32(c) => c.0.check_sensor(sensor),
        }
    }

    /// The latched sensor fault of the supervision, if any.
    pub fn fault(&self) -> Option<observer::SensorFault> {
        match self {
            AnyFloat::F64(c) => c.fault(),
            AnyFloat::F32(c) => c.0.fault(),
        }
    }
    /// [`AnyController::clear_fault`].
    pub fn clear_fault(&mut self) {
        match self {
            AnyFloat::F64(c) => c.clear_fault(),
            AnyFloat::F32(c) => c.0.clear_fault(),
        }
    }
    /// [`AnyController::set_observer_bandwidth`].
    pub fn set_observer_bandwidth(&mut self, bandwidth: f64) -> Result<(), Error> {
        match self {
            AnyFloat::F64(c) => c.set_observer_bandwidth(bandwidth),
            AnyFloat::F32(c) => c.0.set_observer_bandwidth(bandwidth),
        }
    }
    /// The precision it was built in.
    pub fn float(&self) -> Float {
        match self {
            AnyFloat::F64(_) => Float::F64,
            AnyFloat::F32(_) => Float::F32,
        }
    }
}

impl Controller<f64> for AnyFloat {
    #[inline]
    fn step(&mut self, reference: &Reference<f64>, measurement: &Measurement<f64>) -> Output<f64> {
        match self {
            AnyFloat::F64(c) => c.step(reference, measurement),
            AnyFloat::F32(c) => c.step(reference, measurement),
        }
    }
    #[inline]
    fn applied(&mut self, u: f64) {
        match self {
            AnyFloat::F64(c) => c.applied(u),
            AnyFloat::F32(c) => c.applied(u),
        }
    }
    fn reset(&mut self) {
        match self {
            AnyFloat::F64(c) => c.reset(),
            AnyFloat::F32(c) => c.reset(),
        }
    }
    fn dt(&self) -> f64 {
        match self {
            AnyFloat::F64(c) => c.dt(),
            AnyFloat::F32(c) => c.dt(),
        }
    }
    fn u_max(&self) -> f64 {
        match self {
            AnyFloat::F64(c) => c.u_max(),
            AnyFloat::F32(c) => c.u_max(),
        }
    }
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
        Self {
            controller,
            model: ModelSpec::Paper,
            dt: defaults::dt(),
            u_max: defaults::u_max(),
            estimator: EstimatorSpec::default(),
            observer: None,
            supervision: None,
            shaper: None,
            float: Float::F64,
        }
    }

    /// The same setup built in the precision `float`.
    pub fn with_float(self, float: Float) -> Self {
        Self { float, ..self }
    }

    /// The same setup fed by the encoder observer `observer`.
    pub fn with_observer(self, observer: ObserverSpec) -> Self {
        Self {
            observer: Some(observer),
            ..self
        }
    }

    /// The same setup with its encoder supervised (`supervision`; the
    /// setup needs an observer to build).
    pub fn with_supervision(self, supervision: SupervisionSpec) -> Self {
        Self {
            supervision: Some(supervision),
            ..self
        }
    }

    /// The same setup with its set point shaped within the limits of
    /// `shaper` (see [`crate::setpoint`]).
    pub fn with_shaper(self, shaper: ShaperSpec) -> Self {
        Self {
            shaper: Some(shaper),
            ..self
        }
    }

    /// Checks that the encoder the observer expects is the one `sensor`
    /// has ([`check_encoder`]).
    pub fn check_sensor<S: EncoderSensor + ?Sized>(&self, sensor: &S) -> Result<(), Error> {
        match &self.observer {
            Some(obs) => {
                let (cpr, counter_bits) = obs.encoder_cpr_bits();
                check_encoder(
                    Encoder {
                        cpr,
                        counter_bits,
                        counter_modulus: obs.counter_modulus(),
                    },
                    sensor,
                )
            }
            None => Ok(()),
        }
    }

    /// The reaching bandwidth `omega_s` (rad/s) the observer's tuning rule
    /// refers to: `sqrt(kd Cn lambda1)` for a 2-SMC controller, the
    /// design's otherwise.
    fn omega_s(&self, cn: f64) -> f64 {
        let w = match self.controller.second_order() {
            Some(p) => num_traits::Float::sqrt(p.surface.kd * cn * p.lambda1),
            None => design().omega_s,
        };
        if w.is_finite() && w > 0.0 {
            w
        } else {
            design().omega_s
        }
    }

    /// Validates every parameter and builds the controller in `f64`. An
    /// `f32` setup ([`float`](Self::float)) is refused, naming `float`:
    /// build it with [`build_any`](Self::build_any) (or
    /// [`build_as`](Self::build_as)`::<f32>`).
    pub fn build(&self) -> Result<AnyController, Error> {
        if self.float != Float::F64 {
            return Err(Error::Inconsistent {
                name: "float",
                why: "the setup is f32: this path builds f64 controllers only (build_any \
                      builds either)",
            });
        }
        self.build_as::<f64>()
    }

    /// Validates every parameter and builds the controller in its
    /// precision ([`float`](Self::float)).
    pub fn build_any(&self) -> Result<AnyFloat, Error> {
        Ok(match self.float {
            Float::F64 => AnyFloat::F64(self.build_as::<f64>()?),
            Float::F32 => AnyFloat::F32(Narrowed(self.build_as::<f32>()?)),
        })
    }

    /// Validates every parameter and builds the controller in the
    /// precision `T`, whatever [`float`](Self::float) says: every number
    /// of the setup, and every number it derives in `f64` (the model's
    /// coefficients, the Ziegler-Nichols gains, the observer's bandwidth
    /// by its rule, Eker's implicit boundary layer), rounded to the
    /// nearest `T` where it reaches a constructor of `T`. This is the
    /// controller the firmware export writes for `T` (motor-plant's
    /// `export::to_rust`); in `f64` it is [`build`](Self::build)'s.
    pub fn build_as<T: crate::Real>(&self) -> Result<AnyController<T>, Error> {
        let model = self.model.model()?;
        let (dt, u_max) = (self.dt, self.u_max);
        let inner = self.controller.build_as::<T>(&model, dt, u_max)?;
        let feeds_forward = self.observer.is_some_and(|o| o.feed_forward());
        if feeds_forward
            && matches!(
                self.controller,
                ControllerSpec::Pid { .. } | ControllerSpec::PidZn { .. }
            )
        {
            return Err(Error::Inconsistent {
                name: "feed_forward",
                why: "the PID does not use the disturbance estimate (only the model-based \
                      controllers' equivalent control does): turn feed_forward off",
            });
        }
        let observer = match &self.observer {
            Some(o) => Some(o.build_as::<T>(&model, dt, self.omega_s(model.cn))?),
            None => None,
        };
        let supervisor = match (&self.supervision, &self.observer) {
            (Some(s), Some(o)) => Some(s.build_as::<T>(o, &model, u_max, dt)?),
            (Some(_), None) => {
                return Err(Error::Inconsistent {
                    name: "supervision",
                    why: "supervises an encoder observer's count: the setup has no observer",
                });
            }
            (None, _) => None,
        };
        let shaper = match &self.shaper {
            Some(s) => Some(s.build_as::<T>(dt)?),
            None => None,
        };
        Ok(AnyController {
            inner: WithEstimator::new(inner, self.estimator.build_as::<T>(dt)?),
            observer,
            feed_forward: feeds_forward,
            supervisor,
            shaper,
            u_applied: T::zero(),
        })
    }
}

/// Checks that `encoder`, what an encoder observer expects, is the one
/// `sensor` has (counts per revolution, and counter width or modulus): a
/// mismatch would scale every speed estimate silently, or wrap the count
/// where the observer does not. Error naming `sensor.encoder_cpr` (also
/// for a sensor without an encoder), `sensor.counter_modulus` (the
/// counters' moduli differ, one given) or `sensor.counter_bits`.
pub fn check_encoder<S: EncoderSensor + ?Sized>(encoder: Encoder, sensor: &S) -> Result<(), Error> {
    if sensor.encoder_cpr() != Some(encoder.cpr) {
        return Err(Error::Inconsistent {
            name: "sensor.encoder_cpr",
            why: "differs from the cpr of the controller's encoder observer (or the sensor has no encoder)",
        });
    }
    let modulus = encoder.counter_modulus;
    if (modulus.is_some() || sensor.counter_modulus().is_some())
        && sensor.counter_modulus() != modulus
    {
        return Err(Error::Inconsistent {
            name: "sensor.counter_modulus",
            why: "differs from the counter_modulus of the controller's encoder observer",
        });
    }
    if sensor.counter_bits() != encoder.counter_bits {
        return Err(Error::Inconsistent {
            name: "sensor.counter_bits",
            why: "differs from the counter_bits of the controller's encoder observer",
        });
    }
    Ok(())
}

/// A speed sensor with (or without) an encoder, as
/// [`ControllerSetup::check_sensor`] compares it with the setup's observer
/// (the plant crate's `SensorSpec` implements it).
pub trait EncoderSensor {
    /// Counts per revolution of its encoder, `None` without one.
    fn encoder_cpr(&self) -> Option<u32>;
    /// Width of its hardware counter, bits.
    fn counter_bits(&self) -> u8;
    /// Its counter's modulus when it is not `2^counter_bits` (default
    /// `None`).
    fn counter_modulus(&self) -> Option<u32> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Design;
    use crate::spec::*;
    use crate::{Discretisation, EquivalentForm, NominalModel, SecondOrderConfig};

    /// The model observer of a 65,536-count encoder on a 16-bit counter,
    /// its bandwidth by the tuning rule, without feed-forward.
    fn model_observer() -> ObserverSpec {
        ObserverSpec::Model {
            cpr: 65_536,
            counter_bits: 16,
            counter_modulus: None,
            bandwidth: None,
            feed_forward: false,
        }
    }

    /// The default setup's controller and estimator on the design `d`,
    /// built by hand.
    fn prrl_with_estimator(d: &Design<f64>) -> WithEstimator<BareController, AnyEstimator> {
        WithEstimator::new(
            ControllerSpec::prrl()
                .build(&d.spec.model, d.spec.dt, d.spec.u_max)
                .unwrap(),
            EstimatorSpec::default().build(d.spec.dt).unwrap(),
        )
    }

    /// The observer `setup` builds on the design `d`, built by hand.
    fn observer_of(setup: &ControllerSetup, d: &Design<f64>) -> AnyObserver {
        let model = d.spec.model;
        setup
            .observer
            .unwrap()
            .build(&model, d.spec.dt, setup.omega_s(model.cn))
            .unwrap()
    }

    /// Steps `any` and the stack built by hand on the count `count`
    /// towards `r`, checks they give the same output (sample `k`) and
    /// applies it to both.
    fn step_alike_on_count(
        any: &mut AnyController,
        stack: &mut impl Controller<f64>,
        r: &Reference<f64>,
        count: u32,
        k: impl core::fmt::Display,
    ) {
        let (a, b) = (
            any.step(r, &Measurement::count(count)),
            stack.step(r, &Measurement::count(count)),
        );
        assert_eq!(a, b, "sample {k}");
        any.applied(a.u);
        stack.applied(b.u);
    }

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
            assert!(o.status.contains(crate::Status::ESTIMATED_DERIVATIVE));
        }
    }

    /// An f32 setup: every example of every family builds in f32; `build`
    /// refuses it naming `float`, `build_any` builds the f32 controller,
    /// which steps as `build_as::<f32>` on the rounded inputs, and differs
    /// from the f64 one only by f32's rounding; JSON names the precision
    /// only when it is f32.
    #[test]
    fn an_f32_setup_builds_the_f32_controller() {
        for spec in ControllerSpec::examples() {
            let setup = ControllerSetup::new(spec);
            setup.build_as::<f32>().unwrap();
            if !matches!(
                spec,
                ControllerSpec::Pid { .. } | ControllerSpec::PidZn { .. }
            ) {
                setup
                    .with_observer(model_observer())
                    .with_supervision(SupervisionSpec::default())
                    .with_shaper(ShaperSpec {
                        v_max: 20.0,
                        a_max: 500.0,
                    })
                    .build_as::<f32>()
                    .unwrap();
            }
        }
        let setup = ControllerSetup::default().with_float(Float::F32);
        assert_eq!(setup.build().unwrap_err().name(), "float");
        let text = serde_json::to_string(&setup).unwrap();
        assert!(text.contains(r#""float":"f32""#), "{text}");
        assert_eq!(
            serde_json::from_str::<ControllerSetup>(&text).unwrap(),
            setup
        );
        let text = serde_json::to_string(&ControllerSetup::default()).unwrap();
        assert!(!text.contains("float"), "{text}");
        let AnyFloat::F32(mut any) = setup.build_any().unwrap() else {
            panic!("not built in f32");
        };
        let mut bare = setup.build_as::<f32>().unwrap();
        let mut wide = ControllerSetup::default().build().unwrap();
        let mut differ = false;
        for k in 0..500 {
            let y = 0.002 * k as f64 + 1e-11;
            let r = Reference::constant(1.0);
            let a = any.step(&r, &Measurement::speed(y));
            let b = bare.step(&Reference::constant(1.0f32), &Measurement::speed(y as f32));
            let w = wide.step(&r, &Measurement::speed(y));
            assert_eq!(a.u.to_bits(), f64::from(b.u).to_bits(), "sample {k}");
            assert_eq!(a.status, b.status);
            assert!(
                (a.u - w.u).abs() <= 1e-3 * 12.0,
                "sample {k}: {} vs {}",
                a.u,
                w.u
            );
            differ |= a.u != w.u;
        }
        assert!(
            differ,
            "the f32 controller gave the f64 one's bits throughout"
        );
    }

    /// In f32 each number reaches its constructor rounded to the nearest
    /// f32, as the firmware export writes it: the PRRL 2-SMC of the spec
    /// is the one built by hand from the rounded numbers, bit for bit; a
    /// number beyond f32's range is refused naming it.
    #[test]
    fn f32_builds_from_the_rounded_numbers() {
        let d = Design::<f64>::paper();
        let m = d.spec.model;
        let c = |x: f64| x as f32;
        let config = SecondOrderConfig {
            model: NominalModel::new(c(m.an), c(m.bn), c(m.cn)).unwrap(),
            kp: c(d.spec.kp),
            ki: c(d.spec.ki),
            kd: c(d.spec.kd),
            beta: c(d.beta),
            lambda1: c(d.lambda1),
            ks: c(d.ks),
            dt: c(d.spec.dt),
            u_max: c(d.spec.u_max),
            bumpless: true,
            on_surface: false,
            form: EquivalentForm::Derived,
        };
        let mut by_hand = WithEstimator::new(
            crate::Prrl2Smc::prrl(config, c(d.k), c(d.alpha), c(d.omega)).unwrap(),
            crate::FilteredDifference::new(c(d.spec.dt), c(1e-3)).unwrap(),
        );
        let mut built = ControllerSetup::default().build_as::<f32>().unwrap();
        for k in 0..300 {
            let m = Measurement::speed(0.004 * k as f32);
            let r = Reference::constant(1.0f32);
            assert_eq!(built.step(&r, &m), by_hand.step(&r, &m), "sample {k}");
        }
        let big = ControllerSetup::new(ControllerSpec::SuperTwisting {
            lc: 80.0,
            k1: 500.0,
            k2: 1e40,
            discretisation: Discretisation::Explicit,
        });
        assert!(big.build().is_ok());
        assert_eq!(big.build_as::<f32>().unwrap_err().name(), "k2");
    }

    #[test]
    fn any_controller_equals_the_concrete_one() {
        let d = Design::<f64>::paper();
        let mut concrete = crate::Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).unwrap();
        let mut any = ControllerSetup::default().build().unwrap();
        let mut implicit =
            crate::Prrl2SmcImplicit::prrl_implicit(d.second_order(), d.k, d.alpha, d.omega)
                .unwrap();
        let mut any_implicit = ControllerSetup::new(ControllerSpec::prrl_implicit())
            .build()
            .unwrap();
        let mut differ = false;
        for k in 0..100 {
            let m = Measurement::full(0.01 * k as f64, 3.0);
            let r = Reference::constant(1.0);
            let (a, b) = (any.step(&r, &m), concrete.step(&r, &m));
            assert_eq!(a, b);
            let (ai, bi) = (any_implicit.step(&r, &m), implicit.step(&r, &m));
            assert_eq!(ai, bi);
            differ |= ai.u_eq != a.u_eq;
        }
        assert!(
            differ,
            "the implicit law never differed from the explicit one"
        );
    }

    /// A shaped setup steps as the core's `Shaped` stack built by hand,
    /// bit for bit: on the measured speed (the shaper outside the
    /// estimator) and behind the model observer (the shaper inside
    /// `Observed`, anchored on the estimate), through a set-point step, a
    /// reset and a non-finite set point; JSON names it only when present,
    /// and a bad limit is refused naming it.
    #[test]
    fn shaped_setup_is_the_shaped_stack() {
        use crate::observer::Observed;
        use crate::setpoint::{Shaped, Shaper};
        let d = Design::<f64>::paper();
        let spec = ShaperSpec::designed(&d, 2.0).unwrap();
        let model = d.spec.model;
        let shaper = Shaper::new(spec.v_max, spec.a_max, d.spec.dt).unwrap();
        let set_point = |k: usize| match k {
            0..1500 => 1.0,
            1500..1510 => f64::NAN,
            1510..3000 => 2.0,
            _ => 0.5,
        };
        // on the measured speed, a first-order lag standing in for the motor
        let setup = ControllerSetup::default().with_shaper(spec);
        let mut any = setup.build().unwrap();
        let mut stack = Shaped::new(prrl_with_estimator(&d), shaper);
        let mut y = 0.0;
        for k in 0..4000 {
            if k == 3500 {
                any.reset();
                stack.reset();
            }
            let r = Reference::constant(set_point(k));
            let (a, b) = (
                any.step(&r, &Measurement::speed(y)),
                stack.step(&r, &Measurement::speed(y)),
            );
            assert_eq!(a, b, "sample {k}");
            y += d.spec.dt * (model.cn * a.u - model.bn * y) / 4.0;
        }
        // behind the model observer, on a count
        let setup = ControllerSetup::default()
            .with_observer(model_observer())
            .with_shaper(spec);
        let mut any = setup.build().unwrap();
        let shaped = Shaped::new(prrl_with_estimator(&d), shaper);
        let mut stack = Observed::new(shaped, observer_of(&setup, &d)).unwrap();
        let mut count = 0u32;
        for k in 0..3000 {
            count = count.wrapping_add((k / 10).min(109) as u32) & 0xFFFF;
            let r = Reference::constant(set_point(k));
            step_alike_on_count(&mut any, &mut stack, &r, count, k);
        }
        let text = serde_json::to_string(&ControllerSetup::default()).unwrap();
        assert!(!text.contains("shaper"), "{text}");
        let text = serde_json::to_string(&setup).unwrap();
        assert!(text.contains("\"shaper\":{\"v_max\""), "{text}");
        let back: ControllerSetup = serde_json::from_str(&text).unwrap();
        assert_eq!(back, setup);
        for (bad, name) in [
            (ShaperSpec { v_max: 0.0, ..spec }, "v_max"),
            (
                ShaperSpec {
                    a_max: f64::NAN,
                    ..spec
                },
                "a_max",
            ),
        ] {
            let e = ControllerSetup::default().with_shaper(bad).build();
            assert_eq!(e.unwrap_err().name(), name);
        }
    }

    /// A supervised setup steps as the core's `Supervised` stack built by
    /// hand, bit for bit, through a stuck count that latches the fault and
    /// past `clear_fault`; without an observer it is refused naming
    /// `supervision`; JSON names it only when present.
    #[test]
    fn supervised_setup_is_the_supervised_stack() {
        use crate::observer::{Encoder, Observed, SensorFault, Supervised, Supervisor};
        let d = Design::<f64>::paper();
        let setup = ControllerSetup::default()
            .with_observer(model_observer())
            .with_supervision(SupervisionSpec::default());
        let mut any = setup.build().unwrap();
        let enc = Encoder::new(65_536, 16).unwrap();
        let mut stack = Supervised::new(
            Observed::new(prrl_with_estimator(&d), observer_of(&setup, &d)).unwrap(),
            Supervisor::designed(&d, enc).unwrap(),
        );
        let r = Reference::constant(1.0);
        let mut count = 0u32;
        for k in 0..3000 {
            // up to 1000 rpm of a 65,536-count encoder (about 109 counts a
            // sample) within the drive's acceleration, frozen from sample
            // 1500 (the cable is off)
            if k < 1500 {
                count = count.wrapping_add((k / 10).min(109)) & 0xFFFF;
            }
            if k == 2500 {
                assert_eq!(any.fault(), Some(SensorFault::Stuck));
                any.clear_fault();
                stack.clear_fault();
            }
            step_alike_on_count(&mut any, &mut stack, &r, count, k);
        }
        let bare = ControllerSetup::default().with_supervision(SupervisionSpec::default());
        assert_eq!(bare.build().unwrap_err().name(), "supervision");
        let text = serde_json::to_string(&ControllerSetup::default()).unwrap();
        assert!(!text.contains("supervision"), "{text}");
        let text = serde_json::to_string(&setup).unwrap();
        let back: ControllerSetup = serde_json::from_str(&text).unwrap();
        assert_eq!(back, setup);
    }

    /// The discretisation is named in JSON only when it is not the
    /// default, so every explicit spec writes what it wrote without the
    /// field; the implicit one round-trips.
    #[test]
    fn discretisation_in_json() {
        let text = serde_json::to_string(&ControllerSpec::prrl()).unwrap();
        assert!(!text.contains("discretisation"), "{text}");
        let text = serde_json::to_string(&ControllerSpec::prrl_implicit()).unwrap();
        assert!(text.contains(r#""discretisation":"implicit""#), "{text}");
        let back: ControllerSpec = serde_json::from_str(&text).unwrap();
        assert_eq!(back, ControllerSpec::prrl_implicit());
        assert!(
            serde_json::from_str::<ControllerSpec>(
                r#"{"kind": "prrl", "discretisation": "trapezoidal"}"#
            )
            .is_err()
        );
    }

    /// Eker's implicit sign is the boundary layer of width `dt kd Cn ks`,
    /// bit for bit; a smooth switching function has no implicit form.
    #[test]
    fn implicit_eker_is_the_widened_layer() {
        let d = Design::<f64>::paper();
        let mut implicit = ControllerSpec::eker(SwitchingSpec::Sign);
        if let ControllerSpec::Eker { discretisation, .. } = &mut implicit {
            *discretisation = Discretisation::Implicit;
        }
        let phi = d.spec.dt * d.spec.kd * d.spec.model.cn * d.ks;
        let layer = ControllerSpec::eker(SwitchingSpec::Saturation { phi });
        let (mut a, mut b) = (
            ControllerSetup::new(implicit).build().unwrap(),
            ControllerSetup::new(layer).build().unwrap(),
        );
        for k in 0..200 {
            let m = Measurement::full(0.005 * k as f64, 2.0);
            let r = Reference::constant(1.0);
            assert_eq!(a.step(&r, &m), b.step(&r, &m));
        }
        assert_eq!(
            ControllerSetup::new(ControllerSpec::eker_tanh().implicit())
                .build()
                .unwrap_err()
                .name(),
            "discretisation"
        );
    }

    /// A law without an implicit step is refused, naming the parameter;
    /// the first-order SMC's boundary layer has one.
    #[test]
    fn implicit_needs_a_law_that_has_one() {
        let reaching = ReachingSpec::Exponential {
            eps: 2.0,
            q: 5.0,
            switching: SwitchingSpec::Tanh { omega: 0.5 },
        };
        let s = ControllerSetup::new(ControllerSpec::SmcReaching {
            lc: 80.0,
            reaching,
            discretisation: Discretisation::Implicit,
        });
        assert_eq!(s.build().unwrap_err().name(), "discretisation");
        let mut smc = ControllerSpec::smc();
        if let ControllerSpec::Smc { discretisation, .. } = &mut smc {
            *discretisation = Discretisation::Implicit;
        }
        let mut c = ControllerSetup::new(smc).build().unwrap();
        let o = c.step(&Reference::constant(1.0), &Measurement::full(0.0, 0.0));
        assert!(o.u.is_finite());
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
            discretisation: Discretisation::Explicit,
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
            discretisation: Discretisation::Explicit,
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
