//! `lockbox run`: one trial, printed step by step. The options fill a trial specification
//! (`trial_options`); the library runs it, in process or on a robot (`robot_run`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use lockbox::belief::Belief;
use lockbox::experiment::results::{
    csv_text, write_beliefs, write_decisions, write_steps, BeliefTrace,
};
use lockbox::experiment::spec::{with_parents, LockboxSpec};
use lockbox::experiment::{run as run_trial, Watch};
use lockbox::layout::Layout;
use lockbox::robot::Robot;
use lockbox::script::params::label;

use crate::robot_run::{self, Ended, RemoteOptions};
use crate::table::{create, print_table, write_to};
use crate::trial_options::TrialOptions;

/// Run one trial of a strategy on a lockbox and print every step.
#[derive(clap::Args)]
pub struct Args {
    /// The lockbox layout (TOML); optional with --robot (it then gives the truth metrics and
    /// must match the robot's description).
    #[arg(long, required_unless_present = "robot")]
    lockbox: Option<PathBuf>,
    #[command(flatten)]
    trial: TrialOptions,
    /// Also write the steps as tidy CSV (the columns of steps.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Show every candidate joint's score at each step (for strategies that score joints);
    /// with a FILE, write them there instead, as the rows of decisions.csv.
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "-")]
    trace: Option<PathBuf>,
    /// Write every joint's posterior over its hypotheses at every step to FILE, as the rows of
    /// beliefs.csv.
    #[arg(long, value_name = "FILE")]
    trace_belief: Option<PathBuf>,
    #[command(flatten)]
    remote: RemoteOptions,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let layout = args.lockbox.as_deref().map(Layout::load).transpose()?;
    let layout_path = args.lockbox.as_ref().map(|p| p.display().to_string());
    // No output over an input or over another output, and no recording over a recording.
    let mut inputs = args.trial.input_files();
    inputs.extend(args.lockbox.clone());
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let outputs: Vec<(&str, &Path)> = [
        ("--csv", args.csv.as_deref()),
        (
            "--trace",
            args.trace.as_deref().filter(|p| *p != Path::new("-")),
        ),
        ("--trace-belief", args.trace_belief.as_deref()),
        ("--record", args.remote.record.as_deref()),
    ]
    .into_iter()
    .filter_map(|(flag, path)| path.map(|p| (flag, p)))
    .collect();
    crate::guard::check_outputs(&outputs, &inputs)?;
    if let Some(record) = &args.remote.record {
        crate::guard::check_new_recording("--record", record)?;
    }
    // Open the output files before the trial runs, so a bad path is said before anything else.
    let csv_file = create(args.csv.as_deref(), "--csv")?;
    let trace_path = args.trace.as_deref().filter(|p| *p != Path::new("-"));
    let trace_file = create(trace_path, "--trace")?;
    let beliefs_file = create(args.trace_belief.as_deref(), "--trace-belief")?;
    let mut beliefs = BeliefTrace::default();
    let mut watch_belief = |t: usize, b: &Belief| beliefs.watch(t, b);
    // The trial's scripts print to stderr.
    let host = args.trial.script.host();
    let watch = Watch {
        trace: args.trace.is_some(),
        belief: args
            .trace_belief
            .is_some()
            .then_some(&mut watch_belief as &mut dyn FnMut(usize, &Belief)),
        scripts: Some(&host),
    };
    let truth = layout.as_ref().map(Layout::truth);
    let on = |what: &str| match &args.lockbox {
        Some(path) => format!("{what} of {} on {}", args.trial.strategy, path.display()),
        None => format!("{what} of {}", args.trial.strategy),
    };

    let (spec, record, names, robot_words) = match &args.remote.robot {
        None => {
            let layout = layout
                .as_ref()
                .expect("clap requires --lockbox without --robot");
            let spec = args.trial.spec(
                LockboxSpec::of_layout(layout, layout_path.as_deref()),
                &host,
            )?;
            let mut robot = spec.sim_robot(layout)?;
            let record =
                run_trial(&spec, &mut robot, truth.as_ref(), watch).with_context(|| on("trial"))?;
            let detection = spec.detection.mode()?.to_string();
            (spec, record, layout.names(), detection)
        }
        Some(address) => {
            let checked = layout.as_ref().zip(args.lockbox.as_deref());
            let mut robot = robot_run::connect(address, &args.remote, checked)?;
            let joints: Vec<String> = robot.describe().into_iter().map(|j| j.name).collect();
            let goals = robot_run::goals(&args.remote, layout.as_ref(), &joints)?;
            let lockbox = match &layout {
                Some(layout) => LockboxSpec::of_layout(layout, layout_path.as_deref()),
                None => LockboxSpec {
                    name: robot.name().to_string(),
                    family: robot.name().to_string(),
                    path: None,
                    goals,
                },
            };
            let spec = args.trial.spec(lockbox, &host)?;
            let path = args.remote.record.clone().unwrap_or_else(|| {
                // A fresh name each time: a second run never replaces the first's recording.
                crate::guard::first_free(&robot_run::default_recording(
                    &spec.lockbox.name,
                    &spec.policy.label(),
                    spec.seeds.strategy,
                ))
            });
            let ended = robot_run::run_recorded(&mut robot, &path, &spec, truth.as_ref(), watch)
                .with_context(|| on("trial"))?;
            let record = match ended {
                Ended::Finished(record) => record,
                Ended::Stopped(actions) => {
                    errln!(
                        "stopped after {actions} actions; the recording {} holds them: `lockbox replay {}` recomputes their metrics",
                        path.display(),
                        path.display()
                    );
                    return Ok(ExitCode::from(130));
                }
            };
            robot
                .close()
                .map_err(|e| anyhow::anyhow!("after the trial: {e}"))?;
            (spec, record, joints, format!("robot {address}"))
        }
    };

    let key = spec.key();
    let model = spec.belief.model.model()?;
    let model_words = key
        .model
        .as_ref()
        .map(|m| format!(", model {m}"))
        .unwrap_or_default();
    outln!(
        "{} — {} {}, prior {}, seed {}, α = β = {}, {robot_words}{model_words}",
        key.lockbox,
        key.role.name(),
        // As given (a script by its path), with the parameters as the trial runs with them.
        label(&spec.policy.spec, &spec.policy.params),
        with_parents(
            label(&spec.belief.prior.spec, &spec.belief.prior.params),
            spec.belief.parents
        ),
        spec.seeds.strategy,
        model.alpha_in(spec.belief.alpha)
    );
    print_table(
        &record,
        &names,
        args.trace.is_some() && trace_file.is_none(),
    );
    let seeds = spec.seeds;
    write_to(csv_file, args.csv.as_deref(), || {
        csv_text(|out| write_steps(out, &key, seeds, &record))
    })?;
    write_to(trace_file, trace_path, || {
        csv_text(|out| write_decisions(out, &key, &record))
    })?;
    write_to(beliefs_file, args.trace_belief.as_deref(), || {
        csv_text(|out| write_beliefs(out, &key, &beliefs))
    })?;
    Ok(ExitCode::SUCCESS)
}
