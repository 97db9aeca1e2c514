//! The folder `lockbox fit … --out DIR` writes (docs/fitting.md, "Output"): `fits.csv`,
//! `choices.csv`, `subjects.csv` (with `--per-subject`) and `manifest.json`. The report reads
//! these files and nothing else, so their columns are a contract: new columns only at the end.
//! Every file is written atomically (a temporary, then a rename), `manifest.json` last, so a
//! folder never holds a half-written file.

use std::path::Path;

use super::likelihood::{ln_prob, softplus};
use super::{csv_text, csv_with, fitted_point, num, to_csv, Candidate, FitError, FitRow, Fitted};
use crate::experiment::store::write_atomic;
use crate::layout::Layout;
use crate::recorded::RecordedData;

/// The columns of `choices.csv`.
pub const CHOICES_COLUMNS: &[&str] = &[
    "subject",
    "trial",
    "step",
    "joint",
    "candidate",
    "probability",
];

/// The columns of `subjects.csv`.
pub const SUBJECTS_COLUMNS: &[&str] = &[
    "subject",
    "n",
    "best",
    "best_akaike_weight",
    "second",
    "second_akaike_weight",
];

/// `choices.csv`: for every recorded choice (trial by trial, `step` counting actions from 1)
/// and every candidate, the probability the candidate at its pooled fitted `β`, `ε` gave the
/// choice.
pub fn choices_csv(
    candidates: &[Candidate],
    fitted: &Fitted,
    data: &RecordedData,
    layout: &Layout,
) -> String {
    let names = layout.names();
    let pooled: Vec<&FitRow> = fitted.rows.iter().filter(|r| r.scope == "pooled").collect();
    let points: Vec<(f64, f64, f64)> = pooled
        .iter()
        .map(|r| {
            let (beta, logit) = fitted_point(&r.fit);
            (beta, -softplus(-logit), -softplus(logit))
        })
        .collect();
    let mut out = csv_with(CHOICES_COLUMNS);
    for (t, trial) in data.trials.iter().enumerate() {
        for (s, step) in trial.steps.iter().enumerate() {
            for (c, candidate) in candidates.iter().enumerate() {
                let (beta, ln_eps, ln_one_minus) = points[c];
                let p = ln_prob(&fitted.choices[c][t][s], beta, ln_eps, ln_one_minus).exp();
                let joint = names.get(step.joint).cloned().unwrap_or_default();
                out.write_record([
                    trial.subject.as_str(),
                    trial.trial.as_str(),
                    &(s + 1).to_string(),
                    &joint,
                    &candidate.name,
                    &num(p),
                ])
                .expect("writing to memory");
            }
        }
    }
    csv_text(out)
}

/// `subjects.csv`: each subject's best and second-best candidate by AIC, with their Akaike
/// weights (the second empty when there is one candidate).
pub fn subjects_csv(rows: &[FitRow]) -> String {
    let mut out = csv_with(SUBJECTS_COLUMNS);
    let mut subjects: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.scope == "subject") {
        if !subjects.contains(&r.subject.as_str()) {
            subjects.push(&r.subject);
        }
    }
    for subject in subjects {
        let block: Vec<&FitRow> = rows
            .iter()
            .filter(|r| r.scope == "subject" && r.subject == subject)
            .collect();
        let at = |rank: usize| block.iter().find(|r| r.rank == rank);
        let best = at(1).expect("every block has a rank 1");
        let (second, second_w) = match at(2) {
            Some(r) => (r.candidate.name.clone(), num(r.akaike_weight)),
            None => (String::new(), String::new()),
        };
        out.write_record([
            subject,
            &best.fit.n.to_string(),
            &best.candidate.name,
            &num(best.akaike_weight),
            &second,
            &second_w,
        ])
        .expect("writing to memory");
    }
    csv_text(out)
}

/// Writes `text` to `dir/name` atomically; the error names the file.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<(), FitError> {
    let path = dir.join(name);
    write_atomic(&path, text)
        .map_err(|e| FitError::new(format!("cannot write {}: {e}", path.display())))
}

/// Creates `dir` (and its parents) if needed; the error names it.
pub fn create_dir(dir: &Path) -> Result<(), FitError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| FitError::new(format!("cannot create the folder {}: {e}", dir.display())))
}

/// Writes a fit's folder: `fits.csv`, `choices.csv`, `subjects.csv` when the fit was per
/// subject, then `manifest.json` (given, as JSON text).
pub fn write_fit_dir(
    dir: &Path,
    candidates: &[Candidate],
    fitted: &Fitted,
    data: &RecordedData,
    layout: &Layout,
    per_subject: bool,
    manifest: &str,
) -> Result<(), FitError> {
    create_dir(dir)?;
    write_file(dir, "fits.csv", &to_csv(&fitted.rows))?;
    write_file(
        dir,
        "choices.csv",
        &choices_csv(candidates, fitted, data, layout),
    )?;
    if per_subject {
        write_file(dir, "subjects.csv", &subjects_csv(&fitted.rows))?;
    }
    write_file(dir, "manifest.json", manifest)
}
