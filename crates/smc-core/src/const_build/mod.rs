//! Construction in `const` context: a controller in a `static`, or built
//! in a `const` item, from numbers validated while the firmware compiles.
//!
//! The generic constructors (`new`, `prrl`, ...) cannot run in a `const`:
//! they are generic over [`Real`](crate::Real), whose methods are trait
//! methods, and the 2-SMC's surface needs `exp_m1`. So every type a
//! 2-SMC is built from has a `new_const` for `f32` and for `f64`: the body
//! its `new` runs (see below), so that it returns the same value, and the
//! same [`Error`] for the same bad number; so do the model observer
//! ([`ModelObserver::new_const`](crate::ModelObserver::<f32>::new_const)),
//! the filtered difference
//! ([`FilteredDifference::new_const`](crate::FilteredDifference::<f32>::new_const))
//! and the wrapper that feeds a 2-SMC from the observer
//! (`Observed::new_const`, for a [`SecondOrderSmc`] and a
//! [`ModelObserver`]), and the set-point shaper
//! ([`Shaper::new_const`](crate::setpoint::Shaper::<f32>::new_const)). The transcendental numbers of a construction are
//! arguments, computed offline: `exp_m1(-beta dt)` of the surface filter
//! (by [`Design::exp_m1_beta_dt`](crate::Design::exp_m1_beta_dt), or
//! `smc.Design.to_rust(..., form="const")` in Python), the observer's pole
//! `exp(-bandwidth dt)` ([`ModelObserver::pole`](crate::ModelObserver::pole))
//! and the estimator's `exp(-dt / tau)`; each is checked against a series
//! evaluated by the compiler, so that a stale or mistyped value fails the
//! build instead of detuning the loop. Given the value the target's own
//! math library returns, the controller is the one `new` builds there,
//! bit for bit (`PartialEq`, tested on the host and on the Cortex-M4F).
//!
//! ```
//! use smc_core::{EquivalentForm, NominalModel, Prrl2SmcSqrt, SecondOrderConfig, SqrtRate, Tanh};
//!
//! // the designed defaults (`Design::<f32>::paper()`), written out
//! const CONFIG: SecondOrderConfig<f32> = SecondOrderConfig {
//!     model: NominalModel { an: 118.1633, bn: 783.57623, cn: 644.0997 },
//!     kp: 40.0, ki: 2.0, kd: 0.5, beta: 160.0,
//!     lambda1: 79.49081, ks: 1.4904526, dt: 1e-4, u_max: 12.0,
//!     bumpless: true, on_surface: false, form: EquivalentForm::Derived,
//! };
//! // exp_m1(-beta dt) = exp_m1(-0.016), as the target computes it
//! const EM1: f32 = -0.01587268;
//! static CONTROLLER: Prrl2SmcSqrt<f32> = match Prrl2SmcSqrt::<f32>::new_const(
//!     &CONFIG,
//!     EM1,
//!     match SqrtRate::<f32>::new_const(20.0) { Ok(r) => smc_core::ReachingTerm(r), Err(e) => e.fail_build() },
//!     match Tanh::<f32>::new_const(1.5000001) { Ok(w) => w, Err(e) => e.fail_build() },
//! ) {
//!     Ok(c) => c,
//!     Err(e) => e.fail_build(),
//! };
//! let mut c = CONTROLLER; // a copy to step
//! # use smc_core::{Controller, Measurement, Reference};
//! let o = c.step(&Reference::constant(1.0), &Measurement::full(0.0, 0.0));
//! assert!(o.u.is_finite());
//! ```
//!
//! (The precision is named, `Tanh::<f32>::new_const`: each precision has
//! its own `new_const`.) A bad number is a compile error that names the
//! parameter (here `evaluation panicked: omega`):
//!
//! ```compile_fail,E0080
//! use smc_core::Tanh;
//! const W: Tanh<f32> = match Tanh::<f32>::new_const(-50.0) { Ok(w) => w, Err(e) => e.fail_build() };
//! ```
//!
//! # One body per constructor
//!
//! Each of these types has one constructor body per precision, a
//! `const fn` written once for `f32` and `f64` by a macro in this module:
//! `new_const` is that body, and the generic run-time `new` reaches it
//! through [`Real`](crate::Real), whose sealed supertrait
//! `PerPrecision` (implemented here for `f32` and `f64`, and nowhere
//! else) forwards each constructor to the body of its precision. So the
//! two constructions agree by construction: the same checks, in the same
//! order, the same errors, the same arithmetic in the same precision. A
//! body cannot be generic (the arithmetic of [`Real`](crate::Real) is
//! trait methods, which a `const fn` cannot call), and checks written
//! once over `f64` alone would still leave two bodies to keep in step;
//! hence the dispatch. The rules themselves are the `const fn`s of
//! [`check`](crate::error::check), over `f64`.
//!
//! The one difference is where a transcendental number comes from. The
//! run-time constructor computes it (`exp_m1`, `exp`) with the build's
//! math library before the body runs, and the body takes it as it is;
//! `new_const` takes it as an argument, and the body first checks it
//! against the compiler's own series evaluation. And the 2-SMC's body
//! builds the controller without its equivalent-control term and
//! switching function, which are put in last: a `const fn` cannot drop a
//! value of a generic type on its error path, and the run-time `new`
//! takes terms and functions that need not be `Copy`.
//!
//! The macro also holds the bodies of the parts that have no `new_const`
//! of their own: the plant parameters of the model-based controllers, the
//! PID surface, the count observer (and the check of its rate) and the
//! tracking observer, so that these too are written once.

use crate::controller::common::{FaultGuard, Inputs, Plant};
use crate::controller::second_order::{
    EquivalentForm, SecondOrderConfig, SecondOrderSmc, SecondOrderState, check_on_surface,
};
use crate::controller::{DEFAULT_FAULT_HOLD_STEPS, FaultPolicy};
use crate::derivative::{FilteredDifference, WithEstimator};
use crate::error::check::{
    finite_f64, finite_reciprocal_f64, non_negative_f64, open_interval_f64, positive_f64,
    same_period_f64,
};
use crate::error::{Error, Result};
use crate::model::NominalModel;
use crate::observer::count_observer::{CountObserver, IDLE, MODULAR};
use crate::observer::model::matrices;
use crate::observer::tracking::TrackingObserver;
use crate::observer::{Encoder, ModelObserver, Observed, PERIODS_DIFFER, counter, linalg};
use crate::reaching::{Implicit, PowerRate, SqrtRate};
use crate::setpoint::{Shaped, Shaper};
use crate::surface::{PidSurface, PidSurfaceState};
use crate::switching::Tanh;

/// `?` for a `Result` in const context, where `?` is not available: the
/// `Ok` value, or a return of the `Err`.
macro_rules! const_try {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(e) => return Err(e),
        }
    };
}

/// `exp(x) - 1` in `f64`, by the compiler: halve `x` until `|x| <= 1/4`,
/// sum the Taylor series to 18 terms (truncation below 1e-17 relative),
/// and double back with `expm1(2y) = expm1(y) (expm1(y) + 2)`. Within a
/// few ulp of the true value for the arguments a sample period gives;
/// used only to check a value computed elsewhere.
pub(crate) const fn exp_m1(x: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    if x < -50.0 {
        return -1.0;
    }
    let mut y = x;
    let mut halvings = 0;
    while y > 0.25 || y < -0.25 {
        y *= 0.5;
        halvings += 1;
    }
    // y + y^2/2! + ... + y^18/18!, Horner from the top
    let mut sum = 0.0;
    let mut k = 18;
    while k >= 1 {
        sum = y / (k as f64) * (1.0 + sum);
        k -= 1;
    }
    while halvings > 0 {
        sum *= sum + 2.0;
        halvings -= 1;
    }
    sum
}

/// A value computed offline must agree with the compiler's evaluation
/// `want` to `rel` (relative): [`Error::OutOfRange`] naming `name`
/// otherwise.
pub(crate) const fn agrees(name: &'static str, got: f64, want: f64, rel: f64) -> Result<()> {
    const_try!(finite_f64(name, got));
    let diff = if got > want { got - want } else { want - got };
    let mag = if want < 0.0 { -want } else { want };
    if diff <= rel * mag {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            name,
            range: "the value the configuration implies (computed offline from the same numbers)",
        })
    }
}

/// A transcendental number a constructor body takes ready-made, and where
/// it was computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Transcendental<T> {
    /// By the build's math library, for the run-time constructor: taken
    /// as it is.
    Computed(T),
    /// Offline, passed to a `new_const`: checked by the body against the
    /// compiler's evaluation ([`agrees`]).
    Offline(T),
}

impl<T: Copy> Transcendental<T> {
    /// The number.
    pub(crate) const fn value(self) -> T {
        match self {
            Transcendental::Computed(v) | Transcendental::Offline(v) => v,
        }
    }
    /// Whether the body checks it.
    pub(crate) const fn is_offline(self) -> bool {
        matches!(self, Transcendental::Offline(_))
    }
}

impl Error {
    /// Fails the build: for the `Err` arm of a `const` or `static`
    /// initialiser, so that a bad number is a compile error whose message
    /// is the name of the parameter (`evaluation panicked: lambda1`).
    /// Called at run time it panics, so keep it to `const` contexts (the
    /// run-time constructors return the error instead).
    pub const fn fail_build(self) -> ! {
        match self {
            Error::NonFinite(name) | Error::NotPositive(name) | Error::Negative(name) => {
                panic!("{}", name)
            }
            Error::OutOfRange { name, .. } | Error::Inconsistent { name, .. } => {
                panic!("{}", name)
            }
            #[cfg(feature = "formula")]
            Error::Formula(_) => panic!("formula"),
        }
    }
}

/// The dispatch from the generic constructors to the bodies of one
/// precision (see the [module docs](super)).
pub(crate) mod dispatch {
    use super::*;

    /// The constructor bodies of one precision, for the generic
    /// constructors: a supertrait of [`Real`](crate::Real), implemented
    /// for `f32` and `f64` only. Each method forwards to the body of its
    /// type; a transcendental argument is the value the run-time
    /// constructor computed.
    pub trait PerPrecision: Sized {
        /// [`NominalModel::new`].
        fn nominal_model(an: Self, bn: Self, cn: Self) -> Result<NominalModel<Self>>;
        /// [`SqrtRate::new`].
        fn sqrt_rate(k: Self) -> Result<SqrtRate<Self>>;
        /// [`PowerRate::new`].
        fn power_rate(k: Self, alpha: Self) -> Result<PowerRate<Self>>;
        /// [`Implicit::new`] without its law.
        fn implicit(dt: Self) -> Result<Implicit<(), Self>>;
        /// [`Tanh::new`].
        fn tanh_switching(omega: Self) -> Result<Tanh<Self>>;
        /// The parameters every model-based controller shares.
        fn plant(model: NominalModel<Self>, dt: Self, u_max: Self) -> Result<Plant<Self>>;
        /// [`PidSurface::new`], given `exp_m1(-beta dt)`.
        fn pid_surface(
            gains: [Self; 3],
            beta: Self,
            dt: Self,
            exp_m1_beta_dt: Self,
        ) -> Result<PidSurface<Self>>;
        /// [`SecondOrderSmc::new`] without its term and switching
        /// function, given `exp_m1(-beta dt)`.
        fn second_order(
            config: &SecondOrderConfig<Self>,
            exp_m1_beta_dt: Self,
        ) -> Result<SecondOrderSmc<Self, (), ()>>;
        /// [`ModelObserver::new`], given the pole `exp(-bandwidth dt)`.
        fn model_observer(
            model: &NominalModel<Self>,
            encoder: Encoder,
            dt: Self,
            bandwidth: Self,
            pole: f64,
        ) -> Result<ModelObserver<Self>>;
        /// [`TrackingObserver::new`], given the pole `exp(-bandwidth dt)`.
        fn tracking_observer(
            encoder: Encoder,
            dt: Self,
            bandwidth: Self,
            pole: f64,
        ) -> Result<TrackingObserver<Self>>;
        /// [`FilteredDifference::new`], given the pole `exp(-dt / tau)`
        /// (`0` for `tau = 0`).
        fn filtered_difference(dt: Self, tau: Self, pole: Self)
        -> Result<FilteredDifference<Self>>;
        /// [`Shaper::new`].
        fn shaper(v_max: Self, a_max: Self, dt: Self) -> Result<Shaper<Self>>;
    }
}

mod bodies;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::second_order::{Prrl2SmcSqrt, ReachingTerm};
    use crate::{Controller, Design, Measurement, Real, Reference};

    #[test]
    fn exp_m1_series_matches_the_library() {
        for x in [
            -1e-12, -1e-4, -1e-3, -0.0123, -0.25, -0.26, -1.0, -3.7, -20.0, -49.9, 1e-5, 0.3, 2.0,
        ] {
            let want = num_traits::Float::exp_m1(x);
            let got = exp_m1(x);
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                "{x}: {got} vs {want}"
            );
        }
        assert_eq!(exp_m1(-60.0), -1.0);
        assert!(exp_m1(f64::NAN).is_nan());
    }

    #[test]
    fn agrees_names_the_parameter() {
        assert!(agrees("e", -1.0e-3, -1.0e-3, 1e-9).is_ok());
        assert_eq!(
            agrees("exp_m1_beta_dt", -1.1e-3, -1.0e-3, 1e-5),
            Err(Error::OutOfRange {
                name: "exp_m1_beta_dt",
                range: "the value the configuration implies (computed offline from the same numbers)"
            })
        );
        assert_eq!(
            agrees("exp_m1_beta_dt", f64::NAN, -1.0e-3, 1e-5),
            Err(Error::NonFinite("exp_m1_beta_dt"))
        );
    }

    /// The designed 2-SMC, its observer and the wrapper built by the
    /// compiler's path equal the run-time ones and step alike; a stale
    /// transcendental number is the error naming it.
    fn const_equals_runtime<T: Real>(
        build: impl Fn(&SecondOrderConfig<T>, T) -> Result<Prrl2SmcSqrt<T>>,
        observer: impl Fn(&NominalModel<T>, Encoder, T, T, f64) -> Result<ModelObserver<T>>,
        observed: impl Fn(
            Prrl2SmcSqrt<T>,
            ModelObserver<T>,
        ) -> Result<Observed<Prrl2SmcSqrt<T>, ModelObserver<T>>>,
    ) {
        let d = Design::<T>::paper();
        let c = d.second_order();
        let em1 = (-c.beta * c.dt).exp_m1();
        let mut k = build(&c, em1).unwrap();
        let mut r = Prrl2SmcSqrt::<T>::prrl_sqrt(c, T::c(20.0), T::c(50.0)).unwrap();
        assert_eq!(k, r);
        for n in 0..200 {
            let m = Measurement::full(T::c(f64::from(n) * 0.004), T::c(0.3));
            let rf = Reference::constant(T::one());
            assert_eq!(k.step(&rf, &m), r.step(&rf, &m));
        }
        let stale = (-c.beta * T::c(1e-3)).exp_m1();
        assert!(matches!(
            build(&c, stale),
            Err(Error::OutOfRange {
                name: "exp_m1_beta_dt",
                ..
            })
        ));
        let (enc, bw) = (Encoder::new(65_536, 16).unwrap(), T::c(320.0));
        let pole = ModelObserver::<T>::pole(bw, c.dt);
        let obs = observer(&d.spec.model, enc, c.dt, bw, pole).unwrap();
        assert_eq!(
            obs,
            ModelObserver::new(&d.spec.model, enc, c.dt, bw).unwrap()
        );
        let stale = ModelObserver::<T>::pole(T::c(300.0), c.dt);
        assert!(matches!(
            observer(&d.spec.model, enc, c.dt, bw, stale),
            Err(Error::OutOfRange { name: "pole", .. })
        ));
        let ctrl = build(&c, em1).unwrap();
        assert_eq!(
            observed(ctrl, obs).unwrap(),
            Observed::new(ctrl, obs).unwrap()
        );
        let slow = ModelObserver::new(&d.spec.model, enc, T::c(2e-4), bw).unwrap();
        assert_eq!(observed(ctrl, slow).err(), Observed::new(ctrl, slow).err());
    }

    macro_rules! const_equals_runtime {
        ($name:ident, $t:ty) => {
            #[test]
            fn $name() {
                const_equals_runtime::<$t>(
                    |c, em1| {
                        let term = ReachingTerm(SqrtRate::<$t>::new_const(20.0)?);
                        let w = Tanh::<$t>::new_const(50.0)?;
                        Prrl2SmcSqrt::<$t>::new_const(c, em1, term, w)
                    },
                    |m, enc, dt, bw, pole| ModelObserver::<$t>::new_const(m, enc, dt, bw, pole),
                    |c, o| Observed::<Prrl2SmcSqrt<$t>, ModelObserver<$t>>::new_const(c, o),
                );
                let (dt, tau) = (1e-4, 2e-4);
                let pole = crate::derivative::filtered::pole::<$t>(dt, tau);
                assert_eq!(
                    FilteredDifference::<$t>::new_const(dt, tau, pole),
                    FilteredDifference::<$t>::new(dt, tau)
                );
                assert!(matches!(
                    FilteredDifference::<$t>::new_const(dt, 0.0, pole),
                    Err(Error::OutOfRange { name: "pole", .. })
                ));
            }
        };
    }
    const_equals_runtime!(const_equals_runtime_f32, f32);
    const_equals_runtime!(const_equals_runtime_f64, f64);

    /// The implicit PRRL 2-SMC from the const constructors equals
    /// `prrl_implicit` and steps alike; a bad period is the error of
    /// `Implicit::new`.
    macro_rules! implicit_const_equals_runtime {
        ($name:ident, $t:ty) => {
            #[test]
            fn $name() {
                use crate::Prrl2SmcImplicit;
                use crate::reaching::ReachingLaw;
                let c = Design::<$t>::paper().second_order();
                let em1 = (-c.beta * c.dt).exp_m1();
                let build = || -> Result<Prrl2SmcImplicit<$t>> {
                    let law = PowerRate::<$t>::new_const(20.0, 0.5)?;
                    let term = ReachingTerm(Implicit::<_, $t>::new_const(law, c.dt)?);
                    Prrl2SmcImplicit::<$t>::new_const(&c, em1, term, Tanh::<$t>::new_const(50.0)?)
                };
                let mut k = build().unwrap();
                let mut r = Prrl2SmcImplicit::<$t>::prrl_implicit(c, 20.0, 0.5, 50.0).unwrap();
                assert_eq!(k, r);
                for n in 0..200 {
                    let m = Measurement::full(n as $t * 0.004, 0.3);
                    let rf = Reference::constant(1.0);
                    assert_eq!(k.step(&rf, &m), r.step(&rf, &m));
                }
                let law = PowerRate::<$t>::new_const(20.0, 0.3).unwrap();
                let (a, b) = (
                    Implicit::<_, $t>::new_const(law, 1e-4),
                    Implicit::new(law, 1e-4),
                );
                assert_eq!(a, b);
                assert_eq!(a.unwrap().rate(0.7), b.unwrap().rate(0.7));
                for dt in [0.0, -1e-4, <$t>::NAN, <$t>::INFINITY] {
                    assert_eq!(
                        Implicit::<_, $t>::new_const(law, dt),
                        Implicit::new(law, dt)
                    );
                    assert!(Implicit::<_, $t>::new_const(law, dt).is_err());
                }
            }
        };
    }
    implicit_const_equals_runtime!(implicit_const_equals_runtime_f32, f32);
    implicit_const_equals_runtime!(implicit_const_equals_runtime_f64, f64);
}
