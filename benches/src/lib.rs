//! Fixtures shared by the criterion benchmarks of this workspace (the
//! benchmark targets live in `benches/`; see `BENCHMARKS.md` at the
//! repository root for the numbers and how to reproduce them).
//!
//! * [`Trajectory`]: realistic, changing controller inputs recorded from a
//!   closed-loop run, replayed sample by sample so that no step sees a
//!   constant the optimiser could fold;
//! * constructors of every `smc-core` controller with the designed gains of
//!   [`smc_core::Design::paper`], generic over `f32` and `f64`;
//! * [`floor`], the transcendental work the PRRL step cannot avoid;
//! * [`estimates`], which reads criterion's results back to print ratios
//!   from the same run.

use smc_core::controller::second_order::SecondOrderSmc;
use smc_core::reaching::{ConstantRate, ReachingLaw};
use smc_core::switching::{Saturation, Sign, SwitchingFunction, Tanh};
use smc_core::tuning::{self, ZnRule};
use smc_core::{
    Controller, Design, Eker2Smc, Fopdt, Measurement, Pid, PidConfig, Prrl2Smc, Prrl2SmcImplicit,
    RPM_PER_UNIT, Real, Reference, Smc, SuperTwisting,
};

pub mod estimates;

/// Number of recorded samples replayed by the step benchmarks: 0.5 s at
/// 10 kHz. The inputs of all of them (5000 references and measurements) fit
/// in the L1/L2 caches.
pub const SAMPLES: usize = 5000;

/// Controller inputs of one closed-loop run, in model units, plus the
/// sliding variable and its derivative that the PRRL 2-SMC computed from
/// them (the arguments of its `powf` and `tanh`).
#[derive(Debug, Clone)]
pub struct Trajectory<T> {
    /// References `(r, r', r'')`, krpm.
    pub reference: Vec<Reference<T>>,
    /// Measurements `(y, y')`, krpm and krpm/s.
    pub measurement: Vec<Measurement<T>>,
    /// `s` of the PRRL step at each sample.
    pub s: Vec<T>,
    /// `s'` of the PRRL step at each sample.
    pub s_dot: Vec<T>,
}

/// The benchmark scenario: the paper's plant under its square-wave test
/// (1500 rpm +- 100 rpm, period 0.1 s), a noisy speed sensor (1 rpm RMS on
/// `y`, 100 rpm/s on `y'`) so that every sample differs, 10 kHz, 0.5 s.
pub fn scenario() -> motor_plant::Scenario {
    motor_plant::Scenario {
        reference: motor_plant::reference::ReferenceSpec::Square {
            offset: 1500.0,
            amplitude: 100.0,
            period: 0.1,
            start: 0.0,
        },
        sensor: motor_plant::sensor::SensorSpec {
            noise_rms: 1.0,
            y_dot_noise_rms: 100.0,
            seed: 7,
            ..Default::default()
        },
        ..motor_plant::Scenario::default()
    }
}

impl<T: Real> Trajectory<T> {
    /// Runs [`scenario`] with the PRRL 2-SMC (f64) and records what its
    /// controller was given, converted to `T`; then replays it through a
    /// `Prrl2Smc<T>` to record `s` and `s'`.
    pub fn record() -> Self {
        let mut c = motor_plant::ControllerSetup::default()
            .build()
            .expect("the default controller builds");
        let run = motor_plant::simulate(&scenario(), &mut c).expect("the scenario runs");
        let k = |x: f64| T::c(x / RPM_PER_UNIT);
        let reference: Vec<_> = (0..run.len())
            .map(|i| Reference::new(k(run.r[i]), k(run.r_dot[i]), k(run.r_ddot[i])))
            .collect();
        let measurement: Vec<_> = (0..run.len())
            .map(|i| Measurement::full(k(run.y_meas[i]), k(run.y_dot_meas[i])))
            .collect();
        let mut prrl = prrl::<T>();
        let (s, s_dot) = reference
            .iter()
            .zip(&measurement)
            .map(|(r, m)| {
                let o = prrl.step(r, m);
                (o.s, o.s_dot)
            })
            .unzip();
        Self {
            reference,
            measurement,
            s,
            s_dot,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.reference.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.reference.is_empty()
    }
}

/// A cyclic index over `0..len`: one compare and one predictable branch per
/// call, the same overhead in every benchmark that replays a trajectory.
#[derive(Debug, Clone, Copy)]
pub struct Cycle {
    i: usize,
    len: usize,
}

impl Cycle {
    /// A cycle over `0..len` (`len > 0`).
    pub fn new(len: usize) -> Self {
        assert!(len > 0, "empty cycle");
        Self { i: 0, len }
    }

    /// The next index.
    #[inline(always)]
    pub fn next_index(&mut self) -> usize {
        let i = self.i;
        self.i = if i + 1 == self.len { 0 } else { i + 1 };
        i
    }
}

fn design<T: Real>() -> Design<T> {
    Design::paper()
}

/// The adaptive power rate `k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s)
/// + q*s` as a formula (with [`ADAPTIVE_PARAMS`]): a law the crate does not
/// ship, whose exponent changes with `|s|`.
pub const ADAPTIVE: &str = "k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s";
/// The parameters of [`ADAPTIVE`].
pub const ADAPTIVE_PARAMS: [(&str, f64); 3] = [("k", 20.0), ("phi", 0.5), ("q", 1.0)];

/// [`ADAPTIVE`] written in Rust, its parameters constants.
#[derive(Debug, Clone, Copy)]
pub struct Adaptive;

impl<T: Real> ReachingLaw<T> for Adaptive {
    fn rate(&self, s: T) -> T {
        let a = T::c(0.5) + T::c(0.4) * smc_core::math::tanh(s.abs() / T::c(0.5));
        T::c(20.0) * s.abs().powf(a) * smc_core::real::sign(s) + s
    }
}

/// The paper's 2-SMC set-up with [`ADAPTIVE`] as a formula, as the Python
/// package and the Monte Carlo build it.
pub fn adaptive_setup() -> motor_plant::ControllerSetup {
    use smc_core::spec::{ControllerSpec, ReachingSpec};
    motor_plant::ControllerSetup::new(ControllerSpec::reaching_2smc(
        ReachingSpec::formula(ADAPTIVE, &ADAPTIVE_PARAMS).expect("the formula is valid"),
    ))
}

/// The paper's 2-SMC (designed surface, `tanh` switching) with the
/// reaching law `law` in its equivalent control, a concrete type.
pub fn adaptive_2smc<L: ReachingLaw<f64>>(
    law: L,
) -> SecondOrderSmc<f64, smc_core::ReachingTerm<L>, Tanh<f64>> {
    let d = design::<f64>();
    SecondOrderSmc::new(
        d.second_order(),
        smc_core::ReachingTerm(law),
        Tanh::new(d.omega).expect("omega > 0"),
    )
    .expect("designed gains are valid")
}

/// The paper's PRRL 2-SMC with the designed gains.
pub fn prrl<T: Real>() -> Prrl2Smc<T> {
    let d = design::<T>();
    Prrl2Smc::prrl(d.second_order(), d.k, d.alpha, d.omega).expect("designed gains are valid")
}

/// The paper's PRRL 2-SMC with the power rate law discretised implicitly.
pub fn prrl_implicit<T: Real>() -> Prrl2SmcImplicit<T> {
    let d = design::<T>();
    Prrl2SmcImplicit::prrl_implicit(d.second_order(), d.k, d.alpha, d.omega)
        .expect("designed gains are valid")
}

/// Eker's 2-SMC with `tanh(s' / Omega)` switching (Eq. 17).
pub fn eker_tanh<T: Real>() -> Eker2Smc<T, Tanh<T>> {
    let d = design::<T>();
    Eker2Smc::eker(d.second_order(), Tanh::new(d.omega).expect("omega > 0"))
        .expect("designed gains are valid")
}

/// Eker's 2-SMC with `sign(s')` switching (Eq. 15).
pub fn eker_sign<T: Real>() -> Eker2Smc<T, Sign> {
    Eker2Smc::eker(design::<T>().second_order(), Sign).expect("designed gains are valid")
}

/// First-order SMC with the designed boundary layer.
pub fn smc<T: Real>() -> Smc<T, ConstantRate<T, Saturation<T>>> {
    let d = design::<T>();
    Smc::classic(d.smc(), d.ks, Saturation::new(d.phi).expect("phi > 0"))
        .expect("designed gains are valid")
}

/// Super-twisting with the designed gains.
pub fn super_twisting<T: Real>() -> SuperTwisting<T> {
    SuperTwisting::new(design::<T>().super_twisting()).expect("designed gains are valid")
}

/// PID tuned by the Ziegler-Nichols ultimate-gain rules on the paper's
/// FOPDT, derivative on the error, default filter.
pub fn pid<T: Real>() -> Pid<T> {
    let d = design::<T>();
    let g = tuning::ultimate_gain(&Fopdt::<T>::paper(), ZnRule::Pid)
        .expect("the paper's FOPDT has an ultimate point")
        .parallel();
    Pid::new(
        PidConfig::new(g.kp, g.ki, g.kd, d.spec.dt, d.spec.u_max)
            .with_derivative_on(smc_core::DerivativeOn::Error),
    )
    .expect("ZN gains are valid")
}

/// The 2-SMC on the PID surface with any reaching law `R` in the
/// equivalent control and `tanh` switching (the PRRL generalised).
pub fn reaching_2smc<T: Real, R: ReachingLaw<T>>(
    law: R,
) -> SecondOrderSmc<T, smc_core::controller::second_order::ReachingTerm<R>, Tanh<T>> {
    let d = design::<T>();
    SecondOrderSmc::new(
        d.second_order(),
        smc_core::controller::second_order::ReachingTerm(law),
        Tanh::new(d.omega).expect("omega > 0"),
    )
    .expect("designed gains are valid")
}

/// The PRRL parameters the floor needs: `alpha` and `1 / Omega`.
pub fn prrl_floor_params<T: Real>() -> (T, T) {
    let d = design::<T>();
    (d.alpha, T::one() / d.omega)
}

/// The floor of one PRRL step: the two transcendental functions it cannot
/// avoid, the power `|s|^alpha` and `tanh(s' / Omega)`, through the same
/// `num_traits::Float` methods the controller calls, on the arguments it
/// sees. The power follows the rule of [`smc_core::reaching::PowerRate`]:
/// a square root at `alpha = 1/2` (the designed exponent), `powf`
/// otherwise. The two calls have independent arguments, as in the step,
/// so an out-of-order core overlaps them.
#[inline(always)]
pub fn floor<T: Real>(alpha: T, inv_omega: T, s: T, s_dot: T) -> T {
    let p = if alpha == T::c(0.5) {
        s.abs().sqrt()
    } else {
        s.abs().powf(alpha)
    };
    p + (s_dot * inv_omega).tanh()
}

/// Applies a switching function; generic helper for the benchmarks.
#[inline(always)]
pub fn switch<T: Real, W: SwitchingFunction<T>>(w: &W, x: T) -> T {
    w.eval(x)
}
