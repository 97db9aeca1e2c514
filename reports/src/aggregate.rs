//! From trials to what figures and tables show: mean curves, success rates, medians, bests.
//!
//! Pure functions of [`Results`]; the formulas themselves live in [`crate::stats`].

use crate::compare::interval::{median_interval, wilson};
use crate::compare::marks::Marks;
use crate::load::{FinishedTrial, Results, Trial};
use crate::metric::Metric;
use crate::stats::{mean_band, median_steps, MeanBand, MedianSteps};

/// Which trials a figure or table covers.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Scope {
    /// Every lockbox of the sweep, pooled.
    All,
    /// The lockboxes of one family, pooled.
    Family(String),
    /// One lockbox.
    Lockbox(String),
}

impl Scope {
    /// Whether a trial belongs to this scope.
    pub fn contains(&self, trial: &Trial) -> bool {
        match self {
            Scope::All => true,
            Scope::Family(f) => &trial.family == f,
            Scope::Lockbox(l) => &trial.lockbox == l,
        }
    }

    /// The scope in words, for titles.
    pub fn label(&self) -> String {
        match self {
            Scope::All => "all lockboxes".into(),
            Scope::Family(f) => format!("family {f}"),
            Scope::Lockbox(l) => format!("lockbox {l}"),
        }
    }
}

/// The finished trials of one (scope, prior, strategy).
fn finished<'a>(
    results: &'a Results,
    scope: &'a Scope,
    prior: &'a str,
    strategy: &'a str,
) -> impl Iterator<Item = &'a FinishedTrial> + 'a {
    results
        .trials
        .iter()
        .filter(move |t| scope.contains(t) && t.prior == prior && t.strategy == strategy)
        .filter_map(Trial::finished)
}

/// Strategies with at least one trial in the scope and prior, in colour order.
pub fn strategies_in(results: &Results, scope: &Scope, prior: &str) -> Vec<String> {
    results
        .strategies
        .iter()
        .filter(|s| {
            results
                .trials
                .iter()
                .any(|t| scope.contains(t) && t.prior == prior && &t.strategy == *s)
        })
        .cloned()
        .collect()
}

/// Priors with at least one trial in the scope, in sweep order.
pub fn priors_in(results: &Results, scope: &Scope) -> Vec<String> {
    results
        .priors
        .iter()
        .filter(|p| {
            results
                .trials
                .iter()
                .any(|t| scope.contains(t) && &t.prior == *p)
        })
        .cloned()
        .collect()
}

/// The largest T among the scope's finished trials (the x extent of its figures).
pub fn max_steps(results: &Results, scope: &Scope) -> u32 {
    results
        .trials
        .iter()
        .filter(|t| scope.contains(t))
        .filter_map(Trial::finished)
        .map(|f| f.steps)
        .max()
        .unwrap_or(0)
}

/// One strategy's mean of one metric at every step, over its finished trials.
#[derive(Clone, Debug)]
pub struct Curve {
    /// The strategy.
    pub strategy: String,
    /// How many finished trials the curve averages.
    pub trials: usize,
    /// The mean and band at step `t`, at index `t`; `n` drops where shorter trials have ended.
    pub points: Vec<MeanBand>,
    /// Trials left out because the metric is empty for them (a truth metric of a trial whose
    /// truth is unknown).
    pub no_truth: usize,
}

impl Curve {
    /// Values left out of the means because they were not finite (`kl_truth = inf`).
    pub fn excluded(&self) -> usize {
        self.points.iter().map(|p| p.excluded).sum()
    }
}

/// The mean curve of `metric` for each strategy with finished trials in (scope, prior).
pub fn curves(results: &Results, scope: &Scope, prior: &str, metric: Metric) -> Vec<Curve> {
    strategies_in(results, scope, prior)
        .into_iter()
        .filter_map(|strategy| {
            let trials: Vec<&FinishedTrial> = finished(results, scope, prior, &strategy).collect();
            let last = trials.iter().map(|t| t.steps).max()?;
            let points = (0..=last as usize)
                .map(|step| {
                    mean_band(
                        trials
                            .iter()
                            .filter_map(|t| t.metrics.get(step))
                            .filter_map(|m| m[metric.index()]),
                    )
                })
                .collect();
            let no_truth = trials
                .iter()
                .filter(|t| t.metrics.iter().all(|m| m[metric.index()].is_none()))
                .count();
            let trials = trials.len();
            Some(Curve {
                strategy,
                trials,
                points,
                no_truth,
            })
        })
        .collect()
}

/// Every curve of a scope: each metric under each prior, with what the figures need around it.
#[derive(Clone, Debug)]
pub struct CurveSet {
    /// The scope the curves cover.
    pub scope: Scope,
    /// Priors with trials in the scope, in sweep order.
    pub priors: Vec<String>,
    /// Strategies with trials in the scope under any prior, in colour order.
    pub strategies: Vec<String>,
    /// The largest T in the scope.
    pub max_steps: u32,
    /// Whether the joint counts are fractions of each box's N ([`Results::per_joint`]).
    pub per_joint: bool,
    curves: Vec<(Metric, String, Vec<Curve>)>,
}

impl CurveSet {
    /// The curves of one metric under one prior (empty if the prior has none).
    pub fn get(&self, metric: Metric, prior: &str) -> &[Curve] {
        self.curves
            .iter()
            .find(|(m, p, _)| *m == metric && p == prior)
            .map_or(&[], |(_, _, c)| c.as_slice())
    }

    /// All curves of one metric, under every prior (to share an axis range between priors).
    pub fn all_of(&self, metric: Metric) -> impl Iterator<Item = &Curve> + '_ {
        self.curves
            .iter()
            .filter(move |(m, _, _)| *m == metric)
            .flat_map(|(_, _, c)| c)
    }
}

/// Computes every curve of a scope.
pub fn curve_set(results: &Results, scope: &Scope) -> CurveSet {
    let priors = priors_in(results, scope);
    let strategies = results
        .strategies
        .iter()
        .filter(|s| {
            priors
                .iter()
                .any(|p| strategies_in(results, scope, p).contains(s))
        })
        .cloned()
        .collect();
    let curves = priors
        .iter()
        .flat_map(|prior| {
            Metric::ALL.map(|metric| (metric, prior.clone(), curves(results, scope, prior, metric)))
        })
        .collect();
    CurveSet {
        scope: scope.clone(),
        priors,
        strategies,
        max_steps: max_steps(results, scope),
        per_joint: results.per_joint,
        curves,
    }
}

/// One line of the summary table: a strategy under a prior.
#[derive(Clone, Debug)]
pub struct SummaryRow {
    /// The prior.
    pub prior: String,
    /// The belief model, in a table comparing the models of a model axis.
    pub model: Option<String>,
    /// The strategy.
    pub strategy: String,
    /// Trials that ran.
    pub finished: usize,
    /// Trials that stopped with an error (not counted anywhere else).
    pub failed: usize,
    /// Finished trials that opened the box.
    pub solved: usize,
    /// Each finished trial's steps to open, `None` when it did not open the box.
    pub steps_to_open: Vec<Option<u32>>,
    /// The median of `steps_to_open` with unsolved trials as `+∞`; `None` with no trials.
    pub median_steps: Option<MedianSteps>,
    /// The 95% Wilson interval of the success rate; `None` when no trial finished.
    pub success_interval: Option<(f64, f64)>,
    /// The 95% bootstrap interval of the median (bounds `+∞` for "not opened").
    pub median_interval: Option<(f64, f64)>,
    /// Finished trials without the truth metrics (run against a robot whose truth is
    /// unknown), left out of the three means below.
    pub no_truth: usize,
    /// Mean `kl_truth` at each trial's last step.
    pub final_kl: MeanBand,
    /// Mean `correct` at each trial's last step.
    pub final_correct: MeanBand,
    /// Mean `classified` at each trial's last step.
    pub final_classified: MeanBand,
    /// Which cells are marked best, or tied with the best ([`crate::compare::marks`]); all
    /// unmarked as [`summary`] makes the rows.
    pub marks: Marks,
}

impl SummaryRow {
    /// Solved over finished trials; `None` when no trial finished.
    pub fn success_rate(&self) -> Option<f64> {
        (self.finished > 0).then(|| self.solved as f64 / self.finished as f64)
    }
}

/// The summary rows of a scope: for each prior, each strategy with trials, in order.
pub fn summary(results: &Results, scope: &Scope) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    for prior in priors_in(results, scope) {
        for strategy in strategies_in(results, scope, &prior) {
            let trials: Vec<&FinishedTrial> = finished(results, scope, &prior, &strategy).collect();
            let failed = results
                .trials
                .iter()
                .filter(|t| {
                    scope.contains(t)
                        && t.prior == prior
                        && t.strategy == strategy
                        && t.finished().is_none()
                })
                .count();
            let steps_to_open: Vec<Option<u32>> = trials.iter().map(|t| t.steps_to_open).collect();
            let last = |metric: Metric| {
                mean_band(
                    trials
                        .iter()
                        .filter_map(|t| t.metrics.last())
                        .filter_map(|m| m[metric.index()]),
                )
            };
            let no_truth = trials
                .iter()
                .filter(|t| {
                    t.metrics.last().is_none_or(|m| {
                        Metric::ALL
                            .iter()
                            .any(|metric| metric.needs_truth() && m[metric.index()].is_none())
                    })
                })
                .count();
            let solved = trials.iter().filter(|t| t.solved).count();
            // Seeded by what it estimates, so that a rerun draws the same resamples.
            let label = format!("median|{}|{prior}|{strategy}", scope.label());
            rows.push(SummaryRow {
                finished: trials.len(),
                failed,
                solved,
                median_steps: median_steps(&steps_to_open),
                success_interval: wilson(solved, trials.len()),
                median_interval: median_interval(&label, &steps_to_open),
                steps_to_open,
                no_truth,
                final_kl: last(Metric::KlTruth),
                final_correct: last(Metric::Correct),
                final_classified: last(Metric::Classified),
                marks: Marks::default(),
                prior: prior.clone(),
                model: None,
                strategy,
            });
        }
    }
    rows
}

/// Which direction of a column is better.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Better {
    /// The highest value is best.
    Higher,
    /// The lowest value is best.
    Lower,
}

/// Marks the best of `values` (all ties); `None` and non-finite values are never best.
///
/// Callers pass values as displayed (rounded), so that two cells that read the same are
/// marked alike.
pub fn best(values: &[Option<f64>], better: Better) -> Vec<bool> {
    let finite = values.iter().flatten().copied().filter(|v| v.is_finite());
    let target = match better {
        Better::Higher => finite.fold(f64::NEG_INFINITY, f64::max),
        Better::Lower => finite.fold(f64::INFINITY, f64::min),
    };
    values
        .iter()
        .map(|v| v.is_some_and(|v| v.is_finite() && v == target))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_marks_all_ties_and_skips_missing() {
        let v = [Some(0.5), None, Some(0.9), Some(0.9), Some(f64::INFINITY)];
        assert_eq!(best(&v, Better::Higher), [false, false, true, true, false]);
        assert_eq!(best(&v, Better::Lower), [true, false, false, false, false]);
        assert_eq!(
            best(&[None, Some(f64::INFINITY)], Better::Lower),
            [false, false]
        );
    }
}
