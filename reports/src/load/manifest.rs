//! `manifest.json`: the keys a report relies on, and everything else kept as it is.

use std::path::Path;

use serde_json::{Map, Value};

use crate::error::ReportError;

/// A lockbox as the manifest lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct LockboxInfo {
    /// The layout's `name`.
    pub name: String,
    /// The layout's `family` (e.g. `serial`).
    pub family: String,
    /// N, when the manifest gives it.
    pub joints: Option<u64>,
    /// The layout file, when the manifest gives it.
    pub path: Option<String>,
}

/// The sweep's manifest: the keys the results format lets a report rely on, plus all keys.
#[derive(Clone, Debug)]
pub struct Manifest {
    /// The sweep's name.
    pub name: String,
    /// The sweep's description, as written.
    pub description: String,
    /// The lockboxes, in sweep order.
    pub lockboxes: Vec<LockboxInfo>,
    /// The priors, in sweep order.
    pub priors: Vec<String>,
    /// The strategies, in sweep order (which fixes their colours).
    pub strategies: Vec<String>,
    /// Every key of the file, shown on the page as it is.
    pub all: Map<String, Value>,
}

/// Reads and checks `manifest.json`.
pub(crate) fn read_manifest(path: &Path) -> Result<Manifest, ReportError> {
    let text = std::fs::read_to_string(path).map_err(|cause| ReportError::Read {
        path: path.to_owned(),
        cause,
    })?;
    let bad = |problem: String| ReportError::Manifest {
        path: path.to_owned(),
        problem,
    };
    let value: Value = serde_json::from_str(&text).map_err(|e| {
        bad(format!(
            "line {}, column {}: not valid JSON: {e}",
            e.line(),
            e.column()
        ))
    })?;
    let Value::Object(all) = value else {
        return Err(bad("expected a JSON object at the top level".into()));
    };
    let string = |key: &str| match all.get(key) {
        Some(Value::String(s)) => Ok(s.clone()),
        Some(other) => Err(bad(format!(
            "key `{key}`: expected a string, found {other}"
        ))),
        None => Err(bad(format!("missing key `{key}` (a string)"))),
    };
    let strings = |key: &str| match all.get(key) {
        Some(Value::Array(items)) => items
            .iter()
            .enumerate()
            .map(|(i, item)| match item {
                Value::String(s) => Ok(s.clone()),
                other => Err(bad(format!(
                    "key `{key}`, item {i}: expected a string, found {other}"
                ))),
            })
            .collect::<Result<Vec<_>, _>>(),
        Some(other) => Err(bad(format!(
            "key `{key}`: expected an array of strings, found {other}"
        ))),
        None => Err(bad(format!("missing key `{key}` (an array of strings)"))),
    };
    let lockboxes = match all.get("lockboxes") {
        Some(Value::Array(items)) => items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                lockbox(item).map_err(|p| bad(format!("key `lockboxes`, item {i}: {p}")))
            })
            .collect::<Result<Vec<_>, _>>()?,
        Some(other) => {
            return Err(bad(format!(
                "key `lockboxes`: expected an array of objects, found {other}"
            )))
        }
        None => return Err(bad("missing key `lockboxes` (an array of objects)".into())),
    };
    Ok(Manifest {
        name: string("name")?,
        description: string("description")?,
        lockboxes,
        priors: strings("priors")?,
        strategies: strings("strategies")?,
        all,
    })
}

/// One item of `lockboxes`: `name` and `family` required, `joints` and `path` optional.
fn lockbox(item: &Value) -> Result<LockboxInfo, String> {
    let Value::Object(map) = item else {
        return Err(format!("expected an object, found {item}"));
    };
    let text = |key: &str| match map.get(key) {
        Some(Value::String(s)) => Ok(s.clone()),
        Some(other) => Err(format!("`{key}`: expected a string, found {other}")),
        None => Err(format!("missing `{key}`")),
    };
    Ok(LockboxInfo {
        name: text("name")?,
        family: text("family")?,
        joints: map.get("joints").and_then(Value::as_u64),
        // Shown as the user wrote it: `scripts/../lockboxes/a.toml` (folders written before
        // the engine folded paths) as `lockboxes/a.toml`.
        path: map
            .get("path")
            .and_then(Value::as_str)
            .map(lockbox_results::paths::normalise),
    })
}
