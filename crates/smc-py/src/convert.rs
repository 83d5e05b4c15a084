//! Conversions at the Python boundary: Rust errors to Python exceptions
//! that name the parameter, checked extraction of integers, and the
//! "float or array" mapping of vectorised functions.
//!
//! Nothing in this crate panics on user input: every fallible step returns
//! a `PyResult`, and every Rust error type of the bound crates is turned
//! into a `ValueError` (an `OSError` for file-system errors) whose message
//! names the offending parameter.

use motor_plant::identification::IdentError;
use motor_plant::mcap_log::LogError;
use motor_plant::metrics::MetricError;
use motor_plant::{ParamError, SimError};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn};
use pyo3::exceptions::{PyOSError, PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt};

/// A `ValueError` with `msg`.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A `TypeError` with `msg`.
pub fn type_error(msg: impl Into<String>) -> PyErr {
    PyTypeError::new_err(msg.into())
}

/// The one parameter error, `smc_core::Error` (re-exported as
/// `motor_plant::ParamError`): a controller, surface, law, model, scenario,
/// plant or sensor parameter.
pub fn param_err(e: ParamError) -> PyErr {
    value_error(e.to_string())
}

/// `motor_plant::SimError`.
pub fn sim_err(e: SimError) -> PyErr {
    value_error(e.to_string())
}

/// `motor_plant::metrics::MetricError`.
pub fn metric_err(e: MetricError) -> PyErr {
    value_error(e.to_string())
}

/// `motor_plant::identification::IdentError`.
pub fn ident_err(e: IdentError) -> PyErr {
    value_error(e.to_string())
}

/// `motor_plant::mcap_log::LogError`: file-system errors become `OSError`.
pub fn log_err(e: LogError) -> PyErr {
    match e {
        LogError::Io(io) => PyOSError::new_err(format!("`path`: {io}")),
        other => value_error(format!("`path`: {other}")),
    }
}

/// `serde_json` errors while reading plain data (`from_json`, shards).
pub fn json_err(what: &str, e: serde_json::Error) -> PyErr {
    value_error(format!("`{what}`: invalid JSON: {e}"))
}

/// A finite `f64` or a `ValueError` naming `name`.
pub fn finite(name: &str, x: f64) -> PyResult<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(value_error(format!("parameter `{name}` must be finite")))
    }
}

/// A finite, positive `f64` or a `ValueError` naming `name`.
pub fn positive(name: &str, x: f64) -> PyResult<f64> {
    let x = finite(name, x)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(value_error(format!("parameter `{name}` must be positive")))
    }
}

/// A finite, non-negative `f64` or a `ValueError` naming `name`.
pub fn non_negative(name: &str, x: f64) -> PyResult<f64> {
    let x = finite(name, x)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(value_error(format!(
            "parameter `{name}` must be non-negative"
        )))
    }
}

/// An integer argument in `[min, max]`. A non-integer is a `TypeError`, an
/// out-of-range integer (including one too large for 64 bits, which pyo3
/// would report as `OverflowError`) a `ValueError`; both name `name`.
pub fn int_in(name: &str, obj: &Bound<'_, PyAny>, min: i128, max: i128) -> PyResult<i128> {
    if obj.is_instance_of::<PyBool>() || !obj.is_instance_of::<PyInt>() {
        // numpy integers are not `int` subclasses but support `__index__`.
        if obj.is_instance_of::<PyBool>() || !obj.hasattr("__index__")? {
            return Err(type_error(format!(
                "`{name}` must be an integer, not {}",
                type_name(obj)
            )));
        }
    }
    let range = || value_error(format!("`{name}` must be an integer in [{min}, {max}]"));
    match obj.extract::<i128>() {
        Ok(v) if (min..=max).contains(&v) => Ok(v),
        Ok(_) => Err(range()),
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => Err(range()),
        Err(_) => Err(type_error(format!(
            "`{name}` must be an integer, not {}",
            type_name(obj)
        ))),
    }
}

/// `int_in` for a `u64` (seeds).
pub fn u64_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    let v = int_in(name, obj, 0, i128::from(u64::MAX))?;
    u64::try_from(v).map_err(|_| value_error(format!("`{name}` must fit in 64 bits")))
}

/// `int_in` for a `u32`.
pub fn u32_arg(name: &str, obj: &Bound<'_, PyAny>, min: u32) -> PyResult<u32> {
    let v = int_in(name, obj, i128::from(min), i128::from(u32::MAX))?;
    u32::try_from(v).map_err(|_| value_error(format!("`{name}` must fit in 32 bits")))
}

/// `int_in` for a `usize` count.
pub fn usize_arg(name: &str, obj: &Bound<'_, PyAny>, min: usize, max: usize) -> PyResult<usize> {
    let to = |x: usize| i128::try_from(x).unwrap_or(i128::MAX);
    let v = int_in(name, obj, to(min), to(max))?;
    usize::try_from(v).map_err(|_| value_error(format!("`{name}` is out of range")))
}

/// A float argument: `int` or `float` (or a numpy scalar); a `TypeError`
/// naming `name` otherwise (booleans and strings included).
pub fn float_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() {
        return Err(type_error(format!("`{name}` must be a number, not bool")));
    }
    obj.extract::<f64>()
        .map_err(|_| type_error(format!("`{name}` must be a number, not {}", type_name(obj))))
}

/// The type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".to_owned())
}

/// A 1-D float array argument (numbers: what numpy holds as booleans,
/// integers or floats, converted to float64), as an owned vector. Errors
/// name `name`: a `TypeError` for anything else (a list holding `None` or
/// text, which numpy would turn into NaN or refuse), a `ValueError` when it
/// is not one-dimensional or (with `min_len`) too short.
pub fn vec_arg(name: &str, obj: &Bound<'_, PyAny>, min_len: usize) -> PyResult<Vec<f64>> {
    let not_numbers = |what: String| {
        type_error(format!(
            "`{name}` must be a 1-D array of numbers, not {what}"
        ))
    };
    let given = obj
        .py()
        .import("numpy")?
        .call_method1("asarray", (obj,))
        .map_err(|_| not_numbers(type_name(obj)))?;
    let dtype = given.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
        return Err(not_numbers(format!(
            "{} of {}",
            type_name(obj),
            dtype.str()?
        )));
    }
    let arr: PyArrayLikeDyn<'_, f64, AllowTypeChange> =
        given.extract().map_err(|_| not_numbers(type_name(obj)))?;
    let view = arr.as_array();
    if view.ndim() != 1 {
        return Err(value_error(format!(
            "`{name}` must be 1-D, got {} dimensions",
            view.ndim()
        )));
    }
    if view.len() < min_len {
        return Err(value_error(format!(
            "`{name}` needs at least {min_len} samples, got {}",
            view.len()
        )));
    }
    Ok(view.iter().copied().collect())
}

/// Applies `f` to a float (returning a float) or elementwise to an array of
/// any shape (returning a float64 array of that shape). `name` is the
/// argument's name for the `TypeError` of anything else.
pub fn map_float_or_array<'py>(
    py: Python<'py>,
    name: &str,
    x: &Bound<'py, PyAny>,
    f: impl Fn(f64) -> f64,
) -> PyResult<Bound<'py, PyAny>> {
    if x.is_instance_of::<PyFloat>()
        || (x.is_instance_of::<PyInt>() && !x.is_instance_of::<PyBool>())
    {
        let v: f64 = x.extract()?;
        return Ok(PyFloat::new(py, f(v)).into_any());
    }
    if x.is_instance_of::<PyBool>() {
        return Err(type_error(format!(
            "`{name}` must be a number or an array, not bool"
        )));
    }
    let arr: PyArrayLikeDyn<'py, f64, AllowTypeChange> = x.extract().map_err(|_| {
        type_error(format!(
            "`{name}` must be a number or an array of numbers, not {}",
            type_name(x)
        ))
    })?;
    let out = arr.as_array().mapv(f);
    Ok(out.into_pyarray(py).into_any())
}

/// Largest steady-state gain, krpm/V, that the API takes without a
/// warning: 50 krpm/V is 50,000 rpm per volt, beyond any DC motor. A gain
/// above it is almost always one in rpm/V given where krpm/V is meant
/// (1000 times too big).
pub const MAX_PLAUSIBLE_GAIN_KRPM_PER_V: f64 = 50.0;

/// Warns (`UserWarning`) when the gain `k` (krpm/V) of parameter `name`
/// exceeds [`MAX_PLAUSIBLE_GAIN_KRPM_PER_V`], naming the unit and the
/// value it probably was meant to be.
pub fn warn_gain_unit(py: Python<'_>, name: &str, k: f64) -> PyResult<()> {
    if k.is_finite() && k > MAX_PLAUSIBLE_GAIN_KRPM_PER_V {
        let msg = format!(
            "`{name}` = {k} krpm/V ({} rpm per volt) is not a DC motor's gain: `{name}` is in \
             krpm/V (1 krpm = 1000 rpm); a motor of {k} rpm/V has `{name}` = {}",
            k * smc_core::RPM_PER_UNIT,
            k / smc_core::RPM_PER_UNIT
        );
        user_warning(py, msg)?;
    }
    Ok(())
}

/// Raises a Python `UserWarning` with `msg` (an error when the warnings
/// filter turns it into one).
pub fn user_warning(py: Python<'_>, msg: String) -> PyResult<()> {
    let msg = std::ffi::CString::new(msg).unwrap_or_default();
    PyErr::warn(
        py,
        &py.get_type::<pyo3::exceptions::PyUserWarning>(),
        &msg,
        1,
    )
}
