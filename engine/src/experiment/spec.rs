//! A trial as one value: [`TrialSpec`] holds everything that decides what a trial computes —
//! the lockbox, the belief (model, Beta prior, parents, prior and its parameters), the policy
//! and its parameters, the steps, the seeds, the simulated robot's lock detection and the script
//! limits. `lockbox run` (in process or on a robot), sweeps, robot sweeps, replays and driver
//! scripts all fill this one value and hand it to [`run`]; recordings store it, so that a
//! replay rebuilds the trial the live run computed.
//!
//! Labels, keys and seeds are derived here, from canonical values: a script parameter is taken
//! as the value the script runs with ([`canonical`]), so `c = 2` given to a script whose default
//! is `0.5` is the float `2.0` — one label, `ucb(c=2.0)`, and one set of seeds, whichever way it
//! was written.

use serde::{Deserialize, Serialize};

use crate::belief::{Belief, BeliefModel, BetaPrior, Prior};
use crate::layout::Layout;
use crate::recording::TrialInfo;
use crate::resolve::{self, display_name, ResolveError};
use crate::rng::{derive_seed, rng_from_seed};
use crate::robot::TrialRobot;
use crate::script::params::label;
use crate::script::{Params, ScriptHost, ScriptLimits};
use crate::sim::{DetectionMode, SimRobot};
use crate::strategy::{Role, Strategy};
use crate::truth::Truth;

use super::results::TrialKey;
use super::trial::{drive, Shown, TrialError, TrialRecord, TrialSeeds, TrialSetup};

/// Actions of a trial when none is asked for.
pub const DEFAULT_STEPS: usize = 30;

/// The prior of a trial when none is asked for.
pub const DEFAULT_PRIOR: &str = "uniform";

/// Everything that decides what one trial computes. It (de)serialises with serde: recordings
/// store it and a replay reads it back.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    /// The box: its names in results, the layout it comes from and its goals.
    pub lockbox: LockboxSpec,
    /// The belief the trial keeps.
    pub belief: BeliefSpec,
    /// What decides: a native strategy or bound, or a script.
    pub policy: PolicySpec,
    /// Number of actions `T`.
    pub steps: usize,
    /// The robot's and the policy's seeds.
    pub seeds: TrialSeeds,
    /// The trial's index in its sweep (0 for a single run).
    pub trial: usize,
    /// How the simulated robot perceives a lock (a robot over the protocol perceives its own way).
    pub detection: DetectionSpec,
    /// The limits of every script call of the trial.
    pub limits: LimitsSpec,
}

/// The box of a trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LockboxSpec {
    /// Its name in results (the layout's, or the robot's without a layout).
    pub name: String,
    /// Its family in results.
    pub family: String,
    /// The layout file, when there is one (its truth measures the truth metrics).
    pub path: Option<String>,
    /// The goal joints: the box counts as solved when each has been open.
    pub goals: Vec<usize>,
}

impl LockboxSpec {
    /// The box of `layout`, loaded from `path` (when it was loaded from a file).
    pub fn of_layout(layout: &Layout, path: Option<&str>) -> LockboxSpec {
        LockboxSpec {
            name: layout.name().to_string(),
            family: layout.family().to_string(),
            path: path.map(str::to_string),
            goals: layout.goals().to_vec(),
        }
    }
}

/// A prior or a policy by name: a built-in name or a script path, with its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Named {
    /// A built-in name or a script path.
    pub spec: String,
    /// The script's parameters (none for a built-in), canonical once [`canonical`] has run.
    #[serde(default)]
    pub params: Params,
}

impl Named {
    /// `spec` without parameters.
    pub fn plain(spec: &str) -> Named {
        Named {
            spec: spec.to_string(),
            params: Params::new(),
        }
    }

    /// Its label in results, seeds and reports: the name or the script's file stem, with the
    /// parameters, `ucb(c=0.1)`.
    pub fn label(&self) -> String {
        label(&display_name(&self.spec), &self.params)
    }
}

/// The belief of a trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeliefSpec {
    /// The belief model.
    pub model: ModelSpec,
    /// α of the cells' Beta prior as the run sets it (a model that sets its own α, as `study`
    /// does, overrides it).
    pub alpha: f64,
    /// β of the cells' Beta prior; `None`: β = α (the symmetric prior of docs/model.md §2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// The largest parent set: 1 (one locker or none), 2 or 3.
    pub parents: usize,
    /// The prior over hypotheses.
    pub prior: Named,
}

impl Default for BeliefSpec {
    /// The exact model, α = β = 0.1, one locker or none, the uniform prior.
    fn default() -> BeliefSpec {
        BeliefSpec {
            model: ModelSpec::exact(),
            alpha: BetaPrior::DEFAULT_ALPHA,
            beta: None,
            parents: 1,
            prior: Named::plain(DEFAULT_PRIOR),
        }
    }
}

impl BeliefSpec {
    /// The cells' Beta prior as the run sets it (the model may set its own α over it).
    pub(crate) fn beta_prior(&self) -> Result<BetaPrior, TrialError> {
        let invalid = |what: &str, value: f64| {
            TrialError::Spec(format!(
                "{what} = {value}: the Beta prior's pseudo-counts must be positive finite numbers"
            ))
        };
        let alpha = BetaPrior::symmetric(self.alpha).map_err(|_| invalid("alpha", self.alpha))?;
        match self.beta {
            None => Ok(alpha),
            Some(beta) if beta.is_finite() && beta > 0.0 => Ok(BetaPrior { beta, ..alpha }),
            Some(beta) => Err(invalid("beta", beta)),
        }
    }

    /// The prior's label in results: its name with its parameters, then ` (parents=K)` when the
    /// belief considers parent sets (K > 1).
    pub fn prior_label(&self) -> String {
        with_parents(self.prior.label(), self.parents)
    }
}

/// `label` with the parent-set suffix a prior's label carries when `parents` is not 1.
pub fn with_parents(label: String, parents: usize) -> String {
    if parents == 1 {
        label
    } else {
        format!("{label} (parents={parents})")
    }
}

/// The belief model of a trial, written as a preset and settings, and the label its results
/// carry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// The model, `exact` then `+key=value` for each switch set otherwise
    /// ([`BeliefModel::written`]).
    pub written: String,
    /// The `model` column of the results, when they have one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
}

impl ModelSpec {
    /// docs/model.md's model, without a `model` column.
    pub fn exact() -> ModelSpec {
        ModelSpec::labelled(&BeliefModel::EXACT, None)
    }

    /// `model`, its results labelled `label`.
    pub fn labelled(model: &BeliefModel, label: Option<String>) -> ModelSpec {
        ModelSpec {
            written: model.written(),
            label,
        }
    }

    /// The model a user asked for as a `preset` and `settings` (`key=value`): labelled
    /// `preset+key=value+…` as given, and unlabelled when that is the exact model unchanged.
    pub fn given(preset: &str, settings: &[String]) -> Result<ModelSpec, TrialError> {
        let model = BeliefModel::parse(preset, settings)
            .map_err(|e| TrialError::Spec(format!("model: {e}")))?;
        let label = (model != BeliefModel::EXACT || !settings.is_empty()).then(|| {
            std::iter::once(preset.trim())
                .chain(settings.iter().map(|s| s.trim()))
                .collect::<Vec<_>>()
                .join("+")
        });
        Ok(ModelSpec::labelled(&model, label))
    }

    /// The model.
    pub fn model(&self) -> Result<BeliefModel, TrialError> {
        BeliefModel::from_written(&self.written)
            .map_err(|e| TrialError::Spec(format!("model {:?}: {e}", self.written)))
    }
}

/// The policy of a trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicySpec {
    /// A native strategy or bound, or a script path.
    pub spec: String,
    /// The script's parameters (none for a native policy), canonical once [`canonical`] ran.
    #[serde(default)]
    pub params: Params,
    /// Strategy or bound (a bound is given the truth).
    pub role: Role,
}

impl PolicySpec {
    /// Its label in results, seeds and reports, `ucb(c=0.1)`.
    pub fn label(&self) -> String {
        label(&display_name(&self.spec), &self.params)
    }
}

/// How the simulated robot perceives a lock.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionSpec {
    /// `force` or `tracking`.
    pub mode: String,
    /// The threshold, a fraction strictly between 0 and 1.
    pub threshold: f64,
}

impl From<DetectionMode> for DetectionSpec {
    fn from(mode: DetectionMode) -> DetectionSpec {
        match mode {
            DetectionMode::Force { threshold } => DetectionSpec {
                mode: "force".into(),
                threshold,
            },
            DetectionMode::Tracking { threshold } => DetectionSpec {
                mode: "tracking".into(),
                threshold,
            },
        }
    }
}

impl Default for DetectionSpec {
    fn default() -> DetectionSpec {
        DetectionMode::default().into()
    }
}

impl DetectionSpec {
    /// The detection mode.
    pub fn mode(&self) -> Result<DetectionMode, TrialError> {
        DetectionMode::parse(&self.mode, Some(self.threshold))
            .map_err(|e| TrialError::Spec(format!("detection: {e}")))
    }
}

/// The limits of the trial's script calls that a user sets (the others are the defaults).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Operations one call may take.
    pub max_operations: u64,
    /// Wall-clock seconds one call may take.
    pub max_seconds: f64,
}

impl Default for LimitsSpec {
    fn default() -> LimitsSpec {
        LimitsSpec::from(ScriptLimits::default())
    }
}

impl From<ScriptLimits> for LimitsSpec {
    fn from(limits: ScriptLimits) -> LimitsSpec {
        LimitsSpec {
            max_operations: limits.max_operations,
            max_seconds: limits.max_seconds,
        }
    }
}

impl LimitsSpec {
    /// The script limits.
    pub fn limits(&self) -> ScriptLimits {
        ScriptLimits {
            max_operations: self.max_operations,
            max_seconds: self.max_seconds,
            ..ScriptLimits::default()
        }
    }
}

impl TrialSpec {
    /// A trial of `policy` (a strategy, bound or script, its role still to be checked by
    /// [`canonical`]) on `lockbox`, with every other setting at its default: the exact belief
    /// of docs/model.md, [`DEFAULT_STEPS`] actions, seeds 0.
    pub fn new(lockbox: LockboxSpec, policy: &str) -> TrialSpec {
        TrialSpec {
            lockbox,
            belief: BeliefSpec::default(),
            policy: PolicySpec {
                spec: policy.to_string(),
                params: Params::new(),
                role: Role::Strategy,
            },
            steps: DEFAULT_STEPS,
            seeds: TrialSeeds {
                sim: 0,
                strategy: 0,
            },
            trial: 0,
            detection: DetectionSpec::default(),
            limits: LimitsSpec::default(),
        }
    }

    /// The labels every results row of the trial carries.
    pub fn key(&self) -> TrialKey {
        TrialKey {
            lockbox: self.lockbox.name.clone(),
            family: self.lockbox.family.clone(),
            prior: self.belief.prior_label(),
            model: self.belief.model.label.clone(),
            strategy: self.policy.label(),
            role: self.policy.role,
            trial: self.trial,
        }
    }

    /// Sets the seeds as a sweep with seed `sweep_seed` derives them: the robot's from the
    /// lockbox and the trial index only (every policy and prior meets the same simulator
    /// randomness in trial `k`: common random numbers), the policy's from the lockbox, the
    /// prior's label without its parents, the policy's label and the trial index — not from
    /// the belief model or the parents, so that those are compared on common random numbers
    /// too. Labels are of canonical values, so a parameter's spelling does not change a seed.
    pub(crate) fn derive_seeds(&mut self, sweep_seed: u64) {
        let lockbox = self.lockbox.name.as_str();
        let trial = self.trial.to_string();
        self.seeds = TrialSeeds {
            sim: derive_seed(sweep_seed, &[lockbox, "sim", &trial]),
            strategy: derive_seed(
                sweep_seed,
                &[
                    lockbox,
                    &self.belief.prior.label(),
                    &self.policy.label(),
                    &trial,
                ],
            ),
        };
    }

    /// How [`TrialSpec::derive_seeds`] derives seeds, in words for a manifest.
    pub(crate) const SEED_DERIVATION: &'static str = "sim_seed = derive_seed(seed, [lockbox, \"sim\", trial]); seed = derive_seed(seed, [lockbox, prior, strategy, trial]); derive_seed is FNV-1a over the labels then SplitMix64 (engine/src/rng.rs); generators are ChaCha8";

    /// The simulated robot of `layout` for this trial: seeded with the robot's seed, perceiving
    /// locks as the spec says.
    pub fn sim_robot(&self, layout: &Layout) -> Result<SimRobot, TrialError> {
        Ok(SimRobot::new(layout, rng_from_seed(self.seeds.sim))
            .with_detection(self.detection.mode()?))
    }

    /// What a recording's header says of the trial: the names its rows carry, the settings of
    /// older recordings, and the whole spec.
    pub fn recording_info(&self) -> TrialInfo {
        let key = self.key();
        let prior_params = match serde_json::to_value(&self.belief.prior.params) {
            Ok(serde_json::Value::Object(map)) => map,
            _ => serde_json::Map::new(),
        };
        TrialInfo {
            lockbox: key.lockbox,
            family: key.family,
            layout: self.lockbox.path.clone(),
            prior: self.belief.prior.spec.clone(),
            prior_params,
            prior_label: key.prior,
            strategy: key.strategy,
            role: key.role,
            goals: self.lockbox.goals.clone(),
            steps: self.steps,
            alpha: self.belief.alpha,
            parents: self.belief.parents,
            sim_seed: self.seeds.sim,
            seed: self.seeds.strategy,
            trial: self.trial,
            model: Some(self.belief.model.written.clone()),
            model_label: key.model,
            spec: serde_json::to_value(self).ok(),
        }
    }

    /// The spec a recording's header stores, or for a recording made before specs were stored,
    /// the one its settings describe (its policy then known by its label only).
    pub fn of_recording(info: &TrialInfo) -> Result<TrialSpec, TrialError> {
        if let Some(spec) = &info.spec {
            return serde_json::from_value(spec.clone())
                .map_err(|e| TrialError::Spec(format!("the recorded trial specification: {e}")));
        }
        let params: Params =
            serde_json::from_value(serde_json::Value::Object(info.prior_params.clone()))
                .map_err(|e| TrialError::Spec(format!("prior_params: {e}")))?;
        Ok(TrialSpec {
            lockbox: LockboxSpec {
                name: info.lockbox.clone(),
                family: info.family.clone(),
                path: info.layout.clone(),
                goals: info.goals.clone(),
            },
            belief: BeliefSpec {
                model: ModelSpec {
                    written: info.model.clone().unwrap_or_else(|| "exact".into()),
                    label: info.model_label.clone(),
                },
                alpha: info.alpha,
                beta: None,
                parents: info.parents,
                prior: Named {
                    spec: info.prior.clone(),
                    params,
                },
            },
            policy: PolicySpec {
                spec: info.strategy.clone(),
                params: Params::new(),
                role: info.role,
            },
            steps: info.steps,
            seeds: TrialSeeds {
                sim: info.sim_seed,
                strategy: info.seed,
            },
            trial: info.trial,
            detection: DetectionSpec::default(),
            limits: LimitsSpec::default(),
        })
    }
}

/// `spec` with its parameters canonical and its role checked: each script parameter as the
/// value the script runs with (an integer given where the script's default is a float is that
/// float), the size-penalised prior's `gamma` a float, the policy's role as the policy
/// declares it. Loading checks the names, the scripts and the parameters without running a
/// trial, so a sweep calls it for every entry before any trial starts.
///
/// The scripts are loaded on a host of their own (their load-time messages discarded); see
/// [`canonical_on`] to load them on the caller's.
pub fn canonical(spec: TrialSpec) -> Result<TrialSpec, ResolveError> {
    let host = ScriptHost::new(spec.limits.limits());
    canonical_on(spec, &host)
}

/// [`canonical`], its scripts loaded on `host` with the spec's limits.
pub fn canonical_on(mut spec: TrialSpec, host: &ScriptHost) -> Result<TrialSpec, ResolveError> {
    let host = host.with_limits(spec.limits.limits());
    let (role, params) = resolve::canonical_policy(&spec.policy.spec, &spec.policy.params, &host)?;
    spec.policy.role = role;
    spec.policy.params = params;
    spec.belief = canonical_belief(spec.belief, &host)?;
    Ok(spec)
}

/// `belief` with its prior's parameters canonical (see [`canonical`]), its prior checked: for
/// a trial whose policy is not the spec's (a replay of recorded choices).
pub fn canonical_belief(
    mut belief: BeliefSpec,
    host: &ScriptHost,
) -> Result<BeliefSpec, ResolveError> {
    let prior = &belief.prior;
    belief.prior.params = resolve::canonical_prior_params(&prior.spec, &prior.params, host)?;
    Ok(belief)
}

/// Shown the belief after every step `t` (`t`, belief).
pub type BeliefWatch<'a> = dyn FnMut(usize, &Belief) + 'a;

/// Shown every step as it completes: its row, the belief and the decision's scores.
pub type StepWatch<'a> = dyn FnMut(Shown) + 'a;

/// What a trial shows besides its record: every decision's scores (`trace`), the belief after
/// every step (`belief`, what `--trace-belief` writes) and every step as it completes (`step`:
/// what a live display prints and a live CSV appends, so that a trial that stops half way has
/// shown every step it took), and its scripts' messages (`scripts`). Lent, not kept, so a trial
/// that is not watched pays nothing.
#[derive(Default)]
pub struct Watch<'a> {
    /// Whether to keep every decision's scores.
    pub trace: bool,
    /// Shown the belief after every step `t = 0 … T`.
    pub belief: Option<&'a mut BeliefWatch<'a>>,
    /// Shown every step `t = 0 … T` as it completes.
    pub step: Option<&'a mut StepWatch<'a>>,
    /// The host that runs the trial's strategy and prior scripts, with the spec's limits: its
    /// sink receives their `print` and `debug`, and the scripts it compiled are reused (a
    /// command's or a sweep's trials share one). `None`: a host of the trial's own, which
    /// discards the messages.
    pub scripts: Option<&'a ScriptHost>,
}

impl Watch<'_> {
    /// The host the trial's scripts run on, with `spec`'s limits.
    fn host(&self, spec: &TrialSpec) -> ScriptHost {
        let limits = spec.limits.limits();
        match self.scripts {
            Some(host) => host.with_limits(limits),
            None => ScriptHost::new(limits),
        }
    }
}

/// Runs the trial `spec` on `robot`: the prior and the policy resolved from the spec (a bound
/// given `truth`), the robot reset with the spec's robot seed, then `spec.steps` decisions and
/// actions. `truth`, when known, measures the truth metrics and is handed to a bound; the
/// strategy never sees it. `robot` is any `&mut` robot, or a simulator handed over
/// [`TrialRobot::knowing`] to fill the `truly_locked` column.
pub fn run<'r>(
    spec: &TrialSpec,
    robot: impl Into<TrialRobot<'r>>,
    truth: Option<&Truth>,
    watch: Watch,
) -> Result<TrialRecord, TrialError> {
    run_placed(spec, robot.into(), truth, watch, &[])
}

/// [`run`] of a trial whose robot said where its joints were after some of its actions
/// (`placed`: a resumed trial's, [`TrialSetup::placed`]).
pub(crate) fn run_placed(
    spec: &TrialSpec,
    robot: TrialRobot,
    truth: Option<&Truth>,
    watch: Watch,
    placed: &[(usize, Vec<f64>)],
) -> Result<TrialRecord, TrialError> {
    let host = watch.host(spec);
    let prior = &spec.belief.prior;
    let mut prior = resolve::prior_with(&prior.spec, &prior.params, &host)?;
    let policy = &spec.policy;
    let mut policy = resolve::policy_with(&policy.spec, &policy.params, truth, &host)?;
    let strategy = policy.strategy.as_mut();
    run_with(spec, robot, truth, prior.as_mut(), strategy, watch, placed)
}

/// [`run`] with a prior and a policy of the caller's own (an embedder's acquisition function,
/// a replay's recorded choices, a fit's sampled subject): the spec gives everything else, and
/// its prior and policy entries only name these in results.
pub fn run_custom<'r>(
    spec: &TrialSpec,
    robot: impl Into<TrialRobot<'r>>,
    truth: Option<&Truth>,
    prior: &mut dyn Prior,
    strategy: &mut dyn Strategy,
    watch: Watch,
) -> Result<TrialRecord, TrialError> {
    run_with(spec, robot.into(), truth, prior, strategy, watch, &[])
}

/// [`run_custom`] of a trial resumed after some of its actions ([`run_placed`]).
pub(crate) fn run_with(
    spec: &TrialSpec,
    robot: TrialRobot,
    truth: Option<&Truth>,
    prior: &mut dyn Prior,
    strategy: &mut dyn Strategy,
    watch: Watch,
    placed: &[(usize, Vec<f64>)],
) -> Result<TrialRecord, TrialError> {
    let model = spec.belief.model.model()?;
    let setup = TrialSetup {
        goals: &spec.lockbox.goals,
        steps: spec.steps,
        beta: spec.belief.beta_prior()?,
        seeds: spec.seeds,
        trace: watch.trace,
        parents: spec.belief.parents,
        placed,
    };
    let (mut belief_watch, mut step_watch) = (watch.belief, watch.step);
    let mut show = |shown: Shown| {
        if let Some(w) = belief_watch.as_mut() {
            w(shown.row.step, shown.belief);
        }
        if let Some(w) = step_watch.as_mut() {
            w(shown);
        }
    };
    drive(&setup, &model, robot, truth, prior, strategy, &mut show)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::script::ParamValue;
    use crate::test_support::robot_layout;

    /// A spec survives JSON (what a recording stores) unchanged, and a recording's header made
    /// from it gives it back.
    #[test]
    fn a_spec_round_trips_through_json_and_a_recording_header() {
        let layout = robot_layout();
        let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, Some("robot.toml")), "maxce");
        spec.belief.model = ModelSpec::given("exact", &["likelihood=pseudo".into()]).unwrap();
        spec.belief.parents = 1;
        spec.belief.prior = Named {
            spec: "size-penalised".into(),
            params: [("gamma".to_string(), ParamValue::Float(0.25))].into(),
        };
        spec.seeds = TrialSeeds {
            sim: 3,
            strategy: 4,
        };
        let json = serde_json::to_string(&spec).unwrap();
        assert_eq!(serde_json::from_str::<TrialSpec>(&json).unwrap(), spec);
        let info = spec.recording_info();
        assert_eq!(TrialSpec::of_recording(&info).unwrap(), spec);
        assert_eq!(info.model_label.as_deref(), Some("exact+likelihood=pseudo"));
        assert_eq!(info.prior_label, "size-penalised(gamma=0.25)");
    }

    /// A recording made before specs were stored (no `spec`, no `model`) is read as the trial
    /// its fields describe, under the exact model.
    #[test]
    fn an_old_recording_header_is_the_trial_its_fields_describe() {
        let layout = robot_layout();
        let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "maxce");
        spec.steps = 12;
        let mut info = spec.recording_info();
        info.spec = None;
        info.model = None;
        info.model_label = None;
        let old = TrialSpec::of_recording(&info).unwrap();
        assert_eq!(old.belief.model.model().unwrap(), BeliefModel::EXACT);
        assert_eq!(
            (old.steps, old.seeds, old.belief.alpha),
            (12, spec.seeds, 0.1)
        );
        assert_eq!(old.key(), spec.key());
    }

    /// Canonical values: `gamma = 1` of the size-penalised prior is the float 1.0 — one label
    /// and one set of seeds with `gamma = 1.0`; a native policy's role is found.
    #[test]
    fn canonical_values_give_one_label_and_one_seed() {
        let layout = robot_layout();
        let with = |gamma: ParamValue| {
            let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "oracle");
            spec.belief.prior = Named {
                spec: "size-penalised".into(),
                params: [("gamma".to_string(), gamma)].into(),
            };
            let mut spec = canonical(spec).unwrap();
            spec.derive_seeds(7);
            spec
        };
        let (int, float) = (with(ParamValue::Int(1)), with(ParamValue::Float(1.0)));
        assert_eq!(int, float);
        assert_eq!(int.belief.prior_label(), "size-penalised(gamma=1.0)");
        assert_eq!(int.policy.role, Role::Bound);
        // The seeds are the sweep's derivation of the labels (docs: scripts/README.md).
        assert_eq!(
            int.seeds.strategy,
            derive_seed(7, &["robot", "size-penalised(gamma=1.0)", "oracle", "0"])
        );
        assert_eq!(int.seeds.sim, derive_seed(7, &["robot", "sim", "0"]));
    }

    /// A value no trial can have, read from a file, is an error naming it, not a panic.
    #[test]
    fn an_impossible_spec_is_refused_with_the_value() {
        let layout = robot_layout();
        let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "maxce");
        spec.belief.alpha = -1.0;
        let mut robot = spec.sim_robot(&layout).unwrap();
        let err = run(&spec, &mut robot, None, Watch::default()).unwrap_err();
        assert!(err.to_string().contains("alpha = -1"), "{err}");
        spec.belief.alpha = 0.1;
        spec.belief.model.written = "exact+likelihood=maybe".into();
        let err = run(&spec, &mut robot, None, Watch::default()).unwrap_err();
        assert!(err.to_string().contains("likelihood"), "{err}");
        spec.belief.model = ModelSpec::exact();
        spec.detection.threshold = 2.0;
        assert!(spec.sim_robot(&layout).is_err());
    }

    /// The simulator's truth reaches the rows only when the caller asks for it: handed over
    /// knowing, the `truly_locked` of each action is the simulator's; handed over as any
    /// robot, it is empty and every other value is the same, bit for bit.
    #[test]
    fn the_truth_of_the_locks_is_read_only_from_a_robot_handed_over_knowing() {
        let layout = robot_layout();
        let truth = layout.truth();
        let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "maxce");
        spec.steps = 20;
        let mut sim = spec.sim_robot(&layout).unwrap();
        let knowing = run(
            &spec,
            TrialRobot::knowing(&mut sim),
            Some(&truth),
            Watch::default(),
        );
        let mut sim = spec.sim_robot(&layout).unwrap();
        let perceiving = run(&spec, &mut sim, Some(&truth), Watch::default()).unwrap();
        let mut knowing = knowing.unwrap();
        let truly: Vec<Option<bool>> = knowing.rows[1..]
            .iter_mut()
            .map(|r| r.action.as_mut().unwrap().truly_locked.take())
            .collect();
        // The robot box is deterministic and noise-free: what is perceived is what is true.
        let observed: Vec<Option<bool>> = knowing.rows[1..].iter().map(|r| r.observed).collect();
        assert_eq!(truly, observed);
        assert!(truly.contains(&Some(true)) && truly.contains(&Some(false)));
        assert_eq!(knowing, perceiving);
    }

    /// A hand-written robot that reports what no robot can (the other joint moved) fails the
    /// trial at that step with the robot's fault, as a robot over the protocol would: no
    /// panic, and the steps before it were shown.
    #[test]
    fn a_robot_reporting_the_impossible_stops_the_trial_at_that_step() {
        use crate::robot::{JointInfo, Perception, Robot, RobotError};
        struct Shaky(Vec<f64>, usize);
        impl Robot for Shaky {
            fn describe(&self) -> Vec<JointInfo> {
                robot_layout().joint_infos()
            }
            fn reset(&mut self, _: Option<u64>) -> Result<Vec<f64>, RobotError> {
                Ok(self.0.clone())
            }
            fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
                self.1 += 1;
                if self.1 == 3 {
                    // Another joint than the one asked for moves (20 is in every range).
                    self.0[if joint == 4 { 3 } else { 4 }] = 20.0;
                }
                Ok(Perception::completed(self.0.clone(), true))
            }
        }
        let layout = robot_layout();
        let spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "maxce");
        let mut shown = 0;
        let mut see = |_: Shown| shown += 1;
        let watch = Watch {
            step: Some(&mut see),
            ..Watch::default()
        };
        let mut robot = Shaky(vec![0.0; 5], 0);
        let err = run(&spec, &mut robot, None, watch).unwrap_err();
        assert!(matches!(err, TrialError::Robot { step: 2, .. }), "{err}");
        let text = err.to_string();
        assert!(
            text.contains("from 0 to 20; an action moves only its own joint"),
            "{text}"
        );
        assert_eq!(shown, 3, "steps 0, 1 and 2 were shown");
    }
}
