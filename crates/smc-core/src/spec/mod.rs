//! Controllers as plain data (feature `serde`): a [`ControllerSpec`] names
//! a controller of this crate and its parameters, and
//! [`ControllerSetup::build`] turns it into an [`AnyController`], one
//! concrete type that the simulation (`motor-plant`), the Python bindings
//! and the benchmarks all step. Building from data in one place is what
//! makes a Python run and a Rust run of the same scenario identical.
//!
//! # Why here
//!
//! The specifications are a `serde` feature of this crate rather than a
//! crate of their own because every layer above needs them: the plant
//! crate's scenarios name a [`ModelSpec`] and its paper cases name
//! controllers, the bindings build from them, the benchmarks and fuzz
//! targets too. Below the plant crate they can only live in this crate or
//! in a third published crate; the feature keeps the layering `smc-core`
//! -> `motor-plant` -> bindings with nothing new to publish. The specs are
//! `Copy` and allocation-free, so the feature builds for `no_std` targets
//! as well; without it this module does not exist and `serde` is not a
//! dependency.
//!
//! # One file per family, one declaration per member
//!
//! | family | file | spec | built | trait |
//! |---|---|---|---|---|
//! | switching functions | `switching.rs` | [`SwitchingSpec`] | [`AnySwitching`] | [`SwitchingFunction`](crate::SwitchingFunction) |
//! | reaching laws | `reaching.rs` (the table: `reaching/mod.rs`) | [`ReachingSpec`] | [`AnyReaching`] | [`ReachingLaw`](crate::ReachingLaw) |
//! | `y'` estimators | `estimator.rs` | [`EstimatorSpec`] | [`AnyEstimator`] | [`DerivativeEstimator`](crate::DerivativeEstimator) |
//! | encoder observers | `observer.rs` | [`ObserverSpec`] | [`AnyObserver`] | [`EncoderObserver`](crate::EncoderObserver) |
//! | defaults | `defaults.rs` | - | - | - |
//! | set-point shaping | `setpoint.rs` | [`ShaperSpec`] | [`Shaper`](crate::setpoint::Shaper) | - |
//! | sliding surface | `surface.rs` | [`SurfaceSpec`] | - | - |
//! | nominal model | `model.rs` | [`ModelSpec`] | [`NominalModel`](crate::NominalModel) | - |
//! | controllers | `controller.rs` | [`ControllerSpec`] | [`BareController`] | [`Controller`](crate::Controller) |
//! | the setup around one | `setup.rs` | [`ControllerSetup`] (with its precision, [`Float`]) | [`AnyController`] (`any_controller.rs`), [`AnyFloat`] | [`Controller`](crate::Controller) |
//!
//! The members of a family are one table, a `family!` invocation: each
//! entry declares the variant of the spec (its fields, their docs and
//! serde defaults), the built type, how it is built and one example. From
//! it the macro generates the spec enum (serde, `kind`-tagged snake case),
//! the `Any*` enum, `build`, the trait implementation that dispatches to
//! the member with a `match` (no `dyn`, no allocation), `NAMES` (the
//! members' names, which are also the names of their Python classes) and
//! `examples()`. The reaching laws' table is `reaching_table!` in
//! `reaching/mod.rs`, beside the laws' modules, because the Python classes
//! are derived from it too: a new reaching law is its file in `reaching/`
//! and one entry there (JSON, the dispatch, the Python class and the
//! firmware export follow; see [`crate::reaching`]). For the other
//! families the bindings' class table does not compile without a new
//! member's class, and the Python tests, which list the members from
//! `NAMES` and `examples()`, fail when one has no class in the package,
//! no stub entry or no JSON round trip.
//!
//! Defaults (every field with one may be omitted in JSON) are those of
//! [`Design::paper`](crate::Design::paper), each read by one rule of
//! [`defaults`]; see [`crate::design`] for the procedure.

/// One family of specifications: the spec enum, the `Any*` enum of the
/// built members, `build`, `NAMES`, `name`, `examples` and the dispatching
/// implementation of the family's trait, from one table. See the module
/// docs.
macro_rules! family {
    (
        $(#[$spec_meta:meta])*
        pub enum $Spec:ident;
        $(#[$any_meta:meta])*
        pub enum $Any:ident: $Trait:ident;
        build($($ctx:ident: $ctx_ty:ty),*);
        dispatch { $($methods:tt)* }
        $(
            $(#[$vmeta:meta])*
            $V:ident $({ $( $(#[$fmeta:meta])* $f:ident: $fty:ty ),* $(,)? })?
                => $Built:ty = $build:expr, example $ex:expr;
        )*
    ) => {
        $(#[$spec_meta])*
        // A formula member is a few hundred bytes and the others a few
        // words; the specs are `Copy` data without a heap, so it is held
        // inline rather than boxed.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
        pub enum $Spec {
            $( $(#[$vmeta])* $V $({ $( $(#[$fmeta])* $f: $fty ),* })?, )*
        }

        $(#[$any_meta])*
        ///
        /// In the precision `T` ([`Real`](crate::Real)): `f64` by default,
        /// `f32` as on a microcontroller (the spec's `build_as`).
        #[allow(clippy::large_enum_variant)] // as the spec's
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum $Any<T: crate::Real = f64> {
            $(
                #[doc = concat!("Built from [`", stringify!($Spec), "::", stringify!($V), "`].")]
                $V($Built),
            )*
        }

        impl $Spec {
            /// The names of the members, in declaration order (the Python
            /// class of a member is named after it, with the family's
            /// suffix where it has one: `Tracking`, `TrackingObserver`).
            pub const NAMES: &'static [&'static str] = &[$(stringify!($V)),*];

            /// The name of this member (one of [`Self::NAMES`]).
            pub fn name(&self) -> &'static str {
                match self {
                    $( Self::$V { .. } => stringify!($V), )*
                }
            }

            /// Validates and builds in `f64`; the error names the first
            /// invalid parameter.
            pub fn build(&self, $($ctx: $ctx_ty),*) -> Result<$Any, crate::Error> {
                self.build_as::<f64>($($ctx),*)
            }

            /// Validates and builds in the precision `T`: every number of
            /// the spec (and of the context, which is in `f64`) rounded to
            /// the nearest `T` where it reaches a constructor, so an `f32`
            /// member is the one the `f32` firmware export constructs from
            /// the same spec. The error names the first invalid parameter
            /// (a number beyond `f32`'s range is not finite there).
            #[allow(unused_variables)] // a field read elsewhere (a flag)
            pub fn build_as<T: crate::Real>(&self, $($ctx: $ctx_ty),*) -> Result<$Any<T>, crate::Error> {
                Ok(match *self {
                    $( Self::$V $({ $($f),* })? => $Any::$V($build), )*
                })
            }

            /// One valid example of every member, in declaration order (for
            /// the tests of every layer).
            pub fn examples() -> impl Iterator<Item = Self> {
                [$($ex),*].into_iter()
            }

            /// Calls `visit` with the name and value of each field of this
            /// member, in declaration order (the order of the arguments of
            /// its constructor, which is how the firmware export writes
            /// it); `F` is what every field's type converts to, a
            /// [`Field`](crate::spec::Field) for the laws and switching
            /// functions.
            pub fn for_each_field<'a, F>(&'a self, mut visit: impl FnMut(&'static str, F))
            where
                $($($( F: From<&'a $fty>, )*)?)*
            {
                match self {
                    $( Self::$V $({ $($f),* })? => { $($( visit(stringify!($f), F::from($f)); )*)? } )*
                }
            }
        }

        family!(@dispatch $Any $Trait [$($V)*] $($methods)*);
    };
    (@dispatch $Any:ident $Trait:ident $vs:tt
        $( $(#[$mmeta:meta])* $recv:ident fn $m:ident($($arg:ident: $aty:ty),*) $(-> $ret:ty)?; )*
    ) => {
        impl<T: crate::Real> $Trait<T> for $Any<T> {
            $( family!(@method $recv [$(#[$mmeta])*] $Trait $vs $m ($($arg: $aty),*) $(-> $ret)?); )*
        }
    };
    (@arms $self:ident $Trait:ident::$m:ident [$($V:ident)*] $args:tt) => {
        match $self {
            $( Self::$V(x) => family!(@call $Trait::$m(x, $args)), )*
        }
    };
    (@call $Trait:ident::$m:ident($x:ident, ($($arg:ident),*))) => {
        $Trait::$m($x, $($arg),*)
    };
    (@method ref [$($mmeta:tt)*] $Trait:ident [$($V:ident)*] $m:ident ($($arg:ident: $aty:ty),*) $(-> $ret:ty)?) => {
        $($mmeta)*
        fn $m(&self, $($arg: $aty),*) $(-> $ret)? {
            family!(@arms self $Trait::$m [$($V)*] ($($arg),*))
        }
    };
    (@method mut [$($mmeta:tt)*] $Trait:ident [$($V:ident)*] $m:ident ($($arg:ident: $aty:ty),*) $(-> $ret:ty)?) => {
        $($mmeta)*
        fn $m(&mut self, $($arg: $aty),*) $(-> $ret)? {
            family!(@arms self $Trait::$m [$($V)*] ($($arg),*))
        }
    };
}

/// The value of one field of a reaching law or a switching function
/// ([`ReachingSpec::for_each_field`]): what a writer of constructors (the
/// firmware export) reads without a `match` per member.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Field<'a> {
    /// A number (a gain, an exponent, a width).
    Number(f64),
    /// A switching function.
    Switching(&'a SwitchingSpec),
    /// A formula's text.
    Text(&'a crate::formula::Text),
    /// A formula's parameters.
    Params(&'a crate::formula::Params),
}

impl From<&f64> for Field<'_> {
    fn from(v: &f64) -> Self {
        Self::Number(*v)
    }
}

impl<'a> From<&'a SwitchingSpec> for Field<'a> {
    fn from(w: &'a SwitchingSpec) -> Self {
        Self::Switching(w)
    }
}

impl<'a> From<&'a crate::formula::Text> for Field<'a> {
    fn from(t: &'a crate::formula::Text) -> Self {
        Self::Text(t)
    }
}

impl<'a> From<&'a crate::formula::Params> for Field<'a> {
    fn from(p: &'a crate::formula::Params) -> Self {
        Self::Params(p)
    }
}

/// `formula` and `as_formula` of a family whose member `$V` is a formula
/// (`$what`: what the formula gives, for the docs).
macro_rules! formula_member {
    ($Spec:ident::$V:ident, $what:literal) => {
        impl $Spec {
            #[doc = concat!(
                        "The member ", $what, " with `params`; its text and parameters are checked \
                 here, the formula itself when it is built."
                    )]
            pub fn formula(expr: &str, params: &[(&str, f64)]) -> Result<Self, crate::Error> {
                let crate::formula::Formula { expr, params } =
                    crate::formula::Formula::new(expr, params).map_err(crate::Error::Formula)?;
                Ok(Self::$V { expr, params })
            }

            #[doc = concat!(
                        "The formula of a [`", stringify!($Spec), "::", stringify!($V),
                        "`], `None` for the other members."
                    )]
            pub fn as_formula(&self) -> Option<crate::formula::Formula> {
                match *self {
                    Self::$V { expr, params } => Some(crate::formula::Formula { expr, params }),
                    _ => None,
                }
            }
        }
    };
}

pub mod any_controller;
pub mod controller;
pub mod defaults;
pub mod designed;
pub mod estimator;
pub mod model;
pub mod observer;
pub mod reaching;
pub mod second_order;
pub mod setpoint;
pub mod setup;
pub mod surface;
pub mod switching;

pub use any_controller::AnyController;
pub use controller::{BareController, ControllerSpec, ZnMethod};
pub use designed::Designed;
pub use estimator::{AnyEstimator, EstimatorSpec};
pub use model::ModelSpec;
pub use observer::{AnyObserver, ObserverSpec, SupervisionSpec};
pub use reaching::{AnyReaching, ReachingSpec};
pub use second_order::{SecondOrderLaw, SecondOrderSpec};
pub use setpoint::ShaperSpec;
pub use setup::{AnyFloat, ControllerSetup, EncoderSensor, Float, check_encoder};
pub use surface::SurfaceSpec;
pub use switching::{AnySwitching, SwitchingSpec};

/// The model `m` in the precision `T`: its coefficients rounded to the
/// nearest `T` and validated again (as the firmware export writes and
/// builds it; in `f64` the same model).
fn model_as<T: crate::Real>(
    m: &crate::NominalModel<f64>,
) -> Result<crate::NominalModel<T>, crate::Error> {
    crate::NominalModel::new(T::c(m.an), T::c(m.bn), T::c(m.cn))
}

/// The formula `expr` with its `params` rounded to the nearest `T` (as
/// the firmware export writes them; in `f64` unchanged), for the
/// formula members' [`build_as`](ReachingSpec::build_as).
fn formula_as<T: crate::Real>(
    expr: crate::formula::Text,
    params: crate::formula::Params,
) -> Result<crate::formula::Formula, crate::Error> {
    let mut rounded = crate::formula::Params::EMPTY;
    for (name, v) in params.iter() {
        rounded
            .push(name, T::c(v).to_f64_lossless())
            .map_err(crate::Error::Formula)?;
    }
    Ok(crate::formula::Formula {
        expr,
        params: rounded,
    })
}

/// The design every default comes from.
pub(crate) fn design() -> crate::Design<f64> {
    crate::Design::paper()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every member of a family: one example, named as in `NAMES`, that
    /// builds and survives a JSON round trip.
    fn check_family<S, B>(
        names: &[&str],
        examples: impl Iterator<Item = S>,
        build: impl Fn(&S) -> B,
    ) where
        S: serde::Serialize + serde::de::DeserializeOwned + PartialEq + core::fmt::Debug,
    {
        let examples: Vec<S> = examples.collect();
        assert_eq!(examples.len(), names.len());
        for ex in &examples {
            build(ex);
            let text = serde_json::to_string(ex).unwrap();
            let back: S = serde_json::from_str(&text).unwrap();
            assert_eq!(&back, ex, "{text}");
        }
    }

    #[test]
    fn every_member_builds_and_round_trips() {
        // one example per member, in the order of the names
        macro_rules! examples_are_the_names {
            ($($S:ident),*) => {
                $( assert_eq!($S::examples().map(|s| s.name()).collect::<Vec<_>>(), $S::NAMES); )*
            };
        }
        examples_are_the_names!(
            SwitchingSpec,
            ReachingSpec,
            EstimatorSpec,
            ObserverSpec,
            ControllerSpec
        );
        check_family(SwitchingSpec::NAMES, SwitchingSpec::examples(), |s| {
            s.build().unwrap()
        });
        check_family(ReachingSpec::NAMES, ReachingSpec::examples(), |s| {
            s.build().unwrap()
        });
        check_family(EstimatorSpec::NAMES, EstimatorSpec::examples(), |s| {
            s.build(1e-4).unwrap()
        });
        let model = crate::NominalModel::paper();
        check_family(ObserverSpec::NAMES, ObserverSpec::examples(), |s| {
            s.build(&model, 1e-4, 100.0).unwrap()
        });
        check_family(ControllerSpec::NAMES, ControllerSpec::examples(), |s| {
            s.build(&model, 1e-4, 12.0).unwrap()
        });
    }

    /// The dispatch is the member's own: the same values, bit for bit.
    #[test]
    fn dispatch_is_the_members() {
        use crate::{ReachingLaw, SwitchingFunction};
        let law = crate::PowerRate::new(20.0, 0.5).unwrap();
        let any = ReachingSpec::PowerRate {
            k: 20.0,
            alpha: 0.5,
        }
        .build()
        .unwrap();
        let w = crate::Tanh::new(0.5).unwrap();
        let any_w = SwitchingSpec::Tanh { omega: 0.5 }.build().unwrap();
        for s in [-3.0, -0.1, 0.0, 1e-9, 2.5] {
            assert_eq!(any.rate(s).to_bits(), law.rate(s).to_bits());
            assert_eq!(any_w.eval(s).to_bits(), w.eval(s).to_bits());
        }
    }
}
