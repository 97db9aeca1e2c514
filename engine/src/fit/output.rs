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
pub(crate) const CHOICES_COLUMNS: &[&str] = &[
    "subject",
    "trial",
    "step",
    "joint",
    "candidate",
    "probability",
];

/// The columns of `subjects.csv`.
pub(crate) const SUBJECTS_COLUMNS: &[&str] = &[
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
pub(crate) fn subjects_csv(rows: &[FitRow]) -> String {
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

/// A layout as a fit's or a recovery's manifest lists it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ManifestLayout {
    /// Number of joints.
    pub joints: usize,
    /// Layout name.
    pub name: String,
    /// The file it was loaded from.
    pub path: String,
}

impl ManifestLayout {
    /// `layout`, loaded from `path`.
    pub fn of(layout: &Layout, path: &str) -> ManifestLayout {
        ManifestLayout {
            joints: layout.n_joints(),
            name: layout.name().to_string(),
            path: path.to_string(),
        }
    }
}

/// The `manifest.json` of `lockbox fit --out DIR`: what was fitted to what. (Fields in name
/// order: the order the file has always listed them in.)
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FitManifest {
    /// Every candidate's name.
    pub candidates: Vec<String>,
    /// The candidates file.
    pub candidates_file: String,
    /// Recorded choices fitted.
    pub choices: usize,
    /// `lockbox fit`.
    pub command: String,
    /// The data files.
    pub data: Vec<String>,
    /// The `lockbox` crate version.
    pub engine_version: String,
    /// The layout the data were recorded on.
    pub lockbox: ManifestLayout,
    /// Whether each subject was fitted on its own too.
    pub per_subject: bool,
    /// Subjects in the data.
    pub subjects: usize,
    /// Threads the fit ran on.
    pub threads: usize,
    /// Recorded trials.
    pub trials: usize,
    /// Seconds the fit took.
    pub wall_time_seconds: f64,
}

impl FitManifest {
    /// The manifest of a fit of `candidates` (from `candidates_file`) to `data` (from the
    /// files `data_files`) on `layout`, which took `seconds`.
    pub fn new(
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
            command: "lockbox fit".into(),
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
}

/// How many subjects of one layout a recovery assigned to their generating model.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RecoveredLayout {
    /// Subjects whose rank-1 candidate is their generator.
    pub assigned_to_generator: usize,
    /// The layout's name.
    pub layout: String,
    /// Subjects simulated on it.
    pub subjects: usize,
}

/// The `manifest.json` of `lockbox fit --recover FILE --out DIR`. (Fields in name order, as the
/// file has always listed them.)
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RecoveryManifest {
    /// The generators' inverse temperatures.
    pub beta: Vec<f64>,
    /// Every candidate's name.
    pub candidates: Vec<String>,
    /// `lockbox fit --recover`.
    pub command: String,
    /// Per layout, the subjects assigned to their generator.
    pub correct: Vec<RecoveredLayout>,
    /// The `lockbox` crate version.
    pub engine_version: String,
    /// The generators' lapse rates.
    pub epsilon: Vec<f64>,
    /// Every generator's name.
    pub generators: Vec<String>,
    /// The layouts.
    pub layouts: Vec<ManifestLayout>,
    /// The recovery file.
    pub recovery_file: String,
    /// Its seed.
    pub seed: u64,
    /// How each subject's seed derives from it.
    pub seed_derivation: String,
    /// Actions per trial.
    pub steps: usize,
    /// Subjects simulated in all.
    pub subjects: usize,
    /// Subjects per generator, β and ε.
    pub subjects_per_point: usize,
    /// Threads the recovery ran on.
    pub threads: usize,
    /// Trials per subject.
    pub trials: usize,
    /// Seconds it took.
    pub wall_time_seconds: f64,
}

impl RecoveryManifest {
    /// The manifest of the recovery `study`, whose subjects per layout `summary` counts
    /// (layout, assigned to their generator, all), which took `seconds`.
    pub fn new(
        study: &super::recover::Recovery,
        summary: &[(String, usize, usize)],
        seconds: f64,
    ) -> RecoveryManifest {
        RecoveryManifest {
            beta: study.betas.clone(),
            candidates: study.candidates.iter().map(|c| c.name.clone()).collect(),
            command: "lockbox fit --recover".into(),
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
                .map(|(path, l)| ManifestLayout::of(l, path))
                .collect(),
            recovery_file: study.source.clone(),
            seed: study.seed,
            seed_derivation: "splitmix64 over (seed, layout, generator, point, subject index)"
                .into(),
            steps: study.steps,
            subjects: study.n_subjects(),
            subjects_per_point: study.subjects,
            threads: super::threads(),
            trials: study.trials,
            wall_time_seconds: seconds,
        }
    }
}
