//! Families of candidates (Penny et al. 2010): partitions of the candidates whose families are
//! compared as models are. Three come from the candidates themselves — each candidate alone,
//! by strategy ("every MaxCE variant"), by prior ("every uniform-prior candidate") — and any
//! number from `[[families]]` tables of the candidates file (docs/fitting.md, "Group
//! comparison").

use std::path::Path;

use serde::Deserialize;

use super::super::{Candidate, FitError};
use crate::script::is_script_path;

/// The partition of every candidate alone.
pub const CANDIDATES: &str = "candidates";
/// The partition by strategy.
pub const STRATEGY: &str = "strategy";
/// The partition by prior.
pub const PRIOR: &str = "prior";
/// The partition `[[families]]` tables belong to when they name none.
pub const DEFAULT_USER_PARTITION: &str = "families";

/// The most `[[families]]` tables a candidates file may have (each partition's comparison is a
/// table of the fit page).
pub const MAX_FAMILY_TABLES: usize = 1_000;

/// One `[[families]]` table of a candidates file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FamilyEntry {
    /// The family's name.
    pub name: String,
    /// Its members: candidate names, or patterns with `*` and `?` (`maxce*/uniform`).
    pub members: Vec<String>,
    /// The partition it belongs to (default `families`): families of one partition are
    /// compared with each other.
    #[serde(default)]
    pub partition: Option<String>,
}

/// A family: a name and its members, as indices into the candidates.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    /// The family's name (a candidate's name in the partition of candidates).
    pub name: String,
    /// Its members, in the candidates' order.
    pub members: Vec<usize>,
}

/// A set of disjoint families compared with each other.
#[derive(Clone, Debug, PartialEq)]
pub struct Partition {
    /// The partition's name: `candidates`, `strategy`, `prior`, or a `[[families]]` partition.
    pub name: String,
    /// Its families, in the order of their first member.
    pub families: Vec<Family>,
}

/// The partitions of `candidates` to compare: every candidate alone (with two candidates or
/// more), by strategy and by prior (each when it has two families or more and is not the
/// partition of candidates again), then the `[[families]]` of the candidates file `source`, in
/// order of first appearance. A family pattern that matches no candidate, a candidate in two
/// families of one partition, a family listed twice or a partition with one family is an error
/// naming the file and the table.
pub fn partitions(
    candidates: &[Candidate],
    user: &[FamilyEntry],
    source: &str,
) -> Result<Vec<Partition>, FitError> {
    let mut out = Vec::new();
    let alone = Partition {
        name: CANDIDATES.into(),
        families: candidates
            .iter()
            .enumerate()
            .map(|(i, c)| Family {
                name: c.name.clone(),
                members: vec![i],
            })
            .collect(),
    };
    let by_strategy = grouped(STRATEGY, candidates, strategy_family);
    let by_prior = grouped(PRIOR, candidates, prior_family);
    for partition in [alone, by_strategy, by_prior] {
        let trivial = partition.name != CANDIDATES && partition.families.len() == candidates.len();
        if partition.families.len() >= 2 && !trivial {
            out.push(partition);
        }
    }
    out.extend(user_partitions(candidates, user, source)?);
    Ok(out)
}

/// The family of a candidate by strategy: its native name, or a script's file name.
fn strategy_family(c: &Candidate) -> String {
    if is_script_path(&c.strategy) {
        Path::new(&c.strategy)
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| c.strategy.clone())
    } else {
        c.strategy.clone()
    }
}

/// The family of a candidate by prior: its prior as written, or — for `random` and `expert`,
/// whose choices read no prior — its strategy.
fn prior_family(c: &Candidate) -> String {
    if c.kind.reads_belief() {
        c.prior.clone()
    } else {
        c.strategy.clone()
    }
}

/// The candidates grouped by `family_of`, families in order of their first member.
fn grouped(name: &str, candidates: &[Candidate], family_of: fn(&Candidate) -> String) -> Partition {
    let mut families: Vec<Family> = Vec::new();
    for (i, c) in candidates.iter().enumerate() {
        let family = family_of(c);
        match families.iter_mut().find(|f| f.name == family) {
            Some(f) => f.members.push(i),
            None => families.push(Family {
                name: family,
                members: vec![i],
            }),
        }
    }
    Partition {
        name: name.into(),
        families,
    }
}

/// The `[[families]]` tables as partitions, each table's patterns matched against the
/// candidates' names.
fn user_partitions(
    candidates: &[Candidate],
    user: &[FamilyEntry],
    source: &str,
) -> Result<Vec<Partition>, FitError> {
    if user.len() > MAX_FAMILY_TABLES {
        return Err(FitError::new(format!(
            "{source}: families: {} [[families]] tables are more than the {MAX_FAMILY_TABLES} a \
             candidates file takes: every partition is compared over every subject, written to \
             groups.csv and drawn on the fit page",
            user.len()
        )));
    }
    let mut out: Vec<Partition> = Vec::new();
    for (i, entry) in user.iter().enumerate() {
        let at = |e: String| FitError::new(format!("{source}: families[{i}]: {e}"));
        let partition = entry
            .partition
            .clone()
            .unwrap_or_else(|| DEFAULT_USER_PARTITION.into());
        if [CANDIDATES, STRATEGY, PRIOR].contains(&partition.as_str()) {
            return Err(at(format!(
                "partition {partition:?} is built in (every candidate alone, by strategy, by \
                 prior); give your families another partition name"
            )));
        }
        if partition.trim().is_empty() {
            return Err(at(format!(
                "partition = {partition:?}: give the partition a name, or leave the key out \
                 for {DEFAULT_USER_PARTITION:?}"
            )));
        }
        if entry.name.trim().is_empty() || entry.members.is_empty() {
            return Err(at("a family needs a name and at least one member".into()));
        }
        let mut members = Vec::new();
        for (k, pattern) in entry.members.iter().enumerate() {
            if entry.members[..k].contains(pattern) {
                return Err(at(format!(
                    "members: {pattern:?} is listed twice in family {:?}",
                    entry.name
                )));
            }
            let glob = glob::Pattern::new(pattern)
                .map_err(|e| at(format!("members: {pattern:?} is not a pattern: {e}")))?;
            let matched: Vec<usize> = (0..candidates.len())
                .filter(|&c| glob.matches(&candidates[c].name))
                .collect();
            if matched.is_empty() {
                return Err(at(format!(
                    "members: {pattern:?} matches no candidate (the candidates are {})",
                    names(candidates, 0..candidates.len())
                )));
            }
            members.extend(matched);
        }
        members.sort_unstable();
        members.dedup();
        let index = match out.iter().position(|p| p.name == partition) {
            Some(index) => index,
            None => {
                out.push(Partition {
                    name: partition.clone(),
                    families: Vec::new(),
                });
                out.len() - 1
            }
        };
        let p = &mut out[index];
        if p.families.iter().any(|f| f.name == entry.name) {
            return Err(at(format!(
                "family {:?} is listed twice in partition {partition:?}",
                entry.name
            )));
        }
        for f in &p.families {
            let shared: Vec<usize> = members
                .iter()
                .copied()
                .filter(|m| f.members.contains(m))
                .collect();
            if !shared.is_empty() {
                return Err(at(format!(
                    "{} in family {:?} and in family {:?} of partition {partition:?}: the \
                     families of a partition are disjoint (put overlapping families in \
                     partitions of their own, `partition = \"…\"`)",
                    names(candidates, shared),
                    f.name,
                    entry.name
                )));
            }
        }
        p.families.push(Family {
            name: entry.name.clone(),
            members,
        });
    }
    if let Some(p) = out.iter().find(|p| p.families.len() < 2) {
        return Err(FitError::new(format!(
            "{source}: families: partition {:?} has one family; families are compared with \
             each other, so a partition needs two or more",
            p.name
        )));
    }
    Ok(out)
}

/// The names of the candidates at `indices`, comma-separated.
fn names(candidates: &[Candidate], indices: impl IntoIterator<Item = usize>) -> String {
    indices
        .into_iter()
        .map(|i| candidates[i].name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}
