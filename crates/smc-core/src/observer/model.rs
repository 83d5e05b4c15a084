//! Model-based observer: an extended state observer on the nominal model,
//! driven by the applied command and corrected by the encoder count.
//!
//! The model, with the shaft position `theta` (counts) added and the
//! lumped disturbance `D` taken as a constant state:
//!
//! ```text
//! theta' = c y          (c = cpr RPM_PER_UNIT / 60 counts per krpm s)
//! y''    = -An y' - Bn y + Cn u + D
//! D'     = 0
//! ```
//!
//! discretised exactly for a command held over each sample (the matrix
//! exponential of the augmented system, computed once at construction),
//! with the four poles of the error dynamics at `exp(-bandwidth dt)`
//! (exact placement, see [`super::count_observer`]). Because `D` is
//! estimated, a constant mismatch between the model and the plant
//! (friction, a load, wrong coefficients) leaves no bias on the speed and
//! acceleration estimates; the estimate of `D` itself is reported in
//! [`Estimate::d`](super::Estimate::d).
//!
//! **Tuning rule.** The bandwidth is `RATIO` = 2 times the reaching
//! bandwidth `omega_s` of the design ([`crate::design`]): the observer is
//! twice as fast as the loop it feeds, the same time-scale separation the
//! design uses between the sliding error and the reaching dynamics (320
//! rad/s for the paper's design), capped at `0.25 / dt`.
//! [`ModelObserver::designed`] applies it.

use super::count_observer::CountObserver;
use super::{Encoder, EncoderObserver, Estimate, linalg};
use crate::design::Design;
use crate::error::{Error, Result};
use crate::model::NominalModel;
use crate::real::Real;

/// Observer bandwidth over the design's reaching bandwidth `omega_s`.
pub const RATIO: f64 = 2.0;

/// The rule's bandwidth (rad/s) for reaching bandwidth `omega_s` (rad/s)
/// at sample period `dt` (s): `min(RATIO omega_s, 0.25 / dt)`.
pub fn default_bandwidth(omega_s: f64, dt: f64) -> f64 {
    (RATIO * omega_s).min(0.25 / dt)
}

/// `(F, G, L)` of [`matrices`].
pub(crate) type Matrices = ([[f64; 4]; 4], [f64; 4], [f64; 4]);

/// The observer's matrices in `f64`, per sample in scaled states: the
/// transition `F`, the input `G` and the gain `L` that puts the four poles
/// at `p`, for the model `(an, bn, cn)` seen through `cpr` counts per
/// revolution at sample period `dt` (s). A `const fn`, shared by the
/// run-time and the compile-time constructions (which so agree bit for
/// bit).
pub(crate) const fn matrices(
    an: f64,
    bn: f64,
    cn: f64,
    cpr: u32,
    dt: f64,
    p: f64,
) -> Result<Matrices> {
    // Counts per sample per krpm.
    let c = (cpr as f64) * crate::RPM_PER_UNIT / 60.0 * dt;
    // The continuous model in samples as the time unit, with the input as
    // a fifth, constant state.
    let mut m = [[0.0; 5]; 5];
    m[0][1] = 1.0;
    m[1][2] = 1.0;
    m[2][1] = -bn * dt * dt;
    m[2][2] = -an * dt;
    m[2][3] = 1.0;
    m[2][4] = c * cn * dt * dt;
    let bad_dt = Error::OutOfRange {
        name: "dt",
        range: "a sample period at which the model can be discretised",
    };
    if !(m[2][1].abs() <= 1e5 && m[2][2].abs() <= 1e5 && m[2][4].is_finite()) {
        return Err(bad_dt);
    }
    let Some(e) = linalg::expm(&m) else {
        return Err(bad_dt);
    };
    let mut f = [[0.0; 4]; 4];
    let mut g = [0.0; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < 4 {
            f[i][j] = e[i][j];
            j += 1;
        }
        g[i] = e[i][4];
        i += 1;
    }
    let Some(l) = linalg::current_observer_gain(&f, p) else {
        return Err(Error::OutOfRange {
            name: "bandwidth",
            range: "a bandwidth whose gains are finite",
        });
    };
    Ok((f, g, l))
}

/// Extended state observer on the nominal model (see the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelObserver<T> {
    pub(crate) core: CountObserver<T, 4>,
    pub(crate) model: NominalModel<T>,
    pub(crate) bandwidth: T,
    pub(crate) encoder: Encoder,
}

impl<T: Real> ModelObserver<T> {
    /// An observer of `model` through `encoder` at sample period `dt` (s)
    /// with its four poles at `bandwidth` (rad/s).
    ///
    /// Errors: those of [`NominalModel::new`] for the model; those of
    /// [`TrackingObserver::new`](super::TrackingObserver::new) for `dt`
    /// and `bandwidth`; [`Error::OutOfRange`] naming `dt` when the model
    /// cannot be discretised at `dt` (`An dt` or `Bn dt^2` beyond 1e5).
    ///
    /// The body is [`new_const`](ModelObserver::<f32>::new_const)'s.
    pub fn new(model: &NominalModel<T>, encoder: Encoder, dt: T, bandwidth: T) -> Result<Self> {
        T::model_observer(model, encoder, dt, bandwidth)
    }

    /// `exp(-bandwidth dt)` in `f64`, the pole every error mode of the
    /// observer is placed at, as every construction computes it
    /// ([`crate::math::exp`](fn@crate::math::exp), correctly rounded, the same on every
    /// platform and in `const` evaluation).
    pub fn pole(bandwidth: T, dt: T) -> f64 {
        super::discrete_pole(bandwidth, dt)
    }

    /// The observer of a design: its model and sample period, and the
    /// bandwidth of the tuning rule, [`default_bandwidth`]`(omega_s, dt)`.
    pub fn designed(design: &Design<T>, encoder: Encoder) -> Result<Self> {
        let dt = design.spec.dt;
        let bw = default_bandwidth(design.omega_s.to_f64_lossless(), dt.to_f64_lossless());
        Self::new(&design.spec.model, encoder, dt, T::c(bw))
    }

    /// The nominal model.
    pub fn model(&self) -> NominalModel<T> {
        self.model
    }

    /// The bandwidth, rad/s.
    pub fn bandwidth(&self) -> T {
        self.bandwidth
    }

    /// Live re-tuning: the four poles moved to `bandwidth` (rad/s), the
    /// estimate kept. The observer becomes the one [`new`](Self::new)
    /// builds at `bandwidth` (the same gains, bit for bit) holding this
    /// one's state, so the next estimate continues from the last; the
    /// error then decays at the new rate. On an error (those of `new`,
    /// naming `bandwidth`) nothing changes. It runs the construction
    /// (the model's matrix exponential and the pole placement, in `f64`),
    /// so on a microcontroller call it between interrupts, not from one.
    pub fn set_bandwidth(&mut self, bandwidth: T) -> Result<()> {
        let mut fresh = Self::new(&self.model, self.encoder, self.core.dt, bandwidth)?;
        fresh.core.take_state(&self.core);
        *self = fresh;
        Ok(())
    }

    /// The encoder.
    pub fn encoder(&self) -> Encoder {
        self.encoder
    }

    /// The correction gains per count of innovation (position, speed,
    /// acceleration, disturbance; in counts and counts per sample,
    /// sample^2, sample^3).
    pub fn gains(&self) -> [T; 4] {
        self.core.gain()
    }
}

impl<T: Real> ModelObserver<T> {
    super::count_observer::update_other!();
}

impl<T: Real> EncoderObserver<T> for ModelObserver<T> {
    #[inline]
    fn update(&mut self, count: u32) -> Estimate<T> {
        if self.core.is_running() {
            return self.core.update_running(count);
        }
        self.update_other(count)
    }
    #[inline]
    fn apply(&mut self, u: T) {
        self.core.apply(u);
    }
    fn init(&mut self, count: u32, y: T) {
        self.core.init(count, y);
    }
    fn reset(&mut self) {
        self.core.reset();
    }
    fn estimate(&self) -> Estimate<T> {
        self.core.estimate()
    }
    fn is_started(&self) -> bool {
        self.core.is_started()
    }
    fn dt(&self) -> T {
        self.core.dt()
    }
}
