//! A trial on a robot run through its recorder, and how it ended: finished, stopped by Ctrl-C,
//! or failed — the recording closed either way, and a trial that stopped says what stopped it,
//! after how many actions, and the command that continues it.

use std::path::Path;
use std::process::ExitCode;

use lockbox::experiment::resume::resume;
use lockbox::experiment::{run as run_trial, TrialError, TrialSpec};
use lockbox::recording::{Recorder, Recording};
use lockbox::robot::RobotError;
use lockbox::script::ScriptHost;
use lockbox::truth::Truth;

use crate::live::Live;
use crate::remote_options::continue_command;
use crate::run::Args;

/// A trial from its start, or one resumed from its recording; the truth measures, if known.
pub enum Trial<'a> {
    Fresh(&'a TrialSpec, Option<&'a Truth>),
    Resumed(&'a Recording, Option<&'a Truth>),
}

/// Runs `trial` through `recorder` (stopping cleanly on Ctrl-C), its scripts on `scripts`,
/// shown by `live`, and ends the
/// recording at `path`: a trial that stops says what stopped it, after which action, and the
/// command that continues it.
pub fn drive(
    args: &Args,
    path: &Path,
    spec: &TrialSpec,
    recorder: Recorder,
    mut live: Live,
    trial: Trial,
    scripts: &ScriptHost,
) -> anyhow::Result<ExitCode> {
    let mut recorder = recorder.with_stop(crate::interrupt::stop_flag());
    let outcome = live.watching(args.trace.is_some(), scripts, |watch| match trial {
        Trial::Fresh(spec, truth) => run_trial(spec, &mut recorder, truth, watch),
        Trial::Resumed(recording, truth) => resume(recording, &mut recorder, truth, watch),
    });
    let shown = path.display();
    let actions = recorder.actions();
    let steps = spec.steps;
    let again = match live.steps_shown {
        // Not even reset: nothing to resume; the same command starts the trial again.
        0 => "the same command (the robot was never reset)".to_string(),
        _ => format!("`{}`", continue_command(args, path)),
    };
    match outcome {
        Ok(record) => {
            recorder.finish(None)?;
            errln!("recording: {shown}");
            live.finish(&record)?;
            Ok(ExitCode::SUCCESS)
        }
        Err(TrialError::Robot {
            error: RobotError::Stopped { actions },
            ..
        }) => {
            recorder.finish(Some("stopped on request (Ctrl-C)"))?;
            if let Some(unwritten) = live.failure() {
                errln!("error: {unwritten:#}");
            }
            errln!(
                "stopped after {actions} of {steps} actions (Ctrl-C); the recording {shown} holds them; continue with {again}"
            );
            Ok(ExitCode::from(130))
        }
        Err(error @ TrialError::Resume(_)) => Err(anyhow::Error::new(error).context("--resume")),
        Err(error) => {
            let message = error.to_string();
            recorder.finish(Some(&message))?;
            if let Some(unwritten) = live.failure() {
                errln!("error: {unwritten:#}");
            }
            Err(anyhow::anyhow!(
                "{message}\nstopped after {actions} of {steps} actions: the recording {shown} holds the {actions} actions done (`lockbox replay {shown}` recomputes their metrics); continue with {again}"
            ))
        }
    }
}
