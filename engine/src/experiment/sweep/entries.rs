//! The entries of the `priors` and `strategies` keys, grids expanded, and the `parents` axis:
//! what each entry asks for, before any script is read.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use super::SweepError;
use crate::belief::hypothesis::parents_size;
use crate::script::{is_script_path as is_script, ParamValue, Params};

/// A strategy or prior entry of a sweep file, grids expanded: what to resolve, with which
/// parameters, before they are made canonical.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct SweepEntry {
    /// The spec resolved against the sweep file: a built-in name or a script path.
    pub(super) spec: String,
    /// The parameters it is given (none for a built-in).
    pub(super) params: Params,
}

/// The values of the `parents` key: each 1 ≤ K ≤ 3, listed once; `[1]` when absent.
pub(super) fn parents_axis(
    raw: Option<&Spanned<Vec<Spanned<i64>>>>,
    invalid: &impl Fn(Range<usize>, String) -> SweepError,
) -> Result<Vec<usize>, SweepError> {
    let Some(raw) = raw else {
        return Ok(vec![1]);
    };
    if raw.get_ref().is_empty() {
        return Err(invalid(
            raw.span(),
            "key `parents`: list at least one value, e.g. parents = [1, 2]".into(),
        ));
    }
    let mut values = Vec::new();
    for value in raw.get_ref() {
        let k = *value.get_ref();
        if let Err(e) = parents_size(k) {
            return Err(invalid(value.span(), format!("key `parents`: {e}")));
        }
        if values.contains(&(k as usize)) {
            return Err(invalid(
                value.span(),
                format!("key `parents`: {k} is listed twice; list each value once"),
            ));
        }
        values.push(k as usize);
    }
    Ok(values)
}

/// The policies of one `strategies` or `priors` entry: a name or script path (one), or a table
/// `{ script = "…", params = { … } }` / `{ name = "…" }`, whose list-valued parameters are the
/// axes of a grid (one policy per combination, names in order, values as listed). `base` is the
/// sweep file's folder.
pub(super) fn entry_policies(entry: &toml::Value, base: &Path) -> Result<Vec<SweepEntry>, String> {
    let resolved = |spec: &str| {
        if is_script(spec) {
            base.join(spec).to_string_lossy().to_string()
        } else {
            spec.to_string()
        }
    };
    let table = match entry {
        toml::Value::String(spec) => {
            return Ok(vec![SweepEntry {
                spec: resolved(spec.trim()),
                params: Params::new(),
            }])
        }
        toml::Value::Table(table) => table,
        other => {
            return Err(format!(
                "{other} is not a name, a script path or a table such as {{ script = \"../strategies/mine.rhai\", params = {{ c = [0.1, 0.5] }} }}"
            ))
        }
    };
    if let Some(key) = table
        .keys()
        .find(|k| !["script", "name", "params"].contains(&k.as_str()))
    {
        return Err(format!(
            "unknown key {key:?} in an entry; an entry table has `script` (a path) or `name` (a built-in), and `params`"
        ));
    }
    let text = |key: &str| match table.get(key) {
        None => Ok(None),
        Some(toml::Value::String(s)) => Ok(Some(s.trim().to_string())),
        Some(other) => Err(format!("`{key}` must be a string, not {other}")),
    };
    let spec = match (text("script")?, text("name")?) {
        (Some(script), None) if is_script(&script) => resolved(&script),
        (Some(script), None) => {
            return Err(format!(
                "script = {script:?} is not a script path (a .rhai file); for a built-in write name = {script:?}"
            ))
        }
        (None, Some(name)) if !is_script(&name) => name,
        (None, Some(name)) => {
            return Err(format!("name = {name:?} is a path; write script = {name:?}"))
        }
        _ => return Err("an entry table names exactly one of `script` (a path) and `name` (a built-in)".into()),
    };
    let axes = match table.get("params") {
        None => BTreeMap::new(),
        Some(toml::Value::Table(params)) => params
            .iter()
            .map(|(name, value)| Ok((name.clone(), axis(name, value)?)))
            .collect::<Result<BTreeMap<String, Vec<ParamValue>>, String>>()?,
        Some(other) => {
            return Err(format!(
                "`params` must be a table such as {{ c = 0.5 }}, not {other}"
            ))
        }
    };
    Ok(grid(&axes)
        .into_iter()
        .map(|params| SweepEntry {
            spec: spec.clone(),
            params,
        })
        .collect())
}

/// The values of one parameter: a list (a grid axis) or one value.
fn axis(name: &str, value: &toml::Value) -> Result<Vec<ParamValue>, String> {
    let one = |v: &toml::Value| -> Result<ParamValue, String> {
        match v {
            toml::Value::Integer(i) => Ok(ParamValue::Int(*i)),
            toml::Value::Float(x) if x.is_finite() => Ok(ParamValue::Float(*x)),
            toml::Value::Boolean(b) => Ok(ParamValue::Bool(*b)),
            toml::Value::String(s) => Ok(ParamValue::Str(s.clone())),
            other => Err(format!(
                "parameter {name:?}: {other} is not a number, a boolean or a string (nor a list of them)"
            )),
        }
    };
    match value {
        toml::Value::Array(values) if values.is_empty() => Err(format!(
            "parameter {name:?}: an empty list gives no policy; list at least one value"
        )),
        toml::Value::Array(values) => values.iter().map(one).collect(),
        single => Ok(vec![one(single)?]),
    }
}

/// Every combination of one value per axis, in name order, the last name varying fastest.
fn grid(axes: &BTreeMap<String, Vec<ParamValue>>) -> Vec<Params> {
    axes.iter()
        .fold(vec![Params::new()], |combos, (name, values)| {
            combos
                .iter()
                .flat_map(|combo| {
                    values.iter().map(move |value| {
                        let mut next = combo.clone();
                        next.insert(name.clone(), value.clone());
                        next
                    })
                })
                .collect()
        })
}
