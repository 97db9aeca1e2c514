//! The recovery page's figures (docs/fit-report.md): the confusion matrix of generating vs
//! assigned candidates as a heatmap, and true vs fitted parameters with the identity line.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::FontTransform;

use super::fit::{log_extent, power_label, significant};
use super::{
    anchored, draw_legend_heading, draw_legend_notes, draw_title, drawing_failed, font, text_width,
    DrawResult,
};
use crate::error::ReportError;
use crate::palette::Palette;

/// A confusion matrix: row `g` = generator `g`, column `a` = assigned candidate `a`.
#[derive(Clone, Debug, PartialEq)]
pub struct Confusion {
    /// The generating candidates (rows).
    pub generators: Vec<String>,
    /// The assigned candidates (columns), the generators first, in the same order.
    pub assigned: Vec<String>,
    /// `fractions[g][a]`: the fraction of generator `g`'s subjects assigned `a` (`None`: no
    /// such cell in the file, drawn as 0).
    pub fractions: Vec<Vec<Option<f64>>>,
}

/// White to the palette's blue by `fraction`.
fn heat(fraction: f64) -> RGBColor {
    let f = fraction.clamp(0.0, 1.0);
    let mix = |white: f64, full: f64| (white + (full - white) * f).round() as u8;
    RGBColor(
        mix(255.0, 0.0),
        mix(255.0, 0x72 as f64),
        mix(255.0, 0xB2 as f64),
    )
}

/// The confusion matrix as a heatmap: rows the generators, columns the assigned candidates,
/// each cell's fraction written in it (white on dark cells), the diagonal outlined.
pub fn confusion_figure(
    figure: &str,
    title: &str,
    subtitle: &str,
    confusion: &Confusion,
) -> Result<String, ReportError> {
    let cell = 64u32;
    let rows = confusion.generators.len().max(1) as u32;
    let cols = confusion.assigned.len().max(1) as u32;
    let row_label_w = confusion
        .generators
        .iter()
        .map(|g| text_width(g, 13.0))
        .max()
        .unwrap_or(60)
        + 40;
    let col_label_h = confusion
        .assigned
        .iter()
        .map(|a| text_width(a, 13.0))
        .max()
        .unwrap_or(60)
        + 30;
    let header = 58u32;
    let width = (row_label_w + cols * cell + 40).max(text_width(subtitle, 13.0) + 40);
    let height = header + col_label_h + rows * cell + 30;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            draw_title(&root, title, Some(subtitle))?;
            let x0 = row_label_w as i32;
            let y0 = (header + col_label_h) as i32;
            let c = cell as i32;
            root.draw(&Text::new(
                "assigned →",
                (x0 - 8, y0 - 10),
                anchored(12.0, HPos::Right, VPos::Bottom).color(&RGBColor(0x44, 0x44, 0x44)),
            ))?;
            root.draw(&Text::new(
                "generator ↓",
                (x0 - 8, y0 - 28),
                anchored(12.0, HPos::Right, VPos::Bottom).color(&RGBColor(0x44, 0x44, 0x44)),
            ))?;
            for (a, name) in confusion.assigned.iter().enumerate() {
                root.draw(&Text::new(
                    name.clone(),
                    (x0 + a as i32 * c + c / 2, y0 - 8),
                    font(13.0).transform(FontTransform::Rotate270).pos(
                        plotters::style::text_anchor::Pos::new(HPos::Left, VPos::Center),
                    ),
                ))?;
            }
            for (g, name) in confusion.generators.iter().enumerate() {
                let y = y0 + g as i32 * c;
                root.draw(&Text::new(
                    name.clone(),
                    (x0 - 8, y + c / 2),
                    anchored(13.0, HPos::Right, VPos::Center),
                ))?;
                for a in 0..confusion.assigned.len() {
                    let fraction = confusion.fractions[g].get(a).copied().flatten();
                    let x = x0 + a as i32 * c;
                    let f = fraction.unwrap_or(0.0);
                    root.draw(&Rectangle::new([(x, y), (x + c, y + c)], heat(f).filled()))?;
                    root.draw(&Rectangle::new(
                        [(x, y), (x + c, y + c)],
                        RGBColor(0xcc, 0xcc, 0xcc),
                    ))?;
                    let text_colour = if f > 0.55 { WHITE } else { BLACK };
                    let text = match fraction {
                        Some(f) => format!("{f:.2}"),
                        None => "–".to_owned(),
                    };
                    root.draw(&Text::new(
                        text,
                        (x + c / 2, y + c / 2),
                        anchored(13.0, HPos::Center, VPos::Center).color(&text_colour),
                    ))?;
                }
                if let Some(a) = confusion
                    .assigned
                    .iter()
                    .position(|x| x == &confusion.generators[g])
                {
                    let x = x0 + a as i32 * c;
                    root.draw(&Rectangle::new(
                        [(x + 1, y + 1), (x + c - 1, y + c - 1)],
                        BLACK.stroke_width(2),
                    ))?;
                }
            }
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}

/// One simulated subject's parameter: the generator's value and the refit's.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryPoint {
    /// The generating candidate (its colour).
    pub generator: String,
    /// The value the subject was simulated with.
    pub truth: f64,
    /// The value fitted.
    pub fitted: f64,
    /// The fitted value's 95% interval (on the scale it was fitted on), when there is a
    /// standard error.
    pub interval: Option<(f64, f64)>,
    /// Whether the refit is degenerate.
    pub degenerate: bool,
}

/// Whether values spanning `lo … hi` read better on a log scale (all positive, over more than
/// a factor of 20).
pub fn wide_range(values: impl IntoIterator<Item = f64>) -> bool {
    let (lo, hi) = values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    lo > 0.0 && hi.is_finite() && hi / lo > 20.0
}

/// True vs fitted values of one parameter, a dot per simulated subject in its generator's
/// colour with its 95% interval, hollow when the refit is degenerate; the identity line
/// dashed; both axes on a log scale when `log`.
pub fn recovery_figure(
    figure: &str,
    title: &str,
    parameter: &str,
    points: &[RecoveryPoint],
    log: bool,
    palette: &Palette,
    generators: &[String],
) -> Result<String, ReportError> {
    let to = |v: f64| if log { v.max(1e-12).log10() } else { v };
    let all = points.iter().flat_map(|p| {
        let (lo, hi) = p.interval.unwrap_or((p.fitted, p.fitted));
        [p.truth, p.fitted, lo, hi]
    });
    let (lo, hi) = if log {
        log_extent(all)
    } else {
        let (lo, hi) = all
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        if lo.is_finite() && hi > lo {
            let pad = 0.06 * (hi - lo);
            (
                (lo - pad).max(if lo >= 0.0 { 0.0 } else { lo - pad }),
                hi + pad,
            )
        } else if lo.is_finite() {
            (lo - 0.5, lo + 0.5)
        } else {
            (0.0, 1.0)
        }
    };
    let widest = generators
        .iter()
        .map(|g| text_width(g, 14.0))
        .max()
        .unwrap_or(0);
    let legend_w = (widest + 56).max(230);
    let size = (560 + legend_w, 600);
    let formatter = |x: &f64| {
        if log {
            power_label(x)
        } else {
            significant(*x)
        }
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            draw_title(
                &root,
                title,
                Some("dot: one simulated subject · whisker: 95% interval · dashed: fitted = true"),
            )?;
            let (_, body) = root.split_vertically(58);
            let (plot, legend) = body.split_horizontally(560);
            let scale = if log { " (log scale)" } else { "" };
            let mut chart = ChartBuilder::on(&plot)
                .margin(8)
                .margin_right(18)
                .x_label_area_size(46)
                .y_label_area_size(66)
                .build_cartesian_2d(lo..hi, lo..hi)?;
            chart
                .configure_mesh()
                .x_desc(format!("true {parameter}{scale}"))
                .y_desc(format!("fitted {parameter}{scale}"))
                .axis_desc_style(font(14.0))
                .label_style(font(12.0))
                .x_labels(8)
                .y_labels(8)
                .x_label_formatter(&formatter)
                .y_label_formatter(&formatter)
                .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
                .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
                .axis_style(RGBColor(0x55, 0x55, 0x55))
                .draw()?;
            chart.draw_series(DashedLineSeries::new(
                vec![(lo, lo), (hi, hi)],
                7,
                5,
                RGBColor(0x70, 0x70, 0x70).stroke_width(2),
            ))?;
            let clamp = |v: f64| to(v).clamp(lo, hi);
            for p in points {
                let colour = palette.style(&p.generator).colour;
                let x = clamp(p.truth);
                if let Some((a, b)) = p.interval {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(x, clamp(a)), (x, clamp(b))],
                        colour.mix(0.7).stroke_width(1),
                    )))?;
                }
                let at = (x, clamp(p.fitted));
                if p.degenerate {
                    chart.draw_series(std::iter::once(Circle::new(
                        at,
                        4,
                        colour.stroke_width(2),
                    )))?;
                } else {
                    chart.draw_series(std::iter::once(Circle::new(
                        at,
                        4,
                        colour.mix(0.8).filled(),
                    )))?;
                }
            }
            let x0 = 10;
            let mut y = 14;
            draw_legend_heading(&legend, x0, y, "generator")?;
            y += 24;
            for g in generators {
                legend.draw(&Circle::new(
                    (x0 + 10, y),
                    5,
                    palette.style(g).colour.filled(),
                ))?;
                legend.draw(&Text::new(
                    g.clone(),
                    (x0 + 26, y),
                    anchored(14.0, HPos::Left, VPos::Center),
                ))?;
                y += 24;
            }
            draw_legend_notes(&legend, x0, y + 6, &["hollow: degenerate refit"])?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_runs_from_white_to_blue_and_wide_ranges_are_factors_of_20() {
        assert_eq!(heat(0.0), RGBColor(255, 255, 255));
        assert_eq!(heat(1.0), RGBColor(0x00, 0x72, 0xB2));
        assert!(wide_range([0.5, 20.0]));
        assert!(!wide_range([1.0, 20.0]));
        assert!(!wide_range([0.0, 100.0]), "0 cannot go on a log scale");
    }
}
