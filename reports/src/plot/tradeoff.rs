//! Opening against learning: every policy under a prior as one point, its success rate across
//! and its mean final `kl_truth` up (lower is better), so a weight sweep of the planner (each
//! weight a policy of its own, `plan(weight=…)`) draws the trade-off between the two as a
//! curve of points beside the other strategies.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::{
    anchored, draw_legend, draw_title, drawing_failed, font, legend_width, Area, DrawResult,
};
use crate::aggregate::SummaryRow;
use crate::error::ReportError;
use crate::palette::Palette;

/// Space for the title and subtitle.
const HEADER: u32 = 58;

/// What the legend's colours mean here.
const LEGEND_NOTES: [&str; 2] = ["a point: all trials of a", "policy under the prior"];

/// The trade-off figure of `rows` (the summary rows of a scope), one panel per prior; `None`
/// when no row has both a success rate and a finite mean `kl_truth` (trials without the truth).
pub fn tradeoff_figure(
    figure: &str,
    scope: &str,
    priors: &[String],
    rows: &[SummaryRow],
    palette: &Palette,
) -> Result<Option<String>, ReportError> {
    let points: Vec<(&SummaryRow, f64, f64)> = rows
        .iter()
        .filter_map(|r| {
            let success = r.success_rate()?;
            r.final_kl
                .mean
                .is_finite()
                .then_some((r, 100.0 * success, r.final_kl.mean))
        })
        .collect();
    if points.is_empty() {
        return Ok(None);
    }
    let top = points.iter().map(|p| p.2).fold(0.0, f64::max) * 1.08 + 0.1;
    // The success axis starts at the lowest rate's ten below it, so that the points spread.
    let lowest = points.iter().map(|p| p.1).fold(100.0, f64::min);
    let left = (10.0 * ((lowest - 5.0) / 10.0).floor()).max(0.0);
    let mut strategies: Vec<String> = Vec::new();
    for (row, _, _) in &points {
        if !strategies.contains(&row.strategy) {
            strategies.push(row.strategy.clone());
        }
    }
    let legend_w = legend_width(&strategies);
    let (panel_w, panel_h) = (520, 460);
    let panels_w = panel_w * priors.len().max(1) as u32;
    let size = (panels_w + legend_w, HEADER + panel_h);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            let subtitle = format!(
                "{scope} · a point per policy: success rate and mean final kl_truth \
                 (down and right is better)"
            );
            draw_title(&root, "Opening against learning", Some(&subtitle))?;
            let (_, body) = root.split_vertically(HEADER);
            let (body, legend) = body.split_horizontally(panels_w);
            let panels = body.split_evenly((1, priors.len().max(1)));
            for (prior, area) in priors.iter().zip(&panels) {
                let mine: Vec<_> = points.iter().filter(|p| &p.0.prior == prior).collect();
                draw_panel(area, prior, &mine, (left, top), palette)?;
            }
            draw_legend(&legend, &strategies, palette, &LEGEND_NOTES)?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(Some(svg))
}

/// One prior's points, each labelled with its policy.
fn draw_panel(
    area: &Area<'_>,
    prior: &str,
    points: &[&(&SummaryRow, f64, f64)],
    (left, top): (f64, f64),
    palette: &Palette,
) -> DrawResult {
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_right(24)
        .caption(format!("prior {prior}"), font(14.0))
        .x_label_area_size(46)
        .y_label_area_size(56)
        .build_cartesian_2d(left..105.0, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("success rate (%)")
        .y_desc("mean final kl_truth (nats)")
        .axis_desc_style(font(14.0))
        .label_style(font(12.0))
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
        .axis_style(RGBColor(0x55, 0x55, 0x55))
        .draw()?;
    for (i, (row, x, y)) in points.iter().map(|p| **p).enumerate() {
        let colour = palette.style(&row.strategy).colour;
        // Labels alternate above and below their point so that neighbours stay apart; on the
        // right half they end at their point.
        let (dy, v) = if i % 2 == 0 {
            (-8, VPos::Bottom)
        } else {
            (8, VPos::Top)
        };
        let (dx, h) = if x > (left + 105.0) / 2.0 {
            (-7, HPos::Right)
        } else {
            (7, HPos::Left)
        };
        chart.draw_series(std::iter::once(
            EmptyElement::at((x, y))
                + Circle::new((0, 0), 5, colour.filled())
                + Text::new(label(row), (dx, dy), anchored(12.0, h, v)),
        ))?;
    }
    Ok(())
}

/// A point's label: its policy, and its belief model in a folder with a model axis (where the
/// pooled rows of one policy are one per model).
fn label(row: &SummaryRow) -> String {
    match &row.model {
        Some(model) => format!("{} ({model})", row.strategy),
        None => row.strategy.clone(),
    }
}
