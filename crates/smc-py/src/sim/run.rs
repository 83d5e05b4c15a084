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
use crate::family::py_methods;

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
    /// The controller that produced the run (`None` for a run built from
    /// arrays without one).
    setup: Option<ControllerSetup>,
    /// The scenario that produced the run (`None` for a run built from
    /// arrays without one).
    scenario: Option<CoreScenario>,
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
        setup: Option<ControllerSetup>,
        scenario: Option<CoreScenario>,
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

/// The signals of [`Run::from_arrays`] by name, in the order of
/// [`SIGNALS`] (the states apart).
type Given<'a, 'py> = [(&'static str, Option<&'a Bound<'py, PyAny>>); 18];

/// A motor-plant run holding the given signals (every signal of the table:
/// those not given filled as [`Run::from_arrays`] documents), validated;
/// errors name the parameter.
fn core_run_of(
    given: &Given<'_, '_>,
    states: Option<&Bound<'_, PyAny>>,
    state_names: Option<Vec<String>>,
    scenario: Option<&CoreScenario>,
) -> PyResult<CoreRun> {
    use numpy::{AllowTypeChange, PyArrayLikeDyn};
    let t = crate::convert::vec_arg("t", given[0].1.expect("t is required"), 1)?;
    let n = t.len();
    if let Some(k) = t.iter().position(|x| !x.is_finite()) {
        return Err(value_error(format!(
            "`t` must be finite: t[{k}] = {:?}",
            t[k]
        )));
    }
    if let Some(k) = t.windows(2).position(|w| w[1] <= w[0]) {
        return Err(value_error(format!(
            "`t` must be strictly increasing: t[{}] = {:?} follows t[{k}] = {:?}",
            k + 1,
            t[k + 1],
            t[k]
        )));
    }
    let mut run = CoreRun {
        t,
        ..CoreRun::default()
    };
    for &(name, obj) in &given[1..] {
        let values = match obj {
            Some(obj) => {
                let v = crate::convert::vec_arg(name, obj, 0)?;
                if v.len() != n {
                    return Err(value_error(format!(
                        "`{name}` has {} samples, `t` has {n}: every signal needs one per sample",
                        v.len()
                    )));
                }
                v
            }
            None => {
                // the controller's error, in its units (krpm): (r - y) / 1000
                let diff = |a: &[f64], b: &[f64]| -> Vec<f64> {
                    a.iter()
                        .zip(b)
                        .map(|(a, b)| (a - b) / smc_core::RPM_PER_UNIT)
                        .collect()
                };
                match name {
                    "y_meas" => run.y_true.clone(),
                    "y_dot_meas" => run.y_dot_true.clone(),
                    "u_applied" => run.u.clone(),
                    "e" => diff(&run.r, &run.y_meas),
                    "e_dot" => diff(&run.r_dot, &run.y_dot_meas),
                    "status" => vec![0.0; n],
                    _ => vec![f64::NAN; n],
                }
            }
        };
        match run.column_mut(name) {
            Some(ColumnMut::F64(buf)) => *buf = values,
            Some(ColumnMut::U8(buf)) => {
                *buf = values
                    .iter()
                    .enumerate()
                    .map(|(k, &x)| {
                        if x.fract() == 0.0 && (0.0..=255.0).contains(&x) {
                            Ok(x as u8)
                        } else {
                            Err(value_error(format!(
                                "`{name}` must hold integers in [0, 255] (the controller's \
                                 status bits): {name}[{k}] = {x:?}"
                            )))
                        }
                    })
                    .collect::<PyResult<_>>()?;
            }
            None => unreachable!("a name of the signal table"),
        }
    }
    let (flat, n_states) = match states {
        None => (Vec::new(), 0),
        Some(obj) => {
            let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|_| {
                crate::convert::type_error(format!(
                    "`states` must be a 2-D array of numbers (samples x states), not {}",
                    crate::convert::type_name(obj)
                ))
            })?;
            let view = arr.as_array();
            let (rows, cols) = match *view.shape() {
                [rows] => (rows, 1),
                [rows, cols] => (rows, cols),
                _ => {
                    return Err(value_error(format!(
                        "`states` must be 2-D (samples x states), got {} dimensions",
                        view.ndim()
                    )));
                }
            };
            if rows != n {
                return Err(value_error(format!(
                    "`states` has {rows} rows, `t` has {n} samples: one row per sample"
                )));
            }
            (view.iter().copied().collect(), cols)
        }
    };
    run.states = flat;
    run.n_states = n_states;
    run.state_names = match state_names {
        Some(names) if names.len() == n_states => names,
        Some(names) => {
            return Err(value_error(format!(
                "`state_names` has {} names for {n_states} columns of `states`",
                names.len()
            )));
        }
        None => match scenario.map(|sc| plant_state_names(&sc.plant)) {
            Some(names) if names.len() == n_states => {
                names.iter().map(|s| (*s).to_owned()).collect()
            }
            _ => (0..n_states).map(|j| format!("x{j}")).collect(),
        },
    };
    Ok(run)
}

/// The state names of a scenario's plant.
fn plant_state_names(plant: &motor_plant::PlantSpec) -> &'static [&'static str] {
    use motor_plant::PlantSpec;
    use motor_plant::plant::{DrivePlant, FopdtPlant, NominalPlant, Plant};
    match plant {
        PlantSpec::Nominal { .. } => &<NominalPlant as Plant<2>>::STATE_NAMES,
        PlantSpec::Fopdt { .. } => &<FopdtPlant as Plant<1>>::STATE_NAMES,
        PlantSpec::Drive { .. } => &<DrivePlant as Plant<5>>::STATE_NAMES,
    }
}

py_methods! {
impl Run {
    get meta {
        /// Controller sample period, s.
        dt: f64,
        /// Time (s) of the first sample whose speed left the physical range
        /// (|y| <= 1e7 rpm, or not finite), if the run diverged; the run stops
        /// there.
        diverged_at: Option<f64>,
    }
    /// A run built from arrays (a bench log, a loop of one's own), with
    /// everything a simulated run has: its signals, the metrics and the
    /// MCAP log are motor-plant's, the same code as a simulation's.
    ///
    /// `t` (s, finite, strictly increasing, at least one sample), `r`
    /// (rpm), `y_true` (rpm) and `u` (V) are required; every other signal
    /// of `SIGNAL_NAMES` may be given by its name (1-D, one value per
    /// sample, units of the signal table). Those not given are filled:
    /// `y_meas = y_true`, `y_dot_meas = y_dot_true`, `u_applied = u`,
    /// `e = (r - y_meas) / 1000` and `e_dot = (r_dot - y_dot_meas) / 1000`
    /// (krpm, krpm/s, as the controllers define them), `status` 0, and NaN
    /// for the rest (`r_dot`, `r_ddot`, `y_dot_true`, `u_eq`, `u_sw`, `s`,
    /// `s_dot`, `d`), so a metric that reads an absent signal (the reaching
    /// time and `rms_s` read `s`) is NaN. `status` holds integers in
    /// [0, 255]. `states` (samples x states, plant units; 1-D for one
    /// state) defaults to no column, `state_names` to the names of the
    /// `scenario`'s plant when their number matches, else `x0`, `x1`, ...
    /// `dt` (s) defaults to the `scenario`'s, else the mean spacing of `t`
    /// (NaN for one sample). `controller` and `scenario` say what produced
    /// the run, when known (the MCAP log's metadata holds them).
    ///
    /// `ValueError` naming the parameter: a signal whose length differs
    /// from `t`'s, a `t` not finite or not strictly increasing, an array
    /// of more dimensions than its signal has, a `status` value that is
    /// not a bit set, a `dt` not positive; `TypeError` naming it for what
    /// is not an array of numbers.
    #[classmethod]
    #[pyo3(signature = (t, r, y_true, u, *, r_dot = None, r_ddot = None, y_dot_true = None, y_meas = None, y_dot_meas = None, u_applied = None, u_eq = None, u_sw = None, s = None, s_dot = None, e = None, e_dot = None, status = None, d = None, states = None, state_names = None, dt = None, controller = None, scenario = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays<'py>(
        _cls: &Bound<'py, pyo3::types::PyType>,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        r: &Bound<'py, PyAny>,
        y_true: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        r_dot: Option<&Bound<'py, PyAny>>,
        r_ddot: Option<&Bound<'py, PyAny>>,
        y_dot_true: Option<&Bound<'py, PyAny>>,
        y_meas: Option<&Bound<'py, PyAny>>,
        y_dot_meas: Option<&Bound<'py, PyAny>>,
        u_applied: Option<&Bound<'py, PyAny>>,
        u_eq: Option<&Bound<'py, PyAny>>,
        u_sw: Option<&Bound<'py, PyAny>>,
        s: Option<&Bound<'py, PyAny>>,
        s_dot: Option<&Bound<'py, PyAny>>,
        e: Option<&Bound<'py, PyAny>>,
        e_dot: Option<&Bound<'py, PyAny>>,
        status: Option<&Bound<'py, PyAny>>,
        d: Option<&Bound<'py, PyAny>>,
        states: Option<&Bound<'py, PyAny>>,
        state_names: Option<Vec<String>>,
        dt: Option<f64>,
        controller: Option<PyRef<'py, Controller>>,
        scenario: Option<PyRef<'py, Scenario>>,
    ) -> PyResult<Self> {
        let given: Given<'_, 'py> = [
            ("t", Some(t)),
            ("r", Some(r)),
            ("r_dot", r_dot),
            ("r_ddot", r_ddot),
            ("y_true", Some(y_true)),
            ("y_dot_true", y_dot_true),
            ("y_meas", y_meas),
            ("y_dot_meas", y_dot_meas),
            ("u", Some(u)),
            ("u_applied", u_applied),
            ("u_eq", u_eq),
            ("u_sw", u_sw),
            ("s", s),
            ("s_dot", s_dot),
            ("e", e),
            ("e_dot", e_dot),
            ("status", status),
            ("d", d),
        ];
        debug_assert!(
            given
                .iter()
                .map(|g| g.0)
                .eq(SIGNAL_NAMES[..given.len()].iter().copied())
        );
        let setup = controller.map(|c| c.data()).transpose()?;
        let scenario = scenario.map(|s| s.spec.clone());
        let dt = dt.map(|v| crate::convert::positive("dt", v)).transpose()?;
        let mut run = core_run_of(&given, states, state_names, scenario.as_ref())?;
        let n = run.len();
        run.dt = dt.or(scenario.as_ref().map(|s| s.dt)).unwrap_or(if n > 1 {
            (run.t[n - 1] - run.t[0]) / (n - 1) as f64
        } else {
            f64::NAN
        });
        run.substeps = scenario.as_ref().map_or(1, |s| s.substeps);
        run.measure_y_dot = scenario
            .as_ref()
            .map_or(y_dot_meas.is_some() || y_dot_true.is_some(), |s| {
                s.measure_y_dot
            });
        Run::new(py, run, setup, scenario)
    }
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
    /// The controller setup, as JSON text (`None` for a run built from
    /// arrays without `controller`).
    #[getter]
    fn controller_json(&self) -> PyResult<Option<String>> {
        self.setup.as_ref().map(to_json).transpose()
    }
    /// The scenario, as JSON text (`None` for a run built from arrays
    /// without `scenario`).
    #[getter]
    fn scenario_json(&self) -> PyResult<Option<String>> {
        self.scenario.as_ref().map(to_json).transpose()
    }
    /// A fresh controller object of the run's setup (`None` for a run
    /// built from arrays without `controller`).
    fn controller(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.setup.map(|s| controller_object(py, s)).transpose()
    }
    /// The scenario object (`None` for a run built from arrays without
    /// `scenario`).
    fn scenario(&self) -> Option<Scenario> {
        self.scenario.clone().map(|spec| Scenario { spec })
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
    /// `library` version (a run built from arrays has the entries it was
    /// given). Returns the path written.
    fn to_mcap(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<String> {
        let run = self.to_core(py)?;
        let mut meta = std::collections::BTreeMap::new();
        if let Some(setup) = &self.setup {
            meta.insert("controller".to_owned(), to_json(setup)?);
        }
        if let Some(scenario) = &self.scenario {
            meta.insert("scenario".to_owned(), to_json(scenario)?);
        }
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
    let scenario = scenario.map(|s| s.spec.clone()).unwrap_or_default();
    if let Some(c) = controller.as_ref().and_then(|c| c.callable()) {
        return simulate_callable(py, c.clone(), &scenario, record_of(record)?);
    }
    let setup = controller
        .map(|c| c.data())
        .transpose()?
        .unwrap_or_default();
    let run = run_setup(py, &setup, &scenario, record_of(record)?)?;
    if let Some(at) = run.diverged_at {
        crate::convert::user_warning(py, divergence_warning(&scenario, at))?;
    }
    Run::new(py, run, Some(setup), Some(scenario))
}

/// The `record` argument.
fn record_of(record: Option<Vec<String>>) -> PyResult<Record> {
    Ok(match record {
        None => Record::ALL,
        Some(names) => Record::from_names(&names).map_err(|_| {
            value_error(format!(
                "`record`: {names:?} names a signal that a run does not have; the signals are {}",
                SIGNAL_NAMES.join(", ")
            ))
        })?,
    })
}

/// `simulate` of a controller whose reaching law is a Python callable:
/// the same loop, with the interpreter kept for the run (the law calls
/// back into it); the first exception the law raised is raised here. The
/// result has no plain-data controller (`controller()` refuses, and its
/// MCAP log names none).
fn simulate_callable(
    py: Python<'_>,
    mut ctrl: crate::callable::CallableController,
    scenario: &CoreScenario,
    record: Record,
) -> PyResult<Run> {
    let mut run = CoreRun::recording(record);
    let r = motor_plant::simulate_into(scenario, &mut ctrl, &mut run);
    if let Some(e) = ctrl.take_error() {
        return Err(e);
    }
    r.map_err(|e| scenario_err(scenario, e))?;
    if let Some(at) = run.diverged_at {
        crate::convert::user_warning(py, divergence_warning(scenario, at))?;
    }
    Run::new(py, run, None, Some(scenario.clone()))
}

fn run_setup(
    py: Python<'_>,
    setup: &ControllerSetup,
    scenario: &CoreScenario,
    record: Record,
) -> PyResult<CoreRun> {
    let mut ctrl = setup.build_any().map_err(crate::convert::param_err)?;
    setup
        .check_sensor(&scenario.sensor)
        .map_err(crate::convert::param_err)?;
    let mut run = CoreRun::recording(record);
    py.detach(|| motor_plant::simulate_built_into(scenario, &mut ctrl, &mut run))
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
