//! `lockbox report`: a results folder → SVG figures and one self-contained HTML page.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use lockbox_reports::{default_out_dir, write_report, Breakdown, ReportOptions};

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
    write(&args.dir, &out, &args.by)?;
    Ok(ExitCode::SUCCESS)
}

/// Writes the report of `dir` into `out` and prints where it went.
pub fn write(dir: &Path, out: &Path, by: &[By]) -> anyhow::Result<()> {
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
    let summary = write_report(dir, out, &ReportOptions { breakdowns })?;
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
