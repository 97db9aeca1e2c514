//! What a fit's choices say beyond its log-likelihood (docs/fitting.md, "Verdicts"): how many
//! of them carry information about `β`, and whether a candidate beats chance by a likelihood
//! ratio test against random choice.

use super::likelihood::{Choice, Policy};

/// Whether the probability the candidate gives `choice` depends on `β`: its policy at that step
/// is a softmax (not a set — the untried joints under the untried-first rule, the expert's
/// choice set, random's every joint) over scores of which at least two finite ones differ and
/// none is `+∞` (a `+∞` score takes all the mass for every `β > 0`). A single joint, or scores
/// the decision rule counts as tied, leave `π` uniform whatever `β`.
pub fn informative(choice: &Choice) -> bool {
    match &choice.policy {
        Policy::Set(_) => false,
        Policy::Scores(scores) => {
            if scores.contains(&f64::INFINITY) {
                return false;
            }
            let mut finite = scores.iter().filter(|s| s.is_finite());
            match finite.next() {
                Some(first) => finite.any(|s| s != first),
                None => false,
            }
        }
    }
}

/// How many of `choices` are [`informative`].
pub fn count_informative(choices: &[Choice]) -> usize {
    choices.iter().filter(|c| informative(c)).count()
}

/// `P(χ²_k > x)`, the p-value of a likelihood-ratio statistic `x` with `k ≥ 1` degrees of
/// freedom (1 for `x ≤ 0`): `erfc(√(x/2))` for `k = 1`, `e^{−x/2}` for `k = 2`, and the
/// recurrence of the regularised upper incomplete gamma function,
/// `Q(a + 1, y) = Q(a, y) + y^a e^{−y} / Γ(a + 1)` with `a = k/2`, `y = x/2`, above.
pub fn chi_square_survival(k: usize, x: f64) -> f64 {
    assert!(k >= 1, "a chi-square needs at least one degree of freedom");
    if x.is_nan() || x <= 0.0 {
        return 1.0;
    }
    let y = x / 2.0;
    let (mut q, mut m) = if k % 2 == 1 {
        (libm::erfc(y.sqrt()), 1)
    } else {
        ((-y).exp(), 2)
    };
    while m < k {
        let a = m as f64 / 2.0;
        q += (a * y.ln() - y - libm::lgamma(a + 1.0)).exp();
        m += 2;
    }
    q.min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scored(scores: &[f64]) -> Choice {
        Choice {
            n: scores.len(),
            chosen: 0,
            policy: Policy::Scores(scores.to_vec()),
        }
    }

    #[test]
    fn only_softmax_steps_over_differing_scores_are_informative() {
        assert!(informative(&scored(&[0.0, 1.0, 1.0])));
        assert!(informative(&scored(&[0.2, 0.1])));
        // Tied (the decision rule gave ties the best's value), alone, or a +∞ that takes all.
        assert!(!informative(&scored(&[0.5, 0.5, 0.5])));
        assert!(!informative(&scored(&[0.5])));
        assert!(!informative(&scored(&[f64::INFINITY, 0.0, 1.0])));
        // The untried-first set, the expert's set: uniform over a set whatever β.
        let set = Choice {
            n: 4,
            chosen: 1,
            policy: Policy::Set(vec![1, 2]),
        };
        assert!(!informative(&set));
        assert_eq!(
            count_informative(&[scored(&[0.0, 1.0]), set, scored(&[2.0, 2.0])]),
            1
        );
    }

    #[test]
    fn chi_square_tails_match_the_tables() {
        // The 95 % points of χ²₁, χ²₂, χ²₃, χ²₄ (any table): each leaves 0.05 above it.
        for (k, x) in [
            (1, 3.841_458_820_694_124),
            (2, 5.991_464_547_107_979),
            (3, 7.814_727_903_251_178),
            (4, 9.487_729_036_781_154),
        ] {
            let p = chi_square_survival(k, x);
            assert!((p - 0.05).abs() < 1e-12, "k = {k}: {p}");
        }
        // χ²₂ is exponential with mean 2: P(> 2) = e⁻¹.
        assert!((chi_square_survival(2, 2.0) - (-1f64).exp()).abs() < 1e-15);
        assert_eq!(chi_square_survival(1, 0.0), 1.0);
        assert_eq!(chi_square_survival(2, -3.0), 1.0);
    }
}
