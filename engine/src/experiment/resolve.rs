//! Turning the names users write (`maxce`, `strategies/mine.rhai`, `adversarial`) into
//! strategies and priors.
//!
//! A spec that ends in `.rhai` or contains a path separator is a script path (relative to the
//! current directory); anything else is a native name. Scripts are compiled once per thread and
//! run on that thread's engine ([`crate::script::engine`]), so resolving per trial inside a
//! parallel sweep is cheap.

use std::path::Path;

use thiserror::Error;

use crate::belief::prior::{self, Prior, BUILTIN_PRIORS};
use crate::script::{is_script_path, ScriptLimits, ScriptLoadError, ScriptPrior, ScriptStrategy};
use crate::sim::Truth;
use crate::strategy::{self, Strategy, NATIVE_STRATEGIES};

/// Why a strategy or prior name could not be resolved.
#[derive(Debug, Error)]
pub enum ResolveError {
    /// Neither a native strategy nor a script path.
    #[error("unknown strategy {name:?}; known strategies: {known}, or a path to a strategy script (*.rhai)")]
    UnknownStrategy {
        /// The name as written.
        name: String,
        /// The names that are known, comma-separated.
        known: String,
    },
    /// Neither a built-in prior nor a script path.
    #[error("unknown prior {name:?}; known priors: {known}, or a path to a prior script (*.rhai)")]
    UnknownPrior {
        /// The name as written.
        name: String,
        /// The names that are known, comma-separated.
        known: String,
    },
    /// A script that could not be loaded: unreadable, a syntax error (file:line:column), or
    /// without the function its role needs.
    #[error(transparent)]
    Script(#[from] ScriptLoadError),
}

/// The strategy named `spec`: a native name or a script path, with the default script limits.
pub fn strategy(spec: &str, truth: &Truth) -> Result<Box<dyn Strategy + Send>, ResolveError> {
    strategy_with_limits(spec, truth, &ScriptLimits::default())
}

/// The strategy named `spec`; a script runs within `limits`.
pub fn strategy_with_limits(
    spec: &str,
    truth: &Truth,
    limits: &ScriptLimits,
) -> Result<Box<dyn Strategy + Send>, ResolveError> {
    if is_script_path(spec) {
        return Ok(Box::new(ScriptStrategy::load(
            Path::new(spec),
            truth,
            limits,
        )?));
    }
    strategy::native(spec, truth).ok_or_else(|| ResolveError::UnknownStrategy {
        name: spec.to_string(),
        known: NATIVE_STRATEGIES.join(", "),
    })
}

/// The prior named `spec`: a built-in name or a script path, with the default script limits.
pub fn prior(spec: &str) -> Result<Box<dyn Prior + Send>, ResolveError> {
    prior_with_limits(spec, &ScriptLimits::default())
}

/// The prior named `spec`; a script runs within `limits`.
pub fn prior_with_limits(
    spec: &str,
    limits: &ScriptLimits,
) -> Result<Box<dyn Prior + Send>, ResolveError> {
    if is_script_path(spec) {
        return Ok(Box::new(ScriptPrior::load(Path::new(spec), limits)?));
    }
    prior::builtin(spec).ok_or_else(|| ResolveError::UnknownPrior {
        name: spec.to_string(),
        known: BUILTIN_PRIORS.join(", "),
    })
}

/// The name results files show for a strategy or prior spec: the file stem of a script path.
pub fn display_name(spec: &str) -> String {
    std::path::Path::new(spec)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(spec)
        .to_string()
}
