//! `plan`: a belief-space planner that values both opening the box and learning its mechanism
//! (docs/model.md §3, *the planner*).
//!
//! Every shipped belief strategy is myopic in what it values: it scores what the next one or two
//! readings teach, never the configurations an action makes reachable, never the goal. `plan`
//! looks ahead by exact expectimax over the belief's closed-form hypothetical steps, to a shallow
//! horizon, and values a path by
//!
//! `KL(b ‖ b_leaf) − w · (actions while the goal is unopened + E_s d_s(leaf))`,
//!
//! the first term what maxce values (over the whole path), the second the expected number of
//! actions to open the goal: those taken within the horizon, then, beyond it, the *relaxed*
//! opening distance `d_s` of mechanisms `s` sampled from the leaf's belief. A goal five actions
//! away is therefore seen from a horizon of two. Once every goal has been open the second term is
//! constant and the planner only learns (a `maxce` over the horizon, the best action after each
//! outcome).
//!
//! *Sampled mechanisms.* A sample draws, for every joint, a hypothesis from its posterior and, for
//! each of that hypothesis's cells, whether the cell locks: a cell with readings when its
//! predictive is ≥ ½ (the oracle's rule for a latch), a cell without with its predictive
//! probability (`mechanism`). Its relaxed distance is what the oracle's A* heuristic computes
//! under a known mechanism (`bound::plan`): actions needed if a joint, once at a limit, counted
//! as being at both; a sample under which the goal never opens is charged `unreachable · N`.
//! The uniforms behind the samples are drawn once per decision from the trial's generator
//! and shared by every leaf (common random numbers), so two leaves differ only by what their
//! beliefs differ in, and a joint's sample is redrawn at a leaf only when a step on the path
//! changed that joint's belief. Nothing is allocated per hypothesis or per node once the scratch
//! is warm.
//!
//! *Open first, learn after.* A trial runs a fixed number of actions, so opening early costs
//! nothing in learning: the planner values the goal strongly (`w = 5` nats an action) until
//! every goal has been open, then only information. While the goal is unopened the outcomes of
//! a step are weighed as the samples weigh them — a cell with readings deterministic — so that
//! trying a joint again where it locked, which the Beta predictive gives a small chance of
//! moving, is worth nothing towards the goal (it was the planner's main waste of actions).
//!
//! *Its own prior.* The opening is planned with the trial's readings under a prior and a Beta
//! prior of the planner's own (`planning_belief`): the trial's prior to the power `τ` (by
//! default 0: uniform, whatever the trial's), the hypotheses under which no other joint locks
//! `j` (`I`, `j` itself) weighed by `σ` (0.1: a box built to be opened rarely holds a joint
//! locked for good), a nearness factor moved among the lockers only (`λ` = 3), and the cells'
//! Beta prior `(α(1 − o), α(1 + o))` (`o` = 0.8: a cell without readings is probably free).
//! Without these almost every sampled mechanism of a reference chain is one under which the
//! goal never opens (an untested cell locked, two neighbours locking each other shut), every
//! leaf is charged alike, and the goal term stops guiding: it took a median of 14 actions to
//! open, against 9 with them. While the goal is unopened the whole look-ahead, its KL term
//! included, runs on this planning belief; once it is open, on the trial's own belief, whose
//! `kl_truth` is measured, `learning_horizon` actions deep.
//!
//! *Budget.* `budget` caps the belief nodes of one decision's tree: the planner plans to the
//! deepest horizon up to `horizon` whose full tree, `Σ_d (2N)^d` nodes, fits — a count, not a
//! time, so the decision is the same on any machine and under any load.
//!
//! *Belief models.* Under the 1-to-1 model and parent sets (`parents = 2`, 3) alike it plans
//! with the belief's own hypothesis space: a sample's hypothesis is a parent set, its cells
//! the parents' configurations. Under a model whose steps are not docs/model.md's (the study's)
//! it looks ahead with the exact model's closed-form steps: from the current belief once the
//! goal is open, and while it is not from its own planning belief, the trial's readings replayed
//! under the exact model (the study's α kept); the model decides where the trial's belief stands
//! after each real reading.
//!
//! The planner reads only its [`DecisionContext`] (belief, configuration, history and the box's
//! public description, whose goals it opens); it is never given the truth.

use rand::Rng as _;

use super::catalogue::{self, NativePolicy};
use super::decision::{DecisionRule, UntriedScores};
use super::{DecisionContext, Strategy, StrategyError};
use crate::belief::{Belief, BetaPrior, JointBelief};
use crate::config::Config;
use crate::history::{start_of, EverOpen};
use crate::rng::TrialRng;

mod mechanism;

pub(crate) use mechanism::{
    map_joint, planned_locked, relaxed_distance, sample_joint, Sampled, UNIFORMS_PER_JOINT,
};

/// The planner's parameters (`--param horizon=2`, or `params = { weight = … }` in a sweep).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanParams {
    /// Actions looked ahead while some goal has never been open, 1 … [`MAX_HORIZON`].
    pub horizon: usize,
    /// Actions looked ahead once every goal has been open (learning only, no samples, so a
    /// deeper tree costs less), 1 … [`MAX_HORIZON`].
    pub learning_horizon: usize,
    /// `w`: nats of information one action towards the goal is worth (0: learning only).
    pub weight: f64,
    /// Mechanisms sampled from the belief per decision for the distance beyond the horizon.
    pub samples: usize,
    /// Most belief nodes one decision's tree may have; the horizon shrinks to fit.
    pub budget: usize,
    /// `λ`: how much nearer lockers are favoured when mechanisms are sampled (0: the belief's
    /// own posterior). A hypothesis's posterior weight is multiplied by
    /// `Π_k (d_min / ‖p_j − p_k‖)^λ` over its parents `k ≠ j`.
    pub locality: f64,
    /// The distance charged, in multiples of `N`, for a sampled mechanism under which the goal
    /// can never be opened from the leaf.
    pub unreachable: f64,
    /// `τ`: how far the planner trusts the trial's prior while the goal is unopened: it plans
    /// with the readings under the prior `π_j(h)^τ · nearness` (0: its own, uniform times
    /// nearness; 1: the trial's).
    pub trust: f64,
    /// `σ`: the planning prior's weight, against a lock by another joint, of the hypotheses
    /// under which no other joint locks `j` (`I`, `j` itself): a joint of them that read locked
    /// stays locked for good, which a box built to be opened rarely has (1: the weight `π^τ`
    /// gives them).
    pub stuck: f64,
    /// `o`: how much the planning belief expects a cell without readings to be free: its Beta
    /// prior is `(α(1 − o), α(1 + o))`, so such a cell locks with `(1 − o)/2` (0: the trial's
    /// symmetric prior, ½).
    pub optimism: f64,
}

/// Deepest look-ahead `horizon` may ask for.
pub const MAX_HORIZON: usize = 4;

/// Most samples `samples` may ask for.
pub const MAX_SAMPLES: usize = 1024;

impl Default for PlanParams {
    fn default() -> PlanParams {
        PlanParams {
            horizon: 2,
            learning_horizon: 3,
            weight: 5.0,
            samples: 16,
            budget: 4000,
            locality: 3.0,
            unreachable: 1.0,
            trust: 0.0,
            stuck: 0.1,
            optimism: 0.8,
        }
    }
}

impl PlanParams {
    /// The parameter names, in name order, for messages.
    pub const NAMES: &'static str =
        "budget, horizon, learning_horizon, locality, optimism, samples, stuck, trust, unreachable, weight";

    /// Sets parameter `key` to `value`, or says what is wrong and what it takes.
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), String> {
        let whole = |max: usize| -> Result<usize, String> {
            if value.fract() == 0.0 && value >= 1.0 && value <= max as f64 {
                Ok(value as usize)
            } else {
                Err(format!(
                    "`{key}` must be a whole number from 1 to {max}, got {value}"
                ))
            }
        };
        match key {
            "horizon" => self.horizon = whole(MAX_HORIZON)?,
            "learning_horizon" => self.learning_horizon = whole(MAX_HORIZON)?,
            "samples" => self.samples = whole(MAX_SAMPLES)?,
            "budget" => self.budget = whole(100_000_000)?,
            "weight" if value.is_finite() && value >= 0.0 => self.weight = value,
            "weight" => return Err(format!("`weight` must be a number ≥ 0, got {value}")),
            "locality" if value.is_finite() && value >= 0.0 => self.locality = value,
            "locality" => return Err(format!("`locality` must be a number ≥ 0, got {value}")),
            "unreachable" if value.is_finite() && value >= 0.0 => self.unreachable = value,
            "unreachable" => {
                return Err(format!("`unreachable` must be a number ≥ 0, got {value}"))
            }
            "trust" if (0.0..=1.0).contains(&value) => self.trust = value,
            "trust" => return Err(format!("`trust` must be a number from 0 to 1, got {value}")),
            "stuck" if (0.0..=1.0).contains(&value) => self.stuck = value,
            "stuck" => return Err(format!("`stuck` must be a number from 0 to 1, got {value}")),
            "optimism" if (0.0..1.0).contains(&value) => self.optimism = value,
            "optimism" => {
                return Err(format!(
                    "`optimism` must be a number from 0 up to (not including) 1, got {value}"
                ))
            }
            _ => {
                return Err(format!(
                    "`{key}` is not one of its parameters; it takes {}",
                    PlanParams::NAMES
                ))
            }
        }
        Ok(())
    }

    /// Whether it plans the opening with a prior of its own rather than the trial's belief.
    pub fn own_prior(&self) -> bool {
        self.trust != 1.0 || self.locality > 0.0 || self.stuck != 1.0 || self.optimism != 0.0
    }

    /// The horizon planned to for `n` joints while the goal is unopened: the deepest up to
    /// `horizon` whose full tree of `Σ_{d ≤ D} (2N)^d` belief nodes fits the budget, and at
    /// least 1.
    pub fn depth_for(&self, n: usize) -> usize {
        self.fitting(self.horizon, n)
    }

    /// The horizon planned to for `n` joints once every goal has been open: the same for
    /// `learning_horizon`.
    pub fn learning_depth_for(&self, n: usize) -> usize {
        self.fitting(self.learning_horizon, n)
    }

    /// The deepest horizon up to `horizon` whose tree fits the budget, and at least 1.
    fn fitting(&self, horizon: usize, n: usize) -> usize {
        let branching = 2 * n.max(1);
        let mut nodes = 0usize;
        let mut level = 1usize;
        let mut depth = 0;
        while depth < horizon {
            level = level.saturating_mul(branching);
            nodes = nodes.saturating_add(level);
            if nodes > self.budget && depth >= 1 {
                break;
            }
            depth += 1;
        }
        depth.max(1)
    }
}

/// A node of the look-ahead: what the path so far leaves.
struct Node {
    config: Config,
    /// The goal joints that have been open, on the real history or the path.
    opened: Config,
    /// Whether every goal has been open.
    solved: bool,
}

/// The `plan` strategy, with its scratch (no allocation per node once warmed up).
pub struct Plan {
    params: PlanParams,
    /// The goals, as a joint set.
    goals: Config,
    /// Per depth of the path: the joint its step changed and that joint's belief after it.
    path: Vec<(usize, JointBelief)>,
    /// Uniforms of the samples: per sample and joint, one for the hypothesis and
    /// [`UNIFORMS_PER_JOINT`] − 1 for the cells.
    uniforms: Vec<f64>,
    /// Per sample and joint, the mechanism sampled from the root belief.
    root_samples: Vec<Sampled>,
    /// Per sample, the joints the path changed and their mechanisms sampled at the leaf.
    leaf_samples: Vec<Sampled>,
    /// Per joint, the relaxed actions until it can be at its closed and its open limit.
    level: Vec<[u32; 2]>,
}

impl Plan {
    /// A planner with `params`.
    pub fn new(params: PlanParams) -> Plan {
        Plan {
            params,
            goals: Config::CLOSED,
            path: Vec::new(),
            uniforms: Vec::new(),
            root_samples: Vec::new(),
            leaf_samples: Vec::new(),
            level: Vec::new(),
        }
    }

    /// Its parameters.
    pub fn params(&self) -> &PlanParams {
        &self.params
    }

    /// Every joint's value under the planner: the expected value of acting on it first and
    /// planning the best actions after each outcome. `rng` gives the samples' uniforms (drawn
    /// only while some goal has never been open).
    pub fn score_all(&mut self, ctx: &DecisionContext, rng: &mut TrialRng, scores: &mut Vec<f64>) {
        let belief = ctx.belief;
        let n = belief.n_joints();
        self.goals = ctx
            .description
            .goals
            .iter()
            .fold(Config::CLOSED, |set, &g| set.with(g, true));
        let ever = EverOpen::after(&start_of(ctx.history, &ctx.config), ctx.history);
        let opened = ever.as_config().intersection(&self.goals);
        let root = Node {
            solved: opened == self.goals,
            opened,
            config: ctx.config.clone(),
        };
        let depth = if root.solved {
            self.params.learning_depth_for(n)
        } else {
            self.params.depth_for(n)
        };
        if self.path.len() < depth {
            self.path
                .resize_with(depth, || (0, belief.joint(0).clone()));
        }
        // While the goal is unopened the planner plans with its own prior when it has one.
        let own;
        let belief = if !root.solved && self.params.weight > 0.0 {
            let planning = if self.params.own_prior() {
                own = planning_belief(ctx, &self.params);
                &own
            } else {
                belief
            };
            self.draw_samples(planning, rng);
            planning
        } else {
            belief
        };
        scores.clear();
        for j in 0..n {
            scores.push(self.action_value(belief, &root, j, 0, depth));
        }
    }

    /// Draws the samples' uniforms and the root belief's mechanisms.
    fn draw_samples(&mut self, belief: &Belief, rng: &mut TrialRng) {
        let n = belief.n_joints();
        let s = self.params.samples;
        self.uniforms.clear();
        self.uniforms
            .extend((0..s * n * UNIFORMS_PER_JOINT).map(|_| rng.gen::<f64>()));
        self.root_samples.clear();
        for sample in 0..s {
            for j in 0..n {
                let u =
                    &self.uniforms[(sample * n + j) * UNIFORMS_PER_JOINT..][..UNIFORMS_PER_JOINT];
                self.root_samples
                    .push(sample_joint(belief, belief.joint(j), u));
            }
        }
    }

    /// `Q(node, j)`: the expected value of acting on `j` at `node`, `d` steps into the path,
    /// then acting best to the horizon `depth`.
    fn action_value(
        &mut self,
        root: &Belief,
        node: &Node,
        j: usize,
        d: usize,
        depth: usize,
    ) -> f64 {
        let space = root.space();
        let from = self.belief_at(root, j, d);
        let sums = from.step_sums(root.joint(j), |h| space.cell_index(h, &node.config));
        let score = sums.score();
        let cost = if node.solved { 0.0 } else { self.params.weight };
        // While the goal is unopened, the outcomes are weighed as the sampled mechanisms weigh
        // them (cells with readings deterministic).
        let p = if node.solved || self.params.weight == 0.0 {
            score.p
        } else {
            let locked = planned_locked(root, from, &node.config);
            [1.0 - locked, locked]
        };
        let mut value = 0.0;
        for locked in [false, true] {
            let p = p[locked as usize];
            if p <= 0.0 {
                continue;
            }
            let child = if locked {
                Node {
                    config: node.config.clone(),
                    opened: node.opened.clone(),
                    solved: node.solved,
                }
            } else {
                let config = node.config.flipped(j);
                let opened = node.opened.union(&config.intersection(&self.goals));
                Node {
                    solved: opened == self.goals,
                    opened,
                    config,
                }
            };
            // The step's belief of `j`, kept at this depth for the rest of the path.
            let (before, rest) = self.path.split_at_mut(d);
            let from = before
                .iter()
                .rev()
                .find(|(k, _)| *k == j)
                .map_or(root.joint(j), |(_, b)| b);
            let slot = &mut rest[0];
            slot.0 = j;
            slot.1.copy_from(from);
            slot.1.update(space, root.beta(), &node.config, locked);
            let after = if d + 1 == depth {
                self.leaf_value(root, &child, d + 1)
            } else {
                (0..root.n_joints())
                    .map(|j2| self.action_value(root, &child, j2, d + 1, depth))
                    .fold(f64::NEG_INFINITY, f64::max)
            };
            value += p * (score.kl[locked as usize] - cost + after);
        }
        value
    }

    /// Joint `j`'s belief `d` steps into the path.
    fn belief_at<'a>(&'a self, root: &'a Belief, j: usize, d: usize) -> &'a JointBelief {
        self.path[..d]
            .iter()
            .rev()
            .find(|(k, _)| *k == j)
            .map_or(root.joint(j), |(_, b)| b)
    }

    /// The value beyond the horizon of a path of `d` steps ending at `node`: `−w` times the
    /// mean relaxed distance to open the goal over the sampled mechanisms (0 once solved).
    fn leaf_value(&mut self, root: &Belief, node: &Node, d: usize) -> f64 {
        if node.solved || self.params.weight == 0.0 {
            return 0.0;
        }
        let n = root.n_joints();
        let cap = self.params.unreachable * n as f64;
        let mut total = 0.0;
        for sample in 0..self.params.samples {
            // The joints the path changed get their mechanism redrawn from their leaf belief
            // with the sample's own uniforms.
            self.leaf_samples.clear();
            for step in 0..d {
                let j = self.path[step].0;
                if self.path[step + 1..d].iter().any(|(k, _)| *k == j) {
                    self.leaf_samples.push(Sampled::default());
                    continue; // a later step changed it again: that one counts
                }
                let u =
                    &self.uniforms[(sample * n + j) * UNIFORMS_PER_JOINT..][..UNIFORMS_PER_JOINT];
                self.leaf_samples
                    .push(sample_joint(root, &self.path[step].1, u));
            }
            total += self
                .relaxed_distance(root, node, sample, d)
                .map_or(cap, f64::from);
        }
        -self.params.weight * total / self.params.samples as f64
    }

    /// Joint `j`'s mechanism in `sample` at the leaf of a path of `d` steps.
    fn sampled(&self, sample: usize, n: usize, j: usize, d: usize) -> Sampled {
        for step in (0..d).rev() {
            if self.path[step].0 == j {
                return self.leaf_samples[step];
            }
        }
        self.root_samples[sample * n + j]
    }

    /// The relaxed opening distance of `sample`'s mechanism from `node` (see the module doc);
    /// `None` when the goal never opens under it.
    fn relaxed_distance(
        &mut self,
        root: &Belief,
        node: &Node,
        sample: usize,
        d: usize,
    ) -> Option<u32> {
        let n = root.n_joints();
        let mut level = std::mem::take(&mut self.level);
        let distance = relaxed_distance(
            root,
            |j| self.sampled(sample, n, j, d),
            &node.config,
            &self.goals,
            &node.opened,
            &mut level,
        );
        self.level = level;
        distance
    }
}

/// The belief the planner plans an opening with: the trial's readings (at the configuration
/// before each action, as §2 stores them) under its own prior, normalised, the Beta prior
/// `(α(1 − o), α(1 + o))` and the exact model. The prior of hypothesis `h` of joint `j` is
/// `π_j(h)^τ · σ` when no joint other than `j` is in `h` (`I`, `j` itself), and otherwise
/// `π_j(h)^τ · ν(h) / ν̄`, with the nearness `ν(h) = Π_{k ∈ h, k ≠ j} (d_min / ‖p_j − p_k‖)^λ`
/// and `ν̄` its mean over those hypotheses: nearness moves weight among the lockers only, never
/// onto `I`, whose lock (once read) is for good.
pub(crate) fn planning_belief(ctx: &DecisionContext, params: &PlanParams) -> Belief {
    let belief = ctx.belief;
    let n = belief.n_joints();
    let hypotheses = belief.space().hypotheses();
    let priors = (0..n)
        .map(|j| {
            let nearest = (0..n)
                .filter(|&k| k != j)
                .map(|k| ctx.distance(j, k))
                .fold(f64::INFINITY, f64::min);
            // Per hypothesis: whether another joint is in it, and its nearness.
            let nearness: Vec<Option<f64>> = hypotheses
                .iter()
                .map(|h| {
                    let others = h.parents().iter().filter(|&&k| k as usize != j);
                    others.clone().next()?;
                    Some(others.fold(1.0, |w, &k| {
                        let d = ctx.distance(j, k as usize);
                        if params.locality > 0.0 && d > 0.0 {
                            w * (nearest / d).powf(params.locality)
                        } else {
                            w
                        }
                    }))
                })
                .collect();
            let (sum, count) = nearness
                .iter()
                .flatten()
                .fold((0.0, 0usize), |(s, c), v| (s + v, c + 1));
            let mean = if count > 0 { sum / count as f64 } else { 1.0 };
            let mut weights: Vec<f64> = nearness
                .iter()
                .zip(belief.prior(j))
                .map(|(near, &p)| {
                    let w = if params.trust == 1.0 {
                        p
                    } else {
                        p.powf(params.trust)
                    };
                    w * near.map_or(params.stuck, |v| v / mean)
                })
                .collect();
            let total: f64 = weights.iter().sum();
            weights.iter_mut().for_each(|w| *w /= total);
            weights
        })
        .collect();
    let alpha = belief.beta().alpha;
    let beta = BetaPrior {
        alpha: alpha * (1.0 - params.optimism),
        beta: alpha * (1.0 + params.optimism),
    };
    let mut own = belief.with_priors(priors, beta);
    for step in ctx.history {
        if let Some(locked) = step.observed {
            own.observe(step.joint, &step.config_before, locked);
        }
    }
    own
}

impl Strategy for Plan {
    fn name(&self) -> &str {
        catalogue::name_of(NativePolicy::Plan)
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        self.score_all(ctx, rng, scores);
        // The planner values untried joints itself (what trying them reaches): no untried rule.
        let rule = DecisionRule::new(ctx.belief.model(), UntriedScores::Valued);
        Ok(rule.choose(scores, rng))
    }
}

#[cfg(test)]
mod tests;
