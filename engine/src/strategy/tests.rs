//! Strategy tests: tie-breaking, the zero-information start, the closed-form scores against
//! their definitions and against the scripts, the expert by hand.

use std::sync::Arc;

use proptest::prelude::{
    any, prop, prop_assert, prop_assert_eq, prop_oneof, proptest, Just, ProptestConfig,
};
use proptest::strategy::Strategy as _;

use super::*;
use crate::belief::prior::{Adversarial, Uniform};
use crate::belief::{BetaPrior, HypothesisSpace};
use crate::rng::rng_from_seed;
use crate::test_support::{chain, description, line_context};
use crate::tie::tied;
use crate::truth::Truth;

fn uniform(n: usize) -> Belief {
    crate::test_support::uniform_belief(n, BetaPrior::default())
}

#[test]
fn ties_have_an_absolute_floor_and_are_broken_uniformly() {
    assert!(tied(1.0 + 1e-13, 1.0));
    assert!(!tied(1.0 + 1e-10, 1.0));
    assert!(tied(0.0, 0.0));
    // Rounding noise around 0 ties: no joint is chosen by it.
    let mut rng = rng_from_seed(6);
    let mut seen = [false; 3];
    for _ in 0..200 {
        seen[choose_max(&[1.2e-17, -3e-18, 0.0], &mut rng)] = true;
    }
    assert_eq!(seen, [true; 3]);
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
        s.score_all(&belief, &Config::CLOSED, &mut scores);
        assert_eq!(scores, vec![0.0; 5], "{rule:?}");
    }
    // Two steps can learn (the second try of the same joint lands in a used cell), but by
    // symmetry every first action scores the same: a tie again.
    for rule in [LookaheadRule::PseudoTwoStep, LookaheadRule::FullTwoStep] {
        let mut scores = Vec::new();
        Lookahead::new(rule).score_all(&belief, &Config::CLOSED, &mut scores);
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

const RULES: [LookaheadRule; 4] = [
    LookaheadRule::MinEntropy,
    LookaheadRule::MaxCrossEntropy,
    LookaheadRule::PseudoTwoStep,
    LookaheadRule::FullTwoStep,
];

/// A belief after a random history, and the configuration it is scored at.
#[derive(Clone, Debug)]
struct Case {
    n: usize,
    /// The largest parent set: 1, or 2 (hypotheses that share a bit with many others).
    parents: usize,
    adversarial: bool,
    alpha: f64,
    history: Vec<(usize, Config, bool)>,
    config: Config,
}

impl Case {
    fn belief(&self) -> Belief {
        let beta = BetaPrior::symmetric(self.alpha).unwrap();
        let space = Arc::new(HypothesisSpace::with_parents(self.n, self.parents));
        let ctx = line_context(self.n).with_parents(self.parents);
        let mut b = if self.adversarial {
            Belief::new(space, beta, &mut Adversarial, &ctx).unwrap()
        } else {
            Belief::new(space, beta, &mut Uniform, &ctx).unwrap()
        };
        for (j, c, locked) in &self.history {
            b.observe(*j, c, *locked);
        }
        b
    }
}

/// Random N ≤ 8 (≤ 5 with parent pairs), both priors (the adversarial one has zero-prior
/// hypotheses per joint), both α of the reference sweeps, up to 40 observations at random
/// configurations; configurations are drawn from few bits so that cells fill up and steps
/// repeat configurations.
fn cases() -> impl proptest::strategy::Strategy<Value = Case> {
    let parents = prop_oneof![2 => Just(1usize), 1 => Just(2usize)];
    (
        1usize..=8,
        parents,
        any::<bool>(),
        prop_oneof![Just(0.1), Just(0.7)],
    )
        .prop_flat_map(|(n, parents, adversarial, alpha)| {
            let n = if parents > 1 { n.min(5) } else { n };
            let config = 0u64..(1 << n);
            let observation = (0..n, config.clone(), any::<bool>());
            (
                (Just(n), Just(parents)),
                Just(adversarial),
                Just(alpha),
                prop::collection::vec(observation, 0..40),
                config,
            )
        })
        .prop_map(|((n, parents), adversarial, alpha, history, config)| Case {
            n,
            parents,
            adversarial,
            alpha,
            history: history
                .into_iter()
                .map(|(j, c, locked)| (j, Config::from_word(c), locked))
                .collect(),
            config: Config::from_word(config),
        })
}

/// The scores by their definitions, docs/model.md §3: every hypothetical step taken with
/// `Belief::observe` on a copy (which keeps no origin, so `Belief::kl` between the two is the
/// divergence of the posteriors and the entropy is the posterior's own), the predictive summed
/// from the cell counts.
mod definition {
    use super::*;

    pub(crate) fn predictive(b: &Belief, j: usize, c: &Config) -> f64 {
        let (space, beta) = (b.space(), b.beta());
        let mut p = 0.0;
        for (h, &post) in b.posterior(j).iter().enumerate() {
            if post > 0.0 {
                let (n1, n0) = b.joint(j).cell_counts(space.cell_index(h, c));
                p += post * beta.locked_probability(n1, n0);
            }
        }
        p
    }

    /// `(probability, belief after, configuration after)`, unlocked first.
    pub(crate) fn outcomes(b: &Belief, j: usize, c: &Config) -> [(f64, Belief, Config); 2] {
        let p = predictive(b, j, c);
        [false, true].map(|locked| {
            let mut after = b.clone();
            after.observe(j, c, locked);
            let probability = if locked { p } else { 1.0 - p };
            (
                probability,
                after,
                if locked { c.clone() } else { c.flipped(j) },
            )
        })
    }

    pub(crate) fn scores(rule: LookaheadRule, b: &Belief, c: &Config) -> Vec<f64> {
        let n = b.n_joints();
        (0..n)
            .map(|j| match rule {
                LookaheadRule::MinEntropy => outcomes(b, j, c)
                    .iter()
                    .map(|(p, after, _)| p * (b.joint_entropy(j) - after.joint_entropy(j)))
                    .sum(),
                LookaheadRule::MaxCrossEntropy => outcomes(b, j, c)
                    .iter()
                    .map(|(p, after, _)| p * b.kl(after))
                    .sum(),
                LookaheadRule::PseudoTwoStep | LookaheadRule::FullTwoStep => outcomes(b, j, c)
                    .iter()
                    .map(|(p1, first, c1)| {
                        let second = (0..n).map(|j2| -> f64 {
                            outcomes(first, j2, &*c1)
                                .iter()
                                .map(|(p2, both, _)| p2 * b.kl(both))
                                .sum()
                        });
                        p1 * if rule == LookaheadRule::PseudoTwoStep {
                            second.sum::<f64>() / n as f64
                        } else {
                            second.fold(f64::NEG_INFINITY, f64::max)
                        }
                    })
                    .sum(),
            })
            .collect()
    }
}

/// The scores as the shipped scripts build them: from `Belief::outcomes`, whole-belief `kl` and
/// `entropy` (strategies/outcomes/), or with `expected_kl` for the last step (strategies/).
fn scripted(rule: LookaheadRule, b: &Belief, c: &Config, with_expected_kl: bool) -> Vec<f64> {
    let n = b.n_joints();
    let one_step = |from: &Belief, j: usize, at: &Config| -> f64 {
        if with_expected_kl {
            return b.expected_kl(from, j, at);
        }
        let mut value = 0.0;
        for o in from.outcomes(j, at) {
            value += o.probability * b.kl(&o.belief);
        }
        value
    };
    (0..n)
        .map(|j| {
            let mut score = 0.0;
            match rule {
                LookaheadRule::MinEntropy => {
                    for o in b.outcomes(j, c) {
                        score += o.probability * (b.joint_entropy(j) - o.belief.joint_entropy(j));
                    }
                }
                LookaheadRule::MaxCrossEntropy => score = one_step(b, j, c),
                LookaheadRule::PseudoTwoStep | LookaheadRule::FullTwoStep => {
                    for o1 in b.outcomes(j, c) {
                        let second: Vec<f64> = (0..n)
                            .map(|j2| one_step(&o1.belief, j2, &o1.config))
                            .collect();
                        let mut sum = 0.0;
                        for &x in &second {
                            sum += x;
                        }
                        score += o1.probability
                            * if rule == LookaheadRule::PseudoTwoStep {
                                sum / n as f64
                            } else {
                                second.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                            };
                    }
                }
            }
            score
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The closed forms equal the definitions to 1e-12.
    #[test]
    fn closed_form_scores_equal_their_definitions(case in cases()) {
        let b = case.belief();
        let mut scores = Vec::new();
        for rule in RULES {
            Lookahead::new(rule).score_all(&b, &case.config, &mut scores);
            let expected = definition::scores(rule, &b, &case.config);
            for (j, (&got, &want)) in scores.iter().zip(&expected).enumerate() {
                prop_assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{:?}, joint {}: closed form {} vs definition {}", rule, j, got, want
                );
            }
            if rule != LookaheadRule::MinEntropy {
                prop_assert!(scores.iter().all(|&s| s >= -1e-15), "{:?}: {:?}", rule, scores);
            }
        }
    }

    /// The native scores are, bit for bit, the scripts' (both spellings): they reach the same
    /// closed forms through `Belief::outcomes`, `Belief::kl` and `Belief::expected_kl`.
    #[test]
    fn native_scores_are_the_scripted_ones_bit_for_bit(case in cases()) {
        let b = case.belief();
        let mut scores = Vec::new();
        for rule in RULES {
            Lookahead::new(rule).score_all(&b, &case.config, &mut scores);
            prop_assert_eq!(&scores, &scripted(rule, &b, &case.config, false), "{:?}, outcomes", rule);
            prop_assert_eq!(&scores, &scripted(rule, &b, &case.config, true), "{:?}, expected_kl", rule);
        }
    }
}

#[test]
fn one_step_scores_match_the_outcomes_api() {
    // A hand-made history: the fast path equals the formula built from Belief::outcomes and
    // whole-belief kl, exactly, and the definition to rounding.
    let mut b = uniform(4);
    let c = Config::from_word(0b0001);
    b.observe(0, &Config::from_word(0), false);
    b.observe(1, &Config::from_word(0), true);
    b.observe(1, &c, false);
    b.observe(2, &Config::from_word(0b0011), true);
    let mut scores = Vec::new();
    for rule in RULES {
        Lookahead::new(rule).score_all(&b, &Config::from_word(0b0011), &mut scores);
        assert_eq!(
            scores,
            scripted(rule, &b, &Config::from_word(0b0011), false),
            "{rule:?}"
        );
        let expected = definition::scores(rule, &b, &Config::from_word(0b0011));
        for (got, want) in scores.iter().zip(&expected) {
            assert!((got - want).abs() < 1e-14, "{rule:?}: {got} vs {want}");
        }
    }
}

#[test]
fn belief_strategies_try_untried_joints_first() {
    let mut b = uniform(3);
    b.observe(1, &Config::from_word(0), true);
    let ctx = DecisionContext {
        belief: &b,
        config: Config::from_word(0),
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
    let mut c = truth.initial().clone();
    let description = description(locations);
    for t in 0..steps {
        let ctx = DecisionContext {
            belief: &belief,
            config: c.clone(),
            step: t,
            history: &history,
            description: &description,
        };
        let j = Expert.select(&ctx, &mut rng, &mut Vec::new()).unwrap();
        let locked = truth.is_locked(j, &c);
        let after = if locked { c.clone() } else { c.flipped(j) };
        history.push(crate::history::Step {
            joint: j,
            config_before: c,
            config_after: after.clone(),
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The definitional scores, which the belief models other than docs/model.md's take
    /// (`definitional.rs`), agree with the definitions under docs/model.md's own model.
    #[test]
    fn definitional_scores_agree_with_the_definitions(case in cases()) {
        let b = case.belief();
        let mut scorer = super::definitional::Definitional::default();
        let mut scores = Vec::new();
        for rule in [
            LookaheadRule::MinEntropy,
            LookaheadRule::MaxCrossEntropy,
            LookaheadRule::PseudoTwoStep,
            LookaheadRule::FullTwoStep,
        ] {
            scorer.score_all(rule, &b, &case.config, &mut scores);
            let expected = definition::scores(rule, &b, &case.config);
            prop_assert_eq!(scores.len(), expected.len());
            for (a, e) in scores.iter().zip(&expected) {
                prop_assert!((a - e).abs() <= 1e-12 * e.abs().max(1.0), "{:?}: {} vs {}", rule, a, e);
            }
        }
    }
}

#[test]
fn the_study_expert_falls_back_to_any_joint() {
    // Every joint failed and nothing ever moved: SPEC's expert takes the least recently
    // actuated joint (joint 0 here), the study's any joint.
    let model = crate::belief::BeliefModel::parse("exact", &["expert=study".into()]).unwrap();
    let space = Arc::new(HypothesisSpace::one_to_one(3));
    let ctx3 = line_context(3);
    let belief =
        Belief::new_with_model(space, BetaPrior::default(), &mut Adversarial, &ctx3, model)
            .unwrap();
    let exact = uniform(3);
    let history: Vec<Step> = (0..3)
        .map(|j| Step {
            joint: j,
            config_before: Config::CLOSED,
            config_after: Config::CLOSED,
            observed: Some(true),
            moved: false,
        })
        .collect();
    let description = description(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
    let mut chosen = [false; 3];
    let mut rng = rng_from_seed(3);
    for (b, study) in [(&exact, false), (&belief, true)] {
        for _ in 0..60 {
            let ctx = DecisionContext {
                belief: b,
                config: Config::CLOSED,
                step: 3,
                history: &history,
                description: &description,
            };
            let j = Expert.select(&ctx, &mut rng, &mut Vec::new()).unwrap();
            if study {
                chosen[j] = true;
            } else {
                assert_eq!(j, 0);
            }
        }
    }
    assert_eq!(chosen, [true; 3]);
}

#[test]
fn maxce_under_untried_infinite_scores_uninformative_joints_infinite() {
    // The study's rule: an expected divergence below 1e-10 is +∞, so every untried joint ties
    // at +∞ and the untried-first rule is not needed (nor applied).
    let model = crate::belief::BeliefModel::parse("exact", &["untried=infinite".into()]).unwrap();
    let space = Arc::new(HypothesisSpace::one_to_one(3));
    let mut b = Belief::new_with_model(
        space,
        BetaPrior::default(),
        &mut crate::belief::prior::Uniform,
        &line_context(3),
        model,
    )
    .unwrap();
    b.observe(1, &Config::CLOSED, true);
    b.observe(1, &Config::CLOSED.flipped(0), false);
    let mut scores = Vec::new();
    let rule = LookaheadRule::MaxCrossEntropy;
    Lookahead::new(rule).score_all(&b, &Config::CLOSED, &mut scores);
    assert!(
        scores[0] < INFINITE_BELOW && scores[2] < INFINITE_BELOW,
        "{scores:?}"
    );
    rule.decision_rule(b.model()).adjust(&mut scores);
    assert_eq!(scores[0], f64::INFINITY);
    assert_eq!(scores[2], f64::INFINITY);
    assert!(scores[1].is_finite() && scores[1] > 1e-10, "{scores:?}");
}
