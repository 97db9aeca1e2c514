//! Sweep files (TOML): which lockboxes, priors and strategies to cross, how many trials of how
//! many steps, with which seed. Paths inside a sweep file are relative to the file itself.
//!
//! ```toml
//! name = "quick"
//! description = "A few seconds: two layouts, two priors, three strategies."
//! lockboxes = ["../lockboxes/serial-4.toml", "../lockboxes/robot.toml"]   # paths or globs
//! priors = ["uniform", "adversarial"]             # built-in names or prior scripts
//! strategies = [
//!   "random", "maxce", "../strategies/infogain.rhai",
//!   { script = "../strategies/ucb.rhai", params = { c = [0.1, 0.5, 1.0] } },  # a grid: 3 policies
//! ]
//! trials = 3        # per lockbox × prior × strategy
//! steps = 30        # actions per trial
//! seed = 1          # the sweep seed; every trial's seeds derive from it
//! alpha = 0.1       # α = β of the cells' Beta prior (default 0.1)
//! parents = [1, 2]  # largest parent set of the belief; a list is an axis, like priors (default 1)
//! max_operations = 50_000_000   # per script call (default: ScriptLimits' default)
//! max_seconds = 10              # wall-clock seconds per script call (default 10)
//! detection = "force"           # how the simulated robot perceives a lock: force or tracking
//! threshold = 0.5               # its threshold (default 0.5 for force, 0.1 for tracking)
//! robot = "tcp://127.0.0.1:5555" # run on a robot over the protocol, trials one after another
//! robot_timeout = 60             # seconds to wait for each reply of the robot (default 60)
//! models = ["exact", "study", "exact+likelihood=pseudo"]   # belief models: an axis (optional)
//! ```

mod entries;
mod load;
mod models;
mod plan;
mod raw;

use std::path::Path;

use thiserror::Error;

use crate::belief::BetaPrior;
use crate::bridge::RobotGrants;
use crate::layout::Layout;
use crate::script::ScriptLimits;
use crate::sim::DetectionMode;
use crate::toml_position::{Locator, Positioned};

use super::remote::SweepRobot;
use super::spec::{with_parents, BeliefSpec, LockboxSpec, ModelSpec, Named, PolicySpec, TrialSpec};
use super::trial::TrialSeeds;
pub(crate) use models::SweepModel;

/// Why a sweep file was refused.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The file could not be read.
    #[error("{path}: cannot read the sweep file: {cause}")]
    Read {
        /// The file.
        path: String,
        /// The operating system's reason.
        cause: std::io::Error,
    },
    /// The file is not a valid sweep.
    #[error("{file}:{line}: {message}")]
    Invalid {
        /// The sweep file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// A lockbox of the sweep is not a valid layout.
    // The layout's error is part of the message, not a `source`: error chains would print it
    // a second time.
    #[error("{file}:{line}: in key `lockboxes`: {error}")]
    Layout {
        /// The sweep file.
        file: String,
        /// 1-based line.
        line: usize,
        /// The layout's own error.
        error: crate::layout::LayoutError,
    },
}

impl From<Positioned> for SweepError {
    fn from(p: Positioned) -> SweepError {
        SweepError::Invalid {
            file: p.file,
            line: p.line,
            message: p.message,
        }
    }
}

/// Most actions one trial may be given: a trial's rows are held in memory until it ends.
pub(crate) const MAX_STEPS: usize = 1_000_000;

/// Most bytes of `steps.csv` one run (a whole sweep, or one shard) may produce: a run keeps the
/// rows in memory to write them in canonical order at the end.
pub(crate) const MAX_RESULTS_BYTES: u64 = 4 << 30;

/// Bytes one `steps.csv` row takes, about (131 on the reference sweep), for size estimates.
const BYTES_PER_STEP_ROW: u64 = 160;

/// Where the sweep file's keys are documented, for "missing key" messages.
const SWEEP_DOCS: &str = "scripts/README.md";

/// One lockbox of a sweep, loaded.
#[derive(Clone, Debug)]
pub struct SweepLockbox {
    /// The path as the sweep file wrote it (or as the glob matched it).
    pub path: String,
    /// The loaded layout.
    pub layout: Layout,
}

/// A prior of a sweep with the parent-set size its belief considers: one entry of the
/// `priors` key for one value of `parents`.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPrior {
    /// The prior, its parameters canonical.
    pub prior: Named,
    /// The largest parent set of the belief.
    pub parents: usize,
}

impl SweepPrior {
    /// Its label in results: `uniform`, `uniform (parents=2)`.
    pub fn label(&self) -> String {
        with_parents(self.prior.label(), self.parents)
    }
}

/// A validated sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep's name: results go to `out/<name>/`.
    pub name: String,
    /// What the sweep is for (shown in reports).
    pub description: String,
    /// The lockboxes, in file order (globs expanded in sorted order, duplicates dropped).
    pub lockboxes: Vec<SweepLockbox>,
    /// The priors, resolved against the sweep file (names stay names), grids expanded, each
    /// once per value of `parents` (labelled `uniform (parents=2)` when that is not 1).
    pub priors: Vec<SweepPrior>,
    /// The strategies (bounds among them, each with its role), resolved against the sweep
    /// file, grids expanded, parameters canonical.
    pub strategies: Vec<PolicySpec>,
    /// The belief models (`models`; `exact` alone when the file has no such key).
    pub models: Vec<SweepModel>,
    /// Whether the file lists `models`: then results carry a `model` column.
    pub model_axis: bool,
    /// Trials per lockbox × prior × strategy.
    pub trials: usize,
    /// Actions per trial.
    pub steps: usize,
    /// The sweep seed.
    pub seed: u64,
    /// α = β of the cells' Beta prior.
    pub alpha: f64,
    /// The cells' Beta prior, Beta(α, α).
    pub beta: BetaPrior,
    /// How the simulated robot perceives a lock.
    pub detection: DetectionMode,
    /// Limits of every strategy and prior script of the sweep.
    pub limits: ScriptLimits,
    /// The robot the trials run on, one after another, instead of the simulator.
    pub robot: Option<SweepRobot>,
    /// SHA-256 over the definition and the contents of every file it uses.
    pub hash: String,
}

/// One trial of a sweep, by coordinates.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TrialPlan {
    /// Position in the sweep's canonical order.
    pub ordinal: usize,
    /// Index into [`Sweep::lockboxes`].
    pub lockbox: usize,
    /// Index into [`Sweep::priors`].
    pub prior: usize,
    /// Index into [`Sweep::models`].
    pub model: usize,
    /// Index into [`Sweep::strategies`].
    pub strategy: usize,
    /// Trial index within the combination.
    pub trial: usize,
}

impl Sweep {
    /// Reads and validates a sweep file, loading every lockbox it names; a `robot` key is
    /// refused (no robot is granted: see [`Sweep::load_allowing`]).
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        Sweep::load_allowing(path, &RobotGrants::none())
    }

    /// Reads and validates a sweep file whose `robot`, if it has one, must be one of `robots`
    /// (the command line's `--allow-robot`): a file never starts a program or opens a
    /// connection on its own.
    pub fn load_allowing(path: &Path, robots: &RobotGrants) -> Result<Sweep, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|cause| SweepError::Read {
            path: path.display().to_string(),
            cause,
        })?;
        Sweep::parse_allowing(&text, path, robots)
    }

    /// Validates a sweep given as text, without a robot; `path` names it in errors and anchors
    /// relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Sweep, SweepError> {
        Sweep::parse_allowing(text, path, &RobotGrants::none())
    }

    /// Validates a sweep given as text whose `robot`, if any, must be one of `robots`: the raw
    /// file ([`raw`]), then its validated plan ([`plan`]: every key checked, grids expanded),
    /// then the loaded sweep ([`load`]: layouts, robot, scripts and their parameters, hash).
    pub(crate) fn parse_allowing(
        text: &str,
        path: &Path,
        robots: &RobotGrants,
    ) -> Result<Sweep, SweepError> {
        let file = path.display().to_string();
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let loc: Locator<SweepError> = Locator::new(text, &file, SWEEP_DOCS);
        let raw = raw::read(text, &loc)?;
        let plan = plan::validate(raw, &base, &loc)?;
        load::load(plan, (text, &file, &base), robots, &loc)
    }

    /// Number of trials of the whole sweep.
    pub fn total_trials(&self) -> usize {
        self.lockboxes.len()
            * self.priors.len()
            * self.models.len()
            * self.strategies.len()
            * self.trials
    }

    /// The `model` column of a trial's rows: its model's label, or `None` without a model axis.
    pub fn model_label(&self, plan: &TrialPlan) -> Option<&str> {
        self.model_axis
            .then(|| self.models[plan.model].label.as_str())
    }

    /// The models' labels for the manifest: empty without a model axis.
    pub(crate) fn model_labels(&self) -> Vec<String> {
        if self.model_axis {
            self.models.iter().map(|m| m.label.clone()).collect()
        } else {
            Vec::new()
        }
    }

    /// About how many bytes of `steps.csv` `trials` of this sweep's trials write.
    pub(crate) fn estimated_steps_bytes(&self, trials: usize) -> u64 {
        (trials as u64)
            .saturating_mul(self.steps as u64 + 1)
            .saturating_mul(BYTES_PER_STEP_ROW)
    }

    /// Every trial in canonical order: lockbox, then prior, then model, then strategy, then
    /// trial index. Lazily: a sweep's size is checked before its trials are listed.
    pub fn plan(&self) -> impl Iterator<Item = TrialPlan> + '_ {
        let (priors, models) = (self.priors.len(), self.models.len());
        let (strategies, trials) = (self.strategies.len(), self.trials);
        (0..self.total_trials()).map(move |ordinal| TrialPlan {
            ordinal,
            lockbox: ordinal / (priors * models * strategies * trials),
            prior: ordinal / (models * strategies * trials) % priors,
            model: ordinal / (strategies * trials) % models,
            strategy: ordinal / trials % strategies,
            trial: ordinal % trials,
        })
    }

    /// The trial at `plan`, as one value: what it computes, its labels and its seeds
    /// ([`TrialSpec::derive_seeds`]).
    pub fn spec(&self, plan: &TrialPlan) -> TrialSpec {
        let lockbox = &self.lockboxes[plan.lockbox];
        let prior = &self.priors[plan.prior];
        let model = &self.models[plan.model];
        let mut spec = TrialSpec {
            lockbox: LockboxSpec::of_layout(&lockbox.layout, Some(&lockbox.path)),
            belief: BeliefSpec {
                model: ModelSpec::labelled(&model.model, self.model_label(plan).map(String::from)),
                alpha: self.alpha,
                beta: None,
                parents: prior.parents,
                prior: prior.prior.clone(),
            },
            policy: self.strategies[plan.strategy].clone(),
            steps: self.steps,
            seeds: TrialSeeds {
                sim: 0,
                strategy: 0,
            },
            trial: plan.trial,
            detection: self.detection.into(),
            limits: self.limits.into(),
        };
        spec.derive_seeds(self.seed);
        spec
    }

    /// The seeds of a trial ([`TrialSpec::derive_seeds`]).
    pub fn seeds(&self, plan: &TrialPlan) -> TrialSeeds {
        self.spec(plan).seeds
    }

    /// How seeds are derived, in words for the manifest (prior and strategy are their labels; a
    /// prior's label is taken without its `(parents=K)` suffix, docs/model.md §6).
    pub(crate) const SEED_DERIVATION: &'static str = TrialSpec::SEED_DERIVATION;
}
