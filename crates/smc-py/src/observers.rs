//! The encoder observers (`smc_core::observer`) for Python: plain data for
//! a controller (`Controller.with_observer`), and stepped on their own for
//! analysis (`update(count)`, `apply(u)`).

use motor_plant::controllers::{AnyObserver, ObserverSpec};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use smc_core::observer::EncoderObserver as _;
use smc_core::{Design, RPM_PER_UNIT};

use crate::convert::{int_in, param_err, positive, value_error};
use crate::data::repr_of;
use crate::family::py_family;
use crate::models::NominalModel;

/// Base class of the encoder observers: they take the raw count of an
/// encoder's hardware counter (wrapping) once per sample and estimate the
/// speed (rpm), its derivative (rpm/s) and, for the model-based observer,
/// the lumped disturbance of the nominal model (rpm/s^2).
///
/// As a controller's observer (`controller.with_observer(obs)`), its
/// `cpr` and `counter_bits` must match the scenario's `Sensor`, its `dt`
/// the controller's, and an unset `bandwidth` takes the tuning rule for
/// that controller. Stepped on its own: `update(count)` returns
/// `(y, y_dot, d)`, `apply(u)` gives the command (V) of the coming period,
/// `update_many(counts, u=None)` runs a whole record.
#[pyclass(module = "smc._native", subclass)]
#[derive(Debug, Clone)]
pub struct EncoderObserver {
    /// The plain-data form (what a controller setup holds).
    pub spec: ObserverSpec,
    dt: f64,
    obs: AnyObserver,
}

impl EncoderObserver {
    fn build(
        spec: ObserverSpec,
        dt: f64,
        model: Option<PyRef<'_, NominalModel>>,
    ) -> PyResult<Self> {
        let dt = positive("dt", dt)?;
        let d = Design::<f64>::paper();
        let model = match model {
            Some(m) => m.spec.model().map_err(param_err)?,
            None => d.spec.model,
        };
        let obs = spec.build(&model, dt, d.omega_s).map_err(param_err)?;
        Ok(Self { spec, dt, obs })
    }

    /// `Class(field=value, ..., dt=...)`: its class, its plain data and
    /// its sample period (not the model it was built on).
    fn repr(&self) -> String {
        let r = repr_of(
            <Self as crate::family::FamilyBase>::class_name(&self.spec),
            &self.spec,
        );
        match r.strip_suffix(')') {
            Some(head) => format!("{head}, dt={:?})", self.dt),
            None => r,
        }
    }

    /// Checks that this observer can feed a controller of sample period
    /// `dt` (s).
    pub fn spec_for(&self, dt: f64) -> PyResult<ObserverSpec> {
        if (self.dt - dt).abs() > 1e-12 * dt {
            return Err(value_error(format!(
                "`observer`: its dt ({:?} s) differs from the controller's dt ({dt:?} s)",
                self.dt
            )));
        }
        Ok(self.spec)
    }
}

fn in_rpm(e: smc_core::observer::Estimate<f64>) -> (f64, f64, f64) {
    (
        e.y * RPM_PER_UNIT,
        e.y_dot * RPM_PER_UNIT,
        e.d * RPM_PER_UNIT,
    )
}

fn counter_bits(obj: Option<&Bound<'_, PyAny>>) -> PyResult<u8> {
    // int_in bounds the value to [2, 32]
    Ok(obj
        .map(|b| int_in("counter_bits", b, 2, 32))
        .transpose()?
        .map_or(32, |b| b as u8))
}

/// The `counter_modulus` argument: an integer in `[2, 2^32)` (its bound
/// by `counter_bits` is the encoder's check), `None` when omitted.
pub(crate) fn counter_modulus(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u32>> {
    obj.map(|n| int_in("counter_modulus", n, 2, i128::from(u32::MAX)).map(|n| n as u32))
        .transpose()
}

fn count_arg(obj: &Bound<'_, PyAny>) -> PyResult<u32> {
    Ok(int_in("count", obj, 0, i128::from(u32::MAX))? as u32)
}

/// The `cpr` argument: counts per revolution, an integer in [1, 2^32).
fn cpr_arg(cpr: &Bound<'_, PyAny>) -> PyResult<u32> {
    Ok(int_in("cpr", cpr, 1, i128::from(u32::MAX))? as u32)
}

/// The encoder arguments of an observer's constructor, `(cpr,
/// counter_bits, counter_modulus)`, checked in that order.
fn encoder_args(
    cpr: &Bound<'_, PyAny>,
    counter_bits: Option<&Bound<'_, PyAny>>,
    counter_modulus: Option<&Bound<'_, PyAny>>,
) -> PyResult<(u32, u8, Option<u32>)> {
    Ok((
        cpr_arg(cpr)?,
        self::counter_bits(counter_bits)?,
        self::counter_modulus(counter_modulus)?,
    ))
}

py_family! {
    base EncoderObserver(ObserverSpec);
    members();
    new |(spec, dt, model)| EncoderObserver::build(spec, dt, model);
    repr(o) Ok(o.repr());
    copy "A copy with the estimate as it is: its next `update` gives what the\noriginal's would.";
    register register_observers;
    methods {
    /// Feeds the counter value `count` (an integer in [0, 2^32)) and
    /// returns `(y rpm, y_dot rpm/s, d rpm/s^2)`.
    fn update(&mut self, count: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
        Ok(in_rpm(self.obs.update(count_arg(count)?)))
    }
    /// The command (V) that acts over the coming sample period (ignored by
    /// the tracking observer). A non-finite value, or one that by itself
    /// would change the speed within one sample by more than the count can
    /// tell from an alias (9.4e7 V for the paper's model at 10 kHz through
    /// 65,536 counts per revolution), is a fault and counts as 0 V: the
    /// estimates stay finite.
    fn apply(&mut self, u: f64) {
        self.obs.apply(u);
    }
    /// Runs a whole record: `counts` (1-D integers) and optionally the
    /// command `u` (V) applied after each count; returns the arrays
    /// `(y, y_dot, d)` in rpm, rpm/s, rpm/s^2.
    #[pyo3(signature = (counts, u = None))]
    #[allow(clippy::type_complexity)]
    fn update_many<'py>(
        &mut self,
        py: Python<'py>,
        counts: &Bound<'py, PyAny>,
        u: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let counts: Vec<i128> = counts
            .try_iter()?
            .map(|c| int_in("counts", &c?, 0, i128::from(u32::MAX)))
            .collect::<PyResult<_>>()?;
        let u = match u {
            Some(u) => Some(crate::convert::vec_arg("u", u, 0)?),
            None => None,
        };
        if let Some(u) = &u
            && u.len() != counts.len()
        {
            return Err(value_error(format!(
                "`u` has {} samples, `counts` {}",
                u.len(),
                counts.len()
            )));
        }
        let (mut y, mut yd, mut d) = (
            Vec::with_capacity(counts.len()),
            Vec::with_capacity(counts.len()),
            Vec::with_capacity(counts.len()),
        );
        for (k, c) in counts.iter().enumerate() {
            let (a, b, e) = in_rpm(self.obs.update(*c as u32));
            y.push(a);
            yd.push(b);
            d.push(e);
            if let Some(u) = &u {
                self.obs.apply(u[k]);
            }
        }
        Ok((y.into_pyarray(py), yd.into_pyarray(py), d.into_pyarray(py)))
    }
    /// Back to the freshly built state.
    fn reset(&mut self) {
        self.obs.reset();
    }
    /// The last estimate `(y, y_dot, d)`, rpm, rpm/s, rpm/s^2.
    #[getter]
    fn estimate(&self) -> (f64, f64, f64) {
        in_rpm(self.obs.estimate())
    }
    /// The sample period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }
    /// The bandwidth this observer runs at, rad/s (the rule's where none
    /// was given, for the paper's design).
    #[getter]
    fn bandwidth(&self) -> f64 {
        match &self.obs {
            AnyObserver::Tracking(o) => o.bandwidth(),
            AnyObserver::Model(o) => o.bandwidth(),
        }
    }
    /// Counts per revolution.
    #[getter]
    fn cpr(&self) -> PyResult<u32> {
        Ok(self.spec.encoder().map_err(param_err)?.cpr)
    }
    /// The counter's modulus, `None` for `2^counter_bits`.
    #[getter]
    fn counter_modulus(&self) -> Option<u32> {
        self.spec.counter_modulus()
    }
    }

    /// Tracking observer (a phase-locked loop on the count, as ODrive and
    /// moteus run) with states position, speed and acceleration and a triple
    /// pole at `bandwidth` (rad/s; default `min(1000, 0.25/dt)`), on an
    /// encoder of `cpr` counts per revolution read through a `counter_bits`
    /// counter (that counts modulo `counter_modulus` when given: an
    /// auto-reload register at `counter_modulus - 1`, `2 <= counter_modulus
    /// <= 2^counter_bits`), at sample period `dt` (s). Knows nothing of the plant; a
    /// standstill dead band reports 0 rpm at rest.
    TrackingObserver = Tracking(cpr, *, counter_bits = None, counter_modulus = None, bandwidth = None, dt = 1e-4)
        (
            cpr: &Bound<'_, PyAny>,
            counter_bits: Option<&Bound<'_, PyAny>>,
            counter_modulus: Option<&Bound<'_, PyAny>>,
            bandwidth: Option<f64>,
            dt: f64,
        )
        => {
            let (cpr, counter_bits, counter_modulus) = encoder_args(cpr, counter_bits, counter_modulus)?;
            (ObserverSpec::Tracking { cpr, counter_bits, counter_modulus, bandwidth }, dt, None)
        };
        {}

    /// Model-based extended state observer: the nominal `model` (default the
    /// paper's) driven by the applied command, corrected by the count, with
    /// the lumped disturbance as a fourth state (no speed bias from model
    /// mismatch), discretised exactly at `dt` (s), four poles at `bandwidth`
    /// (rad/s; default twice the controller's reaching bandwidth, 320 rad/s
    /// for the paper's design, capped at 0.25/dt), on an encoder of `cpr`
    /// counts per revolution read through a `counter_bits` counter (that
    /// counts modulo `counter_modulus` when given). As a
    /// controller's observer it uses the controller's model; with
    /// `feed_forward=True` its disturbance estimate also enters the
    /// controller's equivalent control (a load is then removed at the
    /// observer's bandwidth rather than by the surface's slow integral).
    ModelObserver = Model(cpr, *, counter_bits = None, counter_modulus = None, bandwidth = None, dt = 1e-4, model = None, feed_forward = false)
        (
            cpr: &Bound<'_, PyAny>,
            counter_bits: Option<&Bound<'_, PyAny>>,
            counter_modulus: Option<&Bound<'_, PyAny>>,
            bandwidth: Option<f64>,
            dt: f64,
            model: Option<PyRef<'_, NominalModel>>,
            feed_forward: bool,
        )
        => {
            let (cpr, counter_bits, counter_modulus) = encoder_args(cpr, counter_bits, counter_modulus)?;
            (
                ObserverSpec::Model { cpr, counter_bits, counter_modulus, bandwidth, feed_forward },
                dt,
                model,
            )
        };
        {}
}
