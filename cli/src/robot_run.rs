//! `lockbox run --robot`: a trial on a robot reached over the protocol. Connect, check the
//! description against the layout if one is given, run the trial through a recorder — or,
//! with `--resume RECORDING`, continue the trial a recording holds — stop cleanly on Ctrl-C,
//! and say how to continue a trial that stopped.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context};
use lockbox::bridge::client::description_mismatch;
use lockbox::bridge::{Address, RemoteRobot};
use lockbox::experiment::spec::LockboxSpec;
use lockbox::experiment::TrialSpec;
use lockbox::layout::Layout;
use lockbox::recording::{Recorder, Recording};
use lockbox::robot::Robot;

use crate::live::{Files, Live};
use crate::recorded_run::{drive, Trial};
use crate::remote_options::{bare, default_recording, goals, RemoteOptions};
use crate::run::Args;

/// Runs the trial `args` ask for on the robot at `address` (or resumes one, `--resume`).
pub fn run(
    args: &Args,
    address: &Address,
    layout: Option<&Layout>,
    files: Files,
) -> anyhow::Result<ExitCode> {
    if let Some(recording) = &args.remote.resume {
        return resume_recorded(args, address, layout, files, recording);
    }
    let checked = layout.zip(args.lockbox.as_deref());
    let mut robot = connect(address, &args.remote, checked)?;
    let joints: Vec<String> = robot.describe().into_iter().map(|j| j.name).collect();
    let goals = goals(&args.remote, layout, &joints)?;
    let lockbox = match layout {
        Some(layout) => {
            let path = args.lockbox.as_ref().map(|p| p.display().to_string());
            LockboxSpec::of_layout(layout, path.as_deref())
        }
        None => LockboxSpec {
            name: robot.name().to_string(),
            family: robot.name().to_string(),
            path: None,
            goals,
        },
    };
    // The trial's scripts print to stderr; one host loads them for the spec and the trial.
    let scripts = args.trial.script.host();
    let spec = args.trial.spec(lockbox, &scripts)?;
    let path = args.remote.record.clone().unwrap_or_else(|| {
        // A fresh name each time: a second run never replaces the first's recording.
        crate::guard::first_free(&default_recording(
            &spec.lockbox.name,
            &spec.policy.label(),
            spec.seeds.strategy,
        ))
    });
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--record: cannot create the folder {}", dir.display()))?;
    }
    let (shown, name) = (robot.address().to_string(), robot.name().to_string());
    let mut live = Live::start(&spec, joints, files, &format!("robot {address}"), Some(0))?;
    let recorder = Recorder::create(&path, &mut robot, &shown, &name, &spec.recording_info())
        .context("--record")?;
    let truth = layout.map(Layout::truth);
    live.measured_against(truth.as_ref());
    let trial = Trial::Fresh(&spec, truth.as_ref());
    let code = drive(args, &path, &spec, recorder, live, trial, &scripts)?;
    robot
        .close()
        .map_err(|e| anyhow::anyhow!("after the trial: {e}"))?;
    Ok(code)
}

/// Continues the trial of the recording at `path` on the robot, appending to the recording.
fn resume_recorded(
    args: &Args,
    address: &Address,
    layout: Option<&Layout>,
    files: Files,
    path: &Path,
) -> anyhow::Result<ExitCode> {
    let recording = Recording::load(path).context("--resume")?;
    if let Some(note) = &recording.cut_off {
        errln!(
            "warning: {}: {note}; the trial resumes after it",
            path.display()
        );
    }
    let spec = TrialSpec::of_recording(&recording.header.trial).context("--resume")?;
    // The truth metrics come from --lockbox, else from the layout the trial was checked against.
    let recorded = match (layout, &spec.lockbox.path) {
        (None, Some(file)) => Some(Layout::load(Path::new(file)).with_context(|| {
            format!("--resume: the recorded layout {file}; give it with --lockbox")
        })?),
        _ => None,
    };
    let layout = layout.or(recorded.as_ref());
    if let Some(layout) = layout {
        if let Some(why) = description_mismatch(&recording.header.joints, &layout.joint_infos()) {
            bail!(
                "--resume {}: the recorded robot does not match the layout: {why}",
                path.display()
            );
        }
    }
    let mut robot = RemoteRobot::connect_to_resume(address, args.remote.timeout())
        .map_err(|e| anyhow::anyhow!("--robot {address}: {}", bare(e)))?;
    let done = recording.actions.len();
    errln!(
        "resuming {} after action {done} of {}",
        path.display(),
        spec.steps
    );
    let names = recording
        .header
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let mut live = Live::start(&spec, names, files, &format!("robot {address}"), Some(done))?;
    let recorder = Recorder::append(path, &mut robot, &recording).context("--resume")?;
    let truth = layout.map(Layout::truth);
    live.measured_against(truth.as_ref());
    let trial = Trial::Resumed(&recording, truth.as_ref());
    let code = drive(
        args,
        path,
        &spec,
        recorder,
        live,
        trial,
        &args.trial.script.host(),
    )?;
    robot
        .close()
        .map_err(|e| anyhow::anyhow!("after the trial: {e}"))?;
    Ok(code)
}

/// Connects to the robot and checks its description against `layout`, if there is one.
pub fn connect(
    address: &Address,
    options: &RemoteOptions,
    layout: Option<(&Layout, &Path)>,
) -> anyhow::Result<RemoteRobot> {
    let robot = RemoteRobot::connect(address, options.timeout())
        .map_err(|e| anyhow::anyhow!("--robot {address}: {}", bare(e)))?;
    if let Some((layout, path)) = layout {
        if let Some(why) = description_mismatch(&robot.describe(), &layout.joint_infos()) {
            bail!(
                "--robot {address} does not match --lockbox {}: {why}; run without --lockbox to use the robot's own description, or fix the layout",
                path.display()
            );
        }
    }
    Ok(robot)
}
