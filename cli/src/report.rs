//! `lockbox report`: a results folder → SVG figures and one self-contained HTML page.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use lockbox_reports::{default_out_dir, write_report, Breakdown, MetricRows, ReportOptions};

/// Write a comparison report (SVG figures, index.html) from a sweep's results folder.
#[derive(clap::Args)]
pub struct Args {
    /// The results folder (holds steps.csv, trials.csv, manifest.json), e.g. out/reference.
    dir: PathBuf,
    /// Where to write the report [default: DIR/report]; a previous report there is replaced.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Add a section per lockbox family or per lockbox (may be given twice).
    #[arg(long, value_enum, value_name = "GROUP")]
    by: Vec<By>,
    /// The rows the metric figures plot: `t0_to_T` (the metrics after t = 0 … T actions) or
    /// `study_rows` (the published study's convention: rows 0 … T−1, the belief after r + 1
    /// actions; docs/reproducing-the-study.md). Default: `study_rows` when every belief model
    /// of the sweep has `metric_rows=study_rows` (as the `study` preset does), else `t0_to_T`.
    #[arg(long, value_enum, value_name = "ROWS")]
    metric_rows: Option<Rows>,
}

/// A `--metric-rows` value.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Rows {
    /// Rows t = 0 … T.
    #[value(name = "t0_to_T")]
    T0ToT,
    /// The study's rows 0 … T−1.
    #[value(name = "study_rows")]
    StudyRows,
}

/// A `--by` value.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum By {
    /// One section per lockbox family.
    Family,
    /// One section per lockbox.
    Lockbox,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let out = args.out.unwrap_or_else(|| default_out_dir(&args.dir));
    let rows = args.metric_rows.map(|rows| match rows {
        Rows::T0ToT => MetricRows::T0ToT,
        Rows::StudyRows => MetricRows::StudyRows,
    });
    write_with(&args.dir, &out, &args.by, rows)?;
    Ok(ExitCode::SUCCESS)
}

/// Writes the report of `dir` into `out` and prints where it went.
pub fn write(dir: &Path, out: &Path, by: &[By]) -> anyhow::Result<()> {
    write_with(dir, out, by, None)
}

/// [`write`] with the metric figures' row convention.
pub fn write_with(
    dir: &Path,
    out: &Path,
    by: &[By],
    metric_rows: Option<MetricRows>,
) -> anyhow::Result<()> {
    let mut breakdowns = Vec::new();
    for &by in by {
        let b = match by {
            By::Family => Breakdown::Family,
            By::Lockbox => Breakdown::Lockbox,
        };
        if !breakdowns.contains(&b) {
            breakdowns.push(b);
        }
    }
    let options = ReportOptions {
        breakdowns,
        metric_rows,
    };
    let summary = write_report(dir, out, &options)?;
    for warning in &summary.warnings {
        eprintln!("warning: {warning}");
    }
    eprintln!(
        "report: {} ({} figures, {} trials{})",
        summary.index_html.display(),
        summary.figures,
        summary.trials,
        if summary.failed_trials > 0 {
            format!(", {} failed trials left out", summary.failed_trials)
        } else {
            String::new()
        }
    );
    Ok(())
}
