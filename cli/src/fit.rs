//! `lockbox fit DATA… --lockbox L --candidates FILE`: which candidate models (strategy × prior)
//! explain recorded behaviour, by maximum likelihood (docs/fitting.md); and `--simulate`, which
//! writes synthetic recorded data from a known model (the example data set is made this way).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use lockbox::fit::simulate::simulate;
use lockbox::fit::{candidates_file, fit_data, to_csv, Candidate};
use lockbox::layout::Layout;
use lockbox::recorded::{RecordedData, RecordedTrial};
use lockbox::recording::Recording;

/// Fit candidate models (strategy × prior, β, ε) to recorded behaviour.
#[derive(clap::Args)]
pub struct Args {
    /// Recorded data: CSV files in the format of docs/recorded-format.md, or robot recordings
    /// (`.jsonl`, one trial each, the file's stem as subject).
    data: Vec<PathBuf>,
    /// The layout the data were recorded on.
    #[arg(long)]
    lockbox: PathBuf,
    /// The candidates TOML (docs/fitting.md).
    #[arg(long)]
    candidates: Option<PathBuf>,
    /// Where to write the tidy CSV of fits (default: print it).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Fit each subject on its own too, besides the pooled fit.
    #[arg(long)]
    per_subject: bool,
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
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let layout = Layout::load(&args.lockbox)?;
    if let Some(spec) = &args.simulate {
        return simulate_to(&args, &layout, spec);
    }
    let Some(candidates_path) = &args.candidates else {
        bail!("give the candidate models with --candidates FILE (docs/fitting.md)");
    };
    if args.data.is_empty() {
        bail!("give one or more data files (docs/recorded-format.md)");
    }
    let candidates = candidates_file::load(candidates_path)?;
    let data = load_data(&args.data, &layout)?;
    let started = Instant::now();
    let rows = fit_data(&candidates, &layout, &data, args.per_subject)?;
    let csv = to_csv(&rows);
    match &args.out {
        Some(path) => std::fs::write(path, &csv)
            .with_context(|| format!("cannot write {}", path.display()))?,
        None => print!("{csv}"),
    }
    let mut pooled: Vec<_> = rows.iter().filter(|r| r.scope == "pooled").collect();
    pooled.sort_by_key(|r| r.rank);
    eprintln!(
        "{} candidates, {} subjects, {} choices, fitted in {:.2} s",
        candidates.len(),
        data.subjects().len(),
        data.n_choices(),
        started.elapsed().as_secs_f64()
    );
    eprintln!(
        "rank  candidate                 logL      AIC   w_AIC  beta (se)         epsilon (se)"
    );
    for r in pooled {
        let f = &r.fit;
        let pm = |x: Option<f64>, se: Option<f64>| match (x, se) {
            (Some(x), Some(se)) => format!("{x:.3} ({se:.3})"),
            (Some(x), None) => format!("{x:.3} (—)"),
            _ => "—".to_string(),
        };
        eprintln!(
            "{:>4}  {:<22} {:>8.2} {:>8.2}  {:.3}  {:<17} {}{}",
            r.rank,
            r.candidate.name,
            f.log_likelihood,
            f.aic(),
            r.akaike_weight,
            pm(f.beta, f.se_beta),
            pm(f.epsilon, f.se_epsilon),
            if f.degenerate.is_some() {
                "  degenerate"
            } else {
                ""
            }
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Every data file read and checked against `layout`, their trials in order.
fn load_data(paths: &[PathBuf], layout: &Layout) -> anyhow::Result<RecordedData> {
    let mut trials = Vec::new();
    for path in paths {
        if path.extension().is_some_and(|e| e == "jsonl") {
            let recording = Recording::load(path)?;
            let subject = stem(path);
            trials.push(RecordedTrial::from_recording(&recording, &subject, "1"));
        } else {
            trials.extend(RecordedData::load(path, layout)?.trials);
        }
    }
    Ok(RecordedData {
        source: paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        trials,
    })
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "recording".into())
}

fn simulate_to(args: &Args, layout: &Layout, spec: &str) -> anyhow::Result<ExitCode> {
    let (strategy, prior) = spec.split_once('/').unwrap_or((spec, "uniform"));
    let candidate = Candidate::new(strategy, prior, 1)?;
    let data = simulate(
        &candidate,
        layout,
        args.beta,
        args.epsilon,
        args.subjects,
        args.trials,
        args.steps,
        args.seed,
    )?;
    let comment = format!(
        "SYNTHETIC data, not observations: simulated by `lockbox fit --simulate {spec} --beta {} \
         --epsilon {} --subjects {} --trials {} --steps {} --seed {}` on layout {}",
        args.beta,
        args.epsilon,
        args.subjects,
        args.trials,
        args.steps,
        args.seed,
        layout.name()
    );
    let csv = data.to_csv(layout, Some(&comment));
    match &args.out {
        Some(path) => std::fs::write(path, &csv)
            .with_context(|| format!("cannot write {}", path.display()))?,
        None => print!("{csv}"),
    }
    Ok(ExitCode::SUCCESS)
}
