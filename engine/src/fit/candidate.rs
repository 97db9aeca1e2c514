//! Candidate models: a strategy × a prior × belief settings, and what each says about every
//! recorded choice ([`choices`]), computed by replaying the recorded trial through the belief.
//!
//! The same [`decide`] serves the likelihood and the simulation of subjects
//! ([`super::simulate`]), so the model that generates synthetic data is, by construction, the
//! model that is fitted.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::belief::model::{BeliefModel, HistoryConfig};
use crate::belief::{Belief, BetaPrior, HypothesisSpace, Prior, PriorContext};
use crate::history::Step;
use crate::layout::Layout;
use crate::recorded::RecordedTrial;
use crate::resolve;
use crate::rng::rng_from_seed;
use crate::robot::BoxDescription;
use crate::script::params::label;
use crate::script::{is_script_path, Decides, Params, ScriptLimits, ScriptStrategy};
use crate::strategy::catalogue::{self, NativePolicy};
use crate::strategy::{
    DecisionContext, DecisionRule, Expert, Lookahead, LookaheadRule, UntriedScores,
};

use super::likelihood::{Choice, Policy};
use super::FitError;

/// Which policy a candidate follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Uniform over all joints: no parameter.
    Random,
    /// The expert heuristic: its choice set gets `1 − ε`; one parameter, `ε`.
    Expert,
    /// A belief strategy's scores under a softmax: `β` and `ε`.
    Scored(LookaheadRule),
    /// A score script's `fn score(ctx, j)` under a softmax, through the script host (the scores
    /// the strategy maximises in a sweep): `β` and `ε`.
    Script {
        /// What its scores say about untried joints (`fn untried_first()`,
        /// `fn untried_infinite()`), as the decision rule reads it.
        untried: UntriedScores,
    },
}

/// The native strategies a candidate may name, comma-separated, for messages.
fn fittable_names() -> String {
    catalogue::NATIVE
        .iter()
        .filter(|s| Kind::named(s.name).is_some())
        .map(|s| s.name)
        .collect::<Vec<_>>()
        .join(", ")
}

impl Kind {
    /// A native strategy by name (from the strategies' [`catalogue`]).
    pub fn named(name: &str) -> Option<Kind> {
        Some(match catalogue::find(name)?.policy {
            NativePolicy::Random => Kind::Random,
            NativePolicy::Expert => Kind::Expert,
            NativePolicy::Lookahead(rule) => Kind::Scored(rule),
            // The planner's scores draw on samples from the trial's generator, not a
            // function of the belief alone: no softmax of them is fitted.
            NativePolicy::Plan => return None,
        })
    }

    /// The decision rule a scored policy's scores go through under `model`; `None` for a policy
    /// without scores.
    pub fn decision_rule(self, model: &BeliefModel) -> Option<DecisionRule> {
        match self {
            Kind::Random | Kind::Expert => None,
            Kind::Scored(rule) => Some(rule.decision_rule(model)),
            Kind::Script { untried } => Some(DecisionRule::new(model, untried)),
        }
    }

    /// The number of fitted parameters.
    pub(crate) fn n_params(self) -> usize {
        match self {
            Kind::Random => 0,
            Kind::Expert => 1,
            Kind::Scored(_) | Kind::Script { .. } => 2,
        }
    }

    /// Whether the policy reads the belief (and so depends on the prior and belief settings).
    pub(crate) fn reads_belief(self) -> bool {
        matches!(self, Kind::Scored(_) | Kind::Script { .. })
    }
}

/// The belief settings of a candidate besides its prior: what a candidates table may vary.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The largest parent set of the belief (1 = the 1-to-1 model).
    pub parents: usize,
    /// The Beta prior of the cells (`None`: the default α = β = 0.1).
    pub beta_prior: Option<BetaPrior>,
    /// The belief model: a preset, `exact` or `study`, optionally followed by switches set over
    /// it (`exact+likelihood=pseudo`), as `models` in a sweep file writes them.
    pub model: String,
    /// A script strategy's parameters (empty for native strategies).
    pub params: Params,
    /// The folder relative script paths are read from (the candidates file's; `None`: the
    /// current directory).
    pub base: Option<PathBuf>,
    /// The limits of every call of the candidate's strategy and prior scripts.
    pub limits: ScriptLimits,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            parents: 1,
            beta_prior: None,
            model: "exact".into(),
            params: Params::new(),
            base: None,
            limits: ScriptLimits::default(),
        }
    }
}

/// One candidate model.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// A readable unique name: `strategy/prior`, then `/p<K>` for parent sets of up to `K > 1`,
    /// `/Beta(α,β)` for a Beta prior other than the default and `/study` for the study's belief
    /// model; a script strategy is its file name with its parameters (`expectimax.rhai(depth=2)`).
    /// `random` and `expert` alone: their choices do not depend on the prior or the belief
    /// (`expert/study` under the study's model, whose expert differs when nothing is left).
    pub name: String,
    /// The strategy as written: a native name or a script path.
    pub strategy: String,
    /// The prior as written: a built-in name or a script path.
    pub prior: String,
    /// The policy.
    pub kind: Kind,
    /// The largest parent set of the belief (1 = the 1-to-1 model).
    pub parents: usize,
    /// The Beta prior of the cells.
    pub beta_prior: BetaPrior,
    /// The belief model's preset name, `exact` or `study`.
    pub model_name: String,
    /// The belief model.
    pub model: BeliefModel,
    /// A script strategy's parameters.
    pub params: Params,
    /// A script strategy's path, resolved against the candidates file's folder.
    pub script: Option<PathBuf>,
    /// The prior's spec, script paths resolved against the candidates file's folder.
    pub prior_spec: String,
    /// The limits of every call of its strategy and prior scripts.
    pub limits: ScriptLimits,
}

/// `path` relative to `base` unless it is absolute or there is no base.
fn resolved(base: Option<&Path>, path: &str) -> PathBuf {
    match base {
        Some(base) if Path::new(path).is_relative() => base.join(path),
        _ => PathBuf::from(path),
    }
}

impl Candidate {
    /// The candidate `strategy × prior` with parent sets of up to `parents` and the default
    /// belief settings.
    pub fn new(strategy: &str, prior: &str, parents: usize) -> Result<Candidate, FitError> {
        Candidate::with_settings(
            strategy,
            prior,
            &Settings {
                parents,
                ..Settings::default()
            },
        )
    }

    /// The candidate `strategy × prior` under `settings`. An unknown strategy is refused with
    /// the known names; a script strategy must be a score script (a `fn select` policy has no
    /// scores to put in a softmax) and is loaded here, so that its errors (file, line, an
    /// undeclared parameter) come before any fit.
    pub fn with_settings(
        strategy: &str,
        prior: &str,
        settings: &Settings,
    ) -> Result<Candidate, FitError> {
        let base = settings.base.as_deref();
        let (kind, script, shown) = if is_script_path(strategy) {
            let path = resolved(base, strategy);
            let loaded = ScriptStrategy::load_with(&path, &settings.params, &settings.limits)
                .map_err(|e| FitError::new(e.to_string()))?;
            let kind = match loaded.decides() {
                Decides::Score { untried } => Kind::Script { untried },
                Decides::Select => {
                    return Err(FitError::new(format!(
                        "strategy {strategy:?} defines fn select(ctx), a whole policy without \
                         scores: only score scripts (fn score(ctx, j)) can be fitted, by a \
                         softmax of their scores"
                    )))
                }
            };
            let file = path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_else(|| strategy.to_string());
            (kind, Some(path), label(&file, &settings.params))
        } else {
            let kind = Kind::named(strategy).ok_or_else(|| {
                FitError::new(format!(
                    "strategy {strategy:?} cannot be fitted: use {} or the path of a score \
                     script (*.rhai)",
                    fittable_names()
                ))
            })?;
            if !settings.params.is_empty() {
                return Err(FitError::new(format!(
                    "strategy {strategy:?} is built in and takes no params; params are for \
                     script strategies"
                )));
            }
            (kind, None, strategy.to_string())
        };
        let model =
            BeliefModel::from_written(&settings.model).map_err(|e| FitError::new(e.to_string()))?;
        if settings.parents > 1 && model != BeliefModel::EXACT {
            return Err(FitError::new(format!(
                "model {:?} is the study's computation, defined for one locker or none per \
                 joint; use parents = 1 with it",
                settings.model
            )));
        }
        let beta_prior = settings.beta_prior.unwrap_or_default();
        let mut name = if kind.reads_belief() {
            format!("{shown}/{prior}")
        } else {
            shown
        };
        if kind.reads_belief() {
            if settings.parents > 1 {
                name.push_str(&format!("/p{}", settings.parents));
            }
            if beta_prior != BetaPrior::default() {
                name.push_str(&format!("/Beta({},{})", beta_prior.alpha, beta_prior.beta));
            }
        }
        // The expert reads one switch of the model (what it does with nothing left to try).
        if kind != Kind::Random && settings.model.trim() != "exact" {
            name.push_str(&format!("/{}", settings.model.trim()));
        }
        let prior_spec = if is_script_path(prior) {
            resolved(base, prior).display().to_string()
        } else {
            prior.to_string()
        };
        Ok(Candidate {
            name,
            strategy: strategy.to_string(),
            prior: prior.to_string(),
            kind,
            parents: settings.parents,
            beta_prior,
            model_name: settings.model.trim().to_string(),
            model,
            params: settings.params.clone(),
            script,
            prior_spec,
            limits: settings.limits,
        })
    }

    /// The candidate's prior, resolved.
    pub fn load_prior(&self) -> Result<Box<dyn Prior + Send>, FitError> {
        resolve::prior_with_limits(&self.prior_spec, &self.limits)
            .map_err(|e| FitError::new(format!("candidate {}: {e}", self.name)))
    }
}

/// Scratch a candidate keeps across the steps of a trial.
pub struct Decider {
    kind: Kind,
    lookahead: Option<Lookahead>,
    script: Option<ScriptStrategy>,
    scores: Vec<f64>,
    name: String,
}

impl Decider {
    /// A decider for `candidate`, for one trial (a script's `ctx.state` lasts a trial).
    pub fn new(candidate: &Candidate) -> Result<Decider, FitError> {
        let script = match &candidate.script {
            Some(path) => Some(
                ScriptStrategy::load_with(path, &candidate.params, &candidate.limits)
                    .map_err(|e| FitError::new(format!("candidate {}: {e}", candidate.name)))?,
            ),
            None => None,
        };
        Ok(Decider {
            kind: candidate.kind,
            lookahead: match candidate.kind {
                Kind::Scored(rule) => Some(Lookahead::new(rule)),
                _ => None,
            },
            script,
            scores: Vec::new(),
            name: candidate.name.clone(),
        })
    }

    /// The candidate's policy at `ctx` (before `β`, `ε`): docs/fitting.md, "untried joints and
    /// ties". A scored policy goes through the decision rule the strategy goes through: the
    /// untried joints uniformly when the rule puts them first, as the strategy chooses; else a
    /// softmax of its scores as the rule reads them, in which the scores the rule ties with the
    /// best take the best's value, so that at β → ∞ the mass is on exactly the strategy's
    /// choice set. A script's error (a score that is not a finite number, a limit) names the
    /// candidate and the step.
    pub fn decide(&mut self, ctx: &DecisionContext) -> Result<Policy, FitError> {
        let n = ctx.n_joints();
        let rule = match self.kind {
            Kind::Random => return Ok(Policy::Set((0..n).collect())),
            Kind::Expert => return Ok(Policy::Set(Expert::choices(ctx))),
            scored => scored
                .decision_rule(ctx.belief.model())
                .expect("a scored policy has a rule"),
        };
        if let Some(untried) = rule.before_scoring(ctx.belief) {
            return Ok(Policy::Set(untried));
        }
        self.scores.clear();
        if let Some(lookahead) = self.lookahead.as_mut() {
            lookahead.score_all(ctx.belief, &ctx.config, &mut self.scores);
        } else if let Some(script) = self.script.as_mut() {
            // Score scripts rarely draw; one that does draws from a generator fixed per step,
            // so that a likelihood is a function of the data.
            let mut rng = rng_from_seed(ctx.step as u64);
            script
                .score_all(ctx, &mut rng, &mut self.scores)
                .map_err(|e| {
                    FitError::new(format!("candidate {} at step {}: {e}", self.name, ctx.step))
                })?;
        }
        rule.adjust(&mut self.scores);
        rule.level_ties(&mut self.scores);
        Ok(Policy::Scores(self.scores.clone()))
    }
}

/// The fresh belief a candidate starts a trial with.
pub(crate) fn initial_belief(
    candidate: &Candidate,
    description: &BoxDescription,
    prior: &mut dyn Prior,
) -> Result<Belief, FitError> {
    let n = description.n_joints();
    let ctx = PriorContext::new(description.clone()).with_parents(candidate.parents);
    let space = Arc::new(HypothesisSpace::with_parents(n, candidate.parents));
    Belief::new_with_model(space, candidate.beta_prior, prior, &ctx, candidate.model)
        .map_err(|e| FitError::new(format!("candidate {}: {e}", candidate.name)))
}

/// What `candidate` says about every choice of `trial`: the recorded history replayed through
/// the belief (`Belief::observe(j, config_before, locked)`), the policy taken before each step.
pub fn choices(
    candidate: &Candidate,
    layout: &Layout,
    prior: &mut dyn Prior,
    trial: &RecordedTrial,
) -> Result<Vec<Choice>, FitError> {
    let description = layout.box_description();
    let n = description.n_joints();
    let mut belief = initial_belief(candidate, &description, prior)?;
    let mut decider = Decider::new(candidate)?;
    let mut history: Vec<Step> = Vec::with_capacity(trial.steps.len());
    let mut out = Vec::with_capacity(trial.steps.len());
    for (t, step) in trial.steps.iter().enumerate() {
        let ctx = DecisionContext {
            belief: &belief,
            config: step.config_before.clone(),
            step: t,
            history: &history,
            description: &description,
        };
        let policy = decider.decide(&ctx)?;
        out.push(Choice {
            n,
            chosen: step.joint,
            policy,
        });
        let after = if step.moved {
            step.config_before.flipped(step.joint)
        } else {
            step.config_before.clone()
        };
        let stored = match candidate.model.history_config {
            HistoryConfig::Before => &step.config_before,
            HistoryConfig::After => &after,
        };
        belief.observe(step.joint, stored, !step.moved);
        history.push(Step {
            joint: step.joint,
            config_before: step.config_before.clone(),
            config_after: after,
            observed: Some(!step.moved),
            moved: step.moved,
        });
    }
    Ok(out)
}
