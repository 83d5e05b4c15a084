//! Helpers shared by the plain-data classes: JSON text to Python objects,
//! and a `repr` built from the serde form.

use pyo3::prelude::*;
use serde::Serialize;
use serde_json::Value;

use crate::convert::value_error;

/// `value` serialised to JSON text.
pub fn to_json<T: Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| value_error(format!("cannot encode as JSON: {e}")))
}

/// `value` as a Python object (dicts, lists, floats) through the `json`
/// module.
pub fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = to_json(value)?;
    py.import("json")?.call_method1("loads", (text,))
}

fn fmt_value(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => format!("{x:?}"),
            _ => n.to_string(),
        },
        Value::Bool(true) => "True".to_owned(),
        Value::Bool(false) => "False".to_owned(),
        Value::Null => "None".to_owned(),
        Value::String(s) => format!("'{s}'"),
        other => other.to_string(),
    }
}

/// The field `name` of a plain-data form as the Python expression that
/// gives it: a switching function (`switching`) as its class's call, a
/// nominal model (`model`) as `NominalModel`'s, other values as numbers,
/// text, `None` or a dict.
fn fmt_field(name: &str, v: &Value) -> String {
    use crate::family::FamilyBase;
    use motor_plant::ModelSpec;
    use motor_plant::controllers::SwitchingSpec;
    match name {
        "switching" => match serde_json::from_value::<SwitchingSpec>(v.clone()) {
            Ok(w) => repr_of(crate::laws::SwitchingFunction::class_name(&w), &w),
            Err(_) => fmt_value(v),
        },
        "model" => match serde_json::from_value::<ModelSpec>(v.clone()) {
            Ok(ModelSpec::Paper) => "NominalModel.paper()".to_owned(),
            Ok(ModelSpec::PaperPrinted) => "NominalModel.paper_printed()".to_owned(),
            Ok(ModelSpec::FromFopdt { k, td, t }) => {
                format!("NominalModel.from_fopdt(k={k:?}, td={td:?}, t={t:?})")
            }
            Ok(ModelSpec::Coefficients { an, bn, cn }) => {
                format!("NominalModel(an={an:?}, bn={bn:?}, cn={cn:?})")
            }
            Err(_) => fmt_value(v),
        },
        _ => fmt_value(v),
    }
}

/// `Name(field=value, ...)` from the serde form of a value, leaving out the
/// `kind` tag: a call that builds the value again (see [`fmt_field`]).
pub fn repr_of<T: Serialize>(name: &str, value: &T) -> String {
    let fields = match serde_json::to_value(value) {
        Ok(Value::Object(map)) => map
            .iter()
            .filter(|(k, _)| k.as_str() != "kind")
            .map(|(k, v)| format!("{k}={}", fmt_field(k, v)))
            .collect::<Vec<_>>()
            .join(", "),
        _ => String::new(),
    };
    format!("{name}({fields})")
}
