//! Construction in `const` context: a controller in a `static`, or built
//! in a `const` item, from numbers validated while the firmware compiles.
//!
//! The generic constructors (`new`, `prrl`, ...) cannot run in a `const`:
//! they are generic over [`Real`](crate::Real), whose methods are trait
//! methods. So every type a 2-SMC is built from has a `new_const` for
//! `f32` and for `f64`: the body
//! its `new` runs (see below), so that it returns the same value, and the
//! same [`Error`] for the same bad number; so do the model observer
//! ([`ModelObserver::new_const`](crate::ModelObserver::<f32>::new_const)),
//! the filtered difference
//! ([`FilteredDifference::new_const`](crate::FilteredDifference::<f32>::new_const))
//! and the wrapper that feeds a 2-SMC from the observer
//! (`Observed::new_const`, for a [`SecondOrderSmc`] and a
//! [`ModelObserver`]), and the set-point shaper
//! ([`Shaper::new_const`](crate::setpoint::Shaper::<f32>::new_const)),
//! and the designed speed loop
//! ([`PrrlSpeedLoop::new_const`](crate::speed_loop::PrrlSpeedLoop::<f32>::new_const),
//! from a [`LoopDesign`](crate::speed_loop::LoopDesign)), and the encoder
//! supervisor
//! ([`Limits::from_numbers_const`](crate::observer::Limits::<f32>::from_numbers_const),
//! [`Supervisor::new_const`](crate::Supervisor::<f32>::new_const),
//! `Supervised::new_const`). The
//! transcendental numbers of a construction (`exp_m1(-beta dt)` of the
//! surface filter, the observer's pole `exp(-bandwidth dt)`, the
//! estimator's `exp(-dt / tau)`) are computed in the body by the
//! `const fn`s of [`crate::math::exp`](mod@crate::math::exp), which the run-time constructor
//! runs too: the controller is the one `new` builds, bit for bit, on every
//! platform (`PartialEq`, tested on the host and on the Cortex-M4F).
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
//! static CONTROLLER: Prrl2SmcSqrt<f32> = match Prrl2SmcSqrt::<f32>::new_const(
//!     &CONFIG,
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
//! The 2-SMC's body builds the controller without its equivalent-control
//! term and switching function, which are put in last: a `const fn` cannot drop a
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
    finite_reciprocal_f64, non_negative_f64, open_interval_f64, positive_f64, same_period_f64,
};
use crate::error::{Error, Result};
use crate::model::NominalModel;
use crate::observer::count_observer::{CountObserver, IDLE, MODULAR};
use crate::observer::model::matrices;
use crate::observer::tracking::TrackingObserver;
use crate::observer::{
    Encoder, Limits, ModelObserver, Observed, PERIODS_DIFFER, Supervised, Supervisor, counter,
    linalg,
};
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
    /// type.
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
        /// [`PidSurface::new`].
        fn pid_surface(gains: [Self; 3], beta: Self, dt: Self) -> Result<PidSurface<Self>>;
        /// [`SecondOrderSmc::new`] without its term and switching
        /// function.
        fn second_order(config: &SecondOrderConfig<Self>) -> Result<SecondOrderSmc<Self, (), ()>>;
        /// The same for a re-tuning of a controller on `surface`: its
        /// decay is reused when `beta` and `dt` are unchanged.
        fn second_order_on(
            config: &SecondOrderConfig<Self>,
            surface: &PidSurface<Self>,
        ) -> Result<SecondOrderSmc<Self, (), ()>>;
        /// [`ModelObserver::new`].
        fn model_observer(
            model: &NominalModel<Self>,
            encoder: Encoder,
            dt: Self,
            bandwidth: Self,
        ) -> Result<ModelObserver<Self>>;
        /// [`TrackingObserver::new`].
        fn tracking_observer(
            encoder: Encoder,
            dt: Self,
            bandwidth: Self,
        ) -> Result<TrackingObserver<Self>>;
        /// [`FilteredDifference::new`].
        fn filtered_difference(dt: Self, tau: Self) -> Result<FilteredDifference<Self>>;
        /// [`Shaper::new`].
        fn shaper(v_max: Self, a_max: Self, dt: Self) -> Result<Shaper<Self>>;
        /// [`Limits::from_numbers`].
        fn supervisor_limits(
            model: &NominalModel<Self>,
            dmax: Self,
            u_max: Self,
            encoder: Encoder,
            dt: Self,
        ) -> Result<Limits<Self>>;
        /// [`Supervisor::new`].
        fn supervisor(limits: Limits<Self>, encoder: Encoder) -> Result<Supervisor<Self>>;
        /// The square root a step takes (`crate::real::sqrt`).
        fn sqrt_step(self) -> Self;
    }
}

mod bodies;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::second_order::{Prrl2SmcSqrt, ReachingTerm};
    use crate::{Controller, Design, Measurement, Real, Reference};

    /// The designed 2-SMC, its observer and the wrapper built by the
    /// compiler's path equal the run-time ones and step alike.
    fn const_equals_runtime<T: Real>(
        build: impl Fn(&SecondOrderConfig<T>) -> Result<Prrl2SmcSqrt<T>>,
        observer: impl Fn(&NominalModel<T>, Encoder, T, T) -> Result<ModelObserver<T>>,
        observed: impl Fn(
            Prrl2SmcSqrt<T>,
            ModelObserver<T>,
        ) -> Result<Observed<Prrl2SmcSqrt<T>, ModelObserver<T>>>,
    ) {
        let d = Design::<T>::paper();
        let c = d.second_order();
        let mut k = build(&c).unwrap();
        let mut r = Prrl2SmcSqrt::<T>::prrl_sqrt(c, T::c(20.0), T::c(50.0)).unwrap();
        assert_eq!(k, r);
        for n in 0..200 {
            let m = Measurement::full(T::c(f64::from(n) * 0.004), T::c(0.3));
            let rf = Reference::constant(T::one());
            assert_eq!(k.step(&rf, &m), r.step(&rf, &m));
        }
        let (enc, bw) = (Encoder::new(65_536, 16).unwrap(), T::c(320.0));
        let obs = observer(&d.spec.model, enc, c.dt, bw).unwrap();
        assert_eq!(
            obs,
            ModelObserver::new(&d.spec.model, enc, c.dt, bw).unwrap()
        );
        for bad in [T::zero(), T::c(2.1e4), T::nan()] {
            assert_eq!(
                observer(&d.spec.model, enc, c.dt, bad),
                ModelObserver::new(&d.spec.model, enc, c.dt, bad)
            );
        }
        let ctrl = build(&c).unwrap();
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
                    |c| {
                        let term = ReachingTerm(SqrtRate::<$t>::new_const(20.0)?);
                        let w = Tanh::<$t>::new_const(50.0)?;
                        Prrl2SmcSqrt::<$t>::new_const(c, term, w)
                    },
                    |m, enc, dt, bw| ModelObserver::<$t>::new_const(m, enc, dt, bw),
                    |c, o| Observed::<Prrl2SmcSqrt<$t>, ModelObserver<$t>>::new_const(c, o),
                );
                for (dt, tau) in [(1e-4, 2e-4), (1e-4, 0.0), (0.0, 1e-3), (1e-4, -1.0)] {
                    assert_eq!(
                        FilteredDifference::<$t>::new_const(dt, tau),
                        FilteredDifference::<$t>::new(dt, tau)
                    );
                }
            }
        };
    }
    const_equals_runtime!(const_equals_runtime_f32, f32);
    const_equals_runtime!(const_equals_runtime_f64, f64);

    /// A re-tuning's build, which reuses the surface's decay when `beta`
    /// and `dt` are unchanged, is the fresh build, and refuses alike.
    fn reused_surface_is_the_fresh_one<T: Real>() {
        let c = Design::<T>::paper().second_order();
        let old = T::second_order(&c).unwrap();
        let mut changes = [c; 6];
        changes[0].lambda1 = T::c(60.0);
        changes[1].kp = T::c(55.0);
        changes[2].beta = T::c(170.0);
        changes[3].dt = T::c(2e-4);
        changes[4].kd = -T::one();
        changes[5].ki = T::nan();
        for c2 in &changes {
            assert_eq!(
                T::second_order_on(c2, &old.surface),
                T::second_order(c2),
                "{c2:?}"
            );
        }
    }

    #[test]
    fn reused_surface_is_the_fresh_one_f32_f64() {
        reused_surface_is_the_fresh_one::<f32>();
        reused_surface_is_the_fresh_one::<f64>();
    }

    /// The encoder supervisor in a `static`, built by the compiler from
    /// the paper design's numbers, is `Supervisor::designed`; the
    /// supervised loop around it too; and the detection time is the one
    /// the platform's `cbrt` gives over a sweep of designs.
    #[test]
    fn a_static_supervisor_is_the_designed_one() {
        const ENC: Encoder = Encoder {
            cpr: 65_536,
            counter_bits: 16,
            counter_modulus: None,
        };
        const MODEL: NominalModel<f32> = NominalModel {
            an: 118.163_3,
            bn: 783.576_23,
            cn: 644.099_7,
        };
        static SUP: Supervisor<f32> =
            match Limits::<f32>::from_numbers_const(&MODEL, 800.0, 12.0, ENC, 1e-4) {
                Ok(l) => match Supervisor::<f32>::new_const(l, ENC) {
                    Ok(s) => s,
                    Err(e) => e.fail_build(),
                },
                Err(e) => e.fail_build(),
            };
        let d = Design::<f32>::paper();
        assert_eq!(d.spec.model, MODEL);
        assert_eq!(SUP, Supervisor::designed(&d, ENC).unwrap());
        let c = d.second_order();
        let ctl = Prrl2SmcSqrt::<f32>::prrl_sqrt(c, 20.0, 1.5).unwrap();
        let obs = ModelObserver::<f32>::new(&MODEL, ENC, 1e-4, 320.0).unwrap();
        let observed = Observed::new(ctl, obs).unwrap();
        assert_eq!(
            Supervised::<_, _, f32>::new_const(observed, SUP),
            Supervised::new(observed, Supervisor::designed(&d, ENC).unwrap())
        );
        // the refusals of the run-time path
        for (dmax, u_max, dt) in [(-1.0, 12.0, 1e-4), (800.0, 2.0, 1e-4), (800.0, 12.0, 0.0)] {
            assert_eq!(
                Limits::<f64>::from_numbers_const(&NominalModel::paper(), dmax, u_max, ENC, dt),
                Limits::from_numbers(&NominalModel::paper(), dmax, u_max, ENC, dt)
            );
            assert!(Limits::from_numbers(&NominalModel::paper(), dmax, u_max, ENC, dt).is_err());
        }
        let mut bad = Limits::<f64>::designed(&Design::paper(), ENC).unwrap();
        bad.detect_steps = 0;
        assert_eq!(
            Supervisor::<f64>::new_const(bad, ENC),
            Err(Error::NotPositive("detect_steps"))
        );
        // the detection time with the platform's cube root
        let m = NominalModel::<f64>::paper();
        let mut checked = 0;
        for i in 0..2000 {
            let dmax = 10.0 + f64::from(i) * 1.7;
            let dt = 2e-5 * (1.0 + f64::from(i % 37));
            let Ok(l) = Limits::from_numbers(&m, dmax, 12.0, ENC, dt) else {
                continue;
            };
            let cs = 65_536.0 * crate::RPM_PER_UNIT / 60.0;
            let a = m.cn * (2.0 * dmax / m.cn) - dmax;
            let want = (num_traits::Float::cbrt(81.0 / (cs * a)) / dt).ceil();
            assert_eq!(f64::from(l.detect_steps), want, "dmax {dmax} dt {dt}");
            checked += 1;
        }
        assert!(checked > 1500, "{checked}");
    }

    /// A controller in a `static`, built by the compiler, equals the one
    /// built at run time from the same numbers: the decays of the sample
    /// period are computed by the same `const fn` in both.
    #[test]
    fn a_static_is_the_run_time_build() {
        const C: SecondOrderConfig<f32> = SecondOrderConfig {
            model: NominalModel {
                an: 118.163_3,
                bn: 783.576_2,
                cn: 644.099_7,
            },
            kp: 40.0,
            ki: 2.0,
            kd: 0.5,
            beta: 160.0,
            lambda1: 79.490_81,
            ks: 1.490_452_6,
            dt: 1e-4,
            u_max: 12.0,
            bumpless: true,
            on_surface: false,
            form: crate::controller::second_order::EquivalentForm::Derived,
        };
        static S: Prrl2SmcSqrt<f32> = match Prrl2SmcSqrt::<f32>::new_const(
            &C,
            match SqrtRate::<f32>::new_const(20.0) {
                Ok(r) => ReachingTerm(r),
                Err(e) => e.fail_build(),
            },
            match Tanh::<f32>::new_const(1.5) {
                Ok(w) => w,
                Err(e) => e.fail_build(),
            },
        ) {
            Ok(c) => c,
            Err(e) => e.fail_build(),
        };
        let run_time = Prrl2SmcSqrt::<f32>::prrl_sqrt(C, 20.0, 1.5).unwrap();
        assert_eq!(S, run_time);
        assert_eq!(
            S.surface().decay.to_bits(),
            (1.0 + crate::math::exp_m1_f32(-0.016)).to_bits()
        );
    }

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
                let build = || -> Result<Prrl2SmcImplicit<$t>> {
                    let law = PowerRate::<$t>::new_const(20.0, 0.5)?;
                    let term = ReachingTerm(Implicit::<_, $t>::new_const(law, c.dt)?);
                    Prrl2SmcImplicit::<$t>::new_const(&c, term, Tanh::<$t>::new_const(50.0)?)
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
