//! The metrics under a belief model whose metric switches are not docs/model.md §4's (see
//! `belief/model.rs`): the study's split `kl_truth`, first-index `classified`, `correct` as the
//! classified count and `not_opened` as "locked in every configuration so far".

use super::Metrics;
use crate::belief::model::{ClassifiedTies, Correct, KlMetric, NotOpened, Ties};
use crate::belief::Belief;
use crate::config::Config;
use crate::history::EverOpen;
use crate::tie::tied;
use crate::truth::Truth;

/// The joints of `truth` that are free at `c`: those that would move with positive probability
/// (a latch of probability below 1 counts as free).
pub fn free_at(truth: &Truth, c: &Config) -> Config {
    Config::from_open((0..truth.n_joints()).map(|j| truth.lock_probability(j, c) < 1.0))
}

/// The metrics of `belief` under its model. `ever_free` holds the joints that were free in at
/// least one configuration so far (see [`free_at`]; `None` without a truth), which
/// `not_opened = never_free` counts from; without a truth it falls back to the open limits.
pub fn measure_under(
    belief: &Belief,
    truth: Option<&Truth>,
    config: &Config,
    ever_open: &EverOpen,
    ever_free: Option<&Config>,
) -> Metrics {
    let model = belief.model();
    let n = belief.n_joints();
    let mut m = super::measure(belief, truth, config, ever_open);
    if let Some(truth) = truth {
        if model.kl_metric == KlMetric::Split {
            m.kl_truth = Some(split_kl(belief, truth));
        }
        if model.classified_ties == ClassifiedTies::FirstIndex {
            m.classified = Some(first_index_classified(belief, truth, model.ties));
        }
        // `measure` took `correct` from the model's own predictive already.
        if model.correct == Correct::Classified {
            m.correct = m.classified;
        }
    }
    if let (NotOpened::NeverFree, Some(free)) = (model.not_opened, ever_free) {
        m.not_opened = (0..n).filter(|&j| !free.is_open(j)).count();
    }
    m
}

/// `Σ_j Σ_{k∈T_j} g ln(g / b_j(k))`, `g = 1/|T_j|`, `T_j` the true lockers of `j` (or `I`).
fn split_kl(belief: &Belief, truth: &Truth) -> f64 {
    let space = belief.space();
    let mut total = 0.0;
    for j in 0..belief.n_joints() {
        let lockers = truth.lockers(j);
        let log_post = belief.joint(j).log_posterior();
        let consistent = (0..space.len()).filter(|&h| space.consistent(h, lockers));
        let count = consistent.clone().count() as f64;
        let g = 1.0 / count;
        for h in consistent {
            total += g * (g.ln() - log_post[h]);
        }
    }
    total
}

/// Joints whose most probable hypothesis is consistent with the truth, the lowest index
/// winning a tie in the order lockers 0 … N−1, then `I` (ties by the model's rule).
fn first_index_classified(belief: &Belief, truth: &Truth, ties: Ties) -> f64 {
    let space = belief.space();
    let mut count = 0.0;
    for j in 0..belief.n_joints() {
        let post = belief.posterior(j);
        let best = post.iter().copied().fold(0.0, f64::max);
        let is_best = |h: usize| match ties {
            Ties::Tolerance => tied(post[h], best),
            Ties::Exact => post[h] == best,
        };
        // Engine indices: 0 = I, 1 + k = locker k; the study's order puts I last.
        let winner = (1..space.len()).chain([0]).find(|&h| is_best(h));
        if winner.is_some_and(|h| space.consistent(h, truth.lockers(j))) {
            count += 1.0;
        }
    }
    count
}
