//! Which cells of a summary table are marked: the best of its column within its prior, and
//! every row that a paired test cannot tell from it.
//!
//! The best is found as the page displays the values (rounded), so two cells that read the
//! same are marked alike. Each other ranked row is then compared with it on common random
//! numbers — McNemar's exact test for success, the sign test for steps to open (unsolved as
//! `+∞`), the Wilcoxon signed-rank test for a final metric — and the p-values of one column
//! within one prior (one family) are corrected by Holm. A row whose corrected p is at least
//! [`ALPHA`] is tied with the best. The best alone, distinguishable from every other row, is
//! [`Mark::Best`]; otherwise the best and every row tied with it are [`Mark::Tied`].

use super::paired::{metric_difference, pairs, steps_difference, steps_value, Arm, Pair};
use super::significance::{holm, mcnemar_exact, sign_test};
use crate::aggregate::{best, Better, Scope, SummaryRow};
use crate::load::Results;
use crate::metric::Metric;
use crate::palette::Palette;
use crate::stats::{MeanBand, MedianSteps};

/// The family-wise error rate of the tests behind the marks.
pub const ALPHA: f64 = 0.05;

/// How a cell is marked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mark {
    /// Neither best nor tied with it (or not ranked).
    #[default]
    Plain,
    /// The best, and distinguishable from every other ranked row.
    Best,
    /// The best or a row tied with it, when the best is not distinguishable from all others.
    Tied,
}

impl Mark {
    /// The word `summary.csv` writes: `best`, `tied` or `none`.
    pub fn word(self) -> &'static str {
        match self {
            Mark::Plain => "none",
            Mark::Best => "best",
            Mark::Tied => "tied",
        }
    }
}

/// The marks of one row, a field per ranked column.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Marks {
    /// Success rate (higher is better).
    pub success: Mark,
    /// Median steps to open (lower).
    pub median: Mark,
    /// Final kl_truth (lower).
    pub kl: Mark,
    /// Final correct (higher).
    pub correct: Mark,
    /// Final classified (higher).
    pub classified: Mark,
}

/// A ranked column of the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Column {
    /// Success rate.
    Success,
    /// Median steps to open.
    Median,
    /// A final metric's mean.
    Final(Metric),
}

/// The decimals the page shows of a mean; ranking uses the displayed value.
pub const MEAN_DECIMALS: i32 = 2;

/// `v` rounded to `decimals`.
pub fn round(v: f64, decimals: i32) -> f64 {
    let f = 10f64.powi(decimals);
    (v * f).round() / f
}

/// The value a mean column is ranked by: the displayed mean, `+∞` when any trial was `∞`.
fn mean_rank(band: &MeanBand) -> Option<f64> {
    if band.excluded > 0 {
        Some(f64::INFINITY)
    } else {
        band.has_mean().then(|| round(band.mean, MEAN_DECIMALS))
    }
}

impl Column {
    fn better(self) -> Better {
        match self {
            Column::Median | Column::Final(Metric::KlTruth) => Better::Lower,
            _ => Better::Higher,
        }
    }

    /// The value as displayed, the one ranked.
    fn shown(self, r: &SummaryRow) -> Option<f64> {
        match self {
            Column::Success => r.success_rate().map(|s| round(s, 2)),
            Column::Median => r.median_steps.map(MedianSteps::value),
            Column::Final(Metric::KlTruth) => mean_rank(&r.final_kl),
            Column::Final(Metric::Correct) => mean_rank(&r.final_correct),
            Column::Final(_) => mean_rank(&r.final_classified),
        }
    }

    fn slot(self, marks: &mut Marks) -> &mut Mark {
        match self {
            Column::Success => &mut marks.success,
            Column::Median => &mut marks.median,
            Column::Final(Metric::KlTruth) => &mut marks.kl,
            Column::Final(Metric::Correct) => &mut marks.correct,
            Column::Final(_) => &mut marks.classified,
        }
    }

    /// The p-value of the paired test of no difference between two rows in this column.
    fn p_value(self, results: &Results, scope: &Scope, a: &SummaryRow, b: &SummaryRow) -> f64 {
        fn arm(r: &SummaryRow) -> Arm<'_> {
            Arm {
                strategy: &r.strategy,
                model: r.model.as_deref(),
            }
        }
        let found = pairs(results, scope, &a.prior, arm(a), arm(b));
        // The tests alone: the differences' bootstrap intervals are not needed for a mark.
        let count = |f: &dyn Fn(&Pair<'_>) -> bool| found.iter().filter(|p| f(p)).count();
        match self {
            Column::Success => mcnemar_exact(
                count(&|p| p.a.solved && !p.b.solved),
                count(&|p| p.b.solved && !p.a.solved),
            ),
            Column::Median => {
                let d = |p: &Pair<'_>| steps_difference(steps_value(p.a), steps_value(p.b));
                sign_test(count(&|p| d(p) < 0.0), count(&|p| d(p) > 0.0))
            }
            Column::Final(m) => metric_difference(m, &found).p,
        }
    }
}

/// The columns in table order.
pub const COLUMNS: [Column; 5] = [
    Column::Success,
    Column::Median,
    Column::Final(Metric::KlTruth),
    Column::Final(Metric::Correct),
    Column::Final(Metric::Classified),
];

/// Marks every row of a summary table (rows of `scope`, grouped by prior). Bounds are not
/// ranked on success and steps to open when a strategy is there to rank.
pub fn mark(results: &Results, scope: &Scope, rows: &mut [SummaryRow], palette: &Palette) {
    let mut priors: Vec<String> = Vec::new();
    for r in rows.iter() {
        if !priors.contains(&r.prior) {
            priors.push(r.prior.clone());
        }
    }
    for prior in &priors {
        let group: Vec<usize> = (0..rows.len())
            .filter(|&i| &rows[i].prior == prior)
            .collect();
        let has_rivals = group
            .iter()
            .any(|&i| !palette.style(&rows[i].strategy).bound);
        for column in COLUMNS {
            let ranked = |i: usize| {
                let steps_column = matches!(column, Column::Success | Column::Median);
                !(steps_column && has_rivals && palette.style(&rows[i].strategy).bound)
            };
            let values: Vec<Option<f64>> = group
                .iter()
                .map(|&i| {
                    if ranked(i) {
                        column.shown(&rows[i])
                    } else {
                        None
                    }
                })
                .collect();
            let bests = best(&values, column.better());
            let Some(first) = bests.iter().position(|b| *b) else {
                continue;
            };
            let reference = group[first];
            // The rivals: ranked rows with a finite value that are not best themselves.
            let rivals: Vec<usize> = (0..group.len())
                .filter(|&k| !bests[k] && values[k].is_some_and(f64::is_finite))
                .collect();
            let p: Vec<f64> = rivals
                .iter()
                .map(|&k| column.p_value(results, scope, &rows[reference], &rows[group[k]]))
                .collect();
            let adjusted = holm(&p);
            let tied: Vec<usize> = rivals
                .iter()
                .zip(&adjusted)
                .filter(|(_, p)| **p >= ALPHA)
                .map(|(k, _)| *k)
                .collect();
            let alone = bests.iter().filter(|b| **b).count() == 1 && tied.is_empty();
            for (k, &i) in group.iter().enumerate() {
                if bests[k] || tied.contains(&k) {
                    *column.slot(&mut rows[i].marks) = if alone { Mark::Best } else { Mark::Tied };
                }
            }
        }
    }
}
