//! Switching functions and reaching laws (shipped, formulas, sums): small
//! value classes, evaluated elementwise on floats or numpy arrays; and the
//! families' table the package and its tests read.

use motor_plant::controllers::{AnyReaching, AnySwitching, ReachingSpec, SwitchingSpec};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use smc_core::Error as ParamError;
use smc_core::formula::{Fault, Formula, MAX_NAME, MAX_PARAMS, Params, Text};
use smc_core::reaching::ReachingLaw as _;
use smc_core::switching::SwitchingFunction as CoreSwitching;

use crate::convert::{map_float_or_array, param_err};
use crate::data::to_json;
use crate::family::py_family;

// ---------------------------------------------------------------------------
// Switching functions

/// Base class of the switching functions `w(x)`: odd, into `[-1, 1]`,
/// `w(0) = 0`. Call it (or `eval`) on a float or a numpy array.
#[pyclass(module = "smc._native", subclass, frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct SwitchingFunction {
    /// The plain-data form.
    pub spec: SwitchingSpec,
    w: AnySwitching,
}

impl SwitchingFunction {
    fn build(spec: SwitchingSpec) -> PyResult<Self> {
        Ok(Self {
            w: spec.build().map_err(param_err)?,
            spec,
        })
    }
}

py_family! {
    base SwitchingFunction(SwitchingSpec);
    members(frozen);
    new |spec| SwitchingFunction::build(spec);
    from_json "The switching function described by JSON text (as `to_json` gives).",
        object switching_object = |spec| SwitchingFunction::build(spec);
    register register_switching;
    methods {
        /// `w(x)`, elementwise for an array.
        fn eval<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            let w = self.w;
            map_float_or_array(py, "x", x, move |v| w.eval(v))
        }
        /// `w(x)`, elementwise for an array.
        fn __call__<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            self.eval(py, x)
        }
    }

    /// The ideal relay `sign(x)` (Eq. 15), with `sign(0) = 0`.
    Sign = Sign() () => SwitchingSpec::Sign; {}

    /// `tanh(x / omega)` (Eq. 17; the paper prints "sin", docs/PAPER.md, E4).
    /// `omega > 0` is the width, in the units of `x` (for the 2-SMC, `s'`).
    Tanh = Tanh(omega) (omega: f64) => SwitchingSpec::Tanh { omega };
        get {
            /// The width `omega`, units of `x`.
            omega: f64
        } {}

    /// Boundary layer `clamp(x / phi, -1, 1)`; `phi > 0` in the units of `x`.
    Saturation = Saturation(phi) (phi: f64) => SwitchingSpec::Saturation { phi };
        get {
            /// The half-width `phi`, units of `x`.
            phi: f64
        } {}

    /// Rational sigmoid `x / (|x| + delta)`; `delta > 0` in the units of `x`.
    Smooth = Smooth(delta) (delta: f64) => SwitchingSpec::Smooth { delta };
        get {
            /// The width `delta`, units of `x`.
            delta: f64
        } {}

    /// A switching function written as a formula in `x`, for example
    /// `FormulaSwitching("x/sqrt(x^2 + delta^2)", delta=0.1)`. The language:
    /// numbers, `x`, the parameters, `+ - * / ^` (or `**`), and `abs`,
    /// `sign`, `sat`, `sqrt`, `cbrt`, `exp`, `ln`, `tanh`, `atan`, `min`,
    /// `max`, `pow`. The parameters are given as keywords or as the dict
    /// `params` (at most 12; every one must occur). It is compiled in Rust
    /// and checked when it is made: `w(0) = 0`, and over
    /// `x = ±1e-9 ... ±1e6` `w(x)` is finite, in `[-1, 1]` and never of the
    /// sign opposite to `x`.
    FormulaSwitching = FormulaSwitching formula("x"); {}
}

// ---------------------------------------------------------------------------
// Reaching laws

/// Base class of the reaching laws `s' = -rate(s)`. `rate` (or calling the
/// law) evaluates `rate(s)` on a float or a numpy array, in units of `s`
/// per second.
#[pyclass(module = "smc._native", subclass, frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct ReachingLaw {
    /// The plain-data form.
    pub spec: ReachingSpec,
    law: AnyReaching,
}

impl ReachingLaw {
    fn build(spec: ReachingSpec) -> PyResult<Self> {
        Ok(Self {
            law: spec.build().map_err(param_err)?,
            spec,
        })
    }
}

/// The switching function argument of a law, `Sign()` when omitted.
fn switching_spec(w: Option<PyRef<'_, SwitchingFunction>>) -> SwitchingSpec {
    w.map(|w| w.spec).unwrap_or(SwitchingSpec::Sign)
}

/// The reaching laws' classes, from the members' table of `smc-core`
/// (`smc_core::reaching_table!`): a member's class, constructor,
/// docstring and getters follow from its entry, so a new law needs no line
/// here. The derived class takes the fields as arguments in their order, a
/// field named `switching` as an optional `SwitchingFunction` (`Sign()`
/// when omitted, said in the docstring) and every other field as a float
/// with a getter; the members whose class is written here instead are the
/// arms of `reaching_class!`.
macro_rules! reaching_classes {
    // The entries, one at a time, into `acc`; then the family.
    (@entry $head:tt [$($acc:tt)*]) => {
        reaching_classes!(@family $head $($acc)*);
    };
    (@family { $($head:tt)* } $($acc:tt)*) => {
        py_family! { $($head)* $($acc)* }
    };
    (@entry $head:tt $acc:tt
        $(#[$doc:meta])* $V:ident $fields:tt => $built:ty = $build:expr, example $ex:expr;
        $($rest:tt)*
    ) => {
        reaching_class! { $head $acc [$(#[$doc])*] $V $fields [$($rest)*] }
    };
    // A member written by an arm of `reaching_class!`.
    (@push $head:tt [$($acc:tt)*] [$($doc:tt)*] { $($entry:tt)* } [$($rest:tt)*]) => {
        reaching_classes!(@entry $head [$($acc)* $($doc)* $($entry)*] $($rest)*);
    };
    // A member's class derived from its fields: signature, arguments,
    // value and getters gathered one field at a time.
    (@derive $head:tt $acc:tt $doc:tt $V:ident
        { $( $(#[$fdoc:meta])* $f:ident: $fty:ty ),* $(,)? } $rest:tt
    ) => {
        reaching_classes!(@field $head $acc $doc $V [] [] [] [] [$( [$(#[$fdoc])*] $f )*] $rest);
    };
    (@field $head:tt $acc:tt [$($doc:tt)*] $V:ident [$($sig:tt)*] [$($arg:tt)*] [$($val:tt)*] $get:tt
        [[$($fdoc:tt)*] switching $($more:tt)*] $rest:tt
    ) => {
        reaching_classes!(@field $head $acc
            [$($doc)* #[doc = " The switching function `switching` defaults to `Sign()`."]] $V
            [$($sig)* switching = None,]
            [$($arg)* switching: Option<PyRef<'_, SwitchingFunction>>,]
            [$($val)* switching: switching_spec(switching),]
            $get [$($more)*] $rest);
    };
    (@field $head:tt $acc:tt $doc:tt $V:ident [$($sig:tt)*] [$($arg:tt)*] [$($val:tt)*] [$($get:tt)*]
        [[$($fdoc:tt)*] $f:ident $($more:tt)*] $rest:tt
    ) => {
        reaching_classes!(@field $head $acc $doc $V
            [$($sig)* $f,] [$($arg)* $f: f64,] [$($val)* $f,] [$($get)* $($fdoc)* $f: f64,]
            [$($more)*] $rest);
    };
    (@field $head:tt $acc:tt $doc:tt $V:ident [$($sig:tt)*] [$($arg:tt)*] [$($val:tt)*] [$($get:tt)*]
        [] $rest:tt
    ) => {
        reaching_classes!(@push $head $acc $doc {
            $V = $V($($sig)*) ($($arg)*) => ReachingSpec::$V { $($val)* };
                get { $($get)* } {}
        } $rest);
    };
}

/// The members of the reaching laws whose Python class is written here (a
/// default that is the paper's design, a method of their own, arguments
/// that are not the fields); every other member's is derived
/// (`reaching_classes!`). An arm receives the family's header, the classes
/// so far, the member's docs from the table, its name, its fields and the
/// members still to come.
macro_rules! reaching_class {
    // the designed `k` and `alpha` by default, and the reaching time
    ($head:tt $acc:tt [$($doc:tt)*] PowerRate $fields:tt $rest:tt) => {
        reaching_classes!(@push $head $acc [$($doc)*] {
            /// Defaults: the designed `k = 20`, `alpha = 0.5` (`smc.paper_design()`).
            PowerRate = PowerRate(k = None, alpha = None)
                (k: Option<f64>, alpha: Option<f64>)
                => ReachingSpec::PowerRate {
                    k: k.unwrap_or_else(smc_core::spec::defaults::k),
                    alpha: alpha.unwrap_or_else(smc_core::spec::defaults::alpha),
                };
                get {
                    /// The gain `k`, units of `s^(1-alpha)` per second.
                    k: f64,
                    /// The exponent `alpha`, in (0, 1).
                    alpha: f64,
                } {
                /// Finite reaching time (s) of `s' = -rate(s)` from `s0`,
                /// `|s0|^(1-alpha) / (k (1-alpha))`; elementwise for an array.
                fn reaching_time<'py>(
                    slf: PyRef<'_, Self>,
                    py: Python<'py>,
                    s0: &Bound<'py, PyAny>,
                ) -> PyResult<Bound<'py, PyAny>> {
                    match slf.as_super().spec {
                        ReachingSpec::PowerRate { k, alpha } => {
                            let law = smc_core::reaching::PowerRate::new(k, alpha).map_err(param_err)?;
                            map_float_or_array(py, "s0", s0, move |v| law.reaching_time(v))
                        }
                        _ => Err(crate::convert::value_error("not a power rate law")),
                    }
                }
            }
        } $rest);
    };
    // a formula's text and parameters (keywords or a dict), and its checks
    ($head:tt $acc:tt $doc:tt FormulaRate $fields:tt $rest:tt) => {
        reaching_classes!(@push $head $acc [] {
            /// A reaching law written as a formula in `s`, for example the adaptive
            /// power rate
            /// `FormulaRate("k*abs(s)^(0.5 + 0.4*tanh(abs(s)/phi))*sign(s) + q*s", k=20, phi=0.5, q=1)`.
            /// The language: numbers, `s`, the parameters, `+ - * / ^` (or `**`,
            /// right-associative; `-s^2` is `-(s^2)`), and `abs`, `sign` (0 at 0),
            /// `sat` (clamp to [-1, 1]), `sqrt`, `cbrt`, `exp`, `ln`, `tanh`,
            /// `atan`, `min`, `max`, `pow`; no comparisons or conditionals. The
            /// parameters are given as keywords or as the dict `params` (at most 12;
            /// every one must occur). It is compiled in Rust (no Python runs while
            /// it is evaluated), runs wherever a shipped law runs (`simulate`, the
            /// Monte Carlo, sweeps by `reaching.<name>`, executors, `to_rust`), and
            /// is checked when it is made: `rate(0) = 0`, and over
            /// `s = ±1e-9 ... ±1e6` `rate(s)` is finite and has the sign of `s`.
            FormulaRate = FormulaRate formula("s"); {}
        } $rest);
    };
    ($head:tt $acc:tt $doc:tt $V:ident $fields:tt $rest:tt) => {
        reaching_classes!(@derive $head $acc $doc $V $fields $rest);
    };
}

smc_core::reaching_table!(reaching_classes {
    @entry {
        base ReachingLaw(ReachingSpec);
        members(frozen);
        new |spec| ReachingLaw::build(spec);
        from_json "The law described by JSON text (as `to_json` gives).",
            object reaching_object = |spec| ReachingLaw::build(spec);
        register register_reaching;
        methods {
            /// `rate(s)`, elementwise for an array.
            fn rate<'py>(&self, py: Python<'py>, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                let law = self.law;
                map_float_or_array(py, "s", s, move |v| law.rate(v))
            }
            /// `rate(s)`, elementwise for an array.
            fn __call__<'py>(&self, py: Python<'py>, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                self.rate(py, s)
            }
            /// `a + b`: the law `rate_a(s) + rate_b(s)`, a `FormulaRate`
            /// (`ReachingLaw.sum(a, b)`).
            fn __add__(&self, py: Python<'_>, other: PyRef<'_, ReachingLaw>) -> PyResult<Py<PyAny>> {
                law_sum(py, &[self.spec, other.spec], 0.0)
            }
            /// The law `rate(s) = sum_i rate_i(s) + q s` of `laws` and a linear
            /// term (`q` in 1/s; none when 0), as one `FormulaRate`: each shipped
            /// law is written as the formula of its own operations, its
            /// parameters named `name_i` for the `i`-th law (`k_1`, `eps_2`,
            /// sweepable as `reaching.k_1`), the linear gain `q`. A sum of laws
            /// with `Sign` or `Smooth` switching is their sum bit for bit, with
            /// `Tanh` or `Saturation` to rounding. A law with a formula
            /// switching function cannot join (write one formula instead).
            #[staticmethod]
            #[pyo3(signature = (*laws, q = 0.0))]
            fn sum(py: Python<'_>, laws: Vec<PyRef<'_, ReachingLaw>>, q: f64) -> PyResult<Py<PyAny>> {
                let specs: Vec<ReachingSpec> = laws.iter().map(|l| l.spec).collect();
                law_sum(py, &specs, q)
            }
        }

    } []
});

// ---------------------------------------------------------------------------
// Formulas

/// The formula `expr` with the parameters of the dict `params` and the
/// keywords `kwargs` (not both naming one), checked for its text and
/// parameters.
pub(crate) fn formula_of(
    expr: &str,
    params: Option<&Bound<'_, PyDict>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Formula> {
    let mut p = Params::EMPTY;
    for (key, value) in params.into_iter().chain(kwargs).flat_map(|d| d.iter()) {
        let name: String = key
            .extract()
            .map_err(|_| crate::convert::value_error("formula parameter names must be strings"))?;
        let v: f64 = value.extract().map_err(|_| {
            crate::convert::value_error(format!("formula parameter `{name}` must be a number"))
        })?;
        if p.get(&name).is_some() {
            return Err(crate::convert::value_error(format!(
                "formula parameter `{name}` is given twice (in `params` and as a keyword)"
            )));
        }
        p.push(&name, v).map_err(|e| {
            let why = match e.fault {
                Fault::TooManyParameters => format!("at most {MAX_PARAMS} parameters"),
                Fault::NonFiniteParameter(_) => "must be finite".to_owned(),
                _ => format!("a name is an identifier of at most {MAX_NAME} bytes"),
            };
            crate::convert::value_error(format!("formula parameter `{name}`: {why}"))
        })?;
    }
    let text = Text::new(expr).map_err(|e| crate::convert::value_error(format!("formula: {e}")))?;
    Ok(Formula {
        expr: text,
        params: p,
    })
}

/// The error of building the formula `f` in `var`, with its text, the part
/// at fault and the names it may use.
pub(crate) fn formula_err(f: &Formula, var: &str, e: ParamError) -> PyErr {
    let ParamError::Formula(fe) = e else {
        return param_err(e);
    };
    let text = f.expr.as_str();
    let names: Vec<&str> = f.params.iter().map(|(n, _)| n).collect();
    let param = |i: u8| names.get(usize::from(i)).copied().unwrap_or("?");
    let part = text
        .get(usize::from(fe.start)..usize::from(fe.end))
        .filter(|p| !p.is_empty());
    let why = match fe.fault {
        Fault::UnknownName => format!(
            "unknown name `{}`; the variable is `{var}` and the parameters are {}",
            part.unwrap_or("?"),
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(", ")
            }
        ),
        Fault::UnknownFunction => format!(
            "unknown function `{}`; the functions are {}",
            part.unwrap_or("?"),
            smc_core::formula::FUNCTIONS.join(", ")
        ),
        Fault::UnusedParameter(i) => format!("parameter `{}` does not occur in it", param(i)),
        Fault::BadParameterName(i) => format!(
            "parameter `{}`: a name is an identifier, and not the variable `{var}`",
            param(i)
        ),
        _ => match part {
            Some(p) => format!("{} at `{p}`", fe.fault),
            None => fe.fault.to_string(),
        },
    };
    crate::convert::value_error(format!("formula `{text}`: {why}"))
}

/// The sum of `laws` and `q s` as a `FormulaRate` object.
fn law_sum(py: Python<'_>, laws: &[ReachingSpec], q: f64) -> PyResult<Py<PyAny>> {
    if !q.is_finite() {
        return Err(crate::convert::value_error("`q` must be finite"));
    }
    let spec = ReachingSpec::sum(laws, q).map_err(param_err)?;
    reaching_object(py, spec)
}

/// The text of the formula `f` of a member's spec (empty for none).
pub(crate) fn formula_expr(f: Option<Formula>) -> String {
    f.map(|f| f.expr.as_str().to_owned()).unwrap_or_default()
}

/// The parameters of the formula `f` of a member's spec as a dict, in
/// their order (empty for none).
pub(crate) fn formula_params(py: Python<'_>, f: Option<Formula>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (n, v) in f.iter().flat_map(|f| f.params.iter()) {
        d.set_item(n, v)?;
    }
    Ok(d)
}

// ---------------------------------------------------------------------------
// The families, as the Python package and its tests see them

/// `{base class name: [(member class name, example JSON), ...]}` for every
/// family of `smc_core::spec` that has Python classes, from the family
/// tables themselves: `smc/__init__.py` exports the members by these names
/// and `python/tests/test_families.py` checks that each has a class, a
/// stub entry and (where the base reads JSON) a JSON round trip.
pub fn families(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    use motor_plant::controllers::{EstimatorSpec, ObserverSpec};
    /// Each member's class name (its name in the table, plus the
    /// family's `suffix`) and example.
    fn members<S: serde::Serialize>(
        examples: impl Iterator<Item = S>,
        name: impl Fn(&S) -> &'static str,
        suffix: &str,
    ) -> PyResult<Vec<(String, String)>> {
        examples
            .map(|s| Ok((format!("{}{suffix}", name(&s)), to_json(&s)?)))
            .collect()
    }
    let d = pyo3::types::PyDict::new(py);
    d.set_item(
        "SwitchingFunction",
        members(SwitchingSpec::examples(), SwitchingSpec::name, "")?,
    )?;
    d.set_item(
        "ReachingLaw",
        members(ReachingSpec::examples(), ReachingSpec::name, "")?,
    )?;
    d.set_item(
        "Differentiator",
        members(EstimatorSpec::examples(), EstimatorSpec::name, "")?,
    )?;
    d.set_item(
        "EncoderObserver",
        members(ObserverSpec::examples(), ObserverSpec::name, "Observer")?,
    )?;
    Ok(d)
}
