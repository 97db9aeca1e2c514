//! Script strategies behind the [`Strategy`] trait: a script's `fn select(ctx)` (a whole
//! policy) or `fn score(ctx, j)` (an acquisition function).
//!
//! A strategy script defines exactly one of the two. A score script's scores go through the
//! decision rule every native belief strategy goes through ([`DecisionRule`], built from the
//! belief model): under `untried = first`, while some joint has no reading, one of them
//! uniformly, with no scores — unless the script declares `fn untried_first() { false }`; under
//! `untried = infinite`, no untried rule, and the study's +∞ for uninformative scores if the
//! script declares `fn untried_infinite() { true }` (as native `maxce` has it). Otherwise
//! `score(ctx, j)` for every joint, each a finite number, and the best under the model's tie
//! rule with the trial's generator; every score is kept as the decision's trace. A script is a
//! strategy unless it declares itself a bound with `fn bound() { true }`: only a bound is given
//! the box's truth (for `ctx.oracle_actions()`).

use std::path::Path;
use std::sync::Arc;

use rhai::{Dynamic, Engine, Map, Position};

use super::kernel::Kernel;
use crate::history::Step;
use crate::rng::TrialRng;
use crate::robot::BoxDescription;
use crate::script::api::belief::ScriptBelief;
use crate::script::api::context::{lock, Decision, ScriptContext, TrialState};
use crate::script::convert::{describe, number};
use crate::script::errors::{ScriptError, ScriptLoadError};
use crate::script::host::engine::{self, defined_functions, Script, ScriptLimits};
use crate::script::host::load::SCORE_ALL;
use crate::script::host::locate;
use crate::script::output::{Moment, MomentGuard};
use crate::script::params::{self, Params};
use crate::strategy::{
    choose_uniform, Components, DecisionContext, DecisionRule, Role, Strategy, StrategyError,
    UntriedScores,
};
use crate::truth::Truth;

/// How a strategy script decides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decides {
    /// `fn select(ctx)` returns the joint.
    Select,
    /// `fn score(ctx, j)` scores each joint and the host takes the best.
    Score {
        /// What its scores say about untried joints, which decides how the model's untried rule
        /// applies (`fn untried_first()`, `fn untried_infinite()`).
        untried: UntriedScores,
    },
}

/// A strategy defined by a script.
///
/// Made for one trial: its `ctx.state` map lasts as long as the strategy does.
pub struct ScriptStrategy {
    script: Script,
    decides: Decides,
    name: String,
    limits: ScriptLimits,
    trial: Arc<TrialState>,
    role: Role,
    description: Arc<BoxDescription>,
    /// The address of the description last handed in (equal to `description`).
    described: usize,
    /// The trial's history so far, extended by the new steps at each decision.
    history: Arc<Vec<Step>>,
    /// A score script's `fn score` as a native expression, its parameters bound, when it is
    /// one ([`super::kernel`]).
    kernel: Option<Kernel>,
    /// The kernel's buffer of cells, kept across decisions.
    cells: Vec<usize>,
    /// The components of the last decision's scores (a `fn score` that returns a map), per
    /// joint; empty when it returned numbers.
    components: Vec<Components>,
}

impl ScriptStrategy {
    /// Loads the strategy script at `path` (compiled once per thread and file version) with its declared
    /// parameters. A script that declares itself a bound needs the truth before it runs: see
    /// [`ScriptStrategy::given_truth`].
    pub fn load(path: &Path, limits: &ScriptLimits) -> Result<ScriptStrategy, ScriptLoadError> {
        ScriptStrategy::load_with(path, &Params::new(), limits)
    }

    /// Loads the strategy script at `path` with parameters `given` (each one the script
    /// declares in `fn params()`).
    pub(crate) fn load_with(
        path: &Path,
        given: &Params,
        limits: &ScriptLimits,
    ) -> Result<ScriptStrategy, ScriptLoadError> {
        let script = engine::load(path, limits)?;
        let decides = decides(&script, limits)?;
        let role = if engine::declares_bound(&script, limits)? {
            Role::Bound
        } else {
            Role::Strategy
        };
        let params = params::of_script(&script, given, limits)?;
        let kernel = match decides {
            Decides::Score { .. } => Kernel::of_score(&script.ast).and_then(|k| k.bind(&params)),
            Decides::Select => None,
        };
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("script")
            .to_string();
        Ok(ScriptStrategy {
            script,
            decides,
            name,
            limits: *limits,
            trial: Arc::new(TrialState::new(None, params, *limits)),
            role,
            description: Arc::new(BoxDescription {
                joints: Vec::new(),
                goals: Vec::new(),
            }),
            described: 0,
            history: Arc::new(Vec::new()),
            kernel,
            cells: Vec::new(),
            components: Vec::new(),
        })
    }

    /// Whether the host evaluates this score script's `fn score` itself, as a native
    /// expression ([`super::kernel`]), rather than calling it in the interpreter.
    pub fn has_kernel(&self) -> bool {
        self.kernel.is_some()
    }

    /// This strategy with every score computed by the interpreter, never by a kernel: the
    /// reference the kernels are tested against.
    pub fn interpreted(mut self) -> ScriptStrategy {
        self.kernel = None;
        self
    }

    /// Whether the script is a strategy or declares itself a bound.
    pub fn role(&self) -> Role {
        self.role
    }

    /// How the script decides.
    pub fn decides(&self) -> Decides {
        self.decides
    }

    /// The parameters the script runs with (its defaults, overridden by those given).
    pub fn params(&self) -> &Map {
        &self.trial.params
    }

    /// This bound, planning under `truth` (`ctx.oracle_actions()`). Only for a script whose
    /// [`role`](Self::role) is [`Role::Bound`]: a strategy is never given the truth.
    pub fn given_truth(mut self, truth: &Truth) -> ScriptStrategy {
        debug_assert_eq!(self.role, Role::Bound, "only bounds see the truth");
        self.trial = Arc::new(TrialState::new(
            Some(truth.clone()),
            self.trial.params.clone(),
            self.limits,
        ));
        self
    }

    /// The context of one decision.
    fn context(&mut self, ctx: &DecisionContext) -> ScriptContext {
        // A trial hands the same description at every step: compare it only when it is not.
        let at = std::ptr::from_ref(ctx.description) as usize;
        if at != self.described && *self.description != *ctx.description {
            self.description = Arc::new(ctx.description.clone());
        }
        self.described = at;
        // A trial's history only grows: append what is new (checking the last known step).
        let known = self.history.len();
        let continues = ctx.history.len() >= known
            && (known == 0 || ctx.history[known - 1] == self.history[known - 1]);
        if continues {
            if ctx.history.len() > known {
                Arc::make_mut(&mut self.history).extend_from_slice(&ctx.history[known..]);
            }
        } else {
            self.history = Arc::new(ctx.history.to_vec());
        }
        let decision = Decision {
            belief: ScriptBelief::new(Arc::new(ctx.belief.clone()), ctx.config.clone()),
            step: ctx.step,
            history: self.history.clone(),
            description: self.description.clone(),
        };
        ScriptContext {
            decision: Arc::new(decision),
            trial: self.trial.clone(),
        }
    }

    /// Calls `fn select(ctx)`, or for a score script every joint's `fn score(ctx, j)` at once
    /// ([`SCORE_ALL`]: the limits then hold for the decision's scores together). A call stopped
    /// by a limit is run again from the same generator and state to find where. The trial's
    /// generator must be in the context already.
    fn call(&self, ctx: &ScriptContext, entry: &'static str) -> Result<Dynamic, StrategyError> {
        let run = |engine: &Engine, budget| self.script.call(engine, budget, entry, (ctx.clone(),));
        let saved = (
            lock(&self.trial.rng).clone(),
            lock(&self.trial.state).clone(),
        );
        let engine = engine::thread_engine(&self.limits);
        run(&engine, self.limits.time_limit()).map_err(|err| {
            let trace = locate::is_unpositioned_limit(&err).then(|| {
                *lock(&self.trial.rng) = saved.0;
                *lock(&self.trial.state) = saved.1;
                let budget = locate::rerun_budget(&self.limits);
                let mut trace =
                    locate::locate(&self.limits, |engine| run(engine, budget).map(|_| ()))?;
                if entry == SCORE_ALL && trace.calls.len() <= 1 {
                    // Stopped in the host's loop over the joints, between two scores: say
                    // `fn score`, not a line of the host's helper.
                    let (line, column) = self.script.position_of("score");
                    trace.position = Position::new(line as u16, column as u16);
                    trace.source = None;
                }
                Some(trace)
            });
            let err = ScriptError::from_eval_traced(
                &self.script.shown,
                &err,
                &self.limits,
                trace.flatten().as_ref(),
                true,
            );
            StrategyError::Script(err.to_string())
        })
    }

    /// Runs `f` with the trial's generator moved into the script's context (once per
    /// decision, however many calls it makes).
    fn with_rng<R>(&self, rng: &mut TrialRng, f: impl FnOnce(&Self) -> R) -> R {
        std::mem::swap(&mut *lock(&self.trial.rng), rng);
        let result = f(self);
        std::mem::swap(&mut *lock(&self.trial.rng), rng);
        result
    }

    /// A decision of `fn select(ctx)`: its joint, and the scores it passed to `ctx.argmax`.
    fn select_joint(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        let script_ctx = self.context(ctx);
        lock(&self.trial.scores).clear();
        let value = self.with_rng(rng, |s| s.call(&script_ctx, "select"))?;
        let n = ctx.n_joints();
        let joint = value
            .as_int()
            .ok()
            .and_then(|j| usize::try_from(j).ok())
            .filter(|&j| j < n);
        let Some(joint) = joint else {
            return Err(StrategyError::NotAJoint {
                strategy: self.script.label_of("select"),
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

    /// A decision of `fn score(ctx, j)` through the decision rule: the untried joints if the rule
    /// puts them first, else the best-scoring joint; every score goes into `scores`.
    fn best_scored(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
        untried: UntriedScores,
    ) -> Result<usize, StrategyError> {
        let rule = DecisionRule::new(ctx.belief.model(), untried);
        if let Some(untried) = rule.before_scoring(ctx.belief) {
            return Ok(choose_uniform(&untried, rng));
        }
        let start = scores.len();
        self.append_scores(ctx, rng, scores)?;
        rule.adjust(&mut scores[start..]);
        Ok(rule.choose(&scores[start..], rng))
    }

    /// Every joint's `fn score(ctx, j)` at `ctx`, appended to `scores`, without choosing and
    /// without the decision rule: the acquisition values a fit reads through the same rule
    /// (`fit`). Refused for a `fn select` script, which has no scores.
    pub fn score_all(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<(), StrategyError> {
        if self.decides == Decides::Select {
            return Err(StrategyError::Script(format!(
                "{} defines fn select(ctx), not fn score(ctx, j): it has no scores",
                self.script.shown
            )));
        }
        let _moment = MomentGuard::set(Moment::Step(ctx.step));
        self.append_scores(ctx, rng, scores)
    }

    /// Every joint's score, by the kernel if there is one, else the interpreter.
    fn append_scores(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<(), StrategyError> {
        if self.kernel_scores(ctx, scores)? {
            return Ok(());
        }
        let script_ctx = self.context(ctx);
        let values = self.with_rng(rng, |s| s.call(&script_ctx, SCORE_ALL))?;
        let values = values.into_array().unwrap_or_default();
        let values: Vec<f64> = values
            .iter()
            .enumerate()
            .map(|(j, value)| self.score_entry(j, value))
            .collect::<Result<_, _>>()?;
        if self.components.iter().all(Vec::is_empty) {
            self.components.clear();
        }
        if values.len() != ctx.n_joints() {
            return Err(StrategyError::Script(format!(
                "{}: scored {} joints of {}",
                self.script.label_of("score"),
                values.len(),
                ctx.n_joints()
            )));
        }
        scores.extend_from_slice(&values);
        Ok(())
    }

    /// Every joint's score by the kernel, appended to `scores`, if the script has one, the
    /// limits leave it room and it meets nothing the interpreter would refuse (`false`, and
    /// `scores` as it was: interpret the decision instead).
    fn kernel_scores(
        &mut self,
        ctx: &DecisionContext,
        scores: &mut Vec<f64>,
    ) -> Result<bool, StrategyError> {
        let Some(kernel) = &self.kernel else {
            return Ok(false);
        };
        let start = scores.len();
        if !kernel.fits(&self.limits, ctx.n_joints())
            || !kernel.score_all(ctx.belief, &ctx.config, &mut self.cells, scores)
        {
            return Ok(false);
        }
        let bad = scores[start..].iter().position(|x| !x.is_finite());
        if let Some(j) = bad {
            let err = self.score_value(j, &Dynamic::from(scores[start + j]));
            scores.truncate(start);
            return err.map(|_| false);
        }
        Ok(true)
    }

    /// Joint `j`'s score as `fn score` returned it: a finite number, or a map whose `score`
    /// entry is one and whose other entries, numbers too, are the score's components (kept
    /// for the trace in `self.components`, in name order).
    fn score_entry(&mut self, j: usize, value: &Dynamic) -> Result<f64, StrategyError> {
        if j == 0 {
            self.components.clear();
        }
        let Some(map) = value.read_lock::<Map>() else {
            self.components.push(Vec::new());
            return self.score_value(j, value);
        };
        let label = self.script.label_of("score");
        let Some(score) = map.get("score") else {
            let keys: Vec<&str> = map.keys().map(|k| k.as_str()).collect();
            return Err(StrategyError::Script(format!(
                "{label} returned a map without a `score` entry for joint {j} (keys: {}); a map \
                 must hold the number to maximise as `score`, e.g. #{{ score: kl, kl: kl }}",
                keys.join(", ")
            )));
        };
        let score = self.score_value(j, score)?;
        let mut parts = Vec::with_capacity(map.len() - 1);
        for (name, part) in map.iter().filter(|(name, _)| name.as_str() != "score") {
            if name.is_empty() || name.contains([';', '=', ',', '"', '\n']) {
                return Err(StrategyError::Script(format!(
                    "{label} returned a component named {name:?} for joint {j}; a component's \
                     name may not be empty nor hold `;`, `=`, `,`, quotes or line breaks (it is \
                     written as name=value in decisions.csv)"
                )));
            }
            match number(part) {
                Some(x) if x.is_finite() => parts.push((name.to_string(), x)),
                _ => {
                    return Err(StrategyError::Script(format!(
                        "{label} returned {} as component `{name}` for joint {j}; a component \
                         must be a finite number",
                        describe(part)
                    )))
                }
            }
        }
        self.components.push(parts);
        Ok(score)
    }

    /// Joint `j`'s score as a number, which must be finite.
    fn score_value(&self, j: usize, value: &Dynamic) -> Result<f64, StrategyError> {
        match number(value) {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(StrategyError::Script(format!(
                "{} returned {} for joint {j}; a score must be a finite number (an integer or \
                 a float, not NaN or infinite)",
                self.script.label_of("score"),
                describe(value)
            ))),
        }
    }
}

/// How `script` decides: it must define exactly one of `fn select(ctx)` and `fn score(ctx, j)`;
/// `fn untried_first()` and `fn untried_infinite()` (a score script's only) say how the model's
/// untried rule applies to its scores.
fn decides(script: &Script, limits: &ScriptLimits) -> Result<Decides, ScriptLoadError> {
    let select = script.defines("select", 1);
    let score = script.defines("score", 2);
    let entry_error = |at: &str, message: String| {
        let (line, column) = script.position_of(at);
        ScriptLoadError::Entry {
            path: script.shown.clone(),
            line,
            column,
            message,
        }
    };
    match (select, score) {
        (true, true) => Err(entry_error(
            "score",
            format!(
                "the script defines both fn select(ctx) (line {}) and fn score(ctx, j); a strategy \
                 defines exactly one: select to return the joint itself, score to return each \
                 joint's score and let the host take the best",
                script.position_of("select").0
            ),
        )),
        (false, false) => {
            let near = ["select", "score"]
                .into_iter()
                .find(|name| script.functions.contains_key(*name))
                .unwrap_or("select");
            let (line, column) = if script.functions.contains_key(near) {
                script.position_of(near)
            } else {
                (1, 1)
            };
            Err(ScriptLoadError::MissingEntry {
                path: script.shown.clone(),
                line,
                column,
                signature: "select(ctx)` (returning the joint) or `fn score(ctx, j)` (returning joint j's score)",
                role: "strategy",
                found: defined_functions(script),
            })
        }
        (true, false) => {
            for name in ["untried_first", "untried_infinite"] {
                if script.defines(name, 0) {
                    return Err(script.declaration_error(
                        name,
                        format!(
                            "only a score script has the host apply the untried rule; a select \
                             script applies it itself (or not): remove fn {name}()"
                        ),
                    ));
                }
            }
            Ok(Decides::Select)
        }
        (false, true) => {
            let first = engine::declared_flag(script, "untried_first", "true or false", limits)?;
            let infinite =
                engine::declared_flag(script, "untried_infinite", "true or false", limits)?;
            let untried = match (first.unwrap_or(true), infinite.unwrap_or(false)) {
                (true, false) => UntriedScores::Uninformative,
                (true, true) => UntriedScores::InfiniteWhenUninformative,
                (false, false) => UntriedScores::Valued,
                (false, true) => {
                    return Err(script.declaration_error(
                        "untried_infinite",
                        "fn untried_first() { false } says the scores value untried joints \
                         themselves, so there is no untried rule to make infinite: remove one of \
                         fn untried_first() and fn untried_infinite()"
                            .into(),
                    ))
                }
            };
            Ok(Decides::Score { untried })
        }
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
        let _moment = MomentGuard::set(Moment::Step(ctx.step));
        self.components.clear();
        match self.decides {
            Decides::Select => self.select_joint(ctx, rng, scores),
            Decides::Score { untried } => self.best_scored(ctx, rng, scores, untried),
        }
    }

    fn take_components(&mut self) -> Vec<Components> {
        std::mem::take(&mut self.components)
    }
}
