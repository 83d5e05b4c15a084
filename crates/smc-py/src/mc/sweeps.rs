//! Parameter sweeps: one run per point of a grid of controller
//! parameters.

use motor_plant::controllers::ControllerSetup;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

use super::Progress;
use super::pool::run_parallel;
use super::runs::{check_span_in, put_rows, run_one, span_of};
use crate::controllers::Controller;
use crate::convert::{finite, usize_arg, value_error};
use crate::sim::{MetricOptions, Scenario};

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
