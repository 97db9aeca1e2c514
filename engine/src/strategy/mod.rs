//! Exploration strategies (docs/model.md §3): the [`Strategy`] trait and the native reference
//! strategies.
//!
//! A strategy decides from what an explorer can know: the belief, the history, the box's public
//! description and its own generator — never the ground truth. (Policies given the truth are
//! bounds, kept apart in [`crate::bound`].) The native strategies are the fast path and the
//! cross-check for the shipped scripts: both are built from the same primitives (the
//! [`DecisionRule`], [`untried`], the belief's hypothetical steps), so on the same seed they
//! make the same choices. The native strategies are listed once, in [`catalogue`].

pub mod catalogue;
mod decision;
mod definitional;
mod expert;
mod lookahead;
pub(crate) mod plan;

use rand::Rng;
use thiserror::Error;

use crate::belief::Belief;
use crate::config::Config;
use crate::history::Step;
use crate::rng::TrialRng;
use crate::robot::BoxDescription;
use crate::tie::tied_with;

pub use decision::{choose_uniform, untried, DecisionRule, UntriedScores, INFINITE_BELOW};
pub use expert::Expert;
pub use lookahead::{information_gain, Lookahead, LookaheadRule};
pub use plan::{Plan, PlanParams, MAX_HORIZON, MAX_SAMPLES};

/// Everything a strategy may read when it decides.
pub struct DecisionContext<'a> {
    /// The current belief `b_t`.
    pub belief: &'a Belief,
    /// The current configuration `c_t`.
    pub config: Config,
    /// The step `t` (number of actions so far).
    pub step: usize,
    /// Every past action, oldest first.
    pub history: &'a [Step],
    /// The box's public description: joints (names, kinds, ranges, locations) and goals.
    pub description: &'a BoxDescription,
}

impl DecisionContext<'_> {
    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.belief.n_joints()
    }

    /// `‖p_i − p_k‖`.
    pub fn distance(&self, i: usize, k: usize) -> f64 {
        self.description.distance(i, k)
    }
}

/// Why a strategy could not decide.
#[derive(Debug, Error)]
pub enum StrategyError {
    /// A script failed; the message carries the file, line and column.
    #[error("{0}")]
    Script(String),
    /// A bound could not plan (its search ran out of budget).
    #[error("{0}")]
    Bound(String),
    /// A strategy returned something that is not a joint index.
    #[error("strategy {strategy:?} returned {value}, which is not a joint index (0 … {max})")]
    NotAJoint {
        /// The strategy's name.
        strategy: String,
        /// The offending value.
        value: String,
        /// The largest joint index.
        max: usize,
    },
}

/// Whether a policy explores from what it can know, or is a bound given the truth. One
/// definition, shared with the results files (their `role` column).
pub use lockbox_results::Role;

/// A strategy picks the next joint to actuate.
pub trait Strategy {
    /// The strategy's name as results files show it.
    fn name(&self) -> &str;

    /// Picks a joint. Random draws come from `rng`, the trial's generator. A strategy that
    /// scores the joints writes one score per joint into `scores` (for decision traces) and
    /// leaves it empty otherwise.
    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError>;

    /// The named parts of the last decision's scores, one list per joint (name, value, in name
    /// order), taken out: what a script's `fn score` returned beside its `score` when it
    /// returned a map (docs/results-format.md, `decisions.csv`). Empty for a strategy whose
    /// scores have no parts, as every native one; the trial asks only when it traces.
    fn take_components(&mut self) -> Vec<Components> {
        Vec::new()
    }
}

/// One joint's score components: (name, value) pairs in name order.
pub type Components = Vec<(String, f64)>;

/// A native strategy by name (one of [`catalogue::NATIVE`]), built for one trial.
pub fn native(name: &str) -> Option<Box<dyn Strategy + Send>> {
    Some(match catalogue::find(name)?.policy {
        catalogue::NativePolicy::Random => Box::new(Random),
        catalogue::NativePolicy::Expert => Box::new(Expert),
        catalogue::NativePolicy::Lookahead(rule) => Box::new(Lookahead::new(rule)),
        catalogue::NativePolicy::Plan => Box::new(Plan::new(PlanParams::default())),
    })
}

/// `random`: uniform over joints.
pub struct Random;

impl Strategy for Random {
    fn name(&self) -> &str {
        catalogue::name_of(catalogue::NativePolicy::Random)
    }
    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        _scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        Ok(rng.gen_range(0..ctx.n_joints()))
    }
}

/// The index of the largest score; ties ([`crate::tie`]) broken uniformly by `rng`.
pub fn choose_max(scores: &[f64], rng: &mut TrialRng) -> usize {
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    choose_uniform(&tied_with(scores, best), rng)
}

/// The index of the smallest score; ties broken uniformly by `rng`.
pub fn choose_min(scores: &[f64], rng: &mut TrialRng) -> usize {
    let best = scores.iter().copied().fold(f64::INFINITY, f64::min);
    choose_uniform(&tied_with(scores, best), rng)
}

#[cfg(test)]
mod tests;
