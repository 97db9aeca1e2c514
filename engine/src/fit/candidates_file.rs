//! The candidates TOML of `lockbox fit --candidates FILE` (docs/fitting.md): `[[candidates]]`
//! tables, each a grid — its strategies × priors × parent-set sizes × script parameters × Beta
//! priors × belief models, crossed — whose every point is a candidate with its own name — and
//! optional `[[families]]` tables, families of candidates for the group comparison. Unknown
//! keys and unknown strategies are errors naming the file and table; script paths are relative
//! to the file.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::candidate::Settings;
use super::group::FamilyEntry;
use super::{Candidate, FitError};
use crate::belief::hypothesis::parents_size;
use crate::belief::BetaPrior;
use crate::script::{ParamValue, Params, ScriptHost};

/// A value or a list of values (a grid axis).
#[derive(Clone, Deserialize)]
#[serde(untagged)]
pub(crate) enum OneOrMany<T> {
    /// One value.
    One(T),
    /// A grid axis.
    Many(Vec<T>),
}

impl<T: Clone> OneOrMany<T> {
    /// The values, in order.
    pub(crate) fn values(&self) -> Vec<T> {
        match self {
            OneOrMany::One(v) => vec![v.clone()],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    candidates: Vec<Entry>,
    /// Families of candidates for the group comparison (`super::group::families`).
    #[serde(default)]
    families: Vec<FamilyEntry>,
}

/// One `[[candidates]]` table (also the `[[generators]]` of a recovery file).
#[derive(Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Entry {
    strategies: Vec<String>,
    #[serde(default = "uniform")]
    priors: Vec<String>,
    #[serde(default = "one")]
    parents: OneOrMany<usize>,
    #[serde(default)]
    params: BTreeMap<String, OneOrMany<ParamValue>>,
    #[serde(default)]
    alpha: Option<OneOrMany<f64>>,
    #[serde(default)]
    beta: Option<OneOrMany<f64>>,
    #[serde(default = "exact")]
    model: OneOrMany<String>,
}

fn uniform() -> Vec<String> {
    vec!["uniform".into()]
}

fn one() -> OneOrMany<usize> {
    OneOrMany::One(1)
}

fn exact() -> OneOrMany<String> {
    OneOrMany::One("exact".into())
}

/// Every crossing of the parameter axes, in name order (one empty map without parameters).
fn param_grid(axes: &BTreeMap<String, OneOrMany<ParamValue>>) -> Vec<Params> {
    let mut grid = vec![Params::new()];
    for (name, values) in axes {
        let mut next = Vec::new();
        for point in &grid {
            for v in values.values() {
                let mut p = point.clone();
                p.insert(name.clone(), v);
                next.push(p);
            }
        }
        grid = next;
    }
    grid
}

/// The Beta priors of a table: `alpha` × `beta` crossed, `beta` defaulting to `alpha` (a
/// symmetric prior) and both to the default α = β = 0.1.
fn beta_priors(entry: &Entry) -> Result<Vec<Option<BetaPrior>>, String> {
    let alphas = entry.alpha.as_ref().map(OneOrMany::values);
    let betas = entry.beta.as_ref().map(OneOrMany::values);
    let pairs: Vec<(f64, f64)> = match (alphas, betas) {
        (None, None) => return Ok(vec![None]),
        (Some(a), None) => a.iter().map(|&a| (a, a)).collect(),
        (None, Some(b)) => b.iter().map(|&b| (0.1, b)).collect(),
        (Some(a), Some(b)) => a
            .iter()
            .flat_map(|&a| b.iter().map(move |&b| (a, b)))
            .collect(),
    };
    pairs
        .into_iter()
        .map(|(alpha, beta)| {
            if alpha.is_finite() && alpha > 0.0 && beta.is_finite() && beta > 0.0 {
                Ok(Some(BetaPrior { alpha, beta }))
            } else {
                Err(format!(
                    "alpha and beta (the Beta prior of the cells) must be positive numbers, not \
                     {alpha} and {beta}"
                ))
            }
        })
        .collect()
}

/// The most candidates one fit takes: each costs a replay of every subject's trials (about a
/// millisecond per subject and candidate at 30 actions), so 1,000 candidates × 100 subjects is a
/// few minutes on two cores; past it a grid is refused with its size, before any work.
pub(crate) const MAX_CANDIDATES: usize = 1_000;

/// The candidates of `entries` (each table's grid, in order; `source` names the file and
/// `what` the tables in messages, e.g. `candidates`), `random` and `expert` once whatever the
/// priors and belief settings (their choices do not depend on them), duplicates refused.
pub(crate) fn expand(
    entries: &[Entry],
    source: &str,
    what: &str,
    base: Option<&Path>,
    host: &ScriptHost,
) -> Result<Vec<Candidate>, FitError> {
    let mut out: Vec<Candidate> = Vec::new();
    for (i, entry) in entries.iter().enumerate() {
        let at = |e: &dyn std::fmt::Display| FitError::new(format!("{source}: {what}[{i}]: {e}"));
        let parents = entry.parents.values();
        let models = entry.model.values();
        if entry.strategies.is_empty()
            || entry.priors.is_empty()
            || parents.is_empty()
            || models.is_empty()
        {
            return Err(at(
                &"strategies, priors, parents and model must not be empty",
            ));
        }
        for (key, axis) in [("alpha", &entry.alpha), ("beta", &entry.beta)] {
            if axis.as_ref().is_some_and(|v| v.values().is_empty()) {
                return Err(at(&format!(
                    "{key} must not be empty (leave it out for the default α = β = 0.1)"
                )));
            }
        }
        if let Some((name, _)) = entry.params.iter().find(|(_, v)| v.values().is_empty()) {
            return Err(at(&format!("params.{name} must not be empty")));
        }
        for &k in &parents {
            parents_size(k as i64).map_err(|e| at(&format!("parents: {e}")))?;
        }
        let betas = beta_priors(entry).map_err(|e| at(&e))?;
        // Sized before anything is built: a grid past the limit would run for hours.
        let points = entry
            .params
            .values()
            .fold(1usize, |n, v| n.saturating_mul(v.values().len()));
        let size = [
            entry.strategies.len(),
            entry.priors.len(),
            parents.len(),
            points,
            betas.len(),
            models.len(),
        ]
        .iter()
        .fold(1usize, |n, &k| n.saturating_mul(k));
        if out.len().saturating_add(size) > MAX_CANDIDATES {
            return Err(at(&format!(
                "the grid holds {size} candidates ({} strategies × {} priors × {} parents × {} \
                 parameter points × {} Beta priors × {} models), more than the {MAX_CANDIDATES} \
                 a fit takes; fit fewer at a time",
                entry.strategies.len(),
                entry.priors.len(),
                parents.len(),
                points,
                betas.len(),
                models.len()
            )));
        }
        let params = param_grid(&entry.params);
        for s in &entry.strategies {
            for p in &entry.priors {
                for &k in &parents {
                    for point in &params {
                        for &beta_prior in &betas {
                            for model in &models {
                                let settings = Settings {
                                    parents: k,
                                    beta_prior,
                                    model: model.clone(),
                                    params: point.clone(),
                                    base: base.map(Path::to_path_buf),
                                    scripts: host.clone(),
                                };
                                let c = Candidate::with_settings(s, p, &settings)
                                    .map_err(|e| at(&e))?;
                                c.load_prior().map_err(|e| at(&e))?;
                                let same = out.iter().any(|o| o.name == c.name);
                                if same && !c.kind.reads_belief() {
                                    continue;
                                }
                                if same {
                                    return Err(at(&format!("{} is listed twice", c.name)));
                                }
                                out.push(c);
                            }
                        }
                    }
                }
            }
        }
    }
    if out.is_empty() {
        return Err(FitError::new(format!("{source}: no {what}")));
    }
    Ok(out)
}

/// Parses the candidates `text` (named `source` in messages; script paths relative to `base`;
/// every script call of the candidates on `host`).
pub(crate) fn parse_in(
    text: &str,
    source: &str,
    base: Option<&Path>,
    host: &ScriptHost,
) -> Result<Vec<Candidate>, FitError> {
    let file: File = toml::from_str(text).map_err(|e| FitError::new(format!("{source}: {e}")))?;
    expand(&file.candidates, source, "candidates", base, host)
}

/// Parses the candidates `text` (named `source` in messages; script paths relative to the
/// current directory; the default script limits).
pub fn parse(text: &str, source: &str) -> Result<Vec<Candidate>, FitError> {
    parse_in(text, source, None, &ScriptHost::default())
}

/// Reads the candidates file at `path`; the candidates' scripts run on `host`.
pub fn load(path: &Path, host: &ScriptHost) -> Result<Vec<Candidate>, FitError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| FitError::new(format!("{source}: cannot read: {e}")))?;
    parse_in(&text, &source, path.parent(), host)
}

/// The `[[families]]` tables of the candidates file at `path` (none when it has none), for the
/// group comparison; the file was read by [`load`] before, so only its families are new here.
pub fn load_families(path: &Path) -> Result<Vec<FamilyEntry>, FitError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| FitError::new(format!("{source}: cannot read: {e}")))?;
    let file: File = toml::from_str(&text).map_err(|e| FitError::new(format!("{source}: {e}")))?;
    Ok(file.families)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_axis_is_named_not_reported_as_no_candidates() {
        for (axis, expected) in [
            (
                "alpha = []",
                "c.toml: candidates[0]: alpha must not be empty",
            ),
            ("beta = []", "c.toml: candidates[0]: beta must not be empty"),
            (
                "priors = []",
                "c.toml: candidates[0]: strategies, priors, parents",
            ),
            (
                "params = { k = [] }",
                "c.toml: candidates[0]: params.k must not be empty",
            ),
        ] {
            let text = format!("[[candidates]]\nstrategies = [\"maxce\"]\n{axis}\n");
            let e = parse(&text, "c.toml").unwrap_err().0;
            assert!(e.starts_with(expected), "{axis}: {e}");
        }
    }
}
