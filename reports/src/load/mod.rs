//! Reading a results folder (`docs/results-format.md`) into checked, per-trial data.
//!
//! The rows are read into the structs of `lockbox-results`, the same the engine writes them
//! from. Every problem names the file, the line and the column. What is merely odd (rows of trials
//! that trials.csv does not list, names missing from the manifest) becomes a warning that the
//! page shows, not an error.

pub(crate) mod fields;
mod manifest;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

pub use lockbox_results::Role;
pub use manifest::{LockboxInfo, Manifest};

use lockbox_results::{StepRow, TrialRow, MANIFEST_FILE, STEPS_FILE, TRIALS_FILE};

use crate::error::ReportError;
use crate::metric::Metric;
use fields::Table;

/// The metrics after one step, indexed by [`Metric::index`]; the truth metrics are `None` when
/// the trial ran against a robot whose truth is unknown.
pub type StepMetrics = [Option<f64>; 5];

/// Everything a report needs from one results folder.
#[derive(Clone, Debug)]
pub struct Results {
    /// The folder that was read.
    pub dir: PathBuf,
    /// The sweep's manifest.
    pub manifest: Manifest,
    /// The trials, in trials.csv order.
    pub trials: Vec<Trial>,
    /// Lockboxes with trials: manifest order, then any others in order of appearance.
    pub lockboxes: Vec<LockboxInfo>,
    /// Priors with trials, ordered the same way.
    pub priors: Vec<String>,
    /// Every strategy of the manifest and the trials (fixes colours, even for one absent here).
    pub strategies: Vec<String>,
    /// The strategies whose trials are bounds (trials.csv's `role`), in the same order.
    pub bounds: Vec<String>,
    /// The belief models of the trials (their `model` column), in order of appearance; empty
    /// when the sweep had no model axis.
    pub models: Vec<String>,
    /// Oddities worth showing that did not stop the report.
    pub warnings: Vec<String>,
    /// Whether the joint-count metrics have been divided by each trial's N
    /// ([`crate::per_joint`]); false as read.
    pub per_joint: bool,
}

/// One row of trials.csv, with its steps from steps.csv.
#[derive(Clone, Debug)]
pub struct Trial {
    /// The layout's name.
    pub lockbox: String,
    /// The layout's family.
    pub family: String,
    /// The prior's name.
    pub prior: String,
    /// The belief model's label; empty when the sweep had no model axis.
    pub model: String,
    /// The strategy's name.
    pub strategy: String,
    /// Whether the strategy is a strategy or a bound.
    pub role: Role,
    /// Index within (lockbox, prior, strategy).
    pub index: u32,
    /// The trial's seed.
    pub seed: u64,
    /// The line in trials.csv.
    pub line: u64,
    /// What came of it.
    pub outcome: Outcome,
}

/// How a trial ended.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// The trial ran its steps.
    Finished(FinishedTrial),
    /// The trial stopped with an error (script error, operations limit); it has no steps.
    Failed {
        /// The engine's message.
        error: String,
    },
}

/// A trial that ran: its result and its metrics at every step `0 … T`.
#[derive(Clone, Debug)]
pub struct FinishedTrial {
    /// N, the number of joints.
    pub joints: u32,
    /// T, the number of actions.
    pub steps: u32,
    /// Whether the box opened within T steps.
    pub solved: bool,
    /// The first step at which the box counted as solved.
    pub steps_to_open: Option<u32>,
    /// Metrics after `t` actions at index `t`, for `t = 0 … T`.
    pub metrics: Vec<StepMetrics>,
}

impl Trial {
    /// The finished trial, or `None` for a failed one.
    pub fn finished(&self) -> Option<&FinishedTrial> {
        match &self.outcome {
            Outcome::Finished(f) => Some(f),
            Outcome::Failed { .. } => None,
        }
    }

    /// The trial's coordinates in words, for messages.
    pub fn describe(&self) -> String {
        let model = if self.model.is_empty() {
            String::new()
        } else {
            format!(", model {}", self.model)
        };
        format!(
            "lockbox {}, prior {}{model}, strategy {}, trial {}",
            self.lockbox, self.prior, self.strategy, self.index
        )
    }
}

impl Results {
    /// These results with only the trials of belief model `model` (one facet of a model axis).
    pub fn only_model(&self, model: &str) -> Results {
        Results {
            trials: self
                .trials
                .iter()
                .filter(|t| t.model == model)
                .cloned()
                .collect(),
            models: vec![model.to_owned()],
            ..self.clone()
        }
    }
}

/// Reads and checks `steps.csv`, `trials.csv` and `manifest.json` in `dir`.
pub fn read_results(dir: &Path) -> Result<Results, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::NotAFolder {
            dir: dir.to_owned(),
        });
    }
    let steps_path = dir.join(STEPS_FILE);
    let trials_path = dir.join(TRIALS_FILE);
    let manifest_path = dir.join(MANIFEST_FILE);
    let files = [&manifest_path, &trials_path, &steps_path];
    if files.iter().all(|p| !p.is_file()) {
        return Err(ReportError::EmptyResults {
            dir: dir.to_owned(),
        });
    }
    if let Some(missing) = files.iter().find(|p| !p.is_file()) {
        return Err(ReportError::MissingFile {
            path: missing.to_path_buf(),
        });
    }

    let manifest = manifest::read_manifest(&manifest_path)?;
    let mut trials = read_trials(&trials_path)?;
    let mut warnings = Vec::new();
    read_steps(&steps_path, &trials_path, &mut trials, &mut warnings)?;

    let failed: Vec<&Trial> = trials.iter().filter(|t| t.finished().is_none()).collect();
    if failed.len() == trials.len() {
        let first = failed[0];
        let Outcome::Failed { error } = &first.outcome else {
            unreachable!("filtered to failed trials")
        };
        return Err(ReportError::NoData {
            path: trials_path,
            problem: format!(
                "all {} trials failed; the first (line {}, {}): {error}",
                trials.len(),
                first.line,
                first.describe()
            ),
        });
    }
    if !failed.is_empty() {
        warnings.push(format!(
            "{} of {} trials failed and are left out of figures and table (first: trials.csv line {}, {}: {})",
            failed.len(),
            trials.len(),
            failed[0].line,
            failed[0].describe(),
            match &failed[0].outcome {
                Outcome::Failed { error } => error.as_str(),
                Outcome::Finished(_) => "",
            }
        ));
    }

    let (lockboxes, priors, strategies) = ordered_names(&manifest, &trials, &mut warnings);
    let bounds = strategies
        .iter()
        .filter(|s| {
            trials
                .iter()
                .any(|t| &t.strategy == *s && t.role == Role::Bound)
        })
        .cloned()
        .collect();
    let mut models: Vec<String> = Vec::new();
    for t in &trials {
        if !t.model.is_empty() && !models.contains(&t.model) {
            models.push(t.model.clone());
        }
    }
    Ok(Results {
        dir: dir.to_owned(),
        manifest,
        trials,
        lockboxes,
        priors,
        strategies,
        bounds,
        models,
        warnings,
        per_joint: false,
    })
}

/// Reads trials.csv; steps are filled in later from steps.csv.
fn read_trials(path: &Path) -> Result<Vec<Trial>, ReportError> {
    let mut trials = Vec::new();
    let mut seen: HashMap<(String, String, String, String, u32), u64> = HashMap::new();
    // The first line of each strategy, with its role: a strategy has one role.
    let mut roles: HashMap<String, (Role, u64)> = HashMap::new();
    Table::<TrialRow>::open(path)?.for_each_row(|row, t| {
        let lockbox = row.name("lockbox", t.lockbox)?;
        let prior = row.name("prior", t.prior)?;
        let strategy = row.name("strategy", t.strategy)?;
        let model = t.model.unwrap_or_default();
        let index = row.small("trial", t.trial)?;
        let key = (lockbox.clone(), prior.clone(), model.clone(), strategy.clone(), index);
        if let Some(first) = seen.insert(key, row.line()) {
            return Err(row.error(format!(
                "the same trial (lockbox {lockbox}, prior {prior}, model {model:?}, strategy {strategy}, trial {index}) is already at line {first}"
            )));
        }
        let (role, first) = *roles
            .entry(strategy.clone())
            .or_insert((t.role, row.line()));
        if role != t.role {
            return Err(row.field_error(
                "role",
                format!(
                    "{}, but strategy {strategy} is a {} at line {first} (a strategy has one role)",
                    t.role.name(),
                    role.name()
                ),
            ));
        }
        let outcome = match t.error {
            Some(error) => Outcome::Failed { error },
            None => {
                let steps = row.small("steps", t.steps)?;
                let solved = t
                    .solved
                    .ok_or_else(|| row.field_error("solved", "empty, expected true or false"))?;
                let steps_to_open = t
                    .steps_to_open
                    .map(|s| row.small("steps_to_open", s))
                    .transpose()?;
                match (solved, steps_to_open) {
                    (true, None) => {
                        return Err(row.field_error(
                            "steps_to_open",
                            "empty, but solved is true",
                        ))
                    }
                    (false, Some(s)) => {
                        return Err(row.field_error(
                            "steps_to_open",
                            format!("{s}, but solved is false (expected empty)"),
                        ))
                    }
                    (_, Some(s)) if s > steps => {
                        return Err(row.field_error(
                            "steps_to_open",
                            format!("{s} is past the trial's last step ({steps})"),
                        ))
                    }
                    _ => {}
                }
                Outcome::Finished(FinishedTrial {
                    joints: row.small("joints", t.joints)?,
                    steps,
                    solved,
                    steps_to_open,
                    metrics: Vec::new(),
                })
            }
        };
        trials.push(Trial {
            lockbox,
            family: row.name("family", t.family)?,
            prior,
            model,
            strategy,
            role: t.role,
            index,
            seed: t.seed,
            line: row.line(),
            outcome,
        });
        Ok(())
    })?;
    if trials.is_empty() {
        return Err(ReportError::NoData {
            path: path.to_owned(),
            problem: "no trials: the file has no rows below its header (did the sweep run?)".into(),
        });
    }
    Ok(trials)
}

/// Reads steps.csv into the finished trials and checks that each has every step `0 … T` once.
fn read_steps(
    path: &Path,
    trials_path: &Path,
    trials: &mut [Trial],
    warnings: &mut Vec<String>,
) -> Result<(), ReportError> {
    let index: HashMap<(String, String, String, String, u32), usize> = trials
        .iter()
        .enumerate()
        .map(|(i, t)| {
            (
                (
                    t.lockbox.clone(),
                    t.prior.clone(),
                    t.model.clone(),
                    t.strategy.clone(),
                    t.index,
                ),
                i,
            )
        })
        .collect();
    // Line of each trial's row for each step, to name both lines of a duplicate.
    let mut lines: Vec<Vec<Option<u64>>> = trials
        .iter_mut()
        .map(|t| match &mut t.outcome {
            Outcome::Finished(f) => {
                f.metrics = vec![[None; 5]; f.steps as usize + 1];
                vec![None; f.steps as usize + 1]
            }
            Outcome::Failed { .. } => Vec::new(),
        })
        .collect();
    let mut orphans = 0usize;
    let mut first_orphan = None;
    Table::<StepRow>::open(path)?.for_each_row(|row, s| {
        let mut metrics: StepMetrics = [None; 5];
        for metric in Metric::ALL {
            let value = match metric {
                Metric::KlTruth => s.kl_truth,
                Metric::Correct => s.correct,
                Metric::NotOpened => Some(s.not_opened as f64),
                Metric::Entropy => Some(s.entropy),
                Metric::Classified => s.classified,
            };
            metrics[metric.index()] = value
                .map(|v| row.metric(metric.column(), v, metric.may_be_infinite()))
                .transpose()?;
        }
        row.name("family", s.family)?;
        let key = (
            row.name("lockbox", s.lockbox)?,
            row.name("prior", s.prior)?,
            s.model.unwrap_or_default(),
            row.name("strategy", s.strategy)?,
            row.small("trial", s.trial)?,
        );
        let step = row.small("step", s.step)?;
        let trial = index.get(&key).map(|&i| (i, &mut trials[i]));
        let Some((
            i,
            Trial {
                line: trial_line,
                outcome: Outcome::Finished(finished),
                ..
            },
        )) = trial
        else {
            orphans += 1;
            first_orphan.get_or_insert(row.line());
            return Ok(());
        };
        if step > finished.steps {
            return Err(row.field_error(
                "step",
                format!(
                    "{step} is past the trial's last step ({}, trials.csv line {trial_line})",
                    finished.steps
                ),
            ));
        }
        if let Some(first) = lines[i][step as usize] {
            return Err(row.error(format!(
                "step {step} of this trial is already at line {first}"
            )));
        }
        lines[i][step as usize] = Some(row.line());
        finished.metrics[step as usize] = metrics;
        Ok(())
    })?;
    for (trial, lines) in trials.iter().zip(&lines) {
        if let Some(missing) = lines.iter().position(Option::is_none) {
            return Err(ReportError::Row {
                path: trials_path.to_owned(),
                line: trial.line,
                problem: format!(
                    "steps.csv has no row for step {missing} of this trial ({}; expected steps 0 … {})",
                    trial.describe(),
                    lines.len() - 1
                ),
            });
        }
    }
    if let Some(line) = first_orphan {
        warnings.push(format!(
            "steps.csv: {orphans} rows belong to no finished trial of trials.csv (first at line {line}) and are left out (an interrupted sweep?)"
        ));
    }
    Ok(())
}

/// Names with trials, in manifest order first, then in order of appearance (with a warning).
fn ordered_names(
    manifest: &Manifest,
    trials: &[Trial],
    warnings: &mut Vec<String>,
) -> (Vec<LockboxInfo>, Vec<String>, Vec<String>) {
    let mut lockboxes: Vec<LockboxInfo> = manifest
        .sweep
        .lockboxes
        .iter()
        .filter(|l| trials.iter().any(|t| t.lockbox == l.name))
        .cloned()
        .collect();
    let mut priors: Vec<String> = manifest
        .sweep
        .priors
        .iter()
        .filter(|p| trials.iter().any(|t| &t.prior == *p))
        .cloned()
        .collect();
    let mut strategies = manifest.sweep.strategies.clone();
    for t in trials {
        if !lockboxes.iter().any(|l| l.name == t.lockbox) {
            warnings.push(format!(
                "lockbox {} has trials but is not in manifest.json",
                t.lockbox
            ));
            lockboxes.push(LockboxInfo {
                name: t.lockbox.clone(),
                family: t.family.clone(),
                joints: t.finished().map(|f| f.joints as usize),
                path: None,
            });
        }
        if !priors.contains(&t.prior) {
            warnings.push(format!(
                "prior {} has trials but is not in manifest.json",
                t.prior
            ));
            priors.push(t.prior.clone());
        }
        if !strategies.contains(&t.strategy) {
            warnings.push(format!(
                "strategy {} has trials but is not in manifest.json",
                t.strategy
            ));
            strategies.push(t.strategy.clone());
        }
    }
    (lockboxes, priors, strategies)
}
