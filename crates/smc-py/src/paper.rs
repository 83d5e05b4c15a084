//! The paper's scenarios and controllers (`motor_plant::paper`) as JSON, so
//! that `smc.paper` runs exactly what the Rust crate defines.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Every case of the paper at `horizon` times its durations: a list of
/// dicts with `id`, `title`, `plant` (`"nominal"`, `"drive"` or
/// `"drive_observer"`), `scenario` (JSON of `smc.Scenario`), `step`
/// (`(initial, final)` rpm), `disturbance_at` (s or `None`) and `observer`
/// (JSON of the encoder observer the case's controllers run with, or
/// `None`).
#[pyfunction]
#[pyo3(signature = (horizon = 1.0))]
pub fn paper_cases(py: Python<'_>, horizon: f64) -> PyResult<Vec<Bound<'_, PyDict>>> {
    if !horizon.is_finite() || horizon <= 0.0 {
        return Err(PyValueError::new_err(format!(
            "`horizon` must be positive and finite, got {horizon}"
        )));
    }
    let mut out = Vec::new();
    for case in motor_plant::paper::cases(horizon) {
        let d = PyDict::new(py);
        d.set_item("id", case.id)?;
        d.set_item("title", case.title)?;
        d.set_item("plant", case.plant.id())?;
        let json = serde_json::to_string(&case.scenario)
            .map_err(|e| PyValueError::new_err(format!("scenario: {e}")))?;
        d.set_item("scenario", json)?;
        d.set_item("step", case.step)?;
        d.set_item("disturbance_at", case.disturbance_at)?;
        let observer = case
            .observer
            .map(|o| serde_json::to_string(&o))
            .transpose()
            .map_err(|e| PyValueError::new_err(format!("observer: {e}")))?;
        d.set_item("observer", observer)?;
        out.push(d);
    }
    Ok(out)
}

/// The controllers of the comparison: `(id, label, setup JSON)` in table
/// order; `smc.Controller.from_json(setup)` builds each.
#[pyfunction]
pub fn paper_controllers() -> PyResult<Vec<(String, String, String)>> {
    motor_plant::paper::controllers()
        .into_iter()
        .map(|(id, setup)| {
            let json = serde_json::to_string(&setup)
                .map_err(|e| PyValueError::new_err(format!("controller: {e}")))?;
            Ok((id.to_owned(), setup.controller.label().to_owned(), json))
        })
        .collect()
}
