//! The [`Form::Const`] generator: `static` items the compiler builds with
//! smc-core's const constructors.

use super::*;

impl Gen {
    /// `match $call { Ok(x) => x, Err(e) => e.fail_build() }`, indented.
    fn tri(call: &str, ind: &str) -> String {
        format!(
            "match {call} {{\n{ind}    Ok(x) => x,\n{ind}    Err(e) => e.fail_build(),\n{ind}}}"
        )
    }

    /// The `const` form.
    pub(super) fn const_form(
        &mut self,
        setup: &ControllerSetup,
        name: &str,
        observer_bw: Option<f64>,
    ) -> Result<String, ExportError> {
        let ty = self.ty();
        let up = name.to_ascii_uppercase();
        let no_const = |what: &str| {
            ExportError::refused(
                "form",
                format!(
                    "'const' is not available for {what}: smc-core has no const constructor for \
                     it (use form='fn')"
                ),
            )
        };
        let sw_const = |g: &mut Gen, w: &SwitchingSpec| -> Result<(String, String), ExportError> {
            match *w {
                SwitchingSpec::Sign => Ok(("smc_core::Sign".into(), "smc_core::Sign".into())),
                SwitchingSpec::Tanh { omega } => Ok((
                    format!("smc_core::Tanh<{ty}>"),
                    Gen::tri(
                        &format!(
                            "smc_core::Tanh::<{ty}>::new_const({})",
                            g.lit("omega", omega)
                        ),
                        "    ",
                    ),
                )),
                _ => Err(no_const(&format!("the switching function {}", w.name()))),
            }
        };
        // the power rate term, and its law's type, in the spec's
        // discretisation
        let power_rate = |g: &mut Gen, k: f64, alpha: f64, d: Discretisation| {
            let law = Gen::tri(
                &format!(
                    "smc_core::PowerRate::<{ty}>::new_const({}, {})",
                    g.lit("k", k),
                    g.lit("alpha", alpha)
                ),
                "    ",
            );
            match d {
                Discretisation::Explicit => (
                    format!("smc_core::PowerRate<{ty}>"),
                    format!("smc_core::ReachingTerm({law})"),
                ),
                Discretisation::Implicit => {
                    let implicit = format!(
                        "smc_core::Implicit::<smc_core::PowerRate<{ty}>, {ty}>::new_const(\n    {law},\n    {},\n)",
                        g.lit("dt", setup.dt)
                    );
                    (
                        format!("smc_core::Implicit<smc_core::PowerRate<{ty}>, {ty}>"),
                        format!("smc_core::ReachingTerm({})", Gen::tri(&implicit, "    ")),
                    )
                }
            }
        };
        let Some(p) = setup.controller.second_order() else {
            return Err(no_const(&format!(
                "the controller {} (only the 2-SMC controllers Prrl, Eker, Reaching2Smc have one)",
                setup.controller.name()
            )));
        };
        let (ctrl_ty, term, w) = match p.law {
            SecondOrderLaw::Prrl { omega, k, alpha } => {
                let (_, w) = sw_const(self, &SwitchingSpec::Tanh { omega })?;
                let (_, term) = power_rate(self, k, alpha, p.discretisation);
                let ctrl = match p.discretisation {
                    Discretisation::Explicit => "Prrl2Smc",
                    Discretisation::Implicit => "Prrl2SmcImplicit",
                };
                (format!("smc_core::{ctrl}<{ty}>"), term, w)
            }
            SecondOrderLaw::Eker { .. } => {
                let switching = p.switching(setup.model.model()?.cn, setup.dt)?;
                let (wt, w) = sw_const(self, &switching)?;
                (
                    format!("smc_core::Eker2Smc<{ty}, {wt}>"),
                    "smc_core::MeasuredRate".to_owned(),
                    w,
                )
            }
            SecondOrderLaw::Reaching {
                reaching,
                switching,
            } => {
                let ReachingSpec::PowerRate { k, alpha } = reaching else {
                    return Err(no_const(&format!("the reaching law {}", reaching.name())));
                };
                let (wt, w) = sw_const(self, &switching)?;
                let (law_ty, term) = power_rate(self, k, alpha, p.discretisation);
                (
                    format!(
                        "smc_core::SecondOrderSmc<{ty}, smc_core::ReachingTerm<{law_ty}>, {wt}>"
                    ),
                    term,
                    w,
                )
            }
        };
        if setup.supervision.is_some() {
            return Err(ExportError::refused(
                "supervision",
                "'const' is not available for the encoder supervision: smc-core has no const \
                 constructor for it (use form='fn')",
            ));
        }
        let EstimatorSpec::FilteredDifference { tau } = setup.estimator else {
            return Err(no_const("the Levant estimator"));
        };
        let obs = match setup.observer {
            None => None,
            Some(ObserverSpec::Model {
                cpr,
                counter_bits,
                counter_modulus,
                feed_forward,
                ..
            }) => Some((
                cpr,
                (counter_bits, counter_modulus),
                feed_forward,
                observer_bw.unwrap_or(f64::NAN),
            )),
            Some(ObserverSpec::Tracking { .. }) => {
                return Err(no_const("the tracking observer"));
            }
        };
        let m = setup.model.model()?;
        let fields = self.second_order_fields(setup, &p, "    ", ("", ""));
        let mut out = format!(
            "/// The configuration of the 2-SMC.\n\
             pub const {up}_CONFIG: smc_core::SecondOrderConfig<{ty}> = smc_core::SecondOrderConfig {{\n    \
             model: smc_core::NominalModel {{\n        an: {},\n        bn: {},\n        cn: {},\n    }},\n\
             {fields}}};\n\n\
             /// The 2-SMC alone (it needs `y'` measured).\n\
             pub const {up}_CONTROLLER: {ctrl_ty} = {};\n\n\
             /// The `y'` estimator (filtered difference, tau = {tau:?} s).\n\
             pub const {up}_ESTIMATOR: smc_core::FilteredDifference<{ty}> = {};\n\n",
            self.lit("an", m.an),
            self.lit("bn", m.bn),
            self.lit("cn", m.cn),
            Gen::tri(
                &format!(
                    "{}::new_const(\n    &{up}_CONFIG,\n    {term},\n    {w},\n)",
                    ctrl_ty.replacen('<', "::<", 1)
                ),
                ""
            ),
            Gen::tri(
                &format!(
                    "smc_core::FilteredDifference::<{ty}>::new_const({}, {})",
                    self.lit("dt", setup.dt),
                    self.lit("tau", tau)
                ),
                ""
            ),
        );
        let with_est =
            format!("smc_core::WithEstimator<{ctrl_ty}, smc_core::FilteredDifference<{ty}>>");
        let mut inner_value =
            format!("smc_core::WithEstimator::new({up}_CONTROLLER, {up}_ESTIMATOR)");
        let with_est = match setup.shaper {
            None => with_est,
            Some(sh) => {
                out.push_str(&format!(
                    "/// The set-point shaper: the reference within the rate v_max (krpm/s)\n\
                     /// and the acceleration a_max (krpm/s^2) limits.\n\
                     pub const {up}_SHAPER: smc_core::Shaper<{ty}> = {};\n\n",
                    Gen::tri(
                        &format!(
                            "smc_core::Shaper::<{ty}>::new_const({}, {}, {})",
                            self.lit("v_max", sh.v_max),
                            self.lit("a_max", sh.a_max),
                            self.lit("dt", setup.dt)
                        ),
                        ""
                    ),
                ));
                inner_value = format!("smc_core::Shaped::new({inner_value}, {up}_SHAPER)");
                format!("smc_core::Shaped<{with_est}, {ty}>")
            }
        };
        match obs {
            None => out.push_str(&format!(
                "/// The controller with its `y'` estimator, built by the compiler; copy\n\
                 /// it (or put it in your interrupt's state) and call `step` once every\n\
                 /// {:?} s with `Measurement::speed(y)` (`y'` estimated) or\n\
                 /// `Measurement::full(y, y_dot)`.\n\
                 pub static {up}: {with_est} = {inner_value};\n",
                setup.dt
            )),
            Some((cpr, (bits, modulus), ff, bw)) => {
                let (encoder, counting) = match modulus {
                    None => (
                        format!("smc_core::Encoder::new({cpr}, {bits})"),
                        String::new(),
                    ),
                    // Encoder::validated is the const check of every field (the
                    // literal in parentheses: it is a `match` scrutinee)
                    Some(n) => (
                        format!(
                            "(smc_core::Encoder {{\n        cpr: {cpr},\n        counter_bits: {bits},\n        \
                             counter_modulus: Some({n}),\n    }})\n    .validated()"
                        ),
                        format!(" counting modulo {n}"),
                    ),
                };
                let full = format!("smc_core::Observed<{with_est}, smc_core::ModelObserver<{ty}>>");
                let built = Gen::tri(
                    &format!(
                        "smc_core::Observed::<{with_est}, smc_core::ModelObserver<{ty}>>::new_const(\n    \
                         {inner_value},\n    {up}_OBSERVER,\n)"
                    ),
                    "",
                );
                let built = if ff {
                    format!("smc_core::Observed {{\n    feed_forward: true,\n    ..{built}\n}}")
                } else {
                    built
                };
                out.push_str(&format!(
                    "/// The model-based encoder observer on the raw count of a {bits}-bit\n\
                     /// counter{counting} of {cpr} counts per revolution (bandwidth\n\
                     /// {bw:?} rad/s).\n\
                     pub const {up}_OBSERVER: smc_core::ModelObserver<{ty}> = {};\n\n\
                     /// The controller with its `y'` estimator, fed by the observer{}, built\n\
                     /// by the compiler; step it once every {:?} s with `Measurement::count(n)`.\n\
                     pub static {up}: {full} = {built};\n",
                    Gen::tri(
                        &format!(
                            "smc_core::ModelObserver::<{ty}>::new_const(\n    &{up}_CONFIG.model,\n    {},\n    {},\n    {},\n)",
                            Gen::tri(&encoder, "    "),
                            self.lit("dt", setup.dt),
                            self.lit("bandwidth", bw),
                        ),
                        ""
                    ),
                    if ff {
                        " (its disturbance estimate fed forward)"
                    } else {
                        ""
                    },
                    setup.dt
                ));
            }
        }
        Ok(out)
    }
}
