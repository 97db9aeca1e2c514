//! Steps to open: every trial as a dot per strategy and prior, unsolved ones in their own
//! "not opened" column with a count, and the median (unsolved counted as +∞) as a bar.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::{anchored, draw_title, drawing_failed, font, text_width, Area, DrawResult};
use crate::aggregate::SummaryRow;
use crate::error::ReportError;
use crate::palette::Palette;
use crate::stats::MedianSteps;

/// Row height per strategy in pixels.
const ROW_PX: u32 = 40;

/// Sizes of one strip panel's text and furniture, in the SVG's units: the screen figure's are
/// CSS pixels, a paper figure's points at print size.
#[derive(Clone, Copy, Debug)]
pub(super) struct StripSizes {
    pub(super) caption: f64,
    pub(super) axis: f64,
    pub(super) ticks: f64,
    /// The strategy labels.
    pub(super) label: f64,
    /// The `k/n` counts.
    pub(super) count: f64,
    pub(super) margin: u32,
    pub(super) margin_right: u32,
    pub(super) x_area: u32,
    pub(super) x_labels: usize,
    /// The median bar's width.
    pub(super) bar: u32,
    /// The dots' radius with at most 30, 100 and more trials in a row.
    pub(super) dots: [i32; 3],
    /// Space between the axis and "not opened" below it, and between a label and its row.
    pub(super) gap: i32,
}

impl StripSizes {
    /// The screen figure: 12–14 px text.
    pub(super) const SCREEN: StripSizes = StripSizes {
        caption: 14.0,
        axis: 14.0,
        ticks: 12.0,
        label: 14.0,
        count: 13.0,
        margin: 8,
        margin_right: 14,
        x_area: 46,
        x_labels: 10,
        bar: 3,
        dots: [4, 3, 2],
        gap: 8,
    };
}

/// Point `i` of the R2 low-discrepancy sequence in [0, 1)²: deterministic jitter that spreads
/// points evenly in both directions, so the same data always gives the same figure.
fn jitter(i: usize) -> (f64, f64) {
    let i = i as f64;
    (
        (0.5 + i * 0.754_877_666_246_692_7).fract(),
        (0.5 + i * 0.569_840_290_998_053_2).fract(),
    )
}

/// Where the "not opened" column sits after the last step `t_max`.
struct Columns {
    t_max: f64,
    /// Start of the grey "not opened" region.
    region: f64,
    /// Centre of its dots.
    dots: f64,
    /// Where the count is written.
    count: f64,
    /// Right end of the axis.
    end: f64,
}

impl Columns {
    fn new(t_max: u32) -> Columns {
        let t = f64::from(t_max.max(1));
        let gap = (0.06 * t).max(1.0);
        let width = (0.4 * t).max(4.0);
        Columns {
            t_max: t,
            region: t + gap,
            dots: t + gap + 0.32 * width,
            count: t + gap + 0.66 * width,
            end: t + gap + width,
        }
    }
}

/// One prior's panel: a row per strategy.
pub(super) fn draw_strip(
    area: &Area<'_>,
    prior: &str,
    rows: &[&SummaryRow],
    t_max: u32,
    label_w: u32,
    palette: &Palette,
    z: StripSizes,
) -> DrawResult {
    let cols = Columns::new(t_max);
    let k = rows.len().max(1) as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(super::prior_phrase(prior), font(z.caption))
        .margin(z.margin)
        .margin_right(z.margin_right)
        .x_label_area_size(z.x_area)
        .y_label_area_size(label_w)
        .build_cartesian_2d(-0.5..cols.end, -0.6..k - 0.4)?;
    let t_max_f = cols.t_max;
    let x_labels = |x: &f64| {
        if *x <= t_max_f + 1e-9 && *x >= -1e-9 {
            format!("{}", x.round() as i64)
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_desc("steps to open (actions)")
        .axis_desc_style(font(z.axis))
        .label_style(font(z.ticks))
        .x_labels(z.x_labels)
        .x_label_formatter(&x_labels)
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(RGBColor(0xf2, 0xf2, 0xf2))
        .axis_style(RGBColor(0x55, 0x55, 0x55))
        .draw()?;
    // The grey region hides the grid lines that mean nothing past the last step.
    chart.draw_series(std::iter::once(Rectangle::new(
        [(cols.region, -0.6), (cols.end, k - 0.4)],
        RGBColor(0xf0, 0xf0, 0xf0).filled(),
    )))?;
    let root = area.clone();
    let (label_x, label_y) = chart.backend_coord(&(cols.dots, -0.6));
    let (ox, oy) = area.get_base_pixel();
    root.draw(&Text::new(
        "not opened",
        (label_x - ox, label_y - oy + z.gap),
        anchored(z.ticks, HPos::Center, VPos::Top),
    ))?;

    for (i, row) in rows.iter().enumerate() {
        let y = k - 1.0 - i as f64;
        let style = palette.style(&row.strategy);
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-0.5, y), (cols.end, y)],
            RGBColor(0xe4, 0xe4, 0xe4),
        )))?;
        let dot = style.colour.mix(0.7).filled();
        // Smaller dots where many trials share a row, so that the strip stays readable.
        let radius = match row.steps_to_open.len() {
            0..=30 => z.dots[0],
            31..=100 => z.dots[1],
            _ => z.dots[2],
        };
        let mut unsolved = 0usize;
        let dots: Vec<(f64, f64)> = row
            .steps_to_open
            .iter()
            .enumerate()
            .map(|(j, s)| {
                let (jx, jy) = jitter(j);
                let dy = 0.7 * (jy - 0.5);
                match s {
                    Some(s) => (f64::from(*s), y + dy),
                    None => {
                        unsolved += 1;
                        let dx = 0.8 * (cols.count - cols.region) * (jx - 0.5);
                        (cols.dots + dx, y + dy)
                    }
                }
            })
            .collect();
        chart.draw_series(dots.into_iter().map(|p| Circle::new(p, radius, dot)))?;
        let median = match row.median_steps {
            Some(MedianSteps::Steps(m)) => Some(m),
            Some(MedianSteps::NotOpened) => Some(cols.dots),
            None => None,
        };
        if let Some(m) = median {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(m, y - 0.4), (m, y + 0.4)],
                BLACK.stroke_width(z.bar),
            )))?;
        }
        chart.draw_series(std::iter::once(Text::new(
            format!("{unsolved}/{}", row.steps_to_open.len()),
            (cols.count, y),
            anchored(z.count, HPos::Left, VPos::Center),
        )))?;
        let (px, py) = chart.backend_coord(&(-0.5, y));
        let label = if style.bound {
            format!("{} (bound)", row.strategy)
        } else {
            row.strategy.clone()
        };
        root.draw(&Text::new(
            label,
            (px - ox - z.gap, py - oy),
            anchored(z.label, HPos::Right, VPos::Center).color(&style.colour),
        ))?;
    }
    Ok(())
}

/// Steps to open per strategy, one panel per prior (two panels to a row).
pub fn steps_figure(
    figure: &str,
    scope_label: &str,
    priors: &[String],
    rows: &[SummaryRow],
    t_max: u32,
    palette: &Palette,
) -> Result<String, ReportError> {
    let per_prior: Vec<(&String, Vec<&SummaryRow>)> = priors
        .iter()
        .map(|p| (p, rows.iter().filter(|r| &r.prior == p).collect()))
        .collect();
    let label_w = rows
        .iter()
        .map(|r| text_width(&format!("{} (bound)", r.strategy), 14.0))
        .max()
        .unwrap_or(60)
        + 20;
    let most = per_prior.iter().map(|(_, r)| r.len()).max().unwrap_or(1) as u32;
    let panel_w = 480 + label_w;
    let panel_h = 100 + ROW_PX * most;
    let columns = per_prior.len().clamp(1, 2) as u32;
    let panel_rows = (per_prior.len() as u32).div_ceil(columns).max(1);
    let header = 58;
    let size = (panel_w * columns, header + panel_h * panel_rows);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let draw = || -> DrawResult {
            root.fill(&WHITE)?;
            draw_title(
                &root,
                &format!("Steps to open — {scope_label}"),
                Some("dot: one trial (spread vertically) · bar: median, unsolved counted as +∞ · k/n: trials not opened"),
            )?;
            let (_, body) = root.split_vertically(header);
            let areas = body.split_evenly((panel_rows as usize, columns as usize));
            for ((prior, rows), area) in per_prior.iter().zip(&areas) {
                draw_strip(
                    area,
                    prior,
                    rows,
                    t_max,
                    label_w,
                    palette,
                    StripSizes::SCREEN,
                )?;
            }
            root.present()
        };
        draw().map_err(|e| drawing_failed(figure, e))?;
    }
    Ok(svg)
}
