//! `lockbox script FILE [ARGS]...`: run a driver script (its own loop with the robot API).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use lockbox::driver::run_driver;
use lockbox::script::ScriptLimits;

/// Run a driver script: a Rhai script that loads layouts, drives simulated robots, updates
/// beliefs and runs trials itself (see scripts/explore.rhai). Its `print` goes to stdout.
#[derive(clap::Args)]
pub struct Args {
    /// The driver script (`*.rhai`).
    file: PathBuf,
    /// Arguments for the script, as its `ARGS` array of strings.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
    /// Operations the script may take (each strategy or prior script it runs gets the same
    /// limit per call).
    #[arg(long, default_value_t = ScriptLimits::DEFAULT_MAX_OPERATIONS)]
    max_operations: u64,
}

/// Runs the script, printing what it prints.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let limits = ScriptLimits {
        max_operations: args.max_operations,
        ..ScriptLimits::default()
    };
    let print = |text: &str| {
        let mut out = std::io::stdout().lock();
        // A closed pipe (`| head`) is not an error worth a panic.
        let _ = writeln!(out, "{text}");
    };
    run_driver(&args.file, &args.args, &limits, print)?;
    Ok(ExitCode::SUCCESS)
}
