//! `lockbox replay RECORDING`: one trial on a robot recomputed from its recording and printed
//! (and with `--csv`, its steps written).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use lockbox::bridge::client::description_mismatch;
use lockbox::experiment::results::{csv_text, write_steps};
use lockbox::experiment::TrialSpec;
use lockbox::layout::Layout;
use lockbox::recording::Recording;
use lockbox::replay::{recorded_key, replay};

use super::Args;
use crate::script_options::print_to_stderr;
use crate::table::{create, print_table, write_to};

/// Replays the recording at `recording_path`, prints its table and writes `--csv`.
pub(super) fn replay_one(args: &Args, recording_path: &Path) -> anyhow::Result<ExitCode> {
    if recording_path.extension().is_none_or(|e| e != "jsonl") {
        bail!(
            "{}: recorded data (CSV) replay into a results folder: add --lockbox L --out DIR",
            recording_path.display()
        );
    }
    let recording = Recording::load(recording_path)?;
    if let Some(note) = &recording.cut_off {
        errln!("warning: {}: {note}", recording_path.display());
    }
    let shown = recording_path.display().to_string();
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
    let mut spec = TrialSpec::of_recording(trial).with_context(|| format!("{shown}: trial"))?;
    spec.limits = args.script.limits().into();
    print_to_stderr();
    let record =
        replay(&recording, &spec, truth.as_ref()).with_context(|| format!("replaying {shown}"))?;
    let model = spec.belief.model.model()?;

    let names: Vec<String> = recording
        .header
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    outln!(
        "{} — replay of {} ({} actions of {}), prior {}, seed {}, α = β = {}, robot {}{}",
        trial.lockbox,
        trial.strategy,
        recording.actions.len(),
        trial.steps,
        trial.prior_label,
        trial.seed,
        model.alpha_in(trial.alpha),
        recording.header.robot,
        trial
            .model_label
            .as_ref()
            .map(|m| format!(", model {m}"))
            .unwrap_or_default()
    );
    print_table(&record, &names, false);
    if let Some(why) = &recording.stopped {
        errln!("note: the recorded trial stopped early: {why}");
    } else if !recording.ended {
        errln!("note: the recording has no end line (the run was cut off); replayed what it holds");
    }
    if let Some(path) = &args.csv {
        let key = recorded_key(trial);
        let file = create(Some(path), "--csv")?;
        write_to(file, Some(path), || {
            csv_text(|out| write_steps(out, &key, spec.seeds, &record))
        })?;
    }
    Ok(ExitCode::SUCCESS)
}
