//! The folder `lockbox fit … --out DIR` writes (docs/fitting.md, "Output"): `fits.csv`,
//! `choices.csv`, `subjects.csv` (with `--per-subject`) and `manifest.json`. The report reads
//! these files and nothing else, so their columns are a contract: new columns only at the end.
//! Every file is written atomically (a temporary, then a rename), `manifest.json` last, so a
//! folder never holds a half-written file.

use std::path::Path;

use super::likelihood::{ln_prob, softplus};
use lockbox_results::fit_rows::{ChoiceRow, SubjectRow};

use super::{fitted_point, rows_csv, to_csv, Candidate, FitError, FitRow, Fitted};
use crate::experiment::store::write_atomic;
use crate::layout::Layout;
use crate::recorded::RecordedData;

/// `choices.csv`: for every recorded choice (trial by trial, `step` counting actions from 1)
/// and every candidate, the probability the candidate at its pooled fitted `β`, `ε` gave the
/// choice.
pub(crate) fn choices_csv(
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
    let mut rows = Vec::new();
    for (t, trial) in data.trials.iter().enumerate() {
        for (s, step) in trial.steps.iter().enumerate() {
            for (c, candidate) in candidates.iter().enumerate() {
                let (beta, ln_eps, ln_one_minus) = points[c];
                let p = ln_prob(&fitted.choices[c][t][s], beta, ln_eps, ln_one_minus).exp();
                rows.push(ChoiceRow {
                    subject: trial.subject.clone(),
                    trial: trial.trial.clone(),
                    step: s + 1,
                    joint: names.get(step.joint).cloned().unwrap_or_default(),
                    candidate: candidate.name.clone(),
                    probability: p,
                });
            }
        }
    }
    rows_csv(rows)
}

/// `subjects.csv`: each subject's best and second-best candidate by AIC, with their Akaike
/// weights (the second empty when there is one candidate).
pub(crate) fn subjects_csv(rows: &[FitRow]) -> String {
    let mut subjects: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.scope == "subject") {
        if !subjects.contains(&r.subject.as_str()) {
            subjects.push(&r.subject);
        }
    }
    let lines = subjects.into_iter().map(|subject| {
        let block: Vec<&FitRow> = rows
            .iter()
            .filter(|r| r.scope == "subject" && r.subject == subject)
            .collect();
        // In the ranking's order, so that of two tied candidates the documented first is best.
        let order = super::ranked(&block);
        let best = order[0];
        let second = order.get(1);
        SubjectRow {
            subject: subject.to_string(),
            n: best.fit.n,
            best: best.candidate.name.clone(),
            best_akaike_weight: best.akaike_weight,
            second: second.map(|r| r.candidate.name.clone()),
            second_akaike_weight: second.map(|r| r.akaike_weight),
        }
    });
    rows_csv(lines)
}

/// Writes `text` to `dir/name` atomically; the error names the file.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<(), FitError> {
    let path = dir.join(name);
    write_atomic(&path, text)
        .map_err(|e| FitError::new(format!("cannot write {}: {e}", path.display())))
}

/// Removes `dir/manifest.json` (and `dir/page`, the folder's page, when given) before a
/// folder's files are replaced: the manifest is written last, so a folder whose writing was
/// interrupted (Ctrl-C, a full disk) is never one whose earlier manifest vouches for files
/// partly replaced. Nothing to remove is no error.
pub fn retract_manifest(dir: &Path, page: Option<&str>) -> Result<(), FitError> {
    for name in std::iter::once(MANIFEST_FILE).chain(page) {
        let path = dir.join(name);
        match std::fs::remove_file(&path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(FitError::new(format!(
                    "cannot remove the earlier {}: {e}",
                    path.display()
                )))
            }
            _ => {}
        }
    }
    Ok(())
}

/// Creates `dir` (and its parents) if needed; the error names it.
pub fn create_dir(dir: &Path) -> Result<(), FitError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| FitError::new(format!("cannot create the folder {}: {e}", dir.display())))
}

/// Writes a fit's folder: `fits.csv`, `choices.csv`, `subjects.csv` when the fit was per
/// subject, then `manifest.json`.
pub fn write_fit_dir(
    dir: &Path,
    candidates: &[Candidate],
    fitted: &Fitted,
    data: &RecordedData,
    layout: &Layout,
    per_subject: bool,
    manifest: &FitManifest,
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
    let manifest = Manifest::Fit(manifest.clone()).to_json();
    write_file(dir, MANIFEST_FILE, &manifest)
}

use lockbox_results::manifest::Manifest;
pub use lockbox_results::manifest::{
    FitManifest, ManifestLayout, RecoveredLayout, RecoveryManifest,
};
use lockbox_results::manifest::{FIT_COMMAND, RECOVERY_COMMAND};
use lockbox_results::MANIFEST_FILE;

/// `layout`, loaded from `path`, as a fit's or a recovery's manifest lists it.
pub fn manifest_layout(layout: &Layout, path: &str) -> ManifestLayout {
    ManifestLayout {
        joints: layout.n_joints(),
        name: layout.name().to_string(),
        path: path.to_string(),
    }
}

/// The manifest of a fit of `candidates` (from `candidates_file`) to `data` (from the files
/// `data_files`) on `layout`, which took `seconds`.
pub fn fit_manifest(
    candidates: &[Candidate],
    candidates_file: &str,
    data: &RecordedData,
    data_files: Vec<String>,
    layout: ManifestLayout,
    per_subject: bool,
    seconds: f64,
) -> FitManifest {
    FitManifest {
        candidates: candidates.iter().map(|c| c.name.clone()).collect(),
        candidates_file: candidates_file.to_string(),
        choices: data.n_choices(),
        command: FIT_COMMAND.into(),
        data: data_files,
        engine_version: env!("CARGO_PKG_VERSION").into(),
        lockbox: layout,
        per_subject,
        subjects: data.subjects().len(),
        threads: super::threads(),
        trials: data.trials.len(),
        wall_time_seconds: seconds,
    }
}

/// The manifest of the recovery `study`, whose subjects per layout `summary` counts (layout,
/// assigned to their generator, all), which took `seconds`.
pub fn recovery_manifest(
    study: &super::recover::Recovery,
    summary: &[(String, usize, usize)],
    seconds: f64,
) -> RecoveryManifest {
    RecoveryManifest {
        beta: study.betas.clone(),
        candidates: study.candidates.iter().map(|c| c.name.clone()).collect(),
        command: RECOVERY_COMMAND.into(),
        correct: summary
            .iter()
            .map(|(layout, right, all)| RecoveredLayout {
                assigned_to_generator: *right,
                layout: layout.clone(),
                subjects: *all,
            })
            .collect(),
        engine_version: env!("CARGO_PKG_VERSION").into(),
        epsilon: study.epsilons.clone(),
        generators: study.generators.iter().map(|c| c.name.clone()).collect(),
        layouts: study
            .layouts
            .iter()
            .map(|(path, l)| manifest_layout(l, path))
            .collect(),
        recovery_file: study.source.clone(),
        seed: study.seed,
        seed_derivation: "splitmix64 over (seed, layout, generator, point, subject index)".into(),
        steps: study.steps,
        subjects: study.n_subjects(),
        subjects_per_point: study.subjects,
        threads: super::threads(),
        trials: study.trials,
        wall_time_seconds: seconds,
    }
}
