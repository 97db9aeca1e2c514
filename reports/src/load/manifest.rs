//! `manifest.json`, read through the one `Manifest` of `lockbox-results`: a sweep's (or a
//! replay's) keys, and every key kept as written for the page.

use std::path::Path;

pub use lockbox_results::manifest::ManifestLockbox as LockboxInfo;
use lockbox_results::manifest::{Manifest as AnyManifest, SweepManifest};
use serde_json::{Map, Value};

use crate::error::ReportError;

/// A results folder's manifest: the keys as `lockbox-results` reads them, plus all keys.
#[derive(Clone, Debug)]
pub struct Manifest {
    /// The manifest (a sweep's or a replay's); its lockboxes' paths shown folded
    /// (`scripts/../lockboxes/a.toml`, from folders written before the engine folded paths,
    /// as `lockboxes/a.toml`).
    pub sweep: SweepManifest,
    /// Every key of the file, shown on the page as it is.
    pub all: Map<String, Value>,
}

/// Reads and checks `manifest.json`: a sweep's or a replay's, with the keys a report relies on.
pub(crate) fn read_manifest(path: &Path) -> Result<Manifest, ReportError> {
    let text = std::fs::read_to_string(path).map_err(|cause| ReportError::Read {
        path: path.to_owned(),
        cause,
    })?;
    let bad = |problem: String| ReportError::Manifest {
        path: path.to_owned(),
        problem,
    };
    let manifest = AnyManifest::from_json(&text).map_err(|e| bad(e.to_string()))?;
    let kind = manifest.kind();
    let mut sweep = manifest.into_sweep().ok_or_else(|| {
        bad(format!(
            "the manifest describes {kind}, not a sweep's (steps.csv and trials.csv)"
        ))
    })?;
    for lockbox in &mut sweep.lockboxes {
        lockbox.path = lockbox
            .path
            .as_deref()
            .map(lockbox_results::paths::normalise);
    }
    // from_json read an object, so this is one.
    let Ok(Value::Object(all)) = serde_json::from_str(&text) else {
        return Err(bad("expected a JSON object at the top level".into()));
    };
    Ok(Manifest { sweep, all })
}
