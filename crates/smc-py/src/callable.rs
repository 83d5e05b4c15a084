//! A reaching law given as a Python callable: the slow path for what a
//! formula cannot say. The law calls back into Python at every step, so it
//! runs where Python is (the object's `step` and `smc.simulate`, which keep
//! the interpreter for the run) and nowhere else: it has no plain-data form,
//! so JSON, pickling, the Monte Carlo, sweeps, executor shards and the
//! firmware export refuse a controller that holds one, naming `reaching`.
//! Here too is what a controller object steps ([`Stepper`]): the controller
//! of its plain data, or one with such a law.

use std::sync::{Arc, Mutex};

use motor_plant::controllers::{ControllerSetup, ControllerSpec};
use pyo3::prelude::*;
use smc_core::formula::CHECK_GRID;
use smc_core::spec::{AnyEstimator, AnyFloat, AnySwitching};
use smc_core::{
    Controller as CoreController, Discretisation, Measurement, ReachingLaw, ReachingTerm,
    Reference, SecondOrderSmc, Smc,
};

use crate::convert::{param_err, type_error, value_error};

/// A reaching law `s' = -rate(s)` given as a Python callable `func(s) ->
/// float` (`s` in the controller's units, the rate in units of `s` per
/// second), for `Reaching2Smc(reaching=...)` and `SmcReaching(reaching=...)`.
/// Checked when it is built as a formula law is: on a grid of `s` from
/// ±1e-9 to ±1e6 and at 0 the value must be a finite float, 0 at 0, with
/// the sign of `s` (`ValueError` naming `reaching` and the failing `s`).
///
/// It is the slow path: each step calls `func` (several times the cost of
/// the same law as a `FormulaRate`: `benches/callable_law.py`), and the law
/// has no plain-data form. A controller holding one
/// steps (`step`) and runs in `smc.simulate` (explicit discretisation, f64,
/// without an encoder observer, shaper or supervision); `to_json`,
/// pickling, `smc.montecarlo`, sweeps, executors and `to_rust` refuse it
/// with a `ValueError` naming `reaching`. An exception raised by `func`
/// during a step is raised by that `step` (or `smc.simulate`), the command
/// of that step being the controller's fault output. Write the law as
/// `smc.FormulaRate` to run it everywhere at native speed.
#[pyclass(module = "smc._native", frozen)]
#[derive(Debug, Clone)]
pub struct CallableRate {
    func: Arc<Py<PyAny>>,
    name: String,
}

impl CallableRate {
    /// `func` as a law, checked (see the class docs).
    pub fn checked(func: Bound<'_, PyAny>, name: Option<String>) -> PyResult<Self> {
        if !func.is_callable() {
            return Err(type_error(format!(
                "`reaching`: a CallableRate takes a callable rate(s) -> float, not {}",
                crate::convert::type_name(&func)
            )));
        }
        let name = match name {
            Some(n) => n,
            None => func
                .getattr("__name__")
                .and_then(|n| n.extract::<String>())
                .unwrap_or_else(|_| "rate".to_owned()),
        };
        let call = |s: f64| -> PyResult<f64> {
            let v = func.call1((s,)).map_err(|e| {
                let msg = format!("`reaching`: {name}({s:e}) raised: {e}");
                value_error(msg)
            })?;
            v.extract::<f64>().map_err(|_| {
                value_error(format!(
                    "`reaching`: {name}({s:e}) returned {}, not a float",
                    crate::convert::type_name(&v)
                ))
            })
        };
        let at_zero = call(0.0)?;
        if at_zero != 0.0 {
            return Err(value_error(format!(
                "`reaching`: {name}(0) = {at_zero:e}; a reaching law is 0 at s = 0"
            )));
        }
        for s in CHECK_GRID.iter().flat_map(|&g| [g, -g]) {
            let v = call(s)?;
            if !v.is_finite() || v.signum() != s.signum() || v == 0.0 {
                return Err(value_error(format!(
                    "`reaching`: {name}({s:e}) = {v:e}; a reaching law is finite and has the \
                     sign of s (so that V = s^2/2 decreases)"
                )));
            }
        }
        Ok(Self {
            func: Arc::new(func.unbind()),
            name,
        })
    }
}

#[pymethods]
impl CallableRate {
    #[new]
    #[pyo3(signature = (func, *, name = None))]
    fn new(func: Bound<'_, PyAny>, name: Option<String>) -> PyResult<Self> {
        Self::checked(func, name)
    }

    /// `rate(s)`, by the callable.
    fn rate(&self, py: Python<'_>, s: f64) -> PyResult<f64> {
        self.func.bind(py).call1((s,))?.extract()
    }

    /// The callable.
    #[getter]
    fn func(&self, py: Python<'_>) -> Py<PyAny> {
        self.func.clone_ref(py)
    }

    /// The law's name (the callable's `__name__` unless given).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f = self.func.bind(py).repr()?;
        Ok(format!("CallableRate({f}, name={:?})", self.name))
    }

    fn __reduce__(&self) -> PyResult<()> {
        Err(value_error(UNPLAIN))
    }
}

/// The refusal of a `with_*` method for a law given as a Python callable.
pub const CALLABLE_BARE: &str = "`reaching`: a controller whose law is a Python callable steps \
     in f64 without an encoder observer, set-point shaper or supervision (the slow path); write \
     the law as smc.FormulaRate for those";

/// The refusal of every path that needs a law as data.
pub const UNPLAIN: &str = "`reaching`: a law given as a Python callable (CallableRate) has no \
     plain-data form; it runs in step() and smc.simulate only. Write it as smc.FormulaRate to \
     use JSON, pickling, the Monte Carlo, sweeps, executors or the export";

/// The `Controller<f64>` of an enum whose variants each hold one, by
/// dispatch to the variant's.
macro_rules! dispatch_controller {
    ($Enum:ident: $($V:ident),+) => {
        impl CoreController<f64> for $Enum {
            fn step(
                &mut self,
                reference: &Reference<f64>,
                measurement: &Measurement<f64>,
            ) -> smc_core::Output<f64> {
                match self {
                    $( $Enum::$V(c) => c.step(reference, measurement), )+
                }
            }
            fn applied(&mut self, u: f64) {
                match self {
                    $( $Enum::$V(c) => c.applied(u), )+
                }
            }
            fn reset(&mut self) {
                match self {
                    $( $Enum::$V(c) => c.reset(), )+
                }
            }
            fn dt(&self) -> f64 {
                match self {
                    $( $Enum::$V(c) => c.dt(), )+
                }
            }
            fn u_max(&self) -> f64 {
                match self {
                    $( $Enum::$V(c) => c.u_max(), )+
                }
            }
        }
    };
}

/// The law inside a controller: each `rate` a call into Python. An
/// exception, or a result that is not a float, gives NaN (which the
/// controller's fault policy turns into its fault output) and is kept for
/// the caller to raise ([`PyRate::take_error`]).
#[derive(Debug)]
pub struct PyRate {
    func: Arc<Py<PyAny>>,
    error: Mutex<Option<PyErr>>,
}

impl Clone for PyRate {
    /// The same callable, without the error of the original.
    fn clone(&self) -> Self {
        Self {
            func: Arc::clone(&self.func),
            error: Mutex::new(None),
        }
    }
}

impl PyRate {
    /// The first error raised since the last call, if any.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }
}

impl ReachingLaw<f64> for PyRate {
    fn rate(&self, s: f64) -> f64 {
        Python::attach(|py| {
            match self
                .func
                .bind(py)
                .call1((s,))
                .and_then(|v| v.extract::<f64>())
            {
                Ok(v) => v,
                Err(e) => {
                    if let Ok(mut slot) = self.error.lock()
                        && slot.is_none()
                    {
                        *slot = Some(e);
                    }
                    f64::NAN
                }
            }
        })
    }
}

/// The controllers a callable law can be part of, with their `y'`
/// estimator.
// one per controller object, held inline
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum CallableController {
    /// `Reaching2Smc`.
    SecondOrder(
        smc_core::WithEstimator<
            SecondOrderSmc<f64, ReachingTerm<PyRate>, AnySwitching>,
            AnyEstimator,
        >,
    ),
    /// `SmcReaching`.
    FirstOrder(smc_core::WithEstimator<Smc<f64, PyRate>, AnyEstimator>),
}

impl CallableController {
    /// `setup`'s controller with the reaching law `rate` in place of the
    /// setup's: a `Reaching2Smc` or `SmcReaching`, explicit, in f64, with the
    /// setup's estimator (the observer, shaper and supervision, which a
    /// controller object with a callable law refuses to take, are not
    /// read). `ValueError` naming `discretisation`, `reaching` or the
    /// parameter that does not build.
    pub fn build(setup: &ControllerSetup, rate: &CallableRate) -> PyResult<Self> {
        if setup.controller.discretisation() != Some(Discretisation::Explicit) {
            return Err(value_error(
                "`discretisation`: a law given as a Python callable runs in the explicit \
                 discretisation only (its implicit step is not known)",
            ));
        }
        let model = setup.model.model().map_err(param_err)?;
        let (dt, u_max) = (setup.dt, setup.u_max);
        let est = setup.estimator.build(dt).map_err(param_err)?;
        let law = law_of(rate);
        let ctrl = match (setup.controller, setup.controller.second_order()) {
            (ControllerSpec::Reaching2Smc { .. }, Some(p)) => {
                let w = p.switching(model.cn, dt).map_err(param_err)?;
                Self::SecondOrder(smc_core::WithEstimator::new(
                    smc_core::SecondOrderSmc::new(
                        p.config(&model, dt, u_max).map_err(param_err)?,
                        smc_core::ReachingTerm(law),
                        w.build().map_err(param_err)?,
                    )
                    .map_err(param_err)?,
                    est,
                ))
            }
            (ControllerSpec::SmcReaching { lc, .. }, _) => {
                Self::FirstOrder(smc_core::WithEstimator::new(
                    smc_core::Smc::new(
                        smc_core::SmcConfig {
                            model,
                            lc,
                            dt,
                            u_max,
                        },
                        law,
                    )
                    .map_err(param_err)?,
                    est,
                ))
            }
            _ => {
                return Err(value_error(
                    "`reaching`: a CallableRate is the law of Reaching2Smc or SmcReaching",
                ));
            }
        };
        Ok(ctrl)
    }

    /// The callable's first error since the last call, if any.
    pub fn take_error(&self) -> Option<PyErr> {
        match self {
            CallableController::SecondOrder(c) => c.inner.term().0.take_error(),
            CallableController::FirstOrder(c) => c.inner.law().take_error(),
        }
    }
}

dispatch_controller!(CallableController: SecondOrder, FirstOrder);

/// The law of `rate` as the controller's.
pub fn law_of(rate: &CallableRate) -> PyRate {
    PyRate {
        func: Arc::clone(&rate.func),
        error: Mutex::new(None),
    }
}

/// What a controller object steps.
// held inline as the specs are; one per Python object
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Stepper {
    /// Built from the plain-data setup.
    Data(AnyFloat),
    /// With a reaching law given as a Python callable.
    Callable(CallableController),
}

dispatch_controller!(Stepper: Data, Callable);
