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
//!   which compute the decays of the sample period (`exp_m1(-beta dt)`, the
//!   poles) by the same `const fn`s as the run-time build, so the `static`
//!   is the simulated controller, bit for bit in `f64`.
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

mod const_form;
mod fn_form;

use core::fmt;
use std::collections::BTreeSet;

use smc_core::Discretisation;
use smc_core::spec::{
    AnyObserver, ControllerSetup, ControllerSpec, EstimatorSpec, Field, ObserverSpec, ReachingSpec,
    SecondOrderLaw, SecondOrderSpec, SwitchingSpec, ZnMethod,
};
use smc_core::tuning::{self, ZnRule};

/// The precision of the generated controller (smc-core's
/// [`Float`]: `parse` refuses anything but `"f32"`
/// and `"f64"`, naming `float`).
pub use smc_core::spec::Float;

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
/// (naming it), the setup's errors in `f32` (a number that rounds to 0
/// there), `form` for what has no const constructor.
pub fn to_rust(
    setup: &ControllerSetup,
    float: Float,
    form: Form,
    name: &str,
) -> Result<String, ExportError> {
    check_name(name)?;
    // in f64 whatever the setup's own precision: the checks, and the bandwidth
    // its observer's rule gives
    let built = setup.build_as::<f64>()?;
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
    if float == Float::F32 {
        // the numbers as the f32 code holds them, through the same checks:
        // one that rounds to 0 (a `dt` of 1e-300) is refused here, not
        // when the firmware runs
        setup.build_as::<f32>()?;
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

    fn ty(&self) -> &'static str {
        self.float.ty()
    }

    fn use_(&mut self, name: &'static str) -> &'static str {
        self.uses.insert(name);
        name
    }

    /// A member of a family (a switching function, a reaching law), built
    /// at run time: `Name::new(field, ...)?` with its fields in declaration
    /// order, which is the order of its constructor's arguments (a member
    /// without fields is its unit value, `Sign`); numbers as literals,
    /// switching functions as they are built, a formula as its text and
    /// `&[("name", value), ...]`.
    fn member<'a>(
        &mut self,
        name: &'static str,
        fields: impl FnOnce(&mut dyn FnMut(&'static str, Field<'a>)),
    ) -> String {
        let mut args = Vec::new();
        fields(&mut |field, value| {
            args.push(match value {
                Field::Number(v) => self.lit(field, v),
                Field::Switching(w) => self.switching(w),
                Field::Text(t) => format!("{:?}", t.as_str()),
                Field::Params(p) => {
                    let pairs: Vec<String> = p
                        .iter()
                        .map(|(n, v)| format!("({n:?}, {})", self.lit("params", v)))
                        .collect();
                    format!("&[{}]", pairs.join(", "))
                }
            })
        });
        let ty = self.use_(name);
        if args.is_empty() {
            ty.to_owned()
        } else {
            format!("{ty}::new({})?", args.join(", "))
        }
    }

    /// A switching function, built at run time.
    fn switching(&mut self, w: &SwitchingSpec) -> String {
        self.member(w.name(), |visit| w.for_each_field(visit))
    }

    /// A reaching law, built at run time.
    fn reaching(&mut self, r: &ReachingSpec) -> String {
        self.member(r.name(), |visit| r.for_each_field(visit))
    }

    /// `let config = SecondOrderConfig { model, .. };` of a 2-SMC at the
    /// function's `dt` and `u_max`.
    fn second_order_config(&mut self, setup: &ControllerSetup, p: &SecondOrderSpec) -> String {
        let f = self.second_order_fields(setup, p, "        ", ("dt", "u_max"));
        self.use_("SecondOrderConfig");
        format!("    let config = SecondOrderConfig {{\n        model,\n{f}    }};\n")
    }

    /// The fields of a `SecondOrderConfig` literal (after `model`),
    /// indented by `ind`.
    fn second_order_fields(
        &mut self,
        setup: &ControllerSetup,
        p: &SecondOrderSpec,
        ind: &str,
        dt_u_max: (&str, &str),
    ) -> String {
        let (surface, bumpless) = (&p.surface, p.bumpless);
        self.use_("EquivalentForm");
        let form = if p.printed { "PrintedE12" } else { "Derived" };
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
            self.lit("lambda1", p.lambda1),
            self.lit("ks", p.ks),
            surface.on_surface,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use smc_core::spec::ObserverSpec;

    fn setups() -> Vec<ControllerSetup> {
        let mut out = Vec::new();
        let implicit = [
            ControllerSpec::prrl_implicit(),
            ControllerSpec::Reaching2Smc {
                surface: smc_core::spec::SurfaceSpec::default(),
                lambda1: 1.0,
                ks: 1.5,
                switching: SwitchingSpec::Sign,
                reaching: ReachingSpec::PowerRate {
                    k: 20.0,
                    alpha: 0.7,
                },
                bumpless: true,
                discretisation: Discretisation::Implicit,
            },
            ControllerSpec::Smc {
                lc: 80.0,
                k_sw: 1.5,
                switching: SwitchingSpec::Saturation { phi: 6.0 },
                discretisation: Discretisation::Implicit,
            },
            ControllerSpec::SmcReaching {
                lc: 80.0,
                reaching: ReachingSpec::ConstantRate {
                    eps: 200.0,
                    switching: SwitchingSpec::Sign,
                },
                discretisation: Discretisation::Implicit,
            },
            ControllerSpec::SuperTwisting {
                lc: 80.0,
                k1: 500.0,
                k2: 1e5,
                discretisation: Discretisation::Implicit,
            },
            ControllerSpec::eker(SwitchingSpec::Sign).implicit(),
        ];
        for spec in ControllerSpec::examples().chain(implicit) {
            let base = ControllerSetup::new(spec);
            out.push(base);
            out.push(base.with_observer(ObserverSpec::Tracking {
                cpr: 4096,
                counter_bits: 16,
                counter_modulus: None,
                bandwidth: None,
            }));
            let model = base.with_observer(ObserverSpec::Model {
                cpr: 65_536,
                counter_bits: 16,
                counter_modulus: None,
                bandwidth: None,
                feed_forward: false,
            });
            out.push(model);
            out.push(model.with_supervision(smc_core::spec::SupervisionSpec::default()));
            let shaper = smc_core::spec::ShaperSpec {
                v_max: 20.0,
                a_max: 500.0,
            };
            out.push(base.with_shaper(shaper));
            out.push(model.with_shaper(shaper));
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
                // an implicit Eker is written as its widened boundary layer
                let implicit = s.controller.discretisation() == Some(Discretisation::Implicit)
                    && !matches!(s.controller, ControllerSpec::Eker { .. });
                assert_eq!(code.contains("Implicit"), implicit, "{code}");
                assert_eq!(
                    code.contains("Supervised::new"),
                    s.supervision.is_some(),
                    "{code}"
                );
                assert!(code.contains("WithEstimator::checked"), "{code}");
                assert_eq!(code.contains("Shaped::new"), s.shaper.is_some(), "{code}");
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

    /// A number that rounds to 0 in `f32` is refused by the `f32` export,
    /// naming it, as the `f32` build refuses it; `f64` writes it.
    #[test]
    fn a_number_lost_in_f32_is_refused() {
        let setup = ControllerSetup {
            dt: 1e-300,
            ..ControllerSetup::default()
        };
        assert!(setup.build_as::<f64>().is_ok());
        for form in [Form::Fn, Form::Const] {
            let e = to_rust(&setup, Float::F32, form, "c").unwrap_err();
            assert_eq!(e.name(), "dt", "{e}");
            assert!(to_rust(&setup, Float::F64, form, "c").is_ok());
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
                        discretisation: Discretisation::Explicit,
                        ..
                    }
                    | ControllerSpec::Reaching2Smc {
                        reaching: ReachingSpec::PowerRate { .. },
                        switching: SwitchingSpec::Sign | SwitchingSpec::Tanh { .. },
                        ..
                    }
            ) && !matches!(s.observer, Some(ObserverSpec::Tracking { .. }))
                && s.supervision.is_none();
            let implicit = s.controller.discretisation() == Some(Discretisation::Implicit)
                && !matches!(s.controller, ControllerSpec::Eker { .. });
            match to_rust(&s, Float::F32, Form::Const, "ctrl") {
                Ok(code) => {
                    assert!(supported, "{s:?}");
                    assert!(code.contains("pub static CTRL: "), "{code}");
                    assert_eq!(code.contains("Implicit::<"), implicit, "{code}");
                    assert_eq!(
                        code.contains("Shaper::<f32>::new_const"),
                        s.shaper.is_some()
                    );
                }
                Err(e) => {
                    assert!(!supported, "{s:?}: {e}");
                    let name = if s.supervision.is_some() {
                        "supervision"
                    } else {
                        "form"
                    };
                    assert!(e.name() == name || e.name() == "form", "{e}");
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

    /// A counter of another modulus is written where the encoder is:
    /// `modulo` in the fn form (observer and supervisor), the field in the
    /// const form; without one, neither.
    #[test]
    fn the_counter_modulus_is_exported() {
        let obs = ObserverSpec::Model {
            cpr: 4000,
            counter_bits: 16,
            counter_modulus: Some(4000),
            bandwidth: None,
            feed_forward: false,
        };
        let base = ControllerSetup::default().with_observer(obs);
        let sup = base.with_supervision(smc_core::spec::SupervisionSpec::default());
        let code = to_rust(&sup, Float::F32, Form::Fn, "ctrl").unwrap();
        assert_eq!(
            code.matches("Encoder::new(4000, 16)?.modulo(4000)?")
                .count(),
            2,
            "{code}"
        );
        let code = to_rust(&base, Float::F32, Form::Const, "ctrl").unwrap();
        assert!(code.contains("counter_modulus: Some(4000),"), "{code}");
        assert!(code.contains(".validated()"), "{code}");
        assert!(code.contains("counting modulo 4000"), "{code}");
        let plain = base.with_observer(obs.with_counter_modulus(None));
        for form in [Form::Fn, Form::Const] {
            let code = to_rust(&plain, Float::F32, form, "ctrl").unwrap();
            assert!(
                !code.contains("modulo") && !code.contains("counter_modulus"),
                "{code}"
            );
        }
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
            discretisation: smc_core::Discretisation::Explicit,
        });
        let e = to_rust(&big, Float::F32, Form::Fn, "c").unwrap_err();
        assert_eq!(e.name(), "k2", "{e}");
        assert!(to_rust(&big, Float::F64, Form::Fn, "c").is_ok());
    }
}
