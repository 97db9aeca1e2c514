//! How values that csv's serde support would write otherwise go into the files (for
//! `#[serde(with = …)]`).
//!
//! Reading goes through the format's own number parsing (`deserialize_f64`, `deserialize_u8`)
//! so that a bad value is reported by the csv reader with its column.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

/// A float written with `Display`.
struct Shown(f64);

impl Serialize for Shown {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(&self.0)
    }
}

/// A float read back: a number, or text that `str::parse::<f64>` accepts (`inf`).
struct Parsed(f64);

impl<'de> Deserialize<'de> for Parsed {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Number;
        impl Visitor<'_> for Number {
            type Value = f64;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
                Ok(v)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
                v.parse()
                    .map_err(|_| E::invalid_value(de::Unexpected::Str(v), &self))
            }
        }
        deserializer.deserialize_f64(Number).map(Parsed)
    }
}

/// `f64` as `Display` writes it (`2`, `0.00000000000000001`, `inf`).
pub(crate) mod float {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        Shown(*value).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Parsed::deserialize(deserializer).map(|p| p.0)
    }
}

/// `Option<f64>`: `Display`, or an empty field for `None`.
pub(crate) mod float_option {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(
        value: &Option<f64>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        value.map(Shown).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<f64>, D::Error> {
        Option::<Parsed>::deserialize(deserializer).map(|p| p.map(|p| p.0))
    }
}

/// `Option<bool>` written as `1`, `0` or an empty field (the `bit_option` and `flag_option`
/// columns).
pub(crate) fn serialize_bit<S: Serializer>(
    value: &Option<bool>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    value.map(u8::from).serialize(serializer)
}

/// `1`, `0` or an empty field read back; any other number is refused as not `expected`.
fn deserialize_bit<'de, D: Deserializer<'de>>(
    deserializer: D,
    expected: &'static str,
) -> Result<Option<bool>, D::Error> {
    match Option::<u8>::deserialize(deserializer)? {
        None => Ok(None),
        Some(0) => Ok(Some(false)),
        Some(1) => Ok(Some(true)),
        Some(other) => Err(de::Error::invalid_value(
            de::Unexpected::Unsigned(u64::from(other)),
            &expected,
        )),
    }
}

/// `Option<bool>` as `1` (true), `0` (false) or an empty field.
pub(crate) mod bit_option {
    use super::*;

    pub(crate) use super::serialize_bit as serialize;

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<bool>, D::Error> {
        deserialize_bit(deserializer, "1 (locked), 0 (free) or empty")
    }
}

/// `Option<bool>` as `1` (yes), `0` (no) or an empty field: a flag that is not a locking state.
pub(crate) mod flag_option {
    use super::*;

    pub(crate) use super::serialize_bit as serialize;

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<bool>, D::Error> {
        deserialize_bit(deserializer, "1 (yes), 0 (no) or empty")
    }
}
