//! Metric functions on numpy arrays, step-response identification and the
//! designed default gains.

use motor_plant::metrics as m;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{float_arg, ident_err, metric_err, vec_arg};
use crate::models::{Fopdt, NominalModel};

fn arr(name: &str, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    vec_arg(name, x, 0)
}

/// The rule of the metric functions, shared with `Run.metrics()`: a valid
/// record on which the metric does not apply (the signal never reaches
/// the level it needs) gives NaN, as `metrics()` reports it; invalid input
/// raises `ValueError` naming the parameter.
fn or_nan(r: Result<f64, m::MetricError>) -> PyResult<f64> {
    match r {
        Err(m::MetricError::NotReached(_)) => Ok(f64::NAN),
        other => other.map_err(metric_err),
    }
}

/// Rise time (s) from 10 % to 90 % of the step from `initial` to
/// `final_value` (first crossings, interpolated); NaN when `y` never
/// reaches the 90 % level (as `metrics()` reports it). Invalid input
/// (lengths, non-finite samples, `final_value == initial`) raises
/// `ValueError` naming the parameter.
#[pyfunction]
#[pyo3(signature = (t, y, initial, final_value))]
pub fn rise_time(
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    initial: &Bound<'_, PyAny>,
    final_value: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let (t, y) = (arr("t", t)?, arr("y", y)?);
    let (initial, final_value) = (
        float_arg("initial", initial)?,
        float_arg("final_value", final_value)?,
    );
    or_nan(m::Series::new(&t, "y", &y).and_then(|y| y.rise_time(initial, final_value)))
}

/// Settling time (s from `t[0]`) into the band `band * |step|` around
/// `final_value`; NaN when `y` ends outside the band (it never settles,
/// as `metrics()` reports it). Invalid input (lengths, non-finite
/// samples, a band <= 0, `final_value == initial`) raises `ValueError`
/// naming the parameter.
#[pyfunction]
#[pyo3(signature = (t, y, initial, final_value, band = 0.02))]
pub fn settling_time(
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    initial: &Bound<'_, PyAny>,
    final_value: &Bound<'_, PyAny>,
    band: f64,
) -> PyResult<f64> {
    let (t, y) = (arr("t", t)?, arr("y", y)?);
    let (initial, final_value) = (
        float_arg("initial", initial)?,
        float_arg("final_value", final_value)?,
    );
    or_nan(m::Series::new(&t, "y", &y).and_then(|y| y.settling_time(initial, final_value, band)))
}

/// Overshoot, % of the step (0 when `y` never passes `final_value`).
#[pyfunction]
#[pyo3(signature = (y, initial, final_value))]
pub fn overshoot(
    y: &Bound<'_, PyAny>,
    initial: &Bound<'_, PyAny>,
    final_value: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let y = arr("y", y)?;
    let (initial, final_value) = (
        float_arg("initial", initial)?,
        float_arg("final_value", final_value)?,
    );
    m::Signal::new("y", &y)
        .and_then(|y| y.overshoot(initial, final_value))
        .map_err(metric_err)
}

/// Mean of `r - y` over the last `window` seconds.
#[pyfunction]
#[pyo3(signature = (t, r, y, window))]
pub fn steady_state_error(
    t: &Bound<'_, PyAny>,
    r: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    window: f64,
) -> PyResult<f64> {
    let (t, r, y) = (arr("t", t)?, arr("r", r)?, arr("y", y)?);
    m::Series::new(&t, "y", &y)
        .and_then(|y| y.steady_state_error(m::Signal::new("r", &r)?, window))
        .map_err(metric_err)
}

/// `metric` of the series `(t, name, x)`; invalid input raises
/// `ValueError` naming the parameter.
fn series_metric(
    t: &Bound<'_, PyAny>,
    name: &'static str,
    x: &Bound<'_, PyAny>,
    metric: fn(&m::Series<'_>) -> f64,
) -> PyResult<f64> {
    let (t, x) = (arr("t", t)?, arr(name, x)?);
    m::Series::new(&t, name, &x)
        .map(|x| metric(&x))
        .map_err(metric_err)
}

/// `int |e| dt` (trapezoidal).
#[pyfunction]
#[pyo3(signature = (t, e))]
pub fn iae(t: &Bound<'_, PyAny>, e: &Bound<'_, PyAny>) -> PyResult<f64> {
    series_metric(t, "e", e, |x| x.iae())
}

/// `int e^2 dt` (trapezoidal).
#[pyfunction]
#[pyo3(signature = (t, e))]
pub fn ise(t: &Bound<'_, PyAny>, e: &Bound<'_, PyAny>) -> PyResult<f64> {
    series_metric(t, "e", e, |x| x.ise())
}

/// `int (t - t0) |e| dt` (trapezoidal).
#[pyfunction]
#[pyo3(signature = (t, e))]
pub fn itae(t: &Bound<'_, PyAny>, e: &Bound<'_, PyAny>) -> PyResult<f64> {
    series_metric(t, "e", e, |x| x.itae())
}

/// `sum |u[k+1] - u[k]|` (V): chattering.
#[pyfunction]
#[pyo3(signature = (u,))]
pub fn total_variation(u: &Bound<'_, PyAny>) -> PyResult<f64> {
    let u = arr("u", u)?;
    m::Signal::new("u", &u)
        .map(|u| u.total_variation())
        .map_err(metric_err)
}

/// `int u^2 dt` of the zero-order-held command (V^2 s).
#[pyfunction]
#[pyo3(signature = (t, u))]
pub fn control_energy(t: &Bound<'_, PyAny>, u: &Bound<'_, PyAny>) -> PyResult<f64> {
    series_metric(t, "u", u, |x| x.control_energy())
}

/// First time (s from `t[0]`) from which `|s| <= eps` holds to the end;
/// NaN when `|s|` ends above `eps` (as `metrics()` reports it). Invalid
/// input raises `ValueError` naming the parameter.
#[pyfunction]
#[pyo3(signature = (t, s, eps))]
pub fn reaching_time(t: &Bound<'_, PyAny>, s: &Bound<'_, PyAny>, eps: f64) -> PyResult<f64> {
    let (t, s) = (arr("t", t)?, arr("s", s)?);
    or_nan(m::Series::new(&t, "s", &s).and_then(|s| s.reaching_time(eps)))
}

/// Peak deviation from `reference` (rpm) after a disturbance at `t_dist`
/// (s), its time, and the recovery time: the time from `t_dist` after
/// which `|y - reference|` stays within the band for good. `band` is
/// relative, as in `settling_time`: a fraction of `|reference|` (default
/// 0.02, the 2 % band); `band_rpm` gives an absolute band in rpm instead
/// (and then `band` is ignored). Returns a dict `{"peak_deviation",
/// "t_peak", "recovery_time", "band_rpm"}`; like the run metrics, the
/// recovery time is NaN (not an error) when `y` ends outside the band.
/// Bad input (lengths, non-finite values, a band <= 0, `t_dist` after the
/// record, a relative band around a zero reference) raises `ValueError`
/// naming the parameter.
#[pyfunction]
#[pyo3(signature = (t, y, reference, t_dist, band = 0.02, *, band_rpm = None))]
pub fn disturbance_recovery<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    reference: f64,
    t_dist: f64,
    band: f64,
    band_rpm: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, y) = (arr("t", t)?, arr("y", y)?);
    let abs_band = match band_rpm {
        Some(b) => crate::convert::positive("band_rpm", b)?,
        None => {
            let b = crate::convert::positive("band", band)?;
            let r = crate::convert::finite("reference", reference)?;
            if r == 0.0 {
                return Err(crate::convert::value_error(
                    "`band` is relative to |reference| (rpm), which is 0 here: \
                     give `band_rpm` (an absolute band in rpm) instead",
                ));
            }
            b * r.abs()
        }
    };
    let r = recovery(&t, &y, reference, t_dist, abs_band).map_err(metric_err)?;
    let d = PyDict::new(py);
    d.set_item("peak_deviation", r.peak_deviation)?;
    d.set_item("t_peak", r.t_peak)?;
    d.set_item("recovery_time", r.recovery_time)?;
    d.set_item("band_rpm", abs_band)?;
    Ok(d)
}

/// `motor_plant::metrics::Series::disturbance_recovery` of `(t, "y", y)`
/// with an absolute `band`, except that a response that never gets back
/// into the band has a NaN recovery time (and its peak), as the run
/// metrics report it.
pub fn recovery(
    t: &[f64],
    y: &[f64],
    reference: f64,
    t_dist: f64,
    band: f64,
) -> Result<m::Recovery, m::MetricError> {
    let y = m::Series::new(t, "y", y)?;
    match y.disturbance_recovery(reference, t_dist, band) {
        Err(m::MetricError::NotReached(_)) => {
            let mut r = y.disturbance_recovery(reference, t_dist, f64::MAX)?;
            r.recovery_time = f64::NAN;
            Ok(r)
        }
        other => other,
    }
}

/// The result of a step-response identification: the least-squares FOPDT
/// and its nominal model, Smith's two-point start, the step found, and
/// the fit quality.
#[pyclass(module = "smc._native", frozen, get_all)]
pub struct Identification {
    /// The FOPDT fit (krpm/V, s, s); `td` is measured from the step.
    pub fopdt: Fopdt,
    /// Its nominal model (Eq. 42).
    pub model: NominalModel,
    /// Smith's two-point estimate (the least-squares start).
    pub two_point: Fopdt,
    /// Time of the step, s (on the axis of `t`).
    pub t_step: f64,
    /// Step size, V.
    pub step: f64,
    /// Initial speed, rpm (fitted).
    pub y0: f64,
    /// Time of the 28.3 % crossing, s.
    pub t28: f64,
    /// Time of the 63.2 % crossing, s.
    pub t63: f64,
    /// Final value used, rpm.
    pub y_final: f64,
    /// RMS error of the fit, rpm.
    pub rms: f64,
    /// Coefficient of determination of the fit (1 is perfect).
    pub r2: f64,
    /// Samples fitted (from the step on).
    pub samples: usize,
    /// The spacing of the log's levels, rpm, when it is quantised (at most
    /// half as many distinct speeds as samples from the step on, and a
    /// level at least 0.1 % of the step's response); `None` otherwise.
    pub quantum: Option<f64>,
    /// The plant's gain at the input's offset, `y0 / u0` (krpm/V), when
    /// the input steps from a non-zero `u0` and it differs from `k` by
    /// more than 2 % (friction: the gain depends on the step size);
    /// `None` otherwise.
    pub offset_gain: Option<f64>,
    /// The lag of edge counting taken off `td` (s; 0 without
    /// `edge_count_dt`).
    pub edge_lag: f64,
    /// The number of steps of the input `u` when it is a staircase (two
    /// to eight steps, each level held for at least 8 samples), of which
    /// the last was fitted, from the level before it; 1 otherwise.
    pub steps: usize,
}

#[pymethods]
impl Identification {
    /// True when R^2 is below `POOR_FIT_R2` (0.99): an FOPDT does not
    /// describe the log.
    #[getter]
    fn poor(&self) -> bool {
        self.r2.is_nan() || self.r2 < motor_plant::identification::POOR_FIT_R2
    }
    fn __repr__(&self) -> String {
        format!(
            "Identification(k={:?}, td={:?}, t={:?}, t_step={:?}, step={:?}, rms={:?}, r2={:?})",
            self.fopdt.fopdt.k,
            self.fopdt.fopdt.td,
            self.fopdt.fopdt.t,
            self.t_step,
            self.step,
            self.rms,
            self.r2
        )
    }
}

/// Dead time over time constant above which an identification that took
/// the step at `t[0]` warns that the log may start with an idle part.
const IDLE_SUSPECT_TD_OVER_T: f64 = 0.25;

/// Identifies an FOPDT (and its nominal model) from a measured open-loop
/// step log: times `t` (s), speeds `y` (rpm), and the excitation, either
/// the logged input voltage `u` (V, one per sample: the step's time and
/// size are read from it) or the step size `step` (V) applied at `t_step`
/// (s; default `t[0]`). Samples before the step are the idle part: they
/// give the initial speed and are not taken for dead time. Smith's
/// two-point estimate is refined by least squares over the whole log;
/// `rms` (rpm) and `r2` report the fit. Warns (`UserWarning`) when the fit
/// is poor (`r2 < 0.99`), and when the step was assumed at `t[0]` but the
/// identified dead time exceeds a quarter of the time constant (the log
/// probably starts before the step: pass `u` or `t_step`). Warns too when
/// the log is quantised (`quantum`: the crossing times move by a level)
/// and when the input steps from a non-zero offset at which the plant's
/// gain differs from the step's (`offset_gain`: friction). An input `u`
/// that is a staircase (steps of two sizes, say 0 -> 3 V -> 6 V, each
/// level held until the speed settles) is fitted on its last step from the
/// level before it (`steps`), so friction shows as that level's gain
/// differing from the step's, with the same warning. `edge_count_dt`
/// (s): the speed was measured by counting encoder edges per period of
/// that length, whose mean over the period lags the speed by about half a
/// period; that lag (`edge_lag`) is taken off the dead time.
#[pyfunction]
#[pyo3(signature = (t, y, step = None, *, u = None, t_step = None, edge_count_dt = None))]
pub fn identify_step(
    py: Python<'_>,
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    step: Option<&Bound<'_, PyAny>>,
    u: Option<&Bound<'_, PyAny>>,
    t_step: Option<f64>,
    edge_count_dt: Option<f64>,
) -> PyResult<Identification> {
    use motor_plant::identification::{Excitation, IdentOptions, identify_with};
    let (t, y) = (arr("t", t)?, arr("y", y)?);
    let step = step.map(|s| float_arg("step", s)).transpose()?;
    let u = u.map(|u| arr("u", u)).transpose()?;
    let exc = match (&u, step) {
        (Some(u), None) => {
            if t_step.is_some() {
                return Err(crate::convert::value_error(
                    "`t_step`: the step time is read from `u`; give one or the other",
                ));
            }
            Excitation::Input(u)
        }
        (None, Some(size)) => Excitation::Step {
            size,
            at: t_step.unwrap_or_else(|| t.first().copied().unwrap_or(0.0)),
        },
        (Some(_), Some(_)) => {
            return Err(crate::convert::value_error(
                "give the input signal `u` or the step size `step` (V), not both",
            ));
        }
        (None, None) => {
            return Err(crate::convert::type_error(
                "identify_step() needs the step size `step` (V, with `t_step`) or the input signal `u` (V)",
            ));
        }
    };
    let options = match edge_count_dt {
        Some(dt) => IdentOptions::edge_count(dt),
        None => IdentOptions::default(),
    };
    let id = identify_with(&t, &y, exc, &options).map_err(ident_err)?;
    let warn = |msg: String| crate::convert::user_warning(py, msg);
    if let Some((q, levels)) = id.notes.quantised {
        let dy = (id.y_final - id.y0).abs();
        warn(format!(
            "identify_step: the log is quantised: the speed takes {levels} distinct levels \
             {q:.4} rpm apart over a step of {dy:.1} rpm ({:.2} % of it per level), so the \
             two-point crossings move by up to a level over the slope (about {:.2e} s at the \
             28 % level) and the fitted Td and T are less certain; {}",
            100.0 * q / dy,
            q / ((1.0 - motor_plant::identification::LEVEL_28) * dy) * id.fopdt.t,
            if edge_count_dt.is_some() {
                "a finer encoder, a longer counting period or a speed filtered before logging \
                 resolves it better"
            } else {
                "if it is an edge count per period (60 / (cpr dt) rpm per count), pass \
                 `edge_count_dt=dt` to take its half-period lag off the dead time"
            }
        ))?;
    }
    if let Some(k0) = id.notes.offset_gain {
        // the level the fitted step left: the first, or a staircase's
        // level before its last step
        let before = t.partition_point(|&x| x < id.t_step).saturating_sub(1);
        let u0 = u
            .as_ref()
            .and_then(|u| {
                if id.notes.steps >= 2 {
                    u.get(before).copied()
                } else {
                    u.first().copied()
                }
            })
            .unwrap_or(f64::NAN);
        warn(format!(
            "identify_step: the gain depends on the step size: the step from u0 = {u0} V \
             gives k = {:.4} krpm/V, but the plant's gain at u0 is y0 / u0 = {k0:.4} krpm/V \
             ({:+.1} %): friction (or an offset) the FOPDT does not model takes about \
             {:.3} V of the input; k holds for steps around this operating point only",
            id.fopdt.k,
            100.0 * (k0 / id.fopdt.k - 1.0),
            u0 - id.y0 / (id.fopdt.k * smc_core::RPM_PER_UNIT)
        ))?;
    }
    if u.is_none() && t_step.is_none() && id.fopdt.td > IDLE_SUSPECT_TD_OVER_T * id.fopdt.t {
        warn(format!(
            "identify_step: the step was taken at t[0] = {} s and the dead time came out {:.4} s, \
             {:.0} % of the time constant: if the log starts before the step, that idle part \
             is counted as dead time; pass the input signal `u` or `t_step`",
            id.t_step,
            id.fopdt.td,
            100.0 * id.fopdt.td / id.fopdt.t
        ))?;
    }
    if id.quality.is_poor() {
        warn(format!(
            "identify_step: poor fit, R^2 = {:.4} (RMS error {:.3} rpm): the log is not an \
             FOPDT step response (check the step time, the units, or the plant)",
            id.quality.r2, id.quality.rms
        ))?;
    }
    Ok(Identification {
        fopdt: Fopdt { fopdt: id.fopdt },
        model: NominalModel::from_spec(motor_plant::ModelSpec::Coefficients {
            an: id.model.an,
            bn: id.model.bn,
            cn: id.model.cn,
        })?,
        two_point: Fopdt {
            fopdt: id.two_point,
        },
        t_step: id.t_step,
        step: id.step,
        y0: id.y0,
        t28: id.t28,
        t63: id.t63,
        y_final: id.y_final,
        rms: id.quality.rms,
        r2: id.quality.r2,
        samples: id.quality.samples,
        quantum: id.notes.quantised.map(|(q, _)| q),
        offset_gain: id.notes.offset_gain,
        edge_lag: id.notes.edge_lag,
        steps: id.notes.steps,
    })
}

/// The designed default parameters (`smc_core::Design::paper()`, model
/// units): every controller's `None` defaults come from here.
#[pyfunction]
pub fn paper_design(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    crate::design::gains_dict(py, &smc_core::Design::<f64>::paper())
}
