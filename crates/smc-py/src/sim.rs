//! The scenario, the closed-loop simulation (GIL released) and the metrics
//! of a recorded run.

use motor_plant::controllers::ControllerSetup;
use motor_plant::metrics as m;
use motor_plant::uncertainty::UncertaintySpec;
use motor_plant::{PlantSpec, Record, Run as CoreRun, Scenario as CoreScenario};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};

use crate::controllers::{Controller, controller_object};
use crate::convert::{json_err, log_err, non_negative, positive, sim_err, u32_arg, value_error};
use crate::data::{to_json, to_py};
use crate::dynamics::{Plant, plant_object};
use crate::signals::{
    Disturbance, Reference, Sensor, Uncertainty, disturbance_object, reference_object,
    uncertainty_object,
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
/// would alias (`ValueError` naming `sensor.counter_bits`, with the
/// largest speed it follows).
#[pyclass(module = "smc._native", frozen)]
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The plain-data form.
    pub spec: CoreScenario,
}

#[pymethods]
impl Scenario {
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
            let mut v = Vec::new();
            for item in ds.try_iter().map_err(|_| {
                crate::convert::type_error("`disturbances` must be a sequence of disturbances")
            })? {
                let item = item?;
                let d = item.cast::<Disturbance>().map_err(|_| {
                    crate::convert::type_error(format!(
                        "`disturbances` must hold disturbances, not {}",
                        crate::convert::type_name(&item)
                    ))
                })?;
                v.push(d.get().spec);
            }
            spec.disturbances = v;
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
    /// Controller sample period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.spec.dt
    }
    /// RK4 substeps per sample.
    #[getter]
    fn substeps(&self) -> u32 {
        self.spec.substeps
    }
    /// Simulated time, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.spec.duration
    }
    /// Actuator limit, V (`None`: the controller's own `u_max` only).
    #[getter]
    fn actuator_limit(&self) -> Option<f64> {
        self.spec.actuator_limit
    }
    /// Whether `y'` is given to the controller.
    #[getter]
    fn measure_y_dot(&self) -> bool {
        self.spec.measure_y_dot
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
/// samples, a `cutoff_hz` at or above the Nyquist frequency.
#[pyfunction]
#[pyo3(signature = (t, u, s = None, *, window_fraction = 0.4, cutoff_hz = 50.0))]
pub fn chattering_metrics<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    u: &Bound<'py, PyAny>,
    s: Option<&Bound<'py, PyAny>>,
    window_fraction: f64,
    cutoff_hz: f64,
) -> PyResult<Bound<'py, PyDict>> {
    check_chattering_options("window_fraction", window_fraction, cutoff_hz)?;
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
    let m = m::ChatteringMetrics::compute(&t, &u, &s, window_fraction, cutoff_hz);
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

fn check_chattering_options(name: &str, fraction: f64, cutoff_hz: f64) -> PyResult<()> {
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

/// A recorded run. When the run finishes its signal buffers are moved, not
/// copied, into read-only numpy arrays (`signals()` hands out the same
/// arrays on every call, so a result costs no copy and no fresh memory);
/// the metrics read those arrays in place and `to_mcap` copies them back
/// into a motor-plant run.
#[pyclass(module = "smc._native", frozen)]
pub struct Run {
    /// The run's scalars (dt, substeps, state names, divergence); its
    /// buffers are empty, their contents live in the arrays below.
    meta: CoreRun,
    /// The 1-D f64 signals by name, in the order of [`SIGNAL_NAMES`] (time
    /// first).
    f64s: Vec<(&'static str, Py<PyArray1<f64>>)>,
    /// `None` when the run did not record it.
    status: Option<Py<PyArray1<u8>>>,
    /// `(samples x states)`, a view of the run's row-major buffer; `None`
    /// when the run did not record it.
    states: Option<Py<PyArray2<f64>>>,
    setup: ControllerSetup,
    scenario: CoreScenario,
}

/// Names of the recorded signals, time first, in the order `signals()`
/// returns them.
pub const SIGNAL_NAMES: [&str; 19] = [
    "t",
    "r",
    "r_dot",
    "r_ddot",
    "y_true",
    "y_dot_true",
    "y_meas",
    "y_dot_meas",
    "u",
    "u_applied",
    "u_eq",
    "u_sw",
    "s",
    "s_dot",
    "e",
    "e_dot",
    "status",
    "d",
    "states",
];

/// The buffer of 1-D f64 signal `name`: every name of [`SIGNAL_NAMES`]
/// but `status` and `states`, which are `None`.
fn signal_mut<'a>(run: &'a mut CoreRun, name: &str) -> Option<&'a mut Vec<f64>> {
    Some(match name {
        "t" => &mut run.t,
        "r" => &mut run.r,
        "r_dot" => &mut run.r_dot,
        "r_ddot" => &mut run.r_ddot,
        "y_true" => &mut run.y_true,
        "y_dot_true" => &mut run.y_dot_true,
        "y_meas" => &mut run.y_meas,
        "y_dot_meas" => &mut run.y_dot_meas,
        "u" => &mut run.u,
        "u_applied" => &mut run.u_applied,
        "u_eq" => &mut run.u_eq,
        "u_sw" => &mut run.u_sw,
        "s" => &mut run.s,
        "s_dot" => &mut run.s_dot,
        "e" => &mut run.e,
        "e_dot" => &mut run.e_dot,
        "d" => &mut run.d,
        _ => return None,
    })
}

/// Marks `arr` read-only (numpy's `setflags(write=False)`).
fn freeze<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    arr: Bound<'py, numpy::PyArray<T, D>>,
) -> PyResult<Py<numpy::PyArray<T, D>>> {
    let kw = PyDict::new(arr.py());
    kw.set_item("write", false)?;
    arr.call_method("setflags", (), Some(&kw))?;
    Ok(arr.unbind())
}

impl Run {
    /// Moves the buffers of `run` into numpy arrays (no copy).
    fn new(
        py: Python<'_>,
        mut run: CoreRun,
        setup: ControllerSetup,
        scenario: CoreScenario,
    ) -> PyResult<Self> {
        let n = run.len();
        let rec = run.recorded;
        let mut f64s = Vec::with_capacity(SIGNAL_NAMES.len());
        for name in SIGNAL_NAMES {
            if !(name == "t" || rec.has(name)) {
                continue;
            }
            if let Some(buf) = signal_mut(&mut run, name) {
                f64s.push((name, freeze(std::mem::take(buf).into_pyarray(py))?));
            }
        }
        let status = if rec.has("status") {
            Some(freeze(std::mem::take(&mut run.status).into_pyarray(py))?)
        } else {
            None
        };
        let states = if rec.has("states") {
            let flat = std::mem::take(&mut run.states).into_pyarray(py);
            Some(freeze(
                flat.reshape([n, run.n_states])
                    .map_err(|e| value_error(format!("states: {e}")))?,
            )?)
        } else {
            None
        };
        Ok(Self {
            meta: run,
            f64s,
            status,
            states,
            setup,
            scenario,
        })
    }

    /// The f64 signal `name`, read in place.
    fn array<'py>(&self, py: Python<'py>, name: &str) -> PyResult<PyReadonlyArray1<'py, f64>> {
        let (_, arr) = self.f64s.iter().find(|(n, _)| *n == name).ok_or_else(|| {
            value_error(format!(
                "no signal `{name}`: the run was simulated with `record` without it \
                 (the metrics need t, r, y_true, u, u_applied and s)"
            ))
        })?;
        arr.bind(py)
            .try_readonly()
            .map_err(|e| value_error(format!("signal `{name}`: {e}")))
    }

    /// A motor-plant run holding copies of the arrays; an error for a run
    /// that did not record every signal.
    fn to_core(&self, py: Python<'_>) -> PyResult<CoreRun> {
        let (Some(status), Some(states)) = (&self.status, &self.states) else {
            return Err(value_error(
                "`record`: this run did not record every signal (simulate without `record`)",
            ));
        };
        if self.f64s.len() != SIGNAL_NAMES.len() - 2 {
            return Err(value_error(
                "`record`: this run did not record every signal (simulate without `record`)",
            ));
        }
        let mut run = self.meta.clone();
        for (name, arr) in &self.f64s {
            if let Some(buf) = signal_mut(&mut run, name) {
                *buf = arr
                    .bind(py)
                    .to_vec()
                    .map_err(|e| value_error(e.to_string()))?;
            }
        }
        run.status = status
            .bind(py)
            .to_vec()
            .map_err(|e| value_error(e.to_string()))?;
        let states = states
            .bind(py)
            .try_readonly()
            .map_err(|e| value_error(e.to_string()))?;
        run.states = states.as_array().iter().copied().collect();
        Ok(run)
    }
}

#[pymethods]
impl Run {
    /// Every recorded signal as a dict of read-only numpy arrays, time `t`
    /// first (in the order of `SIGNAL_NAMES`; only those of `record` when
    /// the run was simulated with it); `status` is uint8 and `states` is
    /// 2-D (samples x states, plant units). Every call returns the same
    /// arrays (no copy); `.copy()` one to modify it.
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in SIGNAL_NAMES {
            match name {
                "status" => {
                    if let Some(a) = &self.status {
                        d.set_item(name, a.bind(py))?
                    }
                }
                "states" => {
                    if let Some(a) = &self.states {
                        d.set_item(name, a.bind(py))?
                    }
                }
                _ => {
                    if let Some((_, arr)) = self.f64s.iter().find(|(n, _)| *n == name) {
                        d.set_item(name, arr.bind(py))?
                    }
                }
            }
        }
        Ok(d)
    }
    /// Names of the plant states (with units).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.meta.state_names.clone()
    }
    /// Controller sample period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.meta.dt
    }
    /// Time (s) of the first sample whose speed left the physical range
    /// (|y| <= 1e7 rpm, or not finite), if the run diverged; the run stops
    /// there.
    #[getter]
    fn diverged_at(&self) -> Option<f64> {
        self.meta.diverged_at
    }
    /// The controller setup, as JSON text.
    #[getter]
    fn controller_json(&self) -> PyResult<String> {
        to_json(&self.setup)
    }
    /// The scenario, as JSON text.
    #[getter]
    fn scenario_json(&self) -> PyResult<String> {
        to_json(&self.scenario)
    }
    /// A fresh controller object of the run's setup.
    fn controller(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        controller_object(py, self.setup)
    }
    /// The scenario object.
    fn scenario(&self) -> Scenario {
        Scenario {
            spec: self.scenario.clone(),
        }
    }
    fn __len__(&self, py: Python<'_>) -> usize {
        self.f64s.first().map_or(0, |(_, t)| t.bind(py).len())
    }
    /// The metrics (see `METRIC_NAMES`, then `CHATTERING_NAMES`) as a dict
    /// of floats, computed by motor-plant's metrics: `band` is the settling
    /// band (fraction of the step, default 2 %), `window` the steady-state
    /// window (s, default the last 10 % of the run), `reaching_eps` the
    /// `|s|` threshold of the reaching time; the chattering metrics are
    /// taken over the last `chattering_window` of the run (fraction,
    /// default 0.4) with the spectral cutoff `cutoff_hz` (default 50 Hz,
    /// above the designed loop's 25 Hz reaching bandwidth).
    #[pyo3(signature = (*, band = 0.02, window = None, reaching_eps = 0.01, chattering_window = 0.4, cutoff_hz = 50.0))]
    fn metrics<'py>(
        &self,
        py: Python<'py>,
        band: f64,
        window: Option<f64>,
        reaching_eps: f64,
        chattering_window: f64,
        cutoff_hz: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let opts = MetricOptions::new(band, window, reaching_eps)?;
        check_chattering_options("chattering_window", chattering_window, cutoff_hz)?;
        let (t, r, y_true) = (
            self.array(py, "t")?,
            self.array(py, "r")?,
            self.array(py, "y_true")?,
        );
        let (u, u_applied, s) = (
            self.array(py, "u")?,
            self.array(py, "u_applied")?,
            self.array(py, "s")?,
        );
        fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
            a.as_slice().map_err(|e| value_error(e.to_string()))
        }
        let signals = m::StepResponse {
            t: slice(&t)?,
            r: slice(&r)?,
            y: slice(&y_true)?,
            u: slice(&u)?,
            u_applied: slice(&u_applied)?,
            s: slice(&s)?,
        };
        let values = metrics_of_signals(&signals, self.meta.diverged_at.is_some(), &opts);
        let d = PyDict::new(py);
        for (name, v) in METRIC_NAMES.iter().zip(values) {
            d.set_item(*name, v)?;
        }
        let diverged = self.meta.diverged_at.is_some();
        let chatter = if diverged {
            [f64::NAN; 5]
        } else {
            chattering_of(&m::ChatteringMetrics::compute(
                signals.t,
                signals.u,
                signals.s,
                chattering_window,
                cutoff_hz,
            ))
        };
        for (name, v) in CHATTERING_NAMES.iter().zip(chatter) {
            d.set_item(*name, v)?;
        }
        Ok(d)
    }
    /// Writes the run as an MCAP file with motor-plant's writer (topics
    /// `/reference`, `/controller`, `/plant`, `/disturbance`,
    /// `/measurement`; JSON messages, zstd chunks), atomically, with a
    /// metadata record `smc.run` holding the `controller` and `scenario`
    /// that produced it (their JSON, as `to_json` gives) and the
    /// `library` version. Returns the path written.
    fn to_mcap(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<String> {
        let run = self.to_core(py)?;
        let mut meta = std::collections::BTreeMap::new();
        meta.insert("controller".to_owned(), to_json(&self.setup)?);
        meta.insert("scenario".to_owned(), to_json(&self.scenario)?);
        meta.insert(
            "library".to_owned(),
            concat!("smc ", env!("CARGO_PKG_VERSION")).to_owned(),
        );
        let written = py
            .detach(|| motor_plant::mcap_log::write_run_with_metadata(&path, &run, &meta))
            .map_err(log_err)?;
        Ok(written.to_string_lossy().into_owned())
    }
}

/// Runs the closed loop in Rust with the GIL released: `controller`
/// (default `Prrl2Smc()`) is rebuilt from its setup (the object you pass is
/// not stepped) and `scenario` defaults to `Scenario()`. `record`, a list
/// of names of `SIGNAL_NAMES`, records only those signals (and `t`),
/// bit for bit as a full run records them: less memory and time per
/// sample; the metrics need `r`, `y_true`, `u`, `u_applied` and `s`, and
/// `to_mcap` every signal. Default: all. A run whose speed leaves the
/// physical range (|y| <= 1e7 rpm) stops there (`diverged_at`, NaN
/// metrics) and warns (`UserWarning`) with the likely cause.
#[pyfunction]
#[pyo3(signature = (controller = None, scenario = None, *, record = None))]
pub fn simulate(
    py: Python<'_>,
    controller: Option<PyRef<'_, Controller>>,
    scenario: Option<PyRef<'_, Scenario>>,
    record: Option<Vec<String>>,
) -> PyResult<Run> {
    let setup = controller.map(|c| c.setup).unwrap_or_default();
    let scenario = scenario.map(|s| s.spec.clone()).unwrap_or_default();
    let record = match record {
        None => Record::ALL,
        Some(names) => Record::from_names(&names).map_err(|_| {
            value_error(format!(
                "`record`: {names:?} names a signal that a run does not have; the signals are {}",
                SIGNAL_NAMES.join(", ")
            ))
        })?,
    };
    let run = run_setup(py, &setup, &scenario, record)?;
    if let Some(at) = run.diverged_at {
        crate::convert::user_warning(py, divergence_warning(&scenario, at))?;
    }
    Run::new(py, run, setup, scenario)
}

fn run_setup(
    py: Python<'_>,
    setup: &ControllerSetup,
    scenario: &CoreScenario,
    record: Record,
) -> PyResult<CoreRun> {
    let mut ctrl = setup.build().map_err(crate::convert::param_err)?;
    setup
        .check_sensor(&scenario.sensor)
        .map_err(crate::convert::param_err)?;
    let mut run = CoreRun::recording(record);
    py.detach(|| motor_plant::simulate_any_into(scenario, &mut ctrl, &mut run))
        .map_err(|e| scenario_err(scenario, e))?;
    Ok(run)
}

/// The error of a scenario that does not validate: `sim_err`, with the
/// numbers of a counter that aliases at the scenario's speeds.
pub fn scenario_err(scenario: &CoreScenario, e: motor_plant::SimError) -> PyErr {
    use motor_plant::{ParamError, SimError};
    if let (
        SimError::Param(ParamError::Inconsistent {
            name: "sensor.counter_bits",
            ..
        }),
        Some(a),
    ) = (e, scenario.aliasing())
    {
        return value_error(format!(
            "invalid scenario: parameter `sensor.counter_bits`: {a} (the scenario's speeds \
             are {} times the reference's peak of {} rpm)",
            motor_plant::scenario::SPEED_MARGIN,
            scenario.reference.peak()
        ));
    }
    sim_err(e)
}

/// The warning of a run that diverged ([`CoreRun::diverged_at`]), with
/// the likely cause: an RK4 substep beyond the stability limit for the
/// plant's fastest pole, else the closed loop itself.
fn divergence_warning(scenario: &CoreScenario, at: f64) -> String {
    use motor_plant::scenario::RK4_STABILITY_LIMIT;
    use motor_plant::sim::MAX_SPEED_RPM;
    let h = scenario.dt / f64::from(scenario.substeps);
    let head = format!(
        "simulate: the run diverged at t = {at} s: the true speed left the physical range \
         |y| <= {MAX_SPEED_RPM:e} rpm (or y' stopped being finite); the run stops there \
         (`diverged_at`) and its metrics are NaN"
    );
    match scenario.fastest_plant_rate() {
        Some(rate) if h * rate > RK4_STABILITY_LIMIT => {
            let substeps = (scenario.dt * rate / RK4_STABILITY_LIMIT).floor() + 1.0;
            format!(
                "{head}. Likely cause: the RK4 step dt / substeps = {h} s is beyond the \
                 stability limit of RK4 for this plant ({RK4_STABILITY_LIMIT:.3} / {rate:.4} \
                 1/s, the plant's fastest pole, = {:.3e} s), so the integration itself \
                 diverges: raise `substeps` to at least {substeps} or shorten `dt`",
                RK4_STABILITY_LIMIT / rate
            )
        }
        _ => format!(
            "{head}. Likely cause: the closed loop is unstable (the RK4 step is within its \
             stability limit for this plant): the controller's gains or its sample period \
             dt = {} s do not stabilise this plant (or the model the controller was designed \
             on is far from it){}",
            scenario.dt,
            if scenario.disturbances.is_empty() {
                ""
            } else {
                ", or a disturbance drives the plant beyond what the actuator holds"
            }
        ),
    }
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
