//! The arguments the controller classes' constructors share: the nominal
//! model, sample period, input limit and `y'` estimator (`Common`), the
//! surface gains, the discretisation, and the reaching law given as data
//! or as a Python callable (`LawArg`).

use motor_plant::ModelSpec;
use motor_plant::controllers::{
    ControllerSetup, ControllerSpec, EstimatorSpec, ReachingSpec, SurfaceSpec,
};
use pyo3::prelude::*;
use smc_core::Discretisation;

use crate::callable::CallableRate;
use crate::controllers::Controller;
use crate::convert::value_error;
use crate::dynamics::Differentiator;
use crate::laws::ReachingLaw;
use crate::models::NominalModel;

/// The `discretisation` argument: `"explicit"` (the paper's) or
/// `"implicit"` (backward Euler, docs/PAPER.md, section Discretisation).
pub(crate) fn discretisation_arg(name: &str) -> PyResult<Discretisation> {
    Discretisation::from_name(name).ok_or_else(|| {
        value_error(format!(
            "`discretisation` must be 'explicit' or 'implicit', not {name:?}"
        ))
    })
}

/// The parts every controller takes: nominal model, sample period, input
/// limit and derivative estimator.
pub(crate) struct Common<'a, 'py> {
    pub(crate) model: Option<PyRef<'py, NominalModel>>,
    pub(crate) dt: Option<f64>,
    pub(crate) u_max: Option<f64>,
    pub(crate) estimator: Option<PyRef<'a, Differentiator>>,
    /// A reaching law given as a Python callable, in place of the spec's.
    pub(crate) law: Option<CallableRate>,
}

/// The `reaching` argument: a law as data, a `CallableRate`, or any
/// Python callable `rate(s) -> float` (made a `CallableRate`).
#[derive(FromPyObject)]
pub enum LawArg<'py> {
    /// A shipped or formula law.
    Data(PyRef<'py, ReachingLaw>),
    /// A `CallableRate`.
    Callable(PyRef<'py, CallableRate>),
    /// Any other object, which must be callable.
    Other(Bound<'py, PyAny>),
}

impl LawArg<'_> {
    /// The spec of a law as data; for a callable one, a power rate that
    /// does not build (NaN gain), so that no path can run it in place of
    /// the callable unseen.
    pub(crate) fn spec(&self) -> ReachingSpec {
        match self {
            LawArg::Data(l) => l.spec,
            LawArg::Callable(_) | LawArg::Other(_) => ReachingSpec::PowerRate {
                k: f64::NAN,
                alpha: f64::NAN,
            },
        }
    }
    /// The callable law, if this is one (checked as `CallableRate` checks
    /// it).
    pub(crate) fn callable(&self) -> PyResult<Option<CallableRate>> {
        Ok(match self {
            LawArg::Data(_) => None,
            LawArg::Callable(c) => Some((**c).clone()),
            LawArg::Other(f) => {
                // the package's own objects (a switching function is callable
                // too) are never a law given as a callable by accident
                let module = f
                    .get_type()
                    .module()
                    .map(|m| m.to_string())
                    .unwrap_or_default();
                if module == "smc._native" {
                    return Err(crate::convert::type_error(format!(
                        "`reaching` must be a reaching law (a ReachingLaw, a CallableRate or a \
                         function rate(s) -> float), not {}",
                        crate::convert::type_name(f)
                    )));
                }
                Some(CallableRate::checked(f.clone(), None)?)
            }
        })
    }
}

impl Common<'_, '_> {
    pub(crate) fn setup(self, controller: ControllerSpec) -> PyResult<Controller> {
        let mut setup = ControllerSetup::new(controller);
        if let Some(m) = self.model {
            setup.model = m.spec;
        } else {
            setup.model = ModelSpec::Paper;
        }
        if let Some(dt) = self.dt {
            setup.dt = dt;
        }
        if let Some(u_max) = self.u_max {
            setup.u_max = u_max;
        }
        if let Some(est) = self.estimator {
            crate::convert::positive("dt", setup.dt)?;
            setup.estimator = est.estimator_spec(setup.dt)?;
        } else {
            setup.estimator = EstimatorSpec::default();
        }
        match &self.law {
            None => Controller::build(setup),
            Some(law) => Controller::with_callable(setup, law),
        }
    }
}

pub(crate) fn surface(
    kp: Option<f64>,
    ki: Option<f64>,
    kd: Option<f64>,
    beta: Option<f64>,
    on_surface: bool,
) -> SurfaceSpec {
    let d = SurfaceSpec::default();
    SurfaceSpec {
        kp: kp.unwrap_or(d.kp),
        ki: ki.unwrap_or(d.ki),
        kd: kd.unwrap_or(d.kd),
        beta: beta.unwrap_or(d.beta),
        on_surface,
    }
}
