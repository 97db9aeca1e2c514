//! The `lockbox` command-line program: the only place that prints or exits.

// First: its printing macros are used by every module below.
#[macro_use]
mod output;

mod compare;
mod configs;
mod design;
mod draw;
mod explore;
mod fit;
mod flags;
mod guard;
mod interrupt;
mod live;
mod merge;
mod recorded_data;
mod recorded_run;
mod reference;
mod remote_options;
mod replay;
mod report;
mod robot_grants;
mod robot_options;
mod robot_run;
mod run;
mod script;
mod script_options;
mod serve_sim;
mod sim;
mod sweep;
mod table;
mod trial_options;
mod validate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Physical exploration of lockboxes: layouts, trials, sweeps and reports.
#[derive(Parser)]
// The version says which commit it was built from, when it was built from a checkout (build.rs).
#[command(name = "lockbox", version = env!("LOCKBOX_VERSION"), about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check lockbox layout files.
    Validate(validate::Args),
    /// Draw lockbox layouts as graphs: who locks whom, and while what holds.
    Draw(draw::Args),
    /// Write one trial of a results folder as a page to step through (box, belief, scores).
    Explore(explore::Args),
    /// Actuate joints of a simulated lockbox by hand.
    Sim(sim::Args),
    /// Run one trial of a strategy on a lockbox and print every step.
    // Boxed: its options (simulator, robot, scripts, outputs) make it the largest by far.
    Run(Box<run::Args>),
    /// Run a sweep (TOML) of lockboxes × priors × strategies × trials, in parallel, resumably.
    Sweep(sweep::Args),
    /// Merge the results folders of a sharded sweep into one.
    Merge(merge::Args),
    /// Write a comparison report (SVG figures, one HTML page) from a results folder.
    Report(report::Args),
    /// Compare two policies of a results folder, paired on common random numbers.
    Compare(compare::Args),
    /// Run the reference comparison (scripts/reference.toml) into out/reference with its report.
    Reference(reference::Args),
    /// Run a driver script (Rhai) that drives its own loop with the robot API.
    Script(script::Args),
    /// Serve a layout's simulated robot over the robot protocol (docs/robot-protocol.md).
    ServeSim(serve_sim::Args),
    /// Recompute recorded trials: a robot recording, or recorded data into results (--out).
    Replay(replay::Args),
    /// Fit candidate models (strategy × prior, β, ε) to recorded behaviour (docs/fitting.md).
    Fit(fit::Args),
    /// Rank boxes, starts and actions per subject by how well they tell models apart.
    Design(design::Args),
    /// Print each configuration of a steps.csv as the engine reads it (to check another reader).
    Configs(configs::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<ExitCode> = match cli.command {
        Command::Validate(args) => validate::run(args),
        Command::Draw(args) => draw::run(args),
        Command::Explore(args) => explore::run(args),
        Command::Sim(args) => sim::run(args),
        Command::Run(args) => run::run(*args),
        Command::Sweep(args) => sweep::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Report(args) => report::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Reference(args) => reference::run(args),
        Command::Script(args) => script::run(args),
        Command::ServeSim(args) => serve_sim::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Fit(args) => fit::run(args),
        Command::Configs(args) => configs::run(args),
        Command::Design(args) => design::run(args),
    };
    let code = match result {
        Ok(code) => code,
        Err(err) => {
            errln!("error: {:#}", flags::with_flags(err));
            ExitCode::from(2)
        }
    };
    // The reader of the program's output went away (`lockbox … | head`): the command has
    // stopped as a Ctrl-C stops it, quietly.
    if output::closed() {
        return ExitCode::from(output::CLOSED_PIPE_STATUS);
    }
    code
}
