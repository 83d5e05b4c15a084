//! References, disturbances, the sensor and the parameter uncertainty: the
//! plain-data parts of a scenario.

use motor_plant::disturbance::{Disturbance as Dist, DisturbanceSpec};
use motor_plant::reference::{ReferenceSpec, SmoothShape};
use motor_plant::sensor::SensorSpec;
use motor_plant::uncertainty::UncertaintySpec;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::convert::{json_err, param_err, u32_arg, u64_arg, value_error, vec_arg};
use crate::data::{repr_of, to_json, to_py};

/// Implements `to_dict`, `to_json`, `from_json`, `__reduce__` and
/// `__repr__` for a base class holding `spec`, whose concrete subclass
/// objects `$object` makes.
macro_rules! plain_data_base {
    ($base:ty, $spec:ty, $object:path, $name:expr, { $($extra:tt)* }) => {
        #[pymethods]
        impl $base {
            $($extra)*
            /// The plain-data form, as a dict.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                to_py(py, &self.spec)
            }
            /// The plain-data form, as JSON text.
            fn to_json(&self) -> PyResult<String> {
                to_json(&self.spec)
            }
            /// The object described by JSON text (as `to_json` gives).
            #[classmethod]
            fn from_json(
                _cls: &Bound<'_, PyType>,
                py: Python<'_>,
                text: &str,
            ) -> PyResult<Py<PyAny>> {
                let spec: $spec = serde_json::from_str(text).map_err(|e| json_err("text", e))?;
                $object(py, spec)
            }
            fn __reduce__<'py>(
                slf: &Bound<'py, Self>,
            ) -> PyResult<(Bound<'py, PyAny>, (String,))> {
                let f = slf.py().get_type::<$base>().getattr("from_json")?;
                Ok((f, (to_json(&slf.get().spec)?,)))
            }
            fn __repr__(&self) -> String {
                repr_of($name(&self.spec), &self.spec)
            }
        }
    };
}

// ---------------------------------------------------------------------------
// References

/// Base class of the speed references (rpm). `eval(t)` gives
/// `(r, r', r'')` in rpm, rpm/s, rpm/s^2 for a float or an array of times
/// (s).
#[pyclass(module = "smc._native", subclass, frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// The plain-data form.
    pub spec: ReferenceSpec,
}

impl Reference {
    fn build(spec: ReferenceSpec) -> PyResult<Self> {
        spec.validate().map_err(param_err)?;
        Ok(Self { spec })
    }
}

fn reference_name(spec: &ReferenceSpec) -> &'static str {
    match spec {
        ReferenceSpec::Constant { .. } => "ConstantReference",
        ReferenceSpec::Step { .. } => "StepReference",
        ReferenceSpec::Square { .. } => "SquareReference",
        ReferenceSpec::Ramp { .. } => "RampReference",
        ReferenceSpec::SmoothStep { .. } => "SmoothStepReference",
    }
}

/// A Python object of the concrete class of `spec`.
pub fn reference_object(py: Python<'_>, spec: ReferenceSpec) -> PyResult<Py<PyAny>> {
    let base = PyClassInitializer::from(Reference::build(spec)?);
    Ok(match spec {
        ReferenceSpec::Constant { .. } => {
            Py::new(py, base.add_subclass(ConstantReference))?.into_any()
        }
        ReferenceSpec::Step { .. } => Py::new(py, base.add_subclass(StepReference))?.into_any(),
        ReferenceSpec::Square { .. } => Py::new(py, base.add_subclass(SquareReference))?.into_any(),
        ReferenceSpec::Ramp { .. } => Py::new(py, base.add_subclass(RampReference))?.into_any(),
        ReferenceSpec::SmoothStep { .. } => {
            Py::new(py, base.add_subclass(SmoothStepReference))?.into_any()
        }
    })
}

plain_data_base!(
    Reference,
    ReferenceSpec,
    reference_object,
    reference_name,
    {
        /// `(r, r_dot, r_ddot)` at the times `t` (s; a float or a 1-D array),
        /// rpm, rpm/s, rpm/s^2.
        fn eval<'py>(
            &self,
            py: Python<'py>,
            t: &Bound<'py, PyAny>,
        ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
            if (t.is_instance_of::<pyo3::types::PyFloat>()
                || t.is_instance_of::<pyo3::types::PyInt>())
                && let Ok(x) = crate::convert::float_arg("t", t)
            {
                {
                    let s = self.spec.eval(x);
                    let f = |v: f64| pyo3::types::PyFloat::new(py, v).into_any();
                    return Ok((f(s.r), f(s.r_dot), f(s.r_ddot)));
                }
            }
            let ts = vec_arg("t", t, 0)?;
            let (mut r, mut rd, mut rdd) = (
                Vec::with_capacity(ts.len()),
                Vec::with_capacity(ts.len()),
                Vec::with_capacity(ts.len()),
            );
            for &x in &ts {
                let s = self.spec.eval(x);
                r.push(s.r);
                rd.push(s.r_dot);
                rdd.push(s.r_ddot);
            }
            let a = |v: Vec<f64>| -> Arr<'py> { v.into_pyarray(py) };
            Ok((a(r).into_any(), a(rd).into_any(), a(rdd).into_any()))
        }
    }
);

type Arr<'py> = Bound<'py, PyArray1<f64>>;

/// A constant set point `value` (rpm).
#[pyclass(module = "smc._native", extends = Reference, frozen)]
pub struct ConstantReference;

#[pymethods]
impl ConstantReference {
    #[new]
    #[pyo3(signature = (value))]
    fn new(value: f64) -> PyResult<PyClassInitializer<Self>> {
        Ok(
            PyClassInitializer::from(Reference::build(ReferenceSpec::Constant { value })?)
                .add_subclass(ConstantReference),
        )
    }
}

/// A step from `initial` to `final_value` (rpm) at time `at` (s). The
/// default is the paper's test, 0 -> 1000 rpm at `t = 0`.
#[pyclass(module = "smc._native", extends = Reference, frozen)]
pub struct StepReference;

#[pymethods]
impl StepReference {
    #[new]
    #[pyo3(signature = (initial = 0.0, final_value = 1000.0, at = 0.0))]
    fn new(initial: f64, final_value: f64, at: f64) -> PyResult<PyClassInitializer<Self>> {
        let spec = ReferenceSpec::Step {
            initial,
            final_value,
            at,
        };
        Ok(PyClassInitializer::from(Reference::build(spec)?).add_subclass(StepReference))
    }
}

/// Square wave `offset +- amplitude` (rpm) of `period` (s) from `start` (s);
/// the paper's test is 1500 +- 100 rpm.
#[pyclass(module = "smc._native", extends = Reference, frozen)]
pub struct SquareReference;

#[pymethods]
impl SquareReference {
    #[new]
    #[pyo3(signature = (offset, amplitude, period, start = 0.0))]
    fn new(
        offset: f64,
        amplitude: f64,
        period: f64,
        start: f64,
    ) -> PyResult<PyClassInitializer<Self>> {
        let spec = ReferenceSpec::Square {
            offset,
            amplitude,
            period,
            start,
        };
        Ok(PyClassInitializer::from(Reference::build(spec)?).add_subclass(SquareReference))
    }
}

/// `initial` (rpm) until `at` (s), then a ramp of `slope` (rpm/s) until
/// `final_value` (rpm).
#[pyclass(module = "smc._native", extends = Reference, frozen)]
pub struct RampReference;

#[pymethods]
impl RampReference {
    #[new]
    #[pyo3(signature = (initial, slope, at, final_value))]
    fn new(
        initial: f64,
        slope: f64,
        at: f64,
        final_value: f64,
    ) -> PyResult<PyClassInitializer<Self>> {
        let spec = ReferenceSpec::Ramp {
            initial,
            slope,
            at,
            final_value,
        };
        Ok(PyClassInitializer::from(Reference::build(spec)?).add_subclass(RampReference))
    }
}

/// A smooth transition from `initial` to `final_value` (rpm) over
/// `[at, at + duration]` (s) with exact derivatives; `shape` is
/// `"quintic"` (default) or `"cosine"`.
#[pyclass(module = "smc._native", extends = Reference, frozen)]
pub struct SmoothStepReference;

#[pymethods]
impl SmoothStepReference {
    #[new]
    #[pyo3(signature = (initial, final_value, at, duration, shape = "quintic"))]
    fn new(
        initial: f64,
        final_value: f64,
        at: f64,
        duration: f64,
        shape: &str,
    ) -> PyResult<PyClassInitializer<Self>> {
        let shape = match shape {
            "quintic" => SmoothShape::Quintic,
            "cosine" => SmoothShape::Cosine,
            _ => return Err(value_error("`shape` must be 'quintic' or 'cosine'")),
        };
        let spec = ReferenceSpec::SmoothStep {
            initial,
            final_value,
            at,
            duration,
            shape,
        };
        Ok(PyClassInitializer::from(Reference::build(spec)?).add_subclass(SmoothStepReference))
    }
}

// ---------------------------------------------------------------------------
// Disturbances

/// Base class of the disturbance components. Amplitudes are in the plant's
/// disturbance unit: `D` of the nominal model in krpm/s^2 (model units), a
/// `y'` term of the FOPDT in krpm/s, the load torque of the drive in N m.
/// `eval(t)` samples the component on a float or a 1-D array of times (s).
#[pyclass(module = "smc._native", subclass, frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct Disturbance {
    /// The plain-data form.
    pub spec: DisturbanceSpec,
}

impl Disturbance {
    fn build(spec: DisturbanceSpec) -> PyResult<Self> {
        spec.validate().map_err(param_err)?;
        Ok(Self { spec })
    }
}

fn disturbance_name(spec: &DisturbanceSpec) -> &'static str {
    match spec {
        DisturbanceSpec::Step { .. } => "StepDisturbance",
        DisturbanceSpec::Pulse { .. } => "PulseDisturbance",
        DisturbanceSpec::Sine { .. } => "SineDisturbance",
        DisturbanceSpec::Noise { .. } => "NoiseDisturbance",
    }
}

/// A Python object of the concrete class of `spec`.
pub fn disturbance_object(py: Python<'_>, spec: DisturbanceSpec) -> PyResult<Py<PyAny>> {
    let base = PyClassInitializer::from(Disturbance::build(spec)?);
    Ok(match spec {
        DisturbanceSpec::Step { .. } => Py::new(py, base.add_subclass(StepDisturbance))?.into_any(),
        DisturbanceSpec::Pulse { .. } => {
            Py::new(py, base.add_subclass(PulseDisturbance))?.into_any()
        }
        DisturbanceSpec::Sine { .. } => Py::new(py, base.add_subclass(SineDisturbance))?.into_any(),
        DisturbanceSpec::Noise { .. } => {
            Py::new(py, base.add_subclass(NoiseDisturbance))?.into_any()
        }
    })
}

plain_data_base!(
    Disturbance,
    DisturbanceSpec,
    disturbance_object,
    disturbance_name,
    {
        /// `d(t)` for a float or a 1-D array of times (s).
        fn eval<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            let mut d = Dist::new(&[self.spec]).map_err(param_err)?;
            if t.is_instance_of::<pyo3::types::PyFloat>()
                || t.is_instance_of::<pyo3::types::PyInt>()
            {
                let x = crate::convert::float_arg("t", t)?;
                return Ok(pyo3::types::PyFloat::new(py, d.eval(x)).into_any());
            }
            let ts = vec_arg("t", t, 0)?;
            let out: Vec<f64> = ts.iter().map(|&x| d.eval(x)).collect();
            Ok(out.into_pyarray(py).into_any())
        }
    }
);

/// `amplitude` from time `at` (s) on.
#[pyclass(module = "smc._native", extends = Disturbance, frozen)]
pub struct StepDisturbance;

#[pymethods]
impl StepDisturbance {
    #[new]
    #[pyo3(signature = (at, amplitude))]
    fn new(at: f64, amplitude: f64) -> PyResult<PyClassInitializer<Self>> {
        Ok(
            PyClassInitializer::from(Disturbance::build(DisturbanceSpec::Step { at, amplitude })?)
                .add_subclass(StepDisturbance),
        )
    }
}

/// Rectangular pulses of `amplitude` and `width` (s), one per `period` (s),
/// the first at `start` (s).
#[pyclass(module = "smc._native", extends = Disturbance, frozen)]
pub struct PulseDisturbance;

#[pymethods]
impl PulseDisturbance {
    #[new]
    #[pyo3(signature = (start, period, width, amplitude))]
    fn new(
        start: f64,
        period: f64,
        width: f64,
        amplitude: f64,
    ) -> PyResult<PyClassInitializer<Self>> {
        let spec = DisturbanceSpec::Pulse {
            start,
            period,
            width,
            amplitude,
        };
        Ok(PyClassInitializer::from(Disturbance::build(spec)?).add_subclass(PulseDisturbance))
    }
}

/// `amplitude sin(2 pi frequency t + phase)`: `frequency` in Hz, `phase`
/// in rad.
#[pyclass(module = "smc._native", extends = Disturbance, frozen)]
pub struct SineDisturbance;

#[pymethods]
impl SineDisturbance {
    #[new]
    #[pyo3(signature = (amplitude, frequency, phase = 0.0))]
    fn new(amplitude: f64, frequency: f64, phase: f64) -> PyResult<PyClassInitializer<Self>> {
        let spec = DisturbanceSpec::Sine {
            amplitude,
            frequency,
            phase,
        };
        Ok(PyClassInitializer::from(Disturbance::build(spec)?).add_subclass(SineDisturbance))
    }
}

/// Seeded band-limited Gaussian noise of time-averaged RMS `rms` and
/// `bandwidth` (Hz).
#[pyclass(module = "smc._native", extends = Disturbance, frozen)]
pub struct NoiseDisturbance;

#[pymethods]
impl NoiseDisturbance {
    #[new]
    #[pyo3(signature = (rms, bandwidth, seed = None))]
    fn new(
        rms: f64,
        bandwidth: f64,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let seed = seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0);
        let spec = DisturbanceSpec::Noise {
            rms,
            bandwidth,
            seed,
        };
        Ok(PyClassInitializer::from(Disturbance::build(spec)?).add_subclass(NoiseDisturbance))
    }
}

// ---------------------------------------------------------------------------
// Sensor

/// The speed sensor: Gaussian noise of RMS `noise_rms` (rpm) on the speed
/// and `y_dot_noise_rms` (rpm/s) on its derivative, from `seed`; an
/// optional encoder of `encoder_cpr` counts per revolution (a quadrature
/// encoder of n lines decoded x4 has 4 n) read through a hardware counter
/// of `counter_bits` bits (2..32, it wraps; the raw count is what an
/// encoder observer is fed, the count difference per period is the
/// measured speed); a delay of `delay_samples` controller samples.
/// `Sensor()` is ideal.
#[pyclass(module = "smc._native", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// The plain-data form.
    pub spec: SensorSpec,
}

fn sensor_object(py: Python<'_>, spec: SensorSpec) -> PyResult<Py<PyAny>> {
    spec.validate().map_err(param_err)?;
    Ok(Py::new(py, Sensor { spec })?.into_any())
}

fn sensor_name(_: &SensorSpec) -> &'static str {
    "Sensor"
}

plain_data_base!(Sensor, SensorSpec, sensor_object, sensor_name, {
    #[new]
    #[pyo3(signature = (*, noise_rms = 0.0, y_dot_noise_rms = 0.0, seed = None, encoder_cpr = None, delay_samples = None, counter_bits = None))]
    fn new(
        noise_rms: f64,
        y_dot_noise_rms: f64,
        seed: Option<&Bound<'_, PyAny>>,
        encoder_cpr: Option<&Bound<'_, PyAny>>,
        delay_samples: Option<&Bound<'_, PyAny>>,
        counter_bits: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let counter_bits = match counter_bits {
            Some(b) => crate::convert::int_in("counter_bits", b, 2, 32)? as u8,
            None => 32,
        };
        let spec = SensorSpec {
            noise_rms,
            y_dot_noise_rms,
            seed: seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0),
            encoder_cpr: encoder_cpr
                .map(|c| u32_arg("encoder_cpr", c, 1))
                .transpose()?,
            delay_samples: delay_samples
                .map(|d| u32_arg("delay_samples", d, 0))
                .transpose()?
                .unwrap_or(0),
            counter_bits,
        };
        spec.validate().map_err(param_err)?;
        Ok(Self { spec })
    }
    /// True when the sensor is ideal.
    #[getter]
    fn ideal(&self) -> bool {
        self.spec.is_ideal()
    }
});

// ---------------------------------------------------------------------------
// Uncertainty

/// Base class of the parameter uncertainty of the nominal plant:
/// deviations `dA` (1/s, multiplies `y'`), `dB` (1/s^2, multiplies `y`) and
/// `dC` (krpm/(V s^2), multiplies `u`) added to the nominal model
/// (docs/PAPER.md, E13).
#[pyclass(module = "smc._native", subclass, frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// The plain-data form.
    pub spec: UncertaintySpec,
}

impl Uncertainty {
    fn build(spec: UncertaintySpec) -> PyResult<Self> {
        spec.resolve().map_err(param_err)?;
        Ok(Self { spec })
    }
}

fn uncertainty_name(spec: &UncertaintySpec) -> &'static str {
    match spec {
        UncertaintySpec::None => "NoUncertainty",
        UncertaintySpec::Fixed { .. } => "FixedUncertainty",
        UncertaintySpec::Uniform { .. } => "UniformUncertainty",
    }
}

/// A Python object of the concrete class of `spec`.
pub fn uncertainty_object(py: Python<'_>, spec: UncertaintySpec) -> PyResult<Py<PyAny>> {
    let base = PyClassInitializer::from(Uncertainty::build(spec)?);
    Ok(match spec {
        UncertaintySpec::None => Py::new(py, base.add_subclass(NoUncertainty))?.into_any(),
        UncertaintySpec::Fixed { .. } => {
            Py::new(py, base.add_subclass(FixedUncertainty))?.into_any()
        }
        UncertaintySpec::Uniform { .. } => {
            Py::new(py, base.add_subclass(UniformUncertainty))?.into_any()
        }
    })
}

plain_data_base!(
    Uncertainty,
    UncertaintySpec,
    uncertainty_object,
    uncertainty_name,
    {
        /// The deviations `(da, db, dc)` it stands for (drawn for a uniform
        /// one; the same seed always gives the same draw).
        fn resolve(&self) -> PyResult<(f64, f64, f64)> {
            let d = self.spec.resolve().map_err(param_err)?;
            Ok((d.da, d.db, d.dc))
        }
    }
);

/// The true plant is the nominal model.
#[pyclass(module = "smc._native", extends = Uncertainty, frozen)]
pub struct NoUncertainty;

#[pymethods]
impl NoUncertainty {
    #[new]
    fn new() -> PyResult<PyClassInitializer<Self>> {
        Ok(
            PyClassInitializer::from(Uncertainty::build(UncertaintySpec::None)?)
                .add_subclass(NoUncertainty),
        )
    }
}

/// Fixed deviations `da` (1/s), `db` (1/s^2), `dc` (krpm/(V s^2)).
#[pyclass(module = "smc._native", extends = Uncertainty, frozen)]
pub struct FixedUncertainty;

#[pymethods]
impl FixedUncertainty {
    #[new]
    #[pyo3(signature = (da = 0.0, db = 0.0, dc = 0.0))]
    fn new(da: f64, db: f64, dc: f64) -> PyResult<PyClassInitializer<Self>> {
        Ok(
            PyClassInitializer::from(Uncertainty::build(UncertaintySpec::Fixed { da, db, dc })?)
                .add_subclass(FixedUncertainty),
        )
    }
}

/// Deviations drawn uniformly in `[-max, max]` (units as
/// `FixedUncertainty`) from `seed`.
#[pyclass(module = "smc._native", extends = Uncertainty, frozen)]
pub struct UniformUncertainty;

#[pymethods]
impl UniformUncertainty {
    #[new]
    #[pyo3(signature = (da_max = 0.0, db_max = 0.0, dc_max = 0.0, seed = None))]
    fn new(
        da_max: f64,
        db_max: f64,
        dc_max: f64,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let seed = seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0);
        let spec = UncertaintySpec::Uniform {
            da_max,
            db_max,
            dc_max,
            seed,
        };
        Ok(PyClassInitializer::from(Uncertainty::build(spec)?).add_subclass(UniformUncertainty))
    }
}
