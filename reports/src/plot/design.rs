//! The design page's figure (docs/fitting.md, "Planning an experiment"): held-out recovery
//! against actions per subject, one line per design, each point with its 95% interval.

use plotters::prelude::*;

use super::curves::tick_label;
use super::{
    anchored, draw_legend_heading, draw_legend_notes, draw_title, drawing_failed, font,
    legend_width, DrawResult,
};
use crate::error::ReportError;
use crate::palette::Palette;
use plotters::style::text_anchor::{HPos, VPos};

/// One design's curve: `(actions, recovery, lower, upper)` per point, by actions.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryCurve {
    /// The design's name (its colour and legend entry).
    pub design: String,
    /// The points.
    pub points: Vec<(usize, f64, f64, f64)>,
}

const LEGEND_NOTES: [&str; 3] = [
    "line: subjects assigned",
    "their generator (AIC)",
    "bar: 95% Wilson interval",
];

/// Recovery (0 … 1) against actions per subject for each of `curves`, with the chance level
/// `1/K` dashed.
pub fn recovery_curve_figure(
    figure: &str,
    subtitle: &str,
    curves: &[RecoveryCurve],
    chance: f64,
) -> Result<String, ReportError> {
    let names: Vec<String> = curves.iter().map(|c| c.design.clone()).collect();
    let palette = Palette::new(&names, &[]);
    let legend_w = legend_width(&names);
    let (plot_w, plot_h, header) = (720u32, 420u32, 58u32);
    let max_x = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (plot_w + legend_w, header + plot_h))
            .into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            draw_title(
                &root,
                "Recovery against actions per subject",
                Some(subtitle),
            )?;
            let (_, body) = root.split_vertically(header);
            let (plot, legend) = body.split_horizontally(plot_w);
            let mut chart = ChartBuilder::on(&plot)
                .margin(8)
                .margin_right(18)
                .x_label_area_size(46)
                .y_label_area_size(66)
                .build_cartesian_2d(0.0..max_x * 1.05, 0.0..1.0)?;
            chart
                .configure_mesh()
                .x_desc("actions per subject")
                .y_desc("fraction assigned their generator")
                .axis_desc_style(font(14.0))
                .label_style(font(12.0))
                .x_label_formatter(&tick_label)
                .y_label_formatter(&tick_label)
                .light_line_style(RGBColor(0xee, 0xee, 0xee))
                .draw()?;
            let grey = RGBColor(0x88, 0x88, 0x88);
            for x in (0..40).map(|i| i as f64 * max_x * 1.05 / 40.0) {
                let x1 = x + max_x * 1.05 / 80.0;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, chance), (x1, chance)],
                    grey.stroke_width(1),
                )))?;
            }
            for c in curves {
                let colour = palette.style(&c.design).colour;
                let line: Vec<(f64, f64)> = c.points.iter().map(|p| (p.0 as f64, p.1)).collect();
                chart.draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?;
                chart.draw_series(
                    line.iter()
                        .map(|&(x, y)| Circle::new((x, y), 4, colour.filled())),
                )?;
                for p in &c.points {
                    let x = p.0 as f64;
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(x, p.2), (x, p.3)],
                        colour.stroke_width(1),
                    )))?;
                }
            }
            let mut notes: Vec<String> = LEGEND_NOTES.iter().map(|s| s.to_string()).collect();
            notes.push(format!("dashed: chance, {chance:.3}"));
            let notes: Vec<&str> = notes.iter().map(String::as_str).collect();
            let mut y = 14;
            draw_legend_heading(&legend, 10, y, "design")?;
            y += 24;
            for name in &names {
                let colour = palette.style(name).colour;
                legend.draw(&PathElement::new(
                    vec![(10, y), (40, y)],
                    colour.stroke_width(3),
                ))?;
                legend.draw(&Text::new(
                    name.clone(),
                    (50, y),
                    anchored(14.0, HPos::Left, VPos::Center),
                ))?;
                y += 24;
            }
            draw_legend_notes(&legend, 10, y + 6, &notes)?;
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}
