//! Closed-loop simulation of a controller and a plant.
//!
//! A [`Scenario`] (see [`crate::scenario`]: the specification and its
//! validation) is plain data (serde), so it can be built in code, read
//! from a JSON file or sent from Python. [`simulate`] runs it with any
//! [`smc_core::Controller`]:
//!
//! * the controller runs every `dt` seconds; its command is held (zero-order
//!   hold) and clamped to the actuator limit;
//! * the plant is integrated over each sample by `substeps` RK4 substeps of
//!   `h = dt / substeps`, with the disturbance sampled at the start, middle
//!   and end of each substep;
//! * at every sample `k` (time `t_k = k dt`, `k = 0 .. n-1`,
//!   `n = round(duration / dt)`) the reference, the true and measured
//!   output, the whole controller breakdown, the plant state and the
//!   disturbance are recorded into a [`Run`], whose buffers are allocated
//!   once with exact capacity before the loop (nothing is allocated per
//!   step); [`simulate_into`] reuses the buffers of an earlier run, so that
//!   a loop of runs (a Monte Carlo study, a benchmark) allocates nothing.
//!
//! # Performance
//!
//! The loop is monomorphised on the plant, the controller, an ideal sensor
//! and the presence of a disturbance, records into a block of samples on
//! the stack that is appended to the [`Run`] every 64 samples, and
//! converts the reference to model units only when it changes. None of
//! this changes a bit of the results: `tests/sim_checksum.rs` compares
//! every buffer of a set of scenarios with checksums of the loop as it was
//! before these optimisations. [`simulate_any_into`] runs a built
//! [`ControllerSetup`](crate::ControllerSetup) with the parts its scenario
//! leaves idle (a `y'` estimator when `y'` is measured) out of the loop.
//!
//! # Units
//!
//! Speeds in the scenario and in the [`Run`] are in rpm (references,
//! true and measured speed), derivatives in rpm/s and rpm/s^2; the
//! controller works in model units (krpm, V, s) and the conversion uses
//! [`smc_core::RPM_PER_UNIT`]. The recorded controller breakdown (`e`, `e'`,
//! `s`, `s'`) stays in the controller's units. The plant states are in the
//! plant's own units (see [`crate::plant`]).
//!
//! # Order of events within sample `k`
//!
//! 1. `r(t_k)`; true output `y(t_k)`, `y'(t_k)` (with the command of the
//!    previous sample acting); measurement through the sensor model.
//! 2. Controller step (given the encoder's raw count too, where the sensor
//!    has an encoder); command clamped to `actuator_limit`, and the
//!    clamped value told to the controller ([`Controller::applied`], which
//!    an encoder observer uses to predict the next sample).
//! 3. Everything recorded.
//! 4. Plant integrated from `t_k` to `t_{k+1}` with that command held.
//!
//! A sample whose true speed lies beyond [`MAX_SPEED_RPM`] (1e7 rpm, the
//! physical range) or is not finite ends the run at step 1: the run
//! diverged, [`Run::diverged_at`] says when, and the buffers end before
//! that sample.

use serde::{Deserialize, Serialize};
use smc_core::{Controller, Fopdt, Measurement, RPM_PER_UNIT, Reference};

use crate::ParamError;
use crate::disturbance::Disturbance;
use crate::plant::{DrivePlant, FopdtPlant, NominalPlant, Plant};
use crate::reference::{RefSample, ReferenceSpec};
pub use crate::scenario::{MAX_SAMPLES, ModelSpec, PlantSpec, Scenario, SimError};
use crate::sensor::Sensor;
use smc_core::error::check;
use smc_core::real::all_finite;

/// The signals a [`Run`] records, a set of the names of its buffers:
/// [`Record::ALL`] by default. A run that records fewer signals costs
/// less memory (8 bytes per sample and signal) and less time per sample;
/// the buffers of the signals left out stay empty, and the time `t` is
/// always recorded (it is the run's length). Nothing else changes: the
/// signals recorded are bit for bit those of a run that records all.
///
/// ```
/// use motor_plant::{ControllerSetup, Record, Run, Scenario, simulate_into};
/// let mut run = Run::recording(Record::from_names(["y_true", "u"]).unwrap());
/// let mut c = ControllerSetup::default().build().unwrap();
/// simulate_into(&Scenario::default(), &mut c, &mut run).unwrap();
/// assert_eq!(run.u.len(), run.len());
/// assert!(run.s.is_empty() && run.states.is_empty());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "Vec<String>", into = "Vec<String>")]
pub struct Record(u32);

impl Record {
    /// The names of the signals, in the order of the bits (and of the
    /// fields of [`Run`]): every per-sample `f64` buffer, then `status`
    /// and `states`.
    pub const NAMES: [&'static str; 19] = [
        "t",
        "r",
        "r_dot",
        "r_ddot",
        "y_true",
        "y_dot_true",
        "y_meas",
        "y_dot_meas",
        "u",
        "u_applied",
        "u_eq",
        "u_sw",
        "s",
        "s_dot",
        "e",
        "e_dot",
        "d",
        "status",
        "states",
    ];
    /// Every signal (the default).
    pub const ALL: Record = Record((1 << 19) - 1);
    /// The time alone (always recorded).
    pub const T: Record = Record(1);
    /// What the step metrics of [`crate::metrics::StepResponse`] read:
    /// `t, r, y_true, u, u_applied, s`.
    pub const METRICS: Record = Record(1 | 1 << 1 | 1 << 4 | 1 << 8 | 1 << 9 | 1 << 12);

    /// The set of the named signals (and `t`). Error:
    /// [`ParamError::Inconsistent`] naming `record` for an unknown name.
    pub fn from_names<S: AsRef<str>>(
        names: impl IntoIterator<Item = S>,
    ) -> Result<Self, ParamError> {
        let mut bits = Self::T.0;
        for name in names {
            let i = Self::NAMES.iter().position(|n| *n == name.as_ref()).ok_or(
                ParamError::Inconsistent {
                    name: "record",
                    why: "names a signal that a run does not have (see Record::NAMES)",
                },
            )?;
            bits |= 1 << i;
        }
        Ok(Self(bits))
    }

    /// Whether the signal of index `i` of [`NAMES`](Self::NAMES) is
    /// recorded.
    #[inline(always)]
    pub const fn has_index(self, i: usize) -> bool {
        self.0 & (1 << i) != 0
    }

    /// Whether the named signal is recorded (false for an unknown name).
    pub fn has(self, name: &str) -> bool {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .is_some_and(|i| self.has_index(i))
    }

    /// Whether every signal of `other` is recorded.
    pub const fn contains(self, other: Record) -> bool {
        self.0 & other.0 == other.0
    }

    /// The union of two sets.
    pub const fn union(self, other: Record) -> Record {
        Record(self.0 | other.0)
    }

    /// The names of the recorded signals, in the order of
    /// [`NAMES`](Self::NAMES).
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        Self::NAMES
            .iter()
            .enumerate()
            .filter(move |(i, _)| self.has_index(*i))
            .map(|(_, n)| *n)
    }
}

impl Default for Record {
    fn default() -> Self {
        Self::ALL
    }
}

impl TryFrom<Vec<String>> for Record {
    type Error = ParamError;
    fn try_from(names: Vec<String>) -> Result<Self, ParamError> {
        Self::from_names(names)
    }
}

impl From<Record> for Vec<String> {
    fn from(r: Record) -> Self {
        r.names().map(str::to_owned).collect()
    }
}

/// Everything recorded by a simulation, one entry per controller sample
/// `k` (time `t[k] = k dt`) in every `Vec` of a recorded signal (see
/// [`Record`]; all by default), except `states` (row-major, `n_states`
/// entries per sample). The buffers of the signals not recorded are empty.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Run {
    /// The signals recorded (all unless the run was made with
    /// [`Run::recording`]); a reused run keeps its set.
    #[serde(default)]
    pub recorded: Record,
    /// Controller sample period, s.
    pub dt: f64,
    /// RK4 substeps per sample.
    pub substeps: u32,
    /// Whether `y'` was given to the controller.
    pub measure_y_dot: bool,
    /// Names of the plant states (with units), `n_states` of them.
    pub state_names: Vec<String>,
    /// Number of plant states.
    pub n_states: usize,
    /// Time `t_k`, s.
    pub t: Vec<f64>,
    /// Reference `r`, rpm.
    pub r: Vec<f64>,
    /// Reference derivative `r'`, rpm/s.
    pub r_dot: Vec<f64>,
    /// Reference second derivative `r''`, rpm/s^2.
    pub r_ddot: Vec<f64>,
    /// True output speed `y`, rpm.
    pub y_true: Vec<f64>,
    /// True `y'`, rpm/s.
    pub y_dot_true: Vec<f64>,
    /// Measured speed (after encoder, noise, delay), rpm.
    pub y_meas: Vec<f64>,
    /// Measured `y'`, rpm/s (given to the controller only when
    /// `measure_y_dot`).
    pub y_dot_meas: Vec<f64>,
    /// Controller command `u`, V (already within the controller's `u_max`).
    pub u: Vec<f64>,
    /// Voltage applied to the plant (`u` clamped to the actuator limit), V.
    pub u_applied: Vec<f64>,
    /// Equivalent-control part `u_eq`, V (controller breakdown).
    pub u_eq: Vec<f64>,
    /// Switching part `u_sw`, V (controller breakdown).
    pub u_sw: Vec<f64>,
    /// Sliding variable `s`, controller units (built from krpm errors).
    pub s: Vec<f64>,
    /// `s'`, controller units per second.
    pub s_dot: Vec<f64>,
    /// Tracking error `e = r - ym` as the controller saw it, krpm.
    pub e: Vec<f64>,
    /// `e'`, krpm/s.
    pub e_dot: Vec<f64>,
    /// Controller status flags ([`smc_core::Status`] bits).
    pub status: Vec<u8>,
    /// Disturbance `d(t_k)`, the plant's disturbance unit.
    pub d: Vec<f64>,
    /// Plant states at `t_k`, row-major, plant units.
    pub states: Vec<f64>,
    /// Set when the run diverged: the time (s) of the first sample whose
    /// true speed lies beyond [`MAX_SPEED_RPM`] (or is not finite) or
    /// whose `y'` is not finite; the run stops there and the buffers end
    /// before it.
    pub diverged_at: Option<f64>,
}

/// The physical range of a simulated speed, rpm: a run whose true speed
/// leaves `[-MAX_SPEED_RPM, MAX_SPEED_RPM]` has diverged
/// ([`Run::diverged_at`]). 1e7 rpm is ten times the fastest electric
/// machines built, and a rotor of 1 mm radius turning at it has a tip
/// speed of 1 km/s, beyond the burst speed of any rotor material: no
/// drive reaches it, so a speed beyond it is the closed loop or the
/// integration diverging (a sample period or RK4 step too long for the
/// plant, gains that destabilise it), not a motor. The loop tests it where
/// it tests that the speed is finite, at no cost per sample.
pub const MAX_SPEED_RPM: f64 = 1e7;

/// Index of `status` in [`Record::NAMES`].
const STATUS: usize = 17;
/// Index of `states` in [`Record::NAMES`].
const STATES: usize = 18;

impl Run {
    /// The signals the step metrics read (true speed, command, applied
    /// command, `s`), for [`crate::metrics::StepMetrics::compute`].
    pub fn step_response(&self) -> crate::metrics::StepResponse<'_> {
        crate::metrics::StepResponse {
            t: &self.t,
            r: &self.r,
            y: &self.y_true,
            u: &self.u,
            u_applied: &self.u_applied,
            s: &self.s,
        }
    }

    /// An empty run that records the signals of `record` (and `t`).
    pub fn recording(record: Record) -> Self {
        Self {
            recorded: record.union(Record::T),
            ..Self::default()
        }
    }

    /// Empties every buffer and reserves room for exactly `n` samples of a
    /// plant with `names.len()` states: a fresh `Run` gets buffers of
    /// exactly that capacity, a reused one keeps its allocations (and
    /// grows them only when `n` exceeds them), so repeated runs allocate
    /// nothing.
    /// Sizes every buffer for `n` samples. The reservations are fallible: a
    /// run too long for the memory at hand is an error naming `duration`,
    /// not an abort of the process.
    fn prepare(
        &mut self,
        n: usize,
        names: &[&str],
        dt: f64,
        substeps: u32,
        y_dot: bool,
    ) -> Result<(), ParamError> {
        self.dt = dt;
        self.substeps = substeps;
        self.measure_y_dot = y_dot;
        if !self
            .state_names
            .iter()
            .map(String::as_str)
            .eq(names.iter().copied())
        {
            self.state_names = names.iter().map(|s| (*s).to_owned()).collect();
        }
        self.n_states = names.len();
        self.diverged_at = None;
        let too_long = ParamError::OutOfRange {
            name: "duration",
            range: "(0, a length whose buffers fit in memory]",
        };
        let rec = self.recorded.union(Record::T);
        for (i, v) in self.f64_buffers().into_iter().enumerate() {
            v.clear();
            if rec.has_index(i) {
                v.try_reserve_exact(n).map_err(|_| too_long)?;
            }
        }
        self.status.clear();
        if rec.has_index(STATUS) {
            self.status.try_reserve_exact(n).map_err(|_| too_long)?;
        }
        self.states.clear();
        if rec.has_index(STATES) {
            let n_states = n.checked_mul(names.len()).ok_or(too_long)?;
            self.states
                .try_reserve_exact(n_states)
                .map_err(|_| too_long)?;
        }
        Ok(())
    }

    /// Every per-sample `f64` buffer but `states`, in declaration order.
    fn f64_buffers(&mut self) -> [&mut Vec<f64>; 17] {
        [
            &mut self.t,
            &mut self.r,
            &mut self.r_dot,
            &mut self.r_ddot,
            &mut self.y_true,
            &mut self.y_dot_true,
            &mut self.y_meas,
            &mut self.y_dot_meas,
            &mut self.u,
            &mut self.u_applied,
            &mut self.u_eq,
            &mut self.u_sw,
            &mut self.s,
            &mut self.s_dot,
            &mut self.e,
            &mut self.e_dot,
            &mut self.d,
        ]
    }

    /// Number of recorded samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The plant state at sample `k`, plant units.
    pub fn state(&self, k: usize) -> Option<&[f64]> {
        self.states.get(k * self.n_states..(k + 1) * self.n_states)
    }

    /// Sample `k` as one row, for logging: `None` past the end, or when
    /// the run does not record every signal (a row has them all).
    pub fn sample(&self, k: usize) -> Option<Sample<'_>> {
        if !self.recorded.contains(Record::ALL) {
            return None;
        }
        Some(Sample {
            t: *self.t.get(k)?,
            r: *self.r.get(k)?,
            r_dot: *self.r_dot.get(k)?,
            r_ddot: *self.r_ddot.get(k)?,
            y_true: *self.y_true.get(k)?,
            y_dot_true: *self.y_dot_true.get(k)?,
            y_meas: *self.y_meas.get(k)?,
            y_dot_meas: *self.y_dot_meas.get(k)?,
            u: *self.u.get(k)?,
            u_applied: *self.u_applied.get(k)?,
            u_eq: *self.u_eq.get(k)?,
            u_sw: *self.u_sw.get(k)?,
            s: *self.s.get(k)?,
            s_dot: *self.s_dot.get(k)?,
            e: *self.e.get(k)?,
            e_dot: *self.e_dot.get(k)?,
            status: *self.status.get(k)?,
            d: *self.d.get(k)?,
            states: self.state(k)?,
        })
    }
}

/// One sample of a closed loop, the row of a [`Run`]; same units as the
/// [`Run`] fields of the same name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<'a> {
    /// Time, s.
    pub t: f64,
    /// Reference, rpm.
    pub r: f64,
    /// `r'`, rpm/s.
    pub r_dot: f64,
    /// `r''`, rpm/s^2.
    pub r_ddot: f64,
    /// True speed, rpm.
    pub y_true: f64,
    /// True `y'`, rpm/s.
    pub y_dot_true: f64,
    /// Measured speed, rpm.
    pub y_meas: f64,
    /// Measured `y'`, rpm/s.
    pub y_dot_meas: f64,
    /// Command, V.
    pub u: f64,
    /// Applied voltage, V.
    pub u_applied: f64,
    /// `u_eq`, V.
    pub u_eq: f64,
    /// `u_sw`, V.
    pub u_sw: f64,
    /// `s`, controller units.
    pub s: f64,
    /// `s'`, controller units per second.
    pub s_dot: f64,
    /// `e`, krpm.
    pub e: f64,
    /// `e'`, krpm/s.
    pub e_dot: f64,
    /// Status bits.
    pub status: u8,
    /// Disturbance, plant unit.
    pub d: f64,
    /// Plant states, plant units.
    pub states: &'a [f64],
}

/// Runs `scenario` in closed loop with `controller` (reset first). The
/// controller's sample period must equal `scenario.dt`. Allocates a fresh
/// [`Run`]; to run many scenarios without allocating, reuse one with
/// [`simulate_into`].
pub fn simulate<C: Controller<f64>>(
    scenario: &Scenario,
    controller: &mut C,
) -> Result<Run, SimError> {
    let mut run = Run::default();
    simulate_into(scenario, controller, &mut run)?;
    Ok(run)
}

/// [`simulate`] into an existing [`Run`], whose buffers are emptied and
/// reused (grown only when this run is longer than any before): the
/// results are bit-identical to [`simulate`]'s, and a loop of runs
/// allocates nothing after the first. On an error `run` is left untouched.
pub fn simulate_into<C: Controller<f64>>(
    scenario: &Scenario,
    controller: &mut C,
    run: &mut Run,
) -> Result<(), SimError> {
    scenario.validate()?;
    let h = scenario.dt / f64::from(scenario.substeps);
    match &scenario.plant {
        PlantSpec::Nominal { model } => {
            let dev = scenario.uncertainty.resolve()?;
            let plant =
                NominalPlant::with_deviations(&model.model().map_err(SimError::Model)?, &dev)?;
            simulate_plant_into(scenario, plant, controller, run)
        }
        PlantSpec::Fopdt { k, td, t } => {
            let plant = FopdtPlant::new(
                &Fopdt {
                    k: *k,
                    td: *td,
                    t: *t,
                },
                h,
            )?;
            simulate_plant_into(scenario, plant, controller, run)
        }
        PlantSpec::Drive { params } => {
            simulate_plant_into(scenario, DrivePlant::new(params)?, controller, run)
        }
    }
}

/// [`simulate_into`] for the [`AnyController`](crate::AnyController) a
/// [`ControllerSetup`](crate::ControllerSetup) builds (what the Python
/// package and the Monte Carlo run), with the work that the scenario makes
/// idle left out at construction instead of paid per sample. The results
/// are bit for bit those of `simulate_into(scenario, controller, run)`
/// (tested on every scenario of `tests/sim_checksum.rs` with every default
/// controller).
///
/// When the scenario gives the controller `y'` (`measure_y_dot`) and the
/// setup has no encoder observer, the wrapper's `y'` estimator never
/// supplies a value (a measured `y'` passes through it unchanged) and the
/// observer is absent, so the loop steps the inner controller alone; and
/// when that is the PRRL 2-SMC, the loop is monomorphised on it (no enum
/// dispatch per sample). That leaves the estimator not fed during this
/// run: it is reset (as `simulate_into` resets the whole controller
/// first), so a caller who steps the controller afterwards with speed-only
/// samples starts it cold. Otherwise this is `simulate_into` itself.
pub fn simulate_any_into(
    scenario: &Scenario,
    controller: &mut crate::AnyController,
    run: &mut Run,
) -> Result<(), SimError> {
    // the whole reset (the estimator included) before the inner one is
    // stepped alone
    controller.reset();
    match controller.measured_inner(scenario.measure_y_dot) {
        Some(smc_core::spec::Inner::Prrl(c)) => simulate_into(scenario, c, run),
        Some(inner) => simulate_into(scenario, inner, run),
        None => simulate_into(scenario, controller, run),
    }
}

/// Runs `scenario` with a given `plant` in place of `scenario.plant` (which
/// is then ignored, as is `scenario.uncertainty`): the entry point for a
/// plant of one's own. Monomorphised for the plant and the controller.
pub fn simulate_plant<const N: usize, P: Plant<N>, C: Controller<f64>>(
    scenario: &Scenario,
    plant: P,
    controller: &mut C,
) -> Result<Run, SimError> {
    let mut run = Run::default();
    simulate_plant_into(scenario, plant, controller, &mut run)?;
    Ok(run)
}

/// [`simulate_plant`] into an existing [`Run`] (see [`simulate_into`]).
pub fn simulate_plant_into<const N: usize, P: Plant<N>, C: Controller<f64>>(
    scenario: &Scenario,
    plant: P,
    controller: &mut C,
    run: &mut Run,
) -> Result<(), SimError> {
    let dt = check::positive("dt", scenario.dt)?;
    let c_dt = controller.dt();
    if !c_dt.is_finite() || (c_dt - dt).abs() > 1e-9 * dt {
        return Err(ParamError::Inconsistent {
            name: "dt",
            why: "differs from the controller's sample period",
        }
        .into());
    }
    // Validation of everything but the plant (the plant is given).
    scenario.validate_except_plant()?;
    let dist = Disturbance::new(&scenario.disturbances)?;
    // Hoist the per-step decisions that cost most when taken at run
    // time: an ideal sensor (no sensor model, no angle) and the absence of
    // a disturbance (no evaluation at the substep instants). Each of the
    // four combinations is its own monomorphised loop. The ideal loop
    // without disturbance, the fast path, has a second variant for a run
    // that records no more than `Record::METRICS` (the lean runs and the
    // Monte Carlo workers): it stores only those signals per sample.
    let lean = Record::METRICS.contains(run.recorded);
    match (scenario.sensor.is_ideal(), dist.is_empty(), lean) {
        (true, true, true) => {
            run_loop::<N, P, C, true, false, true>(scenario, plant, controller, dist, run)
        }
        (true, true, false) => {
            run_loop::<N, P, C, true, false, false>(scenario, plant, controller, dist, run)
        }
        (true, false, _) => {
            run_loop::<N, P, C, true, true, false>(scenario, plant, controller, dist, run)
        }
        (false, true, _) => {
            run_loop::<N, P, C, false, false, false>(scenario, plant, controller, dist, run)
        }
        (false, false, _) => {
            run_loop::<N, P, C, false, true, false>(scenario, plant, controller, dist, run)
        }
    }
}

/// Samples buffered on the stack before they are appended to the [`Run`]:
/// one `extend_from_slice` per buffer and block instead of one push per
/// buffer and sample.
const BLOCK: usize = 64;

/// One block of recorded samples, the fields of [`Run`] by sample.
struct Block<const N: usize> {
    t: [f64; BLOCK],
    r: [f64; BLOCK],
    r_dot: [f64; BLOCK],
    r_ddot: [f64; BLOCK],
    y_true: [f64; BLOCK],
    y_dot_true: [f64; BLOCK],
    y_meas: [f64; BLOCK],
    y_dot_meas: [f64; BLOCK],
    u: [f64; BLOCK],
    u_applied: [f64; BLOCK],
    u_eq: [f64; BLOCK],
    u_sw: [f64; BLOCK],
    s: [f64; BLOCK],
    s_dot: [f64; BLOCK],
    e: [f64; BLOCK],
    e_dot: [f64; BLOCK],
    d: [f64; BLOCK],
    status: [u8; BLOCK],
    states: [[f64; N]; BLOCK],
}

impl<const N: usize> Block<N> {
    fn new() -> Self {
        let z = [0.0; BLOCK];
        Self {
            t: z,
            r: z,
            r_dot: z,
            r_ddot: z,
            y_true: z,
            y_dot_true: z,
            y_meas: z,
            y_dot_meas: z,
            u: z,
            u_applied: z,
            u_eq: z,
            u_sw: z,
            s: z,
            s_dot: z,
            e: z,
            e_dot: z,
            d: z,
            status: [0; BLOCK],
            states: [[0.0; N]; BLOCK],
        }
    }

    /// Appends the first `len` samples to `run`.
    fn flush(&self, run: &mut Run, len: usize) {
        let fields = [
            &self.t,
            &self.r,
            &self.r_dot,
            &self.r_ddot,
            &self.y_true,
            &self.y_dot_true,
            &self.y_meas,
            &self.y_dot_meas,
            &self.u,
            &self.u_applied,
            &self.u_eq,
            &self.u_sw,
            &self.s,
            &self.s_dot,
            &self.e,
            &self.e_dot,
            &self.d,
        ];
        let rec = run.recorded.union(Record::T);
        for (i, (buf, field)) in run.f64_buffers().into_iter().zip(fields).enumerate() {
            if rec.has_index(i) {
                buf.extend_from_slice(&field[..len]);
            }
        }
        if rec.has_index(STATUS) {
            run.status.extend_from_slice(&self.status[..len]);
        }
        if rec.has_index(STATES) {
            run.states
                .extend_from_slice(self.states[..len].as_flattened());
        }
    }
}

/// The reference of the current sample, in rpm (what is recorded) and in
/// the controller's units, evaluated again only when the sample time
/// reaches the end of the interval over which the reference holds its
/// value ([`ReferenceSpec::held_until`]): a step or a constant costs one
/// comparison per sample instead of a call and three divisions, and the
/// values are the same, bit for bit, as evaluating every sample.
struct HeldReference {
    spec: ReferenceSpec,
    until: f64,
    rpm: RefSample,
    model: Reference<f64>,
}

impl HeldReference {
    fn new(spec: ReferenceSpec) -> Self {
        Self {
            spec,
            until: f64::NEG_INFINITY,
            rpm: RefSample::default(),
            model: Reference::default(),
        }
    }

    /// The reference at `t` (s, not NaN).
    #[inline(always)]
    fn at(&mut self, t: f64) -> (RefSample, Reference<f64>) {
        if t >= self.until {
            self.evaluate(t);
        }
        (self.rpm, self.model)
    }

    #[inline(never)]
    fn evaluate(&mut self, t: f64) {
        let rs = self.spec.eval(t);
        self.rpm = rs;
        self.model = Reference::new(
            rs.r / RPM_PER_UNIT,
            rs.r_dot / RPM_PER_UNIT,
            rs.r_ddot / RPM_PER_UNIT,
        );
        self.until = self.spec.held_until(t);
    }
}

/// The closed loop, monomorphised on an ideal sensor (`IDEAL`: no sensor
/// model and no angle), on the presence of a disturbance (`DIST`) and on
/// a recorded set within `Record::METRICS` (`LEAN`: only those signals are
/// stored per sample).
/// Exactly the order of events of the module docs. Compiled for the
/// processor's encoding where it has one ([`crate::cpu::host_encoded`]).
#[inline(never)]
fn run_loop<
    const N: usize,
    P: Plant<N>,
    C: Controller<f64>,
    const IDEAL: bool,
    const DIST: bool,
    const LEAN: bool,
>(
    scenario: &Scenario,
    plant: P,
    controller: &mut C,
    dist: Disturbance,
    run: &mut Run,
) -> Result<(), SimError> {
    crate::cpu::host_encoded(Loop::<N, P, C, IDEAL, DIST, LEAN> {
        scenario,
        plant,
        controller,
        dist,
        run,
    })
}

/// The arguments of [`run_loop`] as a [`pulp::WithSimd`] operation: its
/// `with_simd`, the whole loop, is inlined into the function pulp compiles
/// for the features it enables.
struct Loop<'a, const N: usize, P, C, const IDEAL: bool, const DIST: bool, const LEAN: bool> {
    scenario: &'a Scenario,
    plant: P,
    controller: &'a mut C,
    dist: Disturbance,
    run: &'a mut Run,
}

impl<
    const N: usize,
    P: Plant<N>,
    C: Controller<f64>,
    const IDEAL: bool,
    const DIST: bool,
    const LEAN: bool,
> pulp::WithSimd for Loop<'_, N, P, C, IDEAL, DIST, LEAN>
{
    type Output = Result<(), SimError>;

    /// The whole loop, inlined into the function pulp compiles.
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let Loop {
            scenario,
            mut plant,
            controller,
            mut dist,
            run,
        } = self;
        let dt = scenario.dt;
        let n = scenario.samples();
        let substeps = scenario.substeps;
        let h = dt / f64::from(substeps);
        let limit = scenario.actuator_limit.unwrap_or(f64::INFINITY);
        let y_dot_given = scenario.measure_y_dot;

        plant.reset();
        controller.reset();
        let mut x = plant.initial_state();
        let mut d_now = if DIST { dist.eval(0.0) } else { 0.0 };
        let out0 = plant.output(&x, 0.0, d_now);
        let has_angle = plant.angle_rev(&x).is_some();
        let mut angle = plant.angle_rev(&x).unwrap_or(0.0);
        let need_angle = !IDEAL && scenario.sensor.encoder_cpr.is_some();
        let integrate_angle = need_angle && !has_angle;
        let mut sensor = Sensor::new(&scenario.sensor, dt, out0.y, out0.y_dot, angle)?;

        run.prepare(n, &P::STATE_NAMES, dt, substeps, y_dot_given)?;
        let mut block = Block::<N>::new();
        let mut reference = HeldReference::new(scenario.reference);
        let mut u_applied = 0.0;
        let mut k = 0;
        let upper = crate::cpu::UpperGuard::new();
        while k < n {
            let len = BLOCK.min(n - k);
            // no stale upper register halves slowing the block (crate::cpu)
            upper.clear();
            for j in 0..len {
                // through i64, exact as usize (k + j < n, a buffer length, is
                // at most isize::MAX): one conversion instruction instead of
                // the unsigned sequence
                let t = (k + j) as i64 as f64 * dt;
                let (rs, r) = reference.at(t);
                let out = plant.output(&x, u_applied, d_now);
                // within the physical range (NaN is not), `y'` finite
                if !(out.y.abs() <= MAX_SPEED_RPM && all_finite([out.y_dot])) {
                    block.flush(run, j);
                    run.diverged_at = Some(t);
                    return Ok(());
                }
                let (ym, ydm, count) = if IDEAL {
                    (out.y, out.y_dot, None)
                } else {
                    if has_angle && need_angle {
                        angle = plant.angle_rev(&x).unwrap_or(angle);
                    }
                    let reading = sensor.measure(out.y, out.y_dot, angle);
                    (reading.y, reading.y_dot, reading.count)
                };
                let m = Measurement {
                    y: ym / RPM_PER_UNIT,
                    y_dot: if y_dot_given {
                        Some(ydm / RPM_PER_UNIT)
                    } else {
                        None
                    },
                    count,
                };
                let o = controller.step(&r, &m);
                let u = if all_finite([o.u]) { o.u } else { 0.0 };
                // `f64::clamp`'s two comparisons (`maxsd`, `minsd`), without its
                // check per sample that the bounds are ordered (`limit` is
                // positive, validated)
                u_applied = u;
                if u_applied < -limit {
                    u_applied = -limit;
                }
                if u_applied > limit {
                    u_applied = limit;
                }
                controller.applied(u_applied);

                block.t[j] = t;
                if LEAN {
                    // the signals of `Record::METRICS`, the recorded set being
                    // among them; none outside it is stored (a store nobody
                    // reads still takes a slot of the store buffer)
                    block.r[j] = rs.r;
                    block.y_true[j] = out.y;
                    block.u[j] = o.u;
                    block.u_applied[j] = u_applied;
                    block.s[j] = o.s;
                } else {
                    block.r[j] = rs.r;
                    block.r_dot[j] = rs.r_dot;
                    block.r_ddot[j] = rs.r_ddot;
                    block.y_true[j] = out.y;
                    block.y_dot_true[j] = out.y_dot;
                    block.y_meas[j] = ym;
                    block.y_dot_meas[j] = ydm;
                    block.u[j] = o.u;
                    block.u_applied[j] = u_applied;
                    block.u_eq[j] = o.u_eq;
                    block.u_sw[j] = o.u_sw;
                    block.s[j] = o.s;
                    block.s_dot[j] = o.s_dot;
                    block.e[j] = o.e;
                    block.e_dot[j] = o.e_dot;
                    block.status[j] = o.status.0;
                    block.d[j] = d_now;
                    block.states[j].copy_from_slice(x.as_slice());
                }

                if !DIST && !integrate_angle {
                    for _ in 0..substeps {
                        plant.advance(&mut x, u_applied, [0.0; 3], h);
                    }
                    continue;
                }
                let mut d0 = d_now;
                for i in 0..substeps {
                    let t0 = t + f64::from(i) * h;
                    let (dm, d1) = if DIST {
                        (dist.eval(t0 + 0.5 * h), dist.eval(t0 + h))
                    } else {
                        (0.0, 0.0)
                    };
                    if integrate_angle {
                        let y0 = plant.output(&x, u_applied, d0).y;
                        plant.advance(&mut x, u_applied, [d0, dm, d1], h);
                        let y1 = plant.output(&x, u_applied, d1).y;
                        angle += 0.5 * (y0 + y1) / 60.0 * h;
                    } else {
                        plant.advance(&mut x, u_applied, [d0, dm, d1], h);
                    }
                    d0 = d1;
                }
                d_now = d0;
            }
            block.flush(run, len);
            k += len;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disturbance::DisturbanceSpec;
    use crate::sensor::SensorSpec;
    use crate::{ControllerSetup, ControllerSpec};

    /// Every recorded buffer as bits.
    fn bits(run: &mut Run) -> Vec<Vec<u64>> {
        let mut out: Vec<Vec<u64>> = run
            .f64_buffers()
            .into_iter()
            .map(|b| b.iter().map(|v| v.to_bits()).collect())
            .collect();
        out.push(run.status.iter().map(|&v| u64::from(v)).collect());
        out.push(run.states.iter().map(|v| v.to_bits()).collect());
        out
    }

    /// The loop compiled for x86-64-v3 gives the baseline copy's bits
    /// (crate::cpu): every variant of the loop (ideal or modelled sensor,
    /// with or without a disturbance, lean or whole record), the designed
    /// and the general power, a two-state and a four-state plant.
    #[test]
    fn both_encodings_give_the_same_bits() {
        if !crate::cpu::has_v3() {
            eprintln!("no x86-64-v3 here: the baseline copy is compared with itself");
        }
        let encoder = SensorSpec {
            noise_rms: 0.5,
            seed: 3,
            encoder_cpr: Some(1024),
            delay_samples: 1,
            ..SensorSpec::default()
        };
        let step = DisturbanceSpec::Step {
            at: 0.1,
            amplitude: -120.0,
        };
        let mut cases = Vec::new();
        for (spec, alpha) in [
            (ControllerSpec::prrl(), None),
            (ControllerSpec::prrl(), Some(0.7)),
        ] {
            let mut spec = spec;
            if let (ControllerSpec::Prrl { alpha: a, .. }, Some(v)) = (&mut spec, alpha) {
                *a = v;
            }
            cases.push((Scenario::default(), spec));
            cases.push((
                Scenario {
                    disturbances: vec![step],
                    ..Scenario::default()
                },
                spec,
            ));
            cases.push((
                Scenario {
                    sensor: encoder,
                    ..Scenario::default()
                },
                spec,
            ));
        }
        cases.push((
            Scenario {
                plant: PlantSpec::Drive {
                    params: crate::DriveParams::default(),
                },
                sensor: encoder,
                disturbances: vec![DisturbanceSpec::Step {
                    at: 0.1,
                    amplitude: 2e-3,
                }],
                substeps: 4,
                duration: 0.2,
                ..Scenario::default()
            },
            ControllerSpec::eker_tanh(),
        ));
        for (sc, spec) in cases {
            for record in [Record::ALL, Record::from_names(["y_true", "u"]).unwrap()] {
                let setup = ControllerSetup::new(spec);
                let (mut host, mut base) = (Run::recording(record), Run::recording(record));
                simulate_any_into(&sc, &mut setup.build().unwrap(), &mut host).unwrap();
                crate::cpu::BASELINE_ONLY.set(true);
                let r = simulate_any_into(&sc, &mut setup.build().unwrap(), &mut base);
                crate::cpu::BASELINE_ONLY.set(false);
                r.unwrap();
                assert!(host.len() > 1000, "{spec:?}");
                assert_eq!(bits(&mut host), bits(&mut base), "{spec:?} {sc:?}");
            }
        }
    }
}
