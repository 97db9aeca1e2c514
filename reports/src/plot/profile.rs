//! Performance profiles (rliable): per prior, the fraction of trials that opened the box within
//! x steps, and that ended with a final kl_truth of at most x nats, a step line per strategy
//! with its stratified bootstrap band.

use plotters::prelude::*;

use super::curves::tick_label;
use super::{draw_legend, draw_title, drawing_failed, font, legend_width, Area, DrawResult};
use crate::compare::across::Profile;
use crate::error::ReportError;
use crate::palette::Palette;

/// One prior's two profiles.
#[derive(Clone, Debug)]
pub struct PriorProfiles {
    /// The prior.
    pub prior: String,
    /// Fraction of trials opened within x steps, per strategy.
    pub steps: Vec<Profile>,
    /// Fraction of trials whose final kl_truth is at most x nats, per strategy.
    pub kl: Vec<Profile>,
}

const HEADER: u32 = 58;

const NOTES: [&str; 4] = [
    "line: fraction of trials, each",
    "lockbox weighing the same",
    "band: 95% stratified bootstrap",
    "(trials resampled within boxes)",
];

/// A profile as a step function: it holds its value until the next threshold.
fn steps_of(xs: &[f64], ys: impl Iterator<Item = f64>) -> Vec<(f64, f64)> {
    let ys: Vec<f64> = ys.collect();
    let mut points = Vec::with_capacity(2 * xs.len());
    for (k, (&x, &y)) in xs.iter().zip(&ys).enumerate() {
        if k > 0 {
            points.push((x, ys[k - 1]));
        }
        points.push((x, y));
    }
    points
}

fn draw_profiles(
    area: &Area<'_>,
    caption: &str,
    x_desc: &str,
    profiles: &[Profile],
    palette: &Palette,
) -> DrawResult {
    let x_max = profiles
        .iter()
        .filter_map(|p| p.thresholds.last())
        .copied()
        .fold(1.0_f64, f64::max);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_right(18)
        .x_label_area_size(46)
        .y_label_area_size(66)
        .caption(caption, font(14.0))
        .build_cartesian_2d(0.0..x_max, 0.0..1.02)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("fraction of trials")
        .axis_desc_style(font(14.0))
        .label_style(font(12.0))
        .x_labels(10)
        .y_labels(6)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
        .axis_style(RGBColor(0x55, 0x55, 0x55))
        .draw()?;
    let alpha = (0.6 / profiles.len().max(1) as f64).clamp(0.08, 0.16);
    for p in profiles {
        let colour = palette.style(&p.strategy).colour;
        let upper = steps_of(&p.thresholds, p.band.iter().map(|b| b.1));
        let lower = steps_of(&p.thresholds, p.band.iter().map(|b| b.0));
        let polygon: Vec<(f64, f64)> = upper.into_iter().chain(lower.into_iter().rev()).collect();
        chart.draw_series(std::iter::once(Polygon::new(
            polygon,
            colour.mix(alpha).filled(),
        )))?;
    }
    for p in profiles {
        let style = palette.style(&p.strategy);
        let points = steps_of(&p.thresholds, p.fraction.iter().copied());
        let line = style.colour.stroke_width(2);
        if style.dashed {
            chart.draw_series(DashedLineSeries::new(points, 7, 5, line))?;
        } else {
            chart.draw_series(LineSeries::new(points, line))?;
        }
    }
    Ok(())
}

/// The profiles of every prior (columns): steps to open (top row), final kl_truth (bottom).
pub fn profile_figure(
    figure: &str,
    scope: &str,
    priors: &[PriorProfiles],
    strategies: &[String],
    palette: &Palette,
) -> Result<String, ReportError> {
    let (cell_w, cell_h) = (440, 300);
    let columns = priors.len().max(1) as u32;
    let legend_w = legend_width(strategies);
    let size = (cell_w * columns + legend_w, HEADER + 2 * cell_h);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            let subtitle = format!(
                "{scope} · higher and further left is better · the oracle and other bounds are not drawn"
            );
            draw_title(&root, "Performance profiles", Some(&subtitle))?;
            let (_, body) = root.split_vertically(HEADER);
            let (cells, legend) = body.split_horizontally(cell_w * columns);
            let areas = cells.split_evenly((2, columns as usize));
            for (c, p) in priors.iter().enumerate() {
                draw_profiles(
                    &areas[c],
                    &format!("opened within x steps — prior {}", p.prior),
                    "x (steps)",
                    &p.steps,
                    palette,
                )?;
                draw_profiles(
                    &areas[columns as usize + c],
                    &format!("final kl_truth at most x — prior {}", p.prior),
                    "x (nats)",
                    &p.kl,
                    palette,
                )?;
            }
            draw_legend(&legend, strategies, palette, &NOTES)?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}
