//! The metrics of a run (step response, error integrals, command) and the
//! chattering metrics of a recorded command.

use motor_plant::Run as CoreRun;
use motor_plant::metrics as m;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{non_negative, positive, value_error};

/// Metric options shared by `Run.metrics` and the Monte Carlo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricOptions {
    /// Settling band, fraction of the step.
    pub band: f64,
    /// Steady-state window, s (`None`: the last 10 % of the run).
    pub window: Option<f64>,
    /// `|s|` threshold of the reaching time.
    pub reaching_eps: f64,
}

impl MetricOptions {
    /// Checked options; errors name the parameter.
    pub fn new(band: f64, window: Option<f64>, reaching_eps: f64) -> PyResult<Self> {
        Ok(Self {
            band: positive("band", band)?,
            window: window.map(|w| positive("window", w)).transpose()?,
            reaching_eps: non_negative("reaching_eps", reaching_eps)?,
        })
    }
}

/// Names of the chattering metrics `Run.metrics()` adds (not computed by
/// the Monte Carlo), in the order of [`chattering_of`].
pub const CHATTERING_NAMES: [&str; 5] = [
    "chattering_index",
    "rms_above_cutoff",
    "chattering_frequency",
    "std_u",
    "rms_s",
];

/// The chattering metrics of motor-plant over the steady window (the last
/// `window_fraction` of the run, as computed by
/// [`m::ChatteringMetrics::compute`]) as floats: total variation of `u` per second (V/s),
/// RMS of `u` above `cutoff_hz` (V), the dominant frequency of `u` (Hz),
/// the standard deviation of `u` (V) and the RMS of `s`; NaN where one
/// does not apply (a constant `u` has no dominant frequency).
pub fn chattering_of(c: &m::ChatteringMetrics) -> [f64; 5] {
    let ok = |r: Result<f64, m::MetricError>| r.unwrap_or(f64::NAN);
    [
        ok(c.chattering_index),
        ok(c.rms_above_cutoff),
        ok(c.chattering_frequency),
        ok(c.std_u),
        ok(c.rms_s),
    ]
}

/// The `detrend` argument of the spectral metrics: `"mean"` or `"linear"`.
pub fn detrend_arg(name: &str) -> PyResult<m::Detrend> {
    m::Detrend::from_name(name).ok_or_else(|| {
        value_error(format!(
            "`detrend` must be 'mean' or 'linear', not {name:?}"
        ))
    })
}

/// The chattering metrics of a recorded command (see `CHATTERING_NAMES`)
/// as a dict: `t` (s, uniform), `u` (V) and optionally `s`, over the last
/// `window_fraction` of the record, with the spectral cutoff `cutoff_hz`
/// (Hz). For a bench log as much as for a run: `chattering_index` (V/s),
/// `rms_above_cutoff` (V), `chattering_frequency` (Hz), `std_u` (V),
/// `rms_s` (NaN without `s`). NaN only where a metric does not apply to
/// a valid record (a constant `u` has no frequency); what the other metric
/// functions refuse raises `ValueError` naming the parameter here too: a
/// non-finite sample of `t`, `u` or `s`, lengths that differ, a `t` that is
/// not strictly increasing or not uniform, a window of fewer than 2
/// samples, a `cutoff_hz` at or above the Nyquist frequency. `detrend` is
/// what the spectral metrics (`rms_above_cutoff`, `chattering_frequency`)
/// remove before the DFT: `"mean"` (default) or `"linear"`, the
/// least-squares line, so that a slow drift over the window (a convergence,
/// not chattering) does not leak into every bin.
#[pyfunction]
#[pyo3(signature = (t, u, s = None, *, window_fraction = 0.4, cutoff_hz = 50.0, detrend = "mean"))]
pub fn chattering_metrics<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    s: Option<&Bound<'py, PyAny>>,
    window_fraction: f64,
    cutoff_hz: f64,
    detrend: &str,
) -> PyResult<Bound<'py, PyDict>> {
    check_chattering_options("window_fraction", window_fraction, cutoff_hz)?;
    let detrend = detrend_arg(detrend)?;
    let t = crate::convert::vec_arg("t", t, 2)?;
    let u = crate::convert::vec_arg("u", u, 2)?;
    if u.len() != t.len() {
        return Err(value_error(format!(
            "`u` has {} samples, `t` {}",
            u.len(),
            t.len()
        )));
    }
    let given_s = s.is_some();
    let s = match s {
        Some(s) => crate::convert::vec_arg("s", s, 2)?,
        None => vec![0.0; t.len()],
    };
    if s.len() != t.len() {
        return Err(value_error(format!(
            "`s` has {} samples, `t` {}",
            s.len(),
            t.len()
        )));
    }
    // every sample, not only the window's: a record with a non-finite
    // sample is refused as by the other metric functions
    for (name, v) in [("t", &t), ("u", &u), ("s", &s)] {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(value_error(format!(
                "`{name}` must be finite (sample {k} is {})",
                v[k]
            )));
        }
    }
    let m = m::ChatteringMetrics::compute(&t, &u, &s, window_fraction, cutoff_hz, detrend);
    // an error other than "does not apply" is the input's
    for r in [
        m.chattering_index,
        m.rms_above_cutoff,
        m.chattering_frequency,
        m.std_u,
        m.rms_s,
    ] {
        match r {
            Ok(_) | Err(m::MetricError::NotReached(_)) => {}
            Err(m::MetricError::BadParameter("fraction")) => {
                return Err(value_error(format!(
                    "`window_fraction`: the last {window_fraction} of the record \
                     holds fewer than 2 samples"
                )));
            }
            Err(e) => return Err(crate::convert::metric_err(e)),
        }
    }
    let mut values = chattering_of(&m);
    if !given_s {
        values[4] = f64::NAN;
    }
    let d = PyDict::new(py);
    for (name, v) in CHATTERING_NAMES.iter().zip(values) {
        d.set_item(*name, v)?;
    }
    Ok(d)
}

pub(super) fn check_chattering_options(name: &str, fraction: f64, cutoff_hz: f64) -> PyResult<()> {
    if !(fraction > 0.0 && fraction <= 1.0) {
        return Err(value_error(format!(
            "`{name}` must lie in (0, 1], got {fraction}"
        )));
    }
    if !(cutoff_hz.is_finite() && cutoff_hz >= 0.0) {
        return Err(value_error(format!(
            "`cutoff_hz` must be finite and non-negative, got {cutoff_hz}"
        )));
    }
    Ok(())
}

/// Names of the metrics, in the order of [`metrics_of`].
pub const METRIC_NAMES: [&str; 12] = [
    "rise_time",
    "settling_time",
    "overshoot",
    "steady_state_error",
    "iae",
    "ise",
    "itae",
    "total_variation",
    "control_energy",
    "reaching_time",
    "max_abs_u",
    "final_speed",
];

/// The metrics of a run: the step response of the true speed from its
/// first sample to the last reference value (rise time 10-90 % and
/// settling time in s, overshoot in %, steady-state error in rpm), error
/// integrals of `r - y` in rpm (IAE rpm s, ISE rpm^2 s, ITAE rpm s^2),
/// total variation of `u` (V), control energy of the applied voltage
/// (V^2 s), reaching time of `|s| <= reaching_eps` (s), max `|u|` (V) and
/// the final speed (rpm). A metric that does not apply (the response never
/// reaches its level, a diverged run) is NaN.
pub fn metrics_of(run: &CoreRun, opts: &MetricOptions) -> [f64; 12] {
    metrics_of_signals(&run.step_response(), run.diverged_at.is_some(), opts)
}

/// The metrics of `run`'s signals, wherever they are stored (a motor-plant
/// run, or the numpy arrays of a [`Run`]); all NaN when `diverged`.
pub fn metrics_of_signals(
    run: &m::StepResponse<'_>,
    diverged: bool,
    opts: &MetricOptions,
) -> [f64; 12] {
    let nan = f64::NAN;
    let mut out = [nan; 12];
    let n = run.t.len();
    let same = [run.r, run.y, run.u, run.u_applied, run.s]
        .iter()
        .all(|v| v.len() == n);
    // The buffers end before a divergence: nothing but the fact is
    // meaningful.
    if n < 2 || !same || diverged {
        return out;
    }
    let t = run.t;
    let y = run.y;
    let ok = |r: Result<f64, m::MetricError>| r.unwrap_or(nan);
    let duration = t[n - 1] - t[0];
    let window = opts.window.unwrap_or(0.1 * duration).max(f64::MIN_POSITIVE);
    // all at once: every signal checked once (equal to the separate
    // functions, bit for bit)
    let sm = m::StepMetrics::compute(
        run,
        y[0],
        run.r[n - 1],
        opts.band,
        window,
        opts.reaching_eps,
    );
    out[0] = ok(sm.rise_time);
    out[1] = ok(sm.settling_time);
    out[2] = ok(sm.overshoot);
    out[3] = ok(sm.steady_state_error);
    out[4] = ok(sm.iae);
    out[5] = ok(sm.ise);
    out[6] = ok(sm.itae);
    out[7] = ok(sm.total_variation);
    out[8] = ok(sm.control_energy);
    out[9] = ok(sm.reaching_time);
    out[10] = run.u.iter().fold(0.0, |a: f64, u| a.max(u.abs()));
    out[11] = y[n - 1];
    out
}
