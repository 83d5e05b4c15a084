//! Stateful objects stepped from Python: the derivative estimators and the
//! plants.

use motor_plant::controllers::{AnyEstimator, EstimatorSpec};
use motor_plant::disturbance::{Disturbance as CoreDisturbance, DisturbanceSpec};
use motor_plant::plant::{DriveParams, DrivePlant as CoreDrive, FopdtPlant as CoreFopdt};
use motor_plant::plant::{NominalPlant as CoreNominal, Plant as CorePlant};
use motor_plant::{ModelSpec, PlantSpec};
use nalgebra::SVector;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use smc_core::{DerivativeEstimator, FilteredDifference as CoreFiltered, Levant as CoreLevant};
use smc_core::{Fopdt as CoreFopdtModel, RPM_PER_UNIT};

use crate::convert::{param_err, positive, u32_arg, value_error, vec_arg};
use crate::family::{FamilyBase, py_family};
use crate::models::NominalModel;

// ---------------------------------------------------------------------------
// Differentiators

/// Base class of the derivative estimators (for speed-only sensing).
/// `update(y)` feeds one sample and returns the estimate of `y'`, in the
/// units of `y` per second; `update_many(ys)` feeds a whole 1-D array and
/// returns the estimates. The first sample after construction or `reset()`
/// only initialises (estimate 0). Non-finite samples are skipped (the last
/// estimate is returned).
///
/// As the `estimator=` of a controller, the sample period must be the
/// controller's `dt`, and the signal is the speed in rpm (a Levant bound
/// `l` is given in rpm/s^2 and converted to the controller's krpm).
#[pyclass(module = "smc._native", subclass)]
#[derive(Debug, Clone)]
pub struct Differentiator {
    /// The estimator, the generated dispatch of `smc_core::spec`.
    est: AnyEstimator,
}

impl Differentiator {
    /// The closed-loop form for a controller of sample period `dt`.
    pub fn estimator_spec(&self, dt: f64) -> PyResult<EstimatorSpec> {
        let own_dt = DerivativeEstimator::dt(&self.est);
        if (own_dt - dt).abs() > 1e-12 * dt {
            return Err(value_error(format!(
                "`estimator`: its dt ({own_dt:?} s) differs from the controller's dt ({dt:?} s)"
            )));
        }
        match &self.est {
            AnyEstimator::FilteredDifference(f) => {
                Ok(EstimatorSpec::FilteredDifference { tau: f.tau() })
            }
            AnyEstimator::Levant(l) => {
                let (lambda1, lambda0) = l.gains();
                Ok(EstimatorSpec::Levant {
                    l: l.lipschitz() / RPM_PER_UNIT,
                    lambda1,
                    lambda0,
                    substeps: l.substeps(),
                })
            }
        }
    }
}

#[pymethods]
impl Differentiator {
    /// Feeds sample `y` and returns the estimate of `y'`.
    fn update(&mut self, y: f64) -> f64 {
        self.est.update(y)
    }
    /// Feeds every sample of the 1-D array `ys` in order and returns the
    /// estimates, one per sample.
    fn update_many<'py>(
        &mut self,
        py: Python<'py>,
        ys: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ys = vec_arg("ys", ys, 0)?;
        let out: Vec<f64> = ys.iter().map(|&y| self.est.update(y)).collect();
        Ok(out.into_pyarray(py))
    }
    /// Initialises from sample `y` with a known derivative `y_dot`.
    fn init(&mut self, y: f64, y_dot: f64) {
        self.est.init(y, y_dot)
    }
    /// Back to the freshly built state.
    fn reset(&mut self) {
        self.est.reset()
    }
    /// The last estimate (0 before the first sample).
    #[getter]
    fn estimate(&self) -> f64 {
        self.est.estimate()
    }
    /// True once a finite sample has initialised the state.
    #[getter]
    fn started(&self) -> bool {
        self.est.is_started()
    }
    /// The sample period, s.
    #[getter]
    fn dt(&self) -> f64 {
        DerivativeEstimator::dt(&self.est)
    }
    fn __repr__(&self) -> String {
        match &self.est {
            AnyEstimator::FilteredDifference(f) => format!(
                "FilteredDifference(tau={:?}, dt={:?})",
                f.tau(),
                DerivativeEstimator::dt(f)
            ),
            AnyEstimator::Levant(l) => {
                let (l1, l0) = l.gains();
                format!(
                    "Levant(l={:?}, dt={:?}, lambda1={l1:?}, lambda0={l0:?}, substeps={})",
                    l.lipschitz(),
                    DerivativeEstimator::dt(l),
                    l.substeps()
                )
            }
        }
    }
}

py_family! {
    base Differentiator;
    members();
    register register_estimators;

    /// Backward difference through a first-order low-pass of time constant
    /// `tau` (s, `>= 0`; 0 is the plain difference), at sample period `dt` (s).
    FilteredDifference = FilteredDifference; {
        #[new]
        #[pyo3(signature = (tau = 1e-3, dt = 1e-4))]
        fn new(tau: f64, dt: f64) -> PyResult<PyClassInitializer<Self>> {
            let f = CoreFiltered::new(dt, tau).map_err(param_err)?;
            Ok(PyClassInitializer::from(Differentiator {
                est: AnyEstimator::FilteredDifference(f),
            })
            .add_subclass(FilteredDifference))
        }
        /// The low-pass time constant, s.
        #[getter]
        fn tau(slf: PyRef<'_, Self>) -> f64 {
            match &slf.as_super().est {
                AnyEstimator::FilteredDifference(f) => f.tau(),
                AnyEstimator::Levant(_) => f64::NAN,
            }
        }
    }

    /// Levant's robust exact differentiator for signals with `|y''| <= l`
    /// (units of `y` per s^2), at sample period `dt` (s), with gains
    /// `lambda1 = 1.5`, `lambda0 = 1.1` and `substeps` Euler steps per sample.
    Levant = Levant; {
        #[new]
        #[pyo3(signature = (l, dt = 1e-4, *, lambda1 = 1.5, lambda0 = 1.1, substeps = None))]
        fn new(
            l: f64,
            dt: f64,
            lambda1: f64,
            lambda0: f64,
            substeps: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<PyClassInitializer<Self>> {
            let substeps = match substeps {
                Some(s) => u16::try_from(u32_arg("substeps", s, 1)?)
                    .map_err(|_| value_error("`substeps` must be an integer in [1, 65535]"))?,
                None => 1,
            };
            let d = CoreLevant::with_gains(l, dt, lambda1, lambda0, substeps).map_err(param_err)?;
            Ok(PyClassInitializer::from(Differentiator {
                est: AnyEstimator::Levant(d),
            })
            .add_subclass(Levant))
        }
        /// The state `(z0, z1)`: estimates of `y` and `y'`.
        #[getter]
        fn state(slf: PyRef<'_, Self>) -> (f64, f64) {
            match &slf.as_super().est {
                AnyEstimator::Levant(l) => l.state(),
                AnyEstimator::FilteredDifference(_) => (f64::NAN, f64::NAN),
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Plants

#[derive(Debug, Clone)]
enum Runtime {
    Nominal(CoreNominal, SVector<f64, 2>),
    Fopdt(CoreFopdt, SVector<f64, 1>),
    Drive(CoreDrive, SVector<f64, 5>),
}

fn runtime(spec: &PlantSpec, h: f64) -> PyResult<Runtime> {
    Ok(match spec {
        PlantSpec::Nominal { model } => {
            let p = CoreNominal::new(&model.model().map_err(param_err)?);
            let x = p.initial_state();
            Runtime::Nominal(p, x)
        }
        PlantSpec::Fopdt { k, td, t } => {
            let f = CoreFopdtModel {
                k: *k,
                td: *td,
                t: *t,
            };
            let p = CoreFopdt::new(&f, h).map_err(param_err)?;
            let x = p.initial_state();
            Runtime::Fopdt(p, x)
        }
        PlantSpec::Drive { params } => {
            let p = CoreDrive::new(params).map_err(param_err)?;
            let x = p.initial_state();
            Runtime::Drive(p, x)
        }
    })
}

macro_rules! each_plant {
    ($rt:expr, $p:ident, $x:ident => $body:expr) => {
        match $rt {
            Runtime::Nominal($p, $x) => $body,
            Runtime::Fopdt($p, $x) => $body,
            Runtime::Drive($p, $x) => $body,
        }
    };
}

/// Base class of the plants. As a scenario's `plant` it is plain data; it
/// can also be stepped from Python: `step(u, dt)` holds the voltage `u`
/// (V) for `dt` seconds (RK4 in `substeps` substeps, disturbance `d` held,
/// in the plant's disturbance unit, or `disturbance` sampled as `simulate`
/// samples a scenario's) and returns the speed (rpm) and its derivative
/// (rpm/s).
#[pyclass(module = "smc._native", subclass)]
#[derive(Debug, Clone)]
pub struct Plant {
    /// The plain-data form.
    pub spec: PlantSpec,
    rt: Runtime,
    h: f64,
    /// The disturbance acting in the current state: the `d` held over the
    /// last step, or the disturbance sampled at its end (0 at rest).
    d: f64,
    /// The components of the last `disturbance` stepped with, ready to be
    /// sampled (its noise generators advance with the time).
    dist: Option<(Vec<DisturbanceSpec>, CoreDisturbance)>,
    /// The time at which the last step with `disturbance` ended, computed
    /// as `simulate` computes the end of its last substep; `None` after a
    /// step with `d` held and at rest.
    t_end: Option<f64>,
}

/// The RK4 substep of a plant stepped from Python when none is given, s
/// (what one rebuilt from its plain data has).
const DEFAULT_H: f64 = 1e-4;

impl Plant {
    /// `Class(field=value, ...)`, a call that builds the plant again: the
    /// drive's parameters as its keywords, and `h` where a FOPDT plant's is
    /// not the default (its dead time is a delay line of that step).
    fn repr(&self) -> String {
        let class = <Plant as FamilyBase>::class_name(&self.spec);
        let r = match &self.spec {
            PlantSpec::Drive { params } => crate::data::repr_of(class, params),
            spec => crate::data::repr_of(class, spec),
        };
        match (&self.spec, r.strip_suffix(')')) {
            (PlantSpec::Fopdt { .. }, Some(head)) if self.h != DEFAULT_H => {
                format!("{head}, h={:?})", self.h)
            }
            _ => r,
        }
    }

    fn build(spec: PlantSpec, h: f64) -> PyResult<Self> {
        let h = positive("h", h)?;
        Ok(Self {
            rt: runtime(&spec, h)?,
            spec,
            h,
            d: 0.0,
            dist: None,
            t_end: None,
        })
    }
}

/// The components of a `disturbance` argument: one disturbance or a
/// sequence of them (summed, as a scenario's `disturbances`).
fn disturbance_specs(obj: &Bound<'_, PyAny>) -> PyResult<Vec<DisturbanceSpec>> {
    use crate::signals::Disturbance;
    if let Ok(d) = obj.cast::<Disturbance>() {
        return Ok(vec![d.get().spec]);
    }
    let not_one = || {
        crate::convert::type_error(format!(
            "`disturbance` must be a disturbance or a sequence of disturbances, not {}",
            crate::convert::type_name(obj)
        ))
    };
    crate::signals::disturbance_sequence(obj, "disturbance", not_one)
}

py_family! {
    base Plant(PlantSpec);
    members();
    new |(spec, h)| Plant::build(spec, h);
    from_json "The plant described by JSON text.",
        object plant_object = |spec| Plant::build(spec, DEFAULT_H);
    repr(p) Ok(p.repr());
    copy "A copy in the same state (and, for a FOPDT plant, with the same substep\n`h`). A plant rebuilt from a pickle or JSON starts at rest.";
    register register_plants;
    methods {
    /// The names of this plant's parameters that `perturbed` and the
    /// Monte Carlo's `uncertainty` take (`an`, `bn`, `cn` of the nominal
    /// plant; `k`, `td`, `t` of the FOPDT; the drive's physical ones).
    #[getter]
    fn parameter_names(&self) -> Vec<&'static str> {
        motor_plant::uncertainty::plant_parameters(&self.spec)
            .1
            .to_vec()
    }
    /// A copy of this plant with parameters changed: `relative` a dict of
    /// signed fractions (`{"k": -0.2}`: 20 % less gain), `absolute` a dict
    /// of signed changes in the parameters' units (`{"td": 0.001}`: 1 ms
    /// more dead time). Names as `parameter_names`; the result is
    /// validated (errors name the parameter).
    #[pyo3(signature = (relative = None, *, absolute = None))]
    fn perturbed(
        &self,
        py: Python<'_>,
        relative: Option<std::collections::BTreeMap<String, f64>>,
        absolute: Option<std::collections::BTreeMap<String, f64>>,
    ) -> PyResult<Py<PyAny>> {
        use motor_plant::uncertainty::{Bound, SpreadError, check_spread, perturb_plant};
        let mut moves = Vec::new();
        let items = relative
            .into_iter()
            .flatten()
            .map(|(k, v)| (k, v, true))
            .chain(absolute.into_iter().flatten().map(|(k, v)| (k, v, false)));
        for (name, v, rel) in items {
            let b = if rel {
                Bound::Relative(v.abs())
            } else {
                Bound::Absolute(v.abs())
            };
            let checked = check_spread(&self.spec, &[(name.clone(), b)]).map_err(|e| match e {
                SpreadError::BadBound(..) if rel => value_error(format!(
                    "`relative.{name}` must be a signed fraction with |f| < 1, got {v}"
                )),
                SpreadError::BadBound(..) => {
                    value_error(format!("`absolute.{name}` must be finite, got {v}"))
                }
                SpreadError::UnknownParameter { .. } => {
                    let arg = if rel { "relative" } else { "absolute" };
                    value_error(e.to_string().replacen("`uncertainty`", &format!("`{arg}`"), 1))
                }
                _ => value_error(e.to_string()),
            })?;
            let x = if v < 0.0 { -1.0 } else { 1.0 };
            moves.extend(checked.into_iter().map(|(n, b)| (n, b, x)));
        }
        let (spec, _) =
            perturb_plant(&self.spec, &moves).map_err(|e| value_error(e.to_string()))?;
        FamilyBase::object(py, Plant::build(spec, self.h)?)
    }
    /// Advances by `dt` seconds with voltage `u` (V) held, in `substeps`
    /// RK4 substeps of `h = dt / substeps` (default 1), and returns
    /// `(y rpm, y_dot rpm/s)` at the end, with the disturbance there acting.
    ///
    /// The disturbance (the plant's unit) is either `d`, held over the
    /// step, or `disturbance` (a disturbance or a sequence of them, summed,
    /// as a scenario's `disturbances`), sampled at the start, middle and
    /// end of each substep exactly as `simulate` samples it: `t` (s,
    /// required with `disturbance`) is the time at the start of the step,
    /// substep `i` starts at `t + i h`, and the start of the step takes the
    /// sample of the end of the previous step when this step continues it
    /// (the same disturbance, `t` within `h / 2` of where that step ended,
    /// as in a loop over `t = k dt`), else `disturbance.eval(t)`. Stepping
    /// with `t = k dt`, `k = 0, 1, ...`, the `dt` and `substeps` of a
    /// scenario then integrates the plant bit for bit as `simulate` does
    /// (`d` gives the value `simulate` records at the next sample).
    /// `ValueError` naming `t` when it is missing or not finite, naming `d`
    /// when both `d` and `disturbance` are given.
    #[pyo3(signature = (u, dt, *, d = 0.0, t = None, disturbance = None, substeps = None))]
    fn step(
        &mut self,
        u: f64,
        dt: f64,
        d: f64,
        t: Option<f64>,
        disturbance: Option<&Bound<'_, PyAny>>,
        substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(f64, f64)> {
        let u = crate::convert::finite("u", u)?;
        let d = crate::convert::finite("d", d)?;
        let dt = positive("dt", dt)?;
        let n = match substeps {
            Some(s) => u32_arg("substeps", s, 1)?,
            None => 1,
        };
        let h = dt / f64::from(n);
        if matches!(self.rt, Runtime::Fopdt(..)) && (h - self.h).abs() > 1e-12 * self.h {
            return Err(value_error(format!(
                "`dt`: dt / substeps ({h:?} s) differs from this FOPDT plant's substep h ({:?} s)",
                self.h
            )));
        }
        let Some(disturbance) = disturbance else {
            if t.is_some_and(|t| !t.is_finite()) {
                return Err(value_error("`t` must be finite"));
            }
            let out = each_plant!(&mut self.rt, p, x => {
                for _ in 0..n {
                    p.advance(x, u, [d, d, d], h);
                }
                p.output(x, u, d)
            });
            self.d = d;
            self.t_end = None;
            return Ok((out.y, out.y_dot));
        };
        if d != 0.0 {
            return Err(value_error(
                "`d`: give the disturbance as `d` (held) or as `disturbance` (sampled), not both",
            ));
        }
        let t = t.ok_or_else(|| {
            value_error("`t`: the time at the start of the step is required with `disturbance`")
        })?;
        let t = crate::convert::finite("t", t)?;
        let specs = disturbance_specs(disturbance)?;
        if self.dist.as_ref().is_none_or(|(s, _)| *s != specs) {
            let rt = CoreDisturbance::new(&specs).map_err(param_err)?;
            self.dist = Some((specs, rt));
            self.t_end = None;
        }
        let Some((_, dist)) = self.dist.as_mut() else {
            unreachable!("set above")
        };
        // the start of the step: the end of the previous one when this step
        // continues it (`simulate` carries that sample over), else d(t)
        let mut d0 = match self.t_end {
            Some(end) if (t - end).abs() <= 0.5 * h => self.d,
            _ => dist.eval(t),
        };
        let mut end = t;
        // the substep instants and samples of motor-plant's closed loop
        let out = each_plant!(&mut self.rt, p, x => {
            for i in 0..n {
                let t0 = t + f64::from(i) * h;
                let (dm, d1) = (dist.eval(t0 + 0.5 * h), dist.eval(t0 + h));
                p.advance(x, u, [d0, dm, d1], h);
                d0 = d1;
                end = t0 + h;
            }
            p.output(x, u, d0)
        });
        self.d = d0;
        self.t_end = Some(end);
        Ok((out.y, out.y_dot))
    }
    /// `(y rpm, y_dot rpm/s)` in the current state with `u` (V) and `d`
    /// acting.
    #[pyo3(signature = (u = 0.0, d = 0.0))]
    fn output(&self, u: f64, d: f64) -> (f64, f64) {
        let out = each_plant!(&self.rt, p, x => p.output(x, u, d));
        (out.y, out.y_dot)
    }
    /// Back to rest (and an empty delay line).
    fn reset(&mut self) -> PyResult<()> {
        self.rt = runtime(&self.spec, self.h)?;
        self.d = 0.0;
        self.t_end = None;
        Ok(())
    }
    /// The disturbance acting in the current state (the plant's unit): the
    /// `d` held over the last step, or `disturbance` sampled at its end
    /// (what `simulate` records as `d` at the next sample); 0 at rest.
    #[getter]
    fn d(&self) -> f64 {
        self.d
    }
    /// The state vector, plant units (see `state_names`).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = each_plant!(&self.rt, _p, x => x.as_slice().to_vec());
        v.into_pyarray(py)
    }
    /// Names (with units) of the states.
    #[getter]
    fn state_names(&self) -> Vec<&'static str> {
        match &self.rt {
            Runtime::Nominal(..) => CoreNominal::STATE_NAMES.to_vec(),
            Runtime::Fopdt(..) => CoreFopdt::STATE_NAMES.to_vec(),
            Runtime::Drive(..) => CoreDrive::STATE_NAMES.to_vec(),
        }
    }
    }

    /// The nominal second-order plant `y'' = -An y' - Bn y + Cn u + D` with
    /// `model` (default `NominalModel.paper()`); states `[y krpm, y' krpm/s]`,
    /// disturbance `D` in krpm/s^2.
    NominalPlant = Nominal(model = None) (model: Option<PyRef<'_, NominalModel>>)
        => (PlantSpec::Nominal { model: model.map(|m| m.spec).unwrap_or(ModelSpec::Paper) }, DEFAULT_H);
        {}

    /// The FOPDT `k e^(-td s)/(t s + 1)` with its true dead time (default: the
    /// paper's motor, `k` krpm/V, `td`, `t` in s); state `[y krpm]`,
    /// disturbance added to `y'` in krpm/s. `h` (s) is the RK4 substep used
    /// when stepped from Python (the dead time is a delay line of that step); a
    /// scenario uses its own `dt / substeps`. `h` is not part of the plain
    /// data: a plant rebuilt from JSON or a pickle has the default.
    FopdtPlant = Fopdt; {
        #[new]
        #[pyo3(signature = (k = None, td = None, t = None, *, h = 1e-4))]
        fn new(
            py: Python<'_>,
            k: Option<f64>,
            td: Option<f64>,
            t: Option<f64>,
            h: f64,
        ) -> PyResult<PyClassInitializer<Self>> {
            let p = CoreFopdtModel::<f64>::paper();
            let spec = PlantSpec::Fopdt {
                k: k.unwrap_or(p.k),
                td: td.unwrap_or(p.td),
                t: t.unwrap_or(p.t),
            };
            let plant = Plant::build(spec, h)?;
            crate::convert::warn_gain_unit(py, "k", k.unwrap_or(p.k))?;
            Ok(PyClassInitializer::from(plant).add_subclass(FopdtPlant))
        }
    }

    /// The two-inertia electromechanical drive (docs/PAPER.md, Eq. 27-30), SI
    /// parameters (defaults: the calibrated motor of motor-plant); states
    /// `[i A, wm rad/s, wL rad/s, thm rad, thL rad]`, disturbance = load
    /// torque in N m.
    DrivePlant = Drive(*, la = None, ra = None, km = None, jm = None, rm = None, jl = None, rl = None, ksh = None, bsh = None, tc_m = None, tc_l = None, w_coulomb = None)
        (
            la: Option<f64>,
            ra: Option<f64>,
            km: Option<f64>,
            jm: Option<f64>,
            rm: Option<f64>,
            jl: Option<f64>,
            rl: Option<f64>,
            ksh: Option<f64>,
            bsh: Option<f64>,
            tc_m: Option<f64>,
            tc_l: Option<f64>,
            w_coulomb: Option<f64>,
        )
        => {
            let d = DriveParams::default();
            let params = DriveParams {
                la: la.unwrap_or(d.la),
                ra: ra.unwrap_or(d.ra),
                km: km.unwrap_or(d.km),
                jm: jm.unwrap_or(d.jm),
                rm: rm.unwrap_or(d.rm),
                jl: jl.unwrap_or(d.jl),
                rl: rl.unwrap_or(d.rl),
                ksh: ksh.unwrap_or(d.ksh),
                bsh: bsh.unwrap_or(d.bsh),
                tc_m: tc_m.unwrap_or(d.tc_m),
                tc_l: tc_l.unwrap_or(d.tc_l),
                w_coulomb: w_coulomb.unwrap_or(d.w_coulomb),
            };
            params.validate().map_err(param_err)?;
            (PlantSpec::Drive { params }, DEFAULT_H)
        }; {
        /// Steady-state load speed (rpm) at constant voltage `v` (V) without
        /// load torque.
        fn steady_speed_rpm(slf: PyRef<'_, Self>, v: f64) -> f64 {
            match &slf.as_super().spec {
                PlantSpec::Drive { params } => params.steady_speed_rpm(v),
                _ => f64::NAN,
            }
        }
    }
}
