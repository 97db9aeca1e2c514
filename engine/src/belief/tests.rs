//! Belief tests: hand-computed posteriors, invariants, incremental = recomputed, brute force.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::math::ln_beta;
use super::prior::Adversarial;
use super::*;
use crate::config::Config;

use crate::test_support::{line_context as ctx, uniform_belief};

fn assert_close(a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol, "{a:?} vs {b:?}");
    }
}

#[test]
fn posterior_after_a_hand_made_history() {
    // 3 joints, uniform prior 1/4, α = β = 0.1. Two observations of joint 1:
    //   (c = 000, locked), then (c = 100, unlocked).
    // First observation: every cell is empty, predictive 1/2 for all h: no change.
    // Second, P(unlocked) per hypothesis:
    //   I:   same cell as before (n1 = 1): β/(α+β+1) = 0.1/1.2 = 1/12
    //   h=0: c_0 = 1 is a new cell: 1/2
    //   h=1: c_1 = 0 both times: 1/12;   h=2: c_2 = 0 both times: 1/12
    // Posterior ∝ (1/12, 1/2, 1/12, 1/12), sum 3/4 → (1/9, 2/3, 1/9, 1/9).
    let mut b = uniform_belief(3, BetaPrior::default());
    b.observe(1, &Config::from_word(0b000), true);
    assert_eq!(
        b.posterior(1),
        &[0.25; 4],
        "first observation is uninformative"
    );
    b.observe(1, &Config::from_word(0b001), false);
    assert_close(
        b.posterior(1),
        &[1.0 / 9.0, 2.0 / 3.0, 1.0 / 9.0, 1.0 / 9.0],
        1e-14,
    );
    // Other joints are untouched.
    assert_eq!(b.posterior(0), &[0.25; 4]);
    // Predictive at c = 100 for joint 1, (α + n1)/(α + β + n) per hypothesis:
    //   I (n1 = n0 = 1): 1.1/2.2 = 1/2;  h=0, cell c_0 = 1 (n0 = 1): 0.1/1.2 = 1/12;
    //   h=1, h=2, cell 0 (n1 = n0 = 1): 1/2.
    //   P = 1/9·1/2 + 2/3·1/12 + 2/9·1/2 = 1/18 + 1/18 + 1/9 = 2/9.
    let expected = 2.0 / 9.0;
    assert!((b.predictive_locked(1, &Config::from_word(0b001)) - expected).abs() < 1e-14);
}

#[test]
fn hand_made_history_with_laplace_cells() {
    // α = β = 1: ML of a cell with n1, n0 is n1! n0! / (n+1)!.
    // Same history: I: 1!1!/3! = 1/6; h=0: (1/2)(1/2) = 1/4; h=1, h=2: 1/6.
    // Posterior ∝ (1/6, 1/4, 1/6, 1/6) → (2/9, 1/3, 2/9, 2/9).
    let mut b = uniform_belief(
        3,
        BetaPrior {
            alpha: 1.0,
            beta: 1.0,
        },
    );
    b.observe(1, &Config::from_word(0b000), true);
    b.observe(1, &Config::from_word(0b001), false);
    let expected = [2.0 / 9.0, 1.0 / 3.0, 2.0 / 9.0, 2.0 / 9.0];
    assert_close(b.posterior(1), &expected, 1e-14);
    let recomputed: Vec<f64> = b
        .recomputed_log_posterior(1)
        .iter()
        .map(|x| x.exp())
        .collect();
    assert_close(&recomputed, &expected, 1e-14);
}

/// A random history of observations (joint, configuration before, locked).
fn random_history(rng: &mut ChaCha8Rng, n: usize, len: usize) -> Vec<(usize, Config, bool)> {
    (0..len)
        .map(|_| {
            (
                rng.gen_range(0..n),
                Config::from_word(rng.gen_range(0..1u64 << n)),
                rng.gen_bool(0.5),
            )
        })
        .collect()
}

#[test]
fn incremental_equals_recomputed_over_random_histories() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for case in 0..1000 {
        let n = rng.gen_range(1..=6);
        let beta = if case % 2 == 0 {
            BetaPrior::default()
        } else {
            BetaPrior {
                alpha: 0.7,
                beta: 0.7,
            }
        };
        let mut b = if case % 3 == 0 {
            Belief::new(
                Arc::new(HypothesisSpace::one_to_one(n)),
                beta,
                &mut Adversarial,
                &ctx(n),
            )
            .unwrap()
        } else {
            uniform_belief(n, beta)
        };
        let len = rng.gen_range(0..40);
        for (j, c, locked) in random_history(&mut rng, n, len) {
            b.observe(j, &c, locked);
        }
        for j in 0..n {
            let incremental = b.joint(j).log_posterior();
            let recomputed = b.recomputed_log_posterior(j);
            for (x, y) in incremental.iter().zip(&recomputed) {
                if x.is_infinite() || y.is_infinite() {
                    assert_eq!(x, y, "case {case}: zero-prior hypotheses stay at -inf");
                } else {
                    assert!(
                        (x - y).abs() < 1e-9,
                        "case {case}, joint {j}: {incremental:?} vs {recomputed:?}"
                    );
                }
            }
            let total: f64 = b.posterior(j).iter().sum();
            assert!((total - 1.0).abs() < 1e-12, "posterior sums to {total}");
            assert!(b.joint_entropy(j) >= 0.0);
        }
    }
}

#[test]
fn kl_is_non_negative_and_zero_on_itself() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..200 {
        let n = rng.gen_range(2..=5);
        let mut b = uniform_belief(n, BetaPrior::default());
        for (j, c, locked) in random_history(&mut rng, n, 10) {
            b.observe(j, &c, locked);
        }
        let mut later = b.clone();
        for (j, c, locked) in random_history(&mut rng, n, 5) {
            later.observe(j, &c, locked);
        }
        assert!(b.kl(&later) >= 0.0);
        assert!(later.kl(&b) >= 0.0);
        assert_eq!(b.kl(&b), 0.0);
        for j in 0..n {
            let ce = b.joint_cross_entropy(j, &later);
            assert!(ce >= b.joint_entropy(j) - 1e-15);
        }
    }
}

#[test]
fn a_hypothesis_with_prior_zero_keeps_posterior_zero() {
    let n = 4;
    let mut b = Belief::new(
        Arc::new(HypothesisSpace::one_to_one(n)),
        BetaPrior::default(),
        &mut Adversarial,
        &ctx(n),
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (j, c, locked) in random_history(&mut rng, n, 60) {
        b.observe(j, &c, locked);
    }
    for j in 0..n {
        // Adversarial: π_j(j) = 0, hypothesis index 1 + j.
        assert_eq!(b.posterior(j)[1 + j], 0.0);
        assert_eq!(b.joint(j).log_posterior()[1 + j], f64::NEG_INFINITY);
    }
}

#[test]
fn outcomes_share_unchanged_joints_and_match_observe() {
    let mut b = uniform_belief(4, BetaPrior::default());
    b.observe(2, &Config::from_word(0b0000), true);
    b.observe(2, &Config::from_word(0b0010), false);
    let c = Config::from_word(0b0010);
    let [free, locked] = b.outcomes(2, &c);
    assert!(!free.locked && locked.locked);
    assert!((free.probability + locked.probability - 1.0).abs() < 1e-15);
    assert_eq!(free.config, c.flipped(2));
    assert_eq!(locked.config, c);
    let mut direct = b.clone();
    direct.observe(2, &c, true);
    assert_eq!(locked.belief.posterior(2), direct.posterior(2));
    for j in [0, 1, 3] {
        assert!(
            Arc::ptr_eq(&b.joints[j], &locked.belief.joints[j]),
            "joint {j} must be shared"
        );
    }
}

/// Probability of a sequence of Bernoulli outcomes with a Beta(α, β) parameter integrated out,
/// by the Pólya urn: the product of sequential predictives. Independent of the belief's code.
fn beta_bernoulli_sequence(alpha: f64, beta: f64, outcomes: &[bool]) -> f64 {
    let (mut n1, mut n0, mut p) = (0.0, 0.0, 1.0);
    for &locked in outcomes {
        let p1 = (alpha + n1) / (alpha + beta + n1 + n0);
        if locked {
            p *= p1;
            n1 += 1.0;
        } else {
            p *= 1.0 - p1;
            n0 += 1.0;
        }
    }
    p
}

#[test]
fn factorised_posterior_equals_brute_force_over_all_structures() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for n in 1..=4usize {
        for _ in 0..5 {
            let alpha = 0.1;
            let history = random_history(&mut rng, n, 12);
            let mut b = uniform_belief(n, BetaPrior { alpha, beta: alpha });
            for (j, c, locked) in &history {
                b.observe(*j, c, *locked);
            }
            // Enumerate every structure D = (D^0, …, D^{N−1}), D^j ∈ {I, 0, …, N−1}.
            let h = n + 1;
            let mut marginal = vec![vec![0.0; h]; n];
            let mut total = 0.0;
            for code in 0..h.pow(n as u32) {
                let structure: Vec<usize> = (0..n).map(|j| code / h.pow(j as u32) % h).collect();
                let prior = (1.0 / h as f64).powi(n as i32);
                let mut likelihood = 1.0;
                for (j, &d) in structure.iter().enumerate() {
                    // Split joint j's observations into cells: one cell for I, c_k for d = 1 + k.
                    let mut cells = [Vec::new(), Vec::new()];
                    for &(jj, ref c, locked) in &history {
                        if jj == j {
                            let z = if d == 0 { 0 } else { c.bit(d - 1) };
                            cells[z].push(locked);
                        }
                    }
                    likelihood *= cells
                        .iter()
                        .map(|o| beta_bernoulli_sequence(alpha, alpha, o))
                        .product::<f64>();
                }
                let weight = prior * likelihood;
                total += weight;
                for (j, &d) in structure.iter().enumerate() {
                    marginal[j][d] += weight;
                }
            }
            for (j, weights) in marginal.iter().enumerate() {
                let expected: Vec<f64> = weights.iter().map(|w| w / total).collect();
                assert_close(b.posterior(j), &expected, 1e-10);
            }
        }
    }
}

#[test]
fn the_first_observation_of_a_joint_changes_nothing() {
    let mut b = uniform_belief(5, BetaPrior::default());
    b.observe(0, &Config::from_word(0), false);
    b.observe(1, &Config::from_word(1), true);
    let before = b.clone();
    // Joint 3 has never been observed: both outcomes leave its posterior bit for bit unchanged.
    for o in before.outcomes(3, &Config::from_word(0b11)) {
        assert_eq!(o.belief.posterior(3), before.posterior(3));
        assert_eq!(before.kl(&o.belief), 0.0);
    }
}

/// A random belief (N ≤ 8, either prior, α 0.1 or 0.7) and a configuration, for the closed forms.
fn random_belief(rng: &mut ChaCha8Rng, case: usize) -> (Belief, Config) {
    let n = rng.gen_range(1..=8);
    let alpha = if case.is_multiple_of(2) { 0.1 } else { 0.7 };
    let beta = BetaPrior::symmetric(alpha).unwrap();
    let mut b = if case.is_multiple_of(3) {
        Belief::new(
            Arc::new(HypothesisSpace::one_to_one(n)),
            beta,
            &mut Adversarial,
            &ctx(n),
        )
        .unwrap()
    } else {
        uniform_belief(n, beta)
    };
    // Few distinct configurations, so that cells fill up and some steps are uninformative.
    let configs: Vec<Config> = (0..3)
        .map(|_| Config::from_word(rng.gen_range(0..1u64 << n)))
        .collect();
    for _ in 0..rng.gen_range(0..30) {
        let c = &configs[rng.gen_range(0..configs.len())];
        b.observe(rng.gen_range(0..n), c, rng.gen_bool(0.5));
    }
    let c = configs[rng.gen_range(0..configs.len())].clone();
    (b, c)
}

/// `b` with the observation added by `Belief::observe`: no origin, so divergences to it are
/// taken from the posteriors, and its entropy is its posterior's.
fn observed(b: &Belief, j: usize, c: &Config, locked: bool) -> Belief {
    let mut after = b.clone();
    after.observe(j, c, locked);
    after
}

/// `KL(a ‖ b)` from the posteriors, joint by joint.
fn kl_of_posteriors(a: &Belief, b: &Belief) -> f64 {
    (0..a.n_joints()).map(|j| a.joint(j).kl(b.joint(j))).sum()
}

#[test]
fn outcomes_in_closed_form_equal_the_observed_beliefs() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in 0..400 {
        let (b, c) = random_belief(&mut rng, case);
        let j = rng.gen_range(0..b.n_joints());
        let p_locked = b.predictive_locked(j, &c);
        for o in b.outcomes(j, &c) {
            let direct = observed(&b, j, &c, o.locked);
            assert_eq!(o.belief.posterior(j), direct.posterior(j), "case {case}");
            let p = if o.locked { p_locked } else { 1.0 - p_locked };
            assert_eq!(o.probability, p);
            let (kl, kl_direct) = (b.kl(&o.belief), kl_of_posteriors(&b, &direct));
            assert!(
                (kl - kl_direct).abs() < 1e-12,
                "case {case}: {kl} vs {kl_direct}"
            );
            let (h, h_direct) = (o.belief.joint_entropy(j), direct.joint_entropy(j));
            assert!(
                (h - h_direct).abs() < 1e-12,
                "case {case}: {h} vs {h_direct}"
            );
            assert!(h >= 0.0 && kl >= -1e-15);
            assert!(Arc::ptr_eq(
                &o.belief.joint(j).origin().unwrap().parent,
                &b.joints[j]
            ));
        }
    }
}

#[test]
fn divergences_along_chains_of_steps_equal_those_of_the_posteriors() {
    // Three hypothetical steps, on one joint or several, from b; and from an unrelated belief.
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for case in 0..300 {
        let (b, c) = random_belief(&mut rng, case);
        let n = b.n_joints();
        let (mut stepped, mut direct, mut at) = (b.clone(), b.clone(), c.clone());
        for _ in 0..3 {
            let j = if rng.gen_bool(0.5) {
                0
            } else {
                rng.gen_range(0..n)
            };
            let o = stepped.outcomes(j, &at)[rng.gen_range(0..2)].clone();
            direct.observe(j, &at, o.locked);
            stepped = o.belief;
            at = o.config;
            let (kl, kl_direct) = (b.kl(&stepped), kl_of_posteriors(&b, &direct));
            assert!(
                (kl - kl_direct).abs() < 1e-12,
                "case {case}: {kl} vs {kl_direct}"
            );
            // expected_kl reads the same closed forms as outcomes + kl, exactly.
            let j2 = rng.gen_range(0..n);
            let by_outcomes: f64 = stepped
                .outcomes(j2, &at)
                .iter()
                .fold(0.0, |e, o| e + o.probability * b.kl(&o.belief));
            assert_eq!(b.expected_kl(&stepped, j2, &at), by_outcomes, "case {case}");
        }
        let (other, _) = random_belief(&mut rng, case);
        if other.n_joints() == n {
            let o = &other.outcomes(0, &c)[1];
            let direct = observed(&other, 0, &c, true);
            let (kl, kl_direct) = (b.kl(&o.belief), kl_of_posteriors(&b, &direct));
            assert!(
                (kl - kl_direct).abs() <= 1e-12 * kl_direct.max(1.0),
                "case {case}: {kl} vs {kl_direct}"
            );
        }
    }
}

#[test]
fn a_long_chain_of_steps_remembers_a_few_and_stays_exact() {
    let mut b = uniform_belief(3, BetaPrior::default());
    b.observe(0, &Config::from_word(0), true);
    let (mut stepped, mut direct) = (b.clone(), b.clone());
    for t in 0..40 {
        let c = Config::from_word(t % 4);
        stepped = stepped.outcomes(0, &c)[(t % 3 == 0) as usize]
            .belief
            .clone();
        direct.observe(0, &c, t % 3 == 0);
    }
    // The chain of origins is cut every few steps, so it never grows with the script.
    let mut length = 0;
    let mut joint = stepped.joint(0);
    while let Some(o) = joint.origin() {
        length += 1;
        joint = &o.parent;
    }
    assert!((1..=8).contains(&length), "{length} steps remembered");
    assert!((b.kl(&stepped) - kl_of_posteriors(&b, &direct)).abs() < 1e-12);
}

#[test]
fn a_box_of_two_hundred_joints_learns_a_locker_past_the_first_word() {
    // Joint 5 is locked exactly while joint 150 is closed; joint 199 varies too, independently.
    let n = 200;
    let mut b = uniform_belief(n, BetaPrior::default());
    let at =
        |open_150: bool, open_199: bool| Config::CLOSED.with(150, open_150).with(199, open_199);
    for t in 0..12 {
        let (open_150, open_199) = (t % 2 == 0, t % 3 == 0);
        b.observe(5, &at(open_150, open_199), !open_150);
    }
    let posterior = b.posterior(5);
    let best = (0..posterior.len())
        .max_by(|&x, &y| posterior[x].total_cmp(&posterior[y]))
        .unwrap();
    assert_eq!(
        best,
        1 + 150,
        "hypothesis index 1 + k is \"joint k decides\""
    );
    // By hand: under I one cell with 6 locked, 6 unlocked; under 150 two pure cells of 6; under
    // 199 cells (2, 2) and (4, 4); the other 198 hypotheses see one cell, like I.
    let a = BetaPrior::default().alpha;
    let ln_ml = |cells: &[(f64, f64)]| -> f64 {
        cells
            .iter()
            .map(|&(n1, n0)| ln_beta(a + n1, a + n0) - ln_beta(a, a))
            .sum()
    };
    let independent = ln_ml(&[(6.0, 6.0)]);
    let ratio_150 = (ln_ml(&[(6.0, 0.0), (0.0, 6.0)]) - independent).exp();
    let ratio_199 = (ln_ml(&[(2.0, 2.0), (4.0, 4.0)]) - independent).exp();
    let expected = ratio_150 / (ratio_150 + ratio_199 + 199.0);
    assert!(
        (posterior[1 + 150] - expected).abs() < 1e-12,
        "{} vs {expected}",
        posterior[1 + 150]
    );
    // Joints that never moved cannot be told from I: the same posterior, bit for bit.
    assert_eq!(posterior[1 + 7], posterior[0]);
    let recomputed = b.recomputed_log_posterior(5);
    for (h, &p) in posterior.iter().enumerate() {
        assert!(
            (p.ln() - recomputed[h]).abs() < 1e-12 || p == 0.0,
            "hypothesis {h}"
        );
    }
    assert!((posterior.iter().sum::<f64>() - 1.0).abs() < 1e-12);
}

#[test]
fn the_belief_of_a_large_box_fits_the_memory_figure_the_joint_limit_is_built_on() {
    use crate::config::BELIEF_BYTES_PER_JOINT_SQUARED;
    for n in [10, 64, 200] {
        let mut b = uniform_belief(n, BetaPrior::default());
        b.observe(0, &Config::CLOSED.with(n - 1, true), true);
        let bytes = b.heap_bytes();
        assert!(
            bytes <= BELIEF_BYTES_PER_JOINT_SQUARED * n * n,
            "{n} joints: {bytes} bytes, more than {BELIEF_BYTES_PER_JOINT_SQUARED}·n²"
        );
        assert!(
            bytes >= 88 * n * n,
            "{n} joints: {bytes} bytes: the figure is not loose"
        );
    }
}

/// The parent sets of size ≤ 2 in the documented order, built here independently: `I`, every
/// joint, every pair (a < b) in lexicographic order.
fn sets_up_to_pairs(n: usize) -> Vec<Vec<usize>> {
    let mut sets = vec![vec![]];
    sets.extend((0..n).map(|k| vec![k]));
    for a in 0..n {
        for b in a + 1..n {
            sets.push(vec![a, b]);
        }
    }
    sets
}

#[test]
fn parent_set_posterior_equals_brute_force_over_all_structures() {
    // K = 2, N ≤ 4: every structure D = (D^0, …, D^{N−1}) with D^j a set of ≤ 2 joints, each
    // set's cells the joint configurations of its parents; prior and likelihood in log space.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for n in 1..=4usize {
        for (case, adversarial) in [false, true, false, true].into_iter().enumerate() {
            let alpha = if case < 2 { 0.1 } else { 0.7 };
            let beta = BetaPrior::symmetric(alpha).unwrap();
            let context = ctx(n).with_parents(2);
            let space = Arc::new(HypothesisSpace::with_parents(n, 2));
            let mut b = if adversarial {
                Belief::new(space, beta, &mut Adversarial, &context).unwrap()
            } else {
                Belief::new(space, beta, &mut super::prior::Uniform, &context).unwrap()
            };
            let history = random_history(&mut rng, n, 14);
            for (j, c, locked) in &history {
                b.observe(*j, c, *locked);
            }
            let sets = sets_up_to_pairs(n);
            let h = sets.len();
            // The prior by its definition: uniform 1/|H|; adversarial 0.7 on I and 0.3 spread
            // over the non-empty sets without j.
            let prior = |j: usize, set: &[usize]| -> f64 {
                if !adversarial {
                    return 1.0 / h as f64;
                }
                let others = sets
                    .iter()
                    .filter(|s| !s.is_empty() && !s.contains(&j))
                    .count();
                match set {
                    [] => 0.7,
                    s if s.contains(&j) => 0.0,
                    _ => 0.3 / others as f64,
                }
            };
            let log_likelihood = |j: usize, set: &[usize]| -> f64 {
                let mut cells = vec![Vec::new(); 1 << set.len()];
                for (jj, c, locked) in &history {
                    if *jj == j {
                        let z: usize = set.iter().enumerate().map(|(i, &k)| c.bit(k) << i).sum();
                        cells[z].push(*locked);
                    }
                }
                cells
                    .iter()
                    .map(|o| beta_bernoulli_sequence(alpha, alpha, o).ln())
                    .sum()
            };
            let mut log_weights = Vec::with_capacity(h.pow(n as u32));
            for code in 0..h.pow(n as u32) {
                let structure: Vec<usize> = (0..n).map(|j| code / h.pow(j as u32) % h).collect();
                let mut log_w = 0.0;
                for (j, &d) in structure.iter().enumerate() {
                    log_w += prior(j, &sets[d]).ln() + log_likelihood(j, &sets[d]);
                }
                log_weights.push((structure, log_w));
            }
            let top = log_weights
                .iter()
                .map(|(_, w)| *w)
                .fold(f64::NEG_INFINITY, f64::max);
            let mut marginal = vec![vec![0.0; h]; n];
            let mut total = 0.0;
            for (structure, log_w) in &log_weights {
                let w = (log_w - top).exp();
                total += w;
                for (j, &d) in structure.iter().enumerate() {
                    marginal[j][d] += w;
                }
            }
            for (j, weights) in marginal.iter().enumerate() {
                let expected: Vec<f64> = weights.iter().map(|w| w / total).collect();
                assert_close(b.posterior(j), &expected, 1e-12);
                let sum: f64 = b.posterior(j).iter().sum();
                assert!((sum - 1.0).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn one_parent_is_the_one_to_one_model_to_the_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for n in [1, 3, 6] {
        let history = random_history(&mut rng, n, 20);
        let beta = BetaPrior::default();
        let one = Arc::new(HypothesisSpace::with_parents(n, 1));
        let mut a = Belief::new(one, beta, &mut Adversarial, &ctx(n).with_parents(1)).unwrap();
        let old = Arc::new(HypothesisSpace::one_to_one(n));
        let mut b = Belief::new(old, beta, &mut Adversarial, &ctx(n)).unwrap();
        for (j, c, locked) in &history {
            a.observe(*j, c, *locked);
            b.observe(*j, c, *locked);
        }
        for j in 0..n {
            assert_eq!(a.posterior(j), b.posterior(j));
        }
    }
}
