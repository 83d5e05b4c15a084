//! Monte Carlo and parameter sweeps: many closed-loop runs on a rayon pool
//! with the GIL released, each a pure function of its run index, so the
//! results do not depend on the number of threads or on how the index
//! range is split into shards.
//!
//! Seeding: run `i` of a Monte Carlo with base seed `b` uses the seed
//! [`run_seed`]`(b, i)`; from it the uncertainty draw (stream 0), the
//! sensor noise (stream 1) and the `j`-th noise disturbance (stream
//! `2 + j`) get their own seeds, [`stream_seed`]`(seed, k)`.
//!
//! Layout: the Monte Carlo and the seeds here; one run and its row of
//! results (`runs`), the worker pool (`pool`), the parameter sweep
//! (`sweeps`) and the Monte Carlo on motor-plant's batched engine
//! (`batched`).

/// A `#[pyfunction]` of a batch of runs (the Monte Carlo, the sweeps):
/// its own arguments, positional then keyword-only (with their defaults),
/// then the options every batch takes, keyword-only: `n_threads`,
/// `progress`, the metric options `band`, `window`, `reaching_eps` and the
/// span `t_start`, `t_end`, `disturbance_at`, `recovery_band`,
/// `cutoff_hz`, then its trailing keyword-only arguments. The body sees
/// the progress handle as `$progress` and the other options as `$batch`, a
/// closure that checks them into a [`Batch`](runs::Batch) where the body
/// calls it (so that the arguments are checked in the body's order).
macro_rules! batch_pyfunction {
    (
        $(#[$attr:meta])*
        pub fn $name:ident<$lt:lifetime>(
            $py:ident;
            $($arg:ident: $ty:ty),*;
            * $(, $karg:ident: $kty:ty = $kdef:tt)*;
            batch($batch:ident, $progress:ident)
            $(, $targ:ident: $tty:ty = $tdef:tt)* $(,)?
        ) -> $ret:ty $body:block
    ) => {
        $(#[$attr])*
        #[pyfunction]
        #[pyo3(signature = (
            $($arg,)* *, $($karg = $kdef,)*
            n_threads = None, progress = None, band = 0.02, window = None, reaching_eps = 0.01,
            t_start = None, t_end = None, disturbance_at = None, recovery_band = 0.02,
            cutoff_hz = None $(, $targ = $tdef)*
        ))]
        #[allow(clippy::too_many_arguments)]
        pub fn $name<$lt>(
            $py: Python<$lt>,
            $($arg: $ty,)*
            $($karg: $kty,)*
            n_threads: Option<&Bound<$lt, PyAny>>,
            $progress: Option<PyRef<$lt, $crate::mc::Progress>>,
            band: f64,
            window: Option<f64>,
            reaching_eps: f64,
            t_start: Option<f64>,
            t_end: Option<f64>,
            disturbance_at: Option<f64>,
            recovery_band: f64,
            cutoff_hz: Option<f64>,
            $($targ: $tty,)*
        ) -> $ret {
            let $batch = || -> PyResult<$crate::mc::runs::Batch> {
                Ok($crate::mc::runs::Batch {
                    n_threads: $crate::mc::pool::threads_arg(n_threads)?,
                    opts: $crate::sim::MetricOptions::new(band, window, reaching_eps)?,
                    span: $crate::mc::runs::span_of(
                        t_start,
                        t_end,
                        disturbance_at,
                        recovery_band,
                        cutoff_hz,
                    )?,
                })
            };
            $body
        }
    };
}

mod batched;
mod params;
mod pool;
mod runs;
mod sweeps;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use motor_plant::Scenario as CoreScenario;
use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::rng::splitmix64;
use motor_plant::uncertainty::{
    Bound as SpreadBound, UncertaintySpec, check_spread, draw_plant, plant_parameters,
};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controllers::Controller;
use crate::convert::{non_negative, param_err, u64_arg, usize_arg, value_error};
use crate::sim::{Scenario, is_nominal, uniform};
use pool::{room, run_parallel};
pub use runs::MC_CHATTERING_NAMES;
use runs::{Batch, check_span_in, dt_differs, put_rows, run_one};
pub use sweeps::{sweep, sweep_controllers};

/// The seed of run `index` of a Monte Carlo with base seed `base`: two
/// SplitMix64 steps, a bijection of `index` for a fixed `base`.
pub fn run_seed(base: u64, index: u64) -> u64 {
    let mut a = base;
    let mut b = splitmix64(&mut a) ^ index;
    splitmix64(&mut b)
}

/// The seed of stream `k` (uncertainty, sensor, noise disturbances) of a
/// run seeded `seed`.
pub fn stream_seed(seed: u64, k: u64) -> u64 {
    run_seed(seed, k)
}

/// Progress and cancellation shared between Python and the Rust workers:
/// `done` counts finished runs; `cancel()` makes the workers stop before
/// their next run.
#[pyclass(module = "smc._native", frozen)]
#[derive(Debug, Default)]
pub struct Progress {
    done: Arc<AtomicUsize>,
    cancel: Arc<AtomicBool>,
}

#[pymethods]
impl Progress {
    #[new]
    fn new() -> Self {
        Self::default()
    }
    /// Runs finished so far.
    #[getter]
    fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }
    /// Asks the workers to stop; the running call raises
    /// `KeyboardInterrupt`.
    fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
    /// True once `cancel()` was called.
    #[getter]
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// The bounds of `uncertainty` (relative: a fraction for every parameter,
/// or a dict of fractions) and `uncertainty_abs` (a dict of absolute
/// bounds in the parameters' units, each in place of the one fraction for
/// every parameter; a parameter in both dicts is refused) on `plant`'s
/// parameters.
fn spread_of(
    plant: &motor_plant::PlantSpec,
    relative: Option<&Bound<'_, PyAny>>,
    absolute: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<(&'static str, SpreadBound)>> {
    let (_, known) = plant_parameters(plant);
    let mut bounds: Vec<(String, SpreadBound)> = Vec::new();
    // whether `uncertainty` is a dict, whose names an absolute bound may not repeat
    let mut by_name = false;
    if let Some(r) = relative {
        if let Ok(f) = r.extract::<f64>() {
            bounds.extend(
                known
                    .iter()
                    .map(|n| ((*n).to_owned(), SpreadBound::Relative(f))),
            );
        } else {
            let m: std::collections::BTreeMap<String, f64> = r.extract().map_err(|_| {
                crate::convert::type_error(
                    "`uncertainty` must be a fraction (0.2 for +-20 % on every parameter) \
                     or a dict of fractions by parameter name",
                )
            })?;
            bounds.extend(m.into_iter().map(|(k, v)| (k, SpreadBound::Relative(v))));
            by_name = true;
        }
    }
    if let Some(a) = absolute {
        let m: std::collections::BTreeMap<String, f64> = a.extract().map_err(|_| {
            crate::convert::type_error(
                "`uncertainty_abs` must be a dict of absolute bounds by parameter name",
            )
        })?;
        // a fraction for every parameter gives way to an absolute bound;
        // one parameter in both dicts is ambiguous
        let twice = m.keys().find(|k| bounds.iter().any(|(n, _)| n == *k));
        if let (true, Some(k)) = (by_name, twice) {
            return Err(value_error(format!(
                "`uncertainty_abs.{k}`: `{k}` has a relative bound in `uncertainty` too; give \
                 one of them"
            )));
        }
        bounds.retain(|(n, _)| !m.contains_key(n));
        bounds.extend(m.into_iter().map(|(k, v)| (k, SpreadBound::Absolute(v))));
    }
    check_spread(plant, &bounds).map_err(|e| value_error(e.to_string()))
}

/// The seed stream of the parameter spread (apart from the uncertainty
/// draw, the sensor and the noise disturbances).
const SPREAD_STREAM: u64 = 1 << 32;

/// Warns when an absolute deviation bound of the nominal plant is under
/// 1 % of its coefficient: almost certainly a fraction meant as a bound.
fn warn_tiny_bounds(py: Python<'_>, base: &CoreScenario, bounds: (f64, f64, f64)) -> PyResult<()> {
    let motor_plant::PlantSpec::Nominal { model } = base.plant else {
        return Ok(());
    };
    let Ok(m) = model.model() else {
        return Ok(());
    };
    for (name, b, c, sym, unit) in [
        ("da_max", bounds.0, m.an, "An", "1/s"),
        ("db_max", bounds.1, m.bn, "Bn", "1/s^2"),
        ("dc_max", bounds.2, m.cn, "Cn", "krpm/(V s^2)"),
    ] {
        if b > 0.0 && b < 0.01 * c {
            let msg = format!(
                "`{name}` = {b} is an absolute bound in {unit}: {:.3} % of {sym} = {c}; \
                 for a relative spread pass uncertainty={b} (a fraction of every parameter) \
                 or uncertainty={{\"{}\": {b}}}",
                100.0 * b / c,
                sym.to_lowercase()
            );
            crate::convert::user_warning(py, msg)?;
        }
    }
    Ok(())
}

/// What a Monte Carlo draws per run: the scenario, the bounds of the
/// nominal plant's deviations and the spread of the plant's parameters.
struct Draws {
    base: CoreScenario,
    bounds: Option<(f64, f64, f64)>,
    spread: Vec<(&'static str, SpreadBound)>,
}

impl Draws {
    /// The checked arguments of a Monte Carlo's draw (`da_max`, `db_max`,
    /// `dc_max` as `bounds`).
    fn new(
        py: Python<'_>,
        scenario: &CoreScenario,
        bounds: (f64, f64, f64),
        uncertainty: Option<&Bound<'_, PyAny>>,
        uncertainty_abs: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let bounds = (
            non_negative("da_max", bounds.0)?,
            non_negative("db_max", bounds.1)?,
            non_negative("dc_max", bounds.2)?,
        );
        let bounds = (bounds != (0.0, 0.0, 0.0)).then_some(bounds);
        let base = scenario.clone();
        if bounds.is_some() && !is_nominal(&base) {
            return Err(value_error(
                "`da_max`, `db_max`, `dc_max`: deviations apply to the nominal plant only; \
                 for any plant pass `uncertainty` (fractions) or `uncertainty_abs`",
            ));
        }
        if let Some(b) = bounds {
            warn_tiny_bounds(py, &base, b)?;
        }
        let spread = spread_of(&base.plant, uncertainty, uncertainty_abs)?;
        Ok(Self {
            base,
            bounds,
            spread,
        })
    }

    /// The scenario of the run seeded `seed` (the deviations, the noise,
    /// the plant) and the relative changes of the spread's parameters
    /// (NaN where the draw is refused: the run keeps the scenario's plant).
    fn scenario_of(&self, seed: u64) -> (CoreScenario, Vec<f64>) {
        let mut s = seeded(&self.base, self.bounds, seed);
        if self.spread.is_empty() {
            return (s, Vec::new());
        }
        match draw_plant(&s.plant, &self.spread, stream_seed(seed, SPREAD_STREAM)) {
            Ok((plant, devs)) => {
                s.plant = plant;
                (s, devs)
            }
            Err(_) => (s, vec![f64::NAN; self.spread.len()]),
        }
    }
}

/// A `#[pyfunction]` on the runs a Monte Carlo draws, without running
/// them: its arguments are `scenario`, `n_runs` and, keyword-only, the
/// draw's `da_max`, `db_max`, `dc_max`, `uncertainty`, `uncertainty_abs`,
/// `seed` and `start`, as `montecarlo` takes them; the body sees the
/// scenarios of runs `start .. start + n_runs` as `$runs` (a
/// `Vec<CoreScenario>`), drawn as `montecarlo` draws them.
macro_rules! draw_pyfunction {
    (
        $(#[$attr:meta])*
        pub fn $name:ident($py:ident, $runs:ident) -> $ret:ty $body:block
    ) => {
        $(#[$attr])*
        #[pyfunction]
        #[pyo3(signature = (scenario, n_runs, *, da_max = 0.0, db_max = 0.0, dc_max = 0.0, uncertainty = None, uncertainty_abs = None, seed = None, start = None))]
        #[allow(clippy::too_many_arguments)]
        pub fn $name(
            $py: Python<'_>,
            scenario: PyRef<'_, Scenario>,
            n_runs: &Bound<'_, PyAny>,
            da_max: f64,
            db_max: f64,
            dc_max: f64,
            uncertainty: Option<&Bound<'_, PyAny>>,
            uncertainty_abs: Option<&Bound<'_, PyAny>>,
            seed: Option<&Bound<'_, PyAny>>,
            start: Option<&Bound<'_, PyAny>>,
        ) -> $ret {
            let n = usize_arg("n_runs", n_runs, 0, 10_000_000)?;
            let base_seed = seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0);
            let start = start.map(|s| u64_arg("start", s)).transpose()?.unwrap_or(0);
            let draws = Draws::new(
                $py,
                &scenario.spec,
                (da_max, db_max, dc_max),
                uncertainty,
                uncertainty_abs,
            )?;
            let mut $runs: Vec<CoreScenario> = room(n, "n_runs")?;
            for i in 0..n {
                let seed = run_seed(base_seed, start.wrapping_add(i as u64));
                $runs.push(draws.scenario_of(seed).0);
            }
            $body
        }
    };
}

draw_pyfunction! {
    /// The scenarios of Monte Carlo runs `start .. start + n_runs`, exactly as
    /// `montecarlo` with the same `scenario`, spread (`da_max`, `db_max`,
    /// `dc_max`, `uncertainty`, `uncertainty_abs`) and `seed` runs them: run
    /// `i`'s plant drawn, its deviations and its noise seeded from
    /// `run_seed(seed, i)`. `simulate(controller, scenarios[k])` is run
    /// `start + k` of the Monte Carlo, bit for bit on its scalar path.
    pub fn montecarlo_scenarios(py, runs) -> PyResult<Vec<Scenario>> {
        Ok(runs.into_iter().map(|spec| Scenario { spec }).collect())
    }
}

draw_pyfunction! {
    /// The plants of Monte Carlo runs `start .. start + n_runs`, as
    /// `montecarlo` with the same arguments draws them (see
    /// `montecarlo_scenarios`), each on its own: a nominal plant's drawn
    /// deviations (`da_max`, `db_max`, `dc_max`, or the scenario's own
    /// uncertainty) folded into its coefficients (`NominalPlant` of a
    /// `NominalModel(an, bn, cn)` of the deviated values, the simulator's
    /// numbers bit for bit). The run's sensor noise and noise disturbances are
    /// seeded per run too: for a scenario with them, `montecarlo_scenarios`
    /// gives the whole run.
    pub fn montecarlo_plants(py, runs) -> PyResult<Vec<Py<PyAny>>> {
        let mut out = room(runs.len(), "n_runs")?;
        for (k, s) in runs.into_iter().enumerate() {
            let plant = match s.plant {
                motor_plant::PlantSpec::Nominal { model } if !s.uncertainty.is_none() => {
                    let folded = s
                        .uncertainty
                        .resolve()
                        .map_err(|e| value_error(format!("run {k}: {e}")))
                        .and_then(|dev| {
                            let m = model.model().map_err(param_err)?;
                            motor_plant::plant::NominalPlant::with_deviations(&m, &dev)
                                .map_err(|e| value_error(format!("run {k}: {e}")))
                        })?;
                    let (an, bn, cn) = folded.coefficients();
                    motor_plant::PlantSpec::Nominal {
                        model: motor_plant::ModelSpec::Coefficients { an, bn, cn },
                    }
                }
                other => other,
            };
            out.push(crate::dynamics::plant_object(py, plant)?);
        }
        Ok(out)
    }
}

/// The scenario of Monte Carlo run seeded `seed`.
fn seeded(base: &CoreScenario, bounds: Option<(f64, f64, f64)>, seed: u64) -> CoreScenario {
    let mut s = base.clone();
    let u = stream_seed(seed, 0);
    s.uncertainty = match (bounds, base.uncertainty) {
        (Some((a, b, c)), _) => uniform(a, b, c, u),
        (
            None,
            UncertaintySpec::Uniform {
                da_max,
                db_max,
                dc_max,
                ..
            },
        ) => uniform(da_max, db_max, dc_max, u),
        (None, other) => other,
    };
    s.sensor.seed = stream_seed(seed, 1);
    for (j, d) in s.disturbances.iter_mut().enumerate() {
        if let DisturbanceSpec::Noise { seed: ds, .. } = d {
            *ds = stream_seed(seed, 2 + j as u64);
        }
    }
    s
}

batch_pyfunction! {
    /// Monte Carlo: runs `start .. start + n_runs` of `controller` on
    /// `scenario` with the noise re-seeded, run `i` from `run_seed(seed, i)`,
    /// and the plant drawn per run:
    ///
    /// - `uncertainty`: relative bounds on the plant's own parameters (any
    ///   plant: `an`, `bn`, `cn` of the nominal one, `k`, `td`, `t` of the
    ///   FOPDT, the drive's physical parameters), a fraction for all of them
    ///   (0.2: each within +-20 %) or a dict of fractions by name;
    ///   `uncertainty_abs`: a dict of absolute bounds in the parameters'
    ///   units. Each parameter is drawn uniformly; columns `dev_<name>` give
    ///   the relative change drawn.
    /// - `da_max`, `db_max`, `dc_max`: absolute bounds of the nominal plant's
    ///   deviations (model units; all zero keeps the scenario's own
    ///   uncertainty, re-seeded when it is uniform); a bound under 1 % of its
    ///   coefficient warns.
    ///
    /// Metrics: over `[t_start, t_end]` (s; default the whole run, or up to
    /// `disturbance_at`), and with `disturbance_at` (s) the recovery after it:
    /// columns `peak_deviation` (rpm) and `recovery_time` (s, NaN when never
    /// back within `recovery_band` times the reference there). Returns a dict
    /// of arrays: `run`, `seed`, `da`, `db`, `dc`, the metrics, `ok`,
    /// `diverged`, `failed_saturated` (the run did not settle, or with
    /// `disturbance_at` did not recover, and the applied voltage stayed at the
    /// limit, the smaller of `u_max` and the actuator limit, with one sign
    /// over the final window of that span: the last `window` seconds, default
    /// its last 10 %), `sensor_fault` (the controller's encoder supervision
    /// latched a fault at some sample). A `disturbance_at` after the run's last sample, or a
    /// `t_start` at or after it, raises `ValueError`.
    ///
    /// Chattering (`MC_CHATTERING_NAMES`), over the steady window of the step
    /// metrics (the last `window` seconds of the span, default its last 10 %):
    /// `steady_total_variation` (V), `steady_chattering_index` (V/s),
    /// `steady_std_u` (V) of the command `u`, and with `cutoff_hz` (Hz, below
    /// the Nyquist frequency) `steady_rms_above_cutoff` (V), a spectral metric
    /// of the recorded command that the batched engine does not cover.
    ///
    /// `engine`: `"auto"` (default) runs the configurations motor-plant's
    /// batched engine covers on it (the runs side by side in SIMD lanes; the
    /// metrics agree with the scalar path's to rounding) and the others on the
    /// scalar path; `"batched"` insists (an error naming what is not covered),
    /// `"scalar"` takes the scalar path.
    pub fn montecarlo<'py>(
        py;
        controller: PyRef<'py, Controller>,
        scenario: PyRef<'py, Scenario>,
        n_runs: &Bound<'py, PyAny>;
        *,
        da_max: f64 = 0.0,
        db_max: f64 = 0.0,
        dc_max: f64 = 0.0,
        uncertainty: Option<&Bound<'py, PyAny>> = None,
        uncertainty_abs: Option<&Bound<'py, PyAny>> = None,
        seed: Option<&Bound<'py, PyAny>> = None,
        start: Option<&Bound<'py, PyAny>> = None;
        batch(batch, progress),
        engine: Option<&str> = None,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = usize_arg("n_runs", n_runs, 0, 100_000_000)?;
        let base_seed = seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0);
        let start = start.map(|s| u64_arg("start", s)).transpose()?.unwrap_or(0);
        let Batch {
            n_threads,
            opts,
            span,
        } = batch()?;
        let draws = Draws::new(
            py,
            &scenario.spec,
            (da_max, db_max, dc_max),
            uncertainty,
            uncertainty_abs,
        )?;
        let (base, spread) = (&draws.base, &draws.spread);
        let setup = controller.data()?;
        // The scenario of run `seed`: the deviations, the noise, the plant.
        let scenario_of = |seed: u64| draws.scenario_of(seed);
        // Check the configuration once, up front, so that a bad one raises
        // rather than filling the result with failed runs.
        let probe = scenario_of(run_seed(base_seed, start)).0;
        probe
            .validate()
            .map_err(|e| crate::sim::scenario_err(&probe, e))?;
        check_span_in(&span, &probe)?;
        setup.build_any().map_err(param_err)?;
        setup
            .check_sensor(&base.sensor)
            .map_err(crate::convert::param_err)?;
        if dt_differs(&setup, base) {
            return Err(value_error(
                "parameter `dt`: the controller's dt differs from the scenario's",
            ));
        }
        let index = |i: usize| start.wrapping_add(i as u64);
        // The per-run columns first, so that most of the memory a size needs
        // is known to be there before hours of runs.
        let mut runs: Vec<u64> = room(n, "n_runs")?;
        runs.extend((0..n).map(index));
        let mut seeds: Vec<u64> = room(n, "n_runs")?;
        seeds.extend(runs.iter().map(|&i| run_seed(base_seed, i)));
        let mut dev = (room(n, "n_runs")?, room(n, "n_runs")?, room(n, "n_runs")?);
        // the batched engine where it covers the configuration (`engine`)
        let rows = match batched::choose(engine, &setup, &probe, &opts, &span)? {
            Some(b) => batched::run(
                py,
                n,
                n_threads,
                progress.as_deref(),
                &b,
                &setup,
                &opts,
                &span,
                |i| scenario_of(run_seed(base_seed, index(i))).0,
            )?,
            None => run_parallel(py, n, "n_runs", n_threads, progress.as_deref(), |i, run| {
                let (s, _) = scenario_of(run_seed(base_seed, index(i)));
                run_one(&setup, &s, &opts, &span, run)
            })?,
        };
        let d = PyDict::new(py);
        let mut spread_cols: Vec<Vec<f64>> = spread
            .iter()
            .map(|_| room(n, "n_runs"))
            .collect::<PyResult<_>>()?;
        for &s in &seeds {
            let (sc, devs) = scenario_of(s);
            let dv = sc.uncertainty.resolve().unwrap_or_default();
            dev.0.push(dv.da);
            dev.1.push(dv.db);
            dev.2.push(dv.dc);
            for (col, v) in spread_cols.iter_mut().zip(devs) {
                col.push(v);
            }
        }
        d.set_item("run", runs.into_pyarray(py))?;
        d.set_item("seed", seeds.into_pyarray(py))?;
        d.set_item("da", dev.0.into_pyarray(py))?;
        d.set_item("db", dev.1.into_pyarray(py))?;
        d.set_item("dc", dev.2.into_pyarray(py))?;
        for ((name, _), col) in spread.iter().zip(spread_cols) {
            d.set_item(format!("dev_{name}"), col.into_pyarray(py))?;
        }
        put_rows(py, &d, &rows, "n_runs", &span)?;
        Ok(d)
    }
}

/// `run_seed(base, index)` for Python (documentation and tests).
#[pyfunction]
#[pyo3(name = "run_seed", signature = (base, index))]
pub fn py_run_seed(base: &Bound<'_, PyAny>, index: &Bound<'_, PyAny>) -> PyResult<u64> {
    Ok(run_seed(u64_arg("base", base)?, u64_arg("index", index)?))
}
