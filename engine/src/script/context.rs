//! `ctx`: what a strategy script may read when it decides, and the trial's generator.
//!
//! A [`ScriptContext`] is two reference-counted halves: the decision (belief, configuration,
//! step, history: new at every call) and the trial (the generator, the script's own `state` map,
//! the box's truth for `oracle_actions`: kept across calls). The trial's generator is the
//! `&mut TrialRng` the strategy was handed; [`ScriptStrategy`](super::ScriptStrategy) moves it in
//! before calling the script and back out after, so that `ctx.argmax`, `ctx.choose` and
//! `ctx.random_joint` draw from exactly the stream the native strategies draw from.

use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use rand::Rng;
use rhai::{Array, Dynamic, Engine, Map, FLOAT, INT};

use super::belief::{ScriptBelief, ScriptConfig};
use super::convert::{api_error, joint, joint_array, joints, location_array, numbers, ApiResult};
use crate::config::Config;
use crate::history::Step;
use crate::rng::{rng_from_seed, TrialRng};
use crate::sim::Truth;
use crate::strategy::{
    choose_max, choose_min, choose_uniform, first_actions, untried, DecisionContext,
};

/// One past action as scripts see it.
#[derive(Clone, Copy, Debug)]
pub struct ScriptStep {
    /// The action.
    pub step: Step,
    /// Number of joints.
    pub n: usize,
}

/// What changes at every decision.
pub(crate) struct Decision {
    pub belief: ScriptBelief,
    pub step: usize,
    /// Shared with the strategy, which appends to it: never copied per decision.
    pub history: Arc<Vec<Step>>,
    pub names: Arc<Vec<String>>,
    pub locations: Arc<Vec<[f64; 2]>>,
}

/// What lasts for a whole trial.
pub(crate) struct TrialState {
    /// The trial's generator while a script runs (a placeholder between calls).
    pub rng: Mutex<TrialRng>,
    /// The script's own map, kept across decisions.
    pub state: Mutex<Map>,
    /// The scores last passed to `argmax`/`argmin`, for decision traces.
    pub scores: Mutex<Vec<f64>>,
    /// The true mechanism, for `oracle_actions` (and the goals and start for planning).
    pub truth: Option<Truth>,
}

impl TrialState {
    /// A fresh trial state.
    pub fn new(truth: Option<Truth>) -> TrialState {
        TrialState {
            rng: Mutex::new(rng_from_seed(0)),
            state: Mutex::new(Map::new()),
            scores: Mutex::new(Vec::new()),
            truth,
        }
    }
}

/// Locks a mutex, ignoring poisoning (a panic elsewhere cannot leave these half-updated).
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// `ctx`: the state of a decision, the box, the trial's generator and the script's state map.
#[derive(Clone)]
pub struct ScriptContext {
    pub(crate) decision: Arc<Decision>,
    pub(crate) trial: Arc<TrialState>,
}

impl ScriptContext {
    /// Number of joints.
    pub fn n(&self) -> usize {
        self.decision.belief.n()
    }

    /// The current configuration.
    pub fn config(&self) -> Config {
        self.decision.belief.config()
    }

    /// Runs `f` with the trial's generator.
    pub(crate) fn with_rng<R>(&self, f: impl FnOnce(&mut TrialRng) -> R) -> R {
        f(&mut lock(&self.trial.rng))
    }

    /// The box's mechanism (goals and start for planning), or an error naming `what`.
    pub(crate) fn truth(&self, what: &str) -> ApiResult<&Truth> {
        self.trial.truth.as_ref().ok_or_else(|| {
            api_error(format!(
                "{what}: this strategy was made without the box's mechanism"
            ))
        })
    }

    /// The joints that have been open at some time: the start, and every configuration since.
    fn ever_open(&self, start: Config) -> Config {
        self.decision
            .history
            .iter()
            .fold(start, |open, step| Config(open.0 | step.config_after.0))
    }

    /// The first actions of every shortest opening sequence under `truth` from here; empty when
    /// the box is solved already or cannot be opened.
    pub(crate) fn first_actions_under(&self, truth: &Truth, start: Config) -> Array {
        let ever_open = self.ever_open(start);
        match first_actions(truth, self.config(), ever_open) {
            Some((_, mask)) => joint_array((0..self.n()).filter(|&j| mask >> j & 1 == 1)),
            None => Array::new(),
        }
    }

    fn with_decision_context<R>(&self, f: impl FnOnce(&DecisionContext) -> R) -> R {
        let d = &self.decision;
        let ctx = DecisionContext {
            belief: d.belief.belief(),
            config: d.belief.config(),
            step: d.step,
            history: &d.history,
            locations: &d.locations,
            names: &d.names,
        };
        f(&ctx)
    }

    fn record_scores(&self, scores: &[f64]) {
        let mut kept = lock(&self.trial.scores);
        kept.clear();
        kept.extend_from_slice(scores);
    }
}

fn scores_of(values: &Array, what: &str) -> ApiResult<Vec<f64>> {
    let scores = numbers(values, what)?;
    if scores.is_empty() {
        return Err(api_error(format!(
            "{what}([]): there are no scores to choose from"
        )));
    }
    Ok(scores)
}

/// Registers `ctx` and history steps.
pub(crate) fn register(engine: &mut Engine) {
    engine
        .register_type_with_name::<ScriptStep>("Step")
        .register_get("joint", |s: &mut ScriptStep| s.step.joint as INT)
        .register_get("observed", |s: &mut ScriptStep| {
            s.step.observed.map_or(Dynamic::UNIT, Dynamic::from)
        })
        .register_get("moved", |s: &mut ScriptStep| s.step.moved)
        .register_get("config_before", |s: &mut ScriptStep| {
            ScriptConfig::new(s.step.config_before, s.n)
        })
        .register_get("config_after", |s: &mut ScriptStep| {
            ScriptConfig::new(s.step.config_after, s.n)
        })
        .register_fn("to_string", describe_step)
        .register_fn("to_debug", describe_step);

    engine
        .register_type_with_name::<ScriptContext>("Context")
        .register_get("n", |c: &mut ScriptContext| c.n() as INT)
        .register_get("n_joints", |c: &mut ScriptContext| c.n() as INT)
        .register_get("joints", |c: &mut ScriptContext| joint_array(0..c.n()))
        .register_get("names", |c: &mut ScriptContext| -> Array {
            c.decision
                .names
                .iter()
                .map(|s| Dynamic::from(s.clone()))
                .collect()
        })
        .register_fn(
            "name",
            |c: &mut ScriptContext, j: INT| -> ApiResult<String> {
                let j = joint(j, c.n())?;
                Ok(c.decision.names.get(j).cloned().unwrap_or_default())
            },
        )
        .register_get("locations", |c: &mut ScriptContext| -> Array {
            location_array(&c.decision.locations)
        })
        .register_fn(
            "distance",
            |c: &mut ScriptContext, i: INT, k: INT| -> ApiResult<FLOAT> {
                let (i, k) = (joint(i, c.n())?, joint(k, c.n())?);
                Ok(c.with_decision_context(|d| d.distance(i, k)))
            },
        )
        .register_get("config", |c: &mut ScriptContext| {
            ScriptConfig::new(c.config(), c.n())
        })
        .register_get("step", |c: &mut ScriptContext| c.decision.step as INT)
        .register_get("history", |c: &mut ScriptContext| -> Array {
            let n = c.n();
            c.decision
                .history
                .iter()
                .map(|&step| Dynamic::from(ScriptStep { step, n }))
                .collect()
        })
        .register_get("belief", |c: &mut ScriptContext| c.decision.belief.clone())
        .register_get("state", |c: &mut ScriptContext| {
            lock(&c.trial.state).clone()
        })
        .register_set("state", |c: &mut ScriptContext, map: Map| {
            *lock(&c.trial.state) = map
        })
        // The primitives of the native strategies, on the trial's generator.
        .register_fn(
            "argmax",
            |c: &mut ScriptContext, scores: Array| -> ApiResult<INT> {
                let scores = scores_of(&scores, "ctx.argmax")?;
                c.record_scores(&scores);
                Ok(c.with_rng(|rng| choose_max(&scores, rng)) as INT)
            },
        )
        .register_fn(
            "argmin",
            |c: &mut ScriptContext, scores: Array| -> ApiResult<INT> {
                let scores = scores_of(&scores, "ctx.argmin")?;
                c.record_scores(&scores);
                Ok(c.with_rng(|rng| choose_min(&scores, rng)) as INT)
            },
        )
        .register_fn("untried", |c: &mut ScriptContext| {
            joint_array(untried(c.decision.belief.belief()))
        })
        .register_fn(
            "choose",
            |c: &mut ScriptContext, candidates: Array| -> ApiResult<INT> {
                let candidates = joints(&candidates, c.n(), "ctx.choose")?;
                if candidates.is_empty() {
                    return Err(api_error(
                        "ctx.choose([]): there are no joints to choose from",
                    ));
                }
                Ok(c.with_rng(|rng| choose_uniform(&candidates, rng)) as INT)
            },
        )
        .register_fn("random_joint", |c: &mut ScriptContext| {
            let n = c.n();
            c.with_rng(|rng| rng.gen_range(0..n)) as INT
        })
        .register_fn("random", |c: &mut ScriptContext| {
            c.with_rng(|rng| rng.gen::<f64>())
        })
        .register_fn(
            "oracle_actions",
            |c: &mut ScriptContext| -> ApiResult<Array> {
                let truth = c.truth("ctx.oracle_actions()")?;
                Ok(c.first_actions_under(truth, truth.initial()))
            },
        )
        .register_fn("to_string", describe_context)
        .register_fn("to_debug", describe_context);
}

fn describe_step(s: &mut ScriptStep) -> String {
    let observed = match s.step.observed {
        Some(true) => "locked",
        Some(false) => "free",
        None => "no observation",
    };
    format!(
        "Step(joint {}, {observed}, {} -> {})",
        s.step.joint,
        s.step.config_before.to_bits(s.n),
        s.step.config_after.to_bits(s.n)
    )
}

fn describe_context(c: &mut ScriptContext) -> String {
    format!(
        "Context(N = {}, step {}, at {})",
        c.n(),
        c.decision.step,
        c.config().to_bits(c.n())
    )
}
