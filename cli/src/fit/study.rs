//! `lockbox fit --recover FILE` (the recovery study) and `--simulate CANDIDATE` (synthetic
//! recorded data from a known model).

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::bail;
use lockbox::fit::candidate::Settings;
use lockbox::fit::output::{create_dir, recovery_manifest, retract_manifest, write_file};
use lockbox::fit::recover::{self, Recovery};
use lockbox::fit::simulate::simulate;
use lockbox::fit::Candidate;
use lockbox::layout::Layout;
use lockbox_reports::fit_report::{self, FitReportOptions};
use lockbox_results::manifest::Manifest;

use super::outputs::write_path;
use super::Args;

/// `--recover FILE --out DIR`: the recovery study, its files and a per-layout summary.
pub(super) fn recover_to(args: &Args, file: &Path) -> anyhow::Result<ExitCode> {
    let Some(dir) = &args.out else {
        bail!("give the folder for recovery.csv, confusion.csv and manifest.json with --out DIR");
    };
    if !args.data.is_empty() {
        bail!("--recover simulates its own subjects: remove the data files");
    }
    let study = Recovery::load(file, &args.script.host())?;
    let total = study.n_subjects();
    errln!(
        "recovery: {} layouts × {} generators, {total} subjects × {} actions, {} candidates each",
        study.layouts.len(),
        study.generators.len(),
        study.steps * study.trials,
        study.candidates.len()
    );
    let started = Instant::now();
    let every = (total / 20).max(1);
    let progress = |done: usize, total: usize| {
        if done.is_multiple_of(every) || done == total {
            errln!(
                "  {done}/{total} subjects fitted ({:.0} s)",
                started.elapsed().as_secs_f64()
            );
        }
    };
    let outcomes = recover::run(&study, &progress)?;
    let seconds = started.elapsed().as_secs_f64();
    let cells = recover::confusion(&study, &outcomes);
    let summary = recover::correct_per_layout(&study, &outcomes);
    let manifest = Manifest::Recovery(recovery_manifest(&study, &summary, seconds));
    create_dir(dir)?;
    retract_manifest(dir, Some("recovery.html"))?;
    write_file(dir, "recovery.csv", &recover::recovery_csv(&outcomes))?;
    write_file(dir, "confusion.csv", &recover::confusion_csv(&cells))?;
    write_file(dir, "manifest.json", &manifest.to_json())?;
    let page = fit_report::write_recovery(dir, &FitReportOptions::default())?;
    for (layout, right, all) in &summary {
        errln!(
            "{layout}: {right}/{all} subjects ({:.0} %) assigned to their generating model",
            100.0 * *right as f64 / (*all).max(1) as f64
        );
    }
    errln!(
        "{} subjects in {seconds:.1} s; wrote {} and {}",
        total,
        dir.display(),
        page.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `--simulate CANDIDATE`: synthetic data of `strategy/prior` (or `random`), to --out or stdout.
pub(super) fn simulate_to(args: &Args, layout: &Layout, spec: &str) -> anyhow::Result<ExitCode> {
    let (strategy, prior) = spec.split_once('/').unwrap_or((spec, "uniform"));
    let settings = Settings {
        scripts: args.script.host(),
        ..Settings::default()
    };
    let candidate = Candidate::with_settings(strategy, prior, &settings)?;
    let data = simulate(
        &candidate,
        layout,
        args.beta,
        args.epsilon,
        args.subjects,
        args.trials,
        args.steps,
        args.seed,
    )?;
    let comment = format!(
        "SYNTHETIC data, not observations: simulated by `lockbox fit --simulate {spec} --beta {} \
         --epsilon {} --subjects {} --trials {} --steps {} --seed {}` on layout {}",
        args.beta,
        args.epsilon,
        args.subjects,
        args.trials,
        args.steps,
        args.seed,
        layout.name()
    );
    let csv = data.to_csv(layout, Some(&comment));
    match &args.out {
        Some(path) => write_path(path, &csv)?,
        None => out!("{csv}"),
    }
    Ok(ExitCode::SUCCESS)
}
