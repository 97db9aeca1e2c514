//! `lockbox report`: one or more results folders → SVG figures and one self-contained HTML page.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use lockbox_reports::fit_report::{self, FitReportOptions};
use lockbox_reports::plot::PaperStyle;
use lockbox_reports::select::parse_label;
use lockbox_reports::{
    default_out_dir, write_combined_report, Breakdown, MetricRows, ReportOptions,
};

/// Write a comparison report (SVG figures, index.html) from one or more sweeps' results folders.
///
/// Several folders are drawn side by side in one report when they ran the same problem (the
/// same lockboxes, priors, steps, alpha and beta); otherwise the report is refused, naming what
/// differs. A strategy name found in several folders is shown once per folder, as `name [sweep]`.
#[derive(clap::Args)]
pub struct Args {
    /// The results folders (each holds steps.csv, trials.csv, manifest.json), e.g. out/reference.
    #[arg(required = true, num_args = 1..)]
    dirs: Vec<PathBuf>,
    /// Where to write the report [default: DIR/report for one folder; required for several]; a
    /// previous report there is replaced.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Show only these strategies, in this order (comma-separated; also fixes their colours),
    /// e.g. --strategies maxce,random,oracle. Names as the report shows them.
    #[arg(long, value_delimiter = ',', value_name = "A,B,…")]
    strategies: Vec<String>,
    /// Rename a strategy or a prior in every figure and table (may be given many times),
    /// e.g. --label "prior_rbf=RBF prior".
    #[arg(long, value_name = "OLD=NEW")]
    label: Vec<String>,
    /// Also draw every metric and prior (all lockboxes) at print size under report/paper/:
    /// `one-column` (3.5 in wide) or `two-column` (7 in), fonts 8–9 pt in print.
    #[arg(long, value_enum, value_name = "PRESET")]
    preset: Option<Preset>,
    /// Multiplies the paper figures' font sizes (at least 1: fonts stay ≥ 8 pt); needs --preset.
    #[arg(long, value_name = "K", requires = "preset")]
    font_scale: Option<f64>,
    /// Also save every figure as PNG beside its SVG (rendered with resvg; `sans-serif` is the
    /// first of DejaVu Sans, Liberation Sans, Noto Sans, Arial, Helvetica found on the system).
    #[arg(long)]
    png: bool,
    /// Also draw each metric and prior (all lockboxes) as small multiples: a panel per
    /// strategy, the others in grey behind it (all/multiples/).
    #[arg(long)]
    small_multiples: bool,
    /// Show the joint counts (correct, not_opened, classified) as fractions of each box's
    /// joints, so that boxes of different sizes average on one 0 … 1 scale.
    #[arg(long)]
    per_joint: bool,
    /// Add a section per lockbox family or per lockbox (may be given twice).
    #[arg(long, value_enum, value_name = "GROUP")]
    by: Vec<By>,
    /// The rows the metric figures plot: `t0_to_T` (the metrics after t = 0 … T actions) or
    /// `study_rows` (the published study's convention: rows 0 … T−1, the belief after r + 1
    /// actions; docs/reproducing-the-study.md). Default: `study_rows` when every belief model
    /// of the sweep has `metric_rows=study_rows` (as the `study` preset does), else `t0_to_T`.
    #[arg(long, value_enum, value_name = "ROWS")]
    metric_rows: Option<Rows>,
}

/// A `--metric-rows` value.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Rows {
    /// Rows t = 0 … T.
    #[value(name = "t0_to_T")]
    T0ToT,
    /// The study's rows 0 … T−1.
    #[value(name = "study_rows")]
    StudyRows,
}

/// A `--preset` value.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// One column of a two-column paper, 3.5 in wide.
    OneColumn,
    /// The full text width of a two-column paper, 7 in wide.
    TwoColumn,
}

/// A `--by` value.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum By {
    /// One section per lockbox family.
    Family,
    /// One section per lockbox.
    Lockbox,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(page) = fit_page(&args.dirs)? {
        errln!("report: {}", page.display());
        return Ok(ExitCode::SUCCESS);
    }
    let out = match (&args.out, args.dirs.as_slice()) {
        (Some(out), _) => out.clone(),
        (None, [dir]) => default_out_dir(dir),
        (None, _) => anyhow::bail!(
            "{} results folders given: say where their combined report goes with --out DIR",
            args.dirs.len()
        ),
    };
    let metric_rows = args.metric_rows.map(|rows| match rows {
        Rows::T0ToT => MetricRows::T0ToT,
        Rows::StudyRows => MetricRows::StudyRows,
    });
    let labels = args
        .label
        .iter()
        .map(|l| parse_label(l))
        .collect::<Result<Vec<_>, _>>()?;
    let paper = match args.preset {
        None => None,
        Some(preset) => {
            let mut style = match preset {
                Preset::OneColumn => PaperStyle::ONE_COLUMN,
                Preset::TwoColumn => PaperStyle::TWO_COLUMN,
            };
            if let Some(k) = args.font_scale {
                if !(1.0..=4.0).contains(&k) {
                    anyhow::bail!(
                        "--font-scale {k}: expected 1 to 4 (below 1 the paper fonts would print under 8 pt)"
                    );
                }
                style.font_scale = k;
            }
            Some(style)
        }
    };
    let options = ReportOptions {
        breakdowns: breakdowns(&args.by),
        metric_rows,
        strategies: args
            .strategies
            .iter()
            .map(|s| s.trim().to_owned())
            .collect(),
        labels,
        paper,
        png: args.png,
        small_multiples: args.small_multiples,
        per_joint: args.per_joint,
        ..ReportOptions::default()
    };
    let dirs: Vec<&Path> = args.dirs.iter().map(PathBuf::as_path).collect();
    write_options(&dirs, &out, &options)?;
    Ok(ExitCode::SUCCESS)
}

/// The folder of `lockbox fit --out` or `--recover` redrawn in place (its fit.html or
/// recovery.html): `None` when `dirs` are sweep results. A fit folder among several is refused,
/// since a fit page draws one fit.
fn fit_page(dirs: &[PathBuf]) -> anyhow::Result<Option<PathBuf>> {
    let is_fit = |d: &PathBuf| fit_report::is_fit_folder(d) || fit_report::is_recovery_folder(d);
    match dirs {
        [dir] if fit_report::is_recovery_folder(dir) => Ok(Some(fit_report::write_recovery(
            dir,
            &FitReportOptions::default(),
        )?)),
        [dir] if fit_report::is_fit_folder(dir) => {
            Ok(Some(fit_report::write(dir, &FitReportOptions::default())?))
        }
        _ => match dirs.iter().find(|d| is_fit(d)) {
            Some(dir) => anyhow::bail!(
                "{} holds a fit (fits.csv or recovery.csv), not sweep results: report it on its own \
                 (lockbox report {})",
                dir.display(),
                dir.display()
            ),
            None => Ok(None),
        },
    }
}

/// Writes the report of `dir` into `out` and prints where it went.
pub fn write(dir: &Path, out: &Path, by: &[By]) -> anyhow::Result<()> {
    let options = ReportOptions {
        breakdowns: breakdowns(by),
        ..ReportOptions::default()
    };
    write_options(&[dir], out, &options)
}

/// The `--by` sections, each once, in the order given.
fn breakdowns(by: &[By]) -> Vec<Breakdown> {
    let mut breakdowns = Vec::new();
    for &by in by {
        let b = match by {
            By::Family => Breakdown::Family,
            By::Lockbox => Breakdown::Lockbox,
        };
        if !breakdowns.contains(&b) {
            breakdowns.push(b);
        }
    }
    breakdowns
}

/// Writes the report of `dirs` into `out` and prints where it went.
fn write_options(dirs: &[&Path], out: &Path, options: &ReportOptions) -> anyhow::Result<()> {
    // The report draws each lockbox; the library reads no layouts, so they are found here.
    let (layouts, layout_notes) = crate::draw::results_layouts(dirs);
    let options = ReportOptions {
        layouts,
        layout_notes,
        ..options.clone()
    };
    let summary = write_combined_report(dirs, out, &options)?;
    for warning in &summary.warnings {
        errln!("warning: {warning}");
    }
    if let Some(font) = &summary.png_font {
        errln!("png: every figure also as PNG, text in {font} (found on this system)");
    }
    errln!(
        "report: {} ({} figures, {} trials{})",
        summary.index_html.display(),
        summary.figures,
        summary.trials,
        if summary.failed_trials > 0 {
            format!(", {} failed trials left out", summary.failed_trials)
        } else {
            String::new()
        }
    );
    Ok(())
}
