//! `lockbox run`: one trial, printed step by step.

use std::fs::File;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use lockbox::belief::BetaPrior;
use lockbox::experiment::results::{write_steps, TrialKey};
use lockbox::experiment::{run_simulated, TrialSeeds, TrialSetup};
use lockbox::layout::Layout;
use lockbox::resolve;

use crate::robot_options::RobotOptions;

/// Run one trial of a strategy on a lockbox and print every step.
#[derive(clap::Args)]
pub struct Args {
    /// The lockbox layout (TOML).
    #[arg(long)]
    lockbox: PathBuf,
    /// Strategy: a native name or a script path (`strategies/maxce.rhai`); or a bound such as
    /// `oracle`.
    #[arg(long)]
    strategy: String,
    /// Prior: a built-in name or a prior script path.
    #[arg(long, default_value = "uniform")]
    prior: String,
    /// Number of actions.
    #[arg(long, default_value_t = 30)]
    steps: usize,
    /// Seed of the strategy's generator.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Seed of the simulated robot (default: the same as --seed).
    #[arg(long)]
    sim_seed: Option<u64>,
    /// α = β of the Beta prior of every cell.
    #[arg(long, default_value_t = 0.1)]
    alpha: f64,
    /// Operations one call of a strategy or prior script may take.
    #[arg(long, default_value_t = lockbox::script::ScriptLimits::DEFAULT_MAX_OPERATIONS)]
    max_operations: u64,
    /// Also write the steps as tidy CSV (the columns of steps.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    #[command(flatten)]
    robot: RobotOptions,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let beta = BetaPrior::symmetric(args.alpha).context("--alpha")?;
    let detection = args.robot.detection()?;
    let layout = Layout::load(&args.lockbox)?;
    // Open the CSV file before the trial runs, so a bad path is said before anything else.
    let csv_file = match &args.csv {
        Some(path) => Some(
            File::create(path)
                .with_context(|| format!("--csv: cannot create {}", path.display()))?,
        ),
        None => None,
    };
    let truth = layout.truth();
    let limits = lockbox::script::ScriptLimits {
        max_operations: args.max_operations,
        ..Default::default()
    };
    let mut policy = resolve::policy(&args.strategy, Some(&truth), &limits)?;
    let mut prior = resolve::prior_with_limits(&args.prior, &limits)?;
    let seeds = TrialSeeds {
        sim: args.sim_seed.unwrap_or(args.seed),
        strategy: args.seed,
    };
    let setup = TrialSetup {
        goals: layout.goals(),
        steps: args.steps,
        beta,
        seeds,
        trace: false,
    };
    let record = run_simulated(
        &layout,
        detection,
        &setup,
        prior.as_mut(),
        policy.strategy.as_mut(),
    )
    .with_context(|| format!("trial of {} on {}", args.strategy, args.lockbox.display()))?;

    let names = layout.names();
    println!(
        "{} — {} {}, prior {}, seed {}, α = β = {}, {detection}",
        layout.name(),
        policy.role.name(),
        args.strategy,
        args.prior,
        args.seed,
        args.alpha
    );
    println!(
        "{:>4}  {:<12} {:<9} {:>9} {:>8} {:>10} {:>8} {:>10}",
        "step", "joint", "observed", "kl_truth", "correct", "not_opened", "entropy", "classified"
    );
    for row in &record.rows {
        let joint = row
            .joint
            .map(|j| format!("{j} {}", names[j]))
            .unwrap_or_else(|| "-".into());
        let observed = match (row.joint, row.observed) {
            (None, _) => "-",
            (Some(_), Some(true)) => "locked",
            (Some(_), Some(false)) => "free",
            (Some(_), None) => "failed",
        };
        let m = row.metrics;
        println!(
            "{:>4}  {:<12} {:<9} {:>9} {:>8} {:>10} {:>8.4} {:>10}",
            row.step,
            joint,
            observed,
            shown(m.kl_truth, 4),
            shown(m.correct, 4),
            m.not_opened,
            m.entropy,
            shown(m.classified, 3)
        );
    }
    let last = record.rows.last().expect("row for t = 0").metrics;
    let opened = record
        .steps_to_open
        .map(|t| format!("opened at step {t}"))
        .unwrap_or_else(|| "not opened".into());
    println!(
        "solved: {}, {opened}, final kl_truth {}",
        record.solved,
        shown(last.kl_truth, 4)
    );

    if let (Some(path), Some(file)) = (&args.csv, csv_file) {
        // The header comes with the first row, from the row's fields.
        let mut out = csv::Writer::from_writer(file);
        let key = TrialKey {
            lockbox: layout.name().to_string(),
            family: layout.family().to_string(),
            prior: resolve::display_name(&args.prior),
            strategy: resolve::display_name(&args.strategy),
            role: policy.role,
            trial: 0,
        };
        write_steps(&mut out, &key, seeds, &record)?;
        out.flush()
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A truth metric with `digits` decimals, or `-` when the truth is unknown.
fn shown(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"))
}
