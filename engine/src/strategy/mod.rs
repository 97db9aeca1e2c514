//! Exploration strategies (docs/model.md §3): the [`Strategy`] trait and the native reference
//! strategies.
//!
//! A strategy decides from what an explorer can know: the belief, the history, the box's public
//! description and its own generator — never the ground truth. (Policies given the truth are
//! bounds, kept apart in [`crate::bound`].) The native strategies are the fast path and the
//! cross-check for the shipped scripts: both are built from the same primitives
//! ([`choose_max`], [`untried`], the belief's hypothetical steps), so on the same seed they make
//! the same choices.

mod definitional;
mod expert;
mod lookahead;

use rand::Rng;
use thiserror::Error;

use crate::belief::model::Ties;
use crate::belief::Belief;
use crate::config::Config;
use crate::history::Step;
use crate::rng::TrialRng;
use crate::robot::BoxDescription;
use crate::tie::tied_with;

pub use expert::Expert;
pub use lookahead::{information_gain, Lookahead, LookaheadRule};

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

/// Names of the native strategies.
pub const NATIVE_STRATEGIES: &[&str] = &[
    "random",
    "expert",
    "minent",
    "maxce",
    "maxce2",
    "maxce2_full",
];

/// A native strategy by name.
pub fn native(name: &str) -> Option<Box<dyn Strategy + Send>> {
    Some(match name {
        "random" => Box::new(Random),
        "expert" => Box::new(Expert),
        "minent" => Box::new(Lookahead::new(LookaheadRule::MinEntropy)),
        "maxce" => Box::new(Lookahead::new(LookaheadRule::MaxCrossEntropy)),
        "maxce2" => Box::new(Lookahead::new(LookaheadRule::PseudoTwoStep)),
        "maxce2_full" => Box::new(Lookahead::new(LookaheadRule::FullTwoStep)),
        _ => return None,
    })
}

/// `random`: uniform over joints.
pub struct Random;

impl Strategy for Random {
    fn name(&self) -> &str {
        "random"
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

/// One of `candidates`, uniformly; draws from `rng` only when there is a choice.
pub fn choose_uniform(candidates: &[usize], rng: &mut TrialRng) -> usize {
    match candidates {
        [only] => *only,
        _ => candidates[rng.gen_range(0..candidates.len())],
    }
}

/// The index of the largest score; ties ([`crate::tie`]) broken uniformly by `rng`.
pub fn choose_max(scores: &[f64], rng: &mut TrialRng) -> usize {
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    choose_uniform(&tied_with(scores, best), rng)
}

/// [`choose_max`] under a belief model's tie rule: within the tolerance, or bit-equal.
pub fn choose_max_under(scores: &[f64], ties: Ties, rng: &mut TrialRng) -> usize {
    match ties {
        Ties::Tolerance => choose_max(scores, rng),
        Ties::Exact => {
            let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let tied: Vec<usize> = (0..scores.len()).filter(|&i| scores[i] == best).collect();
            choose_uniform(&tied, rng)
        }
    }
}

/// The index of the smallest score; ties broken uniformly by `rng`.
pub fn choose_min(scores: &[f64], rng: &mut TrialRng) -> usize {
    let best = scores.iter().copied().fold(f64::INFINITY, f64::min);
    choose_uniform(&tied_with(scores, best), rng)
}

/// Joints never tried: no locking observation of them yet (docs/model.md §3, untried first).
pub fn untried(belief: &Belief) -> Vec<usize> {
    (0..belief.n_joints())
        .filter(|&j| belief.joint(j).n_observations() == 0)
        .collect()
}

#[cfg(test)]
mod tests;
