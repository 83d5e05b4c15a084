//! Metric functions on numpy arrays, step-response identification and the
//! designed default gains.

use motor_plant::identification::identify_step as core_identify;
use motor_plant::metrics as m;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{float_arg, ident_err, metric_err, vec_arg};
use crate::laws::{Fopdt, NominalModel};

fn arr(name: &str, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    vec_arg(name, x, 0)
}

/// Rise time (s) from 10 % to 90 % of the step from `initial` to
/// `final_value` (first crossings, interpolated).
#[pyfunction]
#[pyo3(signature = (t, y, initial, final_value))]
pub fn rise_time(
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    initial: &Bound<'_, PyAny>,
    final_value: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    m::rise_time(
        &arr("t", t)?,
        &arr("y", y)?,
        float_arg("initial", initial)?,
        float_arg("final_value", final_value)?,
    )
    .map_err(metric_err)
}

/// Settling time (s from `t[0]`) into the band `band * |step|` around
/// `final_value`.
#[pyfunction]
#[pyo3(signature = (t, y, initial, final_value, band = 0.02))]
pub fn settling_time(
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    initial: &Bound<'_, PyAny>,
    final_value: &Bound<'_, PyAny>,
    band: f64,
) -> PyResult<f64> {
    m::settling_time(
        &arr("t", t)?,
        &arr("y", y)?,
        float_arg("initial", initial)?,
        float_arg("final_value", final_value)?,
        band,
    )
    .map_err(metric_err)
}

/// Overshoot, % of the step (0 when `y` never passes `final_value`).
#[pyfunction]
#[pyo3(signature = (y, initial, final_value))]
pub fn overshoot_percent(
    y: &Bound<'_, PyAny>,
    initial: &Bound<'_, PyAny>,
    final_value: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    m::overshoot_percent(
        &arr("y", y)?,
        float_arg("initial", initial)?,
        float_arg("final_value", final_value)?,
    )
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
    m::steady_state_error(&arr("t", t)?, &arr("r", r)?, &arr("y", y)?, window).map_err(metric_err)
}

/// `int |e| dt` (trapezoidal).
#[pyfunction]
#[pyo3(signature = (t, e))]
pub fn iae(t: &Bound<'_, PyAny>, e: &Bound<'_, PyAny>) -> PyResult<f64> {
    m::iae(&arr("t", t)?, &arr("e", e)?).map_err(metric_err)
}

/// `int e^2 dt` (trapezoidal).
#[pyfunction]
#[pyo3(signature = (t, e))]
pub fn ise(t: &Bound<'_, PyAny>, e: &Bound<'_, PyAny>) -> PyResult<f64> {
    m::ise(&arr("t", t)?, &arr("e", e)?).map_err(metric_err)
}

/// `int (t - t0) |e| dt` (trapezoidal).
#[pyfunction]
#[pyo3(signature = (t, e))]
pub fn itae(t: &Bound<'_, PyAny>, e: &Bound<'_, PyAny>) -> PyResult<f64> {
    m::itae(&arr("t", t)?, &arr("e", e)?).map_err(metric_err)
}

/// `sum |u[k+1] - u[k]|` (V): chattering.
#[pyfunction]
#[pyo3(signature = (u,))]
pub fn total_variation(u: &Bound<'_, PyAny>) -> PyResult<f64> {
    m::total_variation(&arr("u", u)?).map_err(metric_err)
}

/// `int u^2 dt` of the zero-order-held command (V^2 s).
#[pyfunction]
#[pyo3(signature = (t, u))]
pub fn control_energy(t: &Bound<'_, PyAny>, u: &Bound<'_, PyAny>) -> PyResult<f64> {
    m::control_energy(&arr("t", t)?, &arr("u", u)?).map_err(metric_err)
}

/// First time (s from `t[0]`) from which `|s| <= eps` holds to the end.
#[pyfunction]
#[pyo3(signature = (t, s, eps))]
pub fn reaching_time(t: &Bound<'_, PyAny>, s: &Bound<'_, PyAny>, eps: f64) -> PyResult<f64> {
    m::reaching_time(&arr("t", t)?, &arr("s", s)?, eps).map_err(metric_err)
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
    let r = match m::disturbance_recovery(&t, &y, reference, t_dist, abs_band) {
        Ok(r) => r,
        Err(m::MetricError::NotReached(_)) => {
            // Never back in the band: the peak still exists, the recovery
            // time does not (NaN, as the run metrics report it).
            let mut r =
                m::disturbance_recovery(&t, &y, reference, t_dist, f64::MAX).map_err(metric_err)?;
            r.recovery_time = f64::NAN;
            r
        }
        Err(e) => return Err(metric_err(e)),
    };
    let d = PyDict::new(py);
    d.set_item("peak_deviation", r.peak_deviation)?;
    d.set_item("t_peak", r.t_peak)?;
    d.set_item("recovery_time", r.recovery_time)?;
    d.set_item("band_rpm", abs_band)?;
    Ok(d)
}

/// The result of a step-response identification.
#[pyclass(module = "smc._native", frozen, get_all)]
pub struct Identification {
    /// The FOPDT fit (krpm/V, s, s).
    pub fopdt: Fopdt,
    /// Its nominal model (Eq. 42).
    pub model: NominalModel,
    /// Time of the 28.3 % crossing, s.
    pub t28: f64,
    /// Time of the 63.2 % crossing, s.
    pub t63: f64,
    /// Final value used, rpm.
    pub y_final: f64,
}

#[pymethods]
impl Identification {
    fn __repr__(&self) -> String {
        format!(
            "Identification(k={:?}, td={:?}, t={:?}, t28={:?}, t63={:?}, y_final={:?})",
            self.fopdt.fopdt.k,
            self.fopdt.fopdt.td,
            self.fopdt.fopdt.t,
            self.t28,
            self.t63,
            self.y_final
        )
    }
}

/// Identifies an FOPDT (and its nominal model) from a measured open-loop
/// step response by Smith's two-point method: times `t` (s), speeds `y`
/// (rpm, at rest at `y[0]` when the step of `step` volts is applied at
/// `t[0]`).
#[pyfunction]
#[pyo3(signature = (t, y, step))]
pub fn identify_step(
    t: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    step: &Bound<'_, PyAny>,
) -> PyResult<Identification> {
    let (t, y) = (arr("t", t)?, arr("y", y)?);
    let step = float_arg("step", step)?;
    let id = core_identify(&t, &y, step).map_err(ident_err)?;
    Ok(Identification {
        fopdt: Fopdt { fopdt: id.fopdt },
        model: NominalModel::from_spec(motor_plant::ModelSpec::Coefficients {
            an: id.model.an,
            bn: id.model.bn,
            cn: id.model.cn,
        })?,
        t28: id.t28,
        t63: id.t63,
        y_final: id.y_final,
    })
}

/// The designed default parameters (`smc_core::Design::paper()`, model
/// units): every controller's `None` defaults come from here.
#[pyfunction]
pub fn paper_design(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = smc_core::Design::<f64>::paper();
    let out = PyDict::new(py);
    for (k, v) in [
        ("kp", d.spec.kp),
        ("ki", d.spec.ki),
        ("kd", d.spec.kd),
        ("dmax", d.spec.dmax),
        ("dt", d.spec.dt),
        ("u_max", d.spec.u_max),
        ("lambda", d.lambda),
        ("omega_s", d.omega_s),
        ("beta", d.beta),
        ("lambda1", d.lambda1),
        ("ks", d.ks),
        ("omega", d.omega),
        ("k", d.k),
        ("alpha", d.alpha),
        ("phi", d.phi),
        ("k1", d.k1),
        ("k2", d.k2),
    ] {
        out.set_item(k, v)?;
    }
    Ok(out)
}
