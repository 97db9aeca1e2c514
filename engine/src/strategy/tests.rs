//! Strategy tests: tie-breaking, the zero-information start, the expert by hand.

use super::*;
use crate::belief::BetaPrior;
use crate::rng::rng_from_seed;
use crate::test_support::{chain, description};
use crate::tie::tied;
use crate::truth::Truth;

fn uniform(n: usize) -> Belief {
    crate::test_support::uniform_belief(n, BetaPrior::default())
}

#[test]
fn ties_are_relative_and_broken_uniformly() {
    assert!(tied(1.0, 1.0 + 1e-13));
    assert!(!tied(1.0, 1.0 + 1e-10));
    assert!(tied(0.0, 0.0));
    let mut rng = rng_from_seed(5);
    let mut counts = [0usize; 3];
    for _ in 0..3000 {
        counts[choose_max(&[0.5, 0.5, 0.2], &mut rng)] += 1;
    }
    assert_eq!(counts[2], 0);
    assert!(counts[0] > 1300 && counts[1] > 1300, "{counts:?}");
    assert_eq!(choose_min(&[0.5, 0.1, 0.2], &mut rng), 1);
}

#[test]
fn before_anything_moved_every_expected_information_is_exactly_zero() {
    let belief = uniform(5);
    for rule in [LookaheadRule::MinEntropy, LookaheadRule::MaxCrossEntropy] {
        let mut s = Lookahead::new(rule);
        let mut scores = Vec::new();
        s.score_all(&belief, Config::CLOSED, &mut scores);
        assert_eq!(scores, vec![0.0; 5], "{rule:?}");
    }
    // Two steps can learn (the second try of the same joint lands in a used cell), but by
    // symmetry every first action scores the same: a tie again.
    for rule in [LookaheadRule::PseudoTwoStep, LookaheadRule::FullTwoStep] {
        let mut scores = Vec::new();
        Lookahead::new(rule).score_all(&belief, Config::CLOSED, &mut scores);
        assert!(
            scores[0] > 0.0 && scores.iter().all(|&s| s == scores[0]),
            "{rule:?}: {scores:?}"
        );
    }
    // With no untried rule, maxce then chooses by tie-breaking: every joint gets picked.
    let mut rng = rng_from_seed(9);
    let mut seen = [false; 5];
    for _ in 0..200 {
        seen[choose_max(&[0.0; 5], &mut rng)] = true;
    }
    assert!(seen.iter().all(|&s| s));
}

#[test]
fn one_step_scores_match_the_outcomes_api() {
    // The native fast path must equal the formula built from Belief::outcomes and whole KL.
    let mut b = uniform(4);
    let c = Config(0b0001);
    b.observe(0, Config(0), false);
    b.observe(1, Config(0), true);
    b.observe(1, c, false);
    b.observe(2, Config(0b0011), true);
    let mut scores = Vec::new();
    Lookahead::new(LookaheadRule::MaxCrossEntropy).score_all(&b, Config(0b0011), &mut scores);
    for (j, score) in scores.iter().enumerate() {
        let expected: f64 = b
            .outcomes(j, Config(0b0011))
            .iter()
            .map(|o| o.probability * b.kl(&o.belief))
            .sum();
        assert_eq!(*score, expected, "joint {j}");
    }
    Lookahead::new(LookaheadRule::FullTwoStep).score_all(&b, Config(0b0011), &mut scores);
    for (j, score) in scores.iter().enumerate() {
        let mut expected = 0.0;
        for o1 in b.outcomes(j, Config(0b0011)) {
            let mut best = f64::NEG_INFINITY;
            for j2 in 0..4 {
                let mut value = 0.0;
                for o2 in o1.belief.outcomes(j2, o1.config) {
                    value += o2.probability * b.kl(&o2.belief);
                }
                best = best.max(value);
            }
            expected += o1.probability * best;
        }
        assert_eq!(*score, expected, "joint {j}");
        assert!(*score >= 0.0);
    }
}

#[test]
fn belief_strategies_try_untried_joints_first() {
    let mut b = uniform(3);
    b.observe(1, Config(0), true);
    let ctx = DecisionContext {
        belief: &b,
        config: Config(0),
        step: 1,
        history: &[],
        description: &description(&[[0.0; 2]; 3]),
    };
    let mut rng = rng_from_seed(1);
    let mut s = Lookahead::new(LookaheadRule::MaxCrossEntropy);
    for _ in 0..50 {
        let j = s.select(&ctx, &mut rng, &mut Vec::new()).unwrap();
        assert_ne!(j, 1, "joint 1 was tried already");
    }
}

/// Runs the expert on a chain, feeding it the true outcomes, and returns the joints it chose.
fn run_expert(truth: &Truth, locations: &[[f64; 2]], steps: usize, seed: u64) -> Vec<usize> {
    let n = truth.n_joints();
    let belief = uniform(n);
    let mut rng = rng_from_seed(seed);
    let mut history: Vec<crate::history::Step> = Vec::new();
    let mut c = truth.initial();
    let description = description(locations);
    for t in 0..steps {
        let ctx = DecisionContext {
            belief: &belief,
            config: c,
            step: t,
            history: &history,
            description: &description,
        };
        let j = Expert.select(&ctx, &mut rng, &mut Vec::new()).unwrap();
        let locked = truth.is_locked(j, c);
        let after = if locked { c } else { c.flipped(j) };
        history.push(crate::history::Step {
            joint: j,
            config_before: c,
            config_after: after,
            observed: Some(locked),
            moved: !locked,
        });
        c = after;
    }
    history.iter().map(|s| s.joint).collect()
}

#[test]
fn expert_follows_the_rule_on_a_serial_box() {
    // Serial 4-chain on a line. Until something moves, the expert tries untried joints without
    // repeating; only joint 0 can move, so joint 0 appears within the first 4 actions with no
    // repeats before it. After 0 moves, the nearest unmoved joint is 1 (distance 1): it moves;
    // then 2, then 3. So the sequence ends ... 0, 1, 2, 3.
    let truth = chain(4);
    let line: Vec<[f64; 2]> = (0..4).map(|i| [i as f64, 0.0]).collect();
    for seed in 0..20 {
        let seq = run_expert(&truth, &line, 8, seed);
        let first_zero = seq.iter().position(|&j| j == 0).unwrap();
        let before = &seq[..first_zero];
        let mut sorted = before.to_vec();
        sorted.dedup();
        assert_eq!(
            sorted.len(),
            before.len(),
            "no repeats before the first success: {seq:?}"
        );
        assert_eq!(
            &seq[first_zero..first_zero + 4],
            &[0, 1, 2, 3],
            "seed {seed}: {seq:?}"
        );
        // Every joint has now moved: least recently actuated next.
        let lra = seq[first_zero + 4];
        assert!(!seq[first_zero + 1..first_zero + 4].contains(&lra) || first_zero + 4 >= 8);
    }
}

#[test]
fn expert_with_misleading_distances_tries_nearest_unmoved_first() {
    // Chain 0 → 1 → 2, but joint 2 is nearest to joint 0. After 0 moves the expert tries 2
    // (locked, fails), then 1 (moves), then 2 (nearest unmoved to 1, not failed since): 0, 2, 1, 2.
    let truth = chain(3);
    let locations = [[0.0, 0.0], [5.0, 0.0], [1.0, 0.0]];
    for seed in 0..20 {
        let seq = run_expert(&truth, &locations, 8, seed);
        let first_zero = seq.iter().position(|&j| j == 0).unwrap();
        assert_eq!(
            &seq[first_zero..first_zero + 4],
            &[0, 2, 1, 2],
            "seed {seed}: {seq:?}"
        );
    }
}
