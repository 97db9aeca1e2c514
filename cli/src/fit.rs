//! `lockbox fit DATA… --lockbox L --candidates FILE`: which candidate models (strategy × prior)
//! explain recorded behaviour, by maximum likelihood (docs/fitting.md); `--simulate`, which
//! writes synthetic recorded data from a known model (the example data set is made this way);
//! and `--recover FILE`, the model- and parameter-recovery study on synthetic subjects.

mod groups;
mod outputs;
mod study;
mod summary;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::bail;
use lockbox::fit::group::Evidence;
use lockbox::fit::{candidates_file, fit_all, to_csv};
use lockbox::layout::Layout;

use crate::script_options::ScriptOptions;

/// Fit candidate models (strategy × prior, β, ε) to recorded behaviour.
#[derive(clap::Args)]
pub struct Args {
    /// Recorded data: CSV files in the format of docs/recorded-format.md, or robot recordings
    /// (`.jsonl`, one trial each, the file's stem as subject).
    data: Vec<PathBuf>,
    /// The layout the data were recorded on (not needed with --recover).
    #[arg(long)]
    lockbox: Option<PathBuf>,
    /// The candidates TOML (docs/fitting.md).
    #[arg(long)]
    candidates: Option<PathBuf>,
    /// The folder to write fits.csv, choices.csv, subjects.csv and manifest.json to; a path
    /// ending in `.csv` writes only the fits CSV there (default: print the fits CSV).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run the recovery study of this TOML file (scripts/recovery.toml) instead, writing
    /// recovery.csv, confusion.csv and manifest.json to the --out folder.
    #[arg(long, conflicts_with_all = ["simulate", "candidates", "per_subject"])]
    recover: Option<PathBuf>,
    /// Fit each subject on its own too, besides the pooled fit, and compare the candidates and
    /// their families over the subjects (groups.csv).
    #[arg(long)]
    per_subject: bool,
    /// The log evidence the group comparison reads from each subject's fit: `bic` (−BIC/2) or
    /// `aic` (−AIC/2).
    #[arg(long, default_value = "bic", value_parser = ["bic", "aic"], requires = "per_subject")]
    evidence: String,
    /// Instead of fitting, write synthetic data from this candidate (`strategy/prior`, or
    /// `random`) to --out.
    #[arg(long)]
    simulate: Option<String>,
    /// β of --simulate.
    #[arg(long, default_value_t = 4.0)]
    beta: f64,
    /// ε of --simulate.
    #[arg(long, default_value_t = 0.1)]
    epsilon: f64,
    /// Subjects of --simulate.
    #[arg(long, default_value_t = 10)]
    subjects: usize,
    /// Trials per subject of --simulate.
    #[arg(long, default_value_t = 1)]
    trials: usize,
    /// Actions per trial of --simulate.
    #[arg(long, default_value_t = 30)]
    steps: usize,
    /// Seed of --simulate.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The limits of the candidates' strategy and prior scripts.
    #[command(flatten)]
    script: ScriptOptions,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    outputs::check(&args)?;
    if let Some(file) = &args.recover {
        return study::recover_to(&args, file);
    }
    let Some(layout_path) = &args.lockbox else {
        bail!("give the layout the data were recorded on with --lockbox FILE");
    };
    let layout = Layout::load(layout_path)?;
    if let Some(spec) = &args.simulate {
        return study::simulate_to(&args, &layout, spec);
    }
    let Some(candidates_path) = &args.candidates else {
        bail!("give the candidate models with --candidates FILE (docs/fitting.md)");
    };
    if args.data.is_empty() {
        bail!("give one or more data files (docs/recorded-format.md)");
    }
    let candidates = candidates_file::load(candidates_path, &args.script.host())?;
    let mut data = crate::recorded_data::load(&args.data, &layout)?;
    for subject in data.drop_empty_subjects() {
        errln!("note: subject {subject} has no actions: it is reported here and not fitted");
    }
    if data.n_choices() == 0 {
        bail!("{}: no recorded actions to fit", data.source);
    }
    // Checked whether or not they are compared: a mistake in the file is one either way.
    let partitions = groups::partitions(&candidates, candidates_path)?;
    let started = Instant::now();
    let fitted = fit_all(&candidates, &layout, &data, args.per_subject)?;
    let seconds = started.elapsed().as_secs_f64();
    let rows = &fitted.rows;
    let groups = if args.per_subject {
        let evidence = Evidence::named(&args.evidence).expect("clap checks the name");
        groups::compare(rows, &candidates, &partitions, evidence)
    } else {
        Vec::new()
    };
    match &args.out {
        Some(path) if path.extension().is_some_and(|e| e == "csv") => {
            outputs::write_path(path, &to_csv(rows))?;
        }
        Some(dir) => outputs::write_dir(
            &args,
            dir,
            (&candidates, candidates_path),
            (&layout, layout_path),
            &data,
            (&fitted, &groups),
            seconds,
        )?,
        None => out!("{}", to_csv(rows)),
    }
    errln!(
        "{} candidates, {} subjects, {} choices, fitted in {:.2} s",
        candidates.len(),
        data.subjects().len(),
        data.n_choices(),
        seconds
    );
    summary::print(rows);
    groups::print_summary(&groups);
    Ok(ExitCode::SUCCESS)
}
