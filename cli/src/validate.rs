//! `lockbox validate FILE...`: check layout files, one line per file.

use std::path::PathBuf;
use std::process::ExitCode;

use lockbox::layout::Layout;

/// Check lockbox layout files; exits 1 when any is invalid.
#[derive(clap::Args)]
pub struct Args {
    /// Layout files (`*.toml`) to check.
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

/// Prints `path: ok: N joints, M rules` or the error for each file.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut all_valid = true;
    for path in &args.files {
        match Layout::load(path) {
            Ok(layout) => println!(
                "{}: ok: {}, {}",
                path.display(),
                count(layout.n_joints(), "joint"),
                count(layout.rules().len(), "rule")
            ),
            Err(err) => {
                all_valid = false;
                println!("{err}");
            }
        }
    }
    Ok(if all_valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
