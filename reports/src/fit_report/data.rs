//! The files `lockbox fit … --out DIR` writes (`fits.csv`, `choices.csv`, `subjects.csv`;
//! docs/fit-report.md), read into their rows, which `lockbox-results` defines for the engine
//! that writes them and this page alike. Columns are found by name; unknown ones are ignored,
//! and the columns a row lists as added later may be missing.

use std::collections::HashSet;
use std::path::Path;

pub use lockbox_results::fit_rows::{ChoiceRow, ConfusionRow, FitRow, RecoveryRow, SubjectRow};
use lockbox_results::fit_rows::{POOLED, SUBJECT};

use super::table::Table;
use crate::error::ReportError;

/// A reason a fit is degenerate, or `None` for an empty field and the words hand-written
/// files use for "no" (`false`, `0`, `no`).
fn reason(text: Option<String>) -> Option<String> {
    text.filter(|t| !matches!(t.to_ascii_lowercase().as_str(), "" | "false" | "0" | "no"))
}

/// A fit folder's contents.
#[derive(Clone, Debug, PartialEq)]
pub struct FitData {
    /// `fits.csv`, in file order.
    pub fits: Vec<FitRow>,
    /// `choices.csv`, when the folder has it.
    pub choices: Option<Vec<ChoiceRow>>,
    /// `subjects.csv`, when the folder has it.
    pub subjects: Option<Vec<SubjectRow>>,
    /// `groups.csv` (the group comparison), when the folder has it.
    pub groups: Option<Vec<lockbox_results::GroupRow>>,
}

impl FitData {
    /// Reads `dir/fits.csv` and, when present, `dir/choices.csv` and `dir/subjects.csv`.
    pub fn read(dir: &Path) -> Result<FitData, ReportError> {
        let fits_path = dir.join("fits.csv");
        if !fits_path.is_file() {
            return Err(ReportError::MissingFile { path: fits_path });
        }
        let fits = read_fits(&fits_path)?;
        // A file the folder lacks is left out; a folder in its place is an error, not absence.
        let optional = |name: &str| -> Result<Option<std::path::PathBuf>, ReportError> {
            let path = dir.join(name);
            match std::fs::metadata(&path) {
                Ok(m) if !m.is_file() => Err(ReportError::Read {
                    path,
                    cause: std::io::Error::other("not a file (a folder?)"),
                }),
                Ok(_) => Ok(Some(path)),
                Err(_) => Ok(None),
            }
        };
        let choices = optional("choices.csv")?
            .map(|p| read_choices(&p))
            .transpose()?;
        let subjects = optional("subjects.csv")?
            .map(|p| read_subjects(&p))
            .transpose()?;
        let groups = optional(lockbox_results::GROUPS_FILE)?
            .map(|p| super::group::read(&p))
            .transpose()?;
        if let Some(groups) = &groups {
            check_groups_against_fits(&dir.join(lockbox_results::GROUPS_FILE), groups, &fits)?;
        }
        Ok(FitData {
            fits,
            choices,
            subjects,
            groups,
        })
    }

    /// The pooled fits, in file order.
    pub fn pooled(&self) -> Vec<&FitRow> {
        self.fits.iter().filter(|f| f.scope == "pooled").collect()
    }
}

/// Refuses a `groups.csv` that is not the comparison of these fits: a member that is no
/// candidate of `fits.csv`, or a count of subjects other than its per-subject fits'.
fn check_groups_against_fits(
    path: &Path,
    groups: &[lockbox_results::GroupRow],
    fits: &[FitRow],
) -> Result<(), ReportError> {
    let candidates: HashSet<&str> = fits.iter().map(|f| f.candidate.as_str()).collect();
    let subjects: HashSet<&str> = fits
        .iter()
        .filter(|f| f.scope == SUBJECT)
        .map(|f| f.subject.as_str())
        .collect();
    let stale = |problem: String| ReportError::NoData {
        path: path.to_owned(),
        problem: format!(
            "{problem}: the file is not the group comparison of this folder's fits.csv (rerun \
             the fit with --per-subject)"
        ),
    };
    for g in groups {
        if let Some(m) = g.members.split(';').find(|m| !candidates.contains(m)) {
            return Err(stale(format!(
                "family {} of partition {} has the member {m}, which fits.csv does not fit",
                g.family, g.partition
            )));
        }
    }
    if let Some(g) = groups.first() {
        if g.subjects != subjects.len() {
            return Err(stale(format!(
                "it compares {} subjects, but fits.csv fits {} on their own",
                g.subjects,
                subjects.len()
            )));
        }
    }
    Ok(())
}

fn read_fits(path: &Path) -> Result<Vec<FitRow>, ReportError> {
    let t = Table::read(path)?;
    let (scope, candidate) = (t.column("scope")?, t.column("candidate")?);
    let mut rows = Vec::new();
    let mut seen = HashSet::new();
    for row in t.rows_of::<FitRow>()? {
        let (row, mut fit) = row?;
        if fit.scope != POOLED && fit.scope != SUBJECT {
            return Err(row.error(
                scope,
                format!("{:?}: expected `pooled` or `subject`", fit.scope),
            ));
        }
        fit.degenerate = reason(fit.degenerate);
        if fit.candidate.is_empty() {
            return Err(row.error(candidate, "empty; expected the candidate's name".into()));
        }
        if !seen.insert((
            fit.scope.clone(),
            fit.subject.clone(),
            fit.candidate.clone(),
        )) {
            return Err(ReportError::Row {
                path: t.path().to_owned(),
                line: row.line,
                problem: format!(
                    "a second {} fit of {}{}; each candidate is fitted once per scope",
                    fit.scope,
                    fit.candidate,
                    if fit.subject.is_empty() {
                        String::new()
                    } else {
                        format!(" to subject {}", fit.subject)
                    }
                ),
            });
        }
        rows.push(fit);
    }
    if !rows.iter().any(|r| r.scope == POOLED) {
        return Err(ReportError::NoData {
            path: path.to_owned(),
            problem: "no pooled fit (scope = pooled): nothing to rank".into(),
        });
    }
    Ok(rows)
}

fn read_choices(path: &Path) -> Result<Vec<ChoiceRow>, ReportError> {
    let t = Table::read(path)?;
    let (step, probability) = (t.column("step")?, t.column("probability")?);
    let rows = t
        .rows_of::<ChoiceRow>()?
        .map(|row| {
            let (row, choice) = row?;
            if choice.step == 0 {
                return Err(row.error(step, "0: steps count from 1".into()));
            }
            row.check_fraction(probability, choice.probability)?;
            Ok(choice)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(rows)
}

fn read_subjects(path: &Path) -> Result<Vec<SubjectRow>, ReportError> {
    let t = Table::read(path)?;
    let rows = t
        .rows_of::<SubjectRow>()?
        .map(|row| row.map(|(_, subject)| subject))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(rows)
}

/// A recovery folder's contents.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryData {
    /// `recovery.csv`, when the folder has it.
    pub recovery: Vec<RecoveryRow>,
    /// `confusion.csv`.
    pub confusion: Vec<ConfusionRow>,
}

impl RecoveryData {
    /// Reads `dir/confusion.csv` and `dir/recovery.csv`.
    pub fn read(dir: &Path) -> Result<RecoveryData, ReportError> {
        for name in ["confusion.csv", "recovery.csv"] {
            if !dir.join(name).is_file() {
                return Err(ReportError::MissingFile {
                    path: dir.join(name),
                });
            }
        }
        let data = RecoveryData {
            recovery: read_recovery(&dir.join("recovery.csv"))?,
            confusion: read_confusion(&dir.join("confusion.csv"))?,
        };
        if data.confusion.is_empty() {
            return Err(ReportError::NoData {
                path: dir.join("confusion.csv"),
                problem: "no rows: no generator was recovered".into(),
            });
        }
        Ok(data)
    }

    /// The layouts, in order of first appearance.
    pub fn layouts(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        let names = self
            .confusion
            .iter()
            .map(|c| &c.layout)
            .chain(self.recovery.iter().map(|r| &r.layout));
        for name in names {
            if !out.contains(name) {
                out.push(name.clone());
            }
        }
        out
    }
}

fn read_recovery(path: &Path) -> Result<Vec<RecoveryRow>, ReportError> {
    let t = Table::read(path)?;
    let rows = t
        .rows_of::<RecoveryRow>()?
        .map(|row| {
            let (_, mut r) = row?;
            r.degenerate = reason(r.degenerate);
            Ok(r)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(rows)
}

fn read_confusion(path: &Path) -> Result<Vec<ConfusionRow>, ReportError> {
    let t = Table::read(path)?;
    let fraction = t.column("fraction")?;
    let mut seen = HashSet::new();
    let rows = t
        .rows_of::<ConfusionRow>()?
        .map(|row| {
            let (row, c) = row?;
            row.check_fraction(fraction, c.fraction)?;
            if !seen.insert((c.layout.clone(), c.generator.clone(), c.assigned.clone())) {
                return Err(ReportError::Row {
                    path: t.path().to_owned(),
                    line: row.line,
                    problem: format!(
                        "a second cell for generator {} assigned {} on {}",
                        c.generator, c.assigned, c.layout
                    ),
                });
            }
            Ok(c)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(rows)
}
