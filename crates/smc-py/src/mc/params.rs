//! Sweepable parameters of a controller setup: names, plain or dotted,
//! into the JSON form of the setup (`Controller.to_json()`).
//!
//! A plain name is a numeric field of the controller (`"k"`, `"alpha"`,
//! `"lambda1"`), `"u_max"`, or a field of the controller's surface that
//! the controller does not itself have (`"kp"`, `"beta"`). A dotted name is
//! a path to a numeric field: from the controller's object when its first
//! part is one of the controller's fields (`"reaching.k2"`,
//! `"switching.omega"`, `"surface.lambda1"`), else from the setup's root
//! (`"estimator.tau"`, `"observer.l1"`, `"model.an"`, `"controller.k"`).
//! A formula's parameters are named as its fields (`"reaching.k"` for
//! the `k` of a `FormulaRate`'s `params`). Only numbers are sweepable: a kind, a discretisation, a boolean or an
//! unset (null) field is not; nor is `dt`, which must equal the
//! scenario's.

use serde_json::{Map, Value};

/// The JSON type of `v`, for the errors.
fn type_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "unset (null)",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "text (a kind or a discretisation)",
        Value::Array(_) => "a list",
        Value::Object(_) => "a group of parameters",
    }
}

/// The numeric parameters of `setup` (its JSON form), as [`set_param`]
/// takes them: the plain names first (the controller's numeric fields,
/// `u_max`, the surface's fields the controller does not have), then every
/// numeric field nested in the controller (`surface.kp`, `reaching.k2`)
/// and in the rest of the setup (`estimator.tau`, `observer.l1`), dotted.
pub fn numeric_names(setup: &Value) -> Vec<String> {
    let mut plain = Vec::new();
    let mut dotted = Vec::new();
    let ctrl = setup.get("controller").and_then(Value::as_object);
    if let Some(ctrl) = ctrl {
        for (k, v) in ctrl {
            if k == "kind" {
                continue;
            }
            match v {
                Value::Number(_) => plain.push(k.clone()),
                Value::Object(o) => leaves(o, k, &mut dotted),
                _ => {}
            }
        }
    }
    if setup.get("u_max").is_some_and(Value::is_number) {
        plain.push("u_max".to_owned());
    }
    if let Some(surface) = ctrl
        .and_then(|c| c.get("surface"))
        .and_then(Value::as_object)
    {
        for (k, v) in surface {
            if v.is_number() && !ctrl.is_some_and(|c| c.contains_key(k)) {
                plain.push(k.clone());
            }
        }
    }
    if let Some(root) = setup.as_object() {
        for (k, v) in root {
            if k == "controller" {
                continue;
            }
            if let Value::Object(o) = v {
                leaves(o, k, &mut dotted);
            }
        }
    }
    plain.extend(dotted);
    plain
}

/// The numeric leaves of `obj`, named `prefix.field` (recursively; a
/// formula's parameters as `prefix.name`).
fn leaves(obj: &Map<String, Value>, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in obj {
        if k == "kind" {
            continue;
        }
        if let (true, Value::Object(o)) = (k == "params" && obj.contains_key("expr"), v) {
            leaves(o, prefix, out);
            continue;
        }
        let name = format!("{prefix}.{k}");
        match v {
            Value::Number(_) => out.push(name),
            Value::Object(o) => leaves(o, &name, out),
            _ => {}
        }
    }
}

/// The field parameter `name` addresses in `setup`, or why none.
fn field<'a>(setup: &'a mut Value, name: &str) -> Result<&'a mut Value, String> {
    let missing = || format!("`{name}` is not a parameter of this controller");
    if !name.contains('.') {
        if name == "u_max" {
            return setup.get_mut("u_max").ok_or_else(missing);
        }
        let ctrl = setup
            .get_mut("controller")
            .and_then(Value::as_object_mut)
            .ok_or_else(|| "setup has no controller".to_owned())?;
        if ctrl.contains_key(name) {
            return ctrl.get_mut(name).ok_or_else(missing);
        }
        return ctrl
            .get_mut("surface")
            .and_then(|s| s.get_mut(name))
            .ok_or_else(missing);
    }
    let parts: Vec<&str> = name.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!(
            "`{name}` is not a valid dotted name (an empty part)"
        ));
    }
    let in_controller = setup
        .get("controller")
        .and_then(|c| c.get(parts[0]))
        .is_some();
    let mut at = if in_controller {
        setup.get_mut("controller").ok_or_else(missing)?
    } else {
        setup
    };
    for p in &parts {
        let o = at.as_object_mut().ok_or_else(missing)?;
        // a formula's parameters are named as the formula's own fields
        // (`reaching.k` for `reaching.params.k`)
        let in_params = o.contains_key("expr") && !o.contains_key(*p);
        let next = if in_params {
            o.get_mut("params").and_then(|q| q.get_mut(*p))
        } else {
            o.get_mut(*p)
        };
        at = next.ok_or_else(missing)?;
    }
    Ok(at)
}

/// The numeric field parameter `name` (plain or dotted, see the module
/// docs) addresses in `setup`, or why there is none, with the names there
/// are.
fn numeric_field<'a>(setup: &'a mut Value, name: &str) -> Result<&'a mut Value, String> {
    if name == "dt" || name == "controller.dt" {
        return Err("`dt` cannot be swept (it must equal the scenario's)".to_owned());
    }
    let valid = |setup: &Value, why: String| {
        format!("{why}; valid names: {}", numeric_names(setup).join(", "))
    };
    let last = name.rsplit('.').next().unwrap_or(name);
    let snapshot = setup.clone();
    let at = match field(setup, name) {
        Ok(at) => at,
        Err(e) => {
            let why = e.replace("is not a parameter", "is not a numeric parameter");
            return Err(valid(&snapshot, why));
        }
    };
    if last == "kind" || !at.is_number() {
        let kind = if last == "kind" {
            "a kind"
        } else {
            type_of(at)
        };
        let why = format!("`{name}` is {kind}, not a number: it cannot be swept");
        return Err(valid(&snapshot, why));
    }
    Ok(at)
}

/// Whether every name of `names` is a sweepable parameter of `setup`
/// (the error as [`set_param`]'s) and no two of them address the same
/// field (`kp` and `surface.kp`, `k` and `controller.k`): the first
/// fault found.
pub fn check_names(setup: &Value, names: &[String]) -> Result<(), String> {
    let mut s = setup.clone();
    let mut seen: Vec<(*const Value, &str)> = Vec::with_capacity(names.len());
    for name in names {
        // the field's place in `s`, which no call here changes: two names
        // of one field give one place
        let at: *const Value = numeric_field(&mut s, name)?;
        if let Some((_, other)) = seen.iter().find(|(p, _)| *p == at) {
            return Err(format!(
                "`{other}` and `{name}` are the same parameter; give it once"
            ));
        }
        seen.push((at, name));
    }
    Ok(())
}

/// The nominal model's coefficients that a sweep may set on any model.
const COEFFICIENTS: [&str; 3] = ["an", "bn", "cn"];

/// Writes the setup's nominal model as its coefficients (`{"kind":
/// "coefficients", "an", "bn", "cn"}`, the numbers the model is built
/// with, so the same model) when `names` sets one of `model.an`,
/// `model.bn`, `model.cn` and the model has no such field (the paper's
/// model, or one from a FOPDT). Otherwise `setup` is left as it is.
pub fn coefficients_for(setup: &mut Value, names: &[String]) -> Result<(), String> {
    let wanted = names.iter().any(|n| {
        n.strip_prefix("model.")
            .is_some_and(|c| COEFFICIENTS.contains(&c))
    });
    let Some(model) = setup.get_mut("model") else {
        return Ok(());
    };
    if !wanted || COEFFICIENTS.iter().all(|c| model.get(*c).is_some()) {
        return Ok(());
    }
    let spec: motor_plant::ModelSpec =
        serde_json::from_value(model.clone()).map_err(|e| format!("`model`: {e}"))?;
    let m = spec.model().map_err(|e| format!("`model`: {e}"))?;
    let coefficients = motor_plant::ModelSpec::Coefficients {
        an: m.an,
        bn: m.bn,
        cn: m.cn,
    };
    *model = serde_json::to_value(coefficients).map_err(|e| format!("`model`: {e}"))?;
    Ok(())
}

/// Sets parameter `name` (plain or dotted, see the module docs) of
/// `setup`, the JSON form of a controller setup, to `value`. The error
/// says why `name` is not sweepable and lists the names that are. An
/// integer field takes integral values only.
pub fn set_param(setup: &mut Value, name: &str, value: f64) -> Result<(), String> {
    let at = numeric_field(setup, name)?;
    let integer = at.is_u64() || at.is_i64();
    let v = if integer {
        if value.fract() != 0.0 || !value.is_finite() {
            return Err(format!(
                "`{name}` is an integer parameter; {value} is not an integer"
            ));
        }
        if at.is_u64() && (0.0..1.8e19).contains(&value) {
            Value::from(value as u64)
        } else if value.abs() < 9.2e18 {
            Value::from(value as i64)
        } else {
            return Err(format!("`{name}`: {value} is out of the integer range"));
        }
    } else {
        serde_json::Number::from_f64(value)
            .map(Value::Number)
            .ok_or_else(|| format!("value of `{name}` must be finite"))?
    };
    *at = v;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn setup() -> Value {
        json!({
            "controller": {
                "kind": "reaching2_smc",
                "surface": {"kp": 1.0, "ki": 2.0, "kd": 3.0, "beta": 4.0, "on_surface": false},
                "lambda1": 0.5,
                "reaching": {"kind": "double_power", "k1": 1.0, "k2": 2.0},
                "bumpless": true,
                "discretisation": "implicit"
            },
            "model": {"kind": "paper"},
            "dt": 1e-4,
            "u_max": 12.0,
            "estimator": {"kind": "filter", "tau": 0.001},
            "observer": null
        })
    }

    #[test]
    fn plain_and_dotted_names() {
        let mut s = setup();
        set_param(&mut s, "lambda1", 0.7).unwrap();
        set_param(&mut s, "kp", 9.0).unwrap();
        set_param(&mut s, "u_max", 6.0).unwrap();
        set_param(&mut s, "reaching.k2", 5.0).unwrap();
        set_param(&mut s, "surface.beta", 8.0).unwrap();
        set_param(&mut s, "estimator.tau", 0.002).unwrap();
        set_param(&mut s, "controller.reaching.k1", 3.0).unwrap();
        assert_eq!(s["controller"]["lambda1"], 0.7);
        assert_eq!(s["controller"]["surface"]["kp"], 9.0);
        assert_eq!(s["u_max"], 6.0);
        assert_eq!(s["controller"]["reaching"]["k2"], 5.0);
        assert_eq!(s["controller"]["reaching"]["k1"], 3.0);
        assert_eq!(s["controller"]["surface"]["beta"], 8.0);
        assert_eq!(s["estimator"]["tau"], 0.002);
    }

    #[test]
    fn refusals_list_the_valid_names() {
        let mut s = setup();
        let e = set_param(&mut s, "k2", 1.0).unwrap_err();
        assert!(
            e.starts_with("`k2` is not a numeric parameter of this controller"),
            "{e}"
        );
        assert!(
            e.ends_with(
                "valid names: lambda1, u_max, beta, kd, ki, kp, reaching.k1, reaching.k2, \
                 surface.beta, surface.kd, surface.ki, surface.kp, estimator.tau"
            ),
            "{e}"
        );
        for (name, what) in [
            ("bumpless", "a boolean"),
            ("discretisation", "text"),
            ("reaching.kind", "a kind"),
            ("surface", "a group of parameters"),
            ("controller.bumpless", "a boolean"),
        ] {
            let e = set_param(&mut s, name, 1.0).unwrap_err();
            assert!(
                e.contains(what) && e.contains("cannot be swept"),
                "{name}: {e}"
            );
            assert!(e.contains("valid names: lambda1"), "{e}");
        }
        assert!(
            set_param(&mut s, "dt", 1e-3)
                .unwrap_err()
                .contains("`dt` cannot")
        );
        assert!(
            set_param(&mut s, "reaching..k2", 1.0)
                .unwrap_err()
                .contains("empty part")
        );
        assert!(
            set_param(&mut s, "observer.l1", 1.0)
                .unwrap_err()
                .contains("not a numeric")
        );
        assert_eq!(s, setup(), "a refused name changes nothing");
    }

    #[test]
    fn two_names_of_one_field_are_refused() {
        let s = setup();
        let names = |v: &[&str]| v.iter().map(|n| n.to_string()).collect::<Vec<_>>();
        check_names(&s, &names(&["kp", "ki", "reaching.k2"])).unwrap();
        for (a, b) in [
            ("kp", "surface.kp"),
            ("lambda1", "controller.lambda1"),
            ("reaching.k1", "controller.reaching.k1"),
        ] {
            let e = check_names(&s, &names(&[a, "ki", b])).unwrap_err();
            assert_eq!(
                e,
                format!("`{a}` and `{b}` are the same parameter; give it once")
            );
        }
        let e = check_names(&s, &names(&["kp", "k2"])).unwrap_err();
        assert!(e.contains("valid names"), "{e}");
    }

    #[test]
    fn the_paper_model_is_swept_through_its_coefficients() {
        let mut s = setup();
        coefficients_for(&mut s, &["kp".to_owned()]).unwrap();
        assert_eq!(s, setup(), "no coefficient named: the model stays");
        coefficients_for(&mut s, &["model.bn".to_owned()]).unwrap();
        let m = smc_core::NominalModel::<f64>::paper();
        assert_eq!(
            s["model"],
            json!({"kind": "coefficients", "an": m.an, "bn": m.bn, "cn": m.cn})
        );
        set_param(&mut s, "model.bn", 2.0).unwrap();
        assert_eq!(s["model"]["bn"], 2.0);
        // a FOPDT's own fields stay sweepable as they are
        let mut f = setup();
        f["model"] = json!({"kind": "from_fopdt", "k": 0.8, "td": 0.01, "t": 0.1});
        coefficients_for(&mut f, &["model.k".to_owned()]).unwrap();
        assert_eq!(f["model"]["kind"], "from_fopdt");
    }

    #[test]
    fn integers_stay_integers() {
        let mut s = json!({"controller": {"kind": "x", "n": 3}, "u_max": 1.0});
        set_param(&mut s, "n", 5.0).unwrap();
        assert!(s["controller"]["n"].is_u64());
        assert!(set_param(&mut s, "n", 2.5).unwrap_err().contains("integer"));
    }
}
