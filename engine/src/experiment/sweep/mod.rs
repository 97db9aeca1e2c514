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

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use sha2::{Digest, Sha256};
use std::ops::Range;
use thiserror::Error;
use toml::Spanned;

use crate::belief::hypothesis::parents_size;
use crate::belief::BetaPrior;
use crate::bridge::RobotGrants;
use crate::layout::Layout;
use crate::resolve::{self, ResolveError};
use crate::script::{is_script_path as is_script, ParamValue, Params, ScriptLimits};
use crate::sim::DetectionMode;
use crate::strategy::Role;
use crate::toml_position::{Locator, Positioned};

use super::remote::SweepRobot;
use super::spec::{with_parents, BeliefSpec, LockboxSpec, ModelSpec, Named, PolicySpec, TrialSpec};
pub use super::sweep_models::SweepModel;
use super::trial::TrialSeeds;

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
pub const MAX_STEPS: usize = 1_000_000;

/// Most bytes of `steps.csv` one run (a whole sweep, or one shard) may produce: a run keeps the
/// rows in memory to write them in canonical order at the end.
pub const MAX_RESULTS_BYTES: u64 = 4 << 30;

/// Bytes one `steps.csv` row takes, about (131 on the reference sweep), for size estimates.
const BYTES_PER_STEP_ROW: u64 = 160;

/// Where the sweep file's keys are documented, for "missing key" messages.
const SWEEP_DOCS: &str = "scripts/README.md";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    lockboxes: Spanned<Vec<Spanned<String>>>,
    priors: Spanned<Vec<Spanned<toml::Value>>>,
    strategies: Spanned<Vec<Spanned<toml::Value>>>,
    trials: Spanned<i64>,
    #[serde(default = "default_steps")]
    steps: Spanned<i64>,
    #[serde(default)]
    seed: u64,
    #[serde(default = "default_alpha")]
    alpha: Spanned<f64>,
    parents: Option<Spanned<Vec<Spanned<i64>>>>,
    max_operations: Option<Spanned<i64>>,
    max_seconds: Option<Spanned<f64>>,
    detection: Option<Spanned<String>>,
    threshold: Option<Spanned<f64>>,
    robot: Option<Spanned<String>>,
    robot_timeout: Option<Spanned<f64>>,
    models: Option<Spanned<Vec<Spanned<toml::Value>>>>,
}

fn default_steps() -> Spanned<i64> {
    Spanned::new(0..0, 30)
}

fn default_alpha() -> Spanned<f64> {
    Spanned::new(0..0, 0.1)
}

/// One lockbox of a sweep, loaded.
#[derive(Clone, Debug)]
pub struct SweepLockbox {
    /// The path as the sweep file wrote it (or as the glob matched it).
    pub path: String,
    /// The loaded layout.
    pub layout: Layout,
}

/// A strategy or prior entry of a sweep file, grids expanded: what to resolve, with which
/// parameters, before they are made canonical.
#[derive(Clone, Debug, PartialEq)]
struct SweepEntry {
    /// The spec resolved against the sweep file: a built-in name or a script path.
    spec: String,
    /// The parameters it is given (none for a built-in).
    params: Params,
}

/// How a sweep makes an entry's parameters canonical, with the entry's role.
type Canonical<'a> = dyn Fn(&SweepEntry) -> Result<(Params, Role), ResolveError> + 'a;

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

    /// Validates a sweep given as text whose `robot`, if any, must be one of `robots`.
    pub fn parse_allowing(
        text: &str,
        path: &Path,
        robots: &RobotGrants,
    ) -> Result<Sweep, SweepError> {
        let file = path.display().to_string();
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let loc: Locator<SweepError> = Locator::new(text, &file, SWEEP_DOCS);
        let line_of = |offset: usize| loc.line_of(offset);
        let invalid = |span: std::ops::Range<usize>, message: String| loc.error(span, message);
        let raw: RawSweep = toml::from_str(text).map_err(|e| loc.toml_error(&e))?;

        let name = raw.name.get_ref().trim().to_string();
        if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
            return Err(invalid(
                raw.name.span(),
                format!(
                    "key `name`: {name:?} must be a plain folder name (results go to out/<name>/)"
                ),
            ));
        }
        let positive = |value: &Spanned<i64>, key: &str| -> Result<usize, SweepError> {
            let v = *value.get_ref();
            if v < 1 {
                return Err(invalid(
                    value.span(),
                    format!("key `{key}`: must be a whole number ≥ 1, got {v}"),
                ));
            }
            Ok(v as usize)
        };
        let trials = positive(&raw.trials, "trials")?;
        let mut limits = ScriptLimits::default();
        if let Some(ops) = &raw.max_operations {
            limits.max_operations = positive(ops, "max_operations")? as u64;
        }
        if let Some(seconds) = &raw.max_seconds {
            limits.max_seconds = ScriptLimits::check_seconds(*seconds.get_ref())
                .map_err(|e| invalid(seconds.span(), format!("key `max_seconds`: {e}")))?;
        }
        let steps = positive(&raw.steps, "steps")?;
        if steps > MAX_STEPS {
            return Err(invalid(
                raw.steps.span(),
                format!(
                    "key `steps`: {steps} actions per trial is more than the {MAX_STEPS} a trial \
                     may take (its rows are kept in memory until it ends); use fewer steps"
                ),
            ));
        }
        let alpha = *raw.alpha.get_ref();
        let beta = BetaPrior::symmetric(alpha)
            .map_err(|e| invalid(raw.alpha.span(), format!("key `alpha`: {e}")))?;
        let detection = match (&raw.detection, &raw.threshold) {
            (None, None) => DetectionMode::default(),
            (mode, threshold) => {
                let span = mode
                    .as_ref()
                    .map(|m| m.span())
                    .or(threshold.as_ref().map(|t| t.span()))
                    .unwrap_or(0..0);
                let mode = mode.as_ref().map_or("force", |m| m.get_ref().as_str());
                DetectionMode::parse(mode, threshold.as_ref().map(|t| *t.get_ref()))
                    .map_err(|e| invalid(span, format!("keys `detection`/`threshold`: {e}")))?
            }
        };

        let mut hasher = Sha256::new();
        hasher.update(text.as_bytes());
        let mut lockboxes: Vec<SweepLockbox> = Vec::new();
        if raw.lockboxes.get_ref().is_empty() {
            return Err(invalid(
                raw.lockboxes.span(),
                "key `lockboxes`: name at least one layout file or glob".into(),
            ));
        }
        for entry in raw.lockboxes.get_ref() {
            let pattern = base.join(entry.get_ref());
            let pattern_text = pattern.to_string_lossy().to_string();
            let mut matched: Vec<PathBuf> = glob::glob(&pattern_text)
                .map_err(|e| {
                    invalid(
                        entry.span(),
                        format!(
                            "key `lockboxes`: {:?} is not a valid glob: {e}",
                            entry.get_ref()
                        ),
                    )
                })?
                .filter_map(Result::ok)
                .collect();
            matched.sort();
            if matched.is_empty() {
                return Err(invalid(entry.span(), format!("key `lockboxes`: {:?} matches no file (paths are relative to the sweep file, here {})", entry.get_ref(), pattern_text)));
            }
            for found in matched {
                let shown = shown_path(&found);
                if lockboxes.iter().any(|l| l.path == shown) {
                    continue;
                }
                let layout = Layout::load(&found).map_err(|error| SweepError::Layout {
                    file: file.clone(),
                    line: line_of(entry.span().start),
                    error,
                })?;
                if let Some(other) = lockboxes.iter().find(|l| l.layout.name() == layout.name()) {
                    return Err(invalid(entry.span(), format!("key `lockboxes`: {} and {} both have the name {:?}; layout names must be unique in a sweep", other.path, shown, layout.name())));
                }
                hasher.update(std::fs::read(&found).unwrap_or_default());
                lockboxes.push(SweepLockbox {
                    path: shown,
                    layout,
                });
            }
        }
        let robot = match &raw.robot {
            None => {
                if let Some(t) = &raw.robot_timeout {
                    let message =
                        "key `robot_timeout`: there is no `robot`; give one, or drop the timeout";
                    return Err(invalid(t.span(), message.into()));
                }
                None
            }
            Some(address) => {
                let timeout = raw.robot_timeout.as_ref().map(|t| (*t.get_ref(), t.span()));
                let robot = SweepRobot::check(address.get_ref(), timeout, &lockboxes).map_err(
                    |(span, message)| invalid(span.unwrap_or_else(|| address.span()), message),
                )?;
                robot
                    .check_granted(&lockboxes, robots)
                    .map_err(|message| invalid(address.span(), message))?;
                Some(robot)
            }
        };
        // Each entry with its parameters canonical (the values the script runs with), so that
        // `c = 2` and `c = 2.0` are one policy, one label and one set of seeds.
        let entries = |list: &Spanned<Vec<Spanned<toml::Value>>>,
                       key: &str,
                       canonical: &Canonical|
         -> Result<Vec<(Named, Role)>, SweepError> {
            if list.get_ref().is_empty() {
                return Err(invalid(
                    list.span(),
                    format!("key `{key}`: name at least one"),
                ));
            }
            let mut out: Vec<(Named, Role)> = Vec::new();
            for entry in list.get_ref() {
                let expanded = entry_policies(entry.get_ref(), &base)
                    .map_err(|message| invalid(entry.span(), format!("key `{key}`: {message}")))?;
                for policy in expanded {
                    if is_script(&policy.spec) && !Path::new(&policy.spec).is_file() {
                        return Err(invalid(entry.span(), format!("key `{key}`: script {:?} not found (paths are relative to the sweep file)", policy.spec)));
                    }
                    let (params, role) = canonical(&policy)
                        .map_err(|e| invalid(entry.span(), format!("key `{key}`: {e}")))?;
                    let named = Named {
                        spec: policy.spec,
                        params,
                    };
                    if out.iter().any(|(o, _)| o.label() == named.label()) {
                        return Err(invalid(entry.span(), format!("key `{key}`: {:?} appears twice (or two scripts share the name; results tell policies apart by name)", named.label())));
                    }
                    out.push((named, role));
                }
            }
            Ok(out)
        };
        let priors = entries(&raw.priors, "priors", &|p| {
            let params = resolve::canonical_prior_params(&p.spec, &p.params, &limits)?;
            Ok((params, Role::Strategy))
        })?;
        let strategies = entries(&raw.strategies, "strategies", &|s| {
            let (role, params) = resolve::canonical_policy(&s.spec, &s.params, &limits)?;
            Ok((params, role))
        })?;
        let (models, model_axis) = match &raw.models {
            None => (vec![SweepModel::exact()], false),
            Some(list) => (
                super::sweep_models::parse_models(list.get_ref(), list.span())
                    .map_err(|(span, message)| invalid(span, message))?,
                true,
            ),
        };
        let parents = parents_axis(raw.parents.as_ref(), &invalid)?;
        let priors: Vec<SweepPrior> = priors
            .into_iter()
            .flat_map(|(prior, _)| {
                parents.iter().map(move |&parents| SweepPrior {
                    prior: prior.clone(),
                    parents,
                })
            })
            .collect();
        let strategies: Vec<PolicySpec> = strategies
            .into_iter()
            .map(|(named, role)| PolicySpec {
                spec: named.spec,
                params: named.params,
                role,
            })
            .collect();
        let mut hashed: Vec<PathBuf> = Vec::new();
        let specs = priors.iter().map(|p| &p.prior.spec);
        for spec in specs
            .chain(strategies.iter().map(|s| &s.spec))
            .filter(|spec| is_script(spec))
        {
            for file in
                crate::script::engine::script_files(Path::new(spec), &limits).unwrap_or_default()
            {
                if !hashed.contains(&file) {
                    hasher.update(std::fs::read(&file).unwrap_or_default());
                    hashed.push(file);
                }
            }
        }
        let combinations = lockboxes.len() * priors.len() * models.len() * strategies.len();
        if combinations.checked_mul(trials).is_none() {
            return Err(invalid(
                raw.trials.span(),
                format!(
                    "key `trials`: {trials} trials for each of {combinations} lockbox × prior × \
                     model × strategy combinations is more trials than can be counted; use fewer"
                ),
            ));
        }
        let hash = hasher
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        Ok(Sweep {
            name,
            description: raw.description.trim().to_string(),
            lockboxes,
            priors,
            strategies,
            models,
            model_axis,
            trials,
            steps,
            seed: raw.seed,
            alpha,
            beta,
            detection,
            limits,
            robot,
            hash,
        })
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
    pub fn model_labels(&self) -> Vec<String> {
        if self.model_axis {
            self.models.iter().map(|m| m.label.clone()).collect()
        } else {
            Vec::new()
        }
    }

    /// About how many bytes of `steps.csv` `trials` of this sweep's trials write.
    pub fn estimated_steps_bytes(&self, trials: usize) -> u64 {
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
    pub const SEED_DERIVATION: &'static str = TrialSpec::SEED_DERIVATION;
}

/// The values of the `parents` key: each 1 ≤ K ≤ 3, listed once; `[1]` when absent.
fn parents_axis(
    raw: Option<&Spanned<Vec<Spanned<i64>>>>,
    invalid: &impl Fn(Range<usize>, String) -> SweepError,
) -> Result<Vec<usize>, SweepError> {
    let Some(raw) = raw else {
        return Ok(vec![1]);
    };
    if raw.get_ref().is_empty() {
        return Err(invalid(
            raw.span(),
            "key `parents`: list at least one value, e.g. parents = [1, 2]".into(),
        ));
    }
    let mut values = Vec::new();
    for value in raw.get_ref() {
        let k = *value.get_ref();
        if let Err(e) = parents_size(k) {
            return Err(invalid(value.span(), format!("key `parents`: {e}")));
        }
        if values.contains(&(k as usize)) {
            return Err(invalid(
                value.span(),
                format!("key `parents`: {k} is listed twice; list each value once"),
            ));
        }
        values.push(k as usize);
    }
    Ok(values)
}

/// The policies of one `strategies` or `priors` entry: a name or script path (one), or a table
/// `{ script = "…", params = { … } }` / `{ name = "…" }`, whose list-valued parameters are the
/// axes of a grid (one policy per combination, names in order, values as listed). `base` is the
/// sweep file's folder.
fn entry_policies(entry: &toml::Value, base: &Path) -> Result<Vec<SweepEntry>, String> {
    let resolved = |spec: &str| {
        if is_script(spec) {
            base.join(spec).to_string_lossy().to_string()
        } else {
            spec.to_string()
        }
    };
    let table = match entry {
        toml::Value::String(spec) => {
            return Ok(vec![SweepEntry {
                spec: resolved(spec.trim()),
                params: Params::new(),
            }])
        }
        toml::Value::Table(table) => table,
        other => {
            return Err(format!(
                "{other} is not a name, a script path or a table such as {{ script = \"../strategies/mine.rhai\", params = {{ c = [0.1, 0.5] }} }}"
            ))
        }
    };
    if let Some(key) = table
        .keys()
        .find(|k| !["script", "name", "params"].contains(&k.as_str()))
    {
        return Err(format!(
            "unknown key {key:?} in an entry; an entry table has `script` (a path) or `name` (a built-in), and `params`"
        ));
    }
    let text = |key: &str| match table.get(key) {
        None => Ok(None),
        Some(toml::Value::String(s)) => Ok(Some(s.trim().to_string())),
        Some(other) => Err(format!("`{key}` must be a string, not {other}")),
    };
    let spec = match (text("script")?, text("name")?) {
        (Some(script), None) if is_script(&script) => resolved(&script),
        (Some(script), None) => {
            return Err(format!(
                "script = {script:?} is not a script path (a .rhai file); for a built-in write name = {script:?}"
            ))
        }
        (None, Some(name)) if !is_script(&name) => name,
        (None, Some(name)) => {
            return Err(format!("name = {name:?} is a path; write script = {name:?}"))
        }
        _ => return Err("an entry table names exactly one of `script` (a path) and `name` (a built-in)".into()),
    };
    let axes = match table.get("params") {
        None => BTreeMap::new(),
        Some(toml::Value::Table(params)) => params
            .iter()
            .map(|(name, value)| Ok((name.clone(), axis(name, value)?)))
            .collect::<Result<BTreeMap<String, Vec<ParamValue>>, String>>()?,
        Some(other) => {
            return Err(format!(
                "`params` must be a table such as {{ c = 0.5 }}, not {other}"
            ))
        }
    };
    Ok(grid(&axes)
        .into_iter()
        .map(|params| SweepEntry {
            spec: spec.clone(),
            params,
        })
        .collect())
}

/// The values of one parameter: a list (a grid axis) or one value.
fn axis(name: &str, value: &toml::Value) -> Result<Vec<ParamValue>, String> {
    let one = |v: &toml::Value| -> Result<ParamValue, String> {
        match v {
            toml::Value::Integer(i) => Ok(ParamValue::Int(*i)),
            toml::Value::Float(x) if x.is_finite() => Ok(ParamValue::Float(*x)),
            toml::Value::Boolean(b) => Ok(ParamValue::Bool(*b)),
            toml::Value::String(s) => Ok(ParamValue::Str(s.clone())),
            other => Err(format!(
                "parameter {name:?}: {other} is not a number, a boolean or a string (nor a list of them)"
            )),
        }
    };
    match value {
        toml::Value::Array(values) if values.is_empty() => Err(format!(
            "parameter {name:?}: an empty list gives no policy; list at least one value"
        )),
        toml::Value::Array(values) => values.iter().map(one).collect(),
        single => Ok(vec![one(single)?]),
    }
}

/// Every combination of one value per axis, in name order, the last name varying fastest.
fn grid(axes: &BTreeMap<String, Vec<ParamValue>>) -> Vec<Params> {
    axes.iter()
        .fold(vec![Params::new()], |combos, (name, values)| {
            combos
                .iter()
                .flat_map(|combo| {
                    values.iter().map(move |value| {
                        let mut next = combo.clone();
                        next.insert(name.clone(), value.clone());
                        next
                    })
                })
                .collect()
        })
}

/// A layout path as results show it: the sweep file's folder joined to the path the file
/// wrote, with `.` and `..` folded lexically (`scripts/../lockboxes/robot.toml` →
/// `lockboxes/robot.toml`), as long as the folded path names the same file (a symbolic link
/// on the way can make them differ; then the path stays as joined).
fn shown_path(found: &Path) -> String {
    let folded = lockbox_results::paths::normalise_path(found);
    let same = match (folded.canonicalize(), found.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let path = if same { folded.as_path() } else { found };
    path.to_string_lossy().to_string()
}
