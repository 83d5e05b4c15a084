//! One run of a Monte Carlo or a sweep and its row of results: the span
//! its metrics are taken over, its metrics and recovery, whether it failed
//! with the actuator saturated, and the rows as the result's columns.

use motor_plant::Run as CoreRun;
use motor_plant::Scenario as CoreScenario;
use motor_plant::controllers::ControllerSetup;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::Progress;
use super::pool::{room, run_parallel};
use crate::convert::{non_negative, value_error};
use crate::sim::{METRIC_NAMES, MetricOptions, metrics_of, metrics_of_signals};

/// One finished run: its metrics, whether it ran and whether it diverged,
/// the recovery metrics after a disturbance (peak deviation rpm, recovery
/// time s; NaN without one), and whether it failed with the actuator
/// saturated (see [`failed_saturated`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Row {
    pub(super) metrics: [f64; 12],
    /// The chattering of the command over the steady window (see
    /// [`MC_CHATTERING_NAMES`]); the RMS above the cutoff NaN without one.
    pub(super) chattering: [f64; 4],
    pub(super) ok: bool,
    pub(super) diverged: bool,
    pub(super) recovery: [f64; 2],
    pub(super) failed_saturated: bool,
    /// The controller's encoder supervision latched a sensor fault
    /// ([`smc_core::Status::SENSOR_FAULT`]) during the run.
    pub(super) sensor_fault: bool,
}

impl Row {
    pub(super) fn failed() -> Self {
        Row {
            metrics: [f64::NAN; 12],
            chattering: [f64::NAN; 4],
            ok: false,
            diverged: false,
            recovery: [f64::NAN; 2],
            failed_saturated: false,
            sensor_fault: false,
        }
    }
}

/// Names of the chattering columns of a Monte Carlo or a sweep, in the
/// order of [`Row::chattering`]: over the steady window of the step
/// metrics (the last `window` seconds of the span, default its last 10 %,
/// where the steady-state error is taken), the total variation of the
/// command `u` (V), its chattering index (total variation per second,
/// V/s), its standard deviation (V) and, with `cutoff_hz` only (a
/// spectral metric, scalar path), its RMS above the cutoff (V).
pub const MC_CHATTERING_NAMES: [&str; 4] = [
    "steady_total_variation",
    "steady_chattering_index",
    "steady_std_u",
    "steady_rms_above_cutoff",
];

/// The chattering columns of `run` over `span` (see
/// [`MC_CHATTERING_NAMES`]): motor-plant's `steady_chattering` of the
/// command over the steady window of the span's step metrics, and with a
/// cutoff its `steady_rms_above_cutoff`; all NaN for a diverged run or a
/// span of fewer than 2 samples.
pub(super) fn chattering_of_run(run: &CoreRun, opts: &MetricOptions, span: &Span) -> [f64; 4] {
    let nan = [f64::NAN; 4];
    let (i0, i1) = span.range(&run.t);
    if run.diverged_at.is_some() || run.u.len() != run.t.len() || i1 < i0 + 2 {
        return nan;
    }
    let (t, u) = (&run.t[i0..i1], &run.u[i0..i1]);
    let duration = t[t.len() - 1] - t[0];
    let window = opts.window.unwrap_or(0.1 * duration).max(f64::MIN_POSITIVE);
    let [tv, ci, sd] = motor_plant::metrics::steady_chattering(t, u, window);
    let rms = span.cutoff_hz.map_or(f64::NAN, |c| {
        motor_plant::metrics::steady_rms_above_cutoff(t, u, window, c)
    });
    [tv, ci, sd, rms]
}

/// Index of the settling time in the metrics of a row.
pub(super) const SETTLING: usize = 1;

/// The voltage limit of a run: the smaller of the controller's `u_max`
/// and the scenario's actuator limit, V.
pub(super) fn voltage_limit(setup: &ControllerSetup, scenario: &CoreScenario) -> f64 {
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
pub(super) fn failed_saturated(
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
pub(super) struct Span {
    pub(super) t_start: Option<f64>,
    pub(super) t_end: Option<f64>,
    pub(super) disturbance_at: Option<f64>,
    pub(super) recovery_band: f64,
    /// The cutoff (Hz) of the column `steady_rms_above_cutoff`; `None`:
    /// no such column.
    pub(super) cutoff_hz: Option<f64>,
}

impl Span {
    /// `[i0, i1)`: the samples of the step metrics.
    pub(super) fn range(&self, t: &[f64]) -> (usize, usize) {
        let end = self.t_end.or(self.disturbance_at);
        let i0 = self.t_start.map_or(0, |a| t.partition_point(|&x| x < a));
        let i1 = end.map_or(t.len(), |b| t.partition_point(|&x| x < b));
        (i0, i1.max(i0))
    }
}

/// The metrics of `run` over `span`, and its recovery after the
/// disturbance.
pub(super) fn span_metrics(
    run: &CoreRun,
    opts: &MetricOptions,
    span: &Span,
) -> ([f64; 12], [f64; 2]) {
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
pub(super) fn run_one(
    setup: &ControllerSetup,
    scenario: &CoreScenario,
    opts: &MetricOptions,
    span: &Span,
    run: &mut CoreRun,
) -> Row {
    let Ok(mut ctrl) = setup.build_any() else {
        return Row::failed();
    };
    match motor_plant::simulate_built_into(scenario, &mut ctrl, run) {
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
                chattering: chattering_of_run(run, opts, span),
                ok: true,
                diverged: run.diverged_at.is_some(),
                recovery,
                failed_saturated: failed_saturated(run, &metrics, &recovery, opts, span, limit),
                // latched until cleared, which a run never does
                sensor_fault: ctrl.fault().is_some(),
            }
        }
        Err(_) => Row::failed(),
    }
}

/// One column of the results, reserved fallibly.
pub(super) fn column<T>(
    rows: &[Option<Row>],
    param: &str,
    f: impl Fn(&Row) -> T,
) -> PyResult<Vec<T>> {
    let mut col = room(rows.len(), param)?;
    col.extend(rows.iter().flatten().map(f));
    Ok(col)
}

pub(super) fn put_rows(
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
    let n_chattering = if span.cutoff_hz.is_some() { 4 } else { 3 };
    for (j, name) in MC_CHATTERING_NAMES.iter().enumerate().take(n_chattering) {
        d.set_item(
            *name,
            column(rows, param, |r| r.chattering[j])?.into_pyarray(py),
        )?;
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
    d.set_item(
        "sensor_fault",
        column(rows, param, |r| r.sensor_fault)?.into_pyarray(py),
    )?;
    Ok(())
}

/// What every batch of runs (the Monte Carlo, the sweeps) takes besides
/// its runs: the pool's size ([`threads_arg`](super::pool::threads_arg)), the metric
/// options and the span the metrics are taken over ([`span_of`]).
pub(super) struct Batch {
    pub(super) n_threads: Option<usize>,
    pub(super) opts: MetricOptions,
    pub(super) span: Span,
}

impl Batch {
    /// One run of `scenario` per setup of `setups` on the pool, as the
    /// dict of the result columns; `param` (the argument the setups come
    /// from) names a memory error.
    pub(super) fn run_setups<'py>(
        &self,
        py: Python<'py>,
        setups: &[ControllerSetup],
        scenario: &CoreScenario,
        param: &str,
        progress: Option<&Progress>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let rows = run_parallel(
            py,
            setups.len(),
            param,
            self.n_threads,
            progress,
            |i, run| run_one(&setups[i], scenario, &self.opts, &self.span, run),
        )?;
        let d = PyDict::new(py);
        put_rows(py, &d, &rows, param, &self.span)?;
        Ok(d)
    }
}

/// Whether the controller of `setup` samples at another period than
/// `scenario` (beyond 1e-9 relative).
pub(super) fn dt_differs(setup: &ControllerSetup, scenario: &CoreScenario) -> bool {
    (setup.dt - scenario.dt).abs() > 1e-9 * scenario.dt
}

/// The span of the metrics, from the Python arguments.
pub(super) fn span_of(
    t_start: Option<f64>,
    t_end: Option<f64>,
    disturbance_at: Option<f64>,
    recovery_band: f64,
    cutoff_hz: Option<f64>,
) -> PyResult<Span> {
    let cutoff_hz = cutoff_hz
        .map(|c| non_negative("cutoff_hz", c))
        .transpose()?;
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
        cutoff_hz,
    })
}

/// Refuses a span that starts after the run ends: a `disturbance_at`
/// after the last sample of a run of `scenario`, or a `t_start` at or
/// after it, would leave nothing to measure (every run NaN, yet `ok`),
/// where `disturbance_recovery` refuses the same `t_dist`.
pub(super) fn check_span_in(span: &Span, scenario: &CoreScenario) -> PyResult<()> {
    if let Some(c) = span.cutoff_hz
        && c >= 0.5 / scenario.dt
    {
        return Err(value_error(format!(
            "`cutoff_hz` ({c} Hz) must lie below the Nyquist frequency of the scenario's \
             sample period, {} Hz",
            0.5 / scenario.dt
        )));
    }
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
