//! The planner by hand: its horizon under the budget, its pure-information values against
//! `maxce` and `maxce2_full`, the goal term on a one-joint box, and its choices on small boxes.

use std::sync::Arc;

use super::*;
use crate::belief::prior::Uniform;
use crate::belief::{BetaPrior, HypothesisSpace};
use crate::rng::rng_from_seed;
use crate::strategy::{Lookahead, LookaheadRule};
use crate::test_support::{description, line_context, uniform_belief};

/// The planner with `horizon` (also once solved), `weight` and `samples`, planning the opening
/// on the readings under a uniform prior with the trial's Beta prior (no locality, `stuck` 1,
/// `optimism` 0), so that hand computations read the trial's predictives.
fn params(horizon: usize, weight: f64, samples: usize) -> PlanParams {
    PlanParams {
        horizon,
        learning_horizon: horizon,
        weight,
        samples,
        ..neutral()
    }
}

/// The defaults with the planning prior uniform and the trial's Beta prior.
fn neutral() -> PlanParams {
    PlanParams {
        locality: 0.0,
        stuck: 1.0,
        optimism: 0.0,
        ..PlanParams::default()
    }
}

fn line(n: usize) -> crate::robot::BoxDescription {
    let points: Vec<[f64; 2]> = (0..n).map(|i| [i as f64, 0.0]).collect();
    description(&points)
}

/// A belief after a fixed history on `n` joints (joint 0 moved, joint 2 locked twice, …), and
/// the configuration it leaves.
fn after_history(n: usize, parents: usize) -> (Belief, Config) {
    let space = Arc::new(HypothesisSpace::with_parents(n, parents));
    let ctx = line_context(n).with_parents(parents);
    let mut belief = Belief::new(space, BetaPrior::default(), &mut Uniform, &ctx).unwrap();
    let mut c = Config::CLOSED;
    for (j, locked) in [
        (0, false),
        (2, true),
        (1, false),
        (2, true),
        (3, true),
        (1, true),
    ] {
        belief.observe(j, &c, locked);
        if !locked {
            c = c.flipped(j);
        }
    }
    (belief, c)
}

fn scores(plan: &mut Plan, belief: &Belief, c: &Config, n: usize, seed: u64) -> Vec<f64> {
    let description = line(n);
    let ctx = DecisionContext {
        belief,
        config: c.clone(),
        step: 0,
        history: &[],
        description: &description,
    };
    let mut out = Vec::new();
    plan.score_all(&ctx, &mut rng_from_seed(seed), &mut out);
    out
}

#[test]
fn the_horizon_shrinks_to_the_node_budget() {
    // Horizon 3, budget 4000. N = 6: 12 + 144 + 1728 = 1884 nodes at depth 3.
    let p = params(3, 1.0, 16);
    assert_eq!(p.depth_for(6), 3);
    // N = 16: 32 + 1024 fits, + 32768 does not; N = 64: 128 + 16384 does not, so one step.
    assert_eq!(p.depth_for(16), 2);
    assert_eq!(p.depth_for(64), 1);
    // The default horizon 2: 2 at N = 6 and 16, 1 at N = 64.
    let default = PlanParams::default();
    assert_eq!([6, 16, 64].map(|n| default.depth_for(n)), [2, 2, 1]);
    let small = PlanParams { budget: 1000, ..p };
    assert_eq!(small.depth_for(6), 2);
    assert_eq!(params(2, 1.0, 1).depth_for(6), 2);
    // A budget below one step still plans one step.
    let tiny = PlanParams {
        budget: 1,
        ..PlanParams::default()
    };
    assert_eq!(tiny.depth_for(6), 1);
}

#[test]
fn parameters_are_checked_by_name_and_range() {
    let mut p = PlanParams::default();
    p.set("weight", 0.5).unwrap();
    p.set("horizon", 3.0).unwrap();
    assert_eq!((p.weight, p.horizon), (0.5, 3));
    for (key, value) in [
        ("horizon", 0.0),
        ("horizon", 2.5),
        ("horizon", 5.0),
        ("samples", 0.0),
        ("weight", -1.0),
        ("weight", f64::NAN),
        ("trust", 1.5),
        ("learning_horizon", 0.0),
        ("stuck", 1.5),
        ("optimism", 1.0),
        ("optimism", -0.1),
    ] {
        assert!(p.set(key, value).is_err(), "{key} = {value}");
    }
    let unknown = p.set("depth", 2.0).unwrap_err();
    assert!(
        unknown.contains("budget, horizon, learning_horizon, locality, optimism, samples, stuck, trust, unreachable, weight"),
        "{unknown}"
    );
}

#[test]
fn learning_only_at_one_step_is_maxce_and_at_two_steps_maxce2_full() {
    // With w = 0 the value is E KL(b ‖ b_leaf) with the best action after each outcome: over one
    // step maxce's score, over two maxce2_full's (the same closed forms, added in another order).
    for parents in [1, 2] {
        let n = 5;
        let (belief, c) = after_history(n, parents);
        for (horizon, rule) in [
            (1, LookaheadRule::MaxCrossEntropy),
            (2, LookaheadRule::FullTwoStep),
        ] {
            let planned = scores(&mut Plan::new(params(horizon, 0.0, 1)), &belief, &c, n, 1);
            let mut expected = Vec::new();
            Lookahead::new(rule).score_all(&belief, &c, &mut expected);
            for j in 0..n {
                assert!(
                    (planned[j] - expected[j]).abs() <= 1e-12 * expected[j].abs().max(1.0),
                    "parents {parents}, {rule:?}, joint {j}: {} vs {}",
                    planned[j],
                    expected[j]
                );
            }
        }
    }
}

#[test]
fn the_goal_term_by_hand_on_one_joint() {
    // One joint, the goal, closed, fresh belief (α = β = 0.1): acting on it opens it with
    // P = ½ (every cell predicts ½), and no first reading is informative (KL 0). Horizon 1, w = 1:
    //   Q = ½ (0 − 1 + 0)                       moved: solved, nothing beyond
    //     + ½ (0 − 1 − E d)                     locked: d beyond the horizon
    // After the locked reading every cell predicts (α + 1)/(α + β + 1) = 11/12 ≥ ½ locked, so
    // every sample holds the joint locked for good: d is the charge for an unreachable goal,
    // `unreachable · N`. With unreachable = 2: E d = 2 and Q = −½ − 3/2 = −2; with 0.5, −1.25.
    let belief = uniform_belief(1, BetaPrior::default());
    for (unreachable, expected) in [(2.0, -2.0), (0.5, -1.25)] {
        let mut plan = Plan::new(PlanParams {
            unreachable,
            ..params(1, 1.0, 64)
        });
        let q = scores(&mut plan, &belief, &Config::CLOSED, 1, 7)[0];
        assert_eq!(q, expected);
    }
    // A fresh cell is a draw: before any reading, a sample leaves the joint free with ½ (d = 1)
    // and locked for good otherwise (d = 2 with unreachable = 2); over 4096 draws E d is
    // within 0.03 of 3/2 (standard error 0.008).
    let space = Arc::new(HypothesisSpace::one_to_one(1));
    let fresh = Belief::new(space, BetaPrior::default(), &mut Uniform, &line_context(1)).unwrap();
    let mut plan = Plan::new(PlanParams {
        unreachable: 2.0,
        ..params(1, 1.0, 4096)
    });
    plan.goals = Config::CLOSED.with(0, true);
    plan.draw_samples(&fresh, &mut rng_from_seed(1));
    let root = Node {
        config: Config::CLOSED,
        opened: Config::CLOSED,
        solved: false,
    };
    let leaf = plan.leaf_value(&fresh, &root, 0);
    assert!((leaf + 1.5).abs() < 0.03, "{leaf}");
}

/// The default planner's choice (with `samples` samples) at 000 after `history`, and its scores.
fn choice(
    belief: &Belief,
    history: &[crate::history::Step],
    description: &crate::robot::BoxDescription,
    samples: usize,
    seed: u64,
) -> (usize, Vec<f64>) {
    let ctx = DecisionContext {
        belief,
        config: Config::CLOSED,
        step: history.len(),
        history,
        description,
    };
    let mut scores = Vec::new();
    let j = Plan::new(PlanParams {
        samples,
        ..PlanParams::default()
    })
    .select(&ctx, &mut rng_from_seed(seed), &mut scores)
    .unwrap();
    (j, scores)
}

#[test]
fn a_goal_one_action_away_is_acted_on_at_once() {
    // Two joints, the goal is joint 1, fresh belief: acting on 1 opens it with P = ½ now; acting
    // on 0 cannot open it this step. Every seed chooses 1 with enough samples that the mean
    // distance is the value's and not the draw's (with the default 16 an unlucky draw can
    // tip it: the charge of an unreachable sample is large).
    let belief = uniform_belief(2, BetaPrior::default());
    let description = line(2);
    for seed in 0..20 {
        let (j, s) = choice(&belief, &[], &description, 256, seed);
        assert_eq!(j, 1, "seed {seed}: {s:?}");
    }
}

#[test]
fn the_same_seed_gives_the_same_scores_and_samples_come_from_the_generator() {
    let (belief, c) = after_history(6, 1);
    let mut plan = Plan::new(PlanParams::default());
    let a = scores(&mut plan, &belief, &c, 6, 3);
    let b = scores(&mut Plan::new(PlanParams::default()), &belief, &c, 6, 3);
    assert_eq!(a, b);
    // Warm scratch gives the same numbers as a fresh planner.
    assert_eq!(scores(&mut plan, &belief, &c, 6, 3), a);
    // Another seed samples other mechanisms: the values differ (the goal term is a mean over
    // sampled distances).
    assert_ne!(scores(&mut plan, &belief, &c, 6, 4), a);
}

#[test]
fn once_solved_it_only_learns_and_draws_nothing() {
    // Goal joint 1 open: the planner is learning only (w has nothing to weigh), as with w = 0,
    // and takes no samples from the generator.
    let (belief, _) = after_history(4, 1);
    let c = Config::CLOSED.flipped(1);
    let description = crate::robot::BoxDescription {
        goals: vec![1],
        ..line(4)
    };
    let ctx = DecisionContext {
        belief: &belief,
        config: c.clone(),
        step: 0,
        history: &[],
        description: &description,
    };
    let mut rng = rng_from_seed(2);
    let before = rng.clone();
    let mut solved = Vec::new();
    Plan::new(PlanParams::default()).score_all(&ctx, &mut rng, &mut solved);
    assert_eq!(rng, before);
    // Once solved it looks `learning_horizon` (3) ahead, as the learning-only planner does.
    let mut learning = Vec::new();
    let horizon = PlanParams::default().learning_horizon;
    Plan::new(params(horizon, 0.0, 16)).score_all(&ctx, &mut rng, &mut learning);
    assert_eq!(solved, learning);
}

#[test]
fn outcomes_towards_the_goal_are_weighed_with_deterministic_cells() {
    // Three joints, uniform belief over (I, 0, 1, 2), joint 1 read locked at 000. Every
    // hypothesis's cell of 000 holds that reading (predictive 11/12 ≥ ½: locked), so at 000 it
    // is locked for sure; at 100 hypothesis `0` puts it in an empty cell (predictive ½):
    // P(locked) = 3/4 · 1 + 1/4 · ½ = 7/8. An untried joint keeps its predictive ½.
    let mut belief = uniform_belief(3, BetaPrior::default());
    belief.observe(1, &Config::CLOSED, true);
    let at = |bits: u64| Config::from_word(bits);
    assert_eq!(planned_locked(&belief, belief.joint(1), &at(0b000)), 1.0);
    assert_eq!(
        planned_locked(&belief, belief.joint(1), &at(0b001)),
        7.0 / 8.0
    );
    assert_eq!(planned_locked(&belief, belief.joint(2), &at(0b000)), 0.5);
}

#[test]
fn it_plans_the_opening_with_the_readings_under_its_own_prior() {
    // τ = 0: the adversarial trial belief's readings replayed under a uniform prior give the
    // posterior a uniform trial belief has after the same readings; τ = 1 gives the trial's.
    let n = 4;
    let space = Arc::new(HypothesisSpace::one_to_one(n));
    let ctx = line_context(n);
    let mut adversarial = Belief::new(
        space.clone(),
        BetaPrior::default(),
        &mut *crate::belief::prior::builtin("adversarial").unwrap(),
        &ctx,
    )
    .unwrap();
    let mut uniform = Belief::new(space, BetaPrior::default(), &mut Uniform, &ctx).unwrap();
    let mut history = Vec::new();
    let mut c = Config::CLOSED;
    for (j, locked) in [(1, true), (0, false), (1, false), (2, true), (3, true)] {
        adversarial.observe(j, &c, locked);
        uniform.observe(j, &c, locked);
        let after = if locked { c.clone() } else { c.flipped(j) };
        history.push(crate::history::Step {
            joint: j,
            config_before: c.clone(),
            config_after: after.clone(),
            observed: Some(locked),
            moved: !locked,
        });
        c = after;
    }
    let description = line(n);
    let decision = DecisionContext {
        belief: &adversarial,
        config: c,
        step: history.len(),
        history: &history,
        description: &description,
    };
    for (trust, expected) in [(0.0, &uniform), (1.0, &adversarial)] {
        let own = planning_belief(&decision, &PlanParams { trust, ..neutral() });
        for j in 0..n {
            for (a, b) in own.posterior(j).iter().zip(expected.posterior(j)) {
                assert!((a - b).abs() < 1e-12, "τ = {trust}, joint {j}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn a_goal_that_locked_is_not_tried_again_where_it_locked() {
    // Three joints in a line, the goal (joint 2) read locked at 000: trying it again at 000 can
    // open it under no sampled mechanism, so the planner acts on another joint, whatever the
    // seed. The margin is small (about 0.4 of values near −60: most samples leave the goal
    // unreachable from every leaf alike), so the mean distance takes 4096 samples here.
    let mut belief = uniform_belief(3, BetaPrior::default());
    belief.observe(2, &Config::CLOSED, true);
    let history = [crate::history::Step {
        joint: 2,
        config_before: Config::CLOSED,
        config_after: Config::CLOSED,
        observed: Some(true),
        moved: false,
    }];
    let description = line(3);
    for seed in 0..5 {
        let (j, s) = choice(&belief, &history, &description, 4096, seed);
        assert_ne!(j, 2, "seed {seed}: {s:?}");
    }
}

#[test]
fn the_planning_prior_by_hand() {
    // Three joints on a line at x = 0, 1, 3, no readings, τ = 0 (uniform to the power 0), λ = 1,
    // σ = 0.1, o = 0.5. Joint 0's hypotheses are (I, 0, 1, 2): I and 0 (itself) have no other
    // joint and weigh σ = 0.1 each; 1 and 2 are at 1 and 3 (d_min = 1), nearness 1 and 1/3,
    // mean 2/3, so they weigh 3/2 and 1/2. Normalised by 2.2: (1, 1, 15, 5)/22.
    // Joint 1 (at 1): 0 and 2 at 1 and 2, nearness 1 and 1/2, mean 3/4: 4/3 and 2/3; with I and
    // itself at 0.1 the total is 2.2: (0.1, 4/3, 0.1, 2/3)/2.2 over (I, 0, 1, 2).
    // The Beta prior is (α(1 − o), α(1 + o)) = (0.05, 0.15): a cell without readings locks with
    // 0.25, one read locked once with 1.05/1.2 = 0.875.
    let n = 3;
    let belief = uniform_belief(n, BetaPrior::default());
    let description = description(&[[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]);
    let ctx = DecisionContext {
        belief: &belief,
        config: Config::CLOSED,
        step: 0,
        history: &[],
        description: &description,
    };
    let params = PlanParams {
        trust: 0.0,
        locality: 1.0,
        stuck: 0.1,
        optimism: 0.5,
        ..PlanParams::default()
    };
    let own = planning_belief(&ctx, &params);
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    let joint0 = [1.0, 1.0, 15.0, 5.0].map(|w| w / 22.0);
    assert!(close(own.prior(0), &joint0), "{:?}", own.prior(0));
    let joint1 = [0.1, 4.0 / 3.0, 0.1, 2.0 / 3.0].map(|w| w / 2.2);
    assert!(close(own.prior(1), &joint1), "{:?}", own.prior(1));
    let beta = own.beta();
    assert!((beta.alpha - 0.05).abs() < 1e-15 && (beta.beta - 0.15).abs() < 1e-15);
    assert!((beta.locked_probability(0, 0) - 0.25).abs() < 1e-15);
    assert!((beta.locked_probability(1, 0) - 0.875).abs() < 1e-15);
    // Nearness moves weight among the lockers only: without it (λ = 0) the lockers of joint 0
    // weigh 1 each and I and itself σ: (0.1, 0.1, 1, 1)/2.2, the same share 2/2.2 for lockers.
    let flat = planning_belief(
        &ctx,
        &PlanParams {
            locality: 0.0,
            ..params
        },
    );
    let joint0 = [0.1, 0.1, 1.0, 1.0].map(|w| w / 2.2);
    assert!(close(flat.prior(0), &joint0), "{:?}", flat.prior(0));
}
