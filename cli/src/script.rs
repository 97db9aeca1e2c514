//! `lockbox script FILE [ARGS]...`: run a driver script (its own loop with the robot API).

use std::path::PathBuf;
use std::process::ExitCode;

use lockbox::driver::run_driver_allowing;

use crate::robot_grants::GrantOptions;
use crate::script_options::ScriptOptions;

/// Run a driver script: a Rhai script that loads layouts, drives simulated robots, updates
/// beliefs and runs trials itself (see scripts/explore.rhai). Its `print` goes to stdout.
#[derive(clap::Args)]
pub struct Args {
    /// The driver script (`*.rhai`).
    file: PathBuf,
    /// Arguments for the script, as its `ARGS` array of strings.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
    /// The robots `connect_robot` may reach (before FILE: what follows FILE is the script's).
    #[command(flatten)]
    robots: GrantOptions,
    /// Limits of the whole run (each strategy or prior script it runs gets the same limits per
    /// call).
    #[command(flatten)]
    script: ScriptOptions,
}

/// Runs the script, printing what it prints.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // The driver's own print goes to stdout; strategy and prior scripts it runs print to stderr.
    let host = args.script.host();
    let print = |text: &str| outln!("{text}");
    run_driver_allowing(&args.file, &args.args, &host, &args.robots.grants(), print)?;
    Ok(ExitCode::SUCCESS)
}
