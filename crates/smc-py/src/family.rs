//! The Python classes of a family (switching functions, reaching laws,
//! references, disturbances, uncertainties, plants, controllers, `y'`
//! estimators, encoder observers) from one table per family, the
//! `py_family!` invocation next to the family's base class.
//!
//! A family is a base class holding the plain-data form of its member (a
//! spec: a `kind`-tagged serde enum, or for the controllers the setup
//! around one) and one subclass per variant of that enum. What every
//! family has in common is generated here: the members' classes and
//! constructors, their getters, and on the base `to_dict`, `to_json`,
//! `from_json`, pickling (`__reduce__` through `from_json`) and `__repr__`;
//! `object` (the Python object of the concrete class of a spec: a `match`
//! that does not compile when a variant has no class) and `register`. The
//! base class itself (its fields, its `build`, its own methods) stays with
//! the family, as do the members' own methods. The Rust spellings of the
//! entries are what `scripts/stubgen.py` reads to write the members'
//! sections of the stub and their import lines in `python/smc/__init__.py`.

use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::convert::json_err;
use crate::data::{repr_of, to_json};

/// A base class of a family, holding the plain-data form of its member.
pub trait FamilyBase: pyo3::PyClass + Sized {
    /// The plain-data form (what `to_json` writes and `from_json` reads).
    type Spec: Serialize + DeserializeOwned + Copy;
    /// This object's plain-data form.
    fn spec(&self) -> &Self::Spec;
    /// The name of the Python class of the member `spec` describes.
    fn class_name(spec: &Self::Spec) -> &'static str;
    /// `base` as a Python object of its member's class.
    fn object(py: Python<'_>, base: Self) -> PyResult<Py<PyAny>>;
    /// The `repr`: by default `Class(field=value, ...)`, which reads back
    /// as a constructor call.
    fn repr(&self) -> PyResult<String> {
        Ok(repr_of(Self::class_name(self.spec()), self.spec()))
    }
    /// The plain-data form for `to_dict`, `to_json` and pickling: by
    /// default [`spec`](Self::spec); an error for an object that has none
    /// (a controller whose law is a Python callable).
    fn plain(&self) -> PyResult<&Self::Spec> {
        Ok(self.spec())
    }
}

/// The module attribute listing the members of the families as they are
/// registered; [`members_as_all`] makes it the module's `__all__`.
const MEMBERS: &str = "_MEMBERS";

/// Adds the members `names` of a family to the module's list of members.
pub fn add_members(m: &Bound<'_, PyModule>, names: &[&str]) -> PyResult<()> {
    let list = match m.getattr(MEMBERS) {
        Ok(list) => list,
        Err(_) => {
            let list = pyo3::types::PyList::empty(m.py()).into_any();
            m.setattr(MEMBERS, &list)?;
            list
        }
    };
    for name in names {
        list.call_method1("append", (*name,))?;
    }
    Ok(())
}

/// Makes the members of the families, once all are registered, the
/// module's `__all__`: what `from smc._native import *` in the package's
/// `__init__` takes (every other name it imports by name). The stub's
/// `__all__` is the same list, written by `scripts/stubgen.py`.
pub fn members_as_all(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let list = m.getattr(MEMBERS)?;
    m.setattr("__all__", list)?;
    m.delattr(MEMBERS)
}

/// The plain-data form read from JSON text (`from_json`).
pub fn parse_json<S: DeserializeOwned>(text: &str) -> PyResult<S> {
    serde_json::from_str(text).map_err(|e| json_err("text", e))
}

/// `__reduce__`: the base's `from_json` and the JSON text, so that a
/// pickled member is rebuilt (and validated) from its plain-data form.
pub fn reduce<'py, B: FamilyBase>(slf: &Bound<'py, B>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
    let f = slf.py().get_type::<B>().getattr("from_json")?;
    Ok((f, (to_json(slf.borrow().plain()?)?,)))
}

/// `copy.copy` and `copy.deepcopy` of a member that has a state (a
/// controller, a plant): an object of the same class, its state as it
/// is. Pickling goes through the plain-data form and gives one at rest.
pub fn copy_of<B: FamilyBase + Clone>(slf: &Bound<'_, B>) -> PyResult<Py<PyAny>> {
    B::object(slf.py(), slf.borrow().clone())
}

/// One family's classes; see the module docs. The header:
///
/// ```text
/// base Base(Spec) { field spec, kind(s) <&Kind from s: &Spec> => Kind }
///     (or `base Base(Spec);` when the field `spec` holds the enum itself)
/// members(<pyclass flags of the members>);
/// new |<pattern>| <PyResult<Base> from what an entry's constructor gives>;
/// to_dict "doc", to_json "doc";                                   (optional)
/// from_json "doc", object name = |spec| <PyResult<Base> from spec>;  (optional)
/// repr(b) <PyResult<String> from b: &Base>;                        (optional)
/// plain(b) <PyResult<&Spec> from b: &Base>;                        (optional)
/// copy "doc";                      (optional: `__copy__`, `__deepcopy__`)
/// register name;
/// methods { <the base's own methods; a `get` list of py_methods! first> }
/// ```
///
/// then one entry per member:
///
/// ```text
/// /// docs
/// Class = Variant(<pyo3 signature>) (<arguments>) => <constructor value>;
///     get { /// docs
///           field: type, ... }                                     (optional)
///     { <the member's own methods> }
/// ```
///
/// An entry without `(signature) (arguments) => value` writes its own
/// `#[new]` among its methods. A member that is a formula in the variable
/// `x` is `Class = Variant formula("x"); { <its own methods> }`: its
/// constructor `(expr, params = None, **kwargs)` and the getters `expr`
/// and `params`. A family without a spec (the `y'` estimators) has the
/// header `base Base; members(...); register name;` and gets the
/// members' classes and `register` only. A class of its own
/// (the sensor, the nominal model) is `class Base(Spec) { field spec }`
/// with the `to_dict`, `from_json`, `repr` and `methods` lines: the same
/// methods, its `object` making the class itself.
macro_rules! py_family {
    // The base holds the family's enum itself in its field `spec`.
    (base $Base:ident($Spec:ident); $($rest:tt)*) => {
        crate::family::py_family! {
            base $Base($Spec) { field spec, kind(s) s => $Spec } $($rest)*
        }
    };
    (
        base $Base:ident($Spec:ty) { field $field:ident, kind($k:ident) $kind:expr => $Kind:ident }
        members($($flag:ident),*);
        new |$np:pat_param| $newb:expr;
        $(to_dict $dict_doc:literal, to_json $json_doc:literal;)?
        $(from_json $from_doc:literal, object $object:ident = |$bs:ident| $build:expr;)?
        $(repr($rs:ident) $repr:expr;)?
        $(plain($ps:ident) $plain:expr;)?
        $(copy $copy_doc:literal;)?
        register $register:ident;
        methods { $($base_extra:tt)* }
        $($entries:tt)*
    ) => {
        impl $Base {
            /// The variant of the family's enum that `spec` holds.
            fn family_kind($k: &$Spec) -> &$Kind {
                $kind
            }
        }

        crate::family::py_family! {
            @base $Base($Spec) $field [$($dict_doc)?] [$($json_doc)?]
            [$($from_doc $object |$bs| $build)?] [$($copy_doc)?] { $($base_extra)* }
        }

        crate::family::py_family! {
            @impl $Base($Spec) $field $Kind [$(let $rs = ; $repr)?] [$(let $ps = ; $plain)?] []
            $($entries)*
        }
        crate::family::py_family! {
            @members $Base $Kind [$($flag),*] [$np] [$newb] [$register] [] $($entries)*
        }
    };

    // A class of its own (no members): the base is the concrete class.
    (
        class $Base:ident($Spec:ty) { field $field:ident }
        $(to_dict $dict_doc:literal, to_json $json_doc:literal;)?
        from_json $from_doc:literal, object $object:ident = |$bs:ident| $build:expr;
        $(repr($rs:ident) $repr:expr;)?
        methods { $($base_extra:tt)* }
    ) => {
        crate::family::py_family! {
            @trait $Base($Spec) $field [$(let $rs = ; $repr)?] []
            class_name(_spec) { stringify!($Base) }
            object(py, base) { Ok(Py::new(py, base)?.into_any()) }
        }

        crate::family::py_family! {
            @base $Base($Spec) $field [$($dict_doc)?] [$($json_doc)?]
            [$from_doc $object |$bs| $build] [] { $($base_extra)* }
        }
    };

    // `FamilyBase`, from the bodies of `class_name` and `object`.
    (@trait $Base:ident($Spec:ty) $field:ident [$(let $rs:ident = ; $repr:expr)?]
        [$(let $ps:ident = ; $plain:expr)?]
        class_name($cs:ident) $class_name:block
        object($py:ident, $base:ident) $object:block
    ) => {
        impl crate::family::FamilyBase for $Base {
            type Spec = $Spec;
            fn spec(&self) -> &$Spec {
                &self.$field
            }
            fn class_name($cs: &$Spec) -> &'static str $class_name
            fn object($py: Python<'_>, $base: Self) -> PyResult<Py<PyAny>> $object
            $(
                fn repr(&self) -> PyResult<String> {
                    let $rs = self;
                    $repr
                }
            )?
            $(
                fn plain(&self) -> PyResult<&$Spec> {
                    let $ps = self;
                    $plain
                }
            )?
        }
    };

    // The base's methods, and `object`; `to_dict` and `to_json` with the
    // docs of a spec unless the table gives its own.
    (@base $Base:ident($Spec:ty) $field:ident [] [] $($rest:tt)*) => {
        crate::family::py_family! {
            @base $Base($Spec) $field
            ["The plain-data form, as a dict."] ["The plain-data form, as JSON text."] $($rest)*
        }
    };
    (@base $Base:ident($Spec:ty) $field:ident [$dict_doc:literal] [$json_doc:literal]
        [$($from_doc:literal $object:ident |$bs:ident| $build:expr)?] [$($copy_doc:literal)?]
        { $($base_extra:tt)* }
    ) => {
        crate::family::py_methods! {
        impl $Base {
            $($base_extra)*
            #[doc = $dict_doc]
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                crate::data::to_py(py, crate::family::FamilyBase::plain(self)?)
            }
            #[doc = $json_doc]
            fn to_json(&self) -> PyResult<String> {
                crate::data::to_json(crate::family::FamilyBase::plain(self)?)
            }
            $(
                #[doc = $from_doc]
                #[classmethod]
                fn from_json(
                    _cls: &Bound<'_, pyo3::types::PyType>,
                    py: Python<'_>,
                    text: &str,
                ) -> PyResult<Py<PyAny>> {
                    $object(py, crate::family::parse_json(text)?)
                }
                fn __reduce__<'py>(
                    slf: &Bound<'py, Self>,
                ) -> PyResult<(Bound<'py, PyAny>, (String,))> {
                    crate::family::reduce(slf)
                }
            )?
            $(
                #[doc = $copy_doc]
                fn __copy__(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
                    crate::family::copy_of(slf)
                }
                /// As `__copy__`: the state is copied, not shared.
                fn __deepcopy__(
                    slf: &Bound<'_, Self>,
                    _memo: &Bound<'_, PyAny>,
                ) -> PyResult<Py<PyAny>> {
                    crate::family::copy_of(slf)
                }
            )?
            fn __repr__(&self) -> PyResult<String> {
                crate::family::FamilyBase::repr(self)
            }
        }
        }

        $(
            /// A Python object of the concrete class of `spec`.
            pub fn $object(py: Python<'_>, $bs: $Spec) -> PyResult<Py<PyAny>> {
                <$Base as crate::family::FamilyBase>::object(py, $build?)
            }
        )?
    };

    (
        base $Base:ident;
        members($($flag:ident),*);
        register $register:ident;
        $($entries:tt)*
    ) => {
        crate::family::py_family! {
            @members $Base $Base [$($flag),*] [_] [unreachable!()] [$register] [] $($entries)*
        }
    };

    // The trait implementation, once every entry's class and variant are
    // collected.
    (@impl $Base:ident($Spec:ty) $field:ident $Kind:ident $r:tt $p:tt [$($Class:ident = $V:ident)*]) => {
        crate::family::py_family! {
            @trait $Base($Spec) $field $r $p
            class_name(spec) {
                match *Self::family_kind(spec) {
                    $( $Kind::$V { .. } => stringify!($Class), )*
                }
            }
            object(py, base) {
                let kind = *Self::family_kind(&base.$field);
                let init = PyClassInitializer::from(base);
                Ok(match kind {
                    $( $Kind::$V { .. } => Py::new(py, init.add_subclass($Class))?.into_any(), )*
                })
            }
        }
    };
    (@impl $Base:ident($Spec:ty) $field:ident $Kind:ident $r:tt $p:tt [$($acc:tt)*]
        $(#[$doc:meta])*
        $Class:ident = $V:ident $(formula($var:literal))?
            $(($($sig:tt)*) ($($arg:ident: $aty:ty),* $(,)?) => $new:expr)?;
        $(get { $($getters:tt)* })?
        { $($extra:tt)* }
        $($rest:tt)*
    ) => {
        crate::family::py_family! {
            @impl $Base($Spec) $field $Kind $r $p [$($acc)* $Class = $V] $($rest)*
        }
    };

    // The members' classes, one entry at a time.
    (@members $Base:ident $Kind:ident $flags:tt $np:tt $newb:tt [$register:ident] [$($done:ident)*]) => {
        /// Adds the base class and every member's class to `m`.
        pub fn $register(m: &Bound<'_, PyModule>) -> PyResult<()> {
            m.add_class::<$Base>()?;
            $( m.add_class::<$done>()?; )*
            crate::family::add_members(m, &[$(stringify!($done)),*])
        }
    };
    (@members $Base:ident $Kind:ident [$($flag:ident),*] [$np:pat_param] [$newb:expr] $reg:tt [$($done:ident)*]
        $(#[$doc:meta])*
        $Class:ident = $V:ident $(formula($var:literal))?
            $(($($sig:tt)*) ($($arg:ident: $aty:ty),* $(,)?) => $new:expr)?;
        $(get { $( $(#[$gdoc:meta])* $g:ident: $gty:ty ),* $(,)? })?
        { $($extra:tt)* }
        $($rest:tt)*
    ) => {
        $(#[$doc])*
        #[pyclass(module = "smc._native", extends = $Base $(, $flag)*)]
        pub struct $Class;

        #[pymethods]
        impl $Class {
            $(
                #[new]
                #[pyo3(signature = ($($sig)*))]
                #[allow(clippy::too_many_arguments)]
                fn new($($arg: $aty),*) -> PyResult<PyClassInitializer<Self>> {
                    let $np = $new;
                    Ok(PyClassInitializer::from($newb?).add_subclass($Class))
                }
            )?
            // a formula in the variable `var`: its text and parameters
            // (keywords or a dict), checked when it is made
            $(
                #[new]
                #[pyo3(signature = (expr, params = None, **kwargs))]
                fn new(
                    expr: &str,
                    params: Option<&Bound<'_, pyo3::types::PyDict>>,
                    kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
                ) -> PyResult<PyClassInitializer<Self>> {
                    let f = crate::laws::formula_of(expr, params, kwargs)?;
                    let spec = $Kind::$V { expr: f.expr, params: f.params };
                    spec.build().map_err(|e| crate::laws::formula_err(&f, $var, e))?;
                    let $np = spec;
                    Ok(PyClassInitializer::from($newb?).add_subclass($Class))
                }
                /// The formula's text.
                #[getter]
                fn expr(slf: PyRef<'_, Self>) -> String {
                    crate::laws::formula_expr(
                        $Base::family_kind(crate::family::FamilyBase::spec(&**slf.as_super())).as_formula(),
                    )
                }
                /// The parameters, by name.
                #[getter]
                fn params<'py>(slf: PyRef<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
                    crate::laws::formula_params(
                        slf.py(),
                        $Base::family_kind(crate::family::FamilyBase::spec(&**slf.as_super())).as_formula(),
                    )
                }
            )?
            $($(
                $(#[$gdoc])*
                #[getter]
                fn $g(slf: PyRef<'_, Self>) -> $gty {
                    match *$Base::family_kind(crate::family::FamilyBase::spec(&**slf.as_super())) {
                        $Kind::$V { $g, .. } => $g,
                        _ => unreachable!("a {} holds its own variant", stringify!($Class)),
                    }
                }
            )*)?
            $($extra)*
        }

        crate::family::py_family! {
            @members $Base $Kind [$($flag),*] [$np] [$newb] $reg [$($done)* $Class] $($rest)*
        }
    };
}

pub(crate) use py_family;

/// A `#[pymethods]` block that may open with getters of fields:
///
/// ```text
/// impl Class {
///     get <field> { /// docs
///                   name: Type, ... }                             (optional)
///     <the other methods>
/// }
/// ```
///
/// Each entry of `get` is the getter `name` returning the `Copy` field
/// `self.<field>.name` of type `Type`, with the entry's docs.
macro_rules! py_methods {
    (
        impl $T:ident {
            get $field:ident { $( $(#[$doc:meta])* $g:ident: $gty:ty ),* $(,)? }
            $($rest:tt)*
        }
    ) => {
        #[pymethods]
        impl $T {
            $(
                $(#[$doc])*
                #[getter]
                fn $g(&self) -> $gty {
                    self.$field.$g
                }
            )*
            $($rest)*
        }
    };
    (impl $T:ident { $($rest:tt)* }) => {
        #[pymethods]
        impl $T {
            $($rest)*
        }
    };
}

pub(crate) use py_methods;
