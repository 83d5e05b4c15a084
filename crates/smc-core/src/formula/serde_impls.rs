//! JSON forms: a [`Text`] is a string, [`Params`] an object of numbers,
//! `{"k": 20, "phi": 0.5}`, in the order given. Read without allocating
//! beyond what serde buffers, refused (naming the fault) beyond capacity.

use super::{Params, Text};
use core::fmt;
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

impl Serialize for Text {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Text {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Text;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a formula of at most {} bytes", super::MAX_TEXT)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Text, E> {
                Text::new(v).map_err(|e| E::custom(format_args!("formula: {e}")))
            }
        }
        d.deserialize_str(V)
    }
}

impl Serialize for Params {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.len()))?;
        for (k, v) in self.iter() {
            m.serialize_entry(k, &v)?;
        }
        m.end()
    }
}

/// A parameter's name as read (the key of the map), borrowed or not.
struct Key(super::Name);

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "a parameter name (an identifier of at most {} bytes)",
                    super::MAX_NAME
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Key, E> {
                super::Name::new(v).map(Key).ok_or_else(|| {
                    E::custom(format_args!(
                        "formula parameter `{v}`: a name is an identifier of at most {} bytes",
                        super::MAX_NAME
                    ))
                })
            }
        }
        d.deserialize_str(V)
    }
}

impl<'de> Deserialize<'de> for Params {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Params;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "an object of at most {} named numbers",
                    super::MAX_PARAMS
                )
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Params, A::Error> {
                let mut p = Params::EMPTY;
                while let Some((Key(name), value)) = map.next_entry::<Key, f64>()? {
                    p.push(name.as_str(), value).map_err(|e| {
                        de::Error::custom(format_args!(
                            "formula parameter `{}`: {e}",
                            name.as_str()
                        ))
                    })?;
                }
                Ok(p)
            }
        }
        d.deserialize_map(V)
    }
}
