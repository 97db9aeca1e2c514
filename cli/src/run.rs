//! `lockbox run`: one trial, each step printed as it completes. The options fill a trial
//! specification (`trial_options`); the library runs it, in process or on a robot
//! (`robot_run`); `live` shows it as it goes.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use lockbox::experiment::run as run_trial;
use lockbox::experiment::spec::LockboxSpec;
use lockbox::layout::Layout;
use lockbox::robot::TrialRobot;

use crate::live::{Files, Live};
use crate::remote_options::RemoteOptions;
use crate::robot_run;
use crate::trial_options::TrialOptions;

/// Run one trial of a strategy on a lockbox and print every step.
#[derive(clap::Args)]
pub struct Args {
    /// The lockbox layout (TOML); optional with --robot (it then gives the truth metrics and
    /// must match the robot's description).
    #[arg(long, required_unless_present_any = ["robot", "resume"])]
    pub lockbox: Option<PathBuf>,
    #[command(flatten)]
    pub trial: TrialOptions,
    /// Also write the steps as tidy CSV (the columns of steps.csv), each row as it is known.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Show every candidate joint's score at each step (for strategies that score joints);
    /// with a FILE, write them there instead, as the rows of decisions.csv.
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "-")]
    pub trace: Option<PathBuf>,
    /// Write every joint's posterior over its hypotheses at every step to FILE, as the rows of
    /// beliefs.csv.
    #[arg(long, value_name = "FILE")]
    pub trace_belief: Option<PathBuf>,
    #[command(flatten)]
    pub remote: RemoteOptions,
}

impl Args {
    /// The outputs other than the recording, by flag: `--csv`, `--trace FILE`, `--trace-belief`.
    pub fn output_files(&self) -> Vec<(&'static str, &Path)> {
        [
            ("--csv", self.csv.as_deref()),
            (
                "--trace",
                self.trace.as_deref().filter(|p| *p != Path::new("-")),
            ),
            ("--trace-belief", self.trace_belief.as_deref()),
        ]
        .into_iter()
        .filter_map(|(flag, path)| path.map(|p| (flag, p)))
        .collect()
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let layout = args.lockbox.as_deref().map(Layout::load).transpose()?;
    // No output over an input or over another output, and no recording over a recording (a
    // resumed one is appended to, and so is an output too).
    let mut inputs = args.trial.input_files();
    inputs.extend(args.lockbox.clone());
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let mut outputs = args.output_files();
    outputs.extend(args.remote.record.as_deref().map(|p| ("--record", p)));
    outputs.extend(args.remote.resume.as_deref().map(|p| ("--resume", p)));
    crate::guard::check_outputs(&outputs, &inputs)?;
    if let Some(record) = &args.remote.record {
        crate::guard::check_new_recording("--record", record)?;
    }
    // Open the output files before the trial runs, so a bad path is said before anything else.
    let files = Files::create(
        args.csv.as_deref(),
        args.trace.as_deref(),
        args.trace_belief.as_deref(),
    )?;
    match (&args.remote.robot, &layout) {
        (Some(address), _) => robot_run::run(&args, address, layout.as_ref(), files),
        (None, Some(layout)) => in_process(&args, layout, files),
        (None, None) => unreachable!("clap requires --lockbox without --robot"),
    }
}

/// The trial on the simulator of `layout`.
fn in_process(args: &Args, layout: &Layout, files: Files) -> anyhow::Result<ExitCode> {
    let path = args.lockbox.as_ref().map(|p| p.display().to_string());
    // The trial's scripts print to stderr.
    let scripts = args.trial.script.host();
    let spec = args
        .trial
        .spec(LockboxSpec::of_layout(layout, path.as_deref()), &scripts)?;
    let mut robot = spec.sim_robot(layout)?;
    let detection = spec.detection.mode()?.to_string();
    let mut live = Live::start(&spec, layout.names(), files, &detection, None)?;
    let truth = layout.truth();
    live.measured_against(Some(&truth));
    let outcome = live.watching(args.trace.is_some(), &scripts, |watch| {
        run_trial(&spec, TrialRobot::knowing(&mut robot), Some(&truth), watch)
    });
    let on = format!(
        "trial of {} on {}",
        spec.policy.label(),
        path.unwrap_or_default()
    );
    match outcome {
        Ok(record) => {
            live.finish(&record).context(on)?;
            Ok(ExitCode::SUCCESS)
        }
        Err(error) => {
            let shown = live.actions;
            if let Some(unwritten) = live.failure() {
                errln!("error: {unwritten:#}");
            }
            Err(anyhow::Error::new(error).context(format!(
                "{on}: stopped after {shown} of {} actions (the steps done are printed and \
                 written)",
                spec.steps
            )))
        }
    }
}
