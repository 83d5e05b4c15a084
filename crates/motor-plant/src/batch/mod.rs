//! A batched Monte Carlo engine: many closed-loop runs of one controller
//! on one scenario, differing only in the plant's coefficients (the
//! per-run uncertainty draw), evaluated side by side in SIMD lanes, with
//! the step metrics computed while the runs go instead of from recorded
//! signals.
//!
//! # What it covers
//!
//! [`BatchSetup::new`] accepts (and says why it refuses anything else,
//! [`NotCovered`]):
//!
//! - the controller: the PRRL 2-SMC ([`ControllerSpec::Prrl`], any gains,
//!   any start (bumpless, on the surface or neither), derived or printed
//!   law), Eker's 2-SMC ([`ControllerSpec::Eker`] with any switching
//!   function) and the reaching-law 2-SMC with the power rate law
//!   ([`ControllerSpec::Reaching2Smc`], any switching function); the power
//!   rate law in either discretisation: explicit, `alpha = 1/2` by a
//!   square root as the scalar step, any other `alpha` by
//!   [`math::pow_pos`]; implicit (`smc_core::reaching::implicit`), `alpha
//!   = 1/2` by the scalar step's closed form (its overflow fallback a
//!   selection per lane), any other `alpha` by its fixed count of Newton
//!   iterations with [`math::pow_pos`] for `powf`; a reaching law written
//!   as a formula (`smc_core::FormulaRate`, explicit), its program run
//!   once per vector of eight lanes, each operation a vector operation
//!   (the lane-wise `tanh`, `exp`, `ln` and power of [`math`] where every
//!   lane is in their domain, within 1e-14 relative of the scalar law,
//!   tested); another reaching law (implicit or not) or an encoder
//!   observer is not covered;
//! - the scenario: the nominal plant (any model, each run's coefficients
//!   given by the caller, e.g. from the uncertainty draw), any reference
//!   (evaluated once per sample for all lanes), ideal sensor with `y'`
//!   measured, no disturbance, any number of substeps, with or without an
//!   actuator limit;
//! - the metrics: the twelve of a Monte Carlo row over the whole run (rise
//!   and settling time, overshoot, steady-state error, IAE, ISE, ITAE,
//!   total variation, control energy, reaching time, max `|u|`, final
//!   speed), with any band, window and reaching threshold, and the
//!   chattering of the command over the steady window of the steady-state
//!   error ([`scalar_chattering`]: total variation, chattering index and
//!   standard deviation, streamed: the sums of `u - u_0` and `(u - u_0)^2`
//!   about the window's first command `u_0`, equal to the two-pass
//!   standard deviation of the recorded window within 1e-12 relative,
//!   tested); the RMS above a cutoff, a spectral metric, is not streamed
//!   (not covered).
//!
//! # Layout and lanes
//!
//! Runs are processed in groups of [`LANES`] (64): every quantity of the
//! loop (plant state, surface state, metric accumulators) is an array of
//! eight [`lane::V`], eight `f64` each, one lane per run (structure of
//! arrays). Eight vectors rather than four because the loop is bound by
//! the latency of a sample's chain of dependent operations (the
//! controller, then the plant), not by the arithmetic: twice
//! as many independent vectors per sample nearly halve the time per
//! lane-step (12.8 against 6.7 ns on the 2-vCPU AVX-512 machine of
//! BENCHMARKS.md, "Sixty-four lanes"), the chain being as long. Every
//! operation on a `V` is eight independent scalar
//! operations, which the compiler emits as one 512-bit instruction with
//! AVX-512 or two 256-bit ones with AVX2; each branch of the scalar code
//! is a per-lane selection (both sides computed). The instruction set is
//! chosen at run time by [`pulp::Arch`]: the loop is inlined into the
//! function pulp compiles for each (x86-64-v4, v3, and the portable
//! baseline), with no `unsafe` here. Nothing is fused into an FMA (the one FMA pair of
//! [`math::div_by`] reproduces a division bit for bit) and the
//! order of every operation is the scalar path's, so that each lane
//! computes the numbers of the scalar step (`smc_core`), the RK4 of
//! [`crate::sim`] (the substep as its map, [`crate::plant::Rk4Map`], with
//! the same coefficients from the same function) and the metrics of [`crate::metrics::StepMetrics`]
//! (reproduced by [`scalar_metrics`]), with two exceptions: `tanh` of
//! `|x| >= 0.5` and the powers of `alpha != 1/2` (`|s|^alpha`, and in the
//! implicit step also the `q^(1/alpha - 1)` of each Newton iteration) are
//! this module's lane-wise routines ([`math`], within 2 ulp of the
//! platform's, which the scalar step takes there, and within `2 + p/3`
//! ulp for the exponents `p = 1/alpha - 1 > 1`; below 0.5 both take the
//! polynomial of `smc_core::math`, and `alpha = 1/2` the correctly rounded
//! square root, in both discretisations), so a lane agrees with its scalar
//! run to rounding, not bit for bit (tested to 1e-9 relative on every
//! metric; the largest difference seen is 4e-12, on the steady-state
//! error, a difference of nearly equal numbers; 3e-13 for the implicit
//! PRRL at `alpha = 0.3`). The implicit Newton iteration converges to the
//! root whatever the rounding of the power, so its rate is the scalar
//! one's within `1e-14` relative (5e-16 seen; the kernel's tests). At
//! `alpha = 1/2` with a switching function of IEEE operations only (sign,
//! saturation, smooth) every operation is the scalar step's, and a run's
//! metrics are the scalar run's bit for bit (tested for the implicit
//! reaching-law 2-SMC with the sign and the saturation). The metric
//! sums run in the scalar order, from the same starting values. The
//! metrics need no recorded signal: a group's whole state is about 21 KB,
//! whatever the run length.
//!
//! A sample is one loop over the group's vectors, each running the
//! controller, the metrics and the plant's substeps of its lanes (a loop,
//! not written out: eight copies of a vector's code, 85 KB per loop on
//! AVX2, would not fit the instruction cache; see `opaque` in the kernel).
//!
//! Three loops are monomorphised, the PRRL with the `tanh` switching at
//! `alpha = 1/2` and at any other `alpha` in the explicit discretisation,
//! and at `alpha = 1/2` in the implicit one (the third adds about 2 s, 4 %,
//! to the release build of this crate); every other pairing of a term and
//! a switching function (the implicit PRRL at `alpha != 1/2`, whose
//! Newton iterations cost far more than the branch, among them) runs one
//! shared loop that chooses them by a branch per vector (monomorphising
//! all 20 pairings, for each of the three instruction sets, would take
//! minutes to compile; BENCHMARKS.md, "Shared loop").
//! On the portable baseline the FMA of [`math::div_by`] is the library's
//! software `fma`: exact, and slower than the division it replaces there.
//!
//! A lane does not depend on the others of its group (no reduction across
//! lanes), so results do not depend on the grouping, the thread count or
//! the shards a caller splits the runs into.
//!
//! # Rare paths
//!
//! The scalar controller has paths that a bounded run never takes: a
//! non-finite input (fault: hold the last command), a NaN `s'` or command,
//! an overflowing state (restart). A lane that would take one is marked
//! [`LaneOutcome::NeedsScalar`] and its run is left to the caller to redo
//! on the scalar path, so that those paths need no batched copy. So is a
//! run that diverges (a plant state that becomes non-finite, whose
//! metrics [`crate::sim`] makes NaN): it is found there, with the sample
//! where it happened. The test is one per lane and sample, a sum of the
//! values the scalar step checks, times zero, accumulated: zero while
//! they are all finite, NaN for ever after one is not (see `probe` in the
//! kernel). Where the sum of finite values overflows (values near the
//! largest `f64`) it is a false alarm, which costs the scalar run and
//! changes no result.

pub mod lane;
pub mod math;

#[cfg(doc)]
use crate::controllers::ControllerSpec;
use crate::controllers::{ControllerSetup, ReachingSpec, SwitchingSpec};
use crate::plant::NominalPlant;
use crate::reference::ReferenceSpec;
use crate::sim::{PlantSpec, Scenario, SimError};

/// A run's plant: its coefficients `(An + dA, Bn + dB, Cn + dC)`.
pub type Coefficients = (f64, f64, f64);

/// Runs per group: the width of every array of the loop.
pub const LANES: usize = 64;

/// Options of the metrics: settling `band` (fraction of the step, > 0),
/// steady-state `window` (s, > 0; `None`: the last 10 % of the run) and the
/// `|s|` threshold `reaching_eps` (>= 0) of the reaching time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricOptions {
    /// Settling band, fraction of the step.
    pub band: f64,
    /// Steady-state window, s.
    pub window: Option<f64>,
    /// Reaching threshold on `|s|`.
    pub reaching_eps: f64,
}

/// Why a configuration is not covered by the batched engine (the caller
/// then takes the scalar path). The text names what is not covered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotCovered(pub &'static str);

impl core::fmt::Display for NotCovered {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "not covered by the batched engine: {}", self.0)
    }
}

impl std::error::Error for NotCovered {}

/// The equivalent-control term of the 2-SMC.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::large_enum_variant)] // a formula's program, read in place
enum Term {
    /// `beta k |s|^alpha sign(s)`; `half`: `alpha = 1/2` (a square root).
    PowerRate { k: f64, alpha: f64, half: bool },
    /// The power rate law's implicit (backward Euler) step at the
    /// controller's period `h`, `beta k q sign(s)` with `q` the root of
    /// `q^(1/alpha) + h k q = |s|`; `hk = h k` as the scalar step forms it;
    /// `half`: `alpha = 1/2` (the closed form).
    ImplicitPowerRate {
        k: f64,
        alpha: f64,
        half: bool,
        hk: f64,
    },
    /// Eker's `-beta s'`.
    Measured,
    /// `beta rate(s)` of a law given as a formula (explicit), its program
    /// run once for the eight lanes of a vector, each operation a vector
    /// operation (`formula`: the IEEE ones the scalar law's bits, `tanh`,
    /// `exp`, `ln` and the power [`math`]'s lane-wise routines), or lane by
    /// lane by the scalar program where it needs more registers than the
    /// vector evaluation has.
    Formula(smc_core::formula::Program<f64>),
}

/// The switching function on `s'`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Switch {
    Tanh { inv_omega: f64 },
    Sign,
    Saturation { inv_phi: f64 },
    Smooth { delta: f64 },
}

/// A checked configuration of the batched engine: the controller's
/// constants as the scalar controller computes them, and the scenario's
/// loop parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchSetup {
    term: Term,
    switch: Switch,
    kp: f64,
    ki: f64,
    kd: f64,
    beta: f64,
    decay: f64,
    gain: f64,
    lambda1: f64,
    ks: f64,
    an: f64,
    bn_used: f64,
    inv_kd_cn: f64,
    c_dt: f64,
    u_max: f64,
    bumpless: bool,
    on_surface: bool,
    reference: ReferenceSpec,
    dt: f64,
    n: usize,
    substeps: u32,
    limit: f64,
    opts: MetricOptions,
}

fn switch_of(spec: &SwitchingSpec) -> Result<Switch, NotCovered> {
    Ok(match *spec {
        SwitchingSpec::Tanh { omega } => Switch::Tanh {
            inv_omega: 1.0 / omega,
        },
        SwitchingSpec::Sign => Switch::Sign,
        SwitchingSpec::Saturation { phi } => Switch::Saturation { inv_phi: 1.0 / phi },
        SwitchingSpec::Smooth { delta } => Switch::Smooth { delta },
        SwitchingSpec::FormulaSwitching { .. } => {
            return Err(NotCovered("a switching function given as a formula"));
        }
    })
}

impl BatchSetup {
    /// The batched form of `setup` on `scenario` with metric options
    /// `opts`. `Ok(Err(NotCovered))` for a configuration the engine does
    /// not cover; `Err` for an invalid one (the error of the scalar path:
    /// the controller's, naming its parameter, or the scenario's).
    pub fn new(
        setup: &ControllerSetup,
        scenario: &Scenario,
        opts: &MetricOptions,
    ) -> Result<Result<Self, NotCovered>, BatchError> {
        // the scalar path's validation, with its errors
        setup.build_any().map_err(BatchError::Controller)?;
        scenario.validate().map_err(BatchError::Scenario)?;
        if !(opts.band.is_finite() && opts.band > 0.0) {
            return Err(BatchError::Option("band"));
        }
        if opts.window.is_some_and(|w| !(w.is_finite() && w > 0.0)) {
            return Err(BatchError::Option("window"));
        }
        if !(opts.reaching_eps.is_finite() && opts.reaching_eps >= 0.0) {
            return Err(BatchError::Option("reaching_eps"));
        }
        Ok(Self::covered(setup, scenario, opts))
    }

    fn covered(
        setup: &ControllerSetup,
        scenario: &Scenario,
        opts: &MetricOptions,
    ) -> Result<Self, NotCovered> {
        if setup.float != smc_core::spec::Float::F64 {
            return Err(NotCovered("an f32 controller"));
        }
        if setup.observer.is_some() {
            return Err(NotCovered("an encoder observer"));
        }
        if setup.shaper.is_some() {
            return Err(NotCovered("a set-point shaper"));
        }
        if !matches!(scenario.plant, PlantSpec::Nominal { .. }) {
            return Err(NotCovered("a plant other than the nominal one"));
        }
        if !scenario.sensor.is_ideal() {
            return Err(NotCovered("a sensor model (noise, encoder or delay)"));
        }
        if !scenario.measure_y_dot {
            return Err(NotCovered("an estimated y' (measure_y_dot = false)"));
        }
        if !scenario.disturbances.is_empty() {
            return Err(NotCovered("a disturbance"));
        }
        let Some(p) = setup.controller.second_order() else {
            return Err(NotCovered("a controller other than the 2-SMCs"));
        };
        let implicit = p.discretisation == smc_core::Discretisation::Implicit;
        let term = match p.law.reaching() {
            None => Term::Measured,
            Some(ReachingSpec::PowerRate { k, alpha }) if implicit => Term::ImplicitPowerRate {
                k,
                alpha,
                half: alpha == 0.5,
                // `h * self.k` of the scalar step, with `h` the
                // controller's period
                hk: setup.dt * k,
            },
            Some(ReachingSpec::PowerRate { k, alpha }) => Term::PowerRate {
                k,
                alpha,
                half: alpha == 0.5,
            },
            Some(ReachingSpec::FormulaRate { expr, params }) if !implicit => {
                let f = smc_core::formula::Formula { expr, params };
                let law = smc_core::FormulaRate::<f64>::from_formula(&f)
                    .map_err(|_| NotCovered("an invalid formula"))?;
                Term::Formula(*law.program())
            }
            Some(_) => return Err(NotCovered("a controller other than the 2-SMCs")),
        };
        let cn = setup
            .model
            .model()
            .map_err(|_| NotCovered("an invalid model"))?
            .cn;
        // an implicit Eker's switching is its widened boundary layer, as built
        let switching = p
            .switching(cn, setup.dt)
            .map_err(|_| NotCovered("a switching function without an implicit form"))?;
        let switch = switch_of(&switching)?;
        let (surface, lambda1, ks, bumpless, printed) =
            (p.surface, p.lambda1, p.ks, p.bumpless, p.printed);
        // the model and surface constants exactly as smc-core computes
        // them (the controller was built above, so they are valid)
        let model = setup
            .model
            .model()
            .map_err(|_| NotCovered("an invalid model"))?;
        let (beta, dt) = (surface.beta, setup.dt);
        let em1 = <f64 as num_traits::Float>::exp_m1(-beta * dt);
        Ok(Self {
            term,
            switch,
            kp: surface.kp,
            ki: surface.ki,
            kd: surface.kd,
            beta,
            decay: 1.0 + em1,
            gain: -em1 / beta,
            lambda1,
            ks,
            an: model.an,
            bn_used: if printed { 0.0 } else { model.bn },
            inv_kd_cn: 1.0 / (surface.kd * model.cn),
            c_dt: dt,
            u_max: setup.u_max,
            bumpless,
            on_surface: surface.on_surface,
            reference: scenario.reference,
            dt: scenario.dt,
            n: scenario.samples(),
            substeps: scenario.substeps,
            limit: scenario.actuator_limit.unwrap_or(f64::INFINITY),
            opts: *opts,
        })
    }

    /// The number of samples of every run.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// Runs `plants.len()` runs, plant `i` (its coefficients `(An + dA,
    /// Bn + dB, Cn + dC)`, see [`lane_plant`]) into `out[i]`, group by
    /// group; `out` must be as long as `plants` (the extra entries of the
    /// longer are left alone). The instruction set is chosen at run time.
    pub fn run(&self, plants: &[Coefficients], out: &mut [LaneOutcome]) {
        roomy(|| {
            let arch = pulp::Arch::new();
            for (plants, out) in plants.chunks(LANES).zip(out.chunks_mut(LANES)) {
                arch.dispatch(Group {
                    setup: self,
                    plants,
                    out,
                });
            }
        });
    }

    /// [`run`](Self::run) without run-time dispatch: the portable code
    /// (for tests and benchmarks of the dispatch itself).
    pub fn run_portable(&self, plants: &[Coefficients], out: &mut [LaneOutcome]) {
        roomy(|| {
            for (p, o) in plants.chunks(LANES).zip(out.chunks_mut(LANES)) {
                kernel::run_group(self, p, o);
            }
        });
    }
}

/// Stack for the loop of an unoptimised build, which keeps every
/// temporary of the vector code in its frame (megabytes; an
/// optimised build needs a few kilobytes).
const DEBUG_STACK: usize = 256 << 20;

/// Runs `f` here in an optimised build; in an unoptimised one (debug
/// assertions on) on a scoped thread with [`DEBUG_STACK`] of stack, or
/// here when no thread can be started.
fn roomy(f: impl FnOnce() + Send) {
    if !cfg!(debug_assertions) {
        f();
        return;
    }
    let mut f = Some(f);
    std::thread::scope(|scope| {
        let spawned = std::thread::Builder::new()
            .stack_size(DEBUG_STACK)
            .spawn_scoped(scope, || {
                if let Some(f) = f.take() {
                    f();
                }
            });
        if let Ok(handle) = spawned {
            // a panic of the loop (there is none to expect) leaves the
            // lanes `Pending`
            let _ = handle.join();
        }
    });
    if let Some(f) = f.take() {
        f();
    }
}

/// One group as a [`pulp::WithSimd`] operation: its `with_simd` and the
/// whole loop are inlined into the function pulp compiles for each
/// instruction set (a closure would be compiled once, without them).
struct Group<'a> {
    setup: &'a BatchSetup,
    plants: &'a [Coefficients],
    out: &'a mut [LaneOutcome],
}

impl pulp::WithSimd for Group<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        kernel::run_group(self.setup, self.plants, self.out);
    }
}

/// An invalid configuration (the scalar path would refuse it too).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum BatchError {
    /// The controller's parameters (the error names the parameter).
    Controller(smc_core::Error),
    /// The scenario's.
    Scenario(SimError),
    /// A metric option, named.
    Option(&'static str),
}

impl core::fmt::Display for BatchError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BatchError::Controller(e) => write!(f, "invalid controller: {e}"),
            BatchError::Scenario(e) => write!(f, "{e}"),
            BatchError::Option(p) => write!(f, "parameter `{p}` is out of range"),
        }
    }
}

impl std::error::Error for BatchError {}

/// The true plant coefficients `(An + dA, Bn + dB, Cn + dC)` of a nominal
/// `scenario` with its uncertainty resolved, as the scalar simulation
/// builds them; the scalar path's error where it would refuse the run.
pub fn lane_plant(scenario: &Scenario) -> Result<Coefficients, SimError> {
    scenario.validate()?;
    match &scenario.plant {
        PlantSpec::Nominal { model } => {
            let dev = scenario.uncertainty.resolve()?;
            Ok(NominalPlant::with_deviations(&model.model()?, &dev)?.coefficients())
        }
        _ => Err(SimError::Param(crate::ParamError::Inconsistent {
            name: "plant",
            why: "the batched engine runs the nominal plant only",
        })),
    }
}

/// The result of one lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LaneOutcome {
    /// Not run (yet).
    Pending,
    /// The run finished on the common path of the step, without
    /// diverging: its metrics (in the order of [`scalar_metrics`]: rise
    /// time, settling time, overshoot, steady-state error, IAE, ISE, ITAE,
    /// total variation, control energy, reaching time, max `|u|`, final
    /// speed; NaN where one does not apply).
    Done {
        /// The metrics.
        metrics: [f64; 12],
        /// The chattering of the command over the steady window, in the
        /// order of [`scalar_chattering`]: total variation (V), chattering
        /// index (V/s), standard deviation (V).
        chattering: [f64; 3],
    },
    /// The run diverged, or took a path the batched step does not
    /// reproduce (a fault or a restart of the controller), or may have
    /// (see "Rare paths" in the module docs): redo it on the scalar path.
    NeedsScalar,
}

mod formula;
mod kernel;

/// The chattering of a recorded scalar run, as the Monte Carlo's row
/// defines it (the reference the batched engine reproduces):
/// [`steady_chattering`](crate::metrics::steady_chattering) of the command
/// `u` over the steady window of the step metrics (the last `window`
/// seconds, default the last 10 % of the run): total variation (V),
/// chattering index (V/s), standard deviation (V); all NaN for a diverged
/// run or a window of fewer than 2 samples.
pub fn scalar_chattering(run: &crate::Run, opts: &MetricOptions) -> [f64; 3] {
    let n = run.t.len();
    if n < 2 || run.diverged_at.is_some() {
        return [f64::NAN; 3];
    }
    let duration = run.t[n - 1] - run.t[0];
    let window = opts.window.unwrap_or(0.1 * duration).max(f64::MIN_POSITIVE);
    crate::metrics::steady_chattering(&run.t, &run.u, window)
}

/// The metrics of a recorded scalar run, as the Monte Carlo's row defines
/// them (the reference the batched engine reproduces): all NaN for a
/// diverged run or one of fewer than 2 samples; else
/// [`StepMetrics::compute`](crate::metrics::StepMetrics::compute) from
/// the first speed to the last reference, a metric that does not apply
/// NaN, then max `|u|` and the final speed.
pub fn scalar_metrics(run: &crate::Run, opts: &MetricOptions) -> [f64; 12] {
    let nan = f64::NAN;
    let mut out = [nan; 12];
    let n = run.t.len();
    if n < 2 || run.diverged_at.is_some() {
        return out;
    }
    let duration = run.t[n - 1] - run.t[0];
    let window = opts.window.unwrap_or(0.1 * duration).max(f64::MIN_POSITIVE);
    let sm = crate::metrics::StepMetrics::compute(
        &run.step_response(),
        run.y_true[0],
        run.r[n - 1],
        opts.band,
        window,
        opts.reaching_eps,
    );
    let fields = [
        sm.rise_time,
        sm.settling_time,
        sm.overshoot,
        sm.steady_state_error,
        sm.iae,
        sm.ise,
        sm.itae,
        sm.total_variation,
        sm.control_energy,
        sm.reaching_time,
    ];
    for (o, f) in out.iter_mut().zip(fields) {
        *o = f.unwrap_or(nan);
    }
    out[10] = run.u.iter().fold(0.0, |a: f64, u| a.max(u.abs()));
    out[11] = run.y_true[n - 1];
    out
}
