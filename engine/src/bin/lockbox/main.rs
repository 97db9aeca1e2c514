//! The `lockbox` command-line program: the only place that prints or exits.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Physical exploration of lockboxes: layouts, trials, sweeps and reports.
#[derive(Parser)]
#[command(name = "lockbox", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<ExitCode> = match cli.command {};
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
