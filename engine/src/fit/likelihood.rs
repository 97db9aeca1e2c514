//! The probability a candidate model gives each recorded choice (docs/fitting.md).
//!
//! Everything that does not depend on the fitted parameters — the belief after the recorded
//! history, the strategy's scores, the untried-first set, the expert's choice set — is computed
//! once per recorded step into a [`Choice`]; the likelihood of any `(β, ε)` is then a cheap sum
//! over those, which is what lets the optimiser, the Hessian and the recovery runs call it
//! thousands of times (through the fit's table, `table.rs`, which lays the choices out for it).

use crate::belief::math::log_sum_exp;

/// What a candidate says about one recorded choice, before `β` and `ε` are applied.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// The number of joints `N` (the lapse is uniform over all of them).
    pub n: usize,
    /// The joint chosen.
    pub chosen: usize,
    /// How the candidate's policy `π` spreads over the joints.
    pub policy: Policy,
}

/// The candidate's policy at one step, without the lapse.
#[derive(Clone, Debug, PartialEq)]
pub enum Policy {
    /// Uniform over these joints whatever `β` (the expert's choice set; the untried joints under
    /// the untried-first rule; every joint for `random`).
    Set(Vec<usize>),
    /// A softmax of these scores, one per joint, at inverse temperature `β`.
    Scores(Vec<f64>),
}

impl Policy {
    /// The joints that share all of `π`'s mass as β → ∞: the set, or the joints with the
    /// largest score (the decision rule has given its tied scores the best's value, so these
    /// are the strategy's best joints).
    pub fn limit_set(&self) -> Vec<usize> {
        match self {
            Policy::Set(set) => set.clone(),
            Policy::Scores(scores) => {
                let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                (0..scores.len()).filter(|&j| scores[j] == best).collect()
            }
        }
    }
}

/// `ln π(chosen)` under inverse temperature `beta`.
///
/// Softmax: `π_j = exp(β s_j) / Σ_k exp(β s_k)`, by log-sum-exp. Joints with score `+∞` (the
/// study's `untried = infinite` rule) share all the mass; with `β = 0` every joint gets `1/N`.
pub(crate) fn ln_policy(choice: &Choice, beta: f64) -> f64 {
    match &choice.policy {
        Policy::Set(set) => {
            if set.contains(&choice.chosen) {
                -(set.len() as f64).ln()
            } else {
                f64::NEG_INFINITY
            }
        }
        Policy::Scores(scores) => {
            let infinite: Vec<usize> = (0..scores.len())
                .filter(|&j| scores[j] == f64::INFINITY)
                .collect();
            if !infinite.is_empty() && beta > 0.0 {
                return if infinite.contains(&choice.chosen) {
                    -(infinite.len() as f64).ln()
                } else {
                    f64::NEG_INFINITY
                };
            }
            if beta == 0.0 {
                return -(scores.len() as f64).ln();
            }
            let z: Vec<f64> = scores.iter().map(|&s| beta * s).collect();
            z[choice.chosen] - log_sum_exp(&z)
        }
    }
}

/// `ln p(chosen)` with the lapse: `p = (1 − ε) π + ε / N`, from `ln ε` and `ln(1 − ε)` so that
/// neither end loses precision.
pub(crate) fn ln_prob(choice: &Choice, beta: f64, ln_eps: f64, ln_one_minus_eps: f64) -> f64 {
    lapse(
        ln_policy(choice, beta),
        (choice.n as f64).ln(),
        ln_eps,
        ln_one_minus_eps,
    )
}

/// `ln((1 − ε) π + ε / N)` from `ln π`, `ln N`, `ln ε` and `ln(1 − ε)`: the lapse mixture of
/// one choice (here and in the fit's table, `table.rs`).
pub(crate) fn lapse(ln_pi: f64, ln_n: f64, ln_eps: f64, ln_one_minus_eps: f64) -> f64 {
    log_add_exp(ln_one_minus_eps + ln_pi, ln_eps - ln_n)
}

/// `ln(e^a + e^b)`, exact at `−∞`.
pub(crate) fn log_add_exp(a: f64, b: f64) -> f64 {
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    if hi == f64::NEG_INFINITY {
        return f64::NEG_INFINITY;
    }
    hi + (lo - hi).exp().ln_1p()
}

/// `ln(1 + e^x)` without overflow.
pub(crate) fn softplus(x: f64) -> f64 {
    if x > 0.0 {
        x + (-x).exp().ln_1p()
    } else {
        x.exp().ln_1p()
    }
}

/// The log-likelihood of `choices` at `β = beta` and lapse `ε = 1 / (1 + e^{−logit_eps})`,
/// choice by choice: the definition the fit's table (`table.rs`) computes faster and is tested
/// against bit for bit; a design's search, which evaluates each subject once at known
/// parameters, uses it directly (a table would cost more than it saves).
pub(crate) fn log_likelihood(choices: &[Choice], beta: f64, logit_eps: f64) -> f64 {
    let ln_eps = -softplus(-logit_eps);
    let ln_one_minus = -softplus(logit_eps);
    choices
        .iter()
        .map(|c| ln_prob(c, beta, ln_eps, ln_one_minus))
        .sum()
}

/// The log-likelihood of choosing uniformly at random: `−Σ ln N`.
pub(crate) fn log_likelihood_random(choices: &[Choice]) -> f64 {
    choices.iter().map(|c| -(c.n as f64).ln()).sum()
}

/// An upper bound of the log-likelihood at lapse `ε = 1 / (1 + e^{−logit_eps})` whatever
/// `β`: every `π(chosen) ≤ 1`, so `p ≤ (1 − ε) + ε / N`, and the bound is
/// `Σ ln(1 − ε (1 − 1/N))`. Near `ε = 1` it is random choice's, which lets a profile interval
/// of `ε` know that its upper edge lies far outside without searching there.
pub(crate) fn ceiling_at_lapse(choices: &[Choice], logit_eps: f64) -> f64 {
    let eps = 1.0 / (1.0 + (-logit_eps).exp());
    choices
        .iter()
        .map(|c| (-eps * (1.0 - 1.0 / c.n as f64)).ln_1p())
        .sum()
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    #[test]
    fn the_lapse_ceiling_bounds_every_beta() {
        // Scores (0, 1, 2) with joint 2 chosen, and a set step {1, 3} of 5: at every β and ε
        // the log-likelihood stays below the ceiling, which at ε → 1 is random choice's.
        let choices = [
            scored(&[0.0, 1.0, 2.0], 2),
            Choice {
                n: 5,
                chosen: 1,
                policy: Policy::Set(vec![1, 3]),
            },
        ];
        for v in [-12.0, -3.0, 0.0, 2.0, 12.0] {
            let ceiling = ceiling_at_lapse(&choices, v);
            for beta in [0.0, 0.5, 4.0, 400.0] {
                assert!(
                    log_likelihood(&choices, beta, v) <= ceiling + 1e-12,
                    "β {beta}, v {v}"
                );
            }
        }
        let random = log_likelihood_random(&choices);
        assert!((ceiling_at_lapse(&choices, 12.0) - random).abs() < 1e-4);
        assert!(ceiling_at_lapse(&choices, -12.0).abs() < 1e-4);
    }

    /// A choice of `chosen` by a softmax of `scores` over as many joints.
    pub(crate) fn scored(scores: &[f64], chosen: usize) -> Choice {
        Choice {
            n: scores.len(),
            chosen,
            policy: Policy::Scores(scores.to_vec()),
        }
    }

    #[test]
    fn softmax_with_lapse_matches_a_hand_computation() {
        // Scores (0, 1, 2), β = 2, ε = 0.1, joint 2 chosen:
        // π_2 = e^4 / (1 + e^2 + e^4) = 54.59815 / 62.98721 = 0.866813…
        // p = 0.9 · 0.866813 + 0.1 / 3 = 0.813465…
        let c = scored(&[0.0, 1.0, 2.0], 2);
        let e4 = 4f64.exp();
        let pi = e4 / (1.0 + 2f64.exp() + e4);
        assert!((pi - 0.866_813).abs() < 1e-6);
        assert!((0.9 * pi + 0.1 / 3.0 - 0.813_465).abs() < 1e-6);
        let p = 0.9 * pi + 0.1 / 3.0;
        let logit = (0.1f64 / 0.9).ln();
        assert!((log_likelihood(std::slice::from_ref(&c), 2.0, logit) - p.ln()).abs() < 1e-12);
        // Two choices multiply.
        let c0 = scored(&[0.0, 1.0, 2.0], 0);
        let p0 = 0.9 * (1.0 / (1.0 + 2f64.exp() + e4)) + 0.1 / 3.0;
        let ll = log_likelihood(&[c, c0], 2.0, logit);
        assert!((ll - (p * p0).ln()).abs() < 1e-12);
    }

    #[test]
    fn constant_scores_make_beta_irrelevant_and_equal_random() {
        let choices: Vec<Choice> = (0..7).map(|k| scored(&[0.3; 4], k % 4)).collect();
        let random = log_likelihood_random(&choices);
        assert!((random - 7.0 * -(4f64.ln())).abs() < 1e-12);
        for beta in [0.0, 0.5, 3.0, 100.0] {
            for logit in [-5.0, 0.0, 4.0] {
                assert!((log_likelihood(&choices, beta, logit) - random).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn sets_give_their_members_equal_mass_and_the_rest_only_the_lapse() {
        let inside = Choice {
            n: 5,
            chosen: 1,
            policy: Policy::Set(vec![1, 3]),
        };
        let outside = Choice {
            chosen: 0,
            ..inside.clone()
        };
        let logit = (0.2f64 / 0.8).ln();
        let p_in: f64 = 0.8 * 0.5 + 0.2 / 5.0;
        assert!((log_likelihood(&[inside], 7.0, logit) - p_in.ln()).abs() < 1e-12);
        assert!((log_likelihood(&[outside], 7.0, logit) - (0.2f64 / 5.0).ln()).abs() < 1e-12);
    }

    #[test]
    fn probabilities_sum_to_one() {
        let scores = [0.1, -2.0, 0.7, 0.7, 3.0];
        for beta in [0.0, 0.4, 9.0] {
            let total: f64 = (0..5)
                .map(|k| log_likelihood(&[scored(&scores, k)], beta, -1.3).exp())
                .sum();
            assert!((total - 1.0).abs() < 1e-12);
        }
    }
}
