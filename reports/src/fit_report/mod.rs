//! The fit report: one page from the files `lockbox fit … --out DIR` writes (`fits.csv`,
//! `choices.csv`, `subjects.csv`), and the recovery page from those of `lockbox fit --recover`
//! (`recovery.csv`, `confusion.csv`). docs/fit-report.md describes both pages and the columns
//! they read.
//!
//! Like the comparison report it reads files only — never the engine — and finds columns by
//! name, ignoring unknown ones, so that the fit may add columns without breaking the page.
//! Everything is drawn in memory first and each file is written whole (through a temporary
//! file renamed into place), the page last, so a failure never leaves a half-written page.
//!
//! ```no_run
//! use std::path::Path;
//! use lockbox_reports::fit_report::{self, FitReportOptions};
//!
//! let dir = Path::new("out/fit");
//! if fit_report::is_fit_folder(dir) {
//!     let page = fit_report::write(dir, &FitReportOptions::default())?;
//!     println!("{}", page.display());
//! }
//! # Ok::<(), lockbox_reports::ReportError>(())
//! ```

pub mod data;
mod group;
mod page;
pub mod ranking;
mod table;

use std::path::{Path, PathBuf};

pub use data::{ConfusionRow, FitData, FitRow, RecoveryData, RecoveryRow};

use crate::error::ReportError;

/// The folder, beside `fit.html`, that holds its figures as files.
pub const FIT_FIGURES: &str = "fit-figures";

/// The folder, beside `recovery.html`, that holds its figures as files.
pub const RECOVERY_FIGURES: &str = "recovery-figures";

/// What the fit page shows.
#[derive(Clone, Debug, PartialEq)]
pub struct FitReportOptions {
    /// How many of the best candidates (by pooled AIC, random aside) the choice figure draws.
    pub top: usize,
    /// The page's title; default: the folder's name.
    pub title: Option<String>,
}

impl Default for FitReportOptions {
    fn default() -> Self {
        FitReportOptions {
            top: 3,
            title: None,
        }
    }
}

/// Whether `dir` holds the results of `lockbox fit --out` (it has `fits.csv`).
pub fn is_fit_folder(dir: &Path) -> bool {
    dir.join("fits.csv").is_file()
}

/// Whether `dir` holds the results of `lockbox fit --recover --out` (it has `confusion.csv`
/// and `recovery.csv`).
pub fn is_recovery_folder(dir: &Path) -> bool {
    dir.join("confusion.csv").is_file() && dir.join("recovery.csv").is_file()
}

/// Reads the fit's files in `dir` and writes `dir/fit.html` and its figures (under
/// [`FIT_FIGURES`]); returns the page's path.
pub fn write(dir: &Path, options: &FitReportOptions) -> Result<PathBuf, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::NotAFolder {
            dir: dir.to_owned(),
        });
    }
    let data = FitData::read(dir)?;
    let title = options.title.clone().unwrap_or_else(|| folder_name(dir));
    let files = page::fit_page(&data, &title, options)?;
    write_files(dir, FIT_FIGURES, "fit.html", files)
}

/// Reads the recovery files in `dir` and writes `dir/recovery.html` and its figures (under
/// [`RECOVERY_FIGURES`]); returns the page's path.
pub fn write_recovery(dir: &Path, options: &FitReportOptions) -> Result<PathBuf, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::NotAFolder {
            dir: dir.to_owned(),
        });
    }
    let data = RecoveryData::read(dir)?;
    let title = options.title.clone().unwrap_or_else(|| folder_name(dir));
    let files = page::recovery_page(&data, &title)?;
    write_files(dir, RECOVERY_FIGURES, "recovery.html", files)
}

fn folder_name(dir: &Path) -> String {
    dir.canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string())
}

/// A page and its figures, drawn: `(file name under the figures folder, SVG)`.
pub(crate) struct PageFiles {
    pub(crate) html: String,
    pub(crate) figures: Vec<(String, String)>,
}

/// Writes the figures into `dir/<figures>/`, then the page `dir/<page>`, each file whole.
fn write_files(
    dir: &Path,
    figures: &str,
    page: &str,
    files: PageFiles,
) -> Result<PathBuf, ReportError> {
    let folder = dir.join(figures);
    std::fs::create_dir_all(&folder).map_err(|cause| ReportError::Write {
        path: folder.clone(),
        cause,
    })?;
    for (name, svg) in &files.figures {
        write_whole(&folder.join(name), svg)?;
    }
    let path = dir.join(page);
    write_whole(&path, &files.html)?;
    Ok(path)
}

/// Writes `text` to `path` through a temporary file renamed over it.
pub(crate) fn write_whole(path: &Path, text: &str) -> Result<(), ReportError> {
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    let result = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
    result.map_err(|cause| {
        let _ = std::fs::remove_file(&tmp);
        ReportError::Write {
            path: path.to_owned(),
            cause,
        }
    })
}
