//! The constructor bodies, written once for `f32` and `f64` by the macro
//! `constructors!`: each type's `new_const` and the dispatch of the
//! generic constructors to it (see the [module docs](super)).

use super::*;

/// The constructor bodies of one precision, and its dispatch.
macro_rules! constructors {
    ($t:ty, $exp:path, $exp_m1:path, $sqrt:path) => {
        impl dispatch::PerPrecision for $t {
            fn nominal_model(an: $t, bn: $t, cn: $t) -> Result<NominalModel<$t>> {
                NominalModel::<$t>::new_const(an, bn, cn)
            }
            fn sqrt_rate(k: $t) -> Result<SqrtRate<$t>> {
                SqrtRate::<$t>::new_const(k)
            }
            fn power_rate(k: $t, alpha: $t) -> Result<PowerRate<$t>> {
                PowerRate::<$t>::new_const(k, alpha)
            }
            fn implicit(dt: $t) -> Result<Implicit<(), $t>> {
                Implicit::<(), $t>::checked(dt)
            }
            fn tanh_switching(omega: $t) -> Result<Tanh<$t>> {
                Tanh::<$t>::new_const(omega)
            }
            fn plant(model: NominalModel<$t>, dt: $t, u_max: $t) -> Result<Plant<$t>> {
                Plant::<$t>::checked(model, dt, u_max)
            }
            fn pid_surface(gains: [$t; 3], beta: $t, dt: $t) -> Result<PidSurface<$t>> {
                PidSurface::<$t>::checked(gains, beta, dt, None)
            }
            fn second_order(config: &SecondOrderConfig<$t>) -> Result<SecondOrderSmc<$t, (), ()>> {
                SecondOrderSmc::<$t, (), ()>::checked(config, None)
            }
            fn second_order_on(
                config: &SecondOrderConfig<$t>,
                surface: &PidSurface<$t>,
            ) -> Result<SecondOrderSmc<$t, (), ()>> {
                SecondOrderSmc::<$t, (), ()>::checked(config, Some(surface))
            }
            fn model_observer(
                model: &NominalModel<$t>,
                encoder: Encoder,
                dt: $t,
                bandwidth: $t,
            ) -> Result<ModelObserver<$t>> {
                ModelObserver::<$t>::new_const(model, encoder, dt, bandwidth)
            }
            fn tracking_observer(
                encoder: Encoder,
                dt: $t,
                bandwidth: $t,
            ) -> Result<TrackingObserver<$t>> {
                TrackingObserver::<$t>::checked(encoder, dt, bandwidth)
            }
            fn filtered_difference(dt: $t, tau: $t) -> Result<FilteredDifference<$t>> {
                FilteredDifference::<$t>::new_const(dt, tau)
            }
            fn shaper(v_max: $t, a_max: $t, dt: $t) -> Result<Shaper<$t>> {
                Shaper::<$t>::new_const(v_max, a_max, dt)
            }
            fn supervisor_limits(
                model: &NominalModel<$t>,
                dmax: $t,
                u_max: $t,
                encoder: Encoder,
                dt: $t,
            ) -> Result<Limits<$t>> {
                Limits::<$t>::from_numbers_const(model, dmax, u_max, encoder, dt)
            }
            fn supervisor(limits: Limits<$t>, encoder: Encoder) -> Result<Supervisor<$t>> {
                Supervisor::<$t>::new_const(limits, encoder)
            }
            #[inline(always)]
            fn sqrt_step(self) -> $t {
                $sqrt(self)
            }
        }

        impl Limits<$t> {
            /// [`from_numbers`](Limits::from_numbers) in const context (its
            /// body): the same checks, errors and thresholds (the
            /// detection time's cube root by [`crate::math::cbrt`]).
            pub const fn from_numbers_const(
                model: &NominalModel<$t>,
                dmax: $t,
                u_max: $t,
                encoder: Encoder,
                dt: $t,
            ) -> Result<Self> {
                let m = const_try!(NominalModel::<$t>::new_const(model.an, model.bn, model.cn));
                const_try!(positive_f64("dmax", dmax as f64));
                const_try!(positive_f64("u_max", u_max as f64));
                const_try!(positive_f64("dt", dt as f64));
                const_try!(positive_f64("an", m.an as f64));
                const_try!(positive_f64("bn", m.bn as f64));
                let (dmax, u_max, dt) = (dmax as f64, u_max as f64, dt as f64);
                let (an, bn, cn) = (m.an as f64, m.bn as f64, m.cn as f64);
                let cs = encoder.cpr as f64 * crate::RPM_PER_UNIT / 60.0;
                let y_max = (cn * u_max + dmax) / bn;
                let a_max = 2.0 * (cn * u_max + dmax) / an;
                let max_step = cs * y_max * dt + 1.0;
                let max_step_change = cs * a_max * dt * dt + 2.0;
                let u_large = 2.0 * dmax / cn;
                let d_limit = cn * u_max + dmax;
                if u_large >= u_max {
                    return Err(Error::Inconsistent {
                        name: "u_max",
                        why: "below 2 Dmax / Cn: no command tells a stuck encoder from a stall",
                    });
                }
                if max_step >= encoder.half_range() {
                    return Err(Error::Inconsistent {
                        name: if encoder.counter_modulus.is_some() {
                            "counter_modulus"
                        } else {
                            "counter_bits"
                        },
                        why: "the counter wraps by half its range within one sample at the largest speed",
                    });
                }
                let a = cn * u_large - dmax;
                let samples = crate::math::cbrt(81.0 / (cs * a)) / dt;
                if !(samples > 0.0 && samples <= u16::MAX as f64) {
                    return Err(Error::Inconsistent {
                        name: "dt",
                        why: "the detection time spans more than 65535 samples",
                    });
                }
                // the ceiling, for 0 < samples <= 65535
                let whole = samples as u16;
                let steps = if (whole as f64) < samples { whole + 1 } else { whole };
                Ok(Self {
                    max_step: max_step as $t,
                    max_step_change: max_step_change as $t,
                    u_large: u_large as $t,
                    d_limit: d_limit as $t,
                    detect_steps: steps,
                })
            }
        }

        impl Supervisor<$t> {
            /// [`new`](Supervisor::new) in const context (its body): the
            /// same checks and errors.
            pub const fn new_const(limits: Limits<$t>, encoder: Encoder) -> Result<Self> {
                const_try!(positive_f64("max_step", limits.max_step as f64));
                const_try!(positive_f64("max_step_change", limits.max_step_change as f64));
                const_try!(positive_f64("u_large", limits.u_large as f64));
                const_try!(positive_f64("d_limit", limits.d_limit as f64));
                if limits.detect_steps == 0 {
                    return Err(Error::NotPositive("detect_steps"));
                }
                let encoder = const_try!(encoder.validated());
                let (phase, wrap, shift) = match counter::of(&encoder) {
                    Ok(p) => (IDLE, p.mask, p.shift),
                    Err(m) => (IDLE | MODULAR, m.0, 0),
                };
                Ok(Self::fresh(limits, wrap, shift, phase))
            }
        }

        impl<C, O> Supervised<C, O, $t> {
            /// [`new`](Supervised::new) in const context.
            pub const fn new_const(observed: Observed<C, O>, supervisor: Supervisor<$t>) -> Self {
                Self::from_parts(observed, supervisor, 0.0)
            }
        }

        impl Shaper<$t> {
            /// [`new`](Shaper::new) in const context (its body).
            pub const fn new_const(v_max: $t, a_max: $t, dt: $t) -> Result<Self> {
                const_try!(positive_f64("v_max", v_max as f64));
                const_try!(positive_f64("a_max", a_max as f64));
                const_try!(positive_f64("dt", dt as f64));
                Ok(Self {
                    v_max,
                    a_max,
                    dt,
                    r: 0.0,
                    v: 0.0,
                    anchored: false,
                })
            }
        }

        impl NominalModel<$t> {
            /// [`new`](NominalModel::new) in const context (its body).
            pub const fn new_const(an: $t, bn: $t, cn: $t) -> Result<Self> {
                const_try!(non_negative_f64("an", an as f64));
                const_try!(non_negative_f64("bn", bn as f64));
                const_try!(positive_f64("cn", cn as f64));
                Ok(Self { an, bn, cn })
            }
        }

        impl SqrtRate<$t> {
            /// [`new`](SqrtRate::new) in const context (its body).
            pub const fn new_const(k: $t) -> Result<Self> {
                const_try!(positive_f64("k", k as f64));
                Ok(Self { k })
            }
        }

        impl PowerRate<$t> {
            /// [`new`](PowerRate::new) in const context (its body).
            pub const fn new_const(k: $t, alpha: $t) -> Result<Self> {
                const_try!(open_interval_f64("alpha", alpha as f64, 0.0, 1.0, "(0, 1)"));
                const_try!(positive_f64("k", k as f64));
                Ok(Self {
                    k,
                    alpha,
                    half: alpha == 0.5,
                })
            }
        }

        impl Implicit<(), $t> {
            /// The body of [`Implicit::new`], before the law is put in:
            /// `dt > 0`.
            const fn checked(dt: $t) -> Result<Self> {
                const_try!(positive_f64("dt", dt as f64));
                Ok(Self { law: (), dt })
            }
        }

        impl<R: Copy> Implicit<R, $t> {
            /// [`new`](Implicit::new) in const context (its body), for a
            /// law built by its `new_const` ([`PowerRate::new_const`]).
            /// Give it the sample period of the controller that holds it.
            pub const fn new_const(law: R, dt: $t) -> Result<Self> {
                let Implicit { law: (), dt } = const_try!(Implicit::<(), $t>::checked(dt));
                Ok(Self { law, dt })
            }
        }

        impl Tanh<$t> {
            /// [`new`](Tanh::new) in const context (its body).
            pub const fn new_const(omega: $t) -> Result<Self> {
                const_try!(positive_f64("omega", omega as f64));
                let inv_omega = 1.0 / omega;
                const_try!(finite_reciprocal_f64("omega", inv_omega as f64));
                Ok(Self { inv_omega })
            }
        }

        impl Plant<$t> {
            /// The body of `Plant::new`: the model, then `dt > 0`, then
            /// `u_max > 0`.
            const fn checked(model: NominalModel<$t>, dt: $t, u_max: $t) -> Result<Self> {
                let model = const_try!(NominalModel::<$t>::new_const(model.an, model.bn, model.cn));
                const_try!(positive_f64("dt", dt as f64));
                const_try!(positive_f64("u_max", u_max as f64));
                Ok(Self { model, u_max, dt })
            }
        }

        impl PidSurface<$t> {
            /// The body of [`PidSurface::new`], for gains `[kp, ki, kd]`;
            /// given `reuse`, a surface of the same `beta` and `dt` (bit
            /// for bit), its decay is taken instead of computed again (the
            /// same numbers: they are functions of `beta` and `dt` alone).
            const fn checked(
                [kp, ki, kd]: [$t; 3],
                beta: $t,
                dt: $t,
                reuse: Option<&PidSurface<$t>>,
            ) -> Result<Self> {
                const_try!(non_negative_f64("kp", kp as f64));
                const_try!(non_negative_f64("ki", ki as f64));
                const_try!(positive_f64("kd", kd as f64));
                if let Some(old) = reuse
                    && old.beta.to_bits() == beta.to_bits()
                    && old.dt.to_bits() == dt.to_bits()
                {
                    return Ok(Self { kp, ki, kd, ..*old });
                }
                const_try!(positive_f64("beta", beta as f64));
                // the bumpless start divides by beta
                const_try!(finite_reciprocal_f64("beta", (1.0 / beta) as f64));
                const_try!(positive_f64("dt", dt as f64));
                let em1 = $exp_m1(-beta * dt);
                let gain = -em1 / beta;
                const_try!(positive_f64("beta*dt", gain as f64));
                Ok(Self {
                    kp,
                    ki,
                    kd,
                    beta,
                    dt,
                    decay: 1.0 + em1,
                    gain,
                })
            }
        }

        impl SecondOrderSmc<$t, (), ()> {
            /// The body of [`SecondOrderSmc::new`], before the term and
            /// the switching function are put in
            /// ([`with_law`](SecondOrderSmc::with_law)); `reuse`: the
            /// surface of the controller being re-tuned (see
            /// [`PidSurface`]'s body).
            const fn checked(
                c: &SecondOrderConfig<$t>,
                reuse: Option<&PidSurface<$t>>,
            ) -> Result<Self> {
                let plant = const_try!(Plant::<$t>::checked(c.model, c.dt, c.u_max));
                let gains = [c.kp, c.ki, c.kd];
                let surface = const_try!(PidSurface::<$t>::checked(gains, c.beta, c.dt, reuse));
                const_try!(non_negative_f64("lambda1", c.lambda1 as f64));
                const_try!(non_negative_f64("ks", c.ks as f64));
                let kd_cn = c.kd * plant.model.cn;
                const_try!(positive_f64("kd*cn", kd_cn as f64));
                let inv_kd_cn = 1.0 / kd_cn;
                const_try!(finite_reciprocal_f64("kd*cn", inv_kd_cn as f64));
                const_try!(check_on_surface(c.on_surface, c.bumpless, c.ki > 0.0));
                let bn_used = match c.form {
                    EquivalentForm::Derived => plant.model.bn,
                    EquivalentForm::PrintedE12 => 0.0,
                };
                Ok(Self {
                    plant,
                    surface,
                    term: (),
                    w: (),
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

        impl<E: Copy, W: Copy> SecondOrderSmc<$t, E, W> {
            /// [`new`](SecondOrderSmc::new) in const context (its body),
            /// with the equivalent-control term and switching function
            /// already built (by their `new_const`): the checks and errors
            /// of `new`, and the controller it builds, bit for bit.
            pub const fn new_const(config: &SecondOrderConfig<$t>, term: E, w: W) -> Result<Self> {
                let base = const_try!(SecondOrderSmc::<$t, (), ()>::checked(config, None));
                Ok(base.with_law(term, w))
            }
        }

        impl<const N: usize> CountObserver<$t, N> {
            /// The sample period `dt` (s) and the bandwidth (rad/s) of an
            /// observer, checked: both finite and positive, `bandwidth dt
            /// <= 2` (beyond that the discrete poles `exp(-bandwidth dt) <
            /// 0.14` leave nothing to filter and the correction is the raw
            /// count), and the conversions to model units finite. Returns
            /// `dt` in `f64`.
            pub(crate) const fn checked_rate(
                encoder: &Encoder,
                dt: $t,
                bandwidth: $t,
            ) -> Result<f64> {
                const_try!(positive_f64("dt", dt as f64));
                const_try!(positive_f64("bandwidth", bandwidth as f64));
                let (dt, bw) = (dt as f64, bandwidth as f64);
                if bw * dt > 2.0 {
                    return Err(Error::OutOfRange {
                        name: "bandwidth",
                        range: "(0, 2 / dt]",
                    });
                }
                let to_speed = encoder.speed_resolution(dt);
                let to_dist = to_speed / (dt * dt);
                if !(to_dist.is_finite() && to_speed > 0.0 && (to_dist as $t).is_finite()) {
                    return Err(Error::OutOfRange {
                        name: "dt",
                        range: "a sample period whose unit conversions are finite",
                    });
                }
                Ok(dt)
            }

            /// The body of the count observer: from matrices computed in
            /// `f64` (rounded once to this precision).
            pub(crate) const fn from_f64(
                encoder: &Encoder,
                dt: f64,
                f: &[[f64; N]; N],
                g: &[f64; N],
                l: &[f64; N],
            ) -> Self {
                let mut ft = [[0.0 as $t; N]; N];
                let (mut gt, mut lt) = ([0.0 as $t; N], [0.0 as $t; N]);
                let mut i = 0;
                while i < N {
                    let mut j = 0;
                    while j < N {
                        ft[i][j] = f[i][j] as $t;
                        j += 1;
                    }
                    gt[i] = g[i] as $t;
                    lt[i] = l[i] as $t;
                    i += 1;
                }
                let to_speed = encoder.speed_resolution(dt);
                // Half the counter's range, or half a revolution.
                let nu_max = encoder.half_range().min(0.5 * (encoder.cpr as f64));
                let (phase, wrap, shift) = match counter::of(encoder) {
                    Ok(p) => (IDLE, p.mask, p.shift),
                    Err(m) => (IDLE | MODULAR, m.0, 0),
                };
                Self {
                    f: ft,
                    g: gt,
                    l: lt,
                    nu_max: nu_max as $t,
                    anchor: 0,
                    x: [0.0; N],
                    u: 0.0,
                    phase,
                    wrap,
                    shift,
                    to_speed: to_speed as $t,
                    to_accel: (to_speed / dt) as $t,
                    to_dist: (to_speed / (dt * dt)) as $t,
                    dt: dt as $t,
                }
            }
        }

        impl ModelObserver<$t> {
            /// [`new`](ModelObserver::new) in const context (its body): the
            /// checks and errors of `new`, and the observer it builds, bit
            /// for bit.
            pub const fn new_const(
                model: &NominalModel<$t>,
                encoder: Encoder,
                dt: $t,
                bandwidth: $t,
            ) -> Result<Self> {
                let model = const_try!(NominalModel::<$t>::new_const(model.an, model.bn, model.cn));
                let encoder = const_try!(encoder.validated());
                let dt64 = const_try!(CountObserver::<$t, 4>::checked_rate(
                    &encoder, dt, bandwidth
                ));
                let p = crate::math::exp(-(bandwidth as f64) * dt64);
                let (f, g, l) = const_try!(matrices(
                    model.an as f64,
                    model.bn as f64,
                    model.cn as f64,
                    encoder.cpr,
                    dt64,
                    p,
                ));
                Ok(Self {
                    core: CountObserver::<$t, 4>::from_f64(&encoder, dt64, &f, &g, &l),
                    model,
                    bandwidth,
                    encoder,
                })
            }
        }

        impl TrackingObserver<$t> {
            /// The body of [`TrackingObserver::new`].
            const fn checked(encoder: Encoder, dt: $t, bandwidth: $t) -> Result<Self> {
                let encoder = const_try!(encoder.validated());
                let dt64 = const_try!(CountObserver::<$t, 3>::checked_rate(
                    &encoder, dt, bandwidth
                ));
                let pole = crate::math::exp(-(bandwidth as f64) * dt64);
                let f = [[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
                let Some(l) = linalg::current_observer_gain(&f, pole) else {
                    return Err(Error::OutOfRange {
                        name: "bandwidth",
                        range: "a bandwidth whose gains are finite",
                    });
                };
                Ok(Self {
                    core: CountObserver::<$t, 3>::from_f64(&encoder, dt64, &f, &[0.0; 3], &l),
                    bandwidth,
                    encoder,
                    dead_band: (0.5 * l[1]) as $t,
                    standstill: true,
                })
            }
        }

        impl FilteredDifference<$t> {
            /// [`new`](FilteredDifference::new) in const context (its
            /// body): `dt > 0`, `tau >= 0`, the pole `exp(-dt / tau)` (`0`
            /// for `tau = 0`, the plain difference).
            pub const fn new_const(dt: $t, tau: $t) -> Result<Self> {
                const_try!(positive_f64("dt", dt as f64));
                const_try!(non_negative_f64("tau", tau as f64));
                let a = if tau > 0.0 { $exp(-dt / tau) } else { 0.0 };
                Ok(Self {
                    dt,
                    tau,
                    a,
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
                const_try!(same_period_f64(a, b, PERIODS_DIFFER));
                Ok(Self::unchecked(inner, observer))
            }
        }

        impl<E: Copy, W: Copy, D: Copy>
            Observed<Shaped<WithEstimator<SecondOrderSmc<$t, E, W>, D>, $t>, ModelObserver<$t>>
        {
            /// [`new`](Observed::new) in const context, for a 2-SMC with its
            /// `y'` estimator behind a set-point shaper, fed by the model
            /// observer: the two sample periods must agree (to 1e-9
            /// relative), else [`Error::Inconsistent`] naming `dt`.
            pub const fn new_const(
                inner: Shaped<WithEstimator<SecondOrderSmc<$t, E, W>, D>, $t>,
                observer: ModelObserver<$t>,
            ) -> Result<Self> {
                let (a, b) = (inner.inner.inner.plant.dt as f64, observer.core.dt as f64);
                const_try!(same_period_f64(a, b, PERIODS_DIFFER));
                Ok(Self::unchecked(inner, observer))
            }
        }

        impl crate::speed_loop::PrrlSpeedLoop<$t> {
            /// [`from_design`](crate::speed_loop::PrrlSpeedLoop::from_design)
            /// in const context: the same checks and errors, and the same
            /// loop, bit for bit.
            pub const fn new_const(d: &crate::speed_loop::LoopDesign<$t>) -> Result<Self> {
                let law = const_try!(PowerRate::<$t>::new_const(d.k, d.alpha));
                let w = const_try!(Tanh::<$t>::new_const(d.omega));
                let ctl = const_try!(SecondOrderSmc::<$t, _, _>::new_const(
                    &d.config,
                    crate::controller::second_order::ReachingTerm(law),
                    w
                ));
                let c = &d.config;
                let obs = const_try!(ModelObserver::<$t>::new_const(
                    &c.model,
                    d.encoder,
                    c.dt,
                    d.observer_bandwidth
                ));
                let observed = const_try!(
                    Observed::<SecondOrderSmc<$t, _, _>, ModelObserver<$t>>::new_const(ctl, obs)
                );
                Ok(crate::speed_loop::SpeedLoop::new(observed))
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
                const_try!(same_period_f64(a, b, PERIODS_DIFFER));
                Ok(Self::unchecked(inner, observer))
            }
        }
    };
}

constructors!(
    f32,
    crate::math::exp_f32,
    crate::math::exp_m1_f32,
    crate::real::sqrt_f32_step
);
constructors!(
    f64,
    crate::math::exp,
    crate::math::exp_m1,
    num_traits::Float::sqrt
);
