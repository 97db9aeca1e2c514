//! The fit report's figures (docs/fit-report.md): fitted parameters with their 95% intervals
//! per candidate, and the probability the best candidates gave to each recorded choice, step
//! by step.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::{
    anchored, draw_legend_heading, draw_legend_notes, draw_title, drawing_failed, font, text_width,
    Area, DrawResult,
};
use crate::error::ReportError;
use crate::palette::Palette;
use crate::stats::MeanBand;

/// The colour of degenerate fits' labels and markers (a muted red).
const DEGENERATE: RGBColor = RGBColor(0xB0, 0x30, 0x30);

/// The grey of reference lines (chance, identity).
const REFERENCE: RGBColor = RGBColor(0x70, 0x70, 0x70);

/// An estimate with its 95% interval, in the parameter's own units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The point estimate.
    pub value: f64,
    /// The interval, `None` when there is no standard error.
    pub interval: Option<(f64, f64)>,
}

/// One candidate's row of the parameter figure.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterRow {
    /// The candidate.
    pub candidate: String,
    /// β, when the candidate has one.
    pub beta: Option<Estimate>,
    /// ε, when the candidate has one.
    pub epsilon: Option<Estimate>,
    /// Whether the fit is degenerate (its intervals mean little).
    pub degenerate: bool,
}

/// `10^x` as a short tick label: `0.1`, `1`, `10`, `3.2`.
pub(super) fn power_label(x: &f64) -> String {
    significant(10f64.powf(*x))
}

/// A positive number with two significant digits and no trailing zeros.
pub(super) fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (1 - v.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{v:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// The extent of `values` on a log10 axis, padded; `(−1, 1)` when there are none.
pub(super) fn log_extent(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| *v > 0.0 && v.is_finite())
        .map(f64::log10)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = (0.08 * (hi - lo)).max(0.15);
    (lo - pad, hi + pad)
}

/// One parameter's panel: a row per candidate, the estimate a dot and its interval a whisker;
/// a degenerate fit a hollow dot in red.
fn draw_parameter_panel(
    area: &Area<'_>,
    caption: &str,
    rows: &[ParameterRow],
    pick: impl Fn(&ParameterRow) -> Option<Estimate>,
    log: bool,
    label_w: u32,
) -> DrawResult {
    let k = rows.len().max(1) as f64;
    let to_x = |v: f64| if log { v.max(1e-12).log10() } else { v };
    let x_range = if log {
        log_extent(rows.iter().filter_map(&pick).flat_map(|e| {
            let (lo, hi) = e.interval.unwrap_or((e.value, e.value));
            [e.value, lo, hi]
        }))
    } else {
        (0.0, 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(14.0))
        .margin(8)
        .margin_right(18)
        .x_label_area_size(46)
        .y_label_area_size(label_w)
        .build_cartesian_2d(x_range.0..x_range.1, -0.6..k - 0.4)?;
    let formatter = |x: &f64| {
        if log {
            power_label(x)
        } else {
            super::curves::tick_label(x)
        }
    };
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_desc(if log { "value (log scale)" } else { "value" })
        .axis_desc_style(font(14.0))
        .label_style(font(12.0))
        .x_labels(8)
        .max_light_lines(2)
        .x_label_formatter(&formatter)
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
        .axis_style(RGBColor(0x55, 0x55, 0x55))
        .draw()?;
    let (ox, oy) = area.get_base_pixel();
    for (i, row) in rows.iter().enumerate() {
        let y = k - 1.0 - i as f64;
        let colour = if row.degenerate { DEGENERATE } else { BLACK };
        let (px, py) = chart.backend_coord(&(x_range.0, y));
        let label = if row.degenerate {
            format!("{} (degenerate)", row.candidate)
        } else {
            row.candidate.clone()
        };
        area.draw(&Text::new(
            label,
            (px - ox - 8, py - oy),
            anchored(13.0, HPos::Right, VPos::Center).color(&colour),
        ))?;
        let Some(e) = pick(row) else {
            chart.draw_series(std::iter::once(Text::new(
                "no such parameter",
                (x_range.0 + 0.02 * (x_range.1 - x_range.0), y),
                anchored(12.0, HPos::Left, VPos::Center).color(&REFERENCE),
            )))?;
            continue;
        };
        let clamp = |v: f64| to_x(v).clamp(x_range.0, x_range.1);
        if let Some((lo, hi)) = e.interval {
            let whisker = colour.stroke_width(2);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(clamp(lo), y), (clamp(hi), y)],
                whisker,
            )))?;
            for end in [lo, hi] {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(clamp(end), y - 0.18), (clamp(end), y + 0.18)],
                    whisker,
                )))?;
            }
        }
        let point = (clamp(e.value), y);
        if row.degenerate {
            chart.draw_series(std::iter::once(Circle::new(
                point,
                5,
                DEGENERATE.stroke_width(2),
            )))?;
        } else {
            chart.draw_series(std::iter::once(Circle::new(point, 5, BLACK.filled())))?;
        }
    }
    Ok(())
}

/// Fitted β and ε per candidate (in the order given: best first), each with its 95% interval
/// (1.96 standard errors on the fitted scales, ln β and logit ε), on a log scale for β.
pub fn parameters_figure(figure: &str, rows: &[ParameterRow]) -> Result<String, ReportError> {
    let label_w = rows
        .iter()
        .map(|r| text_width(&format!("{} (degenerate)", r.candidate), 13.0))
        .max()
        .unwrap_or(80)
        + 24;
    let panel_w = 380 + label_w;
    let header = 58;
    let size = (2 * panel_w, header + 90 + 34 * rows.len().max(1) as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            draw_title(
                &root,
                "Fitted parameters (pooled fits)",
                Some("dot: maximum-likelihood estimate · whisker: 95% interval · red, hollow: degenerate fit"),
            )?;
            let (_, body) = root.split_vertically(header);
            let (left, right) = body.split_horizontally(panel_w);
            draw_parameter_panel(
                &left,
                "β (inverse temperature)",
                rows,
                |r| r.beta,
                true,
                label_w,
            )?;
            draw_parameter_panel(&right, "ε (lapse)", rows, |r| r.epsilon, false, label_w)?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}

/// One candidate's curve: per step (from 1) the mean probability it gave to the recorded
/// choice, over the subjects, with its 95% band.
#[derive(Clone, Debug, PartialEq)]
pub struct ChoiceCurve {
    /// The candidate.
    pub candidate: String,
    /// Point `i` is step `i + 1`.
    pub points: Vec<MeanBand>,
}

/// The legend beside the choice figure: a swatch per candidate, the chance line, notes.
fn draw_choice_legend(
    area: &Area<'_>,
    curves: &[ChoiceCurve],
    chance: Option<&str>,
    palette: &Palette,
    notes: &[&str],
) -> DrawResult {
    let x0 = 10;
    let mut y = 14;
    draw_legend_heading(area, x0, y, "candidate (by AIC)")?;
    y += 24;
    for curve in curves {
        let colour = palette.style(&curve.candidate).colour;
        area.draw(&Rectangle::new(
            [(x0, y - 7), (x0 + 30, y + 7)],
            colour.mix(0.18).filled(),
        ))?;
        area.draw(&PathElement::new(
            vec![(x0, y), (x0 + 30, y)],
            colour.stroke_width(3),
        ))?;
        area.draw(&Text::new(
            curve.candidate.clone(),
            (x0 + 40, y),
            anchored(14.0, HPos::Left, VPos::Center),
        ))?;
        y += 24;
    }
    if let Some(label) = chance {
        for (a, b) in [(0, 8), (12, 18), (22, 30)] {
            area.draw(&PathElement::new(
                vec![(x0 + a, y), (x0 + b, y)],
                REFERENCE.stroke_width(2),
            ))?;
        }
        area.draw(&Text::new(
            label.to_owned(),
            (x0 + 40, y),
            anchored(14.0, HPos::Left, VPos::Center),
        ))?;
        y += 24;
    }
    draw_legend_notes(area, x0, y + 6, notes)
}

/// The probability each candidate (at its pooled fit) gave to the recorded choice, per step:
/// the mean over subjects as a line, its 95% band shaded, and the chance level `1/N` (random's)
/// as a dashed reference when given.
pub fn choices_figure(
    figure: &str,
    curves: &[ChoiceCurve],
    chance: Option<f64>,
    subtitle: &str,
    palette: &Palette,
) -> Result<String, ReportError> {
    let chance_label = chance.map(|p| format!("random: 1/N = {}", significant(p)));
    let widest = curves
        .iter()
        .map(|c| text_width(&c.candidate, 14.0))
        .chain(chance_label.iter().map(|l| text_width(l, 14.0)))
        .max()
        .unwrap_or(0);
    let legend_w = (widest + 56).max(230);
    let size = (760 + legend_w, 480);
    let steps = curves.iter().map(|c| c.points.len()).max().unwrap_or(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            draw_title(
                &root,
                "Probability of the recorded choice, per step",
                Some(subtitle),
            )?;
            let (_, body) = root.split_vertically(58);
            let (plot, legend) = body.split_horizontally(760);
            let mut chart = ChartBuilder::on(&plot)
                .margin(8)
                .margin_right(18)
                .x_label_area_size(46)
                .y_label_area_size(66)
                .build_cartesian_2d(1..steps.max(2) as i32, 0.0..1.0)?;
            chart
                .configure_mesh()
                .x_desc("step (recorded choice, from 1)")
                .y_desc("probability of the choice")
                .axis_desc_style(font(14.0))
                .label_style(font(12.0))
                .x_labels(10)
                .y_labels(6)
                .y_label_formatter(&super::curves::tick_label)
                .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
                .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
                .axis_style(RGBColor(0x55, 0x55, 0x55))
                .draw()?;
            if let Some(p) = chance {
                chart.draw_series(DashedLineSeries::new(
                    vec![(1, p), (steps.max(2) as i32, p)],
                    7,
                    5,
                    REFERENCE.stroke_width(2),
                ))?;
            }
            for curve in curves {
                let colour = palette.style(&curve.candidate).colour;
                let banded: Vec<usize> = (0..curve.points.len())
                    .filter(|&i| curve.points[i].half_width.is_some())
                    .collect();
                for run in consecutive(&banded) {
                    let upper = run.iter().map(|&i| {
                        let p = &curve.points[i];
                        (i as i32 + 1, p.upper().unwrap_or(p.mean).min(1.0))
                    });
                    let lower = run.iter().rev().map(|&i| {
                        let p = &curve.points[i];
                        (i as i32 + 1, p.lower().unwrap_or(p.mean).max(0.0))
                    });
                    chart.draw_series(std::iter::once(Polygon::new(
                        upper.chain(lower).collect::<Vec<_>>(),
                        colour.mix(0.10).filled(),
                    )))?;
                }
            }
            for curve in curves {
                let colour = palette.style(&curve.candidate).colour;
                let with_mean: Vec<usize> = (0..curve.points.len())
                    .filter(|&i| curve.points[i].has_mean())
                    .collect();
                for run in consecutive(&with_mean) {
                    chart.draw_series(LineSeries::new(
                        run.iter()
                            .map(|&i| (i as i32 + 1, curve.points[i].mean))
                            .collect::<Vec<_>>(),
                        colour.stroke_width(2),
                    ))?;
                }
            }
            draw_choice_legend(
                &legend,
                curves,
                chance_label.as_deref(),
                palette,
                &[
                    "line: mean over subjects",
                    "band: 95% confidence interval",
                    "of the mean (Student t)",
                ],
            )?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}

/// Runs of consecutive indices in the sorted `indices`.
pub(super) fn consecutive(indices: &[usize]) -> Vec<Vec<usize>> {
    let mut runs: Vec<Vec<usize>> = Vec::new();
    for &i in indices {
        match runs.last_mut() {
            Some(run) if i > 0 && run.last() == Some(&(i - 1)) => run.push(i),
            _ => runs.push(vec![i]),
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits_and_runs() {
        assert_eq!(significant(1.0), "1");
        assert_eq!(significant(0.2), "0.2");
        assert_eq!(significant(3.16), "3.2");
        assert_eq!(significant(56.4), "56");
        assert_eq!(significant(0.0123), "0.012");
        assert_eq!(power_label(&2.0), "100");
        assert_eq!(
            consecutive(&[0, 1, 2, 5, 6, 9]),
            vec![vec![0, 1, 2], vec![5, 6], vec![9]]
        );
        let (lo, hi) = log_extent([1.0, 100.0]);
        assert!(lo < 0.0 && hi > 2.0);
    }
}
