//! `lockbox replay`: recorded trials recomputed.
//!
//! - `lockbox replay RECORDING`: the belief and every metric of a trial on a robot, recomputed
//!   from its recording — identical to what the live run printed and wrote.
//! - `lockbox replay DATA… --lockbox L --out DIR`: recorded behaviour (CSV of
//!   docs/recorded-format.md, or robot recordings) replayed through a belief, each subject's
//!   trials written as a results folder that `lockbox report DIR` reads (docs/fit-report.md).

mod folder;
mod recording;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::bail;

use crate::script_options::ScriptOptions;
use crate::trial_options::BeliefOptions;

/// Recompute recorded trials: one robot recording, printed; or recorded data into a results
/// folder (--out).
#[derive(clap::Args)]
pub struct Args {
    /// A robot recording (JSON lines, written by a trial on a robot); with --out, any number of
    /// recorded-data CSV files (docs/recorded-format.md) and robot recordings (`.jsonl`, one
    /// trial each, the file's stem as subject).
    #[arg(required = true)]
    data: Vec<PathBuf>,
    /// The layout whose truth measures the truth metrics (default for a recording: the one the
    /// trial was checked against, if any; required with --out).
    #[arg(long)]
    lockbox: Option<PathBuf>,
    /// Also write the steps as tidy CSV (the columns of steps.csv; one recording only).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Write the replayed data as a results folder here (steps.csv, trials.csv, manifest.json),
    /// each subject as a strategy `subject:<id>`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// With --out: the belief the data are replayed through (a recording alone replays with
    /// its own).
    #[command(flatten)]
    belief: BeliefOptions,
    #[command(flatten)]
    script: ScriptOptions,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    check_outputs(&args)?;
    if let Some(out) = &args.out {
        return folder::replay_to_folder(&args, out);
    }
    let given = args.belief.given();
    if !given.is_empty() {
        bail!(
            "{} only apply with --out DIR (a recording alone replays with its own settings)",
            given.join(", ")
        );
    }
    let [recording_path] = args.data.as_slice() else {
        bail!(
            "give one recording to print, or write several data files to a results folder \
             with --out DIR"
        );
    };
    recording::replay_one(&args, recording_path)
}

/// Refuses outputs that are inputs (a recording, a data file, the layout, a prior script) or
/// each other, however they are spelled.
fn check_outputs(args: &Args) -> anyhow::Result<()> {
    let prior = crate::guard::existing_files([args.belief.prior_file()]);
    let inputs: Vec<&Path> = args
        .data
        .iter()
        .chain(&args.lockbox)
        .chain(&prior)
        .map(PathBuf::as_path)
        .collect();
    let written: Vec<PathBuf> = args
        .out
        .iter()
        .flat_map(|dir| ["steps.csv", "trials.csv", "manifest.json"].map(|f| dir.join(f)))
        .collect();
    let outputs: Vec<(&str, &Path)> = args
        .csv
        .iter()
        .map(|c| ("--csv", c.as_path()))
        .chain(written.iter().map(|w| ("--out", w.as_path())))
        .collect();
    crate::guard::check_outputs(&outputs, &inputs)
}
