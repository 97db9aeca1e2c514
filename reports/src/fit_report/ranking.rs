//! The ranking of candidates by AIC, with the quantities computed from it: ΔAIC and the Akaike
//! and Schwarz weights, recomputed from the AIC and BIC the table shows so that the table is
//! consistent with itself.

use super::data::FitRow;

/// One candidate in the ranking.
#[derive(Clone, Debug, PartialEq)]
pub struct Ranked<'a> {
    /// 1 = lowest AIC; tied candidates share their rank.
    pub rank: usize,
    /// Whether another candidate shares the rank.
    pub tied: bool,
    /// The fit.
    pub fit: &'a FitRow,
    /// AIC − the lowest AIC.
    pub delta_aic: f64,
    /// `exp(−ΔAIC/2)` normalised over the ranked candidates.
    pub akaike_weight: f64,
    /// The same from BIC.
    pub schwarz_weight: f64,
}

/// `exp(−Δ/2)` of each value's distance to the lowest, normalised to sum 1 (an infinite value
/// weighs 0).
pub fn weights(values: &[f64]) -> Vec<f64> {
    let best = values.iter().copied().fold(f64::INFINITY, f64::min);
    let raw: Vec<f64> = values
        .iter()
        .map(|v| {
            if best.is_finite() {
                (-(v - best) / 2.0).exp()
            } else {
                1.0
            }
        })
        .collect();
    let total: f64 = raw.iter().sum();
    raw.iter().map(|w| w / total).collect()
}

/// `fits` ranked by AIC, lowest first; AICs within `AIC_TIE` tie, share a rank and are listed
/// fewer parameters first, then by name (`lockbox_results::fit_rows::ranking`, the fit's own
/// rule).
pub fn rank<'a>(fits: &[&'a FitRow]) -> Vec<Ranked<'a>> {
    let entries: Vec<(f64, usize, &str)> = fits
        .iter()
        .map(|f| (f.aic, f.k, f.candidate.as_str()))
        .collect();
    let order = lockbox_results::fit_rows::ranking(&entries);
    let sorted: Vec<&FitRow> = order.iter().map(|&(i, _)| fits[i]).collect();
    let aic: Vec<f64> = sorted.iter().map(|f| f.aic).collect();
    let akaike = weights(&aic);
    let bic: Vec<f64> = sorted.iter().map(|f| f.bic).collect();
    let schwarz = weights(&bic);
    let best = aic.first().copied().unwrap_or(0.0);
    sorted
        .into_iter()
        .enumerate()
        .map(|(i, fit)| Ranked {
            rank: order[i].1,
            tied: order.iter().filter(|o| o.1 == order[i].1).count() > 1,
            fit,
            delta_aic: fit.aic - best,
            akaike_weight: akaike[i],
            schwarz_weight: schwarz[i],
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_of_aics_two_apart() {
        // Δ = 0, 2: raw weights 1 and e^{-1}; normalised 1/(1 + e^{-1}) = 0.7311.
        let w = weights(&[10.0, 12.0]);
        assert!((w[0] - 0.731_058_578_6).abs() < 1e-9, "{w:?}");
        assert!((w[0] + w[1] - 1.0).abs() < 1e-12);
        let w = weights(&[5.0, f64::INFINITY]);
        assert_eq!(w, vec![1.0, 0.0]);
    }
}
