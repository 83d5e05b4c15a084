//! `y'` estimators as data: one entry per member of [`crate::derivative`].

use crate::derivative::{DerivativeEstimator, FilteredDifference, Levant};

family! {
    /// How `y'` is estimated when the scenario does not measure it.
    pub enum EstimatorSpec;
    /// A built estimator.
    pub enum AnyEstimator: DerivativeEstimator;
    build(dt: f64);
    dispatch {
        #[inline(always)]
        mut fn update(y: T) -> T;
        mut fn init(y: T, y_dot: T) ;
        mut fn reset() ;
        ref fn estimate() -> T;
        ref fn is_started() -> bool;
        ref fn dt() -> T;
    }

    /// Backward difference through a first-order low-pass.
    FilteredDifference {
        /// Filter time constant, s (0: plain difference).
        tau: f64,
    } => FilteredDifference<T> = FilteredDifference::new(T::c(dt), T::c(tau))?,
        example Self::FilteredDifference { tau: 1e-3 };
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
    } => Levant<T> = Levant::with_gains(T::c(l), T::c(dt), T::c(lambda1), T::c(lambda0), substeps)?,
        example Self::levant(2000.0);
}

fn levant_lambda1() -> f64 {
    crate::derivative::levant::LAMBDA1
}

fn levant_lambda0() -> f64 {
    crate::derivative::levant::LAMBDA0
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
