//! Where `lockbox fit` writes: every output checked against the inputs and other commands'
//! results before any work, and the fits folder or file written.

use std::path::{Path, PathBuf};

use anyhow::bail;
use lockbox::fit::group;
use lockbox::fit::output::{
    create_dir, fit_manifest, manifest_layout, retract_manifest, write_file, write_fit_dir,
};
use lockbox::fit::{to_csv, Candidate, Fitted};
use lockbox::layout::Layout;
use lockbox::recorded::RecordedData;
use lockbox_reports::fit_report::{self, FitReportOptions};
use lockbox_results::{GroupRow, GROUPS_FILE};

use super::Args;
use crate::guard;

/// Refuses an `--out` that is one of the inputs, a folder of another command's results, or an
/// existing file of another kind (recorded data, say) — before any work.
pub(super) fn check(args: &Args) -> anyhow::Result<()> {
    let inputs: Vec<&Path> = args
        .data
        .iter()
        .chain(&args.lockbox)
        .chain(&args.candidates)
        .chain(&args.recover)
        .map(PathBuf::as_path)
        .collect();
    let Some(out) = &args.out else {
        return Ok(());
    };
    let is_file = args.simulate.is_some() || out.extension().is_some_and(|e| e == "csv");
    if is_file {
        guard::check_not_input("--out", out, &inputs)?;
        // Simulated data are data: never written over. A fits CSV replaces only an earlier one.
        let first_line = std::fs::read_to_string(out)
            .ok()
            .and_then(|text| text.lines().next().map(str::to_owned));
        let same_kind = match (&first_line, &args.simulate) {
            (None, _) => true,
            (Some(_), Some(_)) => false,
            (Some(line), None) => to_csv(&[]).starts_with(line.as_str()),
        };
        if !same_kind {
            bail!(
                "--out {}: the file exists and is not an earlier output of this command; a \
                 command never writes over other data: give a new path",
                out.display()
            );
        }
        return Ok(());
    }
    let (kind, files): (guard::Kind, &[&str]) = if args.recover.is_some() {
        (
            guard::Kind::Recovery,
            &[
                "recovery.csv",
                "confusion.csv",
                "manifest.json",
                "recovery.html",
            ],
        )
    } else {
        (
            guard::Kind::Fit,
            &[
                "fits.csv",
                "choices.csv",
                "subjects.csv",
                "groups.csv",
                "manifest.json",
                "fit.html",
            ],
        )
    };
    guard::check_folder("--out", out, kind)?;
    let written: Vec<PathBuf> = files.iter().map(|f| out.join(f)).collect();
    let outputs: Vec<(&str, &Path)> = written.iter().map(|w| ("--out", w.as_path())).collect();
    guard::check_outputs(&outputs, &inputs)
}

/// Writes `text` to the file `path` atomically.
pub(super) fn write_path(path: &Path, text: &str) -> anyhow::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let Some(name) = path.file_name() else {
        bail!("--out {}: give a file name", path.display());
    };
    write_file(dir.unwrap_or(Path::new(".")), &name.to_string_lossy(), text)?;
    Ok(())
}

/// `--out DIR`: groups.csv (with --per-subject), fits.csv, choices.csv, subjects.csv,
/// manifest.json (last, as ever) and the fit page.
pub(super) fn write_dir(
    args: &Args,
    dir: &Path,
    (candidates, candidates_path): (&[Candidate], &Path),
    (layout, layout_path): (&Layout, &Path),
    data: &RecordedData,
    (fitted, groups): (&Fitted, &[GroupRow]),
    seconds: f64,
) -> anyhow::Result<()> {
    let manifest = fit_manifest(
        candidates,
        &candidates_path.display().to_string(),
        data,
        args.data.iter().map(|p| p.display().to_string()).collect(),
        manifest_layout(layout, &layout_path.display().to_string()),
        args.per_subject,
        seconds,
    );
    if dir.is_dir() {
        retract_manifest(dir, Some("fit.html"))?;
    }
    if args.per_subject {
        create_dir(dir)?;
        write_file(dir, GROUPS_FILE, &group::to_csv(groups))?;
    } else if dir.join(GROUPS_FILE).is_file() {
        // An earlier per-subject fit's comparison would otherwise stand beside these fits.
        std::fs::remove_file(dir.join(GROUPS_FILE)).map_err(|e| {
            anyhow::anyhow!(
                "cannot remove the earlier {}: {e}",
                dir.join(GROUPS_FILE).display()
            )
        })?;
    }
    write_fit_dir(
        dir,
        candidates,
        fitted,
        data,
        layout,
        args.per_subject,
        &manifest,
    )?;
    let page = fit_report::write(dir, &FitReportOptions::default())?;
    errln!("wrote {}", page.display());
    Ok(())
}
