//! References, disturbances, the sensor and the parameter uncertainty: the
//! plain-data parts of a scenario.

use motor_plant::disturbance::{Disturbance as Dist, DisturbanceSpec};
use motor_plant::reference::{ReferenceSpec, SmoothShape};
use motor_plant::sensor::SensorSpec;
use motor_plant::uncertainty::UncertaintySpec;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::convert::{param_err, u32_arg, u64_arg, value_error, vec_arg};
use crate::family::py_family;

/// A class holding a checked plain-data form: the struct (its field
/// `spec`) with the given docs and pyclass flags, and its `build`, which
/// refuses a `spec` that `spec.<check>()` refuses.
macro_rules! spec_class {
    ($(#[$doc:meta])* $Name:ident($Spec:ty) [$($flag:ident),*], checked by $check:ident) => {
        $(#[$doc])*
        #[pyclass(module = "smc._native", $($flag,)* frozen, eq)]
        #[derive(Debug, Clone, PartialEq)]
        pub struct $Name {
            /// The plain-data form.
            pub spec: $Spec,
        }

        impl $Name {
            fn build(spec: $Spec) -> PyResult<Self> {
                spec.$check().map_err(param_err)?;
                Ok(Self { spec })
            }
        }
    };
}

// ---------------------------------------------------------------------------
// References

spec_class! {
    /// Base class of the speed references (rpm). `eval(t)` gives
    /// `(r, r', r'')` in rpm, rpm/s, rpm/s^2 for a float or an array of times
    /// (s).
    Reference(ReferenceSpec) [subclass], checked by validate
}

py_family! {
    base Reference(ReferenceSpec);
    members(frozen);
    new |spec| Reference::build(spec);
    from_json "The object described by JSON text (as `to_json` gives).",
        object reference_object = |spec| Reference::build(spec);
    register register_references;
    methods {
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

    /// A constant set point `value` (rpm).
    ConstantReference = Constant(value) (value: f64) => ReferenceSpec::Constant { value }; {}

    /// A step from `initial` to `final_value` (rpm) at time `at` (s). The
    /// default is the paper's test, 0 -> 1000 rpm at `t = 0`.
    StepReference = Step(initial = 0.0, final_value = 1000.0, at = 0.0)
        (initial: f64, final_value: f64, at: f64)
        => ReferenceSpec::Step { initial, final_value, at }; {}

    /// Square wave `offset +- amplitude` (rpm) of `period` (s) from `start` (s);
    /// the paper's test is 1500 +- 100 rpm.
    SquareReference = Square(offset, amplitude, period, start = 0.0)
        (offset: f64, amplitude: f64, period: f64, start: f64)
        => ReferenceSpec::Square { offset, amplitude, period, start }; {}

    /// `initial` (rpm) until `at` (s), then a ramp of `slope` (rpm/s) until
    /// `final_value` (rpm).
    RampReference = Ramp(initial, slope, at, final_value)
        (initial: f64, slope: f64, at: f64, final_value: f64)
        => ReferenceSpec::Ramp { initial, slope, at, final_value }; {}

    /// A smooth transition from `initial` to `final_value` (rpm) over
    /// `[at, at + duration]` (s) with exact derivatives; `shape` is
    /// `"quintic"` (default) or `"cosine"`.
    SmoothStepReference = SmoothStep(initial, final_value, at, duration, shape = "quintic")
        (initial: f64, final_value: f64, at: f64, duration: f64, shape: &str)
        => ReferenceSpec::SmoothStep {
            initial,
            final_value,
            at,
            duration,
            shape: match shape {
                "quintic" => SmoothShape::Quintic,
                "cosine" => SmoothShape::Cosine,
                _ => return Err(value_error("`shape` must be 'quintic' or 'cosine'")),
            },
        }; {}
}

type Arr<'py> = Bound<'py, PyArray1<f64>>;

// ---------------------------------------------------------------------------
// Disturbances

spec_class! {
    /// Base class of the disturbance components. Amplitudes are in the plant's
    /// disturbance unit: `D` of the nominal model in krpm/s^2 (model units), a
    /// `y'` term of the FOPDT in krpm/s, the load torque of the drive in N m.
    /// `eval(t)` samples the component on a float or a 1-D array of times (s).
    Disturbance(DisturbanceSpec) [subclass], checked by validate
}

py_family! {
    base Disturbance(DisturbanceSpec);
    members(frozen);
    new |spec| Disturbance::build(spec);
    from_json "The object described by JSON text (as `to_json` gives).",
        object disturbance_object = |spec| Disturbance::build(spec);
    register register_disturbances;
    methods {
        /// `d(t)` for a float or a 1-D array of times (s). Noise draws its
        /// knots in order from `t = 0`: its value at `t` costs time in
        /// proportion to `t * bandwidth` (an array, in any order, once for
        /// its largest time), with the GIL released.
        fn eval<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            let mut d = Dist::new(&[self.spec]).map_err(param_err)?;
            if t.is_instance_of::<pyo3::types::PyFloat>()
                || t.is_instance_of::<pyo3::types::PyInt>()
            {
                let x = crate::convert::float_arg("t", t)?;
                return Ok(pyo3::types::PyFloat::new(py, py.detach(|| d.eval(x))).into_any());
            }
            let ts = vec_arg("t", t, 0)?;
            let out = py.detach(|| {
                // in increasing time, so that noise draws each knot once (a
                // value depends on its time only, not on the order)
                let mut order: Vec<usize> = (0..ts.len()).collect();
                order.sort_by(|&a, &b| ts[a].total_cmp(&ts[b]));
                let mut out = vec![0.0; ts.len()];
                for i in order {
                    out[i] = d.eval(ts[i]);
                }
                out
            });
            Ok(out.into_pyarray(py).into_any())
        }
    }

    /// `amplitude` from time `at` (s) on.
    StepDisturbance = Step(at, amplitude) (at: f64, amplitude: f64)
        => DisturbanceSpec::Step { at, amplitude }; {}

    /// Rectangular pulses of `amplitude` and `width` (s), one per `period` (s),
    /// the first at `start` (s).
    PulseDisturbance = Pulse(start, period, width, amplitude)
        (start: f64, period: f64, width: f64, amplitude: f64)
        => DisturbanceSpec::Pulse { start, period, width, amplitude }; {}

    /// `amplitude sin(2 pi frequency t + phase)`: `frequency` in Hz, `phase`
    /// in rad.
    SineDisturbance = Sine(amplitude, frequency, phase = 0.0)
        (amplitude: f64, frequency: f64, phase: f64)
        => DisturbanceSpec::Sine { amplitude, frequency, phase }; {}

    /// Seeded band-limited Gaussian noise of time-averaged RMS `rms` and
    /// `bandwidth` (Hz).
    NoiseDisturbance = Noise(rms, bandwidth, seed = None)
        (rms: f64, bandwidth: f64, seed: Option<&Bound<'_, PyAny>>)
        => DisturbanceSpec::Noise { rms, bandwidth, seed: seed_arg(seed)? }; {}
}

/// The specs of the disturbances in the sequence `obj`, the argument
/// `name`: `not_a_sequence()` when it is not one, a `TypeError` naming
/// `name` for an item that is not a disturbance.
pub(crate) fn disturbance_sequence(
    obj: &Bound<'_, PyAny>,
    name: &str,
    not_a_sequence: impl FnOnce() -> PyErr,
) -> PyResult<Vec<DisturbanceSpec>> {
    let mut v = Vec::new();
    for item in obj.try_iter().map_err(|_| not_a_sequence())? {
        let item = item?;
        let d = item.cast::<Disturbance>().map_err(|_| {
            crate::convert::type_error(format!(
                "`{name}` must hold disturbances, not {}",
                crate::convert::type_name(&item)
            ))
        })?;
        v.push(d.get().spec);
    }
    Ok(v)
}

/// The `seed` argument: a non-negative integer below 2^64, 0 when omitted.
fn seed_arg(seed: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    Ok(seed.map(|s| u64_arg("seed", s)).transpose()?.unwrap_or(0))
}

// ---------------------------------------------------------------------------
// Sensor

spec_class! {
    /// The speed sensor: Gaussian noise of RMS `noise_rms` (rpm) on the speed
    /// and `y_dot_noise_rms` (rpm/s) on its derivative, from `seed`; an
    /// optional encoder of `encoder_cpr` counts per revolution (a quadrature
    /// encoder of n lines decoded x4 has 4 n) read through a hardware counter
    /// of `counter_bits` bits (2..32, it wraps; the raw count is what an
    /// encoder observer is fed, the count difference per period is the
    /// measured speed) that counts modulo `counter_modulus` when given (an
    /// auto-reload register at `counter_modulus - 1`, often `encoder_cpr -
    /// 1`; `2 <= counter_modulus <= 2^counter_bits`) rather than
    /// `2^counter_bits`; a delay of `delay_samples` controller samples; a
    /// `fault` of the encoder's count from a time on, a dict: `{"kind":
    /// "stuck", "at": t}` (the count freezes), `{"kind": "swapped", "at": t}`
    /// (A/B swapped: it runs backwards), `{"kind": "jump", "at": t, "counts":
    /// n}` (it jumps by `n` and stays offset), `{"kind": "glitch_burst", "at":
    /// t, "counts": n, "every": m, "n": j}` (`j` single-sample glitches of `n`
    /// counts every `m` samples) or `{"kind": "dropout", "at": t, "duration":
    /// d}` (it freezes for `d` s). `Sensor()` is ideal.
    Sensor(SensorSpec) [], checked by validate
}

py_family! {
    class Sensor(SensorSpec) { field spec }
    from_json "The object described by JSON text (as `to_json` gives).",
        object sensor_object = |spec| Sensor::build(spec);
    methods {
    #[new]
    #[pyo3(signature = (*, noise_rms = 0.0, y_dot_noise_rms = 0.0, seed = None, encoder_cpr = None, delay_samples = None, counter_bits = None, counter_modulus = None, fault = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        noise_rms: f64,
        y_dot_noise_rms: f64,
        seed: Option<&Bound<'_, PyAny>>,
        encoder_cpr: Option<&Bound<'_, PyAny>>,
        delay_samples: Option<&Bound<'_, PyAny>>,
        counter_bits: Option<&Bound<'_, PyAny>>,
        counter_modulus: Option<&Bound<'_, PyAny>>,
        fault: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let fault = match fault {
            None => None,
            Some(f) => {
                let text: String = f.py().import("json")?.call_method1("dumps", (f,))?.extract()?;
                Some(
                    serde_json::from_str::<motor_plant::sensor::EncoderFault>(&text)
                        .map_err(|e| crate::convert::json_err("fault", e))?,
                )
            }
        };
        let counter_bits = match counter_bits {
            Some(b) => crate::convert::int_in("counter_bits", b, 2, 32)? as u8,
            None => 32,
        };
        let spec = SensorSpec {
            noise_rms,
            y_dot_noise_rms,
            seed: seed_arg(seed)?,
            encoder_cpr: encoder_cpr
                .map(|c| u32_arg("encoder_cpr", c, 1))
                .transpose()?,
            delay_samples: delay_samples
                .map(|d| u32_arg("delay_samples", d, 0))
                .transpose()?
                .unwrap_or(0),
            counter_bits,
            counter_modulus: crate::observers::counter_modulus(counter_modulus)?,
            fault,
        };
        Self::build(spec)
    }
    /// True when the sensor is ideal.
    #[getter]
    fn ideal(&self) -> bool {
        self.spec.is_ideal()
    }
    }
}

// ---------------------------------------------------------------------------
// Uncertainty

spec_class! {
    /// Base class of the parameter uncertainty of the nominal plant:
    /// deviations `dA` (1/s, multiplies `y'`), `dB` (1/s^2, multiplies `y`) and
    /// `dC` (krpm/(V s^2), multiplies `u`) added to the nominal model
    /// (docs/PAPER.md, E13).
    Uncertainty(UncertaintySpec) [subclass], checked by resolve
}

py_family! {
    base Uncertainty(UncertaintySpec);
    members(frozen);
    new |spec| Uncertainty::build(spec);
    from_json "The object described by JSON text (as `to_json` gives).",
        object uncertainty_object = |spec| Uncertainty::build(spec);
    register register_uncertainties;
    methods {
        /// The deviations `(da, db, dc)` it stands for (drawn for a uniform
        /// one; the same seed always gives the same draw).
        fn resolve(&self) -> PyResult<(f64, f64, f64)> {
            let d = self.spec.resolve().map_err(param_err)?;
            Ok((d.da, d.db, d.dc))
        }
    }

    /// The true plant is the nominal model.
    NoUncertainty = None() () => UncertaintySpec::None; {}

    /// Fixed deviations `da` (1/s), `db` (1/s^2), `dc` (krpm/(V s^2)).
    FixedUncertainty = Fixed(da = 0.0, db = 0.0, dc = 0.0) (da: f64, db: f64, dc: f64)
        => UncertaintySpec::Fixed { da, db, dc }; {}

    /// Deviations drawn uniformly in `[-max, max]` (units as
    /// `FixedUncertainty`) from `seed`.
    UniformUncertainty = Uniform(da_max = 0.0, db_max = 0.0, dc_max = 0.0, seed = None)
        (da_max: f64, db_max: f64, dc_max: f64, seed: Option<&Bound<'_, PyAny>>)
        => UncertaintySpec::Uniform { da_max, db_max, dc_max, seed: seed_arg(seed)? }; {}
}
