//! `lockbox reference`: the reference comparison of docs/model.md §5, results and report in one go.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use lockbox::bridge::RobotGrants;
use lockbox::experiment::Sweep;
use lockbox::script::ScriptLimits;

use crate::report::By;

/// The sweep file of the reference experiment, relative to the repository root.
const REFERENCE_SWEEP: &str = "scripts/reference.toml";

/// Run the reference experiment (scripts/reference.toml) and write its report.
#[derive(clap::Args)]
pub struct Args {
    /// Results folder.
    #[arg(long, default_value = "out/reference")]
    out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Also add report sections per lockbox family or per lockbox.
    #[arg(long, value_enum, value_name = "GROUP")]
    by: Vec<By>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let path = Path::new(REFERENCE_SWEEP);
    if !path.is_file() {
        anyhow::bail!("{REFERENCE_SWEEP} not found: run `lockbox reference` from the repository root (where README.md is)");
    }
    let host = crate::script_options::stderr_host(ScriptLimits::default());
    let sweep = Sweep::load_allowing(path, &RobotGrants::none(), &host)?;
    let summary = crate::sweep::execute(&sweep, &args.out, args.threads, None, (false, false))?;
    let report_dir = lockbox_reports::default_out_dir(&args.out);
    crate::report::write(&args.out, &report_dir, &args.by)
        .with_context(|| format!("report of {}", args.out.display()))?;
    outln!("{}", report_dir.join("index.html").display());
    Ok(if summary.failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
