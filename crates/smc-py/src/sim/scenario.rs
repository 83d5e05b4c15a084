//! The scenario class, its errors and the uncertainty helpers of the Monte
//! Carlo.

use motor_plant::uncertainty::UncertaintySpec;
use motor_plant::{PlantSpec, Scenario as CoreScenario};
use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::convert::{json_err, sim_err, u32_arg, value_error};
use crate::data::{to_json, to_py};
use crate::dynamics::{Plant, plant_object};
use crate::family::py_methods;
use crate::signals::{
    Reference, Sensor, Uncertainty, disturbance_object, reference_object, uncertainty_object,
};

/// A closed-loop simulation, plain data: plant, uncertainty, disturbances,
/// sensor, reference (rpm), controller sample period `dt` (s), RK4
/// `substeps` per sample, `duration` (s), actuator limit (V; the default
/// `None` means the controller's own `u_max` is the only limit, so the
/// input limit follows the controller: a 24 V controller drives the plant
/// with up to 24 V; set it to model an actuator weaker than the
/// controller assumes, and compare `u` with `u_applied`) and whether `y'`
/// is measured. `Scenario()` is the paper's test: nominal model,
/// 0 -> 1000 rpm at t = 0, 10 kHz, 0.5 s, the controller's limit (12 V for
/// the defaults), ideal sensor. A sensor whose counter cannot follow the
/// scenario's speeds (twice the reference's peak) is refused: the count
/// would alias (`ValueError` naming `sensor.counter_bits`, or
/// `sensor.counter_modulus` when the sensor has one, with the
/// largest speed it follows).
#[pyclass(module = "smc._native", frozen)]
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The plain-data form.
    pub spec: CoreScenario,
}

py_methods! {
impl Scenario {
    get spec {
        /// Controller sample period, s.
        dt: f64,
        /// RK4 substeps per sample.
        substeps: u32,
        /// Simulated time, s.
        duration: f64,
        /// Actuator limit, V (`None`: the controller's own `u_max` only).
        actuator_limit: Option<f64>,
        /// Whether `y'` is given to the controller.
        measure_y_dot: bool,
    }
    #[new]
    #[pyo3(signature = (*, plant = None, uncertainty = None, disturbances = None, sensor = None, reference = None, dt = 1e-4, substeps = None, duration = 0.5, actuator_limit = None, measure_y_dot = true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        plant: Option<PyRef<'_, Plant>>,
        uncertainty: Option<PyRef<'_, Uncertainty>>,
        disturbances: Option<&Bound<'_, PyAny>>,
        sensor: Option<PyRef<'_, Sensor>>,
        reference: Option<PyRef<'_, Reference>>,
        dt: f64,
        substeps: Option<&Bound<'_, PyAny>>,
        duration: f64,
        actuator_limit: Option<f64>,
        measure_y_dot: bool,
    ) -> PyResult<Self> {
        let mut spec = CoreScenario::default();
        if let Some(p) = plant {
            spec.plant = p.spec;
        }
        if let Some(u) = uncertainty {
            spec.uncertainty = u.spec;
        }
        if let Some(ds) = disturbances {
            spec.disturbances = crate::signals::disturbance_sequence(ds, "disturbances", || {
                crate::convert::type_error("`disturbances` must be a sequence of disturbances")
            })?;
        }
        if let Some(s) = sensor {
            spec.sensor = s.spec;
        }
        if let Some(r) = reference {
            spec.reference = r.spec;
        }
        spec.dt = dt;
        spec.substeps = match substeps {
            Some(s) => u32_arg("substeps", s, 1)?,
            None => 1,
        };
        spec.duration = duration;
        spec.actuator_limit = actuator_limit;
        spec.measure_y_dot = measure_y_dot;
        spec.validate().map_err(|e| scenario_err(&spec, e))?;
        Ok(Self { spec })
    }
    /// Number of recorded samples, `round(duration / dt)`.
    #[getter]
    fn n_samples(&self) -> usize {
        self.spec.samples()
    }
    /// The plant.
    #[getter]
    fn plant(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        plant_object(py, self.spec.plant)
    }
    /// The reference.
    #[getter]
    fn reference(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        reference_object(py, self.spec.reference)
    }
    /// The uncertainty.
    #[getter]
    fn uncertainty(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        uncertainty_object(py, self.spec.uncertainty)
    }
    /// The sensor.
    #[getter]
    fn sensor(&self) -> Sensor {
        Sensor {
            spec: self.spec.sensor,
        }
    }
    /// The disturbance components.
    #[getter]
    fn disturbances(&self, py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
        self.spec
            .disturbances
            .iter()
            .map(|d| disturbance_object(py, *d))
            .collect()
    }
    /// The plain-data form, as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.spec)
    }
    /// The plain-data form, as JSON text.
    fn to_json(&self) -> PyResult<String> {
        to_json(&self.spec)
    }
    /// The scenario described by JSON text (missing fields take the
    /// defaults of `Scenario()`: a missing `actuator_limit` is `None`, the
    /// controller's own limit), validated.
    #[classmethod]
    fn from_json(_cls: &Bound<'_, PyType>, text: &str) -> PyResult<Self> {
        let mut value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| json_err("text", e))?;
        if let Some(obj) = value.as_object_mut() {
            obj.entry("actuator_limit")
                .or_insert(serde_json::Value::Null);
        }
        let spec: CoreScenario = serde_json::from_value(value).map_err(|e| json_err("text", e))?;
        spec.validate().map_err(|e| scenario_err(&spec, e))?;
        Ok(Self { spec })
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let f = slf.get_type().getattr("from_json")?;
        Ok((f, (to_json(&slf.get().spec)?,)))
    }
    fn __repr__(&self) -> PyResult<String> {
        Ok(format!("Scenario.from_json('{}')", to_json(&self.spec)?))
    }
}
}

/// The error of a scenario that does not validate: `sim_err`, with the
/// numbers of a counter that aliases at the scenario's speeds.
pub fn scenario_err(scenario: &CoreScenario, e: motor_plant::SimError) -> PyErr {
    use motor_plant::{ParamError, SimError};
    if let (
        SimError::Param(ParamError::Inconsistent {
            name: name @ ("sensor.counter_bits" | "sensor.counter_modulus"),
            ..
        }),
        Some(a),
    ) = (e, scenario.aliasing())
    {
        return value_error(format!(
            "invalid scenario: parameter `{name}`: {a} (the scenario's speeds \
             are {} times the reference's peak of {} rpm)",
            motor_plant::scenario::SPEED_MARGIN,
            scenario.reference.peak()
        ));
    }
    sim_err(e)
}

/// True when `scenario` can take uncertainty (a nominal plant).
pub fn is_nominal(scenario: &CoreScenario) -> bool {
    matches!(scenario.plant, PlantSpec::Nominal { .. })
}

/// `UncertaintySpec::Uniform` with the given bounds and seed.
pub fn uniform(da_max: f64, db_max: f64, dc_max: f64, seed: u64) -> UncertaintySpec {
    UncertaintySpec::Uniform {
        da_max,
        db_max,
        dc_max,
        seed,
    }
}
