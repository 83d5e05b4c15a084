//! Construction in `const` context: a controller in a `static`, or built
//! in a `const` item, from numbers validated while the firmware compiles.
//!
//! The generic constructors (`new`, `prrl`, ...) cannot run in a `const`:
//! they are generic over [`Real`](crate::Real), whose methods are trait
//! methods, and the 2-SMC's surface needs `exp_m1`. So every type a
//! 2-SMC is built from has a `new_const` for `f32` and for `f64`, which
//! performs the same checks as its `new`, in the same order, and returns
//! the same [`Error`] for the same bad number; so do the model observer
//! ([`ModelObserver::new_const`](crate::ModelObserver::<f32>::new_const),
//! whose matrices come from the same `const fn` as at run time) and the
//! wrapper that feeds a 2-SMC from it (`Observed::new_const`, for a
//! [`SecondOrderSmc`] and a [`ModelObserver`]).
//! The observer's one transcendental number is its pole `exp(-bandwidth
//! dt)` ([`ModelObserver::pole`](crate::ModelObserver::pole)), an
//! argument checked the same way. The one number of a 2-SMC that needs a
//! transcendental function, `exp_m1(-beta dt)` of the surface filter, is
//! an argument: computed offline (by
//! [`Design::exp_m1_beta_dt`](crate::Design::exp_m1_beta_dt), or `smc.Design.to_rust(...,
//! form="const")` in Python) and checked here against a series evaluated
//! by the compiler, so that a stale or mistyped value fails the build
//! instead of detuning the loop. Given the value the target's own `exp_m1`
//! returns, the controller is the one `new` builds there, bit for bit
//! (`PartialEq`, tested on the host and on the Cortex-M4F).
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

use crate::controller::common::{FaultGuard, Inputs, Plant};
use crate::controller::second_order::{
    EquivalentForm, SecondOrderConfig, SecondOrderSmc, SecondOrderState, check_on_surface,
};
use crate::controller::{DEFAULT_FAULT_HOLD_STEPS, FaultPolicy};
use crate::derivative::{FilteredDifference, WithEstimator};
use crate::error::{Error, Result};
use crate::model::NominalModel;
use crate::observer::count_observer::CountObserver;
use crate::observer::model::matrices;
use crate::observer::{Encoder, ModelObserver, Observed};
use crate::reaching::{PowerRate, SqrtRate};
use crate::surface::{PidSurface, PidSurfaceState};
use crate::switching::Tanh;

/// `match` on a `Result` in const context, where `?` is not available.
/// The controller's sample period `a` and the observer's `b` (s) agree to
/// 1e-9 relative, else [`Error::Inconsistent`] naming `dt`.
const fn same_dt(a: f64, b: f64) -> Result<()> {
    let diff = if a > b { a - b } else { b - a };
    let mag = if a > b { a } else { b };
    if diff > 1e-9 * mag {
        return Err(Error::Inconsistent {
            name: "dt",
            why: "the observer's sample period differs from the controller's",
        });
    }
    Ok(())
}

macro_rules! const_try {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(e) => return Err(e),
        }
    };
}

/// `x` must be finite (checked in `f64`, which holds every `f32` exactly).
pub(crate) const fn finite(name: &'static str, x: f64) -> Result<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite(name))
    }
}

/// `x` must be finite and `> 0`.
pub(crate) const fn positive(name: &'static str, x: f64) -> Result<()> {
    const_try!(finite(name, x));
    if x > 0.0 {
        Ok(())
    } else {
        Err(Error::NotPositive(name))
    }
}

/// `x` must be finite and `>= 0`.
pub(crate) const fn non_negative(name: &'static str, x: f64) -> Result<()> {
    const_try!(finite(name, x));
    if x >= 0.0 {
        Ok(())
    } else {
        Err(Error::Negative(name))
    }
}

/// `x` must be finite and in `(lo, hi)`.
pub(crate) const fn open_interval(
    name: &'static str,
    x: f64,
    lo: f64,
    hi: f64,
    range: &'static str,
) -> Result<()> {
    const_try!(finite(name, x));
    if x > lo && x < hi {
        Ok(())
    } else {
        Err(Error::OutOfRange { name, range })
    }
}

/// `inv = 1 / x` (computed by the caller in its own precision) must be
/// finite: the second half of the generic `reciprocal` check.
pub(crate) const fn finite_reciprocal(name: &'static str, inv: f64) -> Result<()> {
    if inv.is_finite() {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            name,
            range: "(0, inf) with a finite reciprocal",
        })
    }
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
    const_try!(finite(name, got));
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
        }
    }
}

/// The `new_const` constructors of one precision.
macro_rules! const_constructors {
    ($t:ty) => {
        impl NominalModel<$t> {
            /// [`new`](NominalModel::new) in const context: the same checks
            /// and errors.
            pub const fn new_const(an: $t, bn: $t, cn: $t) -> Result<Self> {
                const_try!(non_negative("an", an as f64));
                const_try!(non_negative("bn", bn as f64));
                const_try!(positive("cn", cn as f64));
                Ok(Self { an, bn, cn })
            }
        }

        impl SqrtRate<$t> {
            /// [`new`](SqrtRate::new) in const context.
            pub const fn new_const(k: $t) -> Result<Self> {
                const_try!(positive("k", k as f64));
                Ok(Self { k })
            }
        }

        impl PowerRate<$t> {
            /// [`new`](PowerRate::new) in const context.
            pub const fn new_const(k: $t, alpha: $t) -> Result<Self> {
                const_try!(open_interval("alpha", alpha as f64, 0.0, 1.0, "(0, 1)"));
                const_try!(positive("k", k as f64));
                Ok(Self {
                    k,
                    alpha,
                    half: alpha == 0.5,
                })
            }
        }

        impl Tanh<$t> {
            /// [`new`](Tanh::new) in const context.
            pub const fn new_const(omega: $t) -> Result<Self> {
                const_try!(positive("omega", omega as f64));
                let inv_omega = 1.0 / omega;
                const_try!(finite_reciprocal("omega", inv_omega as f64));
                Ok(Self { inv_omega })
            }
        }

        impl<E: Copy, W: Copy> SecondOrderSmc<$t, E, W> {
            /// [`new`](SecondOrderSmc::new) in const context, with the
            /// equivalent-control term and switching function already
            /// built (by their `new_const`) and `exp_m1_beta_dt`, the value
            /// of `exp_m1(-beta dt)` in this precision, computed offline
            /// ([`Design::exp_m1_beta_dt`](crate::Design::exp_m1_beta_dt)).
            /// The checks and errors of `new`, in its order, and then
            /// [`Error::OutOfRange`] naming `exp_m1_beta_dt` when that value
            /// is not `exp(-beta dt) - 1` (to 1e-5 relative in `f32`, 1e-12
            /// in `f64`). With the value the target's `exp_m1` gives, the
            /// controller equals the one `new` builds there.
            pub const fn new_const(
                config: &SecondOrderConfig<$t>,
                exp_m1_beta_dt: $t,
                term: E,
                w: W,
            ) -> Result<Self> {
                let c = config;
                let model = const_try!(NominalModel::<$t>::new_const(
                    c.model.an, c.model.bn, c.model.cn
                ));
                const_try!(positive("dt", c.dt as f64));
                const_try!(positive("u_max", c.u_max as f64));
                // the surface, as PidSurface::new
                const_try!(non_negative("kp", c.kp as f64));
                const_try!(non_negative("ki", c.ki as f64));
                const_try!(positive("kd", c.kd as f64));
                const_try!(positive("beta", c.beta as f64));
                const_try!(finite_reciprocal("beta", (1.0 / c.beta) as f64));
                let em1 = exp_m1_beta_dt;
                let x = -c.beta * c.dt;
                let rel = if <$t>::EPSILON as f64 > 1e-10 {
                    1e-5
                } else {
                    1e-12
                };
                const_try!(agrees("exp_m1_beta_dt", em1 as f64, exp_m1(x as f64), rel));
                let gain = -em1 / c.beta;
                const_try!(positive("beta*dt", gain as f64));
                let decay = 1.0 + em1;
                // the law, as SecondOrderSmc::new
                const_try!(non_negative("lambda1", c.lambda1 as f64));
                const_try!(non_negative("ks", c.ks as f64));
                const_try!(positive("kd*cn", (c.kd * model.cn) as f64));
                let inv_kd_cn = 1.0 / (c.kd * model.cn);
                const_try!(finite_reciprocal("kd*cn", inv_kd_cn as f64));
                const_try!(check_on_surface(c.on_surface, c.bumpless, c.ki > 0.0));
                let bn_used = match c.form {
                    EquivalentForm::Derived => model.bn,
                    EquivalentForm::PrintedE12 => 0.0,
                };
                Ok(Self {
                    plant: Plant {
                        model,
                        u_max: c.u_max,
                        dt: c.dt,
                    },
                    surface: PidSurface {
                        kp: c.kp,
                        ki: c.ki,
                        kd: c.kd,
                        beta: c.beta,
                        dt: c.dt,
                        decay,
                        gain,
                    },
                    term,
                    w,
                    lambda1: c.lambda1,
                    ks: c.ks,
                    inv_kd_cn,
                    bn_used,
                    bumpless: c.bumpless,
                    on_surface: c.on_surface,
                    state: SecondOrderState {
                        surface: PidSurfaceState { z: 0.0, s: 0.0 },
                        last_u: 0.0,
                        started: false,
                    },
                    faults: FaultGuard::new(FaultPolicy::HoldThenZero {
                        steps: DEFAULT_FAULT_HOLD_STEPS,
                    }),
                    last_inputs: Inputs {
                        e: 0.0,
                        e_dot: 0.0,
                        y: 0.0,
                        y_dot: 0.0,
                        r_ddot: 0.0,
                    },
                })
            }
        }

        impl ModelObserver<$t> {
            /// [`new`](ModelObserver::new) in const context: the same
            /// checks and errors, and the same matrices (built by the same
            /// `const fn`), given `pole = exp(-bandwidth dt)` in `f64`
            /// computed offline ([`ModelObserver::pole`]), which must agree
            /// with the compiler's evaluation to 1e-12 relative (else
            /// [`Error::OutOfRange`] naming `pole`).
            pub const fn new_const(
                model: &NominalModel<$t>,
                encoder: Encoder,
                dt: $t,
                bandwidth: $t,
                pole: f64,
            ) -> Result<Self> {
                let model = const_try!(NominalModel::<$t>::new_const(model.an, model.bn, model.cn));
                let encoder = const_try!(Encoder::new(encoder.cpr, encoder.counter_bits));
                // check_rate
                const_try!(positive("dt", dt as f64));
                const_try!(positive("bandwidth", bandwidth as f64));
                let (dt64, bw) = (dt as f64, bandwidth as f64);
                if bw * dt64 > 2.0 {
                    return Err(Error::OutOfRange {
                        name: "bandwidth",
                        range: "(0, 2 / dt]",
                    });
                }
                let to_speed = 60.0 / ((encoder.cpr as f64) * dt64 * crate::RPM_PER_UNIT);
                let to_dist = to_speed / (dt64 * dt64);
                if !(to_dist.is_finite() && to_speed > 0.0 && ((to_dist as $t) as f64).is_finite())
                {
                    return Err(Error::OutOfRange {
                        name: "dt",
                        range: "a sample period whose unit conversions are finite",
                    });
                }
                const_try!(agrees("pole", pole, 1.0 + exp_m1(-bw * dt64), 1e-12));
                let (f, g, l) = const_try!(matrices(
                    model.an as f64,
                    model.bn as f64,
                    model.cn as f64,
                    encoder.cpr,
                    dt64,
                    pole,
                ));
                // CountObserver::new
                let mut ft = [[0.0 as $t; 4]; 4];
                let (mut gt, mut lt) = ([0.0 as $t; 4], [0.0 as $t; 4]);
                let mut i = 0;
                while i < 4 {
                    let mut j = 0;
                    while j < 4 {
                        ft[i][j] = f[i][j] as $t;
                        j += 1;
                    }
                    gt[i] = g[i] as $t;
                    lt[i] = l[i] as $t;
                    i += 1;
                }
                let bits = encoder.counter_bits as u32;
                let half_range = (1u64 << (bits - 1)) as f64;
                let half_rev = 0.5 * (encoder.cpr as f64);
                let nu_max = if half_range < half_rev {
                    half_range
                } else {
                    half_rev
                };
                Ok(Self {
                    core: CountObserver {
                        f: ft,
                        g: gt,
                        l: lt,
                        nu_max: nu_max as $t,
                        anchor: 0,
                        x: [0.0; 4],
                        u: 0.0,
                        started: false,
                        mask: if bits == 32 {
                            u32::MAX
                        } else {
                            (1u32 << bits) - 1
                        },
                        shift: 32 - bits,
                        to_speed: to_speed as $t,
                        to_accel: (to_speed / dt64) as $t,
                        to_dist: to_dist as $t,
                        dt: dt64 as $t,
                    },
                    model,
                    bandwidth,
                    encoder,
                })
            }
        }

        impl FilteredDifference<$t> {
            /// [`new`](FilteredDifference::new) in const context: the same
            /// checks and errors, given `pole = exp(-dt / tau)` in this
            /// precision computed offline (`0` for `tau = 0`, the plain
            /// difference), which must agree with the compiler's evaluation
            /// (to 1e-5 relative in `f32`, 1e-12 in `f64`; else
            /// [`Error::OutOfRange`] naming `pole`).
            pub const fn new_const(dt: $t, tau: $t, pole: $t) -> Result<Self> {
                const_try!(positive("dt", dt as f64));
                const_try!(non_negative("tau", tau as f64));
                if tau > 0.0 {
                    let rel = if <$t>::EPSILON as f64 > 1e-10 {
                        1e-5
                    } else {
                        1e-12
                    };
                    let want = 1.0 + exp_m1(-(dt as f64) / (tau as f64));
                    const_try!(agrees("pole", pole as f64, want, rel));
                } else if pole != 0.0 {
                    return Err(Error::OutOfRange {
                        name: "pole",
                        range: "0 (the plain difference, tau = 0)",
                    });
                }
                Ok(Self {
                    dt,
                    tau,
                    a: pole,
                    y_prev: 0.0,
                    d: 0.0,
                    started: false,
                })
            }
        }

        impl<E: Copy, W: Copy, D: Copy>
            Observed<WithEstimator<SecondOrderSmc<$t, E, W>, D>, ModelObserver<$t>>
        {
            /// [`new`](Observed::new) in const context, for a 2-SMC with its
            /// `y'` estimator fed by the model observer: the two sample
            /// periods must agree (to 1e-9 relative), else
            /// [`Error::Inconsistent`] naming `dt`.
            pub const fn new_const(
                inner: WithEstimator<SecondOrderSmc<$t, E, W>, D>,
                observer: ModelObserver<$t>,
            ) -> Result<Self> {
                let (a, b) = (inner.inner.plant.dt as f64, observer.core.dt as f64);
                const_try!(same_dt(a, b));
                Ok(Self {
                    inner,
                    observer,
                    feed_forward: false,
                })
            }
        }

        impl<E: Copy, W: Copy> Observed<SecondOrderSmc<$t, E, W>, ModelObserver<$t>> {
            /// [`new`](Observed::new) in const context, for a 2-SMC fed by
            /// the model observer: the two sample periods must agree (to
            /// 1e-9 relative), else [`Error::Inconsistent`] naming `dt`.
            pub const fn new_const(
                inner: SecondOrderSmc<$t, E, W>,
                observer: ModelObserver<$t>,
            ) -> Result<Self> {
                let (a, b) = (inner.plant.dt as f64, observer.core.dt as f64);
                const_try!(same_dt(a, b));
                Ok(Self {
                    inner,
                    observer,
                    feed_forward: false,
                })
            }
        }
    };
}

const_constructors!(f32);
const_constructors!(f64);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_m1_series_matches_the_library() {
        for x in [
            -1e-12, -1e-4, -1e-3, -0.0123, -0.25, -0.26, -1.0, -3.7, -20.0, -49.9, 1e-5, 0.3, 2.0,
        ] {
            let want = libm_exp_m1(x);
            let got = exp_m1(x);
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                "{x}: {got} vs {want}"
            );
        }
        assert_eq!(exp_m1(-60.0), -1.0);
        assert!(exp_m1(f64::NAN).is_nan());
    }

    use crate::controller::second_order::{Prrl2Smc, Prrl2SmcSqrt, ReachingTerm};
    use crate::observer::{Encoder, ModelObserver, Observed};
    use crate::{Controller, Design, Eker2Smc, Measurement, Real, Reference, Sign};

    /// Configurations around the designed one: each field scaled, the
    /// other equivalent form, no bumpless start, the start on the surface.
    fn configs<T: Real>() -> [SecondOrderConfig<T>; 9] {
        let base = Design::<T>::paper().second_order();
        let mut out = [base; 9];
        out[1].beta = base.beta * T::c(3.7);
        out[2].dt = T::c(1e-3);
        out[3].lambda1 = T::zero();
        out[4].form = EquivalentForm::PrintedE12;
        out[5].bumpless = false;
        out[6].kp = T::c(0.0);
        out[6].ki = T::c(123.4);
        out[7].model.bn = T::c(25.0);
        out[7].u_max = T::c(24.0);
        out[8].on_surface = true;
        out
    }

    /// Every field of the configuration spoiled in turn, one way each.
    fn spoiled<T: Real>() -> impl Iterator<Item = SecondOrderConfig<T>> {
        let base = Design::<T>::paper().second_order();
        let bad = [T::nan(), -T::one(), T::zero(), T::infinity(), T::c(1e-38)];
        (0..11).flat_map(move |field| {
            bad.into_iter().map(move |b| {
                let mut c = base;
                match field {
                    0 => c.model.an = b,
                    1 => c.model.bn = b,
                    2 => c.model.cn = b,
                    3 => c.kp = b,
                    4 => c.ki = b,
                    5 => c.kd = b,
                    6 => c.beta = b,
                    7 => c.lambda1 = b,
                    8 => c.ks = b,
                    9 => c.dt = b,
                    _ => c.u_max = b,
                }
                c
            })
        })
    }

    fn em1<T: Real>(c: &SecondOrderConfig<T>) -> T {
        (-c.beta * c.dt).exp_m1()
    }

    fn steps_alike<T: Real, C: Controller<T>>(mut a: C, mut b: C) {
        for k in 0..200 {
            let y = T::c(f64::from(k) * 0.004);
            let r = Reference::constant(T::one());
            let m = Measurement::full(y, T::c(0.3));
            assert_eq!(a.step(&r, &m), b.step(&r, &m));
        }
    }

    macro_rules! same_as_runtime {
        ($name:ident, $t:ty) => {
            #[test]
            fn $name() {
                for c in configs::<$t>() {
                    let term = ReachingTerm(SqrtRate::<$t>::new_const(20.0).unwrap());
                    let w = Tanh::<$t>::new_const(50.0).unwrap();
                    let k = Prrl2SmcSqrt::<$t>::new_const(&c, em1(&c), term, w).unwrap();
                    let r = Prrl2SmcSqrt::<$t>::prrl_sqrt(c, 20.0, 50.0).unwrap();
                    assert_eq!(k, r, "{c:?}");
                    steps_alike(k, r);
                    let term = ReachingTerm(PowerRate::<$t>::new_const(20.0, 0.7).unwrap());
                    let k = Prrl2Smc::<$t>::new_const(&c, em1(&c), term, w).unwrap();
                    assert_eq!(k, Prrl2Smc::<$t>::prrl(c, 20.0, 0.7, 50.0).unwrap());
                    let k = Eker2Smc::<$t, Sign>::new_const(
                        &c,
                        em1(&c),
                        crate::controller::second_order::MeasuredRate,
                        Sign,
                    )
                    .unwrap();
                    assert_eq!(k, Eker2Smc::<$t, Sign>::eker(c, Sign).unwrap());
                }
                // a bad number: the error of the run-time constructor
                let mut n = 0;
                for c in spoiled::<$t>() {
                    let term = ReachingTerm(SqrtRate::<$t>::new_const(20.0).unwrap());
                    let w = Tanh::<$t>::new_const(50.0).unwrap();
                    let want = Prrl2SmcSqrt::<$t>::prrl_sqrt(c, 20.0, 50.0).err();
                    let got = Prrl2SmcSqrt::<$t>::new_const(&c, em1(&c), term, w).err();
                    // the only difference: a non-finite exp_m1 of a spoiled
                    // beta or dt, named for what it is
                    if want.is_some() {
                        n += 1;
                        assert_eq!(got, want, "{c:?}");
                    } else {
                        assert_eq!(got, None, "{c:?}");
                    }
                }
                assert!(n > 30, "only {n} spoiled configurations were rejected");
                // the laws' own checks
                for (k, alpha) in [
                    (0.0, 0.5),
                    (-1.0, 0.5),
                    (20.0, 1.0),
                    (20.0, 0.0),
                    (<$t>::NAN, 0.5),
                ] {
                    assert_eq!(
                        PowerRate::<$t>::new_const(k, alpha).err(),
                        PowerRate::<$t>::new(k, alpha).err()
                    );
                    assert_eq!(
                        SqrtRate::<$t>::new_const(k).err(),
                        SqrtRate::<$t>::new(k).err()
                    );
                }
                for omega in [0.0, -1.0, <$t>::INFINITY, 1e-39] {
                    assert_eq!(
                        Tanh::<$t>::new_const(omega).err(),
                        Tanh::<$t>::new(omega).err()
                    );
                }
                // a stale exp_m1 (a sample period changed since it was computed)
                let c = Design::<$t>::paper().second_order();
                let stale = (-c.beta * 1e-3).exp_m1();
                let term = ReachingTerm(SqrtRate::<$t>::new_const(20.0).unwrap());
                let w = Tanh::<$t>::new_const(50.0).unwrap();
                assert!(matches!(
                    Prrl2SmcSqrt::<$t>::new_const(&c, stale, term, w),
                    Err(Error::OutOfRange {
                        name: "exp_m1_beta_dt",
                        ..
                    })
                ));
            }
        };
    }
    same_as_runtime!(const_2smc_equals_runtime_f32, f32);
    same_as_runtime!(const_2smc_equals_runtime_f64, f64);

    macro_rules! observer_same_as_runtime {
        ($name:ident, $t:ty) => {
            #[test]
            fn $name() {
                let d = Design::<$t>::paper();
                let m = d.spec.model;
                for (cpr, bits, dt, bw) in [
                    (65_536, 16, 1e-4, 320.0),
                    (8192, 32, 2e-4, 320.0),
                    (4096, 12, 1e-3, 250.0),
                    (1000, 8, 1e-4, 2.0e4),
                ] {
                    let enc = Encoder::new(cpr, bits).unwrap();
                    let (dt, bw) = (dt as $t, bw as $t);
                    let pole = ModelObserver::<$t>::pole(bw, dt);
                    let k = ModelObserver::<$t>::new_const(&m, enc, dt, bw, pole);
                    let r = ModelObserver::<$t>::new(&m, enc, dt, bw);
                    assert_eq!(k, r, "{cpr} {bits} {dt} {bw}");
                }
                // bad numbers: the run-time errors
                let enc = Encoder::new(65_536, 16).unwrap();
                let bad = [<$t>::NAN, -1.0, 0.0, <$t>::INFINITY];
                for b in bad {
                    for (dt, bw) in [(b, 320.0), (1e-4, b), (1e-4, 3.0e4)] {
                        let pole = if (dt * bw).is_finite() {
                            ModelObserver::<$t>::pole(bw, dt)
                        } else {
                            0.5
                        };
                        assert_eq!(
                            ModelObserver::<$t>::new_const(&m, enc, dt, bw, pole).err(),
                            ModelObserver::<$t>::new(&m, enc, dt, bw).err(),
                            "{dt} {bw}"
                        );
                    }
                    let mut mb = m;
                    mb.cn = b;
                    let pole = ModelObserver::<$t>::pole(320.0, 1e-4);
                    assert_eq!(
                        ModelObserver::<$t>::new_const(&mb, enc, 1e-4, 320.0, pole).err(),
                        ModelObserver::<$t>::new(&mb, enc, 1e-4, 320.0).err()
                    );
                }
                // a stale pole (the bandwidth changed since it was computed)
                let stale = ModelObserver::<$t>::pole(300.0, 1e-4);
                assert!(matches!(
                    ModelObserver::<$t>::new_const(&m, enc, 1e-4, 320.0, stale),
                    Err(Error::OutOfRange { name: "pole", .. })
                ));
                // the wrapper checks the periods as `new` does
                let c = d.second_order();
                let term = ReachingTerm(SqrtRate::<$t>::new_const(20.0).unwrap());
                let w = Tanh::<$t>::new_const(1.5).unwrap();
                let ctrl = Prrl2SmcSqrt::<$t>::new_const(&c, em1(&c), term, w).unwrap();
                let obs = ModelObserver::<$t>::new(&m, enc, c.dt, 320.0).unwrap();
                assert_eq!(
                    Observed::<Prrl2SmcSqrt<$t>, ModelObserver<$t>>::new_const(ctrl, obs).unwrap(),
                    Observed::new(ctrl, obs).unwrap()
                );
                let slow = ModelObserver::<$t>::new(&m, enc, 2e-4, 320.0).unwrap();
                assert_eq!(
                    Observed::<Prrl2SmcSqrt<$t>, ModelObserver<$t>>::new_const(ctrl, slow).err(),
                    Observed::new(ctrl, slow).err()
                );
            }
        };
    }
    observer_same_as_runtime!(const_observer_equals_runtime_f32, f32);
    observer_same_as_runtime!(const_observer_equals_runtime_f64, f64);

    fn libm_exp_m1(x: f64) -> f64 {
        num_traits::Float::exp_m1(x)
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
}
