//! A trial's rows of the results files of `docs/results-format.md` (`steps.csv`, `trials.csv`,
//! `decisions.csv`).
//!
//! The rows, and so the columns of each file, are defined once, in the `lockbox-results` crate
//! ([`schema`]), which the report reads them with; here a trial's record becomes those rows.
//! Numbers are written with Rust's shortest round-trip formatting, so the same trial always
//! gives the same bytes.

use std::fmt::Write as _;
use std::io::Write;

pub use lockbox_results as schema;
use schema::{BeliefRow, DecisionRow, Row, TrialRow};

use super::trial::{StepRow, TrialRecord, TrialSeeds};
use crate::belief::hypothesis::Hypothesis;
use crate::belief::Belief;
use crate::strategy::{Components, Role};

/// Column names of `steps.csv`: the fields of [`schema::StepRow`].
pub(crate) const STEPS_HEADER: &[&str] = schema::StepRow::COLUMNS;

/// Column names of `trials.csv`: the fields of [`schema::TrialRow`].
pub(crate) const TRIALS_HEADER: &[&str] = TrialRow::COLUMNS;

/// Column names of `decisions.csv` (one row per trial × step × candidate joint): the fields
/// of [`schema::DecisionRow`].
pub(crate) const DECISIONS_HEADER: &[&str] = DecisionRow::COLUMNS;

/// Column names of `beliefs.csv` (one row per trial × step × joint × hypothesis): the fields
/// of [`schema::BeliefRow`].
pub(crate) const BELIEFS_HEADER: &[&str] = BeliefRow::COLUMNS;

/// Where a trial sits in a sweep: the labels every row of it carries.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TrialKey {
    /// Layout name.
    pub lockbox: String,
    /// Layout family.
    pub family: String,
    /// Prior name.
    pub prior: String,
    /// Belief-model label, when the sweep has a model axis (the `model` column).
    pub model: Option<String>,
    /// Strategy name.
    pub strategy: String,
    /// Whether it is a strategy or a bound.
    pub role: Role,
    /// Trial index.
    pub trial: usize,
}

/// The `steps.csv` rows of one trial, `t = 0 … T`.
pub fn step_rows<'a>(
    key: &'a TrialKey,
    seeds: TrialSeeds,
    record: &'a TrialRecord,
) -> impl Iterator<Item = schema::StepRow> + 'a {
    record.rows.iter().map(move |row| step_row(key, seeds, row))
}

/// The `steps.csv` row of one step: what a live CSV appends as the step completes.
pub fn step_row(key: &TrialKey, seeds: TrialSeeds, row: &StepRow) -> schema::StepRow {
    let m = row.metrics;
    let action = row.action.as_ref();
    schema::StepRow {
        lockbox: key.lockbox.clone(),
        family: key.family.clone(),
        prior: key.prior.clone(),
        model: key.model.clone(),
        strategy: key.strategy.clone(),
        trial: key.trial,
        seed: seeds.strategy,
        step: row.step,
        joint: row.joint,
        observed: row.observed,
        kl_truth: m.kl_truth,
        correct: m.correct,
        not_opened: m.not_opened,
        entropy: m.entropy,
        classified: m.classified,
        config_before: action.map(|a| a.config_before.to_bits(row.map.len())),
        moved: action.map(|a| a.moved),
        position: action.and_then(|a| a.position),
        truly_locked: action.and_then(|a| a.truly_locked),
        map: Some(map_label(&row.map)),
    }
}

/// The `components` column of `decisions.csv`: `name=value` pairs joined by `;`, the values
/// written as every float is (shortest round trip, `Inf`).
pub(crate) fn components_label(parts: &[(String, f64)]) -> String {
    let pairs: Vec<String> = parts
        .iter()
        .map(|(n, v)| format!("{n}={}", schema::codec::float_text(*v)))
        .collect();
    pairs.join(";")
}

/// The `map` column: each joint's hypothesis, joint 0 first, joined by `;` — `-` for no
/// locker, the locker's index, or a parent set's indices joined by `+` (`-;0;1;1+2`).
pub(crate) fn map_label(map: &[Hypothesis]) -> String {
    // Written into one string: this runs for every row of every sweep.
    let mut label = String::with_capacity(3 * map.len());
    for (j, h) in map.iter().enumerate() {
        if j > 0 {
            label.push(';');
        }
        if h.parents().is_empty() {
            label.push('-');
        }
        for (i, k) in h.parents().iter().enumerate() {
            if i > 0 {
                label.push('+');
            }
            let _ = write!(label, "{k}");
        }
    }
    label
}

/// The `trials.csv` row of one trial; `Err` with the message for a trial that failed.
pub(crate) fn trial_row(
    key: &TrialKey,
    seeds: TrialSeeds,
    joints: usize,
    steps: usize,
    outcome: Result<&TrialRecord, &str>,
) -> TrialRow {
    let mut row = TrialRow {
        lockbox: key.lockbox.clone(),
        family: key.family.clone(),
        prior: key.prior.clone(),
        model: key.model.clone(),
        strategy: key.strategy.clone(),
        role: key.role,
        trial: key.trial,
        seed: seeds.strategy,
        sim_seed: seeds.sim,
        joints,
        steps,
        solved: None,
        steps_to_open: None,
        final_kl_truth: None,
        final_correct: None,
        final_not_opened: None,
        final_entropy: None,
        final_classified: None,
        error: None,
    };
    match outcome {
        Ok(record) => {
            let last = record
                .rows
                .last()
                .expect("a trial has a row for t = 0")
                .metrics;
            row.solved = Some(record.solved);
            row.steps_to_open = record.steps_to_open;
            row.final_kl_truth = last.kl_truth;
            row.final_correct = last.correct;
            row.final_not_opened = Some(last.not_opened);
            row.final_entropy = Some(last.entropy);
            row.final_classified = last.classified;
        }
        Err(message) => row.error = Some(message.to_string()),
    }
    row
}

/// The `decisions.csv` rows of one trial: every scored candidate per step.
pub fn decision_rows<'a>(
    key: &'a TrialKey,
    record: &'a TrialRecord,
) -> impl Iterator<Item = DecisionRow> + 'a {
    record
        .decisions
        .iter()
        .enumerate()
        .flat_map(move |(t, scores)| {
            let parts = record.components.get(t).map_or(&[][..], Vec::as_slice);
            decision_rows_at(key, t, scores, parts, record.rows[t + 1].joint)
        })
}

/// The `decisions.csv` rows of the decision at step `t`: every candidate's score (and its
/// named parts, `components`), the joint `chosen` marked. What a live trace appends.
pub fn decision_rows_at<'a>(
    key: &'a TrialKey,
    t: usize,
    scores: &'a [f64],
    components: &'a [Components],
    chosen: Option<usize>,
) -> impl Iterator<Item = DecisionRow> + 'a {
    scores
        .iter()
        .enumerate()
        .map(move |(j, &score)| DecisionRow {
            lockbox: key.lockbox.clone(),
            prior: key.prior.clone(),
            model: key.model.clone(),
            strategy: key.strategy.clone(),
            trial: key.trial,
            step: t,
            joint: j,
            score,
            chosen: chosen == Some(j),
            components: components
                .get(j)
                .filter(|p| !p.is_empty())
                .map(|p| components_label(p)),
        })
}

// The writers below write rows only: a header too if `out` writes headers (csv's default)
// and has not written one yet, never for a writer built with `has_headers(false)`, as the
// sweep's are (the store writes each file's header itself).

/// Writes the `steps.csv` rows of one trial.
pub fn write_steps<W: Write>(
    out: &mut csv::Writer<W>,
    key: &TrialKey,
    seeds: TrialSeeds,
    record: &TrialRecord,
) -> csv::Result<()> {
    step_rows(key, seeds, record).try_for_each(|row| out.serialize(row))
}

/// Writes the `trials.csv` row of one trial; `error` for a trial that failed.
pub fn write_trial<W: Write>(
    out: &mut csv::Writer<W>,
    key: &TrialKey,
    seeds: TrialSeeds,
    joints: usize,
    steps: usize,
    outcome: Result<&TrialRecord, &str>,
) -> csv::Result<()> {
    out.serialize(trial_row(key, seeds, joints, steps, outcome))
}

/// Writes the `decisions.csv` rows of one trial: every scored candidate per step.
pub fn write_decisions<W: Write>(
    out: &mut csv::Writer<W>,
    key: &TrialKey,
    record: &TrialRecord,
) -> csv::Result<()> {
    decision_rows(key, record).try_for_each(|row| out.serialize(row))
}

/// Every joint's posterior at every step of one trial, kept for `beliefs.csv`
/// (`--trace-belief`): fill it by handing [`BeliefTrace::watch`] to
/// [`super::spec::run`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BeliefTrace {
    /// The hypotheses' labels ([`hypothesis_label`]), in the space's order.
    labels: Vec<String>,
    /// Per step `t = 0 … T`, per joint, the posterior over the hypotheses.
    steps: Vec<Vec<Vec<f64>>>,
}

impl BeliefTrace {
    /// Keeps the belief after step `t` (steps come in order, from 0).
    pub fn watch(&mut self, t: usize, belief: &Belief) {
        if self.labels.is_empty() {
            self.labels = belief
                .space()
                .hypotheses()
                .iter()
                .map(hypothesis_label)
                .collect();
        }
        debug_assert_eq!(t, self.steps.len());
        self.steps.push(
            (0..belief.n_joints())
                .map(|j| belief.posterior(j).to_vec())
                .collect(),
        );
    }

    /// Whether no step was kept.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }
}

/// A hypothesis as `beliefs.csv` writes it: `none`, `j2` (joint 2 decides), `j1+j3`.
pub fn hypothesis_label(h: &Hypothesis) -> String {
    match h.parents() {
        [] => "none".to_string(),
        parents => parents
            .iter()
            .map(|k| format!("j{k}"))
            .collect::<Vec<_>>()
            .join("+"),
    }
}

/// The `beliefs.csv` rows of one trial: step, then joint, then hypothesis in the space's order.
pub(crate) fn belief_rows<'a>(
    key: &'a TrialKey,
    trace: &'a BeliefTrace,
) -> impl Iterator<Item = BeliefRow> + 'a {
    trace
        .steps
        .iter()
        .enumerate()
        .flat_map(move |(t, joints)| posterior_rows(key, t, &trace.labels, joints))
}

/// The `beliefs.csv` rows of the belief after step `t`: what a live trace appends.
pub fn belief_rows_at(key: &TrialKey, t: usize, belief: &Belief) -> Vec<BeliefRow> {
    let mut one = BeliefTrace::default();
    one.watch(0, belief);
    posterior_rows(key, t, &one.labels, &one.steps[0]).collect()
}

fn posterior_rows<'a>(
    key: &'a TrialKey,
    t: usize,
    labels: &'a [String],
    joints: &'a [Vec<f64>],
) -> impl Iterator<Item = BeliefRow> + 'a {
    joints.iter().enumerate().flat_map(move |(j, posterior)| {
        posterior
            .iter()
            .zip(labels)
            .map(move |(&probability, label)| BeliefRow {
                lockbox: key.lockbox.clone(),
                prior: key.prior.clone(),
                model: key.model.clone(),
                strategy: key.strategy.clone(),
                trial: key.trial,
                step: t,
                joint: j,
                hypothesis: label.clone(),
                probability,
            })
    })
}

/// Writes the `beliefs.csv` rows of one trial.
pub fn write_beliefs<W: Write>(
    out: &mut csv::Writer<W>,
    key: &TrialKey,
    trace: &BeliefTrace,
) -> csv::Result<()> {
    belief_rows(key, trace).try_for_each(|row| out.serialize(row))
}

/// Rows of a results file as CSV text with its header (from the rows' fields), written by
/// `write` — one of [`write_steps`], [`write_decisions`], [`write_beliefs`], [`write_trial`]:
/// what `lockbox run --csv` and `lockbox replay --csv` write of one trial.
pub fn csv_text(
    write: impl FnOnce(&mut csv::Writer<Vec<u8>>) -> csv::Result<()>,
) -> csv::Result<Vec<u8>> {
    let mut out = csv::Writer::from_writer(Vec::new());
    write(&mut out)?;
    out.into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_column_reads_none_lockers_and_parent_sets() {
        let map = [
            Hypothesis::INDEPENDENT,
            Hypothesis::single(0),
            Hypothesis::single(12),
            Hypothesis::set(&[1, 2]),
            Hypothesis::set(&[0, 3, 140]),
        ];
        assert_eq!(map_label(&map), "-;0;12;1+2;0+3+140");
        assert_eq!(map_label(&[]), "");
    }

    #[test]
    fn score_components_are_spelled_as_every_float() {
        let parts = [
            ("free".to_owned(), 0.5),
            ("kl".to_owned(), f64::INFINITY),
            ("travel".to_owned(), -2.0),
        ];
        assert_eq!(components_label(&parts), "free=0.5;kl=Inf;travel=-2");
    }
}
