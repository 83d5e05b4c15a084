//! Parameter sweeps: one run per point of a grid of controller
//! parameters.

use motor_plant::controllers::ControllerSetup;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::params::{check_names, coefficients_for, set_param};
use super::runs::{check_span_in, dt_differs};
use crate::controllers::Controller;
use crate::convert::{finite, value_error};
use crate::sim::Scenario;

batch_pyfunction! {
    /// Parameter sweep: one run of `scenario` per row of `values` (shape
    /// `(n_points, len(names))`), with the controller's parameters `names` set
    /// to the row. A name is plain, a numeric field of the controller
    /// (`"k"`, `"alpha"`, `"lambda1"`), `"u_max"` or a field of its surface
    /// (`"beta"`, `"kp"`), or dotted, a path into the controller's JSON
    /// (`to_json()`): `"reaching.k2"`, `"switching.omega"`, `"surface.kd"`,
    /// and from the setup's root `"estimator.tau"`, `"observer.<field>"`,
    /// `"model.an"`. Only numbers are sweepable (not a kind, a
    /// discretisation, a boolean), nor `dt`; an unknown name raises
    /// `ValueError` listing the valid ones. Every point is validated before
    /// any runs. Returns a dict of metric arrays, the chattering columns
    /// (`MC_CHATTERING_NAMES`), `ok`, `diverged`, `failed_saturated`, `sensor_fault` (as for
    /// `montecarlo`).
    pub fn sweep<'py>(
        py;
        controller: PyRef<'py, Controller>,
        scenario: PyRef<'py, Scenario>,
        names: Vec<String>,
        values: &Bound<'py, PyAny>;
        *;
        batch(batch, progress),
    ) -> PyResult<Bound<'py, PyDict>> {
        let batch = batch()?;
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
        let setup = controller.data()?;
        let mut base = serde_json::to_value(setup)
            .map_err(|e| value_error(format!("cannot encode the controller: {e}")))?;
        coefficients_for(&mut base, &names).map_err(value_error)?;
        let scenario = scenario.spec.clone();
        check_span_in(&batch.span, &scenario)?;
        setup
            .check_sensor(&scenario.sensor)
            .map_err(crate::convert::param_err)?;
        if dt_differs(&setup, &scenario) {
            return Err(value_error(
                "parameter `dt`: the controller's dt differs from the scenario's",
            ));
        }
        check_names(&base, &names).map_err(|e| value_error(format!("`names`: {e}")))?;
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
                .build_any()
                .map_err(|e| value_error(format!("`values[{i}]`: {e}")))?;
            setups.push(setup);
        }
        batch.run_setups(py, &setups, &scenario, "values", progress.as_deref())
    }
}

batch_pyfunction! {
    /// One run of `scenario` per controller of `controllers` (a sequence of
    /// controllers, built by the caller, e.g. by a factory per point of a
    /// grid), with the results of `sweep` (the metric arrays, the chattering
    /// columns, `ok`, `diverged`, `failed_saturated`, `sensor_fault`), in the order of
    /// `controllers`. Every controller is checked against the scenario (its
    /// `dt`, its sensor) before any run; an error names its index. With
    /// `check_only`, nothing runs: the columns of zero runs.
    pub fn sweep_controllers<'py>(
        py;
        controllers: &Bound<'py, PyAny>,
        scenario: PyRef<'py, Scenario>;
        *;
        batch(batch, progress),
        check_only: bool = false,
    ) -> PyResult<Bound<'py, PyDict>> {
        let batch = batch()?;
        let scenario = scenario.spec.clone();
        check_span_in(&batch.span, &scenario)?;
        let items = controllers.try_iter().map_err(|_| {
            crate::convert::type_error("`controllers` must be a sequence of controllers")
        })?;
        let mut setups: Vec<ControllerSetup> = Vec::new();
        for (i, item) in items.enumerate() {
            let item = item?;
            let c = item.cast::<Controller>().map_err(|_| {
                crate::convert::type_error(format!(
                    "`controllers[{i}]` must be a controller, not {}",
                    item.get_type()
                        .name()
                        .map_or_else(|_| "?".to_owned(), |n| n.to_string())
                ))
            })?;
            let setup = c.borrow().data()?;
            setup
                .check_sensor(&scenario.sensor)
                .map_err(|e| value_error(format!("`controllers[{i}]`: {e}")))?;
            if dt_differs(&setup, &scenario) {
                return Err(value_error(format!(
                    "`controllers[{i}]`: its dt ({}) differs from the scenario's ({})",
                    setup.dt, scenario.dt
                )));
            }
            setup
                .build_any()
                .map_err(|e| value_error(format!("`controllers[{i}]`: {e}")))?;
            setups.push(setup);
        }
        if check_only {
            setups.clear();
        }
        batch.run_setups(py, &setups, &scenario, "controllers", progress.as_deref())
    }
}
