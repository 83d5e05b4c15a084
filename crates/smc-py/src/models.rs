//! The nominal model and the FOPDT as value classes: the model a
//! controller is designed on, and the identified motor it comes from.

use motor_plant::ModelSpec;
use pyo3::prelude::*;
use pyo3::types::PyType;
use smc_core::{Fopdt as CoreFopdt, NominalModel as CoreModel};

use crate::convert::param_err;
use crate::family::{py_family, py_methods};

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
    get model {
        /// `An`, 1/s.
        an: f64,
        /// `Bn`, 1/s^2.
        bn: f64,
        /// `Cn`, krpm/(V s^2).
        cn: f64,
    }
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

py_methods! {
impl Fopdt {
    get fopdt {
        /// Gain, krpm/V.
        k: f64,
        /// Dead time, s.
        td: f64,
        /// Time constant, s.
        t: f64,
    }
    #[new]
    #[pyo3(signature = (k = None, td = None, t = None))]
    fn new(py: Python<'_>, k: Option<f64>, td: Option<f64>, t: Option<f64>) -> PyResult<Self> {
        let p = CoreFopdt::<f64>::paper();
        let fopdt = CoreFopdt::new(k.unwrap_or(p.k), td.unwrap_or(p.td), t.unwrap_or(p.t))
            .map_err(param_err)?;
        crate::convert::warn_gain_unit(py, "k", fopdt.k)?;
        Ok(Self { fopdt })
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
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (f64, f64, f64))> {
        let f = slf.get().fopdt;
        Ok((slf.get_type().into_any(), (f.k, f.td, f.t)))
    }
}
}
