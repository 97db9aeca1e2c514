//! Intervals on the table's numbers: Wilson's for a success rate, a seeded bootstrap for a
//! median of steps to open.

use super::bootstrap::bootstrap_interval;
use crate::stats::{median_steps, MedianSteps};

/// The 0.975 quantile of the standard normal distribution.
const Z_975: f64 = 1.959_963_984_540_054;

/// The 95% Wilson score interval of `successes` out of `n` (`None` for `n = 0`).
///
/// Chosen over the normal (Wald) interval, which collapses to a point at 0/n and n/n and
/// undercovers at the rates a 10-trial cell has, and over Clopper–Pearson, which is
/// conservative (covers more than 95%): Wilson's covers close to 95% on average at every n
/// (Brown, Cai & DasGupta 2001). It is `scipy.stats.binomtest(k, n).proportion_ci(method="wilson")`.
pub fn wilson(successes: usize, n: usize) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let (k, n) = (successes as f64, n as f64);
    let z2 = Z_975 * Z_975;
    let centre = (k + z2 / 2.0) / (n + z2);
    let half = Z_975 / (n + z2) * (k * (n - k) / n + z2 / 4.0).sqrt();
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

/// The 95% percentile bootstrap interval of the median of steps to open, unsolved trials as
/// `+∞` (so a bound is `+∞`, "not opened", when at least half of a resample did not open
/// the box); seeded by `label`.
pub fn median_interval(label: &str, steps_to_open: &[Option<u32>]) -> Option<(f64, f64)> {
    bootstrap_interval(label, steps_to_open.len(), |draw| {
        let sample: Vec<Option<u32>> = draw.iter().map(|&i| steps_to_open[i]).collect();
        median_steps(&sample).map_or(f64::NAN, MedianSteps::value)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_by_hand() {
        // 7 of 10: z² = 3.841459; centre (7 + 1.920729) / 13.841459 = 0.644493;
        // half 1.959964 / 13.841459 · √(2.1 + 0.960365) = 0.141601 · 1.749390 = 0.247715:
        // 0.396778 … 0.892209.
        let (lo, hi) = wilson(7, 10).unwrap();
        assert!(
            (lo - 0.396_778).abs() < 1e-6 && (hi - 0.892_209).abs() < 1e-6,
            "{lo} {hi}"
        );
        // 0 of 10 starts at 0 exactly and reaches z²/(n + z²) = 0.277533.
        let (lo, hi) = wilson(0, 10).unwrap();
        assert_eq!(lo, 0.0);
        assert!((hi - 3.841459 / 13.841459).abs() < 1e-6);
        // n of n mirrors it.
        let (lo, hi) = wilson(10, 10).unwrap();
        assert!((lo - (1.0 - 3.841459 / 13.841459)).abs() < 1e-6 && hi == 1.0);
        assert_eq!(wilson(0, 0), None);
    }

    #[test]
    fn median_interval_holds_the_median_and_reaches_infinity_when_often_unsolved() {
        let steps: Vec<Option<u32>> = (1..=20).map(Some).collect();
        let (lo, hi) = median_interval("m", &steps).unwrap();
        assert!(
            lo <= 10.5 && 10.5 <= hi && lo >= 1.0 && hi <= 20.0,
            "{lo} {hi}"
        );
        // 4 of 10 unsolved: resamples with half unsolved are common, so the upper bound is +∞.
        let mut steps: Vec<Option<u32>> = (1..=6).map(Some).collect();
        steps.extend([None; 4]);
        let (lo, hi) = median_interval("m", &steps).unwrap();
        assert!(lo.is_finite() && hi == f64::INFINITY);
        // Rerun, same interval: the generator is seeded by the label.
        assert_eq!(median_interval("m", &steps), Some((lo, hi)));
        assert_eq!(median_interval("m", &[]), None);
    }
}
