//! Encoder observers as data: one entry per member of [`crate::observer`].

use crate::NominalModel;
use crate::observer::{self, Encoder, EncoderObserver, Estimate, ModelObserver, TrackingObserver};

family! {
    /// An encoder observer that feeds the controller from the raw count (see
    /// [`crate::observer`]). The encoder (`cpr`, `counter_bits`,
    /// `counter_modulus`) is the
    /// firmware's knowledge of its hardware and must match the scenario's
    /// sensor ([`ControllerSetup::check_sensor`](super::ControllerSetup::check_sensor)).
    pub enum ObserverSpec;
    /// A built encoder observer.
    pub enum AnyObserver: EncoderObserver;
    build(model: &NominalModel<f64>, dt: f64, omega_s: f64);
    dispatch {
        #[inline(always)]
        mut fn update(count: u32) -> Estimate<T>;
        #[inline(always)]
        mut fn apply(u: T);
        mut fn init(count: u32, y: T);
        mut fn reset();
        ref fn estimate() -> Estimate<T>;
        ref fn is_started() -> bool;
        ref fn dt() -> T;
    }

    /// Tracking observer (PLL): position, speed, acceleration, triple pole.
    Tracking {
        /// Counts per revolution (after x4 decoding).
        cpr: u32,
        /// Width of the hardware counter, bits.
        #[serde(default = "d_counter_bits")]
        counter_bits: u8,
        /// The counter's modulus when it is not `2^counter_bits` (an
        /// auto-reload register at `counter_modulus - 1`), in
        /// `[2, 2^counter_bits]`; `None` (absent from JSON):
        /// `2^counter_bits`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        counter_modulus: Option<u32>,
        /// Bandwidth, rad/s; `None`: the tuning rule,
        /// `min(1000, 0.25 / dt)`.
        #[serde(default)]
        bandwidth: Option<f64>,
    } => TrackingObserver<T> = TrackingObserver::new(
        encoder(cpr, counter_bits, counter_modulus)?,
        T::c(dt),
        T::c(tracking_bandwidth(bandwidth, dt)),
    )?, example Self::Tracking { cpr: 4096, counter_bits: 16, counter_modulus: None, bandwidth: None };
    /// Model-based extended state observer on the setup's nominal model.
    Model {
        /// Counts per revolution (after x4 decoding).
        cpr: u32,
        /// Width of the hardware counter, bits.
        #[serde(default = "d_counter_bits")]
        counter_bits: u8,
        /// The counter's modulus when it is not `2^counter_bits` (an
        /// auto-reload register at `counter_modulus - 1`), in
        /// `[2, 2^counter_bits]`; `None` (absent from JSON):
        /// `2^counter_bits`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        counter_modulus: Option<u32>,
        /// Bandwidth, rad/s; `None`: the tuning rule,
        /// `min(2 omega_s, 0.25 / dt)` with `omega_s = sqrt(kd Cn lambda1)`
        /// of a 2-SMC controller (the design's reaching bandwidth for the
        /// others).
        #[serde(default)]
        bandwidth: Option<f64>,
        /// Feed the disturbance estimate forward into the equivalent
        /// control (see [`crate::observer::Observed`]); default off.
        #[serde(default)]
        feed_forward: bool,
    } => ModelObserver<T> = ModelObserver::new(
        &super::model_as(model)?,
        encoder(cpr, counter_bits, counter_modulus)?,
        T::c(dt),
        T::c(model_bandwidth(bandwidth, omega_s, dt)),
    )?, example Self::Model { cpr: 4096, counter_bits: 32, counter_modulus: None, bandwidth: Some(300.0), feed_forward: true };
}

fn d_counter_bits() -> u8 {
    32
}

/// The encoder of the fields `cpr`, `counter_bits` and `counter_modulus`;
/// the error names the invalid one.
fn encoder(
    cpr: u32,
    counter_bits: u8,
    counter_modulus: Option<u32>,
) -> Result<Encoder, crate::Error> {
    Encoder {
        cpr,
        counter_bits,
        counter_modulus,
    }
    .validated()
}

/// The bandwidth of a tracking observer: `given`, or the tuning rule.
fn tracking_bandwidth(given: Option<f64>, dt: f64) -> f64 {
    given.unwrap_or_else(|| observer::tracking::default_bandwidth(dt))
}

/// The bandwidth of a model observer: `given`, or the tuning rule.
fn model_bandwidth(given: Option<f64>, omega_s: f64, dt: f64) -> f64 {
    given.unwrap_or_else(|| observer::model::default_bandwidth(omega_s, dt))
}

impl<T: crate::Real> AnyObserver<T> {
    /// The encoder it reads.
    pub fn encoder(&self) -> Encoder {
        match self {
            AnyObserver::Tracking(o) => o.encoder(),
            AnyObserver::Model(o) => o.encoder(),
        }
    }

    /// Live re-tuning of the bandwidth (rad/s), the estimate kept: the
    /// member's `set_bandwidth`; on an error (naming `bandwidth`) nothing
    /// changes.
    pub fn set_bandwidth(&mut self, bandwidth: T) -> Result<(), crate::Error> {
        match self {
            AnyObserver::Tracking(o) => o.set_bandwidth(bandwidth),
            AnyObserver::Model(o) => o.set_bandwidth(bandwidth),
        }
    }
}

impl ObserverSpec {
    /// The same spec with its bandwidth given (rad/s).
    pub fn with_bandwidth(mut self, bw: f64) -> Self {
        match &mut self {
            ObserverSpec::Tracking { bandwidth, .. } | ObserverSpec::Model { bandwidth, .. } => {
                *bandwidth = Some(bw);
            }
        }
        self
    }

    /// The counts per revolution and counter width of the encoder it
    /// expects, unchecked.
    pub fn encoder_cpr_bits(&self) -> (u32, u8) {
        match *self {
            ObserverSpec::Tracking {
                cpr, counter_bits, ..
            }
            | ObserverSpec::Model {
                cpr, counter_bits, ..
            } => (cpr, counter_bits),
        }
    }

    /// The counter modulus of the encoder it expects (`None`:
    /// `2^counter_bits`), unchecked.
    pub fn counter_modulus(&self) -> Option<u32> {
        match *self {
            ObserverSpec::Tracking {
                counter_modulus, ..
            }
            | ObserverSpec::Model {
                counter_modulus, ..
            } => counter_modulus,
        }
    }

    /// The same observer on a counter of `modulus` counts (`None`:
    /// `2^counter_bits`), unchecked.
    pub fn with_counter_modulus(self, modulus: Option<u32>) -> Self {
        let mut s = self;
        match &mut s {
            ObserverSpec::Tracking {
                counter_modulus, ..
            }
            | ObserverSpec::Model {
                counter_modulus, ..
            } => *counter_modulus = modulus,
        }
        s
    }

    /// The encoder it expects. Errors: those of [`Encoder::validated`]
    /// (naming `cpr`, `counter_bits` or `counter_modulus`).
    pub fn encoder(&self) -> Result<Encoder, crate::Error> {
        let (cpr, bits) = self.encoder_cpr_bits();
        encoder(cpr, bits, self.counter_modulus())
    }

    /// The bandwidth given, or that of the tuning rule for sample period
    /// `dt` and reaching bandwidth `omega_s` (rad/s).
    pub fn bandwidth(&self, dt: f64, omega_s: f64) -> f64 {
        match *self {
            ObserverSpec::Tracking { bandwidth, .. } => tracking_bandwidth(bandwidth, dt),
            ObserverSpec::Model { bandwidth, .. } => model_bandwidth(bandwidth, omega_s, dt),
        }
    }

    /// Whether the disturbance estimate is fed forward.
    pub fn feed_forward(&self) -> bool {
        matches!(
            self,
            ObserverSpec::Model {
                feed_forward: true,
                ..
            }
        )
    }
}

/// Encoder supervision of a setup with an observer
/// ([`crate::observer::supervision`]): the limits follow from the setup's
/// model, input limit, sample period and encoder, and the disturbance
/// bound `dmax`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisionSpec {
    /// Disturbance bound `Dmax`, krpm/s^2 (default the design's, 800).
    pub dmax: f64,
}

impl Default for SupervisionSpec {
    fn default() -> Self {
        Self {
            dmax: super::defaults::dmax(),
        }
    }
}

impl SupervisionSpec {
    /// The supervisor of the encoder `observer` reads, for the `model`, the
    /// input limit `u_max` (V) and the sample period `dt` (s).
    pub fn build(
        &self,
        observer: &ObserverSpec,
        model: &crate::NominalModel<f64>,
        u_max: f64,
        dt: f64,
    ) -> Result<observer::Supervisor<f64>, crate::Error> {
        self.build_as(observer, model, u_max, dt)
    }

    /// [`build`](Self::build) in the precision `T` (each number rounded to
    /// the nearest `T`, the model's coefficients too).
    pub fn build_as<T: crate::Real>(
        &self,
        observer: &ObserverSpec,
        model: &crate::NominalModel<f64>,
        u_max: f64,
        dt: f64,
    ) -> Result<observer::Supervisor<T>, crate::Error> {
        observer::Supervisor::from_numbers(
            &super::model_as(model)?,
            T::c(self.dmax),
            T::c(u_max),
            observer.encoder()?,
            T::c(dt),
        )
    }
}
