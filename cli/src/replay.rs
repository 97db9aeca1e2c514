//! `lockbox replay RECORDING`: the belief and every metric of a recorded trial, recomputed
//! from its recording — identical to what the live run printed and wrote.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use lockbox::belief::BetaPrior;
use lockbox::bridge::client::description_mismatch;
use lockbox::experiment::results::{write_steps, TrialKey};
use lockbox::experiment::TrialSeeds;
use lockbox::layout::Layout;
use lockbox::recording::Recording;
use lockbox::replay::replay;
use lockbox::resolve;
use lockbox::script::Params;

use crate::run::print_table;
use crate::script_options::{print_to_stderr, ScriptOptions};

/// Recompute a recorded trial's belief and metrics from its recording.
#[derive(clap::Args)]
pub struct Args {
    /// The recording (JSON lines, written by a trial on a robot).
    recording: PathBuf,
    /// The layout whose truth measures the truth metrics (default: the one the trial was
    /// checked against, if any).
    #[arg(long)]
    lockbox: Option<PathBuf>,
    /// Also write the steps as tidy CSV (the columns of steps.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    #[command(flatten)]
    script: ScriptOptions,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let recording = Recording::load(&args.recording)?;
    let shown = args.recording.display().to_string();
    let trial = &recording.header.trial;
    let layout_path = args
        .lockbox
        .clone()
        .or_else(|| trial.layout.as_ref().map(PathBuf::from));
    let layout = layout_path
        .as_deref()
        .map(|path| {
            Layout::load(path).with_context(|| {
                format!("{shown}: the layout of the recorded trial (give another with --lockbox)")
            })
        })
        .transpose()?;
    if let (Some(layout), Some(path)) = (&layout, &layout_path) {
        if let Some(why) = description_mismatch(&recording.header.joints, &layout.joint_infos()) {
            bail!("{shown} does not match {}: {why}", path.display());
        }
    }
    let truth = layout.as_ref().map(Layout::truth);
    let beta = BetaPrior::symmetric(trial.alpha).with_context(|| format!("{shown}: alpha"))?;
    let params: Params =
        serde_json::from_value(serde_json::Value::Object(trial.prior_params.clone()))
            .with_context(|| format!("{shown}: prior_params"))?;
    print_to_stderr();
    let mut prior = resolve::prior_with(&trial.prior, &params, &args.script.limits())
        .with_context(|| format!("{shown}: the prior of the recorded trial"))?;
    let record = replay(&recording, beta, prior.as_mut(), truth.as_ref())
        .with_context(|| format!("replaying {shown}"))?;

    let names: Vec<String> = recording
        .header
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    println!(
        "{} — replay of {} ({} actions of {}), prior {}, seed {}, α = β = {}, robot {}",
        trial.lockbox,
        trial.strategy,
        recording.actions.len(),
        trial.steps,
        trial.prior_label,
        trial.seed,
        trial.alpha,
        recording.header.robot
    );
    print_table(&record, &names, false);
    if let Some(why) = &recording.stopped {
        eprintln!("note: the recorded trial stopped early: {why}");
    } else if !recording.ended {
        eprintln!(
            "note: the recording has no end line (the run was cut off); replayed what it holds"
        );
    }
    if let Some(path) = &args.csv {
        let file = std::fs::File::create(path)
            .with_context(|| format!("--csv: cannot create {}", path.display()))?;
        let key = TrialKey {
            lockbox: trial.lockbox.clone(),
            family: trial.family.clone(),
            prior: trial.prior_label.clone(),
            model: None,
            strategy: trial.strategy.clone(),
            role: trial.role,
            trial: trial.trial,
        };
        let seeds = TrialSeeds {
            sim: trial.sim_seed,
            strategy: trial.seed,
        };
        let mut out = csv::Writer::from_writer(file);
        write_steps(&mut out, &key, seeds, &record)?;
        out.flush()
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}
