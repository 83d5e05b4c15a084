//! Switching functions, reaching laws, sliding surfaces and the nominal
//! model: small value classes, evaluated elementwise on floats or numpy
//! arrays.

use motor_plant::ModelSpec;
use motor_plant::controllers::{AnyReaching, AnySwitching, ReachingSpec, SwitchingSpec};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use smc_core::Error as ParamError;
use smc_core::formula::{Fault, Formula, MAX_NAME, MAX_PARAMS, Params, Text};
use smc_core::reaching::ReachingLaw as _;
use smc_core::surface::{LinearSurface as CoreLinear, PidSurface as CorePid, PidSurfaceState};
use smc_core::surface::{SlidingSurface, Windup};
use smc_core::switching::SwitchingFunction as CoreSwitching;
use smc_core::{Fopdt as CoreFopdt, NominalModel as CoreModel};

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
    FormulaSwitching = FormulaSwitching; {
        #[new]
        #[pyo3(signature = (expr, params = None, **kwargs))]
        fn new(
            expr: &str,
            params: Option<&Bound<'_, PyDict>>,
            kwargs: Option<&Bound<'_, PyDict>>,
        ) -> PyResult<PyClassInitializer<Self>> {
            let f = formula_of(expr, params, kwargs)?;
            let spec = SwitchingSpec::FormulaSwitching { expr: f.expr, params: f.params };
            spec.build().map_err(|e| formula_err(&f, "x", e))?;
            Ok(PyClassInitializer::from(SwitchingFunction::build(spec)?).add_subclass(Self))
        }
        /// The formula's text.
        #[getter]
        fn expr(slf: PyRef<'_, Self>) -> String {
            formula_expr(slf.as_super().spec.as_formula())
        }
        /// The parameters, by name.
        #[getter]
        fn params<'py>(slf: PyRef<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
            formula_params(slf.py(), slf.as_super().spec.as_formula())
        }
    }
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

py_family! {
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

    /// Constant rate `rate(s) = eps w(s)` (Gao and Hung): `eps > 0` in units of
    /// `s` per second, `switching` defaults to `Sign()`.
    ConstantRate = ConstantRate(eps, switching = None)
        (eps: f64, switching: Option<PyRef<'_, SwitchingFunction>>)
        => ReachingSpec::ConstantRate { eps, switching: switching_spec(switching) }; {}

    /// Exponential `rate(s) = eps w(s) + q s`: `eps > 0` (units of `s`/s),
    /// `q > 0` (1/s), `switching` defaults to `Sign()`.
    Exponential = Exponential(eps, q, switching = None)
        (eps: f64, q: f64, switching: Option<PyRef<'_, SwitchingFunction>>)
        => ReachingSpec::Exponential { eps, q, switching: switching_spec(switching) }; {}

    /// The power rate law of the paper, `rate(s) = k |s|^alpha sign(s)`
    /// (Eq. 21): `k > 0` (units of `s^(1-alpha)` per second), `0 < alpha < 1`.
    /// Defaults: the designed `k = 20`, `alpha = 0.5` (`smc.paper_design()`).
    PowerRate = PowerRate(k = None, alpha = None)
        (k: Option<f64>, alpha: Option<f64>)
        => ReachingSpec::PowerRate {
            k: k.unwrap_or_else(smc_core::spec::defaults::k),
            alpha: alpha.unwrap_or_else(smc_core::spec::defaults::alpha),
        }; {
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

    /// Double power `rate(s) = k1 |s|^alpha1 sign(s) + k2 |s|^alpha2 sign(s)`:
    /// `k1, k2 > 0`, `alpha1 > 1`, `0 < alpha2 < 1`.
    DoublePower = DoublePower(k1, alpha1, k2, alpha2)
        (k1: f64, alpha1: f64, k2: f64, alpha2: f64)
        => ReachingSpec::DoublePower { k1, alpha1, k2, alpha2 }; {}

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
    FormulaRate = FormulaRate; {
        #[new]
        #[pyo3(signature = (expr, params = None, **kwargs))]
        fn new(
            expr: &str,
            params: Option<&Bound<'_, PyDict>>,
            kwargs: Option<&Bound<'_, PyDict>>,
        ) -> PyResult<PyClassInitializer<Self>> {
            let f = formula_of(expr, params, kwargs)?;
            let spec = ReachingSpec::FormulaRate { expr: f.expr, params: f.params };
            spec.build().map_err(|e| formula_err(&f, "s", e))?;
            Ok(PyClassInitializer::from(ReachingLaw::build(spec)?).add_subclass(Self))
        }
        /// The formula's text.
        #[getter]
        fn expr(slf: PyRef<'_, Self>) -> String {
            formula_expr(slf.as_super().spec.as_formula())
        }
        /// The parameters, by name.
        #[getter]
        fn params<'py>(slf: PyRef<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
            formula_params(slf.py(), slf.as_super().spec.as_formula())
        }
    }
}

// ---------------------------------------------------------------------------
// Formulas

/// The formula `expr` with the parameters of the dict `params` and the
/// keywords `kwargs` (not both naming one), checked for its text and
/// parameters.
fn formula_of(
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
fn formula_err(f: &Formula, var: &str, e: ParamError) -> PyErr {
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
fn formula_expr(f: Option<Formula>) -> String {
    f.map(|f| f.expr.as_str().to_owned()).unwrap_or_default()
}

/// The parameters of the formula `f` of a member's spec as a dict, in
/// their order (empty for none).
fn formula_params(py: Python<'_>, f: Option<Formula>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (n, v) in f.iter().flat_map(|f| f.params.iter()) {
        d.set_item(n, v)?;
    }
    Ok(d)
}

// ---------------------------------------------------------------------------
// Sliding surfaces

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

// ---------------------------------------------------------------------------
// Nominal model and FOPDT

/// The nominal model `Cn / (s^2 + An s + Bn)` from armature voltage (V) to
/// speed in model units (krpm): `an >= 0` (1/s), `bn >= 0` (1/s^2), `cn > 0`
/// (krpm/(V s^2)). `NominalModel.paper()` (the default everywhere) is
/// computed from the paper's FOPDT; `paper_printed()` has the printed
/// `An = 118.1663` (docs/PAPER.md, E9).
#[pyclass(module = "smc._native", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct NominalModel {
    /// The plain-data form.
    pub spec: ModelSpec,
    /// The validated model.
    pub model: CoreModel<f64>,
}

impl NominalModel {
    /// From the plain-data form, validated.
    pub fn from_spec(spec: ModelSpec) -> PyResult<Self> {
        Ok(Self {
            model: spec.model().map_err(param_err)?,
            spec,
        })
    }
}

py_family! {
    class NominalModel(ModelSpec) { field spec }
    from_json "The model described by JSON text.",
        object model_object = |spec| NominalModel::from_spec(spec);
    repr(m) Ok(format!(
        "NominalModel(an={:?}, bn={:?}, cn={:?})",
        m.model.an, m.model.bn, m.model.cn
    ));
    methods {
    #[new]
    #[pyo3(signature = (an, bn, cn))]
    fn new(an: f64, bn: f64, cn: f64) -> PyResult<Self> {
        Self::from_spec(ModelSpec::Coefficients { an, bn, cn })
    }
    /// The paper's model computed from `(k, Td, T) = (0.822, 0.009, 0.1418)`.
    #[classmethod]
    fn paper(_cls: &Bound<'_, PyType>) -> PyResult<Self> {
        Self::from_spec(ModelSpec::Paper)
    }
    /// The coefficients as printed in the paper (`An = 118.1663`, docs/PAPER.md, E9).
    #[classmethod]
    fn paper_printed(_cls: &Bound<'_, PyType>) -> PyResult<Self> {
        Self::from_spec(ModelSpec::PaperPrinted)
    }
    /// The model of an FOPDT `k e^(-td s)/(t s + 1)` with the dead time
    /// replaced by a lag (Eq. 42): `k` krpm/V, `td`, `t` in s.
    #[classmethod]
    #[pyo3(signature = (k, td, t))]
    fn from_fopdt(_cls: &Bound<'_, PyType>, k: f64, td: f64, t: f64) -> PyResult<Self> {
        let m = Self::from_spec(ModelSpec::FromFopdt { k, td, t })?;
        crate::convert::warn_gain_unit(_cls.py(), "k", k)?;
        Ok(m)
    }
    /// `An`, 1/s.
    #[getter]
    fn an(&self) -> f64 {
        self.model.an
    }
    /// `Bn`, 1/s^2.
    #[getter]
    fn bn(&self) -> f64 {
        self.model.bn
    }
    /// `Cn`, krpm/(V s^2).
    #[getter]
    fn cn(&self) -> f64 {
        self.model.cn
    }
    /// Steady-state gain `Cn / Bn`, krpm/V (`inf` for `Bn = 0`).
    fn dc_gain(&self) -> f64 {
        self.model.dc_gain()
    }
    /// The poles as complex numbers.
    fn poles(&self) -> (num_complex_pair::C, num_complex_pair::C) {
        let (re1, re2, im) = self.model.poles();
        if im == 0.0 {
            ((re1, 0.0).into(), (re2, 0.0).into())
        } else {
            ((re1, im).into(), (re2, -im).into())
        }
    }
    /// `(num, den)` coefficient lists of the transfer function, highest
    /// power first: `([cn], [1, an, bn])`.
    fn transfer_function(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![self.model.cn], vec![1.0, self.model.an, self.model.bn])
    }
    }
}

/// Complex numbers for `poles`, converted by pyo3 to Python `complex`.
mod num_complex_pair {
    use pyo3::prelude::*;
    use pyo3::types::PyComplex;

    /// A complex number `(re, im)`.
    pub struct C(f64, f64);

    impl From<(f64, f64)> for C {
        fn from((re, im): (f64, f64)) -> Self {
            C(re, im)
        }
    }

    impl<'py> IntoPyObject<'py> for C {
        type Target = PyComplex;
        type Output = Bound<'py, PyComplex>;
        type Error = std::convert::Infallible;
        fn into_pyobject(self, py: Python<'py>) -> Result<Self::Output, Self::Error> {
            Ok(PyComplex::from_doubles(py, self.0, self.1))
        }
    }
}

/// A first-order-plus-dead-time model `k e^(-td s) / (t s + 1)`: gain `k`
/// (krpm/V), dead time `td` and time constant `t` (s), all positive.
/// `Fopdt()` is the paper's motor (0.822, 0.009, 0.1418).
#[pyclass(module = "smc._native", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct Fopdt {
    /// The validated model.
    pub fopdt: CoreFopdt<f64>,
}

#[pymethods]
impl Fopdt {
    #[new]
    #[pyo3(signature = (k = None, td = None, t = None))]
    fn new(py: Python<'_>, k: Option<f64>, td: Option<f64>, t: Option<f64>) -> PyResult<Self> {
        let p = CoreFopdt::<f64>::paper();
        let fopdt = CoreFopdt::new(k.unwrap_or(p.k), td.unwrap_or(p.td), t.unwrap_or(p.t))
            .map_err(param_err)?;
        crate::convert::warn_gain_unit(py, "k", fopdt.k)?;
        Ok(Self { fopdt })
    }
    /// Gain, krpm/V.
    #[getter]
    fn k(&self) -> f64 {
        self.fopdt.k
    }
    /// Dead time, s.
    #[getter]
    fn td(&self) -> f64 {
        self.fopdt.td
    }
    /// Time constant, s.
    #[getter]
    fn t(&self) -> f64 {
        self.fopdt.t
    }
    /// The nominal model with the dead time replaced by a lag (Eq. 42).
    fn nominal_model(&self) -> PyResult<NominalModel> {
        NominalModel::from_spec(ModelSpec::FromFopdt {
            k: self.fopdt.k,
            td: self.fopdt.td,
            t: self.fopdt.t,
        })
    }
    /// Ziegler-Nichols PID gains `(kp, ki, kd)` in the parallel form (V/krpm,
    /// V/(krpm s), V s/krpm); `method` is `"ultimate_gain"` or
    /// `"reaction_curve"`.
    #[pyo3(signature = (method = "ultimate_gain"))]
    fn ziegler_nichols(&self, method: &str) -> PyResult<(f64, f64, f64)> {
        use smc_core::tuning::{ZnRule, reaction_curve, ultimate_gain};
        let g = match method {
            "ultimate_gain" => ultimate_gain(&self.fopdt, ZnRule::Pid),
            "reaction_curve" => reaction_curve(&self.fopdt, ZnRule::Pid),
            _ => {
                return Err(crate::convert::value_error(
                    "`method` must be 'ultimate_gain' or 'reaction_curve'",
                ));
            }
        }
        .map_err(param_err)?
        .parallel();
        Ok((g.kp, g.ki, g.kd))
    }
    /// The ultimate point `(ku V/krpm, pu s)` of the FOPDT in a P loop.
    fn ultimate_point(&self) -> PyResult<(f64, f64)> {
        let u = smc_core::tuning::ultimate_point(&self.fopdt).map_err(param_err)?;
        Ok((u.ku, u.pu))
    }
    fn __repr__(&self) -> String {
        format!(
            "Fopdt(k={:?}, td={:?}, t={:?})",
            self.fopdt.k, self.fopdt.td, self.fopdt.t
        )
    }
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
