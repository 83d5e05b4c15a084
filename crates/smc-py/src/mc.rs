//! Monte Carlo and parameter sweeps: many closed-loop runs on a rayon pool
//! with the GIL released, each a pure function of its run index, so the
//! results do not depend on the number of threads or on how the index
//! range is split into shards.
//!
//! Seeding: run `i` of a Monte Carlo with base seed `b` uses the seed
//! [`run_seed`]`(b, i)`; from it the uncertainty draw (stream 0), the
//! sensor noise (stream 1) and the `j`-th noise disturbance (stream
//! `2 + j`) get their own seeds, [`stream_seed`]`(seed, k)`.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use motor_plant::Run as CoreRun;
use motor_plant::Scenario as CoreScenario;
use motor_plant::controllers::ControllerSetup;
use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::rng::splitmix64;
use motor_plant::uncertainty::UncertaintySpec;
use numpy::IntoPyArray;
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use serde_json::Value;

use crate::controllers::Controller;
use crate::convert::{core_err, finite, non_negative, u64_arg, usize_arg, value_error};
use crate::sim::{METRIC_NAMES, MetricOptions, Scenario, is_nominal, metrics_of, uniform};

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

/// One finished run: its metrics, whether it ran and whether it diverged.
type Row = ([f64; 12], bool, bool);

/// One run into `run`, a buffer reused across the runs of one worker
/// thread (no allocation or page faults per run once it has grown).
fn run_one(
    setup: &ControllerSetup,
    scenario: &CoreScenario,
    opts: &MetricOptions,
    run: &mut CoreRun,
) -> Row {
    let Ok(mut ctrl) = setup.build() else {
        return ([f64::NAN; 12], false, false);
    };
    match motor_plant::simulate_into(scenario, &mut ctrl, run) {
        Ok(()) => (metrics_of(run, opts), true, run.diverged_at.is_some()),
        Err(_) => ([f64::NAN; 12], false, false),
    }
}

/// An empty vector with room for `n` items, reserved fallibly: a size the
/// arguments admit but memory does not raises a `MemoryError` naming
/// `param` (an infallible `Vec` growth would abort the interpreter).
fn room<T>(n: usize, param: &str) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        let mib = n.saturating_mul(size_of::<T>()) >> 20;
        PyMemoryError::new_err(format!(
            "parameter `{param}`: no memory for the results of {n} runs \
             (one array of them needs {mib} MiB)"
        ))
    })?;
    Ok(v)
}

/// Runs `jobs(i)` for every `i` in `0..n` on a pool of `n_threads` (all
/// cores for `None`), with the GIL released. The results' memory is
/// reserved before any run (a `MemoryError` naming `param` when it cannot
/// be); `KeyboardInterrupt` when cancelled.
fn run_parallel<F>(
    py: Python<'_>,
    n: usize,
    param: &str,
    n_threads: Option<usize>,
    progress: Option<&Progress>,
    job: F,
) -> PyResult<Vec<Option<Row>>>
where
    F: Fn(usize, &mut CoreRun) -> Row + Send + Sync,
{
    // A pool of its own for every call (not rayon's global one), so that a
    // worker process forked after an earlier call still works.
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = n_threads {
        builder = builder.num_threads(t);
    }
    let pool = builder
        .build()
        .map_err(|e| value_error(format!("`n_threads`: cannot start the pool: {e}")))?;
    let done = progress.map(|p| p.done.clone());
    let cancel = progress.map(|p| p.cancel.clone());
    let mut rows: Vec<Option<Row>> = room(n, param)?;
    py.detach(|| {
        pool.install(|| {
            (0..n)
                .into_par_iter()
                .map_init(CoreRun::default, |run, i| {
                    if cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
                        return None;
                    }
                    let row = job(i, run);
                    if let Some(d) = &done {
                        d.fetch_add(1, Ordering::Relaxed);
                    }
                    Some(row)
                })
                // into the reserved room: no reallocation
                .collect_into_vec(&mut rows);
        });
    });
    if rows.iter().any(Option::is_none) {
        return Err(PyKeyboardInterrupt::new_err("cancelled"));
    }
    Ok(rows)
}

/// One column of the results, reserved fallibly.
fn column<T>(rows: &[Option<Row>], param: &str, f: impl Fn(&Row) -> T) -> PyResult<Vec<T>> {
    let mut col = room(rows.len(), param)?;
    col.extend(rows.iter().flatten().map(f));
    Ok(col)
}

fn put_rows(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    rows: &[Option<Row>],
    param: &str,
) -> PyResult<()> {
    for (j, name) in METRIC_NAMES.iter().enumerate() {
        d.set_item(*name, column(rows, param, |r| r.0[j])?.into_pyarray(py))?;
    }
    d.set_item("ok", column(rows, param, |r| r.1)?.into_pyarray(py))?;
    d.set_item("diverged", column(rows, param, |r| r.2)?.into_pyarray(py))?;
    Ok(())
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

/// Monte Carlo: runs `start .. start + n_runs` of `controller` on
/// `scenario` with the plant's deviations drawn uniformly within
/// `(da_max, db_max, dc_max)` (model units; all zero keeps the scenario's
/// own uncertainty, re-seeded when it is uniform) and the noise re-seeded,
/// run `i` from `run_seed(seed, i)`. Returns a dict of arrays: `run`,
/// `seed`, `da`, `db`, `dc`, the metrics, `ok`, `diverged`.
#[pyfunction]
#[pyo3(signature = (controller, scenario, n_runs, *, da_max = 0.0, db_max = 0.0, dc_max = 0.0, seed = None, start = None, n_threads = None, progress = None, band = 0.02, window = None, reaching_eps = 0.01))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo<'py>(
    py: Python<'py>,
    controller: PyRef<'py, Controller>,
    scenario: PyRef<'py, Scenario>,
    n_runs: &Bound<'py, PyAny>,
    da_max: f64,
    db_max: f64,
    dc_max: f64,
    seed: Option<&Bound<'py, PyAny>>,
    start: Option<&Bound<'py, PyAny>>,
    n_threads: Option<&Bound<'py, PyAny>>,
    progress: Option<PyRef<'py, Progress>>,
    band: f64,
    window: Option<f64>,
    reaching_eps: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let n = usize_arg("n_runs", n_runs, 0, 100_000_000)?;
    let base_seed = seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0);
    let start = start.map(|s| u64_arg("start", s)).transpose()?.unwrap_or(0);
    let n_threads = n_threads
        .map(|t| usize_arg("n_threads", t, 1, 1024))
        .transpose()?;
    let opts = MetricOptions::new(band, window, reaching_eps)?;
    let bounds = (
        non_negative("da_max", da_max)?,
        non_negative("db_max", db_max)?,
        non_negative("dc_max", dc_max)?,
    );
    let bounds = (bounds != (0.0, 0.0, 0.0)).then_some(bounds);
    let base = scenario.spec.clone();
    if bounds.is_some() && !is_nominal(&base) {
        return Err(value_error(
            "`da_max`, `db_max`, `dc_max`: deviations apply to the nominal plant only",
        ));
    }
    let setup = controller.setup;
    // Check the configuration once, up front, so that a bad one raises
    // rather than filling the result with failed runs.
    let probe = seeded(&base, bounds, run_seed(base_seed, start));
    probe.validate().map_err(crate::convert::sim_err)?;
    setup.build().map_err(core_err)?;
    setup
        .check_sensor(&base.sensor)
        .map_err(crate::convert::param_err)?;
    if (setup.dt - base.dt).abs() > 1e-9 * base.dt {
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
    let rows = run_parallel(py, n, "n_runs", n_threads, progress.as_deref(), |i, run| {
        let s = seeded(&base, bounds, run_seed(base_seed, index(i)));
        run_one(&setup, &s, &opts, run)
    })?;
    let d = PyDict::new(py);
    for &s in &seeds {
        let sc = seeded(&base, bounds, s);
        let dv = sc.uncertainty.resolve().unwrap_or_default();
        dev.0.push(dv.da);
        dev.1.push(dv.db);
        dev.2.push(dv.dc);
    }
    d.set_item("run", runs.into_pyarray(py))?;
    d.set_item("seed", seeds.into_pyarray(py))?;
    d.set_item("da", dev.0.into_pyarray(py))?;
    d.set_item("db", dev.1.into_pyarray(py))?;
    d.set_item("dc", dev.2.into_pyarray(py))?;
    put_rows(py, &d, &rows, "n_runs")?;
    Ok(d)
}

/// Where parameter `name` lives in the JSON form of a setup.
fn set_param(setup: &mut Value, name: &str, value: f64) -> Result<(), String> {
    let v = serde_json::Number::from_f64(value)
        .map(Value::Number)
        .ok_or_else(|| format!("value of `{name}` must be finite"))?;
    if name == "dt" {
        return Err("`dt` cannot be swept (it must equal the scenario's)".to_owned());
    }
    if name == "u_max"
        && let Some(obj) = setup.as_object_mut()
    {
        obj.insert(name.to_owned(), v);
        return Ok(());
    }
    let ctrl = setup
        .get_mut("controller")
        .and_then(Value::as_object_mut)
        .ok_or_else(|| "setup has no controller".to_owned())?;
    if ctrl.contains_key(name) && name != "kind" {
        ctrl.insert(name.to_owned(), v);
        return Ok(());
    }
    if let Some(surface) = ctrl.get_mut("surface").and_then(Value::as_object_mut)
        && surface.contains_key(name)
    {
        surface.insert(name.to_owned(), v);
        return Ok(());
    }
    Err(format!(
        "`{name}` is not a numeric parameter of this controller"
    ))
}

/// Parameter sweep: one run of `scenario` per row of `values` (shape
/// `(n_points, len(names))`), with the controller's parameters `names` set
/// to the row (names as in the controller's keywords, e.g. `"k"`,
/// `"alpha"`, `"beta"`, `"lambda1"`, `"u_max"`). Every point is validated
/// before any runs. Returns a dict of metric arrays plus `ok`, `diverged`.
#[pyfunction]
#[pyo3(signature = (controller, scenario, names, values, *, n_threads = None, progress = None, band = 0.02, window = None, reaching_eps = 0.01))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    controller: PyRef<'py, Controller>,
    scenario: PyRef<'py, Scenario>,
    names: Vec<String>,
    values: &Bound<'py, PyAny>,
    n_threads: Option<&Bound<'py, PyAny>>,
    progress: Option<PyRef<'py, Progress>>,
    band: f64,
    window: Option<f64>,
    reaching_eps: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let n_threads = n_threads
        .map(|t| usize_arg("n_threads", t, 1, 1024))
        .transpose()?;
    let opts = MetricOptions::new(band, window, reaching_eps)?;
    if names.is_empty() {
        return Err(value_error("`names` must not be empty"));
    }
    let arr: numpy::PyArrayLike2<'py, f64, numpy::AllowTypeChange> =
        values.extract().map_err(|_| {
            crate::convert::type_error("`values` must be a 2-D array of numbers (points x names)")
        })?;
    let view = arr.as_array();
    if view.ncols() != names.len() {
        return Err(value_error(format!(
            "`values` has {} columns but `names` has {} entries",
            view.ncols(),
            names.len()
        )));
    }
    let base = serde_json::to_value(controller.setup)
        .map_err(|e| value_error(format!("cannot encode the controller: {e}")))?;
    let scenario = scenario.spec.clone();
    controller
        .setup
        .check_sensor(&scenario.sensor)
        .map_err(crate::convert::param_err)?;
    if (controller.setup.dt - scenario.dt).abs() > 1e-9 * scenario.dt {
        return Err(value_error(
            "parameter `dt`: the controller's dt differs from the scenario's",
        ));
    }
    let mut setups = Vec::with_capacity(view.nrows());
    for (i, row) in view.rows().into_iter().enumerate() {
        let mut v = base.clone();
        for (j, name) in names.iter().enumerate() {
            finite("values", row[j])
                .map_err(|_| value_error(format!("`values[{i}, {j}]` ({name}) must be finite")))?;
            set_param(&mut v, name, row[j]).map_err(|e| value_error(format!("`names`: {e}")))?;
        }
        let setup: ControllerSetup =
            serde_json::from_value(v).map_err(|e| value_error(format!("`values[{i}]`: {e}")))?;
        setup
            .build()
            .map_err(|e| value_error(format!("`values[{i}]`: {e}")))?;
        setups.push(setup);
    }
    let rows = run_parallel(
        py,
        setups.len(),
        "values",
        n_threads,
        progress.as_deref(),
        |i, run| run_one(&setups[i], &scenario, &opts, run),
    )?;
    let d = PyDict::new(py);
    put_rows(py, &d, &rows, "values")?;
    Ok(d)
}

/// `run_seed(base, index)` for Python (documentation and tests).
#[pyfunction]
#[pyo3(name = "run_seed", signature = (base, index))]
pub fn py_run_seed(base: &Bound<'_, PyAny>, index: &Bound<'_, PyAny>) -> PyResult<u64> {
    Ok(run_seed(u64_arg("base", base)?, u64_arg("index", index)?))
}
