//! How values that csv's serde support would write otherwise go into the files (for
//! `#[serde(with = …)]`).
//!
//! The spellings themselves are [`crate::codec`]'s. Reading goes through the format's own
//! parsing (`deserialize_f64`, `Option<String>`) so that a bad value is reported by the csv
//! reader with its column.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

use crate::codec;

/// A float written with `Display`, infinities as `Inf`/`-Inf` ([`codec::float_text`]).
struct Shown(f64);

impl Serialize for Shown {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // `collect_str` writes `Display` without a String in between: this runs for every float
        // of every sweep.
        match codec::infinity_text(self.0) {
            Some(text) => serializer.serialize_str(text),
            None => serializer.collect_str(&self.0),
        }
    }
}

/// A float read back: a number, or text that `str::parse::<f64>` accepts (`Inf`, `inf`).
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
                codec::float_from_text(v)
                    .ok_or_else(|| E::invalid_value(de::Unexpected::Str(v), &self))
            }
        }
        deserializer.deserialize_f64(Number).map(Parsed)
    }
}

/// `f64` as `Display` writes it (`2`, `0.00000000000000001`), infinities `Inf`/`-Inf`.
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

/// `Option<bool>` written as `true`, `false` or an empty field (the `bit_option` and
/// `flag_option` columns).
pub(crate) fn serialize_bool<S: Serializer>(
    value: &Option<bool>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    value.map(codec::bool_text).serialize(serializer)
}

/// `true`, `false` or an empty field read back (and `1`/`0`, the spelling of files written
/// before `true`/`false`); anything else is refused as not `expected`.
fn deserialize_bool<'de, D: Deserializer<'de>>(
    deserializer: D,
    expected: &'static str,
) -> Result<Option<bool>, D::Error> {
    match Option::<String>::deserialize(deserializer)? {
        None => Ok(None),
        Some(text) => codec::bool_from_text(&text)
            .map(Some)
            .ok_or_else(|| de::Error::invalid_value(de::Unexpected::Str(&text), &expected)),
    }
}

/// `Option<bool>` as `true` (locked), `false` (free) or an empty field: a locking state.
pub(crate) mod bit_option {
    use super::*;

    pub(crate) use super::serialize_bool as serialize;

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<bool>, D::Error> {
        deserialize_bool(deserializer, "true (locked), false (free) or empty")
    }
}

/// `Option<bool>` as `true` (yes), `false` (no) or an empty field: a flag that is not a locking
/// state.
pub(crate) mod flag_option {
    use super::*;

    pub(crate) use super::serialize_bool as serialize;

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<bool>, D::Error> {
        deserialize_bool(deserializer, "true (yes), false (no) or empty")
    }
}

/// `Option<String>` of a configuration's bits (`0100`), written `c0100`
/// ([`codec::config_text`]) or an empty field; read back from `c0100` or the older `0100`.
pub(crate) mod config_option {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(
        value: &Option<String>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        value
            .as_deref()
            .map(codec::config_text)
            .serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<String>, D::Error> {
        match Option::<String>::deserialize(deserializer)? {
            None => Ok(None),
            Some(text) => codec::config_bits(&text)
                .map(|bits| Some(bits.to_owned()))
                .map_err(de::Error::custom),
        }
    }
}

/// `Option<String>` of a `map` field, written as it is and read back in the current spelling
/// (`none;j0;j1+j2`) from it or from the older `-;0;1+2` ([`codec::map_current`]), so a merged
/// or resumed folder never mixes the two.
pub(crate) mod map_option {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(
        value: &Option<String>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        value.serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<String>, D::Error> {
        match Option::<String>::deserialize(deserializer)? {
            None => Ok(None),
            Some(text) => codec::map_current(&text)
                .map(Some)
                .map_err(de::Error::custom),
        }
    }
}

/// A float written as a fit's files spell it ([`codec::float_text_compact`]: `2.0`,
/// `1.15e-170`, `Inf`), read back from any spelling [`codec::float_from_text`] accepts.
struct Compact(f64);

impl Serialize for Compact {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&codec::float_text_compact(self.0))
    }
}

/// `f64` in a fit's spelling (`2.0`, `1.15e-170`, `Inf`).
pub(crate) mod compact {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        Compact(*value).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Parsed::deserialize(deserializer).map(|p| p.0)
    }
}

/// `Option<f64>` in a fit's spelling, or an empty field for `None`.
pub(crate) mod compact_option {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(
        value: &Option<f64>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        value.map(Compact).serialize(serializer)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<f64>, D::Error> {
        Option::<Parsed>::deserialize(deserializer).map(|p| p.map(|p| p.0))
    }
}
