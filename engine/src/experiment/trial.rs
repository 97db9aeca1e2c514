//! One trial: a robot, a belief, a strategy and the metrics, for a fixed number of actions.
//!
//! The trial drives any [`Robot`] (the simulator or a real one) through its seam: `describe`,
//! `reset`, `actuate`. The ground truth is optional and only measures: the strategy never sees
//! it, and without it the truth metrics are left empty rather than invented.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::belief::hypothesis::{count_parent_sets, parents_size, Hypothesis, MAX_MODEL_PARENTS};
use crate::belief::model::HistoryConfig;
use crate::belief::{
    Belief, BeliefModel, BetaPrior, HypothesisSpace, Prior, PriorContext, PriorError,
};
use crate::config::{Config, BELIEF_MEMORY_BUDGET};
use crate::history::{EverOpen, Step};
use crate::metrics::{self, Metrics};
use crate::resolve::ResolveError;
use crate::rng::{rng_from_seed, TrialRng};
use crate::robot::{BoxDescription, RobotError, Tracker, TrialRobot};
use crate::strategy::{Components, DecisionContext, Strategy, StrategyError};
use crate::tie::tied;
use crate::truth::Truth;

/// The seeds of one trial: the robot's and the strategy's generators are separate, so that
/// trial `k` on a layout sees the same simulator randomness whatever the strategy (common
/// random numbers).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSeeds {
    /// Seeds the robot at its reset (a simulator's latches, perception noise, failures).
    pub sim: u64,
    /// Seeds the strategy (tie-breaking, random choices).
    pub strategy: u64,
}

/// What the loop of a trial needs besides its robot, prior and strategy (drawn from a
/// [`super::spec::TrialSpec`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TrialSetup<'a> {
    /// The goal joints of the task (the box is solved when each has been open).
    pub goals: &'a [usize],
    /// Number of actions `T`.
    pub steps: usize,
    /// The Beta prior of the cells.
    pub beta: BetaPrior,
    /// The trial's seeds.
    pub seeds: TrialSeeds,
    /// Whether to keep every decision's scores.
    pub trace: bool,
    /// The largest parent set the belief considers: 1 for the 1-to-1 model, 2 or 3 for sets
    /// (docs/model.md §2).
    pub parents: usize,
    /// Where the robot said its joints were after `k` actions, when a trial resumed there
    /// (its [`crate::robot::Robot::state`]): the next action starts from there, not from where
    /// action `k` left them. Empty for a trial run straight through.
    pub placed: &'a [(usize, Vec<f64>)],
}

/// The metrics after `step` actions, with the action that led there.
#[derive(Clone, Debug, PartialEq)]
pub struct StepRow {
    /// `t = 0 … T`.
    pub step: usize,
    /// The joint actuated by action `t − 1` (`None` at `t = 0`).
    pub joint: Option<usize>,
    /// What that action perceived (true = locked; `None` at `t = 0` or when a phase failed).
    pub observed: Option<bool>,
    /// The metrics at `t`.
    pub metrics: Metrics,
    /// What action `t − 1` did, beyond what it perceived; `None` at `t = 0`.
    pub action: Option<ActionFacts>,
    /// Each joint's most probable hypothesis after `t` actions ([`map_structure`]).
    pub map: Vec<Hypothesis>,
}

/// What one action did, as a re-analysis needs it: where it started, whether the joint moved,
/// where it got to, and (when the robot knows) whether a lock truly held it.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionFacts {
    /// The configuration before the action.
    pub config_before: Config,
    /// Whether the joint's position changed.
    pub moved: bool,
    /// The joint's position after the action, in its own units (degrees or millimetres);
    /// `None` if the robot reported no position for it.
    pub position: Option<f64>,
    /// Whether a lock stopped the joint short of its other limit
    /// ([`crate::robot::KnowsTruth`]); `None` when the robot does not know or was not handed
    /// to the trial as knowing.
    pub truly_locked: Option<bool>,
}

/// Each joint's most probable hypothesis: the MAP structure of the belief. Ties (by the tie
/// rule, [`crate::tie::tied`]) go to the hypothesis listed first in the space — `I`, then
/// single lockers by index, then pairs and triples in lexicographic order — so that the
/// simplest explanation is reported and the same belief always gives the same structure.
pub(crate) fn map_structure(belief: &Belief) -> Vec<Hypothesis> {
    let hypotheses = belief.space().hypotheses();
    (0..belief.n_joints())
        .map(|j| {
            let posterior = belief.posterior(j);
            let best = posterior.iter().copied().fold(0.0, f64::max);
            let h = posterior.iter().position(|&p| tied(p, best)).unwrap_or(0);
            hypotheses[h]
        })
        .collect()
}

/// A finished trial.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialRecord {
    /// One row per step, `t = 0 … T`.
    pub rows: Vec<StepRow>,
    /// Whether every goal joint reached its open limit within `T` actions.
    pub solved: bool,
    /// The first step at which the box counted as solved.
    pub steps_to_open: Option<usize>,
    /// Per action, the strategy's score of every joint (empty unless traced or unscored).
    pub decisions: Vec<Vec<f64>>,
    /// Per action (when traced), the named components of every joint's score
    /// ([`Strategy::take_components`]); empty for a strategy whose scores have none.
    pub components: Vec<Vec<Components>>,
}

/// Why a trial could not finish.
#[derive(Debug, Error)]
pub enum TrialError {
    /// The specification holds a value no trial can have (read from a recording, say).
    #[error("{0}")]
    Spec(String),
    /// Its prior or policy could not be resolved.
    #[error(transparent)]
    Resolve(#[from] ResolveError),
    /// The prior's weights were refused.
    #[error(transparent)]
    Prior(#[from] PriorError),
    /// The belief cannot consider parent sets of this size here.
    #[error("parents = {parents}: {reason}")]
    Parents {
        /// The size asked for.
        parents: usize,
        /// Why it cannot be.
        reason: String,
    },
    /// The strategy failed at a step.
    #[error("step {step}: {error}")]
    Strategy {
        /// The step at which it failed.
        step: usize,
        /// What went wrong.
        error: StrategyError,
    },
    /// The robot's description does not fit the task.
    #[error("the robot has {joints} joints, but goal joint {goal} was asked for")]
    NoSuchGoal {
        /// The robot's joint count.
        joints: usize,
        /// The goal out of range.
        goal: usize,
    },
    /// The robot could not reset.
    #[error("reset: {0}")]
    Reset(RobotError),
    /// The trial cannot be resumed from its recording on this robot.
    #[error("cannot resume: {0}")]
    Resume(String),
    /// The robot refused an action.
    #[error("step {step}: {error}")]
    Robot {
        /// The step at which it failed.
        step: usize,
        /// What went wrong.
        error: RobotError,
    },
}

/// What a watcher of a trial is shown as each step completes, `t = 0 … T`: what a live display
/// prints, a live CSV appends and `--trace-belief` keeps, lent rather than kept.
pub struct Shown<'a> {
    /// The step's row.
    pub row: &'a StepRow,
    /// The belief after it.
    pub belief: &'a Belief,
    /// The scores of the decision that led to it (empty at `t = 0`, for a strategy that does
    /// not score, and unless the trial is traced).
    pub scores: &'a [f64],
    /// The named parts of those scores, per joint, when the strategy gives them (traced only).
    pub components: &'a [Components],
}

/// Runs one trial against `robot`: reset with the trial's robot seed, then `setup.steps`
/// decisions and actions under `model`, showing `watch` every step `t = 0 … T` as it
/// completes. `truth`, when known, only measures the truth metrics. The one loop of every trial;
/// [`super::spec::run`] and [`super::spec::run_custom`] call it. What the robot perceives
/// becomes each step's observation through the trial's one [`Tracker`].
pub(crate) fn drive(
    setup: &TrialSetup,
    model: &BeliefModel,
    mut robot: TrialRobot,
    truth: Option<&Truth>,
    prior: &mut dyn Prior,
    strategy: &mut dyn Strategy,
    watch: &mut dyn FnMut(Shown),
) -> Result<TrialRecord, TrialError> {
    let description = BoxDescription {
        joints: robot.describe(),
        goals: setup.goals.to_vec(),
    };
    let n = description.n_joints();
    if let Some(&goal) = setup.goals.iter().find(|&&g| g >= n) {
        return Err(TrialError::NoSuchGoal { joints: n, goal });
    }
    let mut tracker = Tracker::new(description.joints.clone());
    let start = robot
        .robot()
        .reset(Some(setup.seeds.sim))
        .and_then(|positions| tracker.start(positions))
        .map_err(TrialError::Reset)?;
    let mut rng: TrialRng = rng_from_seed(setup.seeds.strategy);
    check_parents(n, setup.parents)?;
    if setup.parents > 1 && *model != BeliefModel::EXACT {
        return Err(TrialError::Parents {
            parents: setup.parents,
            reason: format!(
                "the belief model {} is the study's computation, defined for one locker or none \
                 per joint; use parents = 1 with it, or the exact model with parent sets",
                model
            ),
        });
    }
    let prior_ctx = PriorContext::new(description.clone()).with_parents(setup.parents);
    let space = Arc::new(HypothesisSpace::with_parents(n, setup.parents));
    let mut belief = Belief::new_with_model(space, setup.beta, prior, &prior_ctx, *model)?;
    let measure = MeasureUnder::new(model, truth);

    let mut config = start.config;
    let mut ever_open = EverOpen::starting_at(config.clone());
    let mut ever_free = measure.free_at(&config);
    let mut history: Vec<Step> = Vec::with_capacity(setup.steps);
    let mut rows = Vec::with_capacity(setup.steps + 1);
    let mut decisions = Vec::new();
    let mut components = Vec::new();
    let mut scores = Vec::with_capacity(n);
    let mut steps_to_open = ever_open.includes_all(setup.goals).then_some(0);
    rows.push(StepRow {
        step: 0,
        joint: None,
        observed: None,
        metrics: measure.metrics(&belief, &config, &ever_open, ever_free.as_ref()),
        action: None,
        map: map_structure(&belief),
    });
    watch(Shown {
        row: &rows[0],
        belief: &belief,
        scores: &[],
        components: &[],
    });

    for t in 0..setup.steps {
        scores.clear();
        let ctx = DecisionContext {
            belief: &belief,
            config: config.clone(),
            step: t,
            history: &history,
            description: &description,
        };
        let joint = strategy
            .select(&ctx, &mut rng, &mut scores)
            .map_err(|error| TrialError::Strategy { step: t, error })?;
        if joint >= n {
            let err = StrategyError::NotAJoint {
                strategy: strategy.name().to_string(),
                value: joint.to_string(),
                max: n - 1,
            };
            return Err(TrialError::Strategy {
                step: t,
                error: err,
            });
        }
        if setup.trace {
            decisions.push(scores.clone());
            components.push(strategy.take_components());
        }
        if let Some((_, positions)) = setup.placed.iter().rev().find(|(k, _)| *k == t) {
            tracker.place(positions);
        }
        let obs = robot
            .robot()
            .actuate(joint)
            .and_then(|perceived| tracker.observe(joint, &perceived))
            .map_err(|error| TrialError::Robot { step: t, error })?;
        if let Some(locked) = obs.perceived_locked {
            let stored = match model.history_config {
                HistoryConfig::Before => &obs.config_before,
                HistoryConfig::After => &obs.config_after,
            };
            belief.observe(joint, stored, locked);
        }
        let action = ActionFacts {
            config_before: obs.config_before.clone(),
            moved: obs.moved,
            position: obs.positions_after.get(joint).copied(),
            truly_locked: robot.truly_locked(),
        };
        history.push(Step {
            joint,
            config_before: obs.config_before.clone(),
            config_after: obs.config_after.clone(),
            observed: obs.perceived_locked,
            moved: obs.moved,
        });
        config = obs.config_after;
        ever_open.record(&config);
        ever_free = ever_free
            .zip(measure.free_at(&config))
            .map(|(a, b)| a.union(&b));
        if steps_to_open.is_none() && ever_open.includes_all(setup.goals) {
            steps_to_open = Some(t + 1);
        }
        rows.push(StepRow {
            step: t + 1,
            joint: Some(joint),
            observed: obs.perceived_locked,
            metrics: measure.metrics(&belief, &config, &ever_open, ever_free.as_ref()),
            action: Some(action),
            map: map_structure(&belief),
        });
        let (decided, parts) = match (decisions.last(), components.last()) {
            (Some(s), Some(c)) if setup.trace => (s.as_slice(), c.as_slice()),
            _ => (&[][..], &[][..]),
        };
        watch(Shown {
            row: &rows[t + 1],
            belief: &belief,
            scores: decided,
            components: parts,
        });
    }
    Ok(TrialRecord {
        rows,
        solved: steps_to_open.is_some(),
        steps_to_open,
        decisions,
        components,
    })
}

/// Refuses a parent-set size the model does not have, or a belief too large for memory.
fn check_parents(n: usize, parents: usize) -> Result<(), TrialError> {
    if parents_size(parents as i64).is_err() {
        return Err(TrialError::Parents {
            parents,
            reason: format!("the belief considers 1 to {MAX_MODEL_PARENTS} parents per joint"),
        });
    }
    let bytes = belief_bytes(n, parents);
    if bytes > BELIEF_MEMORY_BUDGET {
        return Err(TrialError::Parents {
            parents,
            reason: format!(
                "a belief over parent sets of up to {parents} of {n} joints has {} hypotheses \
                 per joint and would take {:.1} GiB, more than the {} GiB a trial may use; use \
                 fewer parents or a smaller box",
                count_parent_sets(n, parents),
                bytes as f64 / (1u64 << 30) as f64,
                BELIEF_MEMORY_BUDGET >> 30
            ),
        });
    }
    Ok(())
}

/// The bytes a belief over `n` joints with parent sets of up to `parents` joints takes, about:
/// per joint and hypothesis a prior, weights and posterior (32 bytes) and `2^|S|` cells of
/// counts with cached logarithms (32 bytes each).
pub(crate) fn belief_bytes(n: usize, parents: usize) -> usize {
    let hypotheses = count_parent_sets(n, parents);
    let cells_per_hypothesis = 1usize << parents.min(MAX_MODEL_PARENTS);
    n.saturating_mul(hypotheses)
        .saturating_mul(32 + 32 * cells_per_hypothesis)
}

/// How a trial measures: docs/model.md §4 under the exact metrics, the model's otherwise.
struct MeasureUnder<'a> {
    exact: bool,
    truth: Option<&'a Truth>,
}

impl<'a> MeasureUnder<'a> {
    fn new(model: &BeliefModel, truth: Option<&'a Truth>) -> MeasureUnder<'a> {
        MeasureUnder {
            exact: model.exact_metrics(),
            truth,
        }
    }

    /// The joints free at `c`, when a metric needs them (never under the exact metrics).
    fn free_at(&self, c: &Config) -> Option<Config> {
        match self.truth {
            Some(truth) if !self.exact => Some(metrics::free_at(truth, c)),
            _ => None,
        }
    }

    fn metrics(
        &self,
        belief: &Belief,
        c: &Config,
        ever_open: &EverOpen,
        ever_free: Option<&Config>,
    ) -> Metrics {
        if self.exact {
            metrics::measure(belief, self.truth, c, ever_open)
        } else {
            metrics::measure_under(belief, self.truth, c, ever_open, ever_free)
        }
    }
}
