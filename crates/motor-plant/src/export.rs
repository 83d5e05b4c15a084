//! Rust source for firmware from a [`ControllerSetup`]: the code that
//! builds, with `smc-core` alone (`no_std`), exactly the controller
//! [`ControllerSetup::build`] builds for the simulation, in `f32` or `f64`.
//!
//! The generated code constructs the same types the setup builds: the
//! controller of its [`ControllerSpec`], wrapped in its `y'` estimator
//! ([`WithEstimator`](smc_core::WithEstimator): a step with
//! `Measurement::speed(y)` estimates `y'` as the simulation does, a
//! measured `y'` passes through), fed by its encoder observer when it has
//! one ([`Observed`](smc_core::Observed): a step with
//! `Measurement::count(n)` takes speed and acceleration from the raw
//! count). Every number is written out exactly: in `f64` the setup's
//! number (`{:?}`, which reads back to the same bits), in `f32` the nearest
//! `f32` of it. Numbers the setup derives (the model of a
//! [`ModelSpec`](smc_core::spec::ModelSpec) other than explicit
//! coefficients, the Ziegler-Nichols gains of a `PidZn`, the observer's
//! bandwidth from its tuning rule) are written as the setup computes them
//! in `f64`. Stepped on the same inputs, the `f64` function's controller
//! gives the outputs of the built [`AnyController`](smc_core::spec::AnyController)
//! bit for bit.
//!
//! Two forms ([`Form`]):
//!
//! - [`Form::Fn`]: a function `name() -> Result<impl Controller<T>,
//!   smc_core::Error>` built at run time; every setup that builds.
//! - [`Form::Const`]: `static` items built by the compiler with the const
//!   constructors of [`smc_core::const_build`] (a bad number fails the build),
//!   with the transcendental numbers of the construction (`exp_m1(-beta
//!   dt)` of the surface filter, the estimator's pole `exp(-dt / tau)`, the
//!   observer's pole `exp(-bandwidth dt)`) written out as the target
//!   computes them (the `libm` crate, which smc-core uses without `std`).
//!   The const constructors cover the 2-SMC controllers whose laws have
//!   one (`Prrl`; `Eker` with `Sign` or `Tanh`; `Reaching2Smc` with the
//!   power rate law and `Sign` or `Tanh`), the filtered-difference
//!   estimator and the model observer; anything else is refused with an
//!   error naming `form`.
//!
//! The names used are those of smc-core's crate root, written in full
//! (`smc_core::Tanh`), so that several generated items can share a module.
//!
//! # From a build script
//!
//! ```
//! use motor_plant::controllers::{ControllerSetup, ControllerSpec};
//! use motor_plant::export::{Float, Form, to_rust};
//!
//! // in build.rs: the setup (here the paper's PRRL 2-SMC; in practice
//! // `serde_json::from_str` of the JSON the simulation ran, e.g.
//! // `smc.Controller.to_json()` in Python) ...
//! let setup = ControllerSetup::new(ControllerSpec::prrl());
//! let code = to_rust(&setup, Float::F32, Form::Fn, "controller").unwrap();
//! assert!(code.contains("pub fn controller()"));
//! // ... written to OUT_DIR and included by the firmware:
//! // std::fs::write(Path::new(&env::var("OUT_DIR")?).join("controller.rs"), code)?;
//! // in src/main.rs: include!(concat!(env!("OUT_DIR"), "/controller.rs"));
//! ```

use core::fmt;
use std::collections::BTreeSet;

use smc_core::spec::{
    AnyObserver, ControllerSetup, ControllerSpec, EstimatorSpec, ObserverSpec, ReachingSpec,
    SurfaceSpec, SwitchingSpec, ZnMethod,
};
use smc_core::tuning::{self, ZnRule};

/// The precision of the generated controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Float {
    /// `f32` (single-precision FPU microcontrollers).
    F32,
    /// `f64`: bit for bit the simulated controller.
    F64,
}

impl Float {
    /// `"f32"` or `"f64"`; otherwise an error naming `float`.
    pub fn parse(text: &str) -> Result<Self, ExportError> {
        match text {
            "f32" => Ok(Float::F32),
            "f64" => Ok(Float::F64),
            _ => Err(ExportError::refused("float", "must be 'f32' or 'f64'")),
        }
    }
    /// The Rust type's name.
    pub fn ty(self) -> &'static str {
        match self {
            Float::F32 => "f32",
            Float::F64 => "f64",
        }
    }
}

/// The shape of the generated code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// A function building the controller at run time.
    Fn,
    /// `static` items built by the compiler (const constructors).
    Const,
}

impl Form {
    /// `"fn"` or `"const"`; otherwise an error naming `form`.
    pub fn parse(text: &str) -> Result<Self, ExportError> {
        match text {
            "fn" => Ok(Form::Fn),
            "const" => Ok(Form::Const),
            _ => Err(ExportError::refused("form", "must be 'fn' or 'const'")),
        }
    }
}

/// Why a setup was not exported.
#[derive(Debug, Clone, PartialEq)]
pub enum ExportError {
    /// The setup does not build: the error names the parameter.
    Invalid(smc_core::Error),
    /// The export is refused: `name` is the parameter (of [`to_rust`] or of
    /// the setup), `why` says why.
    Refused {
        /// The parameter.
        name: &'static str,
        /// Why.
        why: String,
    },
}

impl ExportError {
    fn refused(name: &'static str, why: impl Into<String>) -> Self {
        ExportError::Refused {
            name,
            why: why.into(),
        }
    }
    /// The parameter the error names.
    pub fn name(&self) -> &'static str {
        match self {
            ExportError::Invalid(e) => e.name(),
            ExportError::Refused { name, .. } => name,
        }
    }
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExportError::Invalid(e) => write!(f, "{e}"),
            ExportError::Refused { name, why } => write!(f, "`{name}`: {why}"),
        }
    }
}

impl std::error::Error for ExportError {}

impl From<smc_core::Error> for ExportError {
    fn from(e: smc_core::Error) -> Self {
        ExportError::Invalid(e)
    }
}

/// The words Rust reserves (strict, reserved and edition-2024 keywords,
/// and `_`): no name of a generated item.
const RUST_KEYWORDS: [&str; 53] = [
    "_", "abstract", "as", "async", "await", "become", "box", "break", "const", "continue",
    "crate", "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "try", "type",
    "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// `name` is an ASCII identifier and no keyword: an error naming `name`.
pub fn check_name(name: &str) -> Result<(), ExportError> {
    if name.is_empty()
        || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        || name.starts_with(|c: char| c.is_ascii_digit())
    {
        return Err(ExportError::refused("name", "must be a Rust identifier"));
    }
    if RUST_KEYWORDS.contains(&name) {
        return Err(ExportError::refused(
            "name",
            format!("{name:?} is a Rust keyword, not an identifier; choose another name"),
        ));
    }
    Ok(())
}

/// The Rust source that builds `setup`'s controller in `float` precision,
/// as a function (`Form::Fn`) or `static` items (`Form::Const`) named after
/// `name` (see the module docs). Errors: the setup's own (it is built
/// first), `name` not an identifier, a number that overflows `f32`
/// (naming it), `form` for what has no const constructor.
pub fn to_rust(
    setup: &ControllerSetup,
    float: Float,
    form: Form,
    name: &str,
) -> Result<String, ExportError> {
    check_name(name)?;
    let built = setup.build()?;
    let mut g = Gen {
        float,
        uses: BTreeSet::new(),
        overflow: None,
    };
    let observer_bw = built.observer.map(|o| match o {
        AnyObserver::Tracking(t) => t.bandwidth(),
        AnyObserver::Model(m) => m.bandwidth(),
    });
    let json = serde_json::to_string(setup)
        .map_err(|e| ExportError::refused("setup", format!("has no JSON form ({e})")))?;
    let code = match form {
        Form::Fn => g.fn_form(setup, name, observer_bw)?,
        Form::Const => g.const_form(setup, name, observer_bw)?,
    };
    if let Some((what, x)) = g.overflow {
        return Err(ExportError::Refused {
            name: what,
            why: format!(
                "{x:e} overflows f32 (largest {:e}): export with float='f64'",
                f32::MAX
            ),
        });
    }
    let form_text = match form {
        Form::Fn => "fn",
        Form::Const => "const",
    };
    Ok(format!(
        "// Generated by motor_plant::export::to_rust(float={:?}, form={form_text:?}) from the\n\
         // controller's setup (the data the simulation builds it from):\n\
         // {json}\n\
         // Units: speed in krpm (rpm / 1000), voltage in V, time in s.\n\n{code}",
        float.ty()
    ))
}

/// The generator's state: the precision, the names used (for the
/// function's `use` line) and the first number that overflows `f32`.
struct Gen {
    float: Float,
    uses: BTreeSet<&'static str>,
    overflow: Option<(&'static str, f64)>,
}

impl Gen {
    /// `x` as a literal of the target type, with its suffix: in `f32` the
    /// nearest `f32`.
    fn lit(&mut self, what: &'static str, x: f64) -> String {
        match self.float {
            Float::F64 => format!("{x:?}_f64"),
            Float::F32 => {
                let v = x as f32;
                if !v.is_finite() && x.is_finite() && self.overflow.is_none() {
                    self.overflow = Some((what, x));
                }
                format!("{v:?}_f32")
            }
        }
    }

    /// The value the target holds for `x` (in `f64`).
    fn val(&self, x: f64) -> f64 {
        match self.float {
            Float::F64 => x,
            Float::F32 => f64::from(x as f32),
        }
    }

    fn ty(&self) -> &'static str {
        self.float.ty()
    }

    fn use_(&mut self, name: &'static str) -> &'static str {
        self.uses.insert(name);
        name
    }

    /// A switching function, built at run time.
    fn switching(&mut self, w: &SwitchingSpec) -> String {
        match *w {
            SwitchingSpec::Sign => self.use_("Sign").to_owned(),
            SwitchingSpec::Tanh { omega } => {
                format!("{}::new({})?", self.use_("Tanh"), self.lit("omega", omega))
            }
            SwitchingSpec::Saturation { phi } => {
                format!(
                    "{}::new({})?",
                    self.use_("Saturation"),
                    self.lit("phi", phi)
                )
            }
            SwitchingSpec::Smooth { delta } => {
                format!(
                    "{}::new({})?",
                    self.use_("Smooth"),
                    self.lit("delta", delta)
                )
            }
        }
    }

    /// A reaching law, built at run time.
    fn reaching(&mut self, r: &ReachingSpec) -> String {
        match *r {
            ReachingSpec::ConstantRate { eps, switching } => {
                let eps = self.lit("eps", eps);
                let w = self.switching(&switching);
                format!("{}::new({eps}, {w})?", self.use_("ConstantRate"))
            }
            ReachingSpec::Exponential { eps, q, switching } => {
                let (eps, q) = (self.lit("eps", eps), self.lit("q", q));
                let w = self.switching(&switching);
                format!("{}::new({eps}, {q}, {w})?", self.use_("Exponential"))
            }
            ReachingSpec::PowerRate { k, alpha } => {
                let (k, alpha) = (self.lit("k", k), self.lit("alpha", alpha));
                format!("{}::new({k}, {alpha})?", self.use_("PowerRate"))
            }
            ReachingSpec::DoublePower {
                k1,
                alpha1,
                k2,
                alpha2,
            } => {
                let args = [
                    self.lit("k1", k1),
                    self.lit("alpha1", alpha1),
                    self.lit("k2", k2),
                    self.lit("alpha2", alpha2),
                ];
                format!("{}::new({})?", self.use_("DoublePower"), args.join(", "))
            }
        }
    }

    /// `let config = SecondOrderConfig { model, .. };` of a 2-SMC at the
    /// function's `dt` and `u_max`.
    fn second_order_config(
        &mut self,
        setup: &ControllerSetup,
        surface: &SurfaceSpec,
        lambda1: f64,
        ks: f64,
        bumpless: bool,
        printed: bool,
    ) -> String {
        let f = self.second_order_fields(
            setup,
            surface,
            lambda1,
            ks,
            bumpless,
            printed,
            "        ",
            ("dt", "u_max"),
        );
        self.use_("SecondOrderConfig");
        format!("    let config = SecondOrderConfig {{\n        model,\n{f}    }};\n")
    }

    /// The fields of a `SecondOrderConfig` literal (after `model`),
    /// indented by `ind`.
    #[allow(clippy::too_many_arguments)]
    fn second_order_fields(
        &mut self,
        setup: &ControllerSetup,
        surface: &SurfaceSpec,
        lambda1: f64,
        ks: f64,
        bumpless: bool,
        printed: bool,
        ind: &str,
        dt_u_max: (&str, &str),
    ) -> String {
        self.use_("EquivalentForm");
        let form = if printed { "PrintedE12" } else { "Derived" };
        let (dt, u_max) = if dt_u_max.0.is_empty() {
            (
                format!("dt: {}", self.lit("dt", setup.dt)),
                format!("u_max: {}", self.lit("u_max", setup.u_max)),
            )
        } else {
            (dt_u_max.0.to_owned(), dt_u_max.1.to_owned())
        };
        let q = if dt_u_max.0.is_empty() {
            "smc_core::"
        } else {
            ""
        };
        format!(
            "{ind}kp: {},\n{ind}ki: {},\n{ind}kd: {},\n{ind}beta: {},\n{ind}lambda1: {},\n{ind}ks: {},\n\
             {ind}{dt},\n{ind}{u_max},\n{ind}bumpless: {bumpless},\n{ind}on_surface: {},\n\
             {ind}form: {q}EquivalentForm::{form},\n",
            self.lit("kp", surface.kp),
            self.lit("ki", surface.ki),
            self.lit("kd", surface.kd),
            self.lit("beta", surface.beta),
            self.lit("lambda1", lambda1),
            self.lit("ks", ks),
            surface.on_surface,
        )
    }

    /// The `fn` form.
    fn fn_form(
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
        let mut needs_model = matches!(setup.observer, Some(ObserverSpec::Model { .. }));
        body.push_str(&format!(
            "    let dt = {};\n    let u_max = {};\n",
            self.lit("dt", setup.dt),
            self.lit("u_max", setup.u_max)
        ));
        self.use_("Controller");
        let ctrl = match setup.controller {
            ControllerSpec::Prrl {
                surface,
                lambda1,
                ks,
                omega,
                k,
                alpha,
                bumpless,
                printed,
            } => {
                needs_model = true;
                let config =
                    self.second_order_config(setup, &surface, lambda1, ks, bumpless, printed);
                format!(
                    "{config}    \
                     // power rate reaching law: k, alpha; tanh width omega\n    \
                     let controller = {}::prrl(config, {}, {}, {})?;\n",
                    self.use_("Prrl2Smc"),
                    self.lit("k", k),
                    self.lit("alpha", alpha),
                    self.lit("omega", omega)
                )
            }
            ControllerSpec::Eker {
                surface,
                lambda1,
                ks,
                switching,
                bumpless,
            } => {
                needs_model = true;
                let config =
                    self.second_order_config(setup, &surface, lambda1, ks, bumpless, false);
                let w = self.switching(&switching);
                format!(
                    "{config}    \
                     let controller = {}::eker(config, {w})?;\n",
                    self.use_("Eker2Smc"),
                )
            }
            ControllerSpec::Reaching2Smc {
                surface,
                lambda1,
                ks,
                switching,
                reaching,
                bumpless,
            } => {
                needs_model = true;
                let config =
                    self.second_order_config(setup, &surface, lambda1, ks, bumpless, false);
                let r = self.reaching(&reaching);
                let w = self.switching(&switching);
                format!(
                    "{config}    \
                     let controller = {}::new(config, {}({r}), {w})?;\n",
                    self.use_("SecondOrderSmc"),
                    self.use_("ReachingTerm"),
                )
            }
            ControllerSpec::Smc {
                lc,
                k_sw,
                switching,
            } => {
                needs_model = true;
                let w = self.switching(&switching);
                format!(
                    "    let config = {} {{ model, lc: {}, dt, u_max }};\n    \
                     // switching gain k_sw (V): the constant rate k_sw Cn\n    \
                     let controller = {}::classic(config, {}, {w})?;\n",
                    self.use_("SmcConfig"),
                    self.lit("lc", lc),
                    self.use_("Smc"),
                    self.lit("k_sw", k_sw),
                )
            }
            ControllerSpec::SmcReaching { lc, reaching } => {
                needs_model = true;
                let r = self.reaching(&reaching);
                format!(
                    "    let config = {} {{ model, lc: {}, dt, u_max }};\n    \
                     let controller = {}::new(config, {r})?;\n",
                    self.use_("SmcConfig"),
                    self.lit("lc", lc),
                    self.use_("Smc"),
                )
            }
            ControllerSpec::SuperTwisting { lc, k1, k2 } => {
                needs_model = true;
                format!(
                    "    let controller = {}::new({} {{\n        model,\n        lc: {},\n        \
                     k1: {},\n        k2: {},\n        dt,\n        u_max,\n    }})?;\n",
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
        match (setup.observer, observer_bw) {
            (Some(obs), Some(bw)) => {
                let (cpr, bits) = obs.encoder_cpr_bits();
                self.use_("Encoder");
                let bw_lit = self.lit("bandwidth", bw);
                let (ty_name, args, ff) = match obs {
                    ObserverSpec::Tracking { .. } => (
                        self.use_("TrackingObserver"),
                        format!("Encoder::new({cpr}, {bits})?, dt, {bw_lit}"),
                        false,
                    ),
                    ObserverSpec::Model { feed_forward, .. } => (
                        self.use_("ModelObserver"),
                        format!("&model, Encoder::new({cpr}, {bits})?, dt, {bw_lit}"),
                        feed_forward,
                    ),
                };
                self.use_("Observed");
                body.push_str(&format!(
                    "    // speed and acceleration from the raw count (steps with Measurement::count)\n    \
                     let observer = {ty_name}::new({args})?;\n"
                ));
                if ff {
                    body.push_str(
                        "    Ok(Observed::new(controller, observer)?.with_feed_forward(true))\n",
                    );
                } else {
                    body.push_str("    Observed::new(controller, observer)\n");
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

    /// `match $call { Ok(x) => x, Err(e) => e.fail_build() }`, indented.
    fn tri(call: &str, ind: &str) -> String {
        format!(
            "match {call} {{\n{ind}    Ok(x) => x,\n{ind}    Err(e) => e.fail_build(),\n{ind}}}"
        )
    }

    /// The `const` form.
    fn const_form(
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
        let power_rate = |g: &mut Gen, k: f64, alpha: f64| {
            format!(
                "smc_core::ReachingTerm({})",
                Gen::tri(
                    &format!(
                        "smc_core::PowerRate::<{ty}>::new_const({}, {})",
                        g.lit("k", k),
                        g.lit("alpha", alpha)
                    ),
                    "    "
                )
            )
        };
        let (surface, lambda1, ks, bumpless, printed, ctrl_ty, term, w) = match setup.controller {
            ControllerSpec::Prrl {
                surface,
                lambda1,
                ks,
                omega,
                k,
                alpha,
                bumpless,
                printed,
            } => {
                let (wt, w) = sw_const(self, &SwitchingSpec::Tanh { omega })?;
                let _ = wt;
                (
                    surface,
                    lambda1,
                    ks,
                    bumpless,
                    printed,
                    format!("smc_core::Prrl2Smc<{ty}>"),
                    power_rate(self, k, alpha),
                    w,
                )
            }
            ControllerSpec::Eker {
                surface,
                lambda1,
                ks,
                switching,
                bumpless,
            } => {
                let (wt, w) = sw_const(self, &switching)?;
                (
                    surface,
                    lambda1,
                    ks,
                    bumpless,
                    false,
                    format!("smc_core::Eker2Smc<{ty}, {wt}>"),
                    "smc_core::MeasuredRate".to_owned(),
                    w,
                )
            }
            ControllerSpec::Reaching2Smc {
                surface,
                lambda1,
                ks,
                switching,
                reaching,
                bumpless,
            } => {
                let ReachingSpec::PowerRate { k, alpha } = reaching else {
                    return Err(no_const(&format!("the reaching law {}", reaching.name())));
                };
                let (wt, w) = sw_const(self, &switching)?;
                (
                    surface,
                    lambda1,
                    ks,
                    bumpless,
                    false,
                    format!(
                        "smc_core::SecondOrderSmc<{ty}, smc_core::ReachingTerm<smc_core::PowerRate<{ty}>>, {wt}>"
                    ),
                    power_rate(self, k, alpha),
                    w,
                )
            }
            other => {
                return Err(no_const(&format!(
                    "the controller {} (only the 2-SMC controllers Prrl, Eker, Reaching2Smc have one)",
                    other.name()
                )));
            }
        };
        let EstimatorSpec::FilteredDifference { tau } = setup.estimator else {
            return Err(no_const("the Levant estimator"));
        };
        let obs = match setup.observer {
            None => None,
            Some(ObserverSpec::Model {
                cpr,
                counter_bits,
                feed_forward,
                ..
            }) => Some((
                cpr,
                counter_bits,
                feed_forward,
                observer_bw.unwrap_or(f64::NAN),
            )),
            Some(ObserverSpec::Tracking { .. }) => {
                return Err(no_const("the tracking observer"));
            }
        };
        let m = setup.model.model()?;
        let fields = self.second_order_fields(
            setup,
            &surface,
            lambda1,
            ks,
            bumpless,
            printed,
            "    ",
            ("", ""),
        );
        // the transcendental numbers, as the target computes them (libm)
        let (dt, beta) = (self.val(setup.dt), self.val(surface.beta));
        let em1 = match self.float {
            Float::F32 => f64::from(libm::expm1f(-(beta as f32) * (dt as f32))),
            Float::F64 => libm::expm1(-beta * dt),
        };
        let tau_v = self.val(tau);
        let est_pole = if tau_v > 0.0 {
            match self.float {
                Float::F32 => f64::from(libm::expf(-(dt as f32) / (tau_v as f32))),
                Float::F64 => libm::exp(-dt / tau_v),
            }
        } else {
            0.0
        };
        let mut out = format!(
            "/// The configuration of the 2-SMC.\n\
             pub const {up}_CONFIG: smc_core::SecondOrderConfig<{ty}> = smc_core::SecondOrderConfig {{\n    \
             model: smc_core::NominalModel {{\n        an: {},\n        bn: {},\n        cn: {},\n    }},\n\
             {fields}}};\n\n\
             /// `exp_m1(-beta dt)`, the surface filter's decay minus one, as the\n\
             /// target computes it (checked by the compiler against the\n\
             /// configuration).\n\
             pub const {up}_EXP_M1_BETA_DT: {ty} = {};\n\n\
             /// The 2-SMC alone (it needs `y'` measured).\n\
             pub const {up}_CONTROLLER: {ctrl_ty} = {};\n\n\
             /// `exp(-dt / tau)`, the pole of the `y'` estimator's low-pass, as the\n\
             /// target computes it.\n\
             pub const {up}_ESTIMATOR_POLE: {ty} = {};\n\n\
             /// The `y'` estimator (filtered difference, tau = {tau:?} s).\n\
             pub const {up}_ESTIMATOR: smc_core::FilteredDifference<{ty}> = {};\n\n",
            self.lit("an", m.an),
            self.lit("bn", m.bn),
            self.lit("cn", m.cn),
            self.lit("exp_m1_beta_dt", em1),
            Gen::tri(
                &format!(
                    "{}::new_const(\n    &{up}_CONFIG,\n    {up}_EXP_M1_BETA_DT,\n    {term},\n    {w},\n)",
                    ctrl_ty.replacen('<', "::<", 1)
                ),
                ""
            ),
            self.lit("pole", est_pole),
            Gen::tri(
                &format!(
                    "smc_core::FilteredDifference::<{ty}>::new_const({}, {}, {up}_ESTIMATOR_POLE)",
                    self.lit("dt", setup.dt),
                    self.lit("tau", tau)
                ),
                ""
            ),
        );
        let with_est =
            format!("smc_core::WithEstimator<{ctrl_ty}, smc_core::FilteredDifference<{ty}>>");
        match obs {
            None => out.push_str(&format!(
                "/// The controller with its `y'` estimator, built by the compiler; copy\n\
                 /// it (or put it in your interrupt's state) and call `step` once every\n\
                 /// {:?} s with `Measurement::speed(y)` (`y'` estimated) or\n\
                 /// `Measurement::full(y, y_dot)`.\n\
                 pub static {up}: {with_est} = smc_core::WithEstimator::new({up}_CONTROLLER, {up}_ESTIMATOR);\n",
                setup.dt
            )),
            Some((cpr, bits, ff, bw)) => {
                let bw_v = self.val(bw);
                let pole = libm::exp(-bw_v * dt);
                let full = format!("smc_core::Observed<{with_est}, smc_core::ModelObserver<{ty}>>");
                let built = Gen::tri(
                    &format!(
                        "smc_core::Observed::<{with_est}, smc_core::ModelObserver<{ty}>>::new_const(\n    \
                         smc_core::WithEstimator::new({up}_CONTROLLER, {up}_ESTIMATOR),\n    {up}_OBSERVER,\n)"
                    ),
                    "",
                );
                let built = if ff {
                    format!("smc_core::Observed {{\n    feed_forward: true,\n    ..{built}\n}}")
                } else {
                    built
                };
                out.push_str(&format!(
                    "/// `exp(-bandwidth dt)`, the observer's pole, as the target computes it\n\
                     /// (bandwidth {bw:?} rad/s).\n\
                     pub const {up}_OBSERVER_POLE: f64 = {pole:?};\n\n\
                     /// The model-based encoder observer on the raw count of a {bits}-bit\n\
                     /// counter of {cpr} counts per revolution.\n\
                     pub const {up}_OBSERVER: smc_core::ModelObserver<{ty}> = {};\n\n\
                     /// The controller with its `y'` estimator, fed by the observer{}, built\n\
                     /// by the compiler; step it once every {:?} s with `Measurement::count(n)`.\n\
                     pub static {up}: {full} = {built};\n",
                    Gen::tri(
                        &format!(
                            "smc_core::ModelObserver::<{ty}>::new_const(\n    &{up}_CONFIG.model,\n    {},\n    {},\n    {},\n    {up}_OBSERVER_POLE,\n)",
                            Gen::tri(&format!("smc_core::Encoder::new({cpr}, {bits})"), "    "),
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

#[cfg(test)]
mod tests {
    use super::*;
    use smc_core::spec::ObserverSpec;

    fn setups() -> Vec<ControllerSetup> {
        let mut out = Vec::new();
        for spec in ControllerSpec::examples() {
            let base = ControllerSetup::new(spec);
            out.push(base);
            out.push(base.with_observer(ObserverSpec::Tracking {
                cpr: 4096,
                counter_bits: 16,
                bandwidth: None,
            }));
            out.push(base.with_observer(ObserverSpec::Model {
                cpr: 65_536,
                counter_bits: 16,
                bandwidth: None,
                feed_forward: false,
            }));
        }
        out
    }

    /// Every family, both precisions: a function with the estimator and
    /// (when the setup has one) the observer, and only the precision's
    /// literals.
    #[test]
    fn every_family_exports_as_a_function() {
        for s in setups() {
            for float in [Float::F32, Float::F64] {
                let code = to_rust(&s, float, Form::Fn, "ctrl").unwrap();
                assert!(code.contains("pub fn ctrl()"), "{code}");
                assert!(code.contains("WithEstimator::checked"), "{code}");
                assert_eq!(
                    code.contains("Observed::new"),
                    s.observer.is_some(),
                    "{code}"
                );
                let other = match float {
                    Float::F32 => "_f64",
                    Float::F64 => "_f32",
                };
                assert!(!code.contains(other), "{code}");
            }
        }
    }

    /// The const form where smc-core has const constructors; `form`
    /// named otherwise.
    #[test]
    fn const_form_or_an_error_naming_form() {
        for s in setups() {
            let supported = matches!(
                s.controller,
                ControllerSpec::Prrl { .. }
                    | ControllerSpec::Eker {
                        switching: SwitchingSpec::Sign | SwitchingSpec::Tanh { .. },
                        ..
                    }
                    | ControllerSpec::Reaching2Smc {
                        reaching: ReachingSpec::PowerRate { .. },
                        switching: SwitchingSpec::Sign | SwitchingSpec::Tanh { .. },
                        ..
                    }
            ) && !matches!(s.observer, Some(ObserverSpec::Tracking { .. }));
            match to_rust(&s, Float::F32, Form::Const, "ctrl") {
                Ok(code) => {
                    assert!(supported, "{s:?}");
                    assert!(code.contains("pub static CTRL: "), "{code}");
                }
                Err(e) => {
                    assert!(!supported, "{s:?}: {e}");
                    assert_eq!(e.name(), "form", "{e}");
                }
            }
        }
        let levant = ControllerSetup {
            estimator: EstimatorSpec::levant(2000.0),
            ..ControllerSetup::default()
        };
        assert_eq!(
            to_rust(&levant, Float::F64, Form::Const, "c")
                .unwrap_err()
                .name(),
            "form"
        );
        assert!(to_rust(&levant, Float::F64, Form::Fn, "c").is_ok());
    }

    #[test]
    fn bad_arguments_name_the_parameter() {
        let s = ControllerSetup::default();
        for bad in ["", "1x", "a b", "fn", "static", "Self"] {
            assert_eq!(
                to_rust(&s, Float::F32, Form::Fn, bad).unwrap_err().name(),
                "name"
            );
        }
        assert_eq!(Float::parse("f16").unwrap_err().name(), "float");
        assert_eq!(Form::parse("static").unwrap_err().name(), "form");
        let bad = ControllerSetup { dt: 0.0, ..s };
        assert_eq!(
            to_rust(&bad, Float::F32, Form::Fn, "c").unwrap_err(),
            ExportError::Invalid(smc_core::Error::NotPositive("dt"))
        );
        let big = ControllerSetup::new(ControllerSpec::SuperTwisting {
            lc: 80.0,
            k1: 500.0,
            k2: 1e40,
        });
        let e = to_rust(&big, Float::F32, Form::Fn, "c").unwrap_err();
        assert_eq!(e.name(), "k2", "{e}");
        assert!(to_rust(&big, Float::F64, Form::Fn, "c").is_ok());
    }
}
