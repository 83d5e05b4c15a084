//! Monte Carlo and parameter sweeps: many closed-loop runs on a rayon pool
//! with the GIL released, each a pure function of its run index, so the
//! results do not depend on the number of threads or on how the index
//! range is split into shards.
//!
//! Seeding: run `i` of a Monte Carlo with base seed `b` uses the seed
//! [`run_seed`]`(b, i)`; from it the uncertainty draw (stream 0), the
//! sensor noise (stream 1) and the `j`-th noise disturbance (stream
//! `2 + j`) get their own seeds, [`stream_seed`]`(seed, k)`.

mod batched;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use motor_plant::Run as CoreRun;
use motor_plant::Scenario as CoreScenario;
use motor_plant::controllers::ControllerSetup;
use motor_plant::disturbance::DisturbanceSpec;
use motor_plant::rng::splitmix64;
use motor_plant::sim::Record;
use motor_plant::uncertainty::{
    Bound as SpreadBound, UncertaintySpec, check_spread, draw_plant, plant_parameters,
};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use serde_json::Value;

use crate::controllers::Controller;
use crate::convert::{finite, non_negative, param_err, u64_arg, usize_arg, value_error};
use crate::sim::{
    METRIC_NAMES, MetricOptions, Scenario, is_nominal, metrics_of, metrics_of_signals, uniform,
};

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

/// One finished run: its metrics, whether it ran and whether it diverged,
/// the recovery metrics after a disturbance (peak deviation rpm, recovery
/// time s; NaN without one), and whether it failed with the actuator
/// saturated (see [`failed_saturated`]).
#[derive(Debug, Clone, Copy)]
struct Row {
    metrics: [f64; 12],
    ok: bool,
    diverged: bool,
    recovery: [f64; 2],
    failed_saturated: bool,
}

impl Row {
    fn failed() -> Self {
        Row {
            metrics: [f64::NAN; 12],
            ok: false,
            diverged: false,
            recovery: [f64::NAN; 2],
            failed_saturated: false,
        }
    }
}

/// Index of the settling time in the metrics of a row.
const SETTLING: usize = 1;

/// The voltage limit of a run: the smaller of the controller's `u_max`
/// and the scenario's actuator limit, V.
fn voltage_limit(setup: &ControllerSetup, scenario: &CoreScenario) -> f64 {
    scenario
        .actuator_limit
        .map_or(setup.u_max, |a| a.min(setup.u_max))
}

/// Whether a run that did not diverge failed with the actuator saturated:
/// it did not settle the step (settling time NaN) or, with a disturbance,
/// did not recover from it (recovery time NaN), and over the final
/// window of the span that failed (the last `window` seconds, default the
/// last 10 % of that span, as for the steady-state error) the applied
/// voltage stayed at the limit `limit` (to 1e-9 relative) with one sign:
/// the actuator was held at its limit, the plant asking for more.
fn failed_saturated(
    run: &CoreRun,
    metrics: &[f64; 12],
    recovery: &[f64; 2],
    opts: &MetricOptions,
    span: &Span,
    limit: f64,
) -> bool {
    let n = run.t.len();
    if run.diverged_at.is_some() || n < 2 || run.u_applied.len() != n {
        return false;
    }
    let (from, to) = match span.disturbance_at {
        Some(td) if recovery[1].is_nan() => (run.t.partition_point(|&x| x < td), n),
        _ if metrics[SETTLING].is_nan() => span.range(&run.t),
        _ => return false,
    };
    if to < from + 2 {
        return false;
    }
    let t = &run.t[from..to];
    let window = opts
        .window
        .unwrap_or(0.1 * (t[t.len() - 1] - t[0]))
        .max(0.0);
    let w0 = t.partition_point(|&x| x < t[t.len() - 1] - window);
    let u = &run.u_applied[from + w0..to];
    let at = limit * (1.0 - 1e-9);
    u.iter().all(|&v| v >= at) || u.iter().all(|&v| v <= -at)
}

/// Where and how the metrics of a run are taken: the span `[t_start,
/// t_end]` (s) of the step metrics, and a disturbance time after which the
/// recovery is measured with a band relative to the reference there.
#[derive(Debug, Clone, Copy, Default)]
struct Span {
    t_start: Option<f64>,
    t_end: Option<f64>,
    disturbance_at: Option<f64>,
    recovery_band: f64,
}

impl Span {
    /// `[i0, i1)`: the samples of the step metrics.
    fn range(&self, t: &[f64]) -> (usize, usize) {
        let end = self.t_end.or(self.disturbance_at);
        let i0 = self.t_start.map_or(0, |a| t.partition_point(|&x| x < a));
        let i1 = end.map_or(t.len(), |b| t.partition_point(|&x| x < b));
        (i0, i1.max(i0))
    }
}

/// The metrics of `run` over `span`, and its recovery after the
/// disturbance.
fn span_metrics(run: &CoreRun, opts: &MetricOptions, span: &Span) -> ([f64; 12], [f64; 2]) {
    let (i0, i1) = span.range(&run.t);
    let n = run.t.len();
    let same = [&run.r, &run.y_true, &run.u, &run.u_applied, &run.s]
        .iter()
        .all(|v| v.len() == n);
    let diverged = run.diverged_at.is_some();
    if !same {
        return ([f64::NAN; 12], [f64::NAN; 2]);
    }
    let metrics = metrics_of_signals(&run.step_response().samples(i0..i1), diverged, opts);
    let mut rec = [f64::NAN; 2];
    if let Some(td) = span.disturbance_at
        && !diverged
    {
        let k = run.t.partition_point(|&x| x < td).min(n.saturating_sub(1));
        if n > 0 {
            let reference = run.r[k];
            let band = span.recovery_band * reference.abs();
            if let Ok(r) = crate::tools::recovery(&run.t, &run.y_true, reference, td, band) {
                rec = [r.peak_deviation, r.recovery_time];
            }
        }
    }
    (metrics, rec)
}

/// One run into `run`, a buffer reused across the runs of one worker
/// thread (no allocation or page faults per run once it has grown).
fn run_one(
    setup: &ControllerSetup,
    scenario: &CoreScenario,
    opts: &MetricOptions,
    span: &Span,
    run: &mut CoreRun,
) -> Row {
    let Ok(mut ctrl) = setup.build() else {
        return Row::failed();
    };
    match motor_plant::simulate_any_into(scenario, &mut ctrl, run) {
        Ok(()) => {
            let (metrics, recovery) = if span.t_start.is_none()
                && span.t_end.is_none()
                && span.disturbance_at.is_none()
            {
                (metrics_of(run, opts), [f64::NAN; 2])
            } else {
                span_metrics(run, opts, span)
            };
            let limit = voltage_limit(setup, scenario);
            Row {
                metrics,
                ok: true,
                diverged: run.diverged_at.is_some(),
                recovery,
                failed_saturated: failed_saturated(run, &metrics, &recovery, opts, span, limit),
            }
        }
        Err(_) => Row::failed(),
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

/// A pool of `n_threads` (all cores for `None`) of its own for every call
/// (not rayon's global one), so that a worker process forked after an
/// earlier call still works.
fn pool_of(n_threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = n_threads {
        builder = builder.num_threads(t);
    }
    builder
        .build()
        .map_err(|e| value_error(format!("`n_threads`: cannot start the pool: {e}")))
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
    let pool = pool_of(n_threads)?;
    let done = progress.map(|p| p.done.clone());
    let cancel = progress.map(|p| p.cancel.clone());
    let mut rows: Vec<Option<Row>> = room(n, param)?;
    py.detach(|| {
        pool.install(|| {
            (0..n)
                .into_par_iter()
                .map_init(
                    || CoreRun::recording(Record::METRICS),
                    |run, i| {
                        if cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
                            return None;
                        }
                        let row = job(i, run);
                        if let Some(d) = &done {
                            d.fetch_add(1, Ordering::Relaxed);
                        }
                        Some(row)
                    },
                )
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
    span: &Span,
) -> PyResult<()> {
    for (j, name) in METRIC_NAMES.iter().enumerate() {
        d.set_item(
            *name,
            column(rows, param, |r| r.metrics[j])?.into_pyarray(py),
        )?;
    }
    if span.disturbance_at.is_some() {
        for (j, name) in ["peak_deviation", "recovery_time"].iter().enumerate() {
            d.set_item(
                *name,
                column(rows, param, |r| r.recovery[j])?.into_pyarray(py),
            )?;
        }
    }
    d.set_item("ok", column(rows, param, |r| r.ok)?.into_pyarray(py))?;
    d.set_item(
        "diverged",
        column(rows, param, |r| r.diverged)?.into_pyarray(py),
    )?;
    d.set_item(
        "failed_saturated",
        column(rows, param, |r| r.failed_saturated)?.into_pyarray(py),
    )?;
    Ok(())
}

fn span_of(
    t_start: Option<f64>,
    t_end: Option<f64>,
    disturbance_at: Option<f64>,
    recovery_band: f64,
) -> PyResult<Span> {
    let t_start = t_start.map(|x| non_negative("t_start", x)).transpose()?;
    let t_end = t_end.map(|x| non_negative("t_end", x)).transpose()?;
    let disturbance_at = disturbance_at
        .map(|x| non_negative("disturbance_at", x))
        .transpose()?;
    if let (Some(a), Some(b)) = (t_start, t_end.or(disturbance_at))
        && b <= a
    {
        return Err(value_error(
            "`t_end` (or `disturbance_at`) must come after `t_start`",
        ));
    }
    Ok(Span {
        t_start,
        t_end,
        disturbance_at,
        recovery_band: crate::convert::positive("recovery_band", recovery_band)?,
    })
}

/// Refuses a span that starts after the run ends: a `disturbance_at`
/// after the last sample of a run of `scenario`, or a `t_start` at or
/// after it, would leave nothing to measure (every run NaN, yet `ok`),
/// where `disturbance_recovery` refuses the same `t_dist`.
fn check_span_in(span: &Span, scenario: &CoreScenario) -> PyResult<()> {
    let n = scenario.samples();
    let t_last = n.saturating_sub(1) as f64 * scenario.dt;
    if let Some(at) = span.disturbance_at
        && at > t_last
    {
        return Err(value_error(format!(
            "`disturbance_at` ({at} s) lies after the end of the run: its duration is {} s, \
             its last sample at {t_last} s",
            scenario.duration
        )));
    }
    if let Some(a) = span.t_start
        && a >= t_last
    {
        return Err(value_error(format!(
            "`t_start` ({a} s) leaves fewer than 2 samples of the run: its duration is {} s, \
             its last sample at {t_last} s",
            scenario.duration
        )));
    }
    Ok(())
}

/// The bounds of `uncertainty` (relative: a fraction for every parameter,
/// or a dict of fractions) and `uncertainty_abs` (a dict of absolute
/// bounds in the parameters' units) on `plant`'s parameters.
fn spread_of(
    plant: &motor_plant::PlantSpec,
    relative: Option<&Bound<'_, PyAny>>,
    absolute: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<(&'static str, SpreadBound)>> {
    let (_, known) = plant_parameters(plant);
    let mut bounds: Vec<(String, SpreadBound)> = Vec::new();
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
        }
    }
    if let Some(a) = absolute {
        let m: std::collections::BTreeMap<String, f64> = a.extract().map_err(|_| {
            crate::convert::type_error(
                "`uncertainty_abs` must be a dict of absolute bounds by parameter name",
            )
        })?;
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
/// its last 10 %). A `disturbance_at` after the run's last sample, or a
/// `t_start` at or after it, raises `ValueError`.
///
/// `engine`: `"auto"` (default) runs the configurations motor-plant's
/// batched engine covers on it (the runs side by side in SIMD lanes; the
/// metrics agree with the scalar path's to rounding) and the others on the
/// scalar path; `"batched"` insists (an error naming what is not covered),
/// `"scalar"` takes the scalar path.
#[pyfunction]
#[pyo3(signature = (controller, scenario, n_runs, *, da_max = 0.0, db_max = 0.0, dc_max = 0.0, uncertainty = None, uncertainty_abs = None, seed = None, start = None, n_threads = None, progress = None, band = 0.02, window = None, reaching_eps = 0.01, t_start = None, t_end = None, disturbance_at = None, recovery_band = 0.02, engine = None))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo<'py>(
    py: Python<'py>,
    controller: PyRef<'py, Controller>,
    scenario: PyRef<'py, Scenario>,
    n_runs: &Bound<'py, PyAny>,
    da_max: f64,
    db_max: f64,
    dc_max: f64,
    uncertainty: Option<&Bound<'py, PyAny>>,
    uncertainty_abs: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    start: Option<&Bound<'py, PyAny>>,
    n_threads: Option<&Bound<'py, PyAny>>,
    progress: Option<PyRef<'py, Progress>>,
    band: f64,
    window: Option<f64>,
    reaching_eps: f64,
    t_start: Option<f64>,
    t_end: Option<f64>,
    disturbance_at: Option<f64>,
    recovery_band: f64,
    engine: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = usize_arg("n_runs", n_runs, 0, 100_000_000)?;
    let base_seed = seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0);
    let start = start.map(|s| u64_arg("start", s)).transpose()?.unwrap_or(0);
    let n_threads = n_threads
        .map(|t| usize_arg("n_threads", t, 1, 1024))
        .transpose()?;
    let opts = MetricOptions::new(band, window, reaching_eps)?;
    let span = span_of(t_start, t_end, disturbance_at, recovery_band)?;
    let bounds = (
        non_negative("da_max", da_max)?,
        non_negative("db_max", db_max)?,
        non_negative("dc_max", dc_max)?,
    );
    let bounds = (bounds != (0.0, 0.0, 0.0)).then_some(bounds);
    let base = scenario.spec.clone();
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
    let setup = controller.setup;
    // The scenario of run `seed`: the deviations, the noise, the plant.
    let scenario_of = |seed: u64| -> (CoreScenario, Vec<f64>) {
        let mut s = seeded(&base, bounds, seed);
        if spread.is_empty() {
            return (s, Vec::new());
        }
        match draw_plant(&s.plant, &spread, stream_seed(seed, SPREAD_STREAM)) {
            Ok((plant, devs)) => {
                s.plant = plant;
                (s, devs)
            }
            Err(_) => (s, vec![f64::NAN; spread.len()]),
        }
    };
    // Check the configuration once, up front, so that a bad one raises
    // rather than filling the result with failed runs.
    let probe = scenario_of(run_seed(base_seed, start)).0;
    probe
        .validate()
        .map_err(|e| crate::sim::scenario_err(&probe, e))?;
    check_span_in(&span, &probe)?;
    setup.build().map_err(param_err)?;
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
/// before any runs. Returns a dict of metric arrays plus `ok`, `diverged`,
/// `failed_saturated` (as for `montecarlo`).
#[pyfunction]
#[pyo3(signature = (controller, scenario, names, values, *, n_threads = None, progress = None, band = 0.02, window = None, reaching_eps = 0.01, t_start = None, t_end = None, disturbance_at = None, recovery_band = 0.02))]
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
    t_start: Option<f64>,
    t_end: Option<f64>,
    disturbance_at: Option<f64>,
    recovery_band: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let n_threads = n_threads
        .map(|t| usize_arg("n_threads", t, 1, 1024))
        .transpose()?;
    let opts = MetricOptions::new(band, window, reaching_eps)?;
    let span = span_of(t_start, t_end, disturbance_at, recovery_band)?;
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
    check_span_in(&span, &scenario)?;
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
        |i, run| run_one(&setups[i], &scenario, &opts, &span, run),
    )?;
    let d = PyDict::new(py);
    put_rows(py, &d, &rows, "values", &span)?;
    Ok(d)
}

/// `run_seed(base, index)` for Python (documentation and tests).
#[pyfunction]
#[pyo3(name = "run_seed", signature = (base, index))]
pub fn py_run_seed(base: &Bound<'_, PyAny>, index: &Bound<'_, PyAny>) -> PyResult<u64> {
    Ok(run_seed(u64_arg("base", base)?, u64_arg("index", index)?))
}
