//! Comparison reports from a lockbox results folder: SVG figures and one HTML page.
//!
//! The crate reads only the results files of `docs/results-format.md` (`steps.csv`,
//! `trials.csv`, `manifest.json`), into the row structs of `lockbox-results` that the engine
//! writes them from, never engine internals, and writes a report folder:
//! `index.html` (self-contained: figures inline, no scripts, no network), its first table as
//! `summary.csv`, and every figure as
//! an SVG file. Nothing here prints; problems come back as [`ReportError`]s that name the file,
//! the line and the column.
//!
//! ```no_run
//! use std::path::Path;
//! use lockbox_reports::{write_report, default_out_dir, ReportOptions, Breakdown};
//!
//! let results = Path::new("out/reference");
//! let options = ReportOptions { breakdowns: vec![Breakdown::Family], ..ReportOptions::default() };
//! let summary = write_report(results, &default_out_dir(results), &options)?;
//! println!("{} ({} figures)", summary.index_html.display(), summary.figures);
//! # Ok::<(), lockbox_reports::ReportError>(())
//! ```
#![warn(missing_docs)]

pub mod aggregate;
mod assemble;
pub mod combine;
pub mod compare;
pub mod design_page;
mod error;
pub mod fit_report;
pub mod html;
pub mod load;
pub mod matrix;
pub mod metric;
mod output;
pub mod palette;
pub mod per_joint;
pub mod plot;
pub mod png;
mod rows;
pub mod select;
pub mod stats;
pub mod structure;
pub mod summary_csv;
mod table;

use std::path::{Path, PathBuf};

pub use error::ReportError;

/// A split of the report into one section per group of lockboxes, besides the pooled one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Breakdown {
    /// One section per lockbox family.
    Family,
    /// One section per lockbox.
    Lockbox,
}

/// What to put in a report beyond the pooled figures and table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReportOptions {
    /// Extra sections, in this order (none by default).
    pub breakdowns: Vec<Breakdown>,
    /// Which rows the metric figures and final values use; `None`: as the sweep's belief models
    /// ask (`metric_rows = study_rows` in every one of them, as the `study` preset has it), and
    /// otherwise rows `t = 0 … T`.
    pub metric_rows: Option<MetricRows>,
    /// The strategies to show, in this order (which also fixes their colours); empty: all, in
    /// the manifests' order.
    pub strategies: Vec<String>,
    /// Renames `(old, new)` of strategies and priors, applied after `strategies` selects.
    pub labels: Vec<(String, String)>,
    /// Also draw each metric and prior of the pooled scope at print size, under `paper/`
    /// (`--preset`); not drawn for a folder with a model axis.
    pub paper: Option<plot::PaperStyle>,
    /// Also save every figure as PNG beside its SVG (`--png`; see [`png`] for the font).
    pub png: bool,
    /// Also draw each metric and prior of the pooled scope as small multiples, a panel per
    /// strategy over the others in grey, under `all/multiples/` (`--small-multiples`).
    pub small_multiples: bool,
    /// Show the joint counts (`correct`, `not_opened`, `classified`) as fractions of each
    /// box's N joints, so that boxes of different sizes average on one scale (`--per-joint`).
    pub per_joint: bool,
    /// The lockboxes' layouts, drawn in the structure section with what each strategy learned
    /// (the crate reads no layouts: the caller finds them, e.g. through the manifest's paths).
    pub layouts: Vec<structure::BoxGraph>,
    /// Why a lockbox of the results is not drawn (its layout not found), shown there.
    pub layout_notes: Vec<String>,
}

/// The row convention of the metric figures (docs/reproducing-the-study.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MetricRows {
    /// Rows `t = 0 … T`: the metrics after `t` actions, as the results hold them.
    #[default]
    T0ToT,
    /// The study's rows `r = 0 … T−1`: the belief's metrics after `r + 1` actions, `not_opened`
    /// before action `r + 1` (as the study plots them, with no row for the prior).
    StudyRows,
}

/// What a written report holds.
#[derive(Clone, Debug)]
pub struct ReportSummary {
    /// The report folder.
    pub out_dir: PathBuf,
    /// Its page.
    pub index_html: PathBuf,
    /// How many SVG figures it holds.
    pub figures: usize,
    /// Trials that ran and are reported.
    pub trials: usize,
    /// Trials that stopped with an error (listed in the warnings, not reported).
    pub failed_trials: usize,
    /// Oddities in the results that did not stop the report (also shown on the page).
    pub warnings: Vec<String>,
    /// With PNG export, the font that stood for `sans-serif`.
    pub png_font: Option<String>,
}

/// The default report folder of a results folder: `<results>/report`.
pub fn default_out_dir(results_dir: &Path) -> PathBuf {
    results_dir.join("report")
}

/// Reads the results in `results_dir` and writes the report to `out_dir`, replacing a previous
/// report there; on any error nothing is left behind.
pub fn write_report(
    results_dir: &Path,
    out_dir: &Path,
    options: &ReportOptions,
) -> Result<ReportSummary, ReportError> {
    write_combined_report(&[results_dir], out_dir, options)
}

/// Reads several results folders and writes one report of them all to `out_dir`: their
/// strategies side by side, refused when the folders ran different problems (lockboxes, priors,
/// steps, alpha, beta; see [`combine`]). One folder gives the same report as [`write_report`].
pub fn write_combined_report(
    results_dirs: &[&Path],
    out_dir: &Path,
    options: &ReportOptions,
) -> Result<ReportSummary, ReportError> {
    if let Some(style) = &options.paper {
        if !(style.font_scale >= 1.0 && style.font_scale.is_finite() && style.width_in > 0.0) {
            return Err(ReportError::Selection {
                problem: format!(
                    "paper figures: font scale {} (expected at least 1: fonts stay ≥ {} pt) at width {} in",
                    style.font_scale,
                    plot::MIN_PT,
                    style.width_in
                ),
            });
        }
    }
    let mut parts = Vec::new();
    let mut rows_of = Vec::new();
    for dir in results_dirs {
        let mut results = load::read_results(dir)?;
        let metric_rows = options
            .metric_rows
            .unwrap_or_else(|| rows::asked_by_models(&results.manifest));
        if metric_rows == MetricRows::StudyRows {
            rows::to_study_rows(&mut results.trials);
        }
        rows_of.push(metric_rows);
        parts.push(results);
    }
    if let Some(i) = rows_of.iter().position(|r| *r != rows_of[0]) {
        return Err(ReportError::Combine {
            problem: format!(
                "{} and {} ask for different metric rows (their belief models' metric_rows); \
                 give --metric-rows t0_to_T or --metric-rows study_rows to draw both one way",
                results_dirs[0].display(),
                results_dirs[i].display()
            ),
        });
    }
    let mut results = combine::combine(parts)?;
    if options.per_joint {
        per_joint::to_fractions(&mut results);
    }
    select::only_strategies(&mut results, &options.strategies)?;
    select::relabel(&mut results, &options.labels)?;
    let structure = structure::section::read(results_dirs, &results, options)?;
    let files = assemble::report_files(&results, options, &structure)?;
    let staging = output::Staging::new(out_dir, results_dirs)?;
    let mut png_font = None;
    if options.png {
        let renderer = png::PngRenderer::new()?;
        for file in files.iter().filter(|f| f.path.ends_with(".svg")) {
            let png = renderer.render(&file.contents, &file.path)?;
            staging.write(&format!("{}.png", &file.path[..file.path.len() - 4]), png)?;
        }
        png_font = Some(renderer.font().to_owned());
    }
    for file in &files {
        staging.write(&file.path, &file.contents)?;
    }
    let out_dir = staging.commit()?;
    let failed_trials = results
        .trials
        .iter()
        .filter(|t| t.finished().is_none())
        .count();
    Ok(ReportSummary {
        index_html: out_dir.join("index.html"),
        out_dir,
        figures: files.iter().filter(|f| f.path.ends_with(".svg")).count(),
        trials: results.trials.len() - failed_trials,
        failed_trials,
        warnings: results.warnings,
        png_font,
    })
}
