//! The sweep file as TOML reads it: every key with its position in the file, nothing checked
//! yet beyond TOML's types.

use serde::Deserialize;
use toml::Spanned;

use super::SweepError;
use crate::toml_position::Locator;

/// The keys of a sweep file (scripts/README.md), each with its span.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSweep {
    pub(super) name: Spanned<String>,
    #[serde(default)]
    pub(super) description: String,
    pub(super) lockboxes: Spanned<Vec<Spanned<String>>>,
    pub(super) priors: Spanned<Vec<Spanned<toml::Value>>>,
    pub(super) strategies: Spanned<Vec<Spanned<toml::Value>>>,
    pub(super) trials: Spanned<i64>,
    #[serde(default = "default_steps")]
    pub(super) steps: Spanned<i64>,
    #[serde(default)]
    pub(super) seed: u64,
    #[serde(default = "default_alpha")]
    pub(super) alpha: Spanned<f64>,
    pub(super) parents: Option<Spanned<Vec<Spanned<i64>>>>,
    pub(super) max_operations: Option<Spanned<i64>>,
    pub(super) max_seconds: Option<Spanned<f64>>,
    pub(super) detection: Option<Spanned<String>>,
    pub(super) threshold: Option<Spanned<f64>>,
    pub(super) robot: Option<Spanned<String>>,
    pub(super) robot_timeout: Option<Spanned<f64>>,
    pub(super) models: Option<Spanned<Vec<Spanned<toml::Value>>>>,
}

fn default_steps() -> Spanned<i64> {
    Spanned::new(0..0, 30)
}

fn default_alpha() -> Spanned<f64> {
    Spanned::new(0..0, 0.1)
}

/// The keys of `text`, or the error TOML gives, with its line.
pub(super) fn read(text: &str, loc: &Locator<SweepError>) -> Result<RawSweep, SweepError> {
    toml::from_str(text).map_err(|e| loc.toml_error(&e))
}
