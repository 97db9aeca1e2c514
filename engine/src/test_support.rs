//! Fixtures shared by the unit tests.

use std::sync::Arc;

use crate::belief::prior::Uniform;
use crate::belief::{Belief, BetaPrior, HypothesisSpace, PriorContext};
use crate::config::Config;
use crate::layout::{JointKind, Layout, Limit};
use crate::location::Location;
use crate::robot::{BoxDescription, JointInfo};
use crate::truth::{DiscreteRule, Truth};

/// A chain of `n` joints, all closed: joint `i` is locked while joint `i − 1` is closed; the goal
/// is the last joint.
pub(crate) fn chain(n: usize) -> Truth {
    let rules = (1..n)
        .map(|i| DiscreteRule {
            locker: i - 1,
            target: i,
            engages_when_closed: true,
            engages_when_open: false,
            probability: 1.0,
            group: None,
        })
        .collect();
    Truth::new(n, rules, vec![n - 1], Config::CLOSED)
}

/// The prior context of `n` joints on a line, one unit apart.
pub(crate) fn line_context(n: usize) -> PriorContext {
    let line: Vec<[f64; 2]> = (0..n).map(|i| [i as f64, 0.0]).collect();
    PriorContext::new(description(&line))
}

/// A box of revolute joints at `locations` (0–90°, open at 90), the last joint the goal.
pub(crate) fn description(locations: &[[f64; 2]]) -> BoxDescription {
    let joints = locations
        .iter()
        .enumerate()
        .map(|(j, &[x, y])| JointInfo {
            name: format!("j{j}"),
            kind: JointKind::Revolute,
            location: Location::planar(x, y),
            limits: (0.0, 90.0),
            open: Limit::Hi,
        })
        .collect();
    BoxDescription {
        joints,
        goals: vec![locations.len() - 1],
    }
}

/// The uniform-prior belief over `n` joints before any observation.
pub(crate) fn uniform_belief(n: usize, beta: BetaPrior) -> Belief {
    Belief::new(
        Arc::new(HypothesisSpace::one_to_one(n)),
        beta,
        &mut Uniform,
        &line_context(n),
    )
    .unwrap()
}

/// One decision of [`play`]: the joint chosen, the scores written for it, whether it moved.
pub(crate) type Played = (usize, Vec<f64>, bool);

/// `strategy` acting `steps` times on the box `truth` describes, from `belief` and the
/// generator of `seed`, each outcome the truth's most likely one and each reading stored as
/// the belief's model says (before or after the action): a trial without the simulator's noise,
/// so that two policies compared meet the same outcomes for as long as they choose alike.
pub(crate) fn play(
    strategy: &mut dyn crate::strategy::Strategy,
    truth: &Truth,
    description: &BoxDescription,
    mut belief: Belief,
    seed: u64,
    steps: usize,
) -> Vec<Played> {
    use crate::belief::model::HistoryConfig;
    use crate::history::Step;
    let mut rng = crate::rng::rng_from_seed(seed);
    let mut config = truth.initial().clone();
    let mut history: Vec<Step> = Vec::new();
    let mut out = Vec::new();
    for t in 0..steps {
        let mut scores = Vec::new();
        let ctx = crate::strategy::DecisionContext {
            belief: &belief,
            config: config.clone(),
            step: t,
            history: &history,
            description,
        };
        let j = strategy.select(&ctx, &mut rng, &mut scores).unwrap();
        let locked = truth.is_locked(j, &config);
        let after = if locked {
            config.clone()
        } else {
            config.flipped(j)
        };
        let stored = match belief.model().history_config {
            HistoryConfig::Before => &config,
            HistoryConfig::After => &after,
        };
        belief.observe(j, stored, locked);
        history.push(Step {
            joint: j,
            config_before: config,
            config_after: after.clone(),
            observed: Some(locked),
            moved: !locked,
        });
        config = after;
        out.push((j, scores, !locked));
    }
    out
}

/// The shipped robot lockbox (`lockboxes/robot.toml`), the box most unit tests run trials on.
pub(crate) fn robot_layout() -> Layout {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../lockboxes/robot.toml");
    Layout::load(std::path::Path::new(path)).unwrap()
}
