//! The text of a formula and its parameters, held in place (no allocation).

use super::{Fault, FormulaError, MAX_NAME, MAX_PARAMS, MAX_TEXT};
use core::fmt;

/// At most `N` bytes of UTF-8 (`N` below 256) held in place: what a
/// [`Name`] and a [`Text`] are made of.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Inline<const N: usize> {
    len: u8,
    bytes: [u8; N],
}

impl<const N: usize> Inline<N> {
    /// No text.
    const EMPTY: Self = Self {
        len: 0,
        bytes: [0; N],
    };

    /// `text`, which the caller has checked to be at most `N` bytes.
    fn of(text: &str) -> Self {
        let b = text.as_bytes();
        let mut bytes = [0; N];
        bytes[..b.len()].copy_from_slice(b);
        Self {
            len: b.len() as u8,
            bytes,
        }
    }

    /// The text; built from a whole `&str`, so always valid.
    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }
}

/// A parameter's name: an identifier of at most [`MAX_NAME`] bytes.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Name(Inline<MAX_NAME>);

impl Default for Name {
    fn default() -> Self {
        Name(Inline::EMPTY)
    }
}

impl Name {
    /// `text` as a name, or `None` if it is not an identifier (ASCII letter
    /// or `_`, then letters, digits or `_`) of at most [`MAX_NAME`] bytes.
    pub fn new(text: &str) -> Option<Self> {
        let b = text.as_bytes();
        let first_ok = b
            .first()
            .is_some_and(|c| c.is_ascii_alphabetic() || *c == b'_');
        let rest_ok = b.iter().all(|c| c.is_ascii_alphanumeric() || *c == b'_');
        if !first_ok || !rest_ok || b.len() > MAX_NAME {
            return None;
        }
        Some(Self(Inline::of(text)))
    }
}

/// `as_str` (documented by `$doc`) and a `Debug` that shows the string,
/// for each text held in an [`Inline`].
macro_rules! inline_text {
    ($($t:ident $doc:literal),*) => {$(
        impl $t {
            #[doc = $doc]
            pub fn as_str(&self) -> &str {
                self.0.as_str()
            }
        }

        impl fmt::Debug for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Debug::fmt(self.as_str(), f)
            }
        }
    )*};
}
inline_text!(Name "The name.", Text "The text.");

/// A formula's text, at most [`MAX_TEXT`] bytes of UTF-8.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Text(Inline<MAX_TEXT>);

impl Text {
    /// `text`, or the [`Fault::TooLong`] error beyond [`MAX_TEXT`] bytes.
    pub fn new(text: &str) -> Result<Self, FormulaError> {
        let b = text.as_bytes();
        if b.len() > MAX_TEXT {
            return Err(FormulaError::at(Fault::TooLong, MAX_TEXT, b.len()));
        }
        Ok(Self(Inline::of(text)))
    }
}

/// A formula's parameters: names and values, in the order given.
#[derive(Clone, Copy, PartialEq)]
pub struct Params {
    len: u8,
    names: [Name; MAX_PARAMS],
    values: [f64; MAX_PARAMS],
}

impl Params {
    /// No parameters.
    pub const EMPTY: Params = Params {
        len: 0,
        names: [Name(Inline::EMPTY); MAX_PARAMS],
        values: [0.0; MAX_PARAMS],
    };

    /// The parameters `pairs`, checked for their number, their names (each
    /// an identifier, none repeated) and finite values.
    pub fn new(pairs: &[(&str, f64)]) -> Result<Self, FormulaError> {
        let mut p = Self::EMPTY;
        for &(name, value) in pairs {
            p.push(name, value)?;
        }
        Ok(p)
    }

    /// Appends one parameter, with the checks of [`Params::new`].
    pub fn push(&mut self, name: &str, value: f64) -> Result<(), FormulaError> {
        let i = usize::from(self.len);
        if i >= MAX_PARAMS {
            return Err(FormulaError::whole(Fault::TooManyParameters));
        }
        let bad = FormulaError::whole(Fault::BadParameterName(i as u8));
        let n = Name::new(name).ok_or(bad)?;
        if self.iter().any(|(other, _)| other == name) {
            return Err(bad);
        }
        if !value.is_finite() {
            return Err(FormulaError::whole(Fault::NonFiniteParameter(i as u8)));
        }
        self.names[i] = n;
        self.values[i] = value;
        self.len += 1;
        Ok(())
    }

    /// How many parameters.
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// The name and value of each parameter, in order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, f64)> + '_ {
        (0..self.len()).map(|i| (self.names[i].as_str(), self.values[i]))
    }
    /// The value of parameter `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }
}

impl fmt::Debug for Params {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_map().entries(self.iter()).finish()
    }
}
