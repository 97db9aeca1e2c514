//! The study's row convention for the metric figures (docs/reproducing-the-study.md).
//!
//! The results hold rows `t = 0 … T`, the metrics after `t` actions. The study plots rows
//! `r = 0 … T−1` instead: its belief metrics (`kl_truth`, `correct`, `entropy`, `classified`)
//! in row `r` are those after `r + 1` actions, and its `not_opened` in row `r` is the one before
//! action `r + 1`. There is no row for the prior. Steps to open are not rows and do not change.

use crate::load::{Manifest, Outcome, Trial};
use crate::metric::Metric;
use crate::MetricRows;

/// The rows a sweep's belief models ask for: the study's when the manifest lists models and
/// every one of them has `metric_rows=study_rows` among its switches (`model_switches`).
pub(crate) fn asked_by_models(manifest: &Manifest) -> MetricRows {
    let models = &manifest.sweep.model_switches;
    let study = |switches: &Vec<String>| switches.iter().any(|s| s == "metric_rows=study_rows");
    if !models.is_empty() && models.iter().all(study) {
        MetricRows::StudyRows
    } else {
        MetricRows::T0ToT
    }
}

/// Re-indexes every finished trial's metrics to the study's rows.
pub(crate) fn to_study_rows(trials: &mut [Trial]) {
    for trial in trials {
        if let Outcome::Finished(f) = &mut trial.outcome {
            if f.metrics.len() < 2 {
                continue;
            }
            let rows = (0..f.metrics.len() - 1)
                .map(|r| {
                    let mut row = f.metrics[r + 1];
                    row[Metric::NotOpened.index()] = f.metrics[r][Metric::NotOpened.index()];
                    row
                })
                .collect();
            f.metrics = rows;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::{FinishedTrial, Role};

    #[test]
    fn belief_metrics_move_up_a_row_and_not_opened_stays() {
        let row = |t: f64| {
            [
                Some(10.0 + t),
                Some(20.0 + t),
                Some(30.0 + t),
                Some(40.0 + t),
                Some(50.0 + t),
            ]
        };
        let metrics: Vec<_> = (0..4).map(|t| row(t as f64)).collect();
        let trial = Trial {
            lockbox: "b".into(),
            family: "f".into(),
            prior: "p".into(),
            model: String::new(),
            strategy: "s".into(),
            role: Role::Strategy,
            index: 0,
            seed: 0,
            line: 2,
            outcome: Outcome::Finished(FinishedTrial {
                joints: 2,
                steps: 3,
                solved: false,
                steps_to_open: None,
                metrics,
            }),
        };
        let mut trials = vec![trial];
        to_study_rows(&mut trials);
        let f = trials[0].finished().unwrap();
        assert_eq!(f.metrics.len(), 3);
        let n = Metric::NotOpened.index();
        for (r, m) in f.metrics.iter().enumerate() {
            for metric in Metric::ALL {
                let i = metric.index();
                let expected = if i == n {
                    row(r as f64)[i]
                } else {
                    row(r as f64 + 1.0)[i]
                };
                assert_eq!(m[i], expected, "{metric:?} row {r}");
            }
        }
    }
}
