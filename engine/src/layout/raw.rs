//! The layout file as written: the TOML schema, before any semantic check.
//!
//! Values that a semantic check may reject are `Spanned` so that the error can name their line.
//! Ranges and points are read as `Vec<f64>` rather than `[f64; 2]` because a fixed-size array
//! would silently drop extra elements.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

/// The whole file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLayout {
    pub name: Spanned<String>,
    pub family: Option<Spanned<String>>,
    #[serde(default)]
    pub description: String,
    pub goals: Option<Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    pub noise: RawNoise,
    #[serde(default)]
    pub joint: Vec<Spanned<RawJoint>>,
    #[serde(default)]
    pub rule: Vec<Spanned<RawRule>>,
}

/// One `[[joint]]` table.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawJoint {
    pub name: Spanned<String>,
    pub kind: Spanned<String>,
    pub location: Spanned<Vec<f64>>,
    pub range: Spanned<Vec<f64>>,
    pub open: Option<Spanned<String>>,
    pub initial: Option<Spanned<RawPosition>>,
}

/// One `[[rule]]` table.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRule {
    pub locker: Spanned<String>,
    pub target: Spanned<String>,
    pub interval: Spanned<Vec<f64>>,
    pub probability: Option<Spanned<f64>>,
    pub block_at: Option<Spanned<f64>>,
    pub group: Option<Spanned<String>>,
}

/// The `[noise]` table.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawNoise {
    pub false_locked: Option<Spanned<f64>>,
    pub false_free: Option<Spanned<f64>>,
    #[serde(default)]
    pub failure: RawFailures,
}

/// The `[noise.failure]` table.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFailures {
    pub approach: Option<Spanned<f64>>,
    pub grasp: Option<Spanned<f64>>,
    pub actuate: Option<Spanned<f64>>,
    pub release: Option<Spanned<f64>>,
    pub retract: Option<Spanned<f64>>,
}

/// A joint's initial position: a number, or the name of a limit.
pub(super) enum RawPosition {
    Closed,
    Open,
    At(f64),
}

impl<'de> Deserialize<'de> for RawPosition {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(PositionVisitor)
    }
}

struct PositionVisitor;

impl Visitor<'_> for PositionVisitor {
    type Value = RawPosition;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(r#"a position in the joint's range, "closed" or "open""#)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<RawPosition, E> {
        match v {
            "closed" => Ok(RawPosition::Closed),
            "open" => Ok(RawPosition::Open),
            _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
        }
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawPosition, E> {
        Ok(RawPosition::At(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawPosition, E> {
        Ok(RawPosition::At(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawPosition, E> {
        Ok(RawPosition::At(v as f64))
    }
}
