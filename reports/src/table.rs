//! The summary table of the page: rows grouped by prior, every number with its 95% interval,
//! and the marks of [`crate::compare::marks`] (best, or tied with the best).

use std::fmt::Write as _;

use crate::aggregate::SummaryRow;
use crate::compare::marks::{Mark, MEAN_DECIMALS};
use crate::html::escape;
use crate::palette::Palette;
use crate::stats::{MeanBand, MedianSteps};

/// A strategy's name after its colour swatch, as every table of the page shows it.
pub(crate) fn swatched(palette: &Palette, name: &str) -> String {
    format!(
        "<span class=\"swatch\" style=\"background:{}\"></span>{}",
        palette.style(name).css(),
        escape(name)
    )
}

/// The class attribute of a marked cell.
fn mark_class(mark: Mark) -> &'static str {
    match mark {
        Mark::Best => " class=\"best\"",
        Mark::Tied => " class=\"tied\"",
        Mark::Plain => "",
    }
}

/// A number of steps as the table shows it: whole, or to one decimal; `∞` for `+∞`.
fn steps_text(v: f64) -> String {
    if v.is_infinite() {
        "∞".into()
    } else if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// A mean's cell: value and its ±half-width; `∞` when any trial's value was infinite; "no
/// truth" when no trial has the value because the truth was unknown.
fn mean_cell(band: &MeanBand, mark: Mark, no_truth: usize) -> String {
    let class = mark_class(mark);
    if !band.has_mean() && band.excluded == 0 && no_truth > 0 {
        return format!(
            "<td title=\"the truth of these {no_truth} trials is unknown, so this metric is empty\">no truth</td>"
        );
    }
    let without = if no_truth > 0 {
        format!(
            " <span class=\"dim\" title=\"{no_truth} trials have no truth and are left out\">({no_truth} no truth)</span>"
        )
    } else {
        String::new()
    };
    if band.excluded > 0 {
        let total = band.n + band.excluded;
        let finite = if band.has_mean() {
            format!("; the other {} average {:.2}", band.n, band.mean)
        } else {
            String::new()
        };
        return format!(
            "<td title=\"{} of {total} trials end with kl_truth = ∞{finite}\">∞ <span class=\"dim\">({}/{total})</span>{without}</td>",
            band.excluded, band.excluded
        );
    }
    if !band.has_mean() {
        return "<td>–</td>".into();
    }
    let decimals = MEAN_DECIMALS as usize;
    let (half, tip) = match band.half_width {
        Some(h) => (
            format!(" <span class=\"dim\">±{h:.decimals$}</span>"),
            format!(
                "mean {:.4} ± {:.4} (95% confidence interval, Student t, n = {})",
                band.mean, h, band.n
            ),
        ),
        None => (
            String::new(),
            format!("mean {:.4} (n = 1, no interval)", band.mean),
        ),
    };
    format!(
        "<td{class} title=\"{tip}\">{:.decimals$}{half}{without}</td>",
        band.mean
    )
}

/// The success cell: rate, Wilson interval, counts.
fn success_text(r: &SummaryRow) -> String {
    match (r.success_rate(), r.success_interval) {
        (Some(s), Some((lo, hi))) => format!(
            "{:.0}% <span class=\"dim\">[{:.0}–{:.0}] ({}/{})</span>",
            100.0 * s,
            100.0 * lo,
            100.0 * hi,
            r.solved,
            r.finished
        ),
        _ => "–".into(),
    }
}

/// The median cell: median and its bootstrap interval.
fn median_text(r: &SummaryRow) -> String {
    let median = match r.median_steps {
        Some(MedianSteps::NotOpened) => "not opened".to_owned(),
        Some(m) => steps_text(m.value()),
        None => return "–".into(),
    };
    match r.median_interval {
        // Every resample "not opened": the interval says no more than the median.
        Some((lo, _)) if lo.is_infinite() => median,
        Some((lo, hi)) => format!(
            "{median} <span class=\"dim\">[{}–{}]</span>",
            steps_text(lo),
            steps_text(hi)
        ),
        None => median,
    }
}

/// The summary table, rows grouped by prior, marked cells as [`crate::compare::marks`] set
/// them; `joints` is the unit of the joint counts (`joints`, or `fraction of joints`).
pub fn summary_table(rows: &[SummaryRow], palette: &Palette, joints: &str) -> String {
    // A table comparing belief models has a model column after the strategy's.
    let with_model = rows.iter().any(|r| r.model.is_some());
    let (model_head, columns) = if with_model {
        ("<th class=\"name\">model</th>", 8)
    } else {
        ("", 7)
    };
    let mut html = format!(
        "<table class=\"summary\">\n<thead><tr><th class=\"name\">strategy</th>{model_head}<th>trials</th>\
         <th>success rate<br><span class=\"dim\">[95% Wilson]</span></th>\
         <th>median steps to open<br><span class=\"dim\">[95% bootstrap]</span></th>\
         <th>final KL<br>(nats)</th><th>final correct<br>({joints})</th>\
         <th>final classified<br>({joints})</th></tr></thead>\n<tbody>\n",
    );
    let mut priors: Vec<&str> = Vec::new();
    for r in rows {
        if !priors.contains(&r.prior.as_str()) {
            priors.push(&r.prior);
        }
    }
    for prior in priors {
        let _ = writeln!(
            html,
            "<tr class=\"prior\"><th colspan=\"{columns}\">prior {}</th></tr>",
            escape(prior)
        );
        for r in rows.iter().filter(|r| r.prior == prior) {
            let style = palette.style(&r.strategy);
            // A bound is labelled, and set apart, on the steps-to-open columns only.
            let steps_class = |mark: Mark| {
                if mark != Mark::Plain {
                    mark_class(mark)
                } else if style.bound {
                    " class=\"bound\" title=\"a bound: given the ground truth, not ranked on steps to open\""
                } else {
                    ""
                }
            };
            let bound_label = if style.bound {
                " <span class=\"dim\">(bound)</span>"
            } else {
                ""
            };
            let trials = if r.failed > 0 {
                format!(
                    "{} <span class=\"dim\">(+{} failed)</span>",
                    r.finished, r.failed
                )
            } else {
                r.finished.to_string()
            };
            let _ = writeln!(
                html,
                "<tr><td class=\"name\">{}</td>{}\
                 <td>{trials}</td><td{}>{}{bound_label}</td><td{}>{}{bound_label}</td>{}{}{}</tr>",
                swatched(palette, &r.strategy),
                match &r.model {
                    Some(m) => format!("<td class=\"name\">{}</td>", escape(m)),
                    None => String::new(),
                },
                steps_class(r.marks.success),
                success_text(r),
                steps_class(r.marks.median),
                median_text(r),
                mean_cell(&r.final_kl, r.marks.kl, r.no_truth),
                mean_cell(&r.final_correct, r.marks.correct, r.no_truth),
                mean_cell(&r.final_classified, r.marks.classified, r.no_truth),
            );
        }
    }
    html.push_str("</tbody>\n</table>\n");
    html.push_str(
        "<p class=\"dim\">Brackets: 95% intervals — Wilson's for a success rate, a seeded \
         bootstrap (2000 resamples) for a median; ± is the Student-t 95% interval of a mean. \
         Marks, within each prior and column: <b>bold on green</b>, the best, distinguishable \
         from every other row; green, the best and every row a paired test cannot tell from it \
         (trials paired by lockbox and trial index, which meet the same simulator randomness; \
         McNemar's exact test for success, the sign test for steps to open, Wilcoxon's \
         signed-rank test for the final metrics; Holm-corrected over the column's comparisons, \
         α = 0.05). The best is found as displayed. A bound (given the ground truth, like the \
         oracle) is a reference for steps to open: labelled (bound) there and not ranked; on \
         the final metrics it is ranked like any policy. Final values are means over trials at \
         the last step; \"no truth\" marks trials whose truth is unknown, left out of the truth \
         metrics. The median counts a trial that did not open the box as +∞, so it reads \"not \
         opened\" when at least half did not open it.</p>\n",
    );
    html
}
