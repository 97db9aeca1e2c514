//! Script strategies: a script's `fn select(ctx)` behind the [`Strategy`] trait.
//!
//! A script is a strategy unless it declares itself a bound with `fn bound() { true }`: only a
//! bound is given the box's truth (for `ctx.oracle_actions()`), and results label it `bound`.

use std::path::Path;
use std::sync::Arc;

use rhai::{CallFnOptions, Dynamic, Scope};

use super::belief::ScriptBelief;
use super::context::{lock, Decision, ScriptContext, TrialState};
use super::convert::describe;
use super::engine::{self, Entry, Script, ScriptLimits};
use super::errors::{ScriptError, ScriptLoadError};
use super::locate;
use crate::history::Step;
use crate::rng::TrialRng;
use crate::robot::BoxDescription;
use crate::strategy::{DecisionContext, Role, Strategy, StrategyError};
use crate::truth::Truth;

/// What a strategy script must define.
pub(crate) const SELECT: Entry = Entry {
    name: "select",
    params: 1,
    signature: "select(ctx)",
    role: "strategy",
};

/// A strategy defined by a script's `fn select(ctx)`.
///
/// Made for one trial: its `ctx.state` map lasts as long as the strategy does.
pub struct ScriptStrategy {
    script: Script,
    name: String,
    limits: ScriptLimits,
    trial: Arc<TrialState>,
    role: Role,
    description: Arc<BoxDescription>,
    names: Arc<Vec<String>>,
    /// The trial's history so far, extended by the new steps at each decision.
    history: Arc<Vec<Step>>,
}

impl ScriptStrategy {
    /// Loads the strategy script at `path` (compiled once per thread). A script that declares
    /// itself a bound needs the truth before it runs: see [`ScriptStrategy::given_truth`].
    pub fn load(path: &Path, limits: &ScriptLimits) -> Result<ScriptStrategy, ScriptLoadError> {
        let script = engine::load(path, limits, &SELECT)?;
        let role = if engine::declares_bound(&script, limits)? {
            Role::Bound
        } else {
            Role::Strategy
        };
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("script")
            .to_string();
        Ok(ScriptStrategy {
            script,
            name,
            limits: *limits,
            trial: Arc::new(TrialState::new(None)),
            role,
            description: Arc::new(BoxDescription {
                joints: Vec::new(),
                goals: Vec::new(),
            }),
            names: Arc::new(Vec::new()),
            history: Arc::new(Vec::new()),
        })
    }

    /// Whether the script is a strategy or declares itself a bound.
    pub fn role(&self) -> Role {
        self.role
    }

    /// This bound, planning under `truth` (`ctx.oracle_actions()`). Only for a script whose
    /// [`role`](Self::role) is [`Role::Bound`]: a strategy is never given the truth.
    pub fn given_truth(mut self, truth: &Truth) -> ScriptStrategy {
        debug_assert_eq!(self.role, Role::Bound, "only bounds see the truth");
        self.trial = Arc::new(TrialState::new(Some(truth.clone())));
        self
    }

    /// The context of one decision.
    fn context(&mut self, ctx: &DecisionContext) -> ScriptContext {
        if *self.description != *ctx.description {
            self.description = Arc::new(ctx.description.clone());
            self.names = Arc::new(ctx.description.names());
        }
        // A trial's history only grows: append what is new (checking the last known step).
        let known = self.history.len();
        let continues = ctx.history.len() >= known
            && (known == 0 || ctx.history[known - 1] == self.history[known - 1]);
        if continues {
            Arc::make_mut(&mut self.history).extend_from_slice(&ctx.history[known..]);
        } else {
            self.history = Arc::new(ctx.history.to_vec());
        }
        let decision = Decision {
            belief: ScriptBelief::new(Arc::new(ctx.belief.clone()), ctx.config),
            step: ctx.step,
            history: self.history.clone(),
            description: self.description.clone(),
            names: self.names.clone(),
        };
        ScriptContext {
            decision: Arc::new(decision),
            trial: self.trial.clone(),
        }
    }

    /// Runs `select` with the trial's generator moved into the context for the call. A call
    /// stopped by a limit is run again from the same generator and state to find where.
    fn call(&mut self, ctx: &DecisionContext, rng: &mut TrialRng) -> Result<Dynamic, ScriptError> {
        let script_ctx = self.context(ctx);
        let ast = self.script.ast.clone();
        let run = |engine: &rhai::Engine| {
            let options = CallFnOptions::new().eval_ast(false);
            engine.call_fn_with_options::<Dynamic>(
                options,
                &mut Scope::new(),
                &ast,
                SELECT.name,
                (script_ctx.clone(),),
            )
        };
        lock(&self.trial.scores).clear();
        std::mem::swap(&mut *lock(&self.trial.rng), rng);
        let saved = (
            lock(&self.trial.rng).clone(),
            lock(&self.trial.state).clone(),
        );
        let result = run(&engine::thread_engine(&self.limits));
        let result = result.map_err(|err| {
            let trace = locate::is_unpositioned_limit(&err).then(|| {
                *lock(&self.trial.rng) = saved.0;
                *lock(&self.trial.state) = saved.1;
                locate::locate(&self.limits, |engine| run(engine).map(|_| ()))
            });
            ScriptError::from_eval_traced(
                &self.script.shown,
                &err,
                &self.limits,
                trace.flatten().as_ref(),
                true,
            )
        });
        std::mem::swap(&mut *lock(&self.trial.rng), rng);
        result
    }
}

impl Strategy for ScriptStrategy {
    fn name(&self) -> &str {
        &self.name
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        let value = self
            .call(ctx, rng)
            .map_err(|err| StrategyError::Script(err.to_string()))?;
        let n = ctx.n_joints();
        let joint = value
            .as_int()
            .ok()
            .and_then(|j| usize::try_from(j).ok())
            .filter(|&j| j < n);
        let Some(joint) = joint else {
            return Err(StrategyError::NotAJoint {
                strategy: self.script.entry_label(&SELECT),
                value: describe(&value),
                max: n - 1,
            });
        };
        let recorded = lock(&self.trial.scores);
        if recorded.len() == n {
            scores.extend_from_slice(&recorded);
        }
        Ok(joint)
    }
}
