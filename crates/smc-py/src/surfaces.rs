//! The sliding surfaces as value classes: the linear surface of the
//! first-order SMC and the PID surface of the 2-SMC, stepped from Python.

use pyo3::prelude::*;
use smc_core::surface::{LinearSurface as CoreLinear, PidSurface as CorePid, PidSurfaceState};
use smc_core::surface::{SlidingSurface, Windup};

use crate::convert::param_err;

/// The linear surface of the first-order SMC and super-twisting,
/// `s = e' + lc e` (Eq. 6 as corrected by docs/PAPER.md, E1): `lc > 0` in 1/s,
/// `dt > 0` the sample period in s (for the difference `s'`).
#[pyclass(module = "smc._native", frozen)]
pub struct LinearSurface {
    surface: CoreLinear<f64>,
}

#[pymethods]
impl LinearSurface {
    #[new]
    #[pyo3(signature = (lc = None, dt = 1e-4))]
    fn new(lc: Option<f64>, dt: f64) -> PyResult<Self> {
        let lc = lc.unwrap_or_else(smc_core::spec::defaults::lc);
        Ok(Self {
            surface: CoreLinear::new(lc, dt).map_err(param_err)?,
        })
    }
    /// The slope `lc`, 1/s.
    #[getter]
    fn lc(&self) -> f64 {
        self.surface.lc()
    }
    /// `s = e' + lc e` for error `e` (krpm) and `e'` (krpm/s), floats or
    /// arrays of one shape.
    fn s<'py>(
        &self,
        py: Python<'py>,
        e: &Bound<'py, PyAny>,
        e_dot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let lc = self.surface.lc();
        let np = py.import("numpy")?;
        let e_arr = np.call_method1("asarray", (e, "float64"))?;
        let e_dot_arr = np.call_method1("asarray", (e_dot, "float64"))?;
        let e_shape = e_arr.getattr("shape")?;
        if !e_shape.eq(e_dot_arr.getattr("shape")?)? {
            return Err(crate::convert::value_error(
                "`e` and `e_dot` must have the same shape",
            ));
        }
        let out = e_dot_arr.add(e_arr.mul(lc)?)?;
        if e.is_instance_of::<pyo3::types::PyFloat>() || e.is_instance_of::<pyo3::types::PyInt>() {
            return Ok(pyo3::types::PyFloat::new(py, out.extract::<f64>()?).into_any());
        }
        Ok(out)
    }
    fn __repr__(&self) -> String {
        format!("LinearSurface(lc={:?})", self.surface.lc())
    }
}

/// The PID surface of the 2-SMC, `s' + beta s = kp e + ki int(e) + kd e'`
/// (Eq. 10), as a filter stepped once per sample (docs/PAPER.md): `kp, ki >= 0`,
/// `kd > 0`, `beta > 0` (1/s), `dt > 0` (s). Errors are in krpm (model
/// units). Defaults: the paper's `kp, ki, kd = 40, 2, 0.5` and the designed
/// `beta = 160`.
#[pyclass(module = "smc._native")]
pub struct PidSurface {
    surface: CorePid<f64>,
    state: PidSurfaceState<f64>,
    started: bool,
}

#[pymethods]
impl PidSurface {
    #[new]
    #[pyo3(signature = (*, kp = None, ki = None, kd = None, beta = None, dt = 1e-4))]
    fn new(
        kp: Option<f64>,
        ki: Option<f64>,
        kd: Option<f64>,
        beta: Option<f64>,
        dt: f64,
    ) -> PyResult<Self> {
        let d = smc_core::Design::<f64>::paper();
        let surface = CorePid::new(
            kp.unwrap_or(d.spec.kp),
            ki.unwrap_or(d.spec.ki),
            kd.unwrap_or(d.spec.kd),
            beta.unwrap_or(d.beta),
            dt,
        )
        .map_err(param_err)?;
        Ok(Self {
            surface,
            state: PidSurfaceState::default(),
            started: false,
        })
    }
    /// One sample: returns `(s, s')` at this sample for error `e` (krpm) and
    /// `e'` (krpm/s), then advances the filter. The first sample (after
    /// construction or `reset`) is a bumpless start (`s' = 0`) unless
    /// `bumpless=False`.
    #[pyo3(signature = (e, e_dot, bumpless = true))]
    fn step(&mut self, e: f64, e_dot: f64, bumpless: bool) -> PyResult<(f64, f64)> {
        crate::convert::finite("e", e)?;
        crate::convert::finite("e_dot", e_dot)?;
        if !self.started {
            if bumpless {
                self.surface.start(&mut self.state, e, e_dot);
            }
            self.started = true;
        }
        let out = self.surface.evaluate(&self.state, e, e_dot);
        self.surface
            .advance(&mut self.state, e, e_dot, Windup::FREE);
        Ok(out)
    }
    /// Back to the freshly built state.
    fn reset(&mut self) {
        self.state = PidSurfaceState::default();
        self.started = false;
    }
    /// The state `(z, s)`: error integral (krpm s) and `s`.
    #[getter]
    fn state(&self) -> (f64, f64) {
        (self.state.z, self.state.s)
    }
    /// `beta`, 1/s.
    #[getter]
    fn beta(&self) -> f64 {
        self.surface.beta()
    }
    fn __repr__(&self) -> String {
        format!(
            "PidSurface(kp={:?}, ki={:?}, kd={:?}, beta={:?})",
            self.surface.kp(),
            self.surface.ki(),
            self.surface.kd(),
            self.surface.beta()
        )
    }
}
