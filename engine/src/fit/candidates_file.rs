//! The candidates TOML of `lockbox fit --candidates FILE` (docs/fitting.md): `[[candidates]]`
//! tables, each a strategy list × a prior list (crossed) with a parent-set size. Unknown keys
//! and unknown strategies are errors naming the file and table.

use std::path::Path;

use serde::Deserialize;

use super::{Candidate, FitError, Kind};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    candidates: Vec<Entry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    strategies: Vec<String>,
    #[serde(default = "uniform")]
    priors: Vec<String>,
    #[serde(default = "one")]
    parents: usize,
}

fn uniform() -> Vec<String> {
    vec!["uniform".into()]
}

fn one() -> usize {
    1
}

/// Parses the candidates `text` (named `source` in messages): every strategy × prior of every
/// table, `random` and `expert` once whatever the priors (their choices do not depend on them), duplicates
/// refused.
pub fn parse(text: &str, source: &str) -> Result<Vec<Candidate>, FitError> {
    let file: File = toml::from_str(text).map_err(|e| FitError::new(format!("{source}: {e}")))?;
    let mut out: Vec<Candidate> = Vec::new();
    for (i, entry) in file.candidates.iter().enumerate() {
        if entry.strategies.is_empty() || entry.priors.is_empty() {
            return Err(FitError::new(format!(
                "{source}: candidates[{i}]: strategies and priors must not be empty"
            )));
        }
        for s in &entry.strategies {
            for p in &entry.priors {
                let c = Candidate::new(s, p, entry.parents)
                    .map_err(|e| FitError::new(format!("{source}: candidates[{i}]: {e}")))?;
                c.load_prior()
                    .map_err(|e| FitError::new(format!("{source}: candidates[{i}]: {e}")))?;
                let same = out.iter().any(|o| o.name == c.name);
                if same && matches!(c.kind, Kind::Random | Kind::Expert) {
                    continue;
                }
                if same {
                    return Err(FitError::new(format!(
                        "{source}: candidates[{i}]: {} is listed twice",
                        c.name
                    )));
                }
                out.push(c);
            }
        }
    }
    if out.is_empty() {
        return Err(FitError::new(format!("{source}: no candidates")));
    }
    Ok(out)
}

/// Reads the candidates file at `path`.
pub fn load(path: &Path) -> Result<Vec<Candidate>, FitError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| FitError::new(format!("{source}: cannot read: {e}")))?;
    parse(&text, &source)
}
