//! SVG figures through plotters' SVG backend: text stays `<text>`, no fonts are needed.
//!
//! Each function returns a complete SVG document as a string; nothing here touches files.

mod curves;
pub mod design;
pub mod fit;
mod paper;
pub mod profile;
pub mod recovery;
mod steps;
mod tradeoff;

pub use curves::{metric_figure, metric_grid, small_multiples, value_range};
pub use paper::{paper_metric_figure, paper_steps_figure, PaperStyle, MIN_PT};
pub use steps::steps_figure;
pub use tradeoff::tradeoff_figure;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::ReportError;
use crate::palette::Palette;

/// Our drawing area: plotters' SVG backend writing into a string.
type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// What drawing on an [`Area`] returns (the SVG backend's error is `std::io::Error`).
type DrawResult = Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// A text style of `px` CSS pixels (plotters' SVG backend writes `size / 1.24` as font-size).
fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", px * 1.24).into_font()).color(&BLACK)
}

/// A text style anchored at `h`, `v`.
fn anchored(px: f64, h: HPos, v: VPos) -> TextStyle<'static> {
    font(px).pos(Pos::new(h, v))
}

/// Width in pixels that text of `px` will take in a browser's sans-serif (DejaVu Sans is the
/// widest common one at ≈ 0.6 em per character; plotters' own guess is narrower).
/// "prior NAME", or the name alone when it already says it is a prior: a prior relabelled
/// "Uniform prior" is titled "Uniform prior", not "prior Uniform prior".
pub fn prior_phrase(prior: &str) -> String {
    if prior
        .to_lowercase()
        .split_whitespace()
        .any(|w| w == "prior")
    {
        prior.to_owned()
    } else {
        format!("prior {prior}")
    }
}

fn text_width(text: &str, px: f64) -> u32 {
    (text.chars().count() as f64 * px * 0.6).ceil() as u32
}

/// Turns plotters' error into ours, naming the figure.
fn drawing_failed(figure: &str, e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot {
        figure: figure.to_owned(),
        message: e.to_string(),
    }
}

/// Font size of legend entries in pixels.
const LEGEND_PX: f64 = 14.0;

/// Width of a legend column for these strategies (the notes need at least 190 px).
fn legend_width(strategies: &[String]) -> u32 {
    let widest = strategies
        .iter()
        .map(|s| text_width(s, LEGEND_PX))
        .max()
        .unwrap_or(0);
    (widest + 56).max(190)
}

/// Draws a curve legend at the top of `area`: one entry per strategy (band swatch, line, name),
/// then a note on what line and band mean. It lives beside the plot, never over the lines.
fn draw_legend(
    area: &Area<'_>,
    strategies: &[String],
    palette: &Palette,
    notes: &[&str],
) -> DrawResult {
    let x0 = 10;
    let mut y = 14;
    draw_legend_heading(area, x0, y, "strategy")?;
    y += 24;
    for strategy in strategies {
        let style = palette.style(strategy);
        area.draw(&Rectangle::new(
            [(x0, y - 7), (x0 + 30, y + 7)],
            style.colour.mix(0.18).filled(),
        ))?;
        let line = style.colour.stroke_width(3);
        if style.dashed {
            area.draw(&PathElement::new(vec![(x0, y), (x0 + 8, y)], line))?;
            area.draw(&PathElement::new(vec![(x0 + 12, y), (x0 + 18, y)], line))?;
            area.draw(&PathElement::new(vec![(x0 + 22, y), (x0 + 30, y)], line))?;
        } else {
            area.draw(&PathElement::new(vec![(x0, y), (x0 + 30, y)], line))?;
        }
        // The curves are learning metrics, on which a bound is a policy like the others: its
        // plain name (it is labelled a bound only for steps to open).
        area.draw(&Text::new(
            strategy.clone(),
            (x0 + 40, y),
            anchored(LEGEND_PX, HPos::Left, VPos::Center),
        ))?;
        y += 24;
    }
    draw_legend_notes(area, x0, y + 6, notes)
}

/// A legend's grey heading (what its entries are) at `y`.
pub(crate) fn draw_legend_heading(area: &Area<'_>, x0: i32, y: i32, heading: &str) -> DrawResult {
    area.draw(&Text::new(
        heading.to_owned(),
        (x0, y),
        anchored(LEGEND_PX, HPos::Left, VPos::Center).color(&RGBColor(0x44, 0x44, 0x44)),
    ))?;
    Ok(())
}

/// The grey notes under a legend, from `y` down.
pub(crate) fn draw_legend_notes(
    area: &Area<'_>,
    x0: i32,
    mut y: i32,
    notes: &[&str],
) -> DrawResult {
    for note in notes {
        area.draw(&Text::new(
            note.to_string(),
            (x0, y),
            anchored(12.0, HPos::Left, VPos::Center).color(&RGBColor(0x44, 0x44, 0x44)),
        ))?;
        y += 18;
    }
    Ok(())
}

/// The figure title, centred at the top of `area`.
fn draw_title(area: &Area<'_>, title: &str, subtitle: Option<&str>) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    area.draw(&Text::new(
        title.to_owned(),
        (w as i32 / 2, 8),
        anchored(17.0, HPos::Center, VPos::Top),
    ))?;
    if let Some(sub) = subtitle {
        area.draw(&Text::new(
            sub.to_owned(),
            (w as i32 / 2, 32),
            anchored(13.0, HPos::Center, VPos::Top).color(&RGBColor(0x44, 0x44, 0x44)),
        ))?;
    }
    Ok(())
}

/// "n = 10" or "n = 8–10" for trials per strategy.
fn trials_label(counts: impl IntoIterator<Item = usize>) -> String {
    let counts: Vec<usize> = counts.into_iter().collect();
    let lo = counts.iter().min().copied().unwrap_or(0);
    let hi = counts.iter().max().copied().unwrap_or(0);
    if lo == hi {
        format!("n = {lo} trials per strategy")
    } else {
        format!("n = {lo}–{hi} trials per strategy")
    }
}

#[cfg(test)]
mod tests {
    use super::prior_phrase;

    #[test]
    fn a_prior_is_named_a_prior_once() {
        assert_eq!(prior_phrase("uniform"), "prior uniform");
        assert_eq!(prior_phrase("Uniform prior"), "Uniform prior");
        assert_eq!(prior_phrase("prior_rbf"), "prior prior_rbf");
        assert_eq!(prior_phrase("Prior of the study"), "Prior of the study");
    }
}
