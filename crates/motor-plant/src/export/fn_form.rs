//! The [`Form::Fn`] generator: a function that builds the controller at
//! run time with the constructors smc-core checks.

use super::*;

/// The comment line on the switching gain of a first-order SMC.
const K_SW_NOTE: &str = "    // switching gain k_sw (V): the constant rate k_sw Cn\n";

impl Gen {
    /// The `fn` form.
    pub(super) fn fn_form(
        &mut self,
        setup: &ControllerSetup,
        name: &str,
        observer_bw: Option<f64>,
    ) -> Result<String, ExportError> {
        let ty = self.ty();
        let m = setup.model.model()?;
        let mut body = String::new();
        let model_line = format!(
            "    let model = {}::new({}, {}, {})?;\n",
            "NominalModel",
            self.lit("an", m.an),
            self.lit("bn", m.bn),
            self.lit("cn", m.cn)
        );
        let mut needs_model = matches!(setup.observer, Some(ObserverSpec::Model { .. }))
            || setup.supervision.is_some();
        body.push_str(&format!(
            "    let dt = {};\n    let u_max = {};\n",
            self.lit("dt", setup.dt),
            self.lit("u_max", setup.u_max)
        ));
        self.use_("Controller");
        let ctrl = match setup.controller {
            ControllerSpec::Prrl { .. }
            | ControllerSpec::Eker { .. }
            | ControllerSpec::Reaching2Smc { .. } => {
                needs_model = true;
                self.second_order_fn(setup)?
            }
            ControllerSpec::Smc {
                lc,
                k_sw,
                switching,
                discretisation: Discretisation::Explicit,
            } => {
                needs_model = true;
                let w = self.switching(&switching);
                self.smc_fn(lc, K_SW_NOTE, |g| {
                    format!("classic(config, {}, {w})", g.lit("k_sw", k_sw))
                })
            }
            ControllerSpec::Smc {
                lc,
                k_sw,
                switching,
                discretisation: d @ Discretisation::Implicit,
            } => {
                needs_model = true;
                let w = self.switching(&switching);
                let law = format!(
                    "{}::new({} * model.cn, {w})?",
                    self.use_("ConstantRate"),
                    self.lit("k_sw", k_sw)
                );
                let law = self.discretised(law, d);
                self.smc_fn(lc, K_SW_NOTE, |_| format!("new(config, {law})"))
            }
            ControllerSpec::SmcReaching {
                lc,
                reaching,
                discretisation,
            } => {
                needs_model = true;
                let r = self.reaching(&reaching);
                let r = self.discretised(r, discretisation);
                self.smc_fn(lc, "", |_| format!("new(config, {r})"))
            }
            ControllerSpec::SuperTwisting {
                lc,
                k1,
                k2,
                discretisation,
            } => {
                needs_model = true;
                let (ctor, tail) = match discretisation {
                    Discretisation::Explicit => ("new", String::new()),
                    Discretisation::Implicit => (
                        "with_discretisation",
                        format!(", {}::Implicit", self.use_("Discretisation")),
                    ),
                };
                format!(
                    "    let controller = {}::{ctor}({} {{\n        model,\n        lc: {},\n        \
                     k1: {},\n        k2: {},\n        dt,\n        u_max,\n    }}{tail})?;\n",
                    self.use_("SuperTwisting"),
                    self.use_("SuperTwistingConfig"),
                    self.lit("lc", lc),
                    self.lit("k1", k1),
                    self.lit("k2", k2),
                )
            }
            ControllerSpec::Pid {
                kp,
                ki,
                kd,
                n,
                derivative_on_error,
            } => self.pid(kp, ki, kd, n, derivative_on_error, None),
            ControllerSpec::PidZn {
                method,
                k,
                td,
                t,
                n,
                derivative_on_error,
            } => {
                let f = smc_core::Fopdt::new(k, td, t)?;
                let gains = match method {
                    ZnMethod::UltimateGain => tuning::ultimate_gain(&f, ZnRule::Pid)?,
                    ZnMethod::ReactionCurve => tuning::reaction_curve(&f, ZnRule::Pid)?,
                }
                .parallel();
                let rule = match method {
                    ZnMethod::UltimateGain => "ultimate-gain",
                    ZnMethod::ReactionCurve => "reaction-curve",
                };
                self.pid(
                    gains.kp,
                    gains.ki,
                    gains.kd,
                    n,
                    derivative_on_error,
                    Some(format!(
                        "Ziegler-Nichols {rule} rules on the FOPDT k = {k:?} krpm/V, td = {td:?} s, t = {t:?} s"
                    )),
                )
            }
        };
        if needs_model {
            self.use_("NominalModel");
            body.insert_str(0, &model_line);
        }
        body.push_str(&ctrl);
        let est = self.estimator_fn(&setup.estimator);
        body.push_str(&format!(
            "    // y' for the steps that do not measure it (a measured y' passes through)\n    \
             let controller = {}::checked(controller, {est})?;\n",
            self.use_("WithEstimator")
        ));
        if let Some(sh) = setup.shaper {
            body.push_str(&format!(
                "    // set-point shaping: the reference within the rate v_max (krpm/s) and\n    \
                 // the acceleration a_max (krpm/s^2) limits\n    \
                 let controller = {}::new(controller, {}::new({}, {}, dt)?);\n",
                self.use_("Shaped"),
                self.use_("Shaper"),
                self.lit("v_max", sh.v_max),
                self.lit("a_max", sh.a_max),
            ));
        }
        match (setup.observer, observer_bw) {
            (Some(obs), Some(bw)) => {
                let (cpr, bits) = obs.encoder_cpr_bits();
                // a counter of another modulus than 2^bits: `modulo`
                let enc = match obs.counter_modulus() {
                    None => format!("Encoder::new({cpr}, {bits})?"),
                    Some(n) => format!("Encoder::new({cpr}, {bits})?.modulo({n})?"),
                };
                self.use_("Encoder");
                let bw_lit = self.lit("bandwidth", bw);
                let (ty_name, args, ff) = match obs {
                    ObserverSpec::Tracking { .. } => (
                        self.use_("TrackingObserver"),
                        format!("{enc}, dt, {bw_lit}"),
                        false,
                    ),
                    ObserverSpec::Model { feed_forward, .. } => (
                        self.use_("ModelObserver"),
                        format!("&model, {enc}, dt, {bw_lit}"),
                        feed_forward,
                    ),
                };
                self.use_("Observed");
                body.push_str(&format!(
                    "    // speed and acceleration from the raw count (steps with Measurement::count)\n    \
                     let observer = {ty_name}::new({args})?;\n"
                ));
                let observed = if ff {
                    "Observed::new(controller, observer)?.with_feed_forward(true)"
                } else {
                    "Observed::new(controller, observer)?"
                };
                match setup.supervision {
                    None => body.push_str(&format!("    Ok({observed})\n")),
                    Some(sup) => {
                        self.use_("Supervised");
                        self.use_("Supervisor");
                        body.push_str(&format!(
                            "    let controller = {observed};\n    \
                             // encoder supervision: limits from the model, u_max, dt, the\n    \
                             // encoder and the disturbance bound Dmax (krpm/s^2)\n    \
                             let supervisor = Supervisor::from_numbers(&model, {}, u_max, \
                             {enc}, dt)?;\n    \
                             Ok(Supervised::new(controller, supervisor))\n",
                            self.lit("dmax", sup.dmax)
                        ));
                    }
                }
            }
            _ => body.push_str("    Ok(controller)\n"),
        }
        let uses: Vec<&str> = self.uses.iter().copied().collect();
        let sensing = match setup.observer {
            Some(_) => {
                "`Measurement::count(n)` (the raw count, through the encoder observer), or \
                 `Measurement::speed(y)` / `Measurement::full(y, y_dot)`"
            }
            None => "`Measurement::speed(y)` (`y'` estimated) or `Measurement::full(y, y_dot)`",
        };
        Ok(format!(
            "/// The controller ({}); call `step` once every {:?} s with\n\
             /// {sensing}.\n\
             pub fn {name}() -> Result<impl smc_core::Controller<{ty}>, smc_core::Error> {{\n    \
             use smc_core::{{{}}};\n{body}}}\n",
            setup.controller.label(),
            setup.dt,
            uses.join(", ")
        ))
    }

    fn pid(
        &mut self,
        kp: f64,
        ki: f64,
        kd: f64,
        n: f64,
        on_error: bool,
        note: Option<String>,
    ) -> String {
        self.use_("PidConfig");
        self.use_("DerivativeOn");
        let note = note.map(|n| format!("    // {n}\n")).unwrap_or_default();
        format!(
            "{note}    // gains: kp V/krpm, ki V/(krpm s), kd V s/krpm; derivative filter N\n    \
             let controller = {}::new(\n        PidConfig::new({}, {}, {}, dt, u_max)\n            \
             .with_filter({})\n            .with_derivative_on(DerivativeOn::{}),\n    )?;\n",
            self.use_("Pid"),
            self.lit("kp", kp),
            self.lit("ki", ki),
            self.lit("kd", kd),
            self.lit("n", n),
            if on_error { "Error" } else { "Measurement" }
        )
    }

    fn estimator_fn(&mut self, e: &EstimatorSpec) -> String {
        match *e {
            EstimatorSpec::FilteredDifference { tau } => format!(
                "{}::new(dt, {})?",
                self.use_("FilteredDifference"),
                self.lit("tau", tau)
            ),
            EstimatorSpec::Levant {
                l,
                lambda1,
                lambda0,
                substeps,
            } => format!(
                "{}::with_gains({}, dt, {}, {}, {substeps})?",
                self.use_("Levant"),
                self.lit("l", l),
                self.lit("lambda1", lambda1),
                self.lit("lambda0", lambda0),
            ),
        }
    }

    /// The lines that build a first-order SMC in the `fn` form: `config`
    /// with the sliding gain `lc`, the comment lines `note`, then
    /// `controller` as `Smc::` and what `ctor` writes (its constructor and
    /// arguments, the literals after `lc`'s).
    fn smc_fn(&mut self, lc: f64, note: &str, ctor: impl FnOnce(&mut Gen) -> String) -> String {
        let config = self.use_("SmcConfig");
        let lc = self.lit("lc", lc);
        let smc = self.use_("Smc");
        let ctor = ctor(self);
        format!(
            "    let config = {config} {{ model, lc: {lc}, dt, u_max }};\n{note}    \
             let controller = {smc}::{ctor}?;\n"
        )
    }

    /// The law expression `law` in the discretisation `d`: itself, or
    /// wrapped in [`smc_core::Implicit`] at the function's `dt`.
    fn discretised(&mut self, law: String, d: Discretisation) -> String {
        match d {
            Discretisation::Explicit => law,
            Discretisation::Implicit => format!("{}::new({law}, dt)?", self.use_("Implicit")),
        }
    }

    /// The lines that build a 2-SMC controller (`config`, then
    /// `controller`) in the `fn` form.
    fn second_order_fn(&mut self, setup: &ControllerSetup) -> Result<String, ExportError> {
        let Some(p) = setup.controller.second_order() else {
            return Err(ExportError::refused(
                "controller",
                format!("{} is not a 2-SMC controller", setup.controller.name()),
            ));
        };
        let config = self.second_order_config(setup, &p);
        Ok(match p.law {
            SecondOrderLaw::Prrl { omega, k, alpha } => {
                let (ty, ctor, which) = match p.discretisation {
                    Discretisation::Explicit => ("Prrl2Smc", "prrl", ""),
                    Discretisation::Implicit => {
                        ("Prrl2SmcImplicit", "prrl_implicit", " (implicit)")
                    }
                };
                format!(
                    "{config}    \
                     // power rate reaching law{which}: k, alpha; tanh width omega\n    \
                     let controller = {}::{ctor}(config, {}, {}, {})?;\n",
                    self.use_(ty),
                    self.lit("k", k),
                    self.lit("alpha", alpha),
                    self.lit("omega", omega)
                )
            }
            SecondOrderLaw::Eker { .. } => {
                // the implicit form's layer is written out, as built
                let w = self.switching(&p.switching(setup.model.model()?.cn, setup.dt)?);
                format!(
                    "{config}    \
                     let controller = {}::eker(config, {w})?;\n",
                    self.use_("Eker2Smc"),
                )
            }
            SecondOrderLaw::Reaching {
                reaching,
                switching,
            } => {
                let r = self.reaching(&reaching);
                let r = self.discretised(r, p.discretisation);
                let w = self.switching(&switching);
                format!(
                    "{config}    \
                     let controller = {}::new(config, {}({r}), {w})?;\n",
                    self.use_("SecondOrderSmc"),
                    self.use_("ReachingTerm"),
                )
            }
        })
    }
}
