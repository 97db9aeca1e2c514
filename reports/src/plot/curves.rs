//! Mean-per-step curves with 95% bands: one figure per metric and prior, and the grid of all.

use plotters::prelude::*;

use super::{
    draw_legend, draw_title, drawing_failed, font, legend_width, trials_label, Area, DrawResult,
};
use crate::aggregate::{Curve, CurveSet};
use crate::error::ReportError;
use crate::metric::Metric;
use crate::palette::Palette;

const LEGEND_NOTES: [&str; 3] = [
    "line: mean over trials",
    "band: 95% confidence interval",
    "of the mean (Student t)",
];

/// Height of the title and subtitle strip.
const HEADER: u32 = 58;

/// The y extent that shows every mean and band edge of `curves`, from 0 unless a band dips
/// below it (all five metrics are non-negative, so 0 is the natural floor).
pub fn value_range<'a>(curves: impl IntoIterator<Item = &'a Curve>) -> (f64, f64) {
    let mut lo = 0.0_f64;
    let mut hi = f64::NEG_INFINITY;
    for p in curves.into_iter().flat_map(|c| &c.points) {
        if p.has_mean() {
            lo = lo.min(p.lower().unwrap_or(p.mean));
            hi = hi.max(p.upper().unwrap_or(p.mean));
        }
    }
    if !hi.is_finite() || hi <= lo {
        hi = lo + 1.0;
    }
    let pad = 0.05 * (hi - lo);
    (if lo < 0.0 { lo - pad } else { lo }, hi + pad)
}

/// Consecutive runs of steps whose point passes `keep`.
pub(super) fn runs(curve: &Curve, keep: impl Fn(usize) -> bool) -> Vec<Vec<usize>> {
    let mut runs: Vec<Vec<usize>> = Vec::new();
    let mut current = Vec::new();
    for t in 0..curve.points.len() {
        if keep(t) {
            current.push(t);
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// A tick value without trailing zeros: `2`, `2.5`, `0.25`.
pub(super) fn tick_label(v: &f64) -> String {
    let text = format!("{v:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// Sizes of one chart's text and furniture, in the SVG's units: the screen figures' are CSS
/// pixels ([`PanelSizes::SCREEN`]); a paper figure's are points at print size.
#[derive(Clone, Copy, Debug)]
pub(super) struct PanelSizes {
    pub(super) caption: f64,
    pub(super) axis: f64,
    pub(super) ticks: f64,
    pub(super) margin: u32,
    pub(super) margin_right: u32,
    pub(super) x_area: u32,
    pub(super) y_area: u32,
    pub(super) stroke: u32,
    pub(super) x_labels: usize,
    pub(super) y_labels: usize,
}

impl PanelSizes {
    /// The screen figures: 12–14 px text on charts some 400–800 px wide.
    pub(super) const SCREEN: PanelSizes = PanelSizes {
        caption: 14.0,
        axis: 14.0,
        ticks: 12.0,
        margin: 8,
        margin_right: 18,
        x_area: 46,
        y_area: 66,
        stroke: 2,
        x_labels: 10,
        y_labels: 6,
    };
}

/// What one chart of curves shows.
pub(super) struct Panel<'a> {
    pub(super) caption: Option<String>,
    pub(super) curves: &'a [Curve],
    pub(super) metric: Metric,
    pub(super) max_steps: u32,
    pub(super) y: (f64, f64),
    pub(super) sizes: PanelSizes,
    /// Joint counts as fractions of N (`--per-joint`): the axis says so.
    pub(super) per_joint: bool,
}

/// Draws the bands, then the lines on top, with labelled axes, into `area`.
pub(super) fn draw_panel(area: &Area<'_>, panel: &Panel<'_>, palette: &Palette) -> DrawResult {
    let z = panel.sizes;
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(z.margin)
        .margin_right(z.margin_right)
        .x_label_area_size(z.x_area)
        .y_label_area_size(z.y_area);
    if let Some(caption) = &panel.caption {
        builder.caption(caption, font(z.caption));
    }
    let x_max = panel.max_steps.max(1) as i32;
    let mut chart = builder.build_cartesian_2d(0..x_max, panel.y.0..panel.y.1)?;
    chart
        .configure_mesh()
        .x_desc("step (actions)")
        .y_desc(panel.metric.axis_label_for(panel.per_joint))
        .axis_desc_style(font(z.axis))
        .label_style(font(z.ticks))
        .x_labels(z.x_labels)
        .y_labels(z.y_labels)
        .y_label_formatter(&tick_label)
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
        .axis_style(RGBColor(0x55, 0x55, 0x55))
        .draw()?;

    // Fainter bands when many overlap, so that the overlap does not turn into a grey wall.
    let band_alpha = (0.6 / panel.curves.len().max(1) as f64).clamp(0.08, 0.16);
    for curve in panel.curves {
        let colour = palette.style(&curve.strategy).colour;
        for run in runs(curve, |t| curve.points[t].half_width.is_some()) {
            let upper = run.iter().map(|&t| {
                let p = &curve.points[t];
                (t as i32, p.upper().unwrap_or(p.mean))
            });
            let lower = run.iter().rev().map(|&t| {
                let p = &curve.points[t];
                (t as i32, p.lower().unwrap_or(p.mean))
            });
            chart.draw_series(std::iter::once(Polygon::new(
                upper.chain(lower).collect::<Vec<_>>(),
                colour.mix(band_alpha).filled(),
            )))?;
        }
    }
    for curve in panel.curves {
        let style = palette.style(&curve.strategy);
        for run in runs(curve, |t| curve.points[t].has_mean()) {
            let points: Vec<(i32, f64)> = run
                .iter()
                .map(|&t| (t as i32, curve.points[t].mean))
                .collect();
            let line = style.colour.stroke_width(z.stroke);
            if style.dashed {
                let dash = 3 * z.stroke + 1;
                chart.draw_series(DashedLineSeries::new(points, dash, dash - 2, line))?;
            } else {
                chart.draw_series(LineSeries::new(points, line))?;
            }
        }
    }
    Ok(())
}

/// "∞ left out of the means: random 3, maxce 1" when some values were not finite, and the
/// trials without a truth, when some are.
fn excluded_note(curves: &[Curve]) -> Option<String> {
    let listed = |count: fn(&Curve) -> usize| -> Vec<String> {
        curves
            .iter()
            .filter(|c| count(c) > 0)
            .map(|c| format!("{} {}", c.strategy, count(c)))
            .collect()
    };
    let mut notes = Vec::new();
    let infinite = listed(Curve::excluded);
    if !infinite.is_empty() {
        notes.push(format!(
            "kl_truth = ∞ (truth at posterior 0) left out of the means, trial-steps per strategy: {}",
            infinite.join(", ")
        ));
    }
    let no_truth = listed(|c| c.no_truth);
    if !no_truth.is_empty() {
        notes.push(format!(
            "no truth (left out), trials per strategy: {}",
            no_truth.join(", ")
        ));
    }
    (!notes.is_empty()).then(|| notes.join(" · "))
}

/// One metric under one prior: a line per strategy, legend on the right.
pub fn metric_figure(
    figure: &str,
    set: &CurveSet,
    metric: Metric,
    prior: &str,
    palette: &Palette,
) -> Result<String, ReportError> {
    let curves = set.get(metric, prior);
    let strategies: Vec<String> = curves.iter().map(|c| c.strategy.clone()).collect();
    let legend_w = legend_width(&strategies);
    let note = excluded_note(curves);
    let (plot_w, plot_h) = (780, 430);
    let footer = if note.is_some() { 26 } else { 0 };
    let size = (plot_w + legend_w, HEADER + plot_h + footer);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            let title = format!(
                "{}: {} — {}",
                metric.column(),
                metric.title(),
                super::prior_phrase(prior)
            );
            let subtitle = format!(
                "{} · {}",
                set.scope.label(),
                trials_label(curves.iter().map(|c| c.trials))
            );
            draw_title(&root, &title, Some(&subtitle))?;
            let (_, body) = root.split_vertically(HEADER);
            let (body, foot) = body.split_vertically(plot_h);
            let (plot, legend) = body.split_horizontally(plot_w);
            let panel = Panel {
                caption: None,
                curves,
                metric,
                max_steps: set.max_steps,
                y: value_range(set.all_of(metric)),
                sizes: PanelSizes::SCREEN,
                per_joint: set.per_joint,
            };
            draw_panel(&plot, &panel, palette)?;
            draw_legend(&legend, &strategies, palette, &LEGEND_NOTES)?;
            if let Some(note) = &note {
                foot.draw(&Text::new(
                    note.clone(),
                    (12, 6),
                    font(12.0).color(&RGBColor(0x44, 0x44, 0x44)),
                ))?;
            }
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}

/// Every metric (rows) under every prior (columns), one legend; rows share their y range.
pub fn metric_grid(figure: &str, set: &CurveSet, palette: &Palette) -> Result<String, ReportError> {
    let (cell_w, cell_h) = (440, 270);
    let columns = set.priors.len().max(1) as u32;
    let rows = Metric::ALL.len() as u32;
    let legend_w = legend_width(&set.strategies);
    let size = (cell_w * columns + legend_w, HEADER + cell_h * rows);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            let counts = set
                .priors
                .iter()
                .flat_map(|p| set.get(Metric::KlTruth, p).iter().map(|c| c.trials));
            let subtitle = format!(
                "{} · mean over trials per step with 95% band · {}",
                set.scope.label(),
                trials_label(counts)
            );
            draw_title(&root, "All metrics by prior", Some(&subtitle))?;
            let (_, body) = root.split_vertically(HEADER);
            let (cells, legend) = body.split_horizontally(cell_w * columns);
            let areas = cells.split_evenly((rows as usize, columns as usize));
            for (r, metric) in Metric::ALL.into_iter().enumerate() {
                let y = value_range(set.all_of(metric));
                for (c, prior) in set.priors.iter().enumerate() {
                    let curves = set.get(metric, prior);
                    let excluded: usize = curves.iter().map(Curve::excluded).sum();
                    let no_truth: usize = curves.iter().map(|c| c.no_truth).sum();
                    let mut caption =
                        format!("{} — {}", metric.column(), super::prior_phrase(prior));
                    if excluded > 0 {
                        caption.push_str(&format!(" (∞ left out: {excluded})"));
                    }
                    if no_truth > 0 {
                        caption.push_str(&format!(" (no truth: {no_truth} trials)"));
                    }
                    let panel = Panel {
                        caption: Some(caption),
                        curves,
                        metric,
                        max_steps: set.max_steps,
                        y,
                        sizes: PanelSizes::SCREEN,
                        per_joint: set.per_joint,
                    };
                    draw_panel(&areas[r * columns as usize + c], &panel, palette)?;
                }
            }
            draw_legend(&legend, &set.strategies, palette, &LEGEND_NOTES)?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}

/// Small multiples of one metric under one prior: a panel per strategy, its line and band in
/// its colour over every other strategy's line in light grey, so that eight strategies can be
/// told apart where eight overlapping lines cannot. Panels share the y range.
pub fn small_multiples(
    figure: &str,
    set: &CurveSet,
    metric: Metric,
    prior: &str,
    palette: &Palette,
) -> Result<String, ReportError> {
    let curves = set.get(metric, prior);
    let (cell_w, cell_h) = (380, 250);
    let columns = curves.len().clamp(1, 3) as u32;
    let rows = curves.len().div_ceil(columns as usize).max(1) as u32;
    let size = (cell_w * columns, HEADER + cell_h * rows);
    let y = value_range(set.all_of(metric));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            let title = format!(
                "{}: {} — {}",
                metric.column(),
                metric.title(),
                super::prior_phrase(prior)
            );
            let subtitle = format!(
                "{} · one panel per strategy, the others in grey · {}",
                set.scope.label(),
                trials_label(curves.iter().map(|c| c.trials))
            );
            draw_title(&root, &title, Some(&subtitle))?;
            let (_, body) = root.split_vertically(HEADER);
            let areas = body.split_evenly((rows as usize, columns as usize));
            for (i, curve) in curves.iter().enumerate() {
                // The others without bands, drawn first; this strategy last, on top.
                let mut ordered: Vec<Curve> = curves
                    .iter()
                    .filter(|c| c.strategy != curve.strategy)
                    .map(|c| {
                        let mut c = c.clone();
                        for p in &mut c.points {
                            p.half_width = None;
                        }
                        c
                    })
                    .collect();
                ordered.push(curve.clone());
                let panel = Panel {
                    caption: Some(curve.strategy.clone()),
                    curves: &ordered,
                    metric,
                    max_steps: set.max_steps,
                    y,
                    sizes: PanelSizes::SCREEN,
                    per_joint: set.per_joint,
                };
                draw_panel(&areas[i], &panel, &palette.highlight(&curve.strategy))?;
            }
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}
