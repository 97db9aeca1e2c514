//! Joint counts as fractions of the box's joints (`--per-joint`).
//!
//! `correct`, `not_opened` and `classified` count joints, 0 … N. Averaged over boxes of 4 and 6
//! joints, a count mixes the two scales: 2 of 4 and 2 of 6 joints make a mean of 2, where half
//! and a third make a mean of 5/12. Divided by each trial's N before any mean, every trial
//! counts on the same 0 … 1 scale, so the curves, tables and paper figures average sensibly.

use crate::load::{Outcome, Results};
use crate::metric::Metric;

/// Divides every finished trial's joint-count metrics by its N, at every step, and marks the
/// results so that the figures label their axes as fractions. Doing it twice does nothing more.
pub fn to_fractions(results: &mut Results) {
    if results.per_joint {
        return;
    }
    for trial in &mut results.trials {
        if let Outcome::Finished(f) = &mut trial.outcome {
            let n = f64::from(f.joints.max(1));
            for row in &mut f.metrics {
                for metric in Metric::ALL.into_iter().filter(|m| m.counts_joints()) {
                    if let Some(value) = &mut row[metric.index()] {
                        *value /= n;
                    }
                }
            }
        }
    }
    results.per_joint = true;
}
