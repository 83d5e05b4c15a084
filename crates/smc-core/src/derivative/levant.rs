//! Levant's robust exact differentiator, first order (Levant 1998,
//! "Robust exact differentiation via sliding mode technique").
//!
//! For a signal `f` whose derivative is Lipschitz with constant `L`
//! (`|f''| <= L`):
//!
//! ```text
//! z0' = -lambda1 L^(1/2) |z0 - f|^(1/2) sign(z0 - f) + z1
//! z1' = -lambda0 L sign(z0 - f)
//! ```
//!
//! After a finite-time transient `z0 = f` and `z1 = f'` exactly in
//! continuous time. The standard gains are `lambda1 = 1.5`,
//! `lambda0 = 1.1`.
//!
//! Discretisation (this crate's choice; Levant states the method in
//! continuous time): explicit Euler at `h = dt / substeps`, with the sample
//! `f[k]` held over the `substeps` sub-steps. With sampling the accuracy is
//! `|z0 - f| ~ L dt^2` and `|z1 - f'| ~ L dt`, so `z1` chatters with an
//! amplitude of the order of `lambda0 L dt`; sub-steps shrink the Euler
//! error of the square-root term but not this sampling limit. The estimate
//! returned is `z1` after the step of the current sample.

use super::DerivativeEstimator;
use crate::error::{Error, Result, check};
use crate::real::{Real, sign, sqrt};

/// Default `lambda1` (gain of the square-root term), Levant 1998.
pub const LAMBDA1: f64 = 1.5;
/// Default `lambda0` (gain of the discontinuous term), Levant 1998.
pub const LAMBDA0: f64 = 1.1;

/// First-order robust exact differentiator (see the
/// [module documentation](self)).
///
/// ```
/// use smc_core::derivative::{DerivativeEstimator, levant::Levant};
/// // L = 4 krpm/s^2, dt = 0.1 s, one sub-step.
/// let mut d = Levant::<f64>::new(4.0, 0.1).unwrap();
/// assert_eq!(d.update(0.0), 0.0); // z0 = 0, z1 = 0
/// // z0 - f = -1: z1 += 0.1 * 1.1 * 4 = 0.44
/// assert!((d.update(1.0) - 0.44).abs() < 1e-12);
/// let mut d = Levant::<f32>::new(4.0, 0.1).unwrap();
/// d.update(0.0);
/// assert!((d.update(1.0) - 0.44).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levant<T> {
    dt: T,
    l: T,
    lambda1: T,
    lambda0: T,
    substeps: u16,
    /// `h = dt / substeps`, s.
    h: T,
    /// `lambda1 L^(1/2)`.
    k1: T,
    /// `lambda0 L`.
    k0: T,
    z0: T,
    z1: T,
    started: bool,
}

impl<T: Real> Levant<T> {
    /// The differentiator with the standard gains
    /// (`lambda1 = 1.5`, `lambda0 = 1.1`) and one Euler step per sample.
    ///
    /// `l`: Lipschitz constant `L` of `f'`, i.e. a bound of `|f''|`, in
    /// units of `f` per s^2 (krpm/s^2 for a speed), `> 0`.
    /// `dt`: sample period, s, `> 0`.
    ///
    /// Errors: [`Error::NonFinite`] or [`Error::NotPositive`] naming `l`
    /// or `dt`.
    pub fn new(l: T, dt: T) -> Result<Self> {
        Self::with_gains(l, dt, T::c(LAMBDA1), T::c(LAMBDA0), 1)
    }

    /// The differentiator with explicit gains `lambda1`, `lambda0`
    /// (dimensionless, `> 0`) and `substeps` Euler steps per sample
    /// (`1..=u16::MAX`).
    ///
    /// Errors: as [`Levant::new`], plus [`Error::NonFinite`] or
    /// [`Error::NotPositive`] naming `lambda1`, `lambda0`, and
    /// [`Error::OutOfRange`] naming `substeps` when it is 0.
    pub fn with_gains(l: T, dt: T, lambda1: T, lambda0: T, substeps: u16) -> Result<Self> {
        let l = check::positive("l", l)?;
        let dt = check::positive("dt", dt)?;
        let lambda1 = check::positive("lambda1", lambda1)?;
        let lambda0 = check::positive("lambda0", lambda0)?;
        if substeps == 0 {
            return Err(Error::OutOfRange {
                name: "substeps",
                range: "[1, 65535]",
            });
        }
        let h = dt / T::c(f64::from(substeps));
        let k1 = lambda1 * l.sqrt();
        let k0 = lambda0 * l;
        // Products of finite positive numbers may still overflow.
        check::finite("l", k0)?;
        Ok(Self {
            dt,
            l,
            lambda1,
            lambda0,
            substeps,
            h,
            k1,
            k0,
            z0: T::zero(),
            z1: T::zero(),
            started: false,
        })
    }

    /// The Lipschitz constant `L`, units of `f` per s^2.
    pub fn lipschitz(&self) -> T {
        self.l
    }

    /// The gains `(lambda1, lambda0)`.
    pub fn gains(&self) -> (T, T) {
        (self.lambda1, self.lambda0)
    }

    /// Euler sub-steps per sample.
    pub fn substeps(&self) -> u16 {
        self.substeps
    }

    /// The state `(z0, z1)`: the estimate of `f` (units of `f`) and of `f'`
    /// (units of `f` per s).
    pub fn state(&self) -> (T, T) {
        (self.z0, self.z1)
    }
}

impl<T: Real> DerivativeEstimator<T> for Levant<T> {
    /// Feeds `f = y` and returns `z1`, the estimate of `y'` (units of `y`
    /// per s). The first sample after construction or reset initialises
    /// `z0 = y`, `z1 = 0` and returns 0. A non-finite `y` (or a step whose
    /// result would not be finite) leaves the state untouched and returns
    /// the last estimate.
    fn update(&mut self, y: T) -> T {
        if !super::steps_on(self, y) {
            return self.z1;
        }
        let (mut z0, mut z1) = (self.z0, self.z1);
        for _ in 0..self.substeps {
            let sigma = z0 - y;
            let sg = sign(sigma);
            let dz0 = -self.k1 * sqrt(sigma.abs()) * sg + z1;
            let dz1 = -self.k0 * sg;
            z0 = z0 + self.h * dz0;
            z1 = z1 + self.h * dz1;
        }
        if z0.is_finite() && z1.is_finite() {
            self.z0 = z0;
            self.z1 = z1;
        }
        self.z1
    }

    super::tracked_state_methods!(z0, z1);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::assert_close as close;

    /// L = 4 (sqrt L = 2), dt = 0.1, lambda1 = 1.5, lambda0 = 1.1, so
    /// k1 = 3, k0 = 4.4. Samples f = 0, 1, 1:
    ///   k=0: init z0 = 0, z1 = 0, output 0
    ///   k=1: sigma = -1:   dz0 = 3 * 1 + 0 = 3,          dz1 = 4.4
    ///        z0 = 0.3, z1 = 0.44
    ///   k=2: sigma = -0.7: dz0 = 3 sqrt(0.7) + 0.44 = 2.949935...,
    ///        dz1 = 4.4;  z0 = 0.5949935, z1 = 0.88
    ///   k=3: sigma = -0.4050065: dz0 = 3 * 0.6364012 + 0.88 = 2.7892036
    ///        z0 = 0.8739139, z1 = 1.32
    fn hand_steps<T: Real>(tol: f64) {
        let mut d = Levant::<T>::new(T::c(4.0), T::c(0.1)).unwrap();
        assert_eq!(d.update(T::zero()), T::zero());
        close(d.update(T::one()), 0.44, tol);
        close(d.state().0, 0.3, tol);
        close(d.update(T::one()), 0.88, tol);
        let z0 = 0.3 + 0.1 * (3.0 * 0.7_f64.sqrt() + 0.44);
        close(d.state().0, z0, tol);
        close(d.update(T::one()), 1.32, tol);
        let z0 = z0 + 0.1 * (3.0 * (1.0 - z0).sqrt() + 0.88);
        close(d.state().0, z0, tol);
    }

    crate::real::test_in_f32_and_f64! {
        hand_computed_steps => hand_steps(1e-6, 1e-14);
    }

    /// Two sub-steps of h = 0.05 on the sample f = 1 after z0 = z1 = 0:
    ///   1: sigma = -1:   z0 = 0.05 * 3 = 0.15,                 z1 = 0.22
    ///   2: sigma = -0.85: z0 = 0.15 + 0.05 (3 sqrt(0.85) + 0.22), z1 = 0.44
    fn substeps<T: Real>(tol: f64) {
        let mut d = Levant::<T>::with_gains(T::c(4.0), T::c(0.1), T::c(1.5), T::c(1.1), 2).unwrap();
        d.update(T::zero());
        close(d.update(T::one()), 0.44, tol);
        close(
            d.state().0,
            0.15 + 0.05 * (3.0 * 0.85_f64.sqrt() + 0.22),
            tol,
        );
    }

    crate::real::test_in_f32_and_f64! {
        hand_computed_substeps => substeps(1e-6, 1e-14);
    }

    /// f = A sin(w t) with A = 1 krpm, w = 2 pi 5 rad/s, so
    /// |f''| <= A w^2 = 987 krpm/s^2; L = 1.2 A w^2 to have margin. At
    /// dt = 1e-4 s the sampling bound L dt is about 0.12 krpm/s against an
    /// amplitude A w = 31.4 krpm/s. After a 0.1 s transient the error
    /// stays within 0.5 krpm/s (about 4 L dt; 0.256 observed). The start is
    /// bumpless: z1 starts at 0 and overshoots the amplitude by less than
    /// 10 % (0.4 % observed).
    fn sine<T: Real>(offset: f64, tol: f64) {
        let (amp, w, dt) = (1.0, 2.0 * core::f64::consts::PI * 5.0, 1e-4);
        let l = 1.2 * amp * w * w;
        let mut d = Levant::<T>::new(T::c(l), T::c(dt)).unwrap();
        let mut worst = 0.0_f64;
        let mut peak = 0.0_f64;
        for k in 0..4000 {
            let t = dt * k as f64;
            let z1 = d
                .update(T::c(offset + amp * (w * t).sin()))
                .to_f64_lossless();
            if k == 0 {
                assert_eq!(z1, 0.0);
            }
            peak = peak.max(z1.abs());
            if t > 0.1 {
                worst = worst.max((z1 - amp * w * (w * t).cos()).abs());
            }
        }
        assert!(worst < tol, "worst error {worst}");
        assert!(peak < 1.1 * amp * w, "peak {peak}");
    }

    #[test]
    fn sine_converges_to_cosine() {
        sine::<f64>(0.0, 0.5);
        sine::<f64>(1.5, 0.5);
        // f32 at an offset of 1.5 krpm: ulp 1.2e-7 over dt = 1e-4 adds
        // little, since the differentiator integrates rather than divides.
        sine::<f32>(1.5, 0.5);
    }

    fn faults<T: Real>() {
        let fresh = Levant::<T>::new(T::c(10.0), T::c(0.01)).unwrap();
        let mut d = crate::derivative::assert_non_finite_samples_keep_state(fresh, T::infinity());
        // a step that overflows is rejected
        let mut big = Levant::<T>::new(T::c(10.0), T::c(0.01)).unwrap();
        big.update(-T::max_value());
        let s = big.state();
        big.update(T::max_value());
        assert!(big.state().0.is_finite() && big.state().1.is_finite());
        assert_eq!(big.state(), s);
        d.init(T::one(), T::c(3.0));
        assert_eq!(d.state(), (T::one(), T::c(3.0)));
    }

    crate::real::test_in_f32_and_f64! {
        non_finite_samples_keep_state => faults;
    }

    #[test]
    fn invalid_parameters() {
        assert_eq!(Levant::new(0.0, 0.1).unwrap_err(), Error::NotPositive("l"));
        assert_eq!(
            Levant::new(f32::NAN, 0.1).unwrap_err(),
            Error::NonFinite("l")
        );
        assert_eq!(
            Levant::new(1.0, -0.1).unwrap_err(),
            Error::NotPositive("dt")
        );
        assert_eq!(
            Levant::new(1.0_f32, f32::INFINITY).unwrap_err(),
            Error::NonFinite("dt")
        );
        assert_eq!(
            Levant::with_gains(1.0, 0.1, 0.0, 1.1, 1).unwrap_err(),
            Error::NotPositive("lambda1")
        );
        assert_eq!(
            Levant::with_gains(1.0, 0.1, 1.5, -1.0, 1).unwrap_err(),
            Error::NotPositive("lambda0")
        );
        assert_eq!(
            Levant::with_gains(1.0, 0.1, 1.5, 1.1, 0).unwrap_err(),
            Error::OutOfRange {
                name: "substeps",
                range: "[1, 65535]"
            }
        );
        assert_eq!(
            Levant::new(f32::MAX, 0.1).unwrap_err(),
            Error::NonFinite("l")
        );
    }
}
