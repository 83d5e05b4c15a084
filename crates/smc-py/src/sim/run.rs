//! The recorded run (its signals moved into numpy arrays, in the order of
//! motor-plant's signal table) and `simulate`.

use motor_plant::controllers::ControllerSetup;
use motor_plant::metrics as m;
use motor_plant::sim::{ColumnMut, SIGNALS, SignalKind};
use motor_plant::{Record, Run as CoreRun, Scenario as CoreScenario};
use numpy::{IntoPyArray, PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::metrics::{
    CHATTERING_NAMES, METRIC_NAMES, MetricOptions, chattering_of, check_chattering_options,
    metrics_of_signals,
};
use super::scenario::{Scenario, scenario_err};
use crate::controllers::{Controller, controller_object};
use crate::convert::{log_err, value_error};
use crate::data::to_json;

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
    /// Number of samples.
    len: usize,
    /// The recorded signals by name, in the order of [`SIGNAL_NAMES`]
    /// (time first): 1-D f64 arrays, `status` 1-D uint8, `states`
    /// `(samples x states)`, a view of the run's row-major buffer.
    arrays: Vec<(&'static str, Py<PyAny>)>,
    setup: ControllerSetup,
    scenario: CoreScenario,
}

/// Names of the recorded signals, time first, in the order `signals()`
/// returns them: motor-plant's signal table ([`SIGNALS`]).
pub const SIGNAL_NAMES: &[&str] = &Record::NAMES;

/// The unit of each signal, in the order of [`SIGNAL_NAMES`] (empty where
/// it is the plant's own: the disturbance, the states).
pub fn signal_units() -> Vec<&'static str> {
    SIGNALS.iter().map(|s| s.unit).collect()
}

/// Marks `arr` read-only (numpy's `setflags(write=False)`).
fn freeze<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    arr: Bound<'py, numpy::PyArray<T, D>>,
) -> PyResult<Py<PyAny>> {
    let kw = PyDict::new(arr.py());
    kw.set_item("write", false)?;
    arr.call_method("setflags", (), Some(&kw))?;
    Ok(arr.into_any().unbind())
}

/// The values of a numpy array of any shape, in logical (row-major) order.
fn values_of<T: numpy::Element + Copy>(arr: &Bound<'_, PyAny>) -> PyResult<Vec<T>> {
    let arr = arr
        .cast::<PyArrayDyn<T>>()
        .map_err(|e| value_error(e.to_string()))?
        .try_readonly()
        .map_err(|e| value_error(e.to_string()))?;
    Ok(arr.as_array().iter().copied().collect())
}

impl Run {
    /// Moves the buffers of `run` into numpy arrays (no copy).
    fn new(
        py: Python<'_>,
        mut run: CoreRun,
        setup: ControllerSetup,
        scenario: CoreScenario,
    ) -> PyResult<Self> {
        let (len, n_states, rec) = (run.len(), run.n_states, run.recorded);
        let mut arrays = Vec::with_capacity(SIGNALS.len());
        for signal in SIGNALS {
            let name = signal.name;
            if !(name == "t" || rec.has(name)) {
                continue;
            }
            let array = match (signal.kind, run.column_mut(name)) {
                (SignalKind::States, Some(ColumnMut::F64(buf))) => {
                    let flat = std::mem::take(buf).into_pyarray(py);
                    freeze(
                        flat.reshape([len, n_states])
                            .map_err(|e| value_error(format!("{name}: {e}")))?,
                    )?
                }
                (_, Some(ColumnMut::F64(buf))) => freeze(std::mem::take(buf).into_pyarray(py))?,
                (_, Some(ColumnMut::U8(buf))) => freeze(std::mem::take(buf).into_pyarray(py))?,
                (_, None) => continue,
            };
            arrays.push((name, array));
        }
        Ok(Self {
            meta: run,
            len,
            arrays,
            setup,
            scenario,
        })
    }

    /// The f64 signal `name`, read in place.
    fn array<'py>(&self, py: Python<'py>, name: &str) -> PyResult<PyReadonlyArray1<'py, f64>> {
        let (_, arr) = self
            .arrays
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| {
                value_error(format!(
                    "no signal `{name}`: the run was simulated with `record` without it \
                 (the metrics need t, r, y_true, u, u_applied and s)"
                ))
            })?;
        arr.bind(py)
            .cast::<PyArray1<f64>>()
            .map_err(|e| value_error(format!("signal `{name}`: {e}")))?
            .try_readonly()
            .map_err(|e| value_error(format!("signal `{name}`: {e}")))
    }

    /// A motor-plant run holding copies of the arrays; an error for a run
    /// that did not record every signal.
    fn to_core(&self, py: Python<'_>) -> PyResult<CoreRun> {
        if self.arrays.len() != SIGNALS.len() {
            return Err(value_error(
                "`record`: this run did not record every signal (simulate without `record`)",
            ));
        }
        let mut run = self.meta.clone();
        for (name, arr) in &self.arrays {
            let arr = arr.bind(py);
            match run.column_mut(name) {
                Some(ColumnMut::F64(buf)) => *buf = values_of(arr)?,
                Some(ColumnMut::U8(buf)) => *buf = values_of(arr)?,
                None => {}
            }
        }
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
        for (name, arr) in &self.arrays {
            d.set_item(*name, arr.bind(py))?;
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
    fn __len__(&self) -> usize {
        self.len
    }
    /// The metrics (see `METRIC_NAMES`, then `CHATTERING_NAMES`) as a dict
    /// of floats, computed by motor-plant's metrics: `band` is the settling
    /// band (fraction of the step, default 2 %), `window` the steady-state
    /// window (s, default the last 10 % of the run), `reaching_eps` the
    /// `|s|` threshold of the reaching time; the chattering metrics are
    /// taken over the last `chattering_window` of the run (fraction,
    /// default 0.4) with the spectral cutoff `cutoff_hz` (default 50 Hz,
    /// above the designed loop's 25 Hz reaching bandwidth); `detrend`
    /// (`"mean"`, default, or `"linear"`) is what the spectral metrics
    /// remove first (`smc.chattering_metrics`).
    #[pyo3(signature = (*, band = 0.02, window = None, reaching_eps = 0.01, chattering_window = 0.4, cutoff_hz = 50.0, detrend = "mean"))]
    #[allow(clippy::too_many_arguments)]
    fn metrics<'py>(
        &self,
        py: Python<'py>,
        band: f64,
        window: Option<f64>,
        reaching_eps: f64,
        chattering_window: f64,
        cutoff_hz: f64,
        detrend: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let opts = MetricOptions::new(band, window, reaching_eps)?;
        let detrend = crate::sim::metrics::detrend_arg(detrend)?;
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
                detrend,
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
