//! How well one design tells the generators apart, from its simulated subjects.
//!
//! For a subject simulated from generator `g`, `p(h | D)` is the posterior of every generator
//! `h` given the subject's data `D`, with equal prior weight on the `K` generators and each
//! generator's likelihood at its true parameters (averaged over the true `β`, `ε` values when
//! the file gives several: the subjects draw them uniformly). Three numbers per design:
//!
//! - **expected posterior** of the true generator, `E[p(g | D)]`;
//! - **MAP recovery**: the fraction of subjects whose most probable generator is their own
//!   (a tie of `m` generators counts `1/m`) — what the best possible classifier achieves when
//!   the parameters are known;
//! - **mutual information** `I(G; D) = E[ln p(g | D) − ln p(g)] = ln K + E[ln p(g | D)]`, in
//!   bits: 0 when the data say nothing about the generator, `log₂ K` when they always name it.
//!   The average over subjects drawn from the model is an unbiased Monte-Carlo estimate of it.
//!
//! Each has a 95% normal-approximation interval: every generator has the same number of
//! subjects, so the estimate is the mean of the per-generator means and its standard error
//! `√(Σ_g s_g² / n_g) / K` (`s_g` the sample standard deviation of generator `g`'s subjects).
//! The recovery of fitted models (AIC rank 1, as `lockbox fit --recover` assigns) gets a Wilson
//! interval.

use crate::belief::math::log_sum_exp;

/// What one simulated subject says about its design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubjectScore {
    /// The generating model's index.
    pub generator: usize,
    /// `ln p(g | D)` of its own generator.
    pub ln_posterior: f64,
    /// `1/m` when its own generator is among the `m` most probable, else 0.
    pub map_credit: f64,
}

/// Scores a subject of generator `g` from every generator's log-likelihood of its data.
pub fn subject_score(generator: usize, log_likelihoods: &[f64]) -> SubjectScore {
    let total = log_sum_exp(log_likelihoods);
    let ln_posterior = log_likelihoods[generator] - total;
    let best = log_likelihoods
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let ties = log_likelihoods.iter().filter(|&&l| l == best).count();
    let map_credit = if log_likelihoods[generator] == best {
        1.0 / ties as f64
    } else {
        0.0
    };
    SubjectScore {
        generator,
        ln_posterior,
        map_credit,
    }
}

/// An estimate with its 95% interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The point estimate.
    pub value: f64,
    /// The interval's lower end.
    pub lo: f64,
    /// The interval's upper end.
    pub hi: f64,
}

/// The mean over generators of the per-generator mean of `value`, with its normal 95% interval
/// (`1.96` standard errors, the standard error stratified by generator).
pub fn stratified(
    scores: &[SubjectScore],
    k: usize,
    value: impl Fn(&SubjectScore) -> f64,
) -> Estimate {
    let mut mean = 0.0;
    let mut variance = 0.0;
    for g in 0..k {
        let xs: Vec<f64> = scores
            .iter()
            .filter(|s| s.generator == g)
            .map(&value)
            .collect();
        let n = xs.len() as f64;
        if xs.is_empty() {
            continue;
        }
        let m = xs.iter().sum::<f64>() / n;
        mean += m / k as f64;
        if xs.len() > 1 {
            let s2 = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
            variance += s2 / n / (k * k) as f64;
        }
    }
    let half = 1.96 * variance.sqrt();
    Estimate {
        value: mean,
        lo: mean - half,
        hi: mean + half,
    }
}

/// A design's three numbers from its subjects' scores over `k` generators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Discrimination {
    /// Subjects scored.
    pub subjects: usize,
    /// The MAP recovery.
    pub map_recovery: Estimate,
    /// The expected posterior of the true generator.
    pub posterior: Estimate,
    /// The mutual information between generator and data, in bits.
    pub information: Estimate,
}

/// [`Discrimination`] of `scores` (subjects of `k` generators, as many of each).
pub fn discrimination(scores: &[SubjectScore], k: usize) -> Discrimination {
    let bits = std::f64::consts::LN_2;
    let ln_k = (k as f64).ln();
    Discrimination {
        subjects: scores.len(),
        map_recovery: stratified(scores, k, |s| s.map_credit),
        posterior: stratified(scores, k, |s| s.ln_posterior.exp()),
        information: stratified(scores, k, |s| (ln_k + s.ln_posterior) / bits),
    }
}

/// The Wilson 95% interval of `correct` successes in `n` trials.
pub fn wilson(correct: usize, n: usize) -> Estimate {
    if n == 0 {
        return Estimate {
            value: 0.0,
            lo: 0.0,
            hi: 1.0,
        };
    }
    let z = 1.96_f64;
    let n_f = n as f64;
    let p = correct as f64 / n_f;
    let centre = (p + z * z / (2.0 * n_f)) / (1.0 + z * z / n_f);
    let half = z * (p * (1.0 - p) / n_f + z * z / (4.0 * n_f * n_f)).sqrt() / (1.0 + z * z / n_f);
    Estimate {
        value: p,
        lo: (centre - half).max(0.0),
        hi: (centre + half).min(1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_that_say_nothing_carry_no_information_and_data_that_name_the_generator_all_of_it() {
        // Equal likelihoods: p(g | D) = 1/K, so I = ln K + ln(1/K) = 0; MAP credit 1/K (a tie
        // of all K); the expected posterior 1/K.
        let k = 4;
        let flat: Vec<SubjectScore> = (0..k).map(|g| subject_score(g, &[-3.0; 4])).collect();
        let d = discrimination(&flat, k);
        assert!(d.information.value.abs() < 1e-12);
        assert!((d.posterior.value - 0.25).abs() < 1e-12);
        assert!((d.map_recovery.value - 0.25).abs() < 1e-12);
        // Each subject's own generator 1000 nats ahead: p → 1, I → log₂ 4 = 2 bits.
        let sharp: Vec<SubjectScore> = (0..k)
            .map(|g| {
                let mut ll = vec![-1000.0; k];
                ll[g] = 0.0;
                subject_score(g, &ll)
            })
            .collect();
        let d = discrimination(&sharp, k);
        assert!((d.information.value - 2.0).abs() < 1e-12);
        assert_eq!(d.map_recovery.value, 1.0);
    }

    #[test]
    fn a_two_generator_case_by_hand() {
        // Generator 0's subject: ln L = (ln 0.3, ln 0.1) → p(0 | D) = 0.3 / 0.4 = 0.75.
        // Generator 1's subject: ln L = (ln 0.2, ln 0.2) → p(1 | D) = 0.5, a tie (credit ½).
        let a = subject_score(0, &[0.3f64.ln(), 0.1f64.ln()]);
        let b = subject_score(1, &[0.2f64.ln(), 0.2f64.ln()]);
        assert!((a.ln_posterior - 0.75f64.ln()).abs() < 1e-12);
        assert_eq!((a.map_credit, b.map_credit), (1.0, 0.5));
        let d = discrimination(&[a, b], 2);
        // I = ln 2 + (ln 0.75 + ln 0.5) / 2 nats = (0.693147 − 0.143841 − 0.346574) / ln 2
        //   = 0.202733 / 0.693147 = 0.292481 bits.
        assert!((d.information.value - 0.292_481).abs() < 1e-6);
        assert!((d.posterior.value - 0.625).abs() < 1e-12);
        assert!((d.map_recovery.value - 0.75).abs() < 1e-12);
        // One subject per generator: no variance, a zero-width interval.
        assert_eq!(d.posterior.lo, d.posterior.hi);
    }

    #[test]
    fn the_stratified_interval_matches_a_hand_computation() {
        // Generator 0: values 0 and 1 (mean ½, s² = ½); generator 1: 1 and 1 (mean 1, s² = 0).
        // Mean (½ + 1)/2 = 0.75; se = √(½ / 2) / 2 = 0.25; interval 0.75 ± 0.49.
        let s = |g, c| SubjectScore {
            generator: g,
            ln_posterior: 0.0,
            map_credit: c,
        };
        let e = stratified(&[s(0, 0.0), s(0, 1.0), s(1, 1.0), s(1, 1.0)], 2, |x| {
            x.map_credit
        });
        assert!((e.value - 0.75).abs() < 1e-12);
        assert!((e.hi - 1.24).abs() < 1e-12 && (e.lo - 0.26).abs() < 1e-12);
    }

    #[test]
    fn wilson_matches_a_hand_computation() {
        // 62 of 160: p = 0.3875; z² / n = 0.02401; centre = (0.3875 + 0.012005) / 1.02401
        // = 0.390133; half = 1.96 √(0.3875 · 0.6125 / 160 + 3.8416 / 102400) / 1.02401
        // = 1.96 · 0.038995 / 1.02401 = 0.074638 → [0.3155, 0.4648].
        let w = wilson(62, 160);
        assert!((w.value - 0.3875).abs() < 1e-12);
        assert!(
            (w.lo - 0.3155).abs() < 5e-4 && (w.hi - 0.4648).abs() < 5e-4,
            "{w:?}"
        );
    }
}
