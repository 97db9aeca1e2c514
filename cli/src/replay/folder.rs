//! `lockbox replay DATA… --lockbox L --out DIR`: recorded behaviour replayed through a belief
//! into a results folder.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context};
use lockbox::experiment::spec::{canonical_belief, LockboxSpec};
use lockbox::experiment::store::write_atomic;
use lockbox::experiment::TrialSpec;
use lockbox::layout::Layout;
use lockbox::replay::replay_to_results;

use super::Args;
use crate::script_options::print_to_stderr;

/// `--out DIR`: every recorded trial replayed through the belief the options give
/// (`lockbox::replay::replay_to_results`). Every trial is replayed before a file is written, so
/// a failure leaves DIR as it was.
pub(super) fn replay_to_folder(args: &Args, out: &Path) -> anyhow::Result<ExitCode> {
    if args.csv.is_some() {
        bail!("--csv writes one recording's steps; with --out DIR the steps go to DIR/steps.csv");
    }
    let Some(layout_path) = &args.lockbox else {
        bail!("give the layout the data were recorded on with --lockbox L (--out needs it)");
    };
    let layout = Layout::load(layout_path)?;
    let shown_path = layout_path.display().to_string();
    let lockbox = LockboxSpec::of_layout(&layout, Some(&shown_path));
    let mut spec = TrialSpec::new(lockbox, "subject");
    spec.limits = args.script.limits().into();
    spec.belief = canonical_belief(args.belief.spec()?, &spec.limits.limits())
        .context("--prior/--prior-param")?;
    crate::guard::check_folder("--out", out, crate::guard::Kind::Replay)?;
    let data = crate::recorded_data::load(&args.data, &layout)?;
    if data.trials.is_empty() {
        bail!("{}: no recorded trials", data.source);
    }
    print_to_stderr();
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "replay".into());
    let results = replay_to_results(&data, &layout, &spec, &name)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_atomic(&out.join("steps.csv"), &results.steps)?;
    write_atomic(&out.join("trials.csv"), &results.trials)?;
    write_atomic(&out.join("manifest.json"), &results.manifest.to_json())?;
    errln!(
        "replayed {} trials of {} subjects ({} actions) into {}; `lockbox report {}` plots them",
        data.trials.len(),
        data.subjects().len(),
        data.n_choices(),
        out.display(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
