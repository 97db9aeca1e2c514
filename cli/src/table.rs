//! What `run` and `replay` print and write of one trial: its table of steps, and the CSV files
//! opened before the trial (so that a bad path is said first).

use std::fs::File;
use std::io::Write;
use std::path::Path;

use anyhow::Context;
use lockbox::experiment::{StepRow, TrialRecord};

/// Writes what `text` gives to `file`, opened at `path`, if there is one.
pub fn write_to(
    file: Option<File>,
    path: Option<&Path>,
    text: impl FnOnce() -> csv::Result<Vec<u8>>,
) -> anyhow::Result<()> {
    if let (Some(mut file), Some(path)) = (file, path) {
        let bytes = text().context("cannot write the rows")?;
        file.write_all(&bytes)
            .and_then(|()| file.flush())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// The trial's rows as a table, one line per step (with each decision's scores if `scores`),
/// and whether it solved the box: what `replay` prints (`run` prints the same lines as the
/// steps come, `live`).
pub fn print_table(record: &TrialRecord, names: &[String], scores: bool) {
    print_header();
    for row in &record.rows {
        let decided = row
            .step
            .checked_sub(1)
            .and_then(|t| record.decisions.get(t))
            .filter(|_| scores);
        print_row(row, names, decided.map_or(&[][..], Vec::as_slice));
    }
    print_summary(record);
}

/// The table's column names.
pub fn print_header() {
    outln!(
        "{:>4}  {:<12} {:<9} {:>9} {:>8} {:>10} {:>8} {:>10}",
        "step",
        "joint",
        "observed",
        "kl_truth",
        "correct",
        "not_opened",
        "entropy",
        "classified"
    );
}

/// One step's line, then the `scores` of the decision that led to it, if any, the chosen
/// joint marked `*`.
pub fn print_row(row: &StepRow, names: &[String], scores: &[f64]) {
    let joint = row
        .joint
        .map(|j| format!("{j} {}", names[j]))
        .unwrap_or_else(|| "-".into());
    let observed = match (row.joint, row.observed) {
        (None, _) => "-",
        (Some(_), Some(true)) => "locked",
        (Some(_), Some(false)) => "free",
        (Some(_), None) => "failed",
    };
    let m = row.metrics;
    outln!(
        "{:>4}  {:<12} {:<9} {:>9} {:>8} {:>10} {:>8.4} {:>10}",
        row.step,
        joint,
        observed,
        shown(m.kl_truth, 4),
        shown(m.correct, 4),
        m.not_opened,
        m.entropy,
        shown(m.classified, 3)
    );
    if !scores.is_empty() {
        let cells: Vec<String> = scores
            .iter()
            .enumerate()
            .map(|(j, score)| {
                let mark = if row.joint == Some(j) { "*" } else { "" };
                format!("{j}{mark}: {score:.6}")
            })
            .collect();
        outln!("      scores  {}", cells.join("  "));
    }
}

/// Whether the trial solved the box, when, and its final `kl_truth`.
pub fn print_summary(record: &TrialRecord) {
    let last = record.rows.last().expect("row for t = 0").metrics;
    let opened = record
        .steps_to_open
        .map(|t| format!("opened at step {t}"))
        .unwrap_or_else(|| "not opened".into());
    outln!(
        "solved: {}, {opened}, final kl_truth {}",
        record.solved,
        shown(last.kl_truth, 4)
    );
}

/// Creates the file an option names, if it names one.
pub fn create(path: Option<&Path>, option: &str) -> anyhow::Result<Option<File>> {
    path.map(|path| {
        File::create(path).with_context(|| format!("{option}: cannot create {}", path.display()))
    })
    .transpose()
}

/// A truth metric with `digits` decimals, or `-` when the truth is unknown.
fn shown(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"))
}
