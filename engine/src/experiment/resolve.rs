//! Turning the names users write (`maxce`, `strategies/mine.rhai`, `adversarial`) into
//! strategies and priors.

use thiserror::Error;

use crate::belief::prior::{self, Prior, BUILTIN_PRIORS};
use crate::sim::Truth;
use crate::strategy::{self, Strategy, NATIVE_STRATEGIES};

/// Why a strategy or prior name could not be resolved.
#[derive(Debug, Error)]
pub enum ResolveError {
    /// Neither a native strategy nor a script path.
    #[error("unknown strategy {name:?}; known strategies: {known}, or a path to a strategy script (*.rhai)")]
    UnknownStrategy { name: String, known: String },
    /// Neither a built-in prior nor a script path.
    #[error("unknown prior {name:?}; known priors: {known}, or a path to a prior script (*.rhai)")]
    UnknownPrior { name: String, known: String },
}

/// The strategy named `spec`: a native name or a script path.
pub fn strategy(spec: &str, truth: &Truth) -> Result<Box<dyn Strategy + Send>, ResolveError> {
    strategy::native(spec, truth).ok_or_else(|| ResolveError::UnknownStrategy { name: spec.to_string(), known: NATIVE_STRATEGIES.join(", ") })
}

/// The prior named `spec`: a built-in name or a script path.
pub fn prior(spec: &str) -> Result<Box<dyn Prior + Send>, ResolveError> {
    prior::builtin(spec).ok_or_else(|| ResolveError::UnknownPrior { name: spec.to_string(), known: BUILTIN_PRIORS.join(", ") })
}

/// The name results files show for a strategy or prior spec: the file stem of a script path.
pub fn display_name(spec: &str) -> String {
    std::path::Path::new(spec).file_stem().and_then(|s| s.to_str()).unwrap_or(spec).to_string()
}
