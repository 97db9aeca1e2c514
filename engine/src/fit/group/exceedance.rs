//! Exceedance probabilities of a Dirichlet, exactly (to quadrature precision), without sampling.
//!
//! `r ~ Dir(α)` is `g / Σg` with independent `g_j ~ Gamma(α_j, 1)`, and `r_k` is the largest
//! frequency exactly when `g_k` is the largest gamma variable. So
//!
//! `EP_k = P(r_k > r_j ∀ j ≠ k) = ∫₀^∞ f_{α_k}(x) Π_{j≠k} P(α_j, x) dx`,
//!
//! with `f_α` the Gamma(α, 1) density and `P` the regularised lower incomplete gamma function:
//! a one-dimensional integral whatever the number of models. It is computed by Simpson's rule in
//! `t = ln x` (where every Gamma density is a smooth bump of width about `1/√α`), on a grid fine
//! enough for the narrowest, with every factor in log space. Sampling (spm_BMS draws 10⁶
//! Dirichlet vectors) would need a seed and carry a Monte-Carlo error of about 10⁻³; the
//! integral needs neither, and the tests check it against the closed form for two models
//! (`EP_1 = 1 − I_{1/2}(α₁, α₂)`) and against sampling for more.

use super::special::{ln_gamma, ln_gamma_p};

/// Grid points per unit of `t` per `√α_max`: 20 points across one standard deviation of the
/// narrowest density.
const POINTS_PER_WIDTH: f64 = 20.0;

/// The fewest grid points.
const MIN_POINTS: usize = 4_000;

/// `EP_k` for every `k` of `Dir(alpha)` (every `α_k > 0`); they sum to 1 up to the quadrature
/// error (below 10⁻⁹ in the tests), and each is kept within [0, 1], which a dominant model's
/// quadrature would otherwise pass by its rounding (~10⁻¹⁴). Models with equal `α` get equal
/// probabilities, bit for bit.
pub(crate) fn exceedance_probabilities(alpha: &[f64]) -> Vec<f64> {
    let k = alpha.len();
    if k == 1 {
        return vec![1.0];
    }
    let min = alpha.iter().copied().fold(f64::INFINITY, f64::min);
    let max = alpha.iter().copied().fold(0.0, f64::max);
    // Below x = e^lo a density's mass is at most about x^α ≤ e^−40; above the upper end every
    // density is past its mean by 12 standard deviations and 40 more units.
    let lo = -40.0 / min.min(1.0);
    let hi = alpha
        .iter()
        .map(|&a| a + 12.0 * a.sqrt() + 40.0)
        .fold(0.0, f64::max)
        .ln();
    let wanted = ((hi - lo) * max.sqrt().max(1.0) * POINTS_PER_WIDTH).ceil() as usize;
    let intervals = wanted.max(MIN_POINTS).next_multiple_of(2);
    let h = (hi - lo) / intervals as f64;
    let ln_norm: Vec<f64> = alpha.iter().map(|&a| ln_gamma(a)).collect();
    let mut ln_p = vec![0.0; k];
    let mut ep = vec![0.0; k];
    for i in 0..=intervals {
        let t = lo + i as f64 * h;
        let x = t.exp();
        let weight = match i {
            0 => 1.0,
            _ if i == intervals => 1.0,
            _ if i % 2 == 1 => 4.0,
            _ => 2.0,
        };
        let mut all = 0.0;
        for (lp, &a) in ln_p.iter_mut().zip(alpha) {
            *lp = ln_gamma_p(a, x);
            all += *lp;
        }
        for j in 0..k {
            // f_α(x) dx = x^α e^−x / Γ(α) dt in t = ln x.
            let ln_density = alpha[j] * t - x - ln_norm[j];
            ep[j] += weight * (ln_density + all - ln_p[j]).exp();
        }
    }
    ep.iter().map(|e| (e * h / 3.0).clamp(0.0, 1.0)).collect()
}

#[cfg(test)]
mod tests {
    use super::super::special::beta_cdf;
    use super::*;
    use crate::rng::rng_from_seed;
    use crate::script::api::sample::ln_gamma_sample;

    #[test]
    fn two_models_match_the_beta_closed_form() {
        // r₁ ~ Beta(α₁, α₂): EP₁ = P(r₁ > 1/2) = 1 − I_{1/2}(α₁, α₂).
        for (a1, a2) in [
            (1.0, 1.0),
            (3.0, 1.0),
            (8.5, 4.5),
            (30.0, 2.0),
            (1.0, 101.0),
        ] {
            let ep = exceedance_probabilities(&[a1, a2]);
            let exact = 1.0 - beta_cdf(0.5, a1, a2);
            assert!(
                (ep[0] - exact).abs() < 1e-9,
                "({a1}, {a2}): {ep:?} vs {exact}"
            );
            assert!((ep[0] + ep[1] - 1.0).abs() < 1e-9);
        }
        // Dir(3, 1): EP₁ = 1 − (1/2)³ = 7/8 (I_x(3, 1) = x³).
        let ep = exceedance_probabilities(&[3.0, 1.0]);
        assert!((ep[0] - 0.875).abs() < 1e-9);
    }

    #[test]
    fn equal_parameters_give_equal_probabilities() {
        for k in [3, 5, 8] {
            let ep = exceedance_probabilities(&vec![2.5; k]);
            assert!(ep.iter().all(|&e| e == ep[0]), "{ep:?}");
            assert!((ep[0] - 1.0 / k as f64).abs() < 1e-9);
        }
    }

    #[test]
    fn many_models_match_sampling() {
        // An independent estimate: the fraction of 100,000 draws of Dir(α) whose largest entry
        // is k (as spm_BMS computes it); its standard error is at most 0.0016.
        let alpha = [4.0, 2.5, 6.0, 1.0, 12.0, 11.0];
        let ep = exceedance_probabilities(&alpha);
        assert!((ep.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let mut rng = rng_from_seed(7);
        let draws = 100_000;
        let mut wins = [0usize; 6];
        for _ in 0..draws {
            let g: Vec<f64> = alpha
                .iter()
                .map(|&a| ln_gamma_sample(a, &mut rng))
                .collect();
            let best = (0..6).max_by(|&a, &b| g[a].total_cmp(&g[b])).unwrap();
            wins[best] += 1;
        }
        for (e, w) in ep.iter().zip(wins) {
            let sampled = w as f64 / draws as f64;
            assert!((e - sampled).abs() < 0.006, "{ep:?} vs {wins:?}");
        }
    }

    #[test]
    fn a_dominant_model_stays_a_probability() {
        // One model with nearly all of 60 subjects among 18: its exceedance is 1 to within the
        // quadrature's rounding, which must not carry it past 1 (a page refuses it).
        for lead in [40.0, 55.0, 60.0, 61.0, 75.0] {
            let mut alpha = vec![1.0; 18];
            alpha[3] = lead;
            let ep = exceedance_probabilities(&alpha);
            assert!(ep.iter().all(|e| (0.0..=1.0).contains(e)), "{ep:?}");
            assert!(ep[3] > 1.0 - 1e-9, "{}", ep[3]);
        }
    }

    #[test]
    fn large_counts_stay_accurate() {
        // 500 subjects: α far from 1, densities narrow; still two-model exact.
        let ep = exceedance_probabilities(&[260.0, 242.0]);
        let exact = 1.0 - beta_cdf(0.5, 260.0, 242.0);
        assert!((ep[0] - exact).abs() < 1e-9, "{} vs {exact}", ep[0]);
    }
}
