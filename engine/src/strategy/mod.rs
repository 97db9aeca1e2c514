//! Exploration strategies (SPEC §3): the [`Strategy`] trait and the native reference strategies.
//!
//! The native strategies are the fast path and the cross-check for the shipped scripts: both are
//! built from the same primitives ([`choose_max`], [`untried`], the belief's hypothetical steps),
//! so on the same seed they make the same choices.

mod expert;
mod lookahead;
mod oracle;

use rand::Rng;
use thiserror::Error;

use crate::belief::Belief;
use crate::config::Config;
use crate::history::Step;
use crate::metrics::TIE_TOLERANCE;
use crate::rng::TrialRng;
use crate::sim::Truth;

pub use expert::Expert;
pub use lookahead::{Lookahead, LookaheadRule};
pub use oracle::{first_actions, shortest_opening, Oracle};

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
    /// Joint locations `p_j`.
    pub locations: &'a [[f64; 2]],
    /// Joint names.
    pub names: &'a [String],
}

impl DecisionContext<'_> {
    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.belief.n_joints()
    }

    /// `‖p_i − p_k‖`.
    pub fn distance(&self, i: usize, k: usize) -> f64 {
        let (a, b) = (self.locations[i], self.locations[k]);
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
    }
}

/// Why a strategy could not decide.
#[derive(Debug, Error)]
pub enum StrategyError {
    /// A script failed; the message carries the file, line and column.
    #[error("{0}")]
    Script(String),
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
}

/// Names of the native strategies.
pub const NATIVE_STRATEGIES: &[&str] = &[
    "random",
    "expert",
    "minent",
    "maxce",
    "maxce2",
    "maxce2_full",
    "oracle",
];

/// A native strategy by name; `truth` is used only by `oracle`.
pub fn native(name: &str, truth: &Truth) -> Option<Box<dyn Strategy + Send>> {
    Some(match name {
        "random" => Box::new(Random),
        "expert" => Box::new(Expert),
        "minent" => Box::new(Lookahead::new(LookaheadRule::MinEntropy)),
        "maxce" => Box::new(Lookahead::new(LookaheadRule::MaxCrossEntropy)),
        "maxce2" => Box::new(Lookahead::new(LookaheadRule::PseudoTwoStep)),
        "maxce2_full" => Box::new(Lookahead::new(LookaheadRule::FullTwoStep)),
        "oracle" => Box::new(Oracle::new(truth.clone())),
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

/// Whether `a` and `b` are equal within the relative tie tolerance of SPEC §3.
pub fn tied(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= TIE_TOLERANCE * a.abs().max(b.abs())
}

/// The index of the largest score; ties (SPEC §3, relative 1e-12) broken uniformly by `rng`.
pub fn choose_max(scores: &[f64], rng: &mut TrialRng) -> usize {
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ties: Vec<usize> = (0..scores.len())
        .filter(|&j| tied(scores[j], best))
        .collect();
    choose_uniform(&ties, rng)
}

/// The index of the smallest score; ties broken uniformly by `rng`.
pub fn choose_min(scores: &[f64], rng: &mut TrialRng) -> usize {
    let best = scores.iter().copied().fold(f64::INFINITY, f64::min);
    let ties: Vec<usize> = (0..scores.len())
        .filter(|&j| tied(scores[j], best))
        .collect();
    choose_uniform(&ties, rng)
}

/// Joints never tried: no locking observation of them yet (SPEC §3, untried joints first).
pub fn untried(belief: &Belief) -> Vec<usize> {
    (0..belief.n_joints())
        .filter(|&j| belief.joint(j).n_observations() == 0)
        .collect()
}

#[cfg(test)]
mod tests;
