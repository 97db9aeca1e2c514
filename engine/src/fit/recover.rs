//! Model recovery (`lockbox fit --recover FILE`, docs/fitting.md): synthetic subjects simulated
//! from each generating candidate at known `β`, `ε` ([`super::simulate`], the fit's own model),
//! each fitted alone against every candidate; which candidate wins (AIC rank 1) gives the
//! confusion matrix, and the generator's own fit the parameter recovery.
//!
//! Every subject is simulated from its own seed, mixed from the file's seed and the subject's
//! layout, generator, parameter point and index, and fitted on its own, so subjects run in
//! parallel and the output is the same whatever the number of threads.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::Deserialize;

use super::candidates_file::{expand, Entry, OneOrMany};
use super::simulate::simulate;
use lockbox_results::fit_rows::{ConfusionRow, RecoveryRow};

use super::{fit_scopes, reason_field, rows_csv, Candidate, FitError, ParamFit};
use crate::layout::Layout;
use crate::script::ScriptHost;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    layouts: Vec<String>,
    generators: Vec<Entry>,
    #[serde(default)]
    candidates: Option<Vec<Entry>>,
    beta: OneOrMany<f64>,
    epsilon: OneOrMany<f64>,
    subjects: usize,
    steps: usize,
    #[serde(default = "one")]
    trials: usize,
    seed: u64,
}

fn one() -> usize {
    1
}

/// The most subjects a recovery study simulates: each is held in memory until the study ends.
/// The shipped scripts/recovery.toml has 480.
pub const MAX_RECOVERY_SUBJECTS: u64 = 2_000_000;

/// The most fitted actions of a recovery study (subjects × trials × steps × candidates): about
/// 1,000 times the shipped study's 115,200, ten minutes on two cores.
pub const MAX_RECOVERY_WORK: u64 = 100_000_000;

/// A recovery study, read from its TOML file.
pub struct Recovery {
    /// The file, as named in messages and the manifest.
    pub source: String,
    /// The layouts, with their paths as written.
    pub layouts: Vec<(String, Layout)>,
    /// The generating candidates.
    pub generators: Vec<Candidate>,
    /// The candidates fitted to every subject (by default the generators).
    pub candidates: Vec<Candidate>,
    /// The true `β` values (a grid axis, crossed with `epsilons`).
    pub betas: Vec<f64>,
    /// The true `ε` values.
    pub epsilons: Vec<f64>,
    /// Subjects per layout × generator × parameter point.
    pub subjects: usize,
    /// Actions per trial.
    pub steps: usize,
    /// Trials per subject.
    pub trials: usize,
    /// The seed every subject's seed is mixed from.
    pub seed: u64,
}

impl Recovery {
    /// Reads the recovery file at `path`; layouts and script paths are relative to it, and its
    /// scripts run on `host`. Errors name the file (and the table).
    pub fn load(path: &Path, host: &ScriptHost) -> Result<Recovery, FitError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| FitError::new(format!("{source}: cannot read: {e}")))?;
        Recovery::parse(&text, &source, path.parent(), host)
    }

    /// Parses a recovery file's `text` (named `source`; relative paths from `base`; its scripts
    /// on `host`).
    pub fn parse(
        text: &str,
        source: &str,
        base: Option<&Path>,
        host: &ScriptHost,
    ) -> Result<Recovery, FitError> {
        let file: File =
            toml::from_str(text).map_err(|e| FitError::new(format!("{source}: {e}")))?;
        let at = |e: String| FitError::new(format!("{source}: {e}"));
        if file.layouts.is_empty() {
            return Err(at("layouts must name at least one layout".into()));
        }
        if file.subjects == 0 || file.steps == 0 || file.trials == 0 {
            return Err(at("subjects, steps and trials must be at least 1".into()));
        }
        let betas = file.beta.values();
        let epsilons = file.epsilon.values();
        if let Some(b) = betas.iter().find(|b| !(b.is_finite() && **b >= 0.0)) {
            return Err(at(format!("beta = {b}: every true β must be a number ≥ 0")));
        }
        if let Some(e) = epsilons.iter().find(|e| !(**e > 0.0 && **e < 1.0)) {
            return Err(at(format!("epsilon = {e}: every true ε must be in (0, 1)")));
        }
        if betas.is_empty() || epsilons.is_empty() {
            return Err(at("beta and epsilon must not be empty".into()));
        }
        let mut layouts = Vec::new();
        for written in &file.layouts {
            let path: PathBuf = match base {
                Some(b) if Path::new(written).is_relative() => b.join(written),
                _ => PathBuf::from(written),
            };
            let layout = Layout::load(&path).map_err(|e| at(format!("layouts: {e}")))?;
            layouts.push((written.clone(), layout));
        }
        let generators = expand(&file.generators, source, "generators", base, host)?;
        let candidates = match &file.candidates {
            Some(entries) => expand(entries, source, "candidates", base, host)?,
            None => generators.clone(),
        };
        let recovery = Recovery {
            source: source.to_string(),
            layouts,
            generators,
            candidates,
            betas,
            epsilons,
            subjects: file.subjects,
            steps: file.steps,
            trials: file.trials,
            seed: file.seed,
        };
        recovery.check_size()?;
        Ok(recovery)
    }

    /// Refuses a study too large for one run, with its size and the limit, before any work.
    fn check_size(&self) -> Result<(), FitError> {
        let subjects = self.n_subjects() as u64;
        let work = subjects
            .saturating_mul(self.trials as u64)
            .saturating_mul(self.steps as u64)
            .saturating_mul(self.candidates.len() as u64);
        if subjects > MAX_RECOVERY_SUBJECTS || work > MAX_RECOVERY_WORK {
            return Err(FitError::new(format!(
                "{}: the study would simulate {subjects} subjects (layouts × generators' \
                 parameter points × subjects = {}) and fit {work} actions (× {} trials × {} \
                 steps × {} candidates), more than the {MAX_RECOVERY_SUBJECTS} subjects and \
                 {MAX_RECOVERY_WORK} actions one run takes (about 1,000 times the shipped \
                 scripts/recovery.toml, ten minutes on two cores); lower subjects, steps, \
                 trials or the grid",
                self.source,
                self.subjects,
                self.trials,
                self.steps,
                self.candidates.len()
            )));
        }
        Ok(())
    }

    /// A generator's true parameter points `(β, ε)`: only the parameters it has (random none,
    /// expert ε, the scored candidates β × ε).
    pub fn points(&self, generator: &Candidate) -> Vec<(Option<f64>, Option<f64>)> {
        match generator.kind.n_params() {
            0 => vec![(None, None)],
            1 => self.epsilons.iter().map(|&e| (None, Some(e))).collect(),
            _ => self
                .betas
                .iter()
                .flat_map(|&b| self.epsilons.iter().map(move |&e| (Some(b), Some(e))))
                .collect(),
        }
    }

    /// How many subjects the study simulates and fits.
    pub fn n_subjects(&self) -> usize {
        let per_layout = self.generators.iter().fold(0usize, |n, g| {
            n.saturating_add(self.points(g).len().saturating_mul(self.subjects))
        });
        self.layouts.len().saturating_mul(per_layout)
    }
}

/// One synthetic subject's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectOutcome {
    /// The layout's name.
    pub layout: String,
    /// The generating candidate's name.
    pub generator: String,
    /// The subject's index within its layout × generator × point.
    pub subject: usize,
    /// The true `β` (`None` when the generator has none).
    pub true_beta: Option<f64>,
    /// The true `ε`.
    pub true_epsilon: Option<f64>,
    /// The candidate of AIC rank 1.
    pub winner: String,
    /// Its Akaike weight.
    pub winner_akaike_weight: f64,
    /// The generator's own fit on the subject (`None` if it is not among the candidates).
    pub generator_fit: Option<ParamFit>,
}

/// A splitmix64 step: a well-mixed 64-bit value from `x`.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The seed of one subject, from the study's seed and the subject's coordinates.
pub(crate) fn subject_seed(seed: u64, coordinates: [usize; 4]) -> u64 {
    coordinates
        .iter()
        .fold(mix(seed), |h, &c| mix(h ^ c as u64))
}

/// Runs the study: every subject simulated and fitted, in parallel, in a fixed order (layout,
/// generator, point, subject). `progress(done, total)` is called as subjects finish, from any
/// thread.
pub fn run(
    study: &Recovery,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<SubjectOutcome>, FitError> {
    use rayon::prelude::*;
    let mut tasks = Vec::new();
    for (li, _) in study.layouts.iter().enumerate() {
        for (gi, g) in study.generators.iter().enumerate() {
            for (pi, point) in study.points(g).into_iter().enumerate() {
                for s in 0..study.subjects {
                    tasks.push((li, gi, pi, point, s));
                }
            }
        }
    }
    let total = tasks.len();
    let done = AtomicUsize::new(0);
    tasks
        .into_par_iter()
        .map(|(li, gi, pi, (beta, epsilon), s)| {
            let layout = &study.layouts[li].1;
            let generator = &study.generators[gi];
            let seed = subject_seed(study.seed, [li, gi, pi, s]);
            let data = simulate(
                generator,
                layout,
                beta.unwrap_or(0.0),
                epsilon.unwrap_or(0.5),
                1,
                study.trials,
                study.steps,
                seed,
            )?;
            let fitted = fit_scopes(&study.candidates, layout, &data, false, false)?;
            // Tied winners are taken in the ranking's order: fewer parameters, then the name.
            let rows: Vec<&super::FitRow> = fitted.rows.iter().collect();
            let best = super::ranked(&rows)[0];
            let own = fitted
                .rows
                .iter()
                .find(|r| r.candidate.name == generator.name)
                .map(|r| r.fit.clone());
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(n, total);
            Ok(SubjectOutcome {
                layout: layout.name().to_string(),
                generator: generator.name.clone(),
                subject: s,
                true_beta: beta,
                true_epsilon: epsilon,
                winner: best.candidate.name.clone(),
                winner_akaike_weight: best.akaike_weight,
                generator_fit: own,
            })
        })
        .collect()
}

/// `recovery.csv`: one row per subject; `fitted_*` are the generator's own fit, empty where it
/// has no such parameter.
pub fn recovery_csv(outcomes: &[SubjectOutcome]) -> String {
    rows_csv(outcomes.iter().map(|o| {
        let f = o.generator_fit.as_ref();
        RecoveryRow {
            layout: o.layout.clone(),
            generator: o.generator.clone(),
            subject: o.subject.to_string(),
            true_beta: o.true_beta,
            true_epsilon: o.true_epsilon,
            winner: o.winner.clone(),
            winner_akaike_weight: o.winner_akaike_weight,
            fitted_beta: f.and_then(|f| f.beta),
            se_beta: f.and_then(|f| f.se_beta),
            fitted_epsilon: f.and_then(|f| f.epsilon),
            se_epsilon: f.and_then(|f| f.se_epsilon),
            degenerate: f.and_then(|f| reason_field(&f.degenerate)),
        }
    }))
}

/// One cell of the confusion matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The layout's name.
    pub layout: String,
    /// The generating candidate.
    pub generator: String,
    /// The candidate assigned (AIC rank 1).
    pub assigned: String,
    /// Subjects of `generator` on `layout` assigned to it.
    pub count: usize,
    /// `count` over the subjects of `generator` on `layout` (all its parameter points).
    pub fraction: f64,
}

/// The confusion matrix: every layout × generator × candidate, zeros included.
pub fn confusion(study: &Recovery, outcomes: &[SubjectOutcome]) -> Vec<Cell> {
    let mut cells = Vec::new();
    for (_, layout) in &study.layouts {
        for g in &study.generators {
            let mine: Vec<&SubjectOutcome> = outcomes
                .iter()
                .filter(|o| o.layout == layout.name() && o.generator == g.name)
                .collect();
            for c in &study.candidates {
                let count = mine.iter().filter(|o| o.winner == c.name).count();
                cells.push(Cell {
                    layout: layout.name().to_string(),
                    generator: g.name.clone(),
                    assigned: c.name.clone(),
                    count,
                    fraction: if mine.is_empty() {
                        0.0
                    } else {
                        count as f64 / mine.len() as f64
                    },
                });
            }
        }
    }
    cells
}

/// `confusion.csv`.
pub fn confusion_csv(cells: &[Cell]) -> String {
    rows_csv(cells.iter().map(|c| ConfusionRow {
        layout: c.layout.clone(),
        generator: c.generator.clone(),
        assigned: c.assigned.clone(),
        count: c.count,
        fraction: c.fraction,
    }))
}

/// Per layout: subjects assigned to their own generator, and all subjects.
pub fn correct_per_layout(
    study: &Recovery,
    outcomes: &[SubjectOutcome],
) -> Vec<(String, usize, usize)> {
    study
        .layouts
        .iter()
        .map(|(_, layout)| {
            let mine: Vec<&SubjectOutcome> = outcomes
                .iter()
                .filter(|o| o.layout == layout.name())
                .collect();
            let right = mine.iter().filter(|o| o.winner == o.generator).count();
            (layout.name().to_string(), right, mine.len())
        })
        .collect()
}
