//! Aggregates across lockboxes as rliable computes them (Agarwal et al., "Deep reinforcement
//! learning at the edge of the statistical precipice", 2021): the interquartile mean of
//! normalised scores, the probability of improvement, and performance profiles, each with a
//! stratified bootstrap interval (trials resampled within their lockbox).
//!
//! **Normalised score** of a trial on box b: `s*_b / s`, where `s` is its steps to open and
//! `s*_b` the median steps to open of the sweep's bound (the oracle, given the truth) on b
//! under the same prior; 0 when the trial did not open the box. 1 is as fast as the bound
//! (a lucky trial may beat it), ½ twice as slow. A box on which the bound's median is not
//! finite (or that has no bound trial) has no normalisation and is left out of the IQM.

use super::bootstrap::stratified_interval;
use super::paired::{final_value, steps_value};
use crate::load::{FinishedTrial, Results};
use crate::metric::Metric;

/// A value with its 95% stratified bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The value on the data as they are.
    pub value: f64,
    /// The percentile interval over resamples; `None` without data.
    pub interval: Option<(f64, f64)>,
}

/// One policy's trials under a prior, box by box (the strata), boxes in the sweep's order.
#[derive(Clone, Debug)]
pub struct Strata<'a> {
    /// The policy.
    pub strategy: String,
    /// `(lockbox, its finished trials)`; a box without trials has an empty list.
    pub boxes: Vec<(String, Vec<&'a FinishedTrial>)>,
}

/// The strata of `strategy` under `prior`.
pub fn strata<'a>(results: &'a Results, prior: &str, strategy: &str) -> Strata<'a> {
    let boxes = results
        .lockboxes
        .iter()
        .map(|l| {
            let trials = results
                .trials
                .iter()
                .filter(|t| t.lockbox == l.name && t.prior == prior && t.strategy == strategy)
                .filter_map(|t| t.finished())
                .collect();
            (l.name.clone(), trials)
        })
        .collect();
    Strata {
        strategy: strategy.to_owned(),
        boxes,
    }
}

/// The interquartile mean: the mean of the values left when ⌊n/4⌋ are cut from each end of
/// the sorted sample (`scipy.stats.trim_mean(x, 0.25)`, which rliable's `aggregate_iqm` is).
pub fn iqm(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let cut = v.len() / 4;
    let kept = &v[cut..v.len() - cut];
    kept.iter().sum::<f64>() / kept.len() as f64
}

/// The median of steps to open (unsolved `+∞`) of the bound on each box, `None` where it is
/// not finite: each box's normalisation.
pub fn bound_medians(bound: &Strata<'_>) -> Vec<Option<f64>> {
    bound
        .boxes
        .iter()
        .map(|(_, trials)| {
            let steps: Vec<Option<u32>> = trials.iter().map(|t| t.steps_to_open).collect();
            crate::stats::median_steps(&steps)
                .map(crate::stats::MedianSteps::value)
                .filter(|m| m.is_finite())
        })
        .collect()
}

/// A trial's normalised score against its box's bound median `reference`.
pub fn normalised_score(trial: &FinishedTrial, reference: f64) -> f64 {
    match trial.steps_to_open {
        None => 0.0,
        Some(0) => 1.0,
        Some(s) => reference / f64::from(s),
    }
}

/// The IQM of normalised scores over the boxes that have a normalisation, with its
/// stratified bootstrap interval (seeded by `label`); `None` when no box has one.
pub fn iqm_of_scores(
    label: &str,
    policy: &Strata<'_>,
    reference: &[Option<f64>],
) -> Option<Estimate> {
    let scores: Vec<Vec<f64>> = policy
        .boxes
        .iter()
        .zip(reference)
        .filter_map(|((_, trials), r)| {
            let r = (*r)?;
            Some(
                trials
                    .iter()
                    .map(|t| normalised_score(t, r))
                    .collect::<Vec<f64>>(),
            )
        })
        .filter(|s: &Vec<f64>| !s.is_empty())
        .collect();
    if scores.is_empty() {
        return None;
    }
    let all: Vec<f64> = scores.iter().flatten().copied().collect();
    let sizes: Vec<usize> = scores.iter().map(Vec::len).collect();
    let interval = stratified_interval(&format!("iqm|{label}"), &sizes, |draw| {
        let pooled: Vec<f64> = draw
            .iter()
            .zip(&scores)
            .flat_map(|(idx, s)| idx.iter().map(|&i| s[i]))
            .collect();
        iqm(&pooled)
    });
    Some(Estimate {
        value: iqm(&all),
        interval,
    })
}

/// `P(X better than Y)` on one box: over every pair of a trial of X and a trial of Y, 1 when
/// X's value is lower (fewer steps), ½ when equal (`+∞` equals `+∞`): the Mann–Whitney U
/// statistic over `n·m`.
fn box_improvement(x: &[f64], y: &[f64]) -> f64 {
    let mut wins = 0.0;
    for a in x {
        for b in y {
            if a < b {
                wins += 1.0;
            } else if a == b {
                wins += 0.5;
            }
        }
    }
    wins / (x.len() * y.len()) as f64
}

/// The probability of improvement of X over Y: the mean over the boxes where both have trials
/// of [`box_improvement`] on `value` (lower is better), with rliable's interval: each policy's
/// trials resampled within each box independently of the other's. `None` without a common
/// box.
pub fn probability_of_improvement(
    label: &str,
    x: &Strata<'_>,
    y: &Strata<'_>,
    value: impl Fn(&FinishedTrial) -> Option<f64>,
) -> Option<Estimate> {
    let per_box: Vec<(Vec<f64>, Vec<f64>)> = x
        .boxes
        .iter()
        .zip(&y.boxes)
        .map(|((_, a), (_, b))| {
            let a: Vec<f64> = a.iter().filter_map(|t| value(t)).collect();
            let b: Vec<f64> = b.iter().filter_map(|t| value(t)).collect();
            (a, b)
        })
        .filter(|(a, b)| !a.is_empty() && !b.is_empty())
        .collect();
    if per_box.is_empty() {
        return None;
    }
    let k = per_box.len() as f64;
    let value = per_box
        .iter()
        .map(|(a, b)| box_improvement(a, b))
        .sum::<f64>()
        / k;
    // Strata 2i are X's trials on box i, 2i + 1 Y's.
    let sizes: Vec<usize> = per_box
        .iter()
        .flat_map(|(a, b)| [a.len(), b.len()])
        .collect();
    let interval = stratified_interval(&format!("poi|{label}"), &sizes, |draw| {
        per_box
            .iter()
            .enumerate()
            .map(|(i, (a, b))| {
                let a: Vec<f64> = draw[2 * i].iter().map(|&j| a[j]).collect();
                let b: Vec<f64> = draw[2 * i + 1].iter().map(|&j| b[j]).collect();
                box_improvement(&a, &b)
            })
            .sum::<f64>()
            / k
    });
    Some(Estimate { value, interval })
}

/// A performance profile: at each threshold x, the fraction of trials whose value is at most
/// x, each box weighing the same (the mean over boxes of each box's fraction), with a
/// stratified bootstrap band.
#[derive(Clone, Debug)]
pub struct Profile {
    /// The policy.
    pub strategy: String,
    /// The thresholds, ascending.
    pub thresholds: Vec<f64>,
    /// The fraction at each threshold.
    pub fraction: Vec<f64>,
    /// Its 95% interval at each threshold.
    pub band: Vec<(f64, f64)>,
}

/// The profile of `value` (`+∞` never reaches a threshold) over `thresholds`.
pub fn profile(
    label: &str,
    policy: &Strata<'_>,
    thresholds: &[f64],
    value: impl Fn(&FinishedTrial) -> f64,
) -> Option<Profile> {
    let per_box: Vec<Vec<f64>> = policy
        .boxes
        .iter()
        .map(|(_, t)| t.iter().map(|t| value(t)).collect::<Vec<f64>>())
        .filter(|v: &Vec<f64>| !v.is_empty())
        .collect();
    if per_box.is_empty() {
        return None;
    }
    // Each box's values sorted once, then walked along the ascending thresholds.
    let curve = |samples: &[Vec<f64>]| -> Vec<f64> {
        let mut sum = vec![0.0; thresholds.len()];
        for s in samples {
            let mut v = s.clone();
            v.sort_by(f64::total_cmp);
            let mut below = 0;
            for (k, x) in thresholds.iter().enumerate() {
                while below < v.len() && v[below] <= *x {
                    below += 1;
                }
                sum[k] += below as f64 / v.len() as f64;
            }
        }
        sum.iter().map(|s| s / samples.len() as f64).collect()
    };
    let fraction = curve(&per_box);
    // One resample of every box gives one whole curve; the band is taken threshold by
    // threshold over the curves.
    let sizes: Vec<usize> = per_box.iter().map(Vec::len).collect();
    let mut curves: Vec<Vec<f64>> = Vec::new();
    stratified_interval(&format!("profile|{label}"), &sizes, |draw| {
        let resampled: Vec<Vec<f64>> = draw
            .iter()
            .zip(&per_box)
            .map(|(idx, s)| idx.iter().map(|&i| s[i]).collect())
            .collect();
        curves.push(curve(&resampled));
        0.0
    });
    let band = (0..thresholds.len())
        .map(|k| {
            super::bootstrap::percentile_interval(curves.iter().map(|c| c[k]).collect())
                .unwrap_or((fraction[k], fraction[k]))
        })
        .collect();
    Some(Profile {
        strategy: policy.strategy.clone(),
        thresholds: thresholds.to_vec(),
        fraction,
        band,
    })
}

/// The value a steps-to-open profile and probability of improvement read.
pub fn steps(trial: &FinishedTrial) -> Option<f64> {
    Some(steps_value(trial))
}

/// The final `kl_truth`, `+∞` kept (it is never at most x); `None` without a truth.
pub fn final_kl(trial: &FinishedTrial) -> Option<f64> {
    final_value(trial, Metric::KlTruth)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(steps_to_open: Option<u32>) -> FinishedTrial {
        FinishedTrial {
            joints: 3,
            steps: 10,
            solved: steps_to_open.is_some(),
            steps_to_open,
            metrics: vec![[Some(0.5), Some(1.0), Some(0.0), Some(0.0), Some(1.0)]],
        }
    }

    fn strata_of<'a>(name: &str, boxes: &'a [Vec<FinishedTrial>]) -> Strata<'a> {
        Strata {
            strategy: name.into(),
            boxes: boxes
                .iter()
                .enumerate()
                .map(|(i, t)| (format!("box{i}"), t.iter().collect()))
                .collect(),
        }
    }

    #[test]
    fn iqm_is_scipys_trim_mean() {
        // 8 values: cut 2 from each end → mean of 3, 4, 5, 6 = 4.5.
        assert_eq!(iqm(&[8.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 100.0]), 4.5);
        // 5 values: cut 1 from each end.
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 4.0, 50.0]), 3.0);
        assert_eq!(iqm(&[7.0]), 7.0);
    }

    #[test]
    fn improvement_by_hand() {
        // Box 0: X {2, ∞}, Y {3}: 2 < 3 wins, ∞ > 3 loses → ½. Box 1: X {4}, Y {4, ∞}:
        // tie ½ and win 1 → ¾. Mean over boxes: 0.625; and Y over X is 1 − 0.625.
        let xb = [vec![trial(Some(2)), trial(None)], vec![trial(Some(4))]];
        let yb = [vec![trial(Some(3))], vec![trial(Some(4)), trial(None)]];
        let (x, y) = (strata_of("x", &xb), strata_of("y", &yb));
        let p = probability_of_improvement("t", &x, &y, steps).unwrap();
        assert_eq!(p.value, 0.625);
        let q = probability_of_improvement("t", &y, &x, steps).unwrap();
        assert_eq!(q.value, 0.375);
        let (lo, hi) = p.interval.unwrap();
        assert!((0.0..=0.625).contains(&lo) && (0.625..=1.0).contains(&hi));
    }

    #[test]
    fn normalised_iqm_and_profile_by_hand() {
        // The bound opens box 0 in 2 steps (median of 2, 2), box 1 never: box 1 has no
        // normalisation. X on box 0: 2, 4, ∞, 8 → scores 1, ½, 0, ¼; IQM cuts one each end:
        // mean of ¼, ½ = 0.375.
        let bound_boxes = [vec![trial(Some(2)), trial(Some(2))], vec![trial(None)]];
        let x_boxes = [
            vec![trial(Some(2)), trial(Some(4)), trial(None), trial(Some(8))],
            vec![trial(Some(1))],
        ];
        let reference = bound_medians(&strata_of("oracle", &bound_boxes));
        assert_eq!(reference, [Some(2.0), None]);
        let x = strata_of("x", &x_boxes);
        assert_eq!(iqm_of_scores("t", &x, &reference).unwrap().value, 0.375);
        // Profile at 1, 4: box 0 has 0/4 and 2/4 at most, box 1 1/1 and 1/1 → means ½, ¾.
        let p = profile("t", &x, &[1.0, 4.0], steps_value).unwrap();
        assert_eq!(p.fraction, [0.5, 0.75]);
        assert!(p
            .band
            .iter()
            .zip(&p.fraction)
            .all(|((lo, hi), f)| lo <= f && f <= hi));
    }
}
