//! Paired comparisons of two policies on common random numbers.
//!
//! A sweep gives trial k on a lockbox the same simulator randomness whatever the strategy, so
//! the trials of two policies pair up by (lockbox, prior, trial index) — and by belief model,
//! when both sides name none — and their differences carry less noise than two separate
//! samples. Pairs whose other side is missing or failed are left out.

use std::collections::HashMap;

use super::bootstrap::bootstrap_interval;
use super::significance::{mcnemar_exact, sign_test, signed_rank, SignedRank};
use crate::aggregate::Scope;
use crate::load::{FinishedTrial, Results, Trial};
use crate::metric::Metric;
use crate::stats::{mean_band, MeanBand};

/// One side of a comparison: a strategy, and a belief model in a table that compares models.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Arm<'a> {
    /// The strategy (as the report names it).
    pub strategy: &'a str,
    /// The belief model; `None`: the trials' own, paired model by model.
    pub model: Option<&'a str>,
}

impl<'a> Arm<'a> {
    /// A strategy in a folder without a model axis, or paired model by model.
    pub fn strategy(strategy: &'a str) -> Arm<'a> {
        Arm {
            strategy,
            model: None,
        }
    }

    fn holds(&self, trial: &Trial) -> bool {
        trial.strategy == self.strategy && self.model.is_none_or(|m| trial.model == m)
    }

    /// The arm in words: `maxce`, or `maxce (model study)`.
    pub fn label(&self) -> String {
        match self.model {
            Some(m) => format!("{} (model {m})", self.strategy),
            None => self.strategy.to_owned(),
        }
    }
}

/// Two finished trials on the same lockbox, prior and index.
#[derive(Clone, Copy, Debug)]
pub struct Pair<'a> {
    /// The lockbox (the stratum of a stratified bootstrap).
    pub lockbox: &'a str,
    /// The first arm's trial.
    pub a: &'a FinishedTrial,
    /// The second arm's trial.
    pub b: &'a FinishedTrial,
}

/// The pairs of `a` and `b` under `prior` in `scope`, in the order of `a`'s trials.
pub fn pairs<'a>(
    results: &'a Results,
    scope: &Scope,
    prior: &str,
    a: Arm<'_>,
    b: Arm<'_>,
) -> Vec<Pair<'a>> {
    let paired_by_model = a.model.is_none() && b.model.is_none();
    let key = |t: &'a Trial| {
        let model = if paired_by_model {
            t.model.as_str()
        } else {
            ""
        };
        (t.lockbox.as_str(), model, t.index)
    };
    let in_scope = |t: &&'a Trial| scope.contains(t) && t.prior == prior;
    let others: HashMap<_, &FinishedTrial> = results
        .trials
        .iter()
        .filter(in_scope)
        .filter(|t| b.holds(t))
        .filter_map(|t| t.finished().map(|f| (key(t), f)))
        .collect();
    results
        .trials
        .iter()
        .filter(in_scope)
        .filter(|t| a.holds(t))
        .filter_map(|t| {
            let other = others.get(&key(t))?;
            Some(Pair {
                lockbox: &t.lockbox,
                a: t.finished()?,
                b: other,
            })
        })
        .collect()
}

/// Steps to open as a number, `+∞` for a trial that did not open the box.
pub fn steps_value(t: &FinishedTrial) -> f64 {
    t.steps_to_open.map_or(f64::INFINITY, f64::from)
}

/// `a − b` on the extended reals, with `∞ − ∞ = 0`: two trials that both did not open the box
/// took equally long.
pub fn steps_difference(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        a - b
    }
}

/// The median of extended reals; with an even count the mean of the two middle values, 0 when
/// they are `−∞` and `+∞`. `NaN` for none.
pub fn median_extended(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        return v[n / 2];
    }
    let (lo, hi) = (v[n / 2 - 1], v[n / 2]);
    if lo == hi {
        lo
    } else if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
        0.0
    } else {
        (lo + hi) / 2.0
    }
}

/// The final value of `metric` (at the trial's last step), if the trial has it.
pub fn final_value(t: &FinishedTrial, metric: Metric) -> Option<f64> {
    t.metrics.last().and_then(|m| m[metric.index()])
}

/// Success of two policies on the same pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuccessDifference {
    /// Pairs where the first opened the box.
    pub a_solved: usize,
    /// Pairs where the second did.
    pub b_solved: usize,
    /// Pairs where only the first did (McNemar's discordant pairs).
    pub a_only: usize,
    /// Pairs where only the second did.
    pub b_only: usize,
    /// Success rate of the first minus the second, over the pairs.
    pub difference: f64,
    /// Its 95% paired bootstrap interval.
    pub interval: Option<(f64, f64)>,
    /// McNemar's exact test of no difference.
    pub p: f64,
}

/// Steps to open of two policies on the same pairs (unsolved as `+∞`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepsDifference {
    /// The median of the paired differences `a − b` (`±∞` when more than half of the pairs
    /// have only one side open the box).
    pub median_difference: f64,
    /// Its 95% paired bootstrap interval.
    pub interval: Option<(f64, f64)>,
    /// Pairs where the first needed fewer steps.
    pub a_fewer: usize,
    /// Pairs where the second did.
    pub b_fewer: usize,
    /// The sign test of no difference (tied pairs dropped).
    pub p: f64,
}

/// One final metric of two policies on the same pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricDifference {
    /// The metric (its value at each trial's last step).
    pub metric: Metric,
    /// Pairs left out because a side has no value or an infinite one (`kl_truth = ∞`).
    pub left_out: usize,
    /// The mean of the paired differences `a − b`, with its Student-t 95% interval.
    pub difference: MeanBand,
    /// The Wilcoxon signed-rank test; `None` when every difference is 0.
    pub test: Option<SignedRank>,
    /// Its p-value, 1 without a test.
    pub p: f64,
}

/// Every paired comparison of two arms under one prior.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The prior.
    pub prior: String,
    /// Pairs found.
    pub pairs: usize,
    /// Success rates.
    pub success: SuccessDifference,
    /// Steps to open.
    pub steps: StepsDifference,
    /// The final metrics asked for.
    pub metrics: Vec<MetricDifference>,
}

/// Success on `pairs`; the bootstrap is seeded by `label`.
pub fn success_difference(label: &str, pairs: &[Pair<'_>]) -> SuccessDifference {
    let a_solved = pairs.iter().filter(|p| p.a.solved).count();
    let b_solved = pairs.iter().filter(|p| p.b.solved).count();
    let a_only = pairs.iter().filter(|p| p.a.solved && !p.b.solved).count();
    let b_only = pairs.iter().filter(|p| p.b.solved && !p.a.solved).count();
    let d: Vec<f64> = pairs
        .iter()
        .map(|p| f64::from(u8::from(p.a.solved)) - f64::from(u8::from(p.b.solved)))
        .collect();
    let mean = |idx: &[usize]| idx.iter().map(|&i| d[i]).sum::<f64>() / idx.len() as f64;
    SuccessDifference {
        a_solved,
        b_solved,
        a_only,
        b_only,
        difference: if d.is_empty() {
            f64::NAN
        } else {
            mean(&(0..d.len()).collect::<Vec<_>>())
        },
        interval: bootstrap_interval(&format!("success difference|{label}"), d.len(), mean),
        p: mcnemar_exact(a_only, b_only),
    }
}

/// Steps to open on `pairs`; the bootstrap is seeded by `label`.
pub fn steps_difference_of(label: &str, pairs: &[Pair<'_>]) -> StepsDifference {
    let d: Vec<f64> = pairs
        .iter()
        .map(|p| steps_difference(steps_value(p.a), steps_value(p.b)))
        .collect();
    let a_fewer = d.iter().filter(|x| **x < 0.0).count();
    let b_fewer = d.iter().filter(|x| **x > 0.0).count();
    let interval = bootstrap_interval(&format!("steps difference|{label}"), d.len(), |idx| {
        median_extended(&idx.iter().map(|&i| d[i]).collect::<Vec<_>>())
    });
    StepsDifference {
        median_difference: median_extended(&d),
        interval,
        a_fewer,
        b_fewer,
        p: sign_test(a_fewer, b_fewer),
    }
}

/// A final metric on `pairs`.
pub fn metric_difference(metric: Metric, pairs: &[Pair<'_>]) -> MetricDifference {
    let d: Vec<f64> = pairs
        .iter()
        .filter_map(|p| Some(final_value(p.a, metric)? - final_value(p.b, metric)?))
        .filter(|x| x.is_finite())
        .collect();
    let test = signed_rank(&d);
    MetricDifference {
        metric,
        left_out: pairs.len() - d.len(),
        difference: mean_band(d.iter().copied()),
        p: test.map_or(1.0, |t| t.p),
        test,
    }
}

/// The paired comparison of `a` and `b` under `prior` in `scope`, for the final `metrics`.
pub fn compare(
    results: &Results,
    scope: &Scope,
    prior: &str,
    a: Arm<'_>,
    b: Arm<'_>,
    metrics: &[Metric],
) -> Comparison {
    let pairs = pairs(results, scope, prior, a, b);
    let label = format!("{}|{prior}|{}|{}", scope.label(), a.label(), b.label());
    Comparison {
        prior: prior.to_owned(),
        pairs: pairs.len(),
        success: success_difference(&label, &pairs),
        steps: steps_difference_of(&label, &pairs),
        metrics: metrics
            .iter()
            .map(|&m| metric_difference(m, &pairs))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(steps_to_open: Option<u32>, kl: f64) -> FinishedTrial {
        FinishedTrial {
            joints: 3,
            steps: 10,
            solved: steps_to_open.is_some(),
            steps_to_open,
            metrics: vec![[Some(kl), Some(1.0), Some(0.0), Some(0.0), Some(1.0)]],
        }
    }

    #[test]
    fn differences_on_the_extended_reals() {
        let inf = f64::INFINITY;
        assert_eq!(steps_difference(inf, inf), 0.0);
        assert_eq!(steps_difference(inf, 4.0), inf);
        assert_eq!(steps_difference(3.0, inf), -inf);
        assert_eq!(median_extended(&[-inf, 2.0, inf]), 2.0);
        assert_eq!(median_extended(&[-inf, inf]), 0.0);
        assert_eq!(median_extended(&[1.0, inf]), inf);
        assert_eq!(median_extended(&[1.0, 4.0, 0.0, 9.0]), 2.5);
    }

    #[test]
    fn a_comparison_by_hand() {
        // Six pairs: (a, b) steps (3, 5), (4, ∞), (∞, ∞), (6, 6), (∞, 2), (2, 9).
        let a = [Some(3), Some(4), None, Some(6), None, Some(2)].map(|s| trial(s, 1.0));
        let b = [Some(5), None, None, Some(6), Some(2), Some(9)].map(|s| trial(s, 1.5));
        let pairs: Vec<Pair> = a
            .iter()
            .zip(&b)
            .map(|(a, b)| Pair {
                lockbox: "box",
                a,
                b,
            })
            .collect();
        // Success: a 4/6, b 4/6; discordant (4, ∞) and (∞, 2): one each → McNemar p = 1.
        let s = success_difference("t", &pairs);
        assert_eq!((s.a_solved, s.b_solved, s.a_only, s.b_only), (4, 4, 1, 1));
        assert_eq!((s.difference, s.p), (0.0, 1.0));
        // Steps: d = −2, −∞, 0, 0, +∞, −7 → sorted −∞, −7, −2, 0, 0, ∞: median (−2 + 0)/2 = −1;
        // a fewer in 3 pairs, b in 1: sign test 2·P(X ≤ 1 | n = 4) = 2·5/16.
        let st = steps_difference_of("t", &pairs);
        assert_eq!((st.median_difference, st.a_fewer, st.b_fewer), (-1.0, 3, 1));
        assert!((st.p - 10.0 / 16.0).abs() < 1e-15);
        let (lo, hi) = st.interval.unwrap();
        assert!(lo <= -1.0 && -1.0 <= hi);
        // KL: every difference −0.5: mean −0.5 with no spread; all six negative → W+ = 0,
        // exact p = 2/64.
        let m = metric_difference(Metric::KlTruth, &pairs);
        assert_eq!((m.left_out, m.difference.mean), (0, -0.5));
        assert!((m.p - 2.0 / 64.0).abs() < 1e-15);
        // correct: all equal → no test, p = 1.
        let m = metric_difference(Metric::Correct, &pairs);
        assert_eq!((m.test, m.p), (None, 1.0));
    }
}
