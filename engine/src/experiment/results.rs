//! The tidy results rows of `docs/results-format.md`: `steps.csv` and `trials.csv`.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so the same trial always
//! gives the same bytes.

use std::io::Write;

use super::trial::{TrialRecord, TrialSeeds};
use crate::strategy::Role;

/// Column names of `steps.csv`.
pub const STEPS_HEADER: &[&str] = &[
    "lockbox",
    "family",
    "prior",
    "strategy",
    "trial",
    "seed",
    "step",
    "joint",
    "observed",
    "kl_truth",
    "correct",
    "not_opened",
    "entropy",
    "classified",
];

/// Column names of `trials.csv`.
pub const TRIALS_HEADER: &[&str] = &[
    "lockbox",
    "family",
    "prior",
    "strategy",
    "role",
    "trial",
    "seed",
    "sim_seed",
    "joints",
    "steps",
    "solved",
    "steps_to_open",
    "final_kl_truth",
    "final_correct",
    "final_not_opened",
    "final_entropy",
    "final_classified",
    "error",
];

/// Column names of `decisions.csv` (one row per trial × step × candidate joint).
pub const DECISIONS_HEADER: &[&str] = &[
    "lockbox", "prior", "strategy", "trial", "step", "joint", "score", "chosen",
];

/// Where a trial sits in a sweep: the labels every row of it carries.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TrialKey {
    /// Layout name.
    pub lockbox: String,
    /// Layout family.
    pub family: String,
    /// Prior name.
    pub prior: String,
    /// Strategy name.
    pub strategy: String,
    /// Whether it is a strategy or a bound.
    pub role: Role,
    /// Trial index.
    pub trial: usize,
}

fn opt<T: ToString>(value: Option<T>) -> String {
    value.map(|v| v.to_string()).unwrap_or_default()
}

fn bit(value: Option<bool>) -> String {
    opt(value.map(|b| b as u8))
}

/// Writes the `steps.csv` rows of one trial (no header).
pub fn write_steps<W: Write>(
    out: &mut csv::Writer<W>,
    key: &TrialKey,
    seeds: TrialSeeds,
    record: &TrialRecord,
) -> csv::Result<()> {
    for row in &record.rows {
        let m = row.metrics;
        out.write_record([
            key.lockbox.as_str(),
            &key.family,
            &key.prior,
            &key.strategy,
            &key.trial.to_string(),
            &seeds.strategy.to_string(),
            &row.step.to_string(),
            &opt(row.joint),
            &bit(row.observed),
            &opt(m.kl_truth),
            &opt(m.correct),
            &m.not_opened.to_string(),
            &m.entropy.to_string(),
            &opt(m.classified),
        ])?;
    }
    Ok(())
}

/// Writes the `trials.csv` row of one trial (no header); `error` for a trial that failed.
pub fn write_trial<W: Write>(
    out: &mut csv::Writer<W>,
    key: &TrialKey,
    seeds: TrialSeeds,
    joints: usize,
    steps: usize,
    outcome: Result<&TrialRecord, &str>,
) -> csv::Result<()> {
    let mut fields = vec![
        key.lockbox.clone(),
        key.family.clone(),
        key.prior.clone(),
        key.strategy.clone(),
        key.role.name().to_string(),
        key.trial.to_string(),
        seeds.strategy.to_string(),
        seeds.sim.to_string(),
        joints.to_string(),
        steps.to_string(),
    ];
    match outcome {
        Ok(record) => {
            let last = record
                .rows
                .last()
                .expect("a trial has a row for t = 0")
                .metrics;
            fields.extend([
                record.solved.to_string(),
                opt(record.steps_to_open),
                opt(last.kl_truth),
                opt(last.correct),
                last.not_opened.to_string(),
                last.entropy.to_string(),
                opt(last.classified),
                String::new(),
            ]);
        }
        Err(message) => {
            fields.extend(std::iter::repeat_n(String::new(), 7));
            fields.push(message.to_string());
        }
    }
    out.write_record(&fields)
}

/// Writes the `decisions.csv` rows of one trial (no header): every scored candidate per step.
pub fn write_decisions<W: Write>(
    out: &mut csv::Writer<W>,
    key: &TrialKey,
    record: &TrialRecord,
) -> csv::Result<()> {
    for (t, scores) in record.decisions.iter().enumerate() {
        let chosen = record.rows[t + 1].joint;
        for (j, score) in scores.iter().enumerate() {
            out.write_record([
                key.lockbox.as_str(),
                &key.prior,
                &key.strategy,
                &key.trial.to_string(),
                &t.to_string(),
                &j.to_string(),
                &score.to_string(),
                &(chosen == Some(j)).to_string(),
            ])?;
        }
    }
    Ok(())
}
