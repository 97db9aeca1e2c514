//! Figures for a paper: one metric under one prior, drawn at its print size.
//!
//! A screen figure is some 1,000 px wide with 12–14 px text; scaled down to a 3.5 in column its
//! text would print at about 3 pt. A paper figure is instead drawn on a canvas measured in
//! points (1 unit = 1 pt, 72 per inch) as wide as the column, its root `<svg>` sized in inches,
//! so that every font size in the file *is* its size in print: 8 pt and up (times the font
//! scale). It has no title (a paper has a caption) and its legend sits below the chart, in as
//! many columns as fit, so the chart keeps the column's whole width.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::curves::{draw_panel, value_range, Panel, PanelSizes};
use super::steps::{draw_strip, StripSizes};
use super::{anchored, drawing_failed, text_width, DrawResult};
use crate::aggregate::{CurveSet, SummaryRow};
use crate::error::ReportError;
use crate::metric::Metric;
use crate::palette::Palette;

/// The smallest font of a paper figure, in points at print size (before the font scale).
pub const MIN_PT: f64 = 8.0;

/// A paper figure's size and text scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperStyle {
    /// The figure's width in inches.
    pub width_in: f64,
    /// The chart's height over its width (the legend comes on top of that).
    pub aspect: f64,
    /// Multiplies every font size (≥ 1, so that no text prints below [`MIN_PT`]).
    pub font_scale: f64,
}

impl PaperStyle {
    /// One column of a two-column paper: 3.5 in wide.
    pub const ONE_COLUMN: PaperStyle = PaperStyle {
        width_in: 3.5,
        aspect: 0.62,
        font_scale: 1.0,
    };
    /// The full text width of a two-column paper: 7 in wide.
    pub const TWO_COLUMN: PaperStyle = PaperStyle {
        width_in: 7.0,
        aspect: 0.36,
        font_scale: 1.0,
    };

    /// The chart's text and furniture in points.
    fn sizes(&self) -> PanelSizes {
        let k = self.font_scale;
        let pt = |v: f64| (v * k).round() as u32;
        PanelSizes {
            caption: 9.0 * k,
            axis: 9.0 * k,
            ticks: MIN_PT * k,
            margin: 4,
            margin_right: 10,
            // Tick labels (8 pt) and the axis title (9 pt) below them, apart.
            x_area: pt(32.0),
            y_area: pt(34.0),
            stroke: 1,
            x_labels: if self.width_in < 5.0 { 6 } else { 10 },
            y_labels: 5,
        }
    }
}

/// One metric under one prior at print size, its legend below; an SVG document whose root is
/// sized in inches.
pub fn paper_metric_figure(
    figure: &str,
    set: &CurveSet,
    metric: Metric,
    prior: &str,
    palette: &Palette,
    style: &PaperStyle,
) -> Result<String, ReportError> {
    let curves = set.get(metric, prior);
    let strategies: Vec<String> = curves.iter().map(|c| c.strategy.clone()).collect();
    let width = (style.width_in * 72.0).round() as u32;
    let chart_h = (f64::from(width) * style.aspect).round() as u32;
    let legend_pt = MIN_PT * style.font_scale;
    let row_h = (legend_pt * 1.5).ceil() as u32;
    let swatch = (legend_pt * 1.8).ceil() as i32;
    let entry_w = strategies
        .iter()
        .map(|s| text_width(s, legend_pt) as i32 + swatch + 2 * (legend_pt as i32))
        .max()
        .unwrap_or(1)
        .max(1);
    let per_row = ((width as i32 - 8) / entry_w).max(1) as usize;
    let rows = strategies.len().div_ceil(per_row) as u32;
    let legend_h = rows * row_h + 6;
    let height = chart_h + legend_h;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            let (chart, legend) = root.split_vertically(chart_h);
            let panel = Panel {
                caption: Some(format!(
                    "{} — {}",
                    metric.column(),
                    super::prior_phrase(prior)
                )),
                curves,
                metric,
                max_steps: set.max_steps,
                y: value_range(set.all_of(metric)),
                sizes: style.sizes(),
                per_joint: set.per_joint,
            };
            draw_panel(&chart, &panel, palette)?;
            for (i, strategy) in strategies.iter().enumerate() {
                let x = 6 + (i % per_row) as i32 * entry_w;
                let y = 3 + (i / per_row) as i32 * row_h as i32 + row_h as i32 / 2;
                let s = palette.style(strategy);
                let line = s.colour.stroke_width(2);
                if s.dashed {
                    let third = swatch / 3;
                    legend.draw(&PathElement::new(vec![(x, y), (x + third - 1, y)], line))?;
                    legend.draw(&PathElement::new(
                        vec![(x + 2 * third + 1, y), (x + swatch, y)],
                        line,
                    ))?;
                } else {
                    legend.draw(&PathElement::new(vec![(x, y), (x + swatch, y)], line))?;
                }
                legend.draw(&Text::new(
                    strategy.clone(),
                    (x + swatch + 3, y),
                    anchored(legend_pt, HPos::Left, VPos::Center),
                ))?;
            }
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(in_inches(&svg, style.width_in, height))
}

/// Steps to open under one prior at print size: the strip of the screen figure (a dot per
/// trial, the median as a bar, unsolved trials counted in the "not opened" column), a row per
/// strategy, its labels in the strategies' colours; an SVG document sized in inches.
pub fn paper_steps_figure(
    figure: &str,
    prior: &str,
    rows: &[SummaryRow],
    t_max: u32,
    palette: &Palette,
    style: &PaperStyle,
) -> Result<String, ReportError> {
    let rows: Vec<&SummaryRow> = rows.iter().filter(|r| r.prior == prior).collect();
    let k = style.font_scale;
    let label_pt = MIN_PT * k;
    let sizes = StripSizes {
        caption: 9.0 * k,
        axis: 9.0 * k,
        ticks: MIN_PT * k,
        label: label_pt,
        count: MIN_PT * k,
        margin: 4,
        margin_right: 8,
        x_area: (30.0 * k).round() as u32,
        x_labels: if style.width_in < 5.0 { 6 } else { 10 },
        bar: 2,
        dots: [2, 2, 1],
        gap: (4.0 * k).round() as i32,
    };
    let label_w = rows
        .iter()
        .map(|r| {
            let label = if palette.style(&r.strategy).bound {
                format!("{} (bound)", r.strategy)
            } else {
                r.strategy.clone()
            };
            text_width(&label, label_pt)
        })
        .max()
        .unwrap_or(40)
        + 2 * sizes.gap as u32;
    // The `k/n` counts start inside the plot and run to its right: the margin holds the
    // widest whole, so "29/100" never loses its last digit at a column's width.
    let widest_count = rows
        .iter()
        .map(|r| {
            let n = r.steps_to_open.len();
            text_width(&format!("{n}/{n}"), sizes.count)
        })
        .max()
        .unwrap_or(0);
    let sizes = StripSizes {
        margin_right: sizes.margin_right.max(widest_count),
        ..sizes
    };
    let width = (style.width_in * 72.0).round() as u32;
    let row_h = (label_pt * 2.2).ceil() as u32;
    // Caption, the rows, the axis with its title, the margins.
    let height = (sizes.caption * 2.0).ceil() as u32
        + row_h * rows.len().max(1) as u32
        + sizes.x_area
        + 2 * sizes.margin;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            draw_strip(&root, prior, &rows, t_max, label_w, palette, sizes)?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(in_inches(&svg, style.width_in, height))
}

/// Sizes the root `<svg>` in inches (plotters writes pixels), keeping the point-sized viewBox.
fn in_inches(svg: &str, width_in: f64, height_pt: u32) -> String {
    let height_in = f64::from(height_pt) / 72.0;
    let Some(start) = svg.find("<svg ") else {
        return svg.to_owned();
    };
    let Some(view) = svg[start..].find("viewBox=") else {
        return svg.to_owned();
    };
    format!(
        "{}<svg width=\"{width_in}in\" height=\"{height_in:.3}in\" {}",
        &svg[..start],
        &svg[start + view..]
    )
}
