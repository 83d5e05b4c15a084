//! The gain design for any plant (`smc_core::design`), for Python: every
//! gain of every controller, the gain-condition report, the controllers it
//! builds and a printable table.
//!
//! Units at this boundary: speeds in rpm (`speed`, `step`), accelerations
//! in rpm/s (`accel`), the disturbance bound `dmax` and the load in the
//! nominal model's unit krpm/s^2 (the unit of a `NominalPlant`'s
//! disturbance input), times in s, bandwidths in rad/s, voltages in V.
//! The gains themselves are in the controllers' model units (krpm).

use motor_plant::ModelSpec;
use motor_plant::controllers::{ControllerSetup, Designed};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use smc_core::design::{
    Bandwidth, Design as CoreDesign, RelativeUncertainty, Requirements, dmax_from_uncertainty,
};
use smc_core::{Fopdt as CoreFopdt, RPM_PER_UNIT};

use crate::controllers::controller_object;
use crate::convert::{finite, param_err, type_error, value_error};
use crate::models::{Fopdt, NominalModel};

/// A relative uncertainty: one fraction for `An`, `Bn`, `Cn`, or a
/// triple `(an, bn, cn)`.
fn relative(value: &Bound<'_, PyAny>) -> PyResult<RelativeUncertainty<f64>> {
    if let Ok(x) = value.extract::<f64>() {
        return Ok(RelativeUncertainty {
            an: x,
            bn: x,
            cn: x,
        });
    }
    let (an, bn, cn): (f64, f64, f64) = value.extract().map_err(|_| {
        type_error(
            "`uncertainty` must be a fraction (0.2 for 20 %) or a triple (an, bn, cn) of fractions",
        )
    })?;
    Ok(RelativeUncertainty { an, bn, cn })
}

/// The model and (when known) the FOPDT of `plant`: a `NominalModel` or
/// an `Fopdt`.
fn plant_of(
    plant: &Bound<'_, PyAny>,
) -> PyResult<(
    ModelSpec,
    smc_core::NominalModel<f64>,
    Option<CoreFopdt<f64>>,
)> {
    if let Ok(f) = plant.cast::<Fopdt>() {
        let f = f.get().fopdt;
        let model = smc_core::NominalModel::from_fopdt(&f).map_err(param_err)?;
        return Ok((
            ModelSpec::FromFopdt {
                k: f.k,
                td: f.td,
                t: f.t,
            },
            model,
            Some(f),
        ));
    }
    if let Ok(m) = plant.cast::<NominalModel>() {
        let m = m.get();
        return Ok((m.spec, m.model, None));
    }
    Err(type_error(format!(
        "`model` must be an smc.NominalModel or an smc.Fopdt, not {}",
        crate::convert::type_name(plant)
    )))
}

/// The disturbance bound `Dmax` (krpm/s^2, the nominal model's unit) for
/// relative parameter errors `uncertainty` (a fraction, 0.2 for 20 %, or a
/// triple `(an, bn, cn)`) at the operating `speed` (rpm), the largest
/// acceleration `accel` (rpm/s) and a load `load` (krpm/s^2), with the
/// arithmetic of docs/DESIGN.md:
/// `Dmax = an An |accel| + (bn + cn) Bn |speed| + |load|` (speeds in krpm).
#[pyfunction]
#[pyo3(name = "dmax_from_uncertainty", signature = (model, uncertainty, speed, *, accel = 0.0, load = 0.0))]
pub fn py_dmax_from_uncertainty(
    model: &Bound<'_, PyAny>,
    uncertainty: &Bound<'_, PyAny>,
    speed: f64,
    accel: f64,
    load: f64,
) -> PyResult<f64> {
    let (_, m, _) = plant_of(model)?;
    dmax_at(&m, relative(uncertainty)?, speed, accel, load)
}

/// [`dmax_from_uncertainty`] with the operating `speed` (rpm) and the
/// largest acceleration `accel` (rpm/s) of this boundary, in krpm and
/// krpm/s for smc-core.
fn dmax_at(
    m: &smc_core::NominalModel<f64>,
    uncertainty: RelativeUncertainty<f64>,
    speed: f64,
    accel: f64,
    load: f64,
) -> PyResult<f64> {
    let k = 1.0 / RPM_PER_UNIT;
    dmax_from_uncertainty(m, uncertainty, speed * k, accel * k, load).map_err(param_err)
}

/// The gains every design has, by name (model units): `kp`, `ki`, `kd`,
/// `dmax`, `dt`, `u_max`, `lambda`, `omega_s`, `beta`, `lambda1`, `ks`,
/// `omega`, `k`, `alpha`, `phi`, `k1`, `k2`. `Design.gains` and
/// `smc.paper_design()` are built on it.
pub fn gains_dict<'py>(py: Python<'py>, d: &CoreDesign<f64>) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, v) in d.named_gains() {
        out.set_item(k, v)?;
    }
    Ok(out)
}

/// The gains of every controller (PRRL 2-SMC, Eker 2-SMC, first-order SMC,
/// super-twisting, Ziegler-Nichols PID) designed for `model` (an
/// `smc.Fopdt` or an `smc.NominalModel`) from requirements:
///
/// - `dt` (s) the sample period and `u_max` (V) the input limit;
/// - the disturbance bound: `dmax` (krpm/s^2), or the relative
///   `uncertainty` it comes from (a fraction or `(an, bn, cn)`) with the
///   operating `speed` (rpm), `accel` (rpm/s) and `load` (krpm/s^2), see
///   `smc.dmax_from_uncertainty`;
/// - the error dynamics: `bandwidth` (rad/s, the double pole `lambda` of
///   the error on the surface, closed-loop time constant `1/lambda`) or
///   `settling_time` (s, 2 % band: `lambda = 5.834 / settling_time`); with
///   neither, the fastest bandwidth that every condition of `report()`
///   allows, and `bounded_by` names the condition that bounded it;
/// - the operating `speed` (rpm; default `step`): the step from rest the
///   design makes within the input limit and the speed it holds;
/// - `dead_time` (s): the plant's true dead time (default: an `smc.Fopdt`'s
///   `td`; none for an `smc.NominalModel`);
/// - `encoder_cpr`: the counts per revolution of the encoder whose count
///   difference is the controllers' speed (no observer): the `y'`
///   estimator's time constant `estimator_tau` is then chosen for that
///   resolution (one count moves the command by at most `ks / 2`) and its
///   lag checked (`estimator`: `tau omega_s < 0.6`; `estimator_damping`:
///   `An tau < 4`, which an encoder too coarse for any bandwidth fails);
///   default none (1 ms);
/// - optional: `kd` (0.5), `ratio` (2, `omega_s / lambda`), `margin` (1.2
///   on `ks > Dmax/Cn` and on the command), `alpha` (0.5), `step` (rpm,
///   the reference step the reaching time refers to, default 1000).
///
/// The surface gains are `kp = 2 kd lambda`, `ki = kd lambda^2` (both
/// error poles at `-lambda`: a constant load is removed within
/// `5.83 / lambda`), and the 2-SMC controllers start on the surface
/// (`on_surface=True`: a step from rest without overshoot); the rest
/// follows docs/DESIGN.md. `report()` evaluates every condition (the gain
/// conditions, the uncertainty's sign, the operating speed and the
/// worst-case command of the designed step against `u_max`, the sample
/// period and the loop's delay); `holds` is true when all hold, and
/// building a controller (or firmware) from a design that does not hold
/// warns, naming the conditions that fail. `Design.paper()` is the
/// paper's design, the defaults of every controller class. `str()`
/// prints every gain as a table with the conditions.
#[pyclass(module = "smc._native", name = "Design", frozen)]
pub struct PyDesign {
    d: CoreDesign<f64>,
    model: ModelSpec,
}

#[pymethods]
impl PyDesign {
    #[new]
    #[pyo3(signature = (model, *, dt = 1e-4, u_max = 12.0, dmax = None, uncertainty = None, speed = None, accel = 0.0, load = 0.0, bandwidth = None, settling_time = None, dead_time = None, encoder_cpr = None, kd = 0.5, ratio = 2.0, margin = 1.2, alpha = 0.5, step = 1000.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: &Bound<'_, PyAny>,
        dt: f64,
        u_max: f64,
        dmax: Option<f64>,
        uncertainty: Option<&Bound<'_, PyAny>>,
        speed: Option<f64>,
        accel: f64,
        load: f64,
        bandwidth: Option<f64>,
        settling_time: Option<f64>,
        dead_time: Option<f64>,
        encoder_cpr: Option<&Bound<'_, PyAny>>,
        kd: f64,
        ratio: f64,
        margin: f64,
        alpha: f64,
        step: f64,
    ) -> PyResult<Self> {
        let (spec, m, fopdt) = plant_of(model)?;
        let k = 1.0 / RPM_PER_UNIT;
        let rel = uncertainty.map(relative).transpose()?;
        let dmax = match (dmax, rel) {
            (Some(d), None) => d,
            (None, Some(u)) => {
                let speed = speed.ok_or_else(|| {
                    value_error("`speed` (rpm): the operating speed is needed with `uncertainty`")
                })?;
                dmax_at(&m, u, speed, accel, load)?
            }
            (Some(_), Some(_)) => {
                return Err(value_error(
                    "give `dmax` (krpm/s^2) or `uncertainty` (with `speed`), not both",
                ));
            }
            (None, None) => {
                return Err(value_error(
                    "`dmax`: give the disturbance bound (krpm/s^2) or the `uncertainty` \
                     (fraction) and operating `speed` (rpm) it comes from",
                ));
            }
        };
        let bw = match (bandwidth, settling_time) {
            (Some(l), None) => Bandwidth::Lambda(l),
            (None, Some(ts)) => Bandwidth::SettlingTime(ts),
            (None, None) => Bandwidth::Fastest,
            (Some(_), Some(_)) => {
                return Err(value_error(
                    "give one of `bandwidth` (rad/s) and `settling_time` (s), or neither for the \
                     fastest the conditions allow",
                ));
            }
        };
        let mut req = Requirements::new(dt, u_max, dmax, bw);
        req.kd = kd;
        req.ratio = ratio;
        req.margin = margin;
        req.alpha = alpha;
        req.step = finite("step", step)? * k;
        req.speed = speed
            .map(|v| finite("speed", v).map(|v| v * k))
            .transpose()?;
        req.uncertainty = rel;
        req.load = load;
        req.dead_time = dead_time;
        req.encoder_cpr = encoder_cpr
            .map(|c| crate::convert::u32_arg("encoder_cpr", c, 0))
            .transpose()?;
        let d = CoreDesign::from_requirements(m, fopdt, &req).map_err(param_err)?;
        Ok(Self { d, model: spec })
    }

    /// The paper's design (`smc_core::Design::paper()`): the defaults of
    /// every controller class, bit for bit.
    #[classmethod]
    fn paper(_cls: &Bound<'_, PyType>) -> Self {
        Self {
            d: CoreDesign::paper(),
            model: ModelSpec::Paper,
        }
    }

    /// Every designed number by name (model units; see `str()` for the
    /// units): the requirements (`dt`, `u_max`, `dmax`, `kp`, `ki`, `kd`)
    /// and the gains (`lambda`, `omega_s`, `beta`, `lambda1`, `ks`,
    /// `omega`, `k`, `alpha`, `phi`, `k1`, `k2`, `t_reach`) and the PID's
    /// `pid_kp`, `pid_ki`, `pid_kd` (absent without a PID).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = &self.d;
        let out = gains_dict(py, d)?;
        out.set_item("t_reach", d.spec.t_reach)?;
        if let Some(p) = d.pid {
            out.set_item("pid_kp", p.kp)?;
            out.set_item("pid_ki", p.ki)?;
            out.set_item("pid_kd", p.kd)?;
        }
        Ok(out)
    }
    /// The nominal model the design is for.
    #[getter]
    fn model(&self) -> PyResult<NominalModel> {
        NominalModel::from_spec(self.model)
    }
    /// The FOPDT the PID is tuned on (`None` without one).
    #[getter]
    fn fopdt(&self) -> Option<Fopdt> {
        self.d.fopdt.map(|fopdt| Fopdt { fopdt })
    }
    /// The closed-loop time constant of the error, `1 / lambda`, s.
    #[getter]
    fn time_constant(&self) -> f64 {
        self.d.time_constant()
    }
    /// Every condition of the design, by name, each a dict with `rule`,
    /// `value`, `bound`, `margin` (how far inside the bound: positive when
    /// it holds) and `holds`: `lambda1` (`lambda1 > 1/(Cn kd)`), `ks`
    /// (`ks > Dmax/Cn`), `uncertainty` (the relative uncertainty of `Cn`
    /// below 1, when given), `speed` (the operating speed below
    /// `u_max Cn / Bn`, krpm), `command` (the worst-case command of the
    /// designed step, over the uncertainty box and the load, below
    /// `u_max / margin`, V), `sampling` (`max(lambda, omega_s) dt < 0.125`)
    /// and `delay` (the small-gain index of the reaching loop against the
    /// sampling delay and a true dead time, below 1); docs/DESIGN.md
    /// derives each.
    /// The paper's preset has no operating point: no `uncertainty`,
    /// `speed` or `command`.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.d.feasibility().map_err(param_err)?;
        let out = PyDict::new(py);
        for c in r.checks() {
            let e = PyDict::new(py);
            e.set_item("rule", c.rule)?;
            e.set_item("value", c.value)?;
            e.set_item("bound", c.bound)?;
            e.set_item("margin", c.margin())?;
            e.set_item("holds", c.holds())?;
            out.set_item(c.name, e)?;
        }
        Ok(out)
    }
    /// True when every condition of `report()` holds.
    #[getter]
    fn holds(&self) -> PyResult<bool> {
        Ok(self.d.feasibility().map_err(param_err)?.holds())
    }
    /// The condition that bounded the bandwidth when the design chose it
    /// (neither `bandwidth` nor `settling_time` given): `"command"`,
    /// `"delay"`, `"sampling"`, ... (or, when no bandwidth meets every
    /// condition, the first that fails); `None` when the bandwidth was
    /// given.
    #[getter]
    fn bounded_by(&self) -> Option<&'static str> {
        self.d.bandwidth_bound
    }
    /// The time constant (s) of the `y'` estimator (a filtered
    /// difference) of the design's controllers: for `encoder_cpr`, chosen
    /// so that one count of the count-difference speed moves the command
    /// by at most `ks / 2`; otherwise 1 ms.
    #[getter]
    fn estimator_tau(&self) -> f64 {
        self.d.estimator_tau()
    }
    /// The set-point shaper's limits this design allows for set points
    /// up to `r_max` (rpm; default the design's operating speed, 1000 rpm
    /// for `Design.paper()`):
    /// `{"v_max": rpm/s, "a_max": rpm/s^2}`, for `Controller.with_shaper`.
    /// `a_max = min(Cn ks / 2, lambda v_max)` (a reversal of `r''`
    /// changes the command by at most the switching gain `ks`, and the
    /// rate takes at least `1/lambda` to reach `v_max`); `v_max` is the
    /// rate whose `An r'` still fits in the command at `r_max` with the
    /// switching gain, the disturbance bound and `a_max` (docs/DESIGN.md).
    /// `ValueError` naming `r_max` when nothing is left for a rate at that
    /// speed.
    #[pyo3(signature = (r_max = None))]
    fn shaper(
        &self,
        r_max: Option<f64>,
    ) -> PyResult<std::collections::BTreeMap<&'static str, f64>> {
        // the paper's design has no operating point: its 1000 rpm step
        let r_max = match (r_max, self.d.envelope) {
            (Some(r), _) => r / RPM_PER_UNIT,
            (None, Some(env)) => env.speed,
            (None, None) => 1.0,
        };
        let s = smc_core::spec::ShaperSpec::designed(&self.d, r_max).map_err(param_err)?;
        Ok([
            ("v_max", s.v_max * RPM_PER_UNIT),
            ("a_max", s.a_max * RPM_PER_UNIT),
        ]
        .into_iter()
        .collect())
    }
    /// The PRRL 2-SMC of this design (an `smc.Prrl2Smc`).
    fn prrl(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.build(py, "prrl")
    }
    /// The PRRL 2-SMC of this design with its power rate law in the
    /// implicit discretisation (`smc.Prrl2Smc(discretisation="implicit")`).
    fn prrl_implicit(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.build(py, "prrl_implicit")
    }
    /// Eker's 2-SMC of this design (`tanh` switching of width `omega`).
    fn eker(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.build(py, "eker")
    }
    /// The first-order SMC of this design (`lc = lambda`, `k_sw = ks`,
    /// boundary layer `phi`).
    fn smc(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.build(py, "smc")
    }
    /// The super-twisting controller of this design.
    fn super_twisting(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.build(py, "super_twisting")
    }
    /// The Ziegler-Nichols PID of this design (an `smc.PidZn` on the
    /// design's FOPDT); `ValueError` naming `pid` when the model has no
    /// FOPDT equivalent.
    fn pid(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        if self.d.fopdt.is_none() {
            return Err(value_error(
                "`pid`: the model has complex poles or Bn = 0, no FOPDT to tune a PID on",
            ));
        }
        self.build(py, "pid")
    }
    /// The controllers by label: `{"prrl": ..., "eker": ..., "smc": ...,
    /// "super_twisting": ..., "pid": ...}` (no `"pid"` without one).
    fn controllers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        out.set_item("prrl", self.prrl(py)?)?;
        out.set_item("eker", self.eker(py)?)?;
        out.set_item("smc", self.smc(py)?)?;
        out.set_item("super_twisting", self.super_twisting(py)?)?;
        if self.d.fopdt.is_some() {
            out.set_item("pid", self.pid(py)?)?;
        }
        Ok(out)
    }
    /// A Rust snippet for firmware that builds this design's `controller`
    /// (`"prrl"`, `"prrl_implicit"`, `"eker"`, `"smc"`, `"super_twisting"` or `"pid"`: the
    /// object `controllers()[controller]` holds, with its `y'` estimator)
    /// with smc-core in `float` (`"f32"` or `"f64"`) precision: that
    /// controller's `to_rust(float, name, form)` (see
    /// `Controller.to_rust`). Given `encoder=(cpr, counter_bits)` or
    /// `encoder=(cpr, counter_bits, counter_modulus)`, the controller is
    /// fed by the model-based encoder observer at the tuning rule's
    /// bandwidth, as `with_observer(ModelObserver(cpr,
    /// counter_bits=counter_bits, counter_modulus=counter_modulus))` builds
    /// it. Its f64 controller steps bit
    /// for bit like the Python one (given inputs in krpm: the Python API
    /// divides rpm by 1000 first). `form="const"`: `static` items built by
    /// the compiler (the 2-SMC controllers `"prrl"` and `"eker"` only).
    #[pyo3(signature = (controller = "prrl", float = "f32", name = "controller", form = "fn", encoder = None))]
    fn to_rust(
        &self,
        py: Python<'_>,
        controller: &str,
        float: &str,
        name: &str,
        form: &str,
        encoder: Option<EncoderArg>,
    ) -> PyResult<String> {
        let setup = self.setup_of(controller, encoder)?;
        let text = crate::controllers::export_rust(&setup, float, name, form)?;
        self.warn_unless_holds(py, "firmware")?;
        Ok(text)
    }
    /// The numbers of this design's speed loop on `encoder` (`(cpr,
    /// counter_bits)` or `(cpr, counter_bits, counter_modulus)`) as Rust
    /// source: the expression `smc_core::speed_loop::LoopDesign { ... }`
    /// that `Design::loop_design` writes in Rust (every number exact; in
    /// `float="f32"` the nearest f32 of each), for firmware to build the
    /// loop in a `static` with `PrrlSpeedLoop::<f32>::new_const(&...)`:
    /// the PRRL 2-SMC fed by the model observer at the tuning rule's
    /// bandwidth, the controller `to_rust("prrl", encoder=encoder)` builds.
    /// `ValueError` naming `float` or the encoder's parameter.
    #[pyo3(signature = (encoder, float = "f32"))]
    fn loop_design(&self, py: Python<'_>, encoder: EncoderArg, float: &str) -> PyResult<String> {
        use motor_plant::export::Float;
        let float = Float::parse(float).map_err(|e| value_error(e.to_string()))?;
        let d = self.d.loop_design(encoder.encoder()?);
        let text = match float {
            Float::F64 => d.to_string(),
            Float::F32 => d.nearest_f32().to_string(),
        };
        self.warn_unless_holds(py, "firmware")?;
        Ok(text)
    }
    fn __str__(&self) -> String {
        self.d.to_string()
    }
    fn __repr__(&self) -> String {
        format!(
            "Design(lambda={:?}, kp={:?}, ki={:?}, kd={:?}, dmax={:?}, dt={:?}, u_max={:?})",
            self.d.lambda,
            self.d.spec.kp,
            self.d.spec.ki,
            self.d.spec.kd,
            self.d.spec.dmax,
            self.d.spec.dt,
            self.d.spec.u_max
        )
    }
}

/// The `encoder` argument of `Design.to_rust`: `(cpr, counter_bits)` or
/// `(cpr, counter_bits, counter_modulus)`.
#[derive(Debug, Clone, Copy, FromPyObject)]
pub enum EncoderArg {
    /// `(cpr, counter_bits, counter_modulus)`.
    Modulus(u32, u8, u32),
    /// `(cpr, counter_bits)`.
    Bits(u32, u8),
}

impl EncoderArg {
    /// The encoder it names, validated: a `ValueError` naming `encoder`.
    fn encoder(self) -> PyResult<smc_core::Encoder> {
        let (cpr, counter_bits, counter_modulus) = match self {
            EncoderArg::Bits(cpr, bits) => (cpr, bits, None),
            EncoderArg::Modulus(cpr, bits, n) => (cpr, bits, Some(n)),
        };
        smc_core::Encoder {
            cpr,
            counter_bits,
            counter_modulus,
        }
        .validated()
        .map_err(|e| value_error(format!("`encoder`: {e}")))
    }
}

impl PyDesign {
    /// The setup of the design's `controller` (`"prrl"`, `"eker"`,
    /// `"smc"`, `"super_twisting"` or `"pid"`), with the model observer on
    /// `encoder` when given: what [`build`](PyDesign::build) builds and
    /// [`to_rust`](PyDesign::to_rust) exports.
    fn setup_of(&self, controller: &str, encoder: Option<EncoderArg>) -> PyResult<ControllerSetup> {
        let which = Designed::from_name(controller).ok_or_else(|| {
            value_error(
                "`controller` must be 'prrl', 'prrl_implicit', 'eker', 'smc', \
                 'super_twisting' or 'pid'",
            )
        })?;
        let encoder = encoder.map(EncoderArg::encoder).transpose()?;
        ControllerSetup::designed(&self.d, self.model, which, encoder).map_err(param_err)
    }

    /// A `UserWarning` naming every condition that fails, when the design
    /// does not hold.
    fn warn_unless_holds(&self, py: Python<'_>, what: &str) -> PyResult<()> {
        let r = self.d.feasibility().map_err(param_err)?;
        if r.holds() {
            return Ok(());
        }
        let fails: Vec<String> = r
            .checks()
            .filter(|c| !c.holds())
            .map(|c| {
                format!(
                    "`{}` ({}: {} {} {} fails)",
                    c.name,
                    c.rule,
                    c.value,
                    c.operator(),
                    c.bound
                )
            })
            .collect();
        crate::convert::user_warning(
            py,
            format!(
                "{what} from a design that does not hold: {}; see Design.report()",
                fails.join("; ")
            ),
        )
    }
    fn build(&self, py: Python<'_>, controller: &str) -> PyResult<Py<PyAny>> {
        self.warn_unless_holds(py, "a controller")?;
        controller_object(py, self.setup_of(controller, None)?)
    }
}
