//! The controllers, built from `motor_plant::controllers::ControllerSetup`
//! exactly as the Rust simulation builds them.

use motor_plant::controllers::{ControllerSetup, ControllerSpec, ZnMethod};
use pyo3::prelude::*;
use smc_core::spec::Float;
use smc_core::spec::defaults;
use smc_core::{Controller as CoreController, Measurement, RPM_PER_UNIT, Reference};

use crate::callable::{CallableController, CallableRate, Stepper};
use crate::controller_args::{Common, LawArg, discretisation_arg, surface};
use crate::convert::{param_err, value_error};
use crate::data::{to_json, to_py};
use crate::dynamics::Differentiator;
use crate::family::py_family;
use crate::laws::SwitchingFunction;
use crate::models::NominalModel;
use crate::step_output::StepOutput;

/// Base class of the controllers. Every controller runs at the fixed
/// sample period `dt` (s) and limits its command to `u_max` (V);
/// `step(r, y, y_dot)` takes the reference and the measurement in rpm
/// (rpm/s) and returns a `StepOutput`. Without `y_dot` the controller's
/// `estimator` supplies it. `to_dict()` / `to_json()` give the plain-data
/// setup of motor-plant (model units), which `smc.simulate` and the Monte
/// Carlo build controllers from. `with_float("f32")` gives the same
/// controller built and stepped in f32, as the f32 firmware export builds
/// it.
#[pyclass(module = "smc._native", subclass)]
#[derive(Debug, Clone)]
pub struct Controller {
    /// The plain-data setup; for a law given as a Python callable, the
    /// setup around a reaching law that does not build (read it through
    /// [`Controller::data`], which refuses that one).
    setup: ControllerSetup,
    ctrl: Stepper,
}

impl Controller {
    /// Validates and builds `setup` in its precision.
    pub fn build(setup: ControllerSetup) -> PyResult<Self> {
        Ok(Self {
            ctrl: Stepper::Data(setup.build_any().map_err(param_err)?),
            setup,
        })
    }

    /// `setup`'s controller with the reaching law `rate` in place of the
    /// setup's ([`CallableController::build`]).
    pub fn with_callable(setup: ControllerSetup, rate: &CallableRate) -> PyResult<Self> {
        Ok(Self {
            ctrl: Stepper::Callable(CallableController::build(&setup, rate)?),
            setup,
        })
    }

    /// The plain-data setup (what simulations, studies and exports build
    /// from); a `ValueError` naming `reaching` for a law given as a Python
    /// callable, which has none.
    pub fn data(&self) -> PyResult<ControllerSetup> {
        match self.ctrl {
            Stepper::Data(_) => Ok(self.setup),
            Stepper::Callable(_) => Err(value_error(crate::callable::UNPLAIN)),
        }
    }

    /// The setup a `with_*` method starts from; a `ValueError` naming
    /// `reaching` for a law given as a Python callable.
    fn to_extend(&self) -> PyResult<ControllerSetup> {
        match self.ctrl {
            Stepper::Data(_) => Ok(self.setup),
            Stepper::Callable(_) => Err(value_error(crate::callable::CALLABLE_BARE)),
        }
    }

    /// The controller with a callable law, if this is one.
    pub fn callable(&self) -> Option<&CallableController> {
        match &self.ctrl {
            Stepper::Callable(c) => Some(c),
            Stepper::Data(_) => None,
        }
    }

    /// One step, the callable's error (if it raised) raised.
    fn step_with(
        &mut self,
        reference: &Reference<f64>,
        measurement: &Measurement<f64>,
    ) -> PyResult<StepOutput> {
        let o = match &mut self.ctrl {
            Stepper::Data(c) => c.step(reference, measurement),
            Stepper::Callable(c) => {
                let o = c.step(reference, measurement);
                if let Some(e) = c.take_error() {
                    return Err(e);
                }
                o
            }
        };
        Ok(StepOutput::from(o))
    }
}

/// `motor_plant::export::to_rust` of `setup` with the Python spelling of
/// its arguments; every error a `ValueError` naming the parameter.
pub fn export_rust(
    setup: &ControllerSetup,
    float: &str,
    name: &str,
    form: &str,
) -> PyResult<String> {
    use motor_plant::export::{self, ExportError, Float, Form};
    let err = |e: ExportError| match e {
        ExportError::Invalid(e) => param_err(e),
        e => value_error(e.to_string()),
    };
    let float = Float::parse(float).map_err(param_err)?;
    let form = Form::parse(form).map_err(err)?;
    export::to_rust(setup, float, form, name).map_err(err)
}

py_family! {
    base Controller(ControllerSetup) { field setup, kind(s) &s.controller => ControllerSpec }
    members();
    new |(common, spec)| common.setup(spec);
    to_dict "The plain-data setup, as a dict (model units).",
        to_json "The plain-data setup, as JSON text.";
    from_json "The controller described by JSON text (as `to_json` gives; missing\nfields take the designed defaults).",
        object controller_object = |setup| Controller::build(setup);
    repr(c) Ok(match &c.ctrl {
        Stepper::Data(_) => format!(
            "{}.from_json('{}')",
            Controller::class_name(&c.setup),
            to_json(&c.setup)?
        ),
        Stepper::Callable(_) => format!(
            "<{} with a reaching law given as a Python callable>",
            Controller::class_name(&c.setup)
        ),
    });
    plain(c) match c.ctrl {
        Stepper::Data(_) => Ok(&c.setup),
        Stepper::Callable(_) => Err(value_error(crate::callable::UNPLAIN)),
    };
    copy "A copy with the state as it is: its next `step` gives what the original's\nwould. A controller rebuilt from a pickle or JSON starts at rest.";
    register register_controllers;
    methods {
        get setup {
            /// The sample period, s.
            dt: f64,
            /// The input limit, V.
            u_max: f64,
        }
        /// One control step with reference `r` (rpm), `r_dot` (rpm/s),
        /// `r_ddot` (rpm/s^2) and measurement `y` (rpm), `y_dot` (rpm/s, or
        /// `None` to estimate it). A non-finite input holds the last command
        /// and raises the fault flag (status bit 4), as the Rust contract says.
        /// An exception raised by a reaching law given as a Python callable
        /// (`CallableRate`) is raised here.
        #[pyo3(signature = (r, y, y_dot = None, *, r_dot = 0.0, r_ddot = 0.0))]
        fn step(&mut self, r: f64, y: f64, y_dot: Option<f64>, r_dot: f64, r_ddot: f64) -> PyResult<StepOutput> {
            // rpm -> krpm divided, as the simulation does it
            let k = RPM_PER_UNIT;
            self.step_with(
                &Reference::new(r / k, r_dot / k, r_ddot / k),
                &Measurement {
                    y: y / k,
                    y_dot: y_dot.map(|v| v / k),
                    count: None,
                },
            )
        }
        /// One step on the raw count of the encoder (`count`, the counter's
        /// value this sample, wrapping at its width) with the set point `r`
        /// (rpm, and `r_dot`, `r_ddot`): the controller's encoder observer
        /// (`with_observer`) estimates the speed, behind its supervision
        /// (`with_supervision`) if it has one. Tell it the voltage applied
        /// over the coming period with `applied(u)` (the command itself
        /// when nothing limits it). `ValueError` naming `count` without an
        /// observer.
        #[pyo3(signature = (r, count, *, r_dot = 0.0, r_ddot = 0.0))]
        fn step_count(
            &mut self,
            r: f64,
            count: &Bound<'_, PyAny>,
            r_dot: f64,
            r_ddot: f64,
        ) -> PyResult<StepOutput> {
            let count = crate::convert::u32_arg("count", count, 0)?;
            if self.setup.observer.is_none() {
                return Err(value_error(
                    "`count`: this controller has no encoder observer (with_observer)",
                ));
            }
            let k = RPM_PER_UNIT;
            self.step_with(&Reference::new(r / k, r_dot / k, r_ddot / k), &Measurement::count(count))
        }
        /// Tells the controller the voltage `u` (V) applied over the coming
        /// period (its encoder observer and supervision use it).
        fn applied(&mut self, u: f64) {
            self.ctrl.applied(u);
        }
        /// Back to the freshly built state (the next step is a bumpless start).
        fn reset(&mut self) {
            self.ctrl.reset();
        }
        /// The same controller built in the precision `float`: `"f32"`, as
        /// on a microcontroller with a single-precision FPU (every number
        /// of the setup rounded to the nearest f32 where it reaches a
        /// constructor, as `to_rust("f32")` writes it, and each step's
        /// inputs, in krpm, rounded to f32; its outputs widened exactly),
        /// or `"f64"` (the default). The f32 controller steps bit for bit
        /// like the f32 export's; `smc.simulate` and the scalar Monte Carlo
        /// run it as it is (the batched engine runs f64 only and leaves it
        /// to the scalar path), and `to_json()` names it (`"float": "f32"`).
        /// `ValueError` naming `float`.
        fn with_float(&self, py: Python<'_>, float: &str) -> PyResult<Py<PyAny>> {
            let float = Float::parse(float).map_err(param_err)?;
            controller_object(py, self.to_extend()?.with_float(float))
        }
        /// The precision the controller steps in, `"f64"` or `"f32"`
        /// (`with_float`; the `float` of its plain data).
        #[getter]
        fn precision(&self) -> &'static str {
            self.setup.float.ty()
        }
        /// The same controller with its encoder supervised
        /// (`smc_core::observer::supervision`): each count difference
        /// checked against the largest speed and acceleration the model,
        /// `u_max` and `dmax` allow (an isolated implausible one is a glitch:
        /// ignored and counted), and a stuck count, swapped A/B, persistent
        /// implausible counts or a disturbance estimate beyond
        /// `Cn u_max + dmax` latched as a fault (`fault`, status bit 128
        /// with the fault bit 4) that the fault policy turns into a held,
        /// then zero, command until `clear_fault()`. `dmax` in krpm/s^2
        /// (default the design's, 800). Needs an encoder observer
        /// (`with_observer`); `enabled=False` removes the supervision.
        #[pyo3(signature = (dmax = None, *, enabled = true))]
        fn with_supervision(&self, py: Python<'_>, dmax: Option<f64>, enabled: bool) -> PyResult<Py<PyAny>> {
            let mut setup = self.to_extend()?;
            setup.supervision = enabled.then(|| smc_core::spec::SupervisionSpec {
                dmax: dmax.unwrap_or_else(defaults::dmax),
            });
            controller_object(py, setup)
        }
        /// The same controller with its set point shaped
        /// (`smc_core::setpoint`): it steps on a reference that moves to
        /// the set point `r` within the rate `v_max` (rpm/s) and the
        /// acceleration `a_max` (rpm/s^2) and stops there without passing
        /// it (`r_dot`, `r_ddot` given to `step` are then ignored); the
        /// trajectory starts at the measured (or, with an encoder observer,
        /// the estimated) speed after a reset, a fault or a non-finite set
        /// point, so a restart is bumpless. `Design.shaper()` gives the
        /// limits a design allows. `enabled=False` removes the shaping.
        /// `ValueError` naming `v_max` or `a_max`.
        #[pyo3(signature = (v_max = None, a_max = None, *, enabled = true))]
        fn with_shaper(
            &self,
            py: Python<'_>,
            v_max: Option<f64>,
            a_max: Option<f64>,
            enabled: bool,
        ) -> PyResult<Py<PyAny>> {
            let mut setup = self.to_extend()?;
            setup.shaper = if enabled {
                let (Some(v), Some(a)) = (v_max, a_max) else {
                    return Err(value_error(if v_max.is_none() {
                        "`v_max`: give the rate limit (rpm/s), e.g. from Design.shaper()"
                    } else {
                        "`a_max`: give the acceleration limit (rpm/s^2), e.g. from Design.shaper()"
                    }));
                };
                Some(smc_core::spec::ShaperSpec {
                    v_max: v / RPM_PER_UNIT,
                    a_max: a / RPM_PER_UNIT,
                })
            } else {
                None
            };
            controller_object(py, setup)
        }
        /// The set-point shaper's limits, `{"v_max": rpm/s, "a_max":
        /// rpm/s^2}` (as `with_shaper` takes them; `to_json()` holds them in
        /// krpm/s and krpm/s^2), or `None`.
        #[getter]
        fn shaper(&self) -> Option<std::collections::BTreeMap<&'static str, f64>> {
            self.setup.shaper.map(|s| {
                [("v_max", s.v_max * RPM_PER_UNIT), ("a_max", s.a_max * RPM_PER_UNIT)]
                    .into_iter()
                    .collect()
            })
        }
        /// The encoder supervision's plain-data form (dict), or `None`.
        #[getter]
        fn supervision<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
            self.setup.supervision.map(|s| to_py(py, &s)).transpose()
        }
        /// The latched sensor fault (`"stuck"`, `"implausible"`,
        /// `"disturbance"` or `"reversed"`), or `None`.
        #[getter]
        fn fault(&self) -> Option<&'static str> {
            match &self.ctrl {
                Stepper::Data(c) => c.fault().map(|f| f.name()),
                Stepper::Callable(_) => None,
            }
        }
        /// Clears the latched sensor fault and restarts the loop (the
        /// observer re-initialises on the next count, the controller starts
        /// bumplessly).
        fn clear_fault(&mut self) {
            if let Stepper::Data(c) = &mut self.ctrl {
                c.clear_fault();
            }
        }
        /// The same controller fed by the encoder observer `observer` (a
        /// `TrackingObserver` or `ModelObserver` of this controller's `dt`): in
        /// a simulation whose sensor has the observer's encoder, the controller
        /// then takes its speed and acceleration from the observer, fed with
        /// the raw count and the applied voltage. `None` removes it.
        fn with_observer(
            &self,
            py: Python<'_>,
            observer: Option<PyRef<'_, crate::observers::EncoderObserver>>,
        ) -> PyResult<Py<PyAny>> {
            let mut setup = self.to_extend()?;
            setup.observer = observer.map(|o| o.spec_for(setup.dt)).transpose()?;
            controller_object(py, setup)
        }
        /// Rust source for firmware that builds exactly this controller with
        /// smc-core (`motor_plant::export::to_rust` of its setup, `to_json()`):
        /// its law with every number written out (in `float="f32"` the nearest
        /// f32 of each), its `y'` estimator (stepped with
        /// `Measurement::speed(y)` it estimates `y'` as `step(r, y)` does here)
        /// and its encoder observer (stepped with `Measurement::count(n)`).
        /// Inputs in krpm: this class takes rpm and divides by 1000 first. In
        /// f64 the Rust controller steps bit for bit like this one.
        ///
        /// `form="fn"` (every controller): a function `name() ->
        /// Result<impl Controller<T>, smc_core::Error>`. `form="const"`:
        /// `static` items named `name` in upper case, built by the compiler
        /// with smc-core's const constructors (a bad number fails the build),
        /// which compute the decays of the sample period as the run-time build
        /// does; for `Prrl2Smc`, `Eker2Smc` with `Sign` or
        /// `Tanh`, `Reaching2Smc` with `PowerRate` and `Sign` or `Tanh`, the
        /// `FilteredDifference` estimator, no observer or the
        /// `ModelObserver`, with or without the set-point shaper. `ValueError` naming `float`, `form` (what has no
        /// const constructor), `name` (not an identifier, or a Rust keyword),
        /// the number that overflows f32, or one that f32 loses (as
        /// `with_float("f32")` names it: a `dt` that rounds to 0).
        #[pyo3(signature = (float = "f32", name = "controller", form = "fn"))]
        fn to_rust(&self, float: &str, name: &str, form: &str) -> PyResult<String> {
            export_rust(&self.data()?, float, name, form)
        }
        /// Live re-tuning of the encoder observer's bandwidth (rad/s): its
        /// gains become those of an observer built at `bandwidth`, its
        /// estimate is kept (no restart), and the remaining error decays at
        /// the new rate; `observer` and `to_json()` show the new bandwidth.
        /// `ValueError` naming `bandwidth` (nothing changes), or `observer`
        /// when the controller has none.
        fn set_observer_bandwidth(&mut self, bandwidth: f64) -> PyResult<()> {
            match &mut self.ctrl {
                Stepper::Data(c) => c.set_observer_bandwidth(bandwidth).map_err(param_err)?,
                Stepper::Callable(_) => return Err(value_error(
                    "`observer`: the controller has no encoder observer to re-tune",
                )),
            }
            self.setup.observer = self.setup.observer.map(|o| o.with_bandwidth(bandwidth));
            Ok(())
        }
        /// The encoder observer's plain-data form (dict), or `None`.
        #[getter]
        fn observer<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
            self.setup.observer.map(|o| to_py(py, &o)).transpose()
        }
        /// A short label for tables and plots; `" (f32)"` after it for a
        /// controller that steps in f32.
        #[getter]
        fn label(&self) -> String {
            let label = self.setup.controller.label();
            match self.setup.float {
                smc_core::spec::Float::F32 => format!("{label} (f32)"),
                smc_core::spec::Float::F64 => label.to_owned(),
            }
        }
    }

    /// The paper's controller: second-order SMC on the PID surface
    /// `s' + beta s = kp e + ki int(e) + kd e'` with the power rate reaching
    /// law `s' = -k |s|^alpha sign(s)` in the equivalent control and
    /// `u_sw = lambda1 s + ks tanh(s'/omega)` (docs/PAPER.md, derived law).
    ///
    /// Units (model units, errors in krpm): `kp` 1/s, `ki` 1/s^2, `kd`
    /// dimensionless, `beta` 1/s, `lambda1` V per unit of `s`, `ks` V, `omega`
    /// units of `s'`, `k` units of `s^(1-alpha)`/s, `alpha` in (0, 1); `dt` s,
    /// `u_max` V. `None` takes the designed default of `smc.paper_design()`
    /// (kp 40, ki 2, kd 0.5, beta 160, lambda1 79.49, ks 1.490, omega 1.500,
    /// k 20, alpha 0.5, dt 1e-4, u_max 12). `printed=True` drops the term
    /// `kd Bn ym` as Eq. 25/40 print it (docs/PAPER.md, E12), for ablation only.
    /// `bumpless=True` (default) starts with `s = sigma / beta`, `s' = 0`;
    /// `on_surface=True` (the controllers of an `smc.Design`; needs `ki > 0`)
    /// also sets the error integral so that `s = s' = 0` at the first step:
    /// no reaching phase, and with a design's critically damped surface a
    /// step from rest without overshoot (docs/DESIGN.md).
    /// `discretisation="implicit"` evaluates the power rate law by its
    /// backward Euler step (no numerical chattering; docs/PAPER.md,
    /// Discretisation); the default `"explicit"` is the paper's.
    Prrl2Smc = Prrl(*, kp = None, ki = None, kd = None, beta = None, lambda1 = None, ks = None, omega = None, k = None, alpha = None, bumpless = true, on_surface = false, printed = false, discretisation = "explicit", model = None, dt = None, u_max = None, estimator = None)
        (
            kp: Option<f64>,
            ki: Option<f64>,
            kd: Option<f64>,
            beta: Option<f64>,
            lambda1: Option<f64>,
            ks: Option<f64>,
            omega: Option<f64>,
            k: Option<f64>,
            alpha: Option<f64>,
            bumpless: bool,
            on_surface: bool,
            printed: bool,
            discretisation: &str,
            model: Option<PyRef<'_, NominalModel>>,
            dt: Option<f64>,
            u_max: Option<f64>,
            estimator: Option<PyRef<'_, Differentiator>>,
        )
        => (
            Common { model, dt, u_max, estimator, law: None },
            ControllerSpec::Prrl {
                surface: surface(kp, ki, kd, beta, on_surface),
                lambda1: lambda1.unwrap_or_else(defaults::lambda1),
                ks: ks.unwrap_or_else(defaults::ks),
                omega: omega.unwrap_or_else(defaults::omega),
                k: k.unwrap_or_else(defaults::k),
                alpha: alpha.unwrap_or_else(defaults::alpha),
                bumpless,
                printed,
                discretisation: discretisation_arg(discretisation)?,
            },
        );
        {}

    /// Eker's second-order SMC (Eq. 12-17) on the PID surface: the equivalent
    /// control from `s'' = 0` and `u_sw = lambda1 s + ks w(s')` with
    /// `switching` `w` (default `Tanh(omega=1.5)`, Eq. 17; `Sign()` is
    /// Eq. 15). Units and defaults as `Prrl2Smc`. `discretisation="implicit"`
    /// (with `Sign()` or `Saturation`) takes the switching term's backward
    /// Euler step, the boundary layer widened by `dt kd Cn ks`.
    Eker2Smc = Eker(*, kp = None, ki = None, kd = None, beta = None, lambda1 = None, ks = None, switching = None, bumpless = true, on_surface = false, discretisation = "explicit", model = None, dt = None, u_max = None, estimator = None)
        (
            kp: Option<f64>,
            ki: Option<f64>,
            kd: Option<f64>,
            beta: Option<f64>,
            lambda1: Option<f64>,
            ks: Option<f64>,
            switching: Option<PyRef<'_, SwitchingFunction>>,
            bumpless: bool,
            on_surface: bool,
            discretisation: &str,
            model: Option<PyRef<'_, NominalModel>>,
            dt: Option<f64>,
            u_max: Option<f64>,
            estimator: Option<PyRef<'_, Differentiator>>,
        )
        => (
            Common { model, dt, u_max, estimator, law: None },
            ControllerSpec::Eker {
                surface: surface(kp, ki, kd, beta, on_surface),
                lambda1: lambda1.unwrap_or_else(defaults::lambda1),
                ks: ks.unwrap_or_else(defaults::ks),
                switching: switching.map(|w| w.spec).unwrap_or_else(defaults::tanh),
                bumpless,
                discretisation: discretisation_arg(discretisation)?,
            },
        );
        {}

    /// A second-order SMC on the PID surface with any `reaching` law in the
    /// equivalent control (the PRRL generalised); `switching` on `s'` defaults
    /// to `Tanh(omega=1.5)`. Units and defaults as `Prrl2Smc`.
    Reaching2Smc = Reaching2Smc(*, reaching, kp = None, ki = None, kd = None, beta = None, lambda1 = None, ks = None, switching = None, bumpless = true, on_surface = false, discretisation = "explicit", model = None, dt = None, u_max = None, estimator = None)
        (
            reaching: LawArg<'_>,
            kp: Option<f64>,
            ki: Option<f64>,
            kd: Option<f64>,
            beta: Option<f64>,
            lambda1: Option<f64>,
            ks: Option<f64>,
            switching: Option<PyRef<'_, SwitchingFunction>>,
            bumpless: bool,
            on_surface: bool,
            discretisation: &str,
            model: Option<PyRef<'_, NominalModel>>,
            dt: Option<f64>,
            u_max: Option<f64>,
            estimator: Option<PyRef<'_, Differentiator>>,
        )
        => (
            Common { model, dt, u_max, estimator, law: reaching.callable()? },
            ControllerSpec::Reaching2Smc {
                surface: surface(kp, ki, kd, beta, on_surface),
                lambda1: lambda1.unwrap_or_else(defaults::lambda1),
                ks: ks.unwrap_or_else(defaults::ks),
                switching: switching.map(|w| w.spec).unwrap_or_else(defaults::tanh),
                reaching: reaching.spec(),
                bumpless,
                discretisation: discretisation_arg(discretisation)?,
            },
        );
        {}

    /// First-order (traditional) SMC on `s = e' + lc e` (Eq. 6-9, docs/PAPER.md, E1):
    /// `u = u_eq + k_sw w(s)` with `lc` (1/s, default 80), switching gain
    /// `k_sw` (V, default 1.490) and `switching` (default the boundary layer
    /// `Saturation(phi=6.0)`).
    Smc = Smc(*, lc = None, k_sw = None, switching = None, discretisation = "explicit", model = None, dt = None, u_max = None, estimator = None)
        (
            lc: Option<f64>,
            k_sw: Option<f64>,
            switching: Option<PyRef<'_, SwitchingFunction>>,
            discretisation: &str,
            model: Option<PyRef<'_, NominalModel>>,
            dt: Option<f64>,
            u_max: Option<f64>,
            estimator: Option<PyRef<'_, Differentiator>>,
        )
        => (
            Common { model, dt, u_max, estimator, law: None },
            ControllerSpec::Smc {
                lc: lc.unwrap_or_else(defaults::lc),
                k_sw: k_sw.unwrap_or_else(defaults::ks),
                switching: switching
                    .map(|w| w.spec)
                    .unwrap_or_else(defaults::boundary_layer),
                discretisation: discretisation_arg(discretisation)?,
            },
        );
        {}

    /// First-order SMC on `s = e' + lc e` imposing any `reaching` law
    /// `s' = -rate(s)` (rate in krpm/s^2).
    SmcReaching = SmcReaching(*, reaching, lc = None, discretisation = "explicit", model = None, dt = None, u_max = None, estimator = None)
        (
            reaching: LawArg<'_>,
            lc: Option<f64>,
            discretisation: &str,
            model: Option<PyRef<'_, NominalModel>>,
            dt: Option<f64>,
            u_max: Option<f64>,
            estimator: Option<PyRef<'_, Differentiator>>,
        )
        => (
            Common { model, dt, u_max, estimator, law: reaching.callable()? },
            ControllerSpec::SmcReaching {
                lc: lc.unwrap_or_else(defaults::lc),
                reaching: reaching.spec(),
                discretisation: discretisation_arg(discretisation)?,
            },
        );
        {}

    /// Super-twisting SMC (Levant) on `s = e' + lc e`: `lc` 1/s (default 80),
    /// `k1` (krpm/s^2)^(1/2) and `k2` krpm/s^3 (defaults from
    /// `L = Dmax omega_s`: 536.7 and 140800). `discretisation="implicit"`:
    /// the implicit super-twisting algorithm (docs/PAPER.md, Discretisation).
    SuperTwisting = SuperTwisting(*, lc = None, k1 = None, k2 = None, discretisation = "explicit", model = None, dt = None, u_max = None, estimator = None)
        (
            lc: Option<f64>,
            k1: Option<f64>,
            k2: Option<f64>,
            discretisation: &str,
            model: Option<PyRef<'_, NominalModel>>,
            dt: Option<f64>,
            u_max: Option<f64>,
            estimator: Option<PyRef<'_, Differentiator>>,
        )
        => (
            Common { model, dt, u_max, estimator, law: None },
            ControllerSpec::SuperTwisting {
                lc: lc.unwrap_or_else(defaults::lc),
                k1: k1.unwrap_or_else(defaults::k1),
                k2: k2.unwrap_or_else(defaults::k2),
                discretisation: discretisation_arg(discretisation)?,
            },
        );
        {}

    /// Parallel PID `u = kp e + ki int(e) + kd d` with a filtered derivative
    /// (`Tf = kd / (kp n)`), output limit and conditional-integration
    /// anti-windup: `kp` V/krpm, `ki` V/(krpm s), `kd` V s/krpm, filter
    /// coefficient `n` (default 10); the derivative acts on the measurement
    /// unless `derivative_on_error=True`.
    Pid = Pid(*, kp, ki, kd, n = None, derivative_on_error = false, dt = None, u_max = None)
        (
            kp: f64,
            ki: f64,
            kd: f64,
            n: Option<f64>,
            derivative_on_error: bool,
            dt: Option<f64>,
            u_max: Option<f64>,
        )
        => (
            Common { model: None, dt, u_max, estimator: None, law: None },
            ControllerSpec::Pid {
                kp,
                ki,
                kd,
                n: n.unwrap_or_else(defaults::pid_n),
                derivative_on_error,
            },
        );
        {}

    /// PID tuned by Ziegler-Nichols from the FOPDT `(k krpm/V, td s, t s)`
    /// (default: the paper's motor); `method` is `"ultimate_gain"` (default)
    /// or `"reaction_curve"`; derivative on the error by default (the textbook
    /// form the rules assume).
    PidZn = PidZn; {
        #[new]
        #[pyo3(signature = (*, method = "ultimate_gain", k = None, td = None, t = None, n = None, derivative_on_error = true, dt = None, u_max = None))]
        #[allow(clippy::too_many_arguments)]
        fn new(
            py: Python<'_>,
            method: &str,
            k: Option<f64>,
            td: Option<f64>,
            t: Option<f64>,
            n: Option<f64>,
            derivative_on_error: bool,
            dt: Option<f64>,
            u_max: Option<f64>,
        ) -> PyResult<PyClassInitializer<Self>> {
            let method = match method {
                "ultimate_gain" => ZnMethod::UltimateGain,
                "reaction_curve" => ZnMethod::ReactionCurve,
                _ => {
                    return Err(value_error(
                        "`method` must be 'ultimate_gain' or 'reaction_curve'",
                    ));
                }
            };
            let p = smc_core::Fopdt::<f64>::paper();
            let spec = ControllerSpec::PidZn {
                method,
                k: k.unwrap_or(p.k),
                td: td.unwrap_or(p.td),
                t: t.unwrap_or(p.t),
                n: n.unwrap_or_else(defaults::pid_n),
                derivative_on_error,
            };
            let common = Common {
                model: None,
                dt,
                u_max,
                estimator: None,
                law: None,
            };
            let c = common.setup(spec)?;
            crate::convert::warn_gain_unit(py, "k", k.unwrap_or(p.k))?;
            Ok(PyClassInitializer::from(c).add_subclass(PidZn))
        }
    }
}
