//! The results schema end to end: a real sweep written by the engine, read back by the report's
//! reader and by the shared row structs of `lockbox-results`.

mod common;

use std::collections::HashMap;
use std::path::Path;

use lockbox::experiment::{run_sweep, RunOptions, Sweep};
use lockbox_reports::load::{read_results, Role};
use lockbox_reports::metric::Metric;
use lockbox_results::{DecisionRow, Row, StepRow, TrialRow};

/// Every row of `dir/<T::FILE>`, the header checked against the struct's columns.
fn rows<T: Row>(dir: &Path) -> Vec<T> {
    let mut reader = csv::Reader::from_path(dir.join(T::FILE)).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, T::columns(false), "{}", T::FILE);
    reader.deserialize().collect::<Result<_, _>>().unwrap()
}

#[test]
fn a_traced_sweep_reads_back_through_the_shared_rows() {
    let sweep = Sweep::load(&common::repo().join("scripts/quick.toml")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("quick");
    let options = RunOptions {
        out_dir: dir.clone(),
        threads: 2,
        shard: None,
        trace: true,
        trace_belief: false,
    };
    let summary = run_sweep(&sweep, &options, &|_| {}).unwrap();
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);

    let n_trials =
        sweep.lockboxes.len() * sweep.priors.len() * sweep.strategies.len() * sweep.trials;
    assert_eq!(summary.total, n_trials);

    // The report's reader: every trial, finished, with every step 0 … T.
    let results = read_results(&dir).unwrap();
    assert!(results.warnings.is_empty(), "{:?}", results.warnings);
    assert_eq!(results.trials.len(), n_trials);
    assert_eq!(results.bounds, ["oracle"]);
    for trial in &results.trials {
        let finished = trial.finished().expect("no trial of quick.toml fails");
        assert_eq!(finished.steps as usize, sweep.steps);
        assert_eq!(finished.metrics.len(), sweep.steps + 1);
        // The simulated robots know their truth: no metric is empty.
        assert!(finished.metrics.iter().flatten().all(Option::is_some));
        let expected = if trial.strategy == "oracle" {
            Role::Bound
        } else {
            Role::Strategy
        };
        assert_eq!(trial.role, expected, "{}", trial.describe());
    }

    // The same files through the shared rows.
    let trials: Vec<TrialRow> = rows(&dir);
    let steps: Vec<StepRow> = rows(&dir);
    let decisions: Vec<DecisionRow> = rows(&dir);
    assert_eq!(trials.len(), n_trials);
    assert_eq!(steps.len(), n_trials * (sweep.steps + 1));
    let oracle: Vec<&TrialRow> = trials.iter().filter(|t| t.strategy == "oracle").collect();
    assert_eq!(
        oracle.len(),
        sweep.lockboxes.len() * sweep.priors.len() * sweep.trials
    );
    assert!(oracle
        .iter()
        .all(|t| t.role == lockbox_results::Role::Bound));
    assert!(trials
        .iter()
        .filter(|t| t.strategy != "oracle")
        .all(|t| t.role == lockbox_results::Role::Strategy));

    // Every step row of a trial is there, in order, and its last one is the trial's final row.
    type Key = (String, String, String, usize);
    let key = |l: &str, p: &str, s: &str, t: usize| (l.to_owned(), p.to_owned(), s.to_owned(), t);
    let mut by_trial: HashMap<Key, Vec<&StepRow>> = HashMap::new();
    for s in &steps {
        by_trial
            .entry(key(&s.lockbox, &s.prior, &s.strategy, s.trial))
            .or_default()
            .push(s);
    }
    assert_eq!(by_trial.len(), n_trials);
    for t in &trials {
        let rows = &by_trial[&key(&t.lockbox, &t.prior, &t.strategy, t.trial)];
        let numbers: Vec<usize> = rows.iter().map(|r| r.step).collect();
        assert_eq!(numbers, (0..=sweep.steps).collect::<Vec<_>>());
        assert!(rows
            .iter()
            .all(|r| r.seed == t.seed && r.family == t.family));
        assert_eq!((rows[0].joint, rows[0].observed), (None, None));
        assert!(rows[1..]
            .iter()
            .all(|r| r.joint.is_some_and(|j| j < t.joints)));
        let last = rows.last().unwrap();
        assert_eq!(t.final_kl_truth, last.kl_truth);
        assert_eq!(t.final_correct, last.correct);
        assert_eq!(t.final_not_opened, Some(last.not_opened));
        assert_eq!(t.final_entropy, Some(last.entropy));
        assert_eq!(t.final_classified, last.classified);
        assert_eq!(t.error, None);
        match t.steps_to_open {
            Some(s) => {
                assert_eq!(t.solved, Some(true));
                assert!(s <= sweep.steps);
            }
            None => assert_eq!(t.solved, Some(false)),
        }
        // The report read the same numbers.
        let read = results
            .trials
            .iter()
            .find(|r| {
                (&r.lockbox, &r.prior, &r.strategy, r.index as usize)
                    == (&t.lockbox, &t.prior, &t.strategy, t.trial)
            })
            .unwrap();
        let finished = read.finished().unwrap();
        assert_eq!(finished.steps_to_open.map(|s| s as usize), t.steps_to_open);
        let kl = finished.metrics.last().unwrap()[Metric::KlTruth.index()];
        assert_eq!(kl, last.kl_truth);
    }

    // Decisions: per scored action, one candidate per joint and exactly one chosen, the joint
    // that steps.csv shows acted on.
    assert!(!decisions.is_empty());
    let mut by_action: HashMap<(Key, usize), Vec<&DecisionRow>> = HashMap::new();
    for d in &decisions {
        by_action
            .entry((key(&d.lockbox, &d.prior, &d.strategy, d.trial), d.step))
            .or_default()
            .push(d);
    }
    for ((trial, step), candidates) in &by_action {
        let chosen: Vec<usize> = candidates
            .iter()
            .filter(|d| d.chosen)
            .map(|d| d.joint)
            .collect();
        let acted = by_trial[trial][step + 1].joint;
        assert_eq!(chosen.len(), 1, "{trial:?} step {step}");
        assert_eq!(Some(chosen[0]), acted, "{trial:?} step {step}");
        let joints: Vec<usize> = candidates.iter().map(|d| d.joint).collect();
        assert_eq!(joints, (0..candidates.len()).collect::<Vec<_>>());
    }
    // A belief strategy scores joints.
    assert!(decisions.iter().any(|d| d.strategy == "maxce"));
}
