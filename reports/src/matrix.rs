//! The lockbox × strategy table: per prior, a row per lockbox and a column per strategy.
//!
//! The pooled summary averages lockboxes away; this table keeps them apart, so a reader sees
//! which box a strategy fails on. Each cell holds the success rate and the median steps to
//! open (unsolved trials as +∞, as everywhere), and the final `correct` as a fraction of the
//! box's joints: a count of joints does not average across boxes of 4 and 6 joints, a fraction
//! does. The last row averages each column over the lockboxes (each box weighing the same);
//! it has no median, since a median of medians would be neither.

use std::fmt::Write;

use crate::aggregate::{summary, Scope, SummaryRow};
use crate::html::escape;
use crate::load::Results;
use crate::palette::Palette;
use crate::stats::MedianSteps;
use crate::table::swatched;

/// One cell's numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Solved over finished trials.
    pub success: Option<f64>,
    /// Median steps to open.
    pub median: Option<MedianSteps>,
    /// Mean final `correct` over the box's joints; `None` without a truth or a joint count.
    pub correct_fraction: Option<f64>,
    /// The success rate's 95% Wilson interval.
    pub success_interval: Option<(f64, f64)>,
    /// The median's 95% bootstrap interval.
    pub median_interval: Option<(f64, f64)>,
}

/// The cell of `row` for a box of `joints` joints.
pub fn cell(row: &SummaryRow, joints: Option<u64>) -> Cell {
    let correct_fraction = match joints {
        Some(n) if n > 0 && row.final_correct.n > 0 && row.final_correct.mean.is_finite() => {
            Some(row.final_correct.mean / n as f64)
        }
        _ => None,
    };
    Cell {
        success: row.success_rate(),
        median: row.median_steps,
        correct_fraction,
        success_interval: row.success_interval,
        median_interval: row.median_interval,
    }
}

/// One lockbox's row: its name and a cell per strategy (`None`: no finished trial).
pub type MatrixRow = (String, Vec<Option<Cell>>);

/// For each prior, the lockboxes (rows) × strategies (columns) of `results`.
pub fn cells(results: &Results) -> Vec<(String, Vec<MatrixRow>)> {
    let per_box: Vec<(String, Option<u64>, Vec<SummaryRow>)> = results
        .lockboxes
        .iter()
        .map(|l| {
            let joints = l.joints.or_else(|| {
                results
                    .trials
                    .iter()
                    .filter(|t| t.lockbox == l.name)
                    .find_map(|t| t.finished().map(|f| u64::from(f.joints)))
            });
            (
                l.name.clone(),
                joints,
                summary(results, &Scope::Lockbox(l.name.clone())),
            )
        })
        .collect();
    results
        .priors
        .iter()
        .map(|prior| {
            let rows = per_box
                .iter()
                .map(|(name, joints, rows)| {
                    let cells = results
                        .strategies
                        .iter()
                        .map(|s| {
                            rows.iter()
                                .find(|r| &r.prior == prior && &r.strategy == s && r.finished > 0)
                                .map(|r| cell(r, *joints))
                        })
                        .collect();
                    (name.clone(), cells)
                })
                .collect();
            (prior.clone(), rows)
        })
        .collect()
}

/// The mean of the present values, `None` if there are none.
fn mean(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let present: Vec<f64> = values.flatten().collect();
    (!present.is_empty()).then(|| present.iter().sum::<f64>() / present.len() as f64)
}

fn percent(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{:.0}%", 100.0 * v))
}

fn median_text(m: Option<MedianSteps>) -> String {
    match m {
        Some(MedianSteps::Steps(m)) if m.fract() == 0.0 => format!("{m:.0}"),
        Some(MedianSteps::Steps(m)) => format!("{m:.1}"),
        Some(MedianSteps::NotOpened) => "not opened".into(),
        None => "–".into(),
    }
}

/// A cell's 95% intervals in words, for its tooltip.
fn cell_intervals(c: &Cell) -> String {
    let steps = |v: f64| {
        if v.is_infinite() {
            "∞".to_owned()
        } else {
            format!("{v}")
        }
    };
    let success = c.success_interval.map_or(String::new(), |(lo, hi)| {
        format!(
            "success {} [{}–{}] (Wilson)",
            percent(c.success),
            percent(Some(lo)),
            percent(Some(hi))
        )
    });
    let median = c.median_interval.map_or(String::new(), |(lo, hi)| {
        format!(
            "; median steps {} [{}–{}] (bootstrap)",
            median_text(c.median),
            steps(lo),
            steps(hi)
        )
    });
    format!("95% intervals: {success}{median}")
}

/// The tables as HTML, one per prior, under a heading with id `by-lockbox`.
pub fn matrix_html(results: &Results, palette: &Palette) -> String {
    let strategies: Vec<&String> = results
        .strategies
        .iter()
        .filter(|s| results.trials.iter().any(|t| &t.strategy == *s))
        .collect();
    let mut html = String::from(
        "<h2 id=\"by-lockbox\">Lockbox × strategy</h2>\n<p class=\"dim\">Each cell: success \
         rate · median steps to open (unsolved trials as +∞) · final correct as a fraction of \
         the box's joints; hover a cell for the 95% intervals of its rate and median. The last \
         row averages each lockbox equally; it has no median.</p>\n",
    );
    for (prior, rows) in cells(results) {
        let _ = write!(
            html,
            "<h3>prior {}</h3>\n<table class=\"matrix\">\n<thead><tr><th class=\"name\">lockbox</th>",
            escape(&prior)
        );
        for s in &strategies {
            let _ = write!(html, "<th class=\"name\">{}</th>", swatched(palette, s));
        }
        html.push_str("</tr></thead>\n<tbody>\n");
        let column = |name: &String| results.strategies.iter().position(|s| s == name);
        for (lockbox, cells) in &rows {
            let _ = write!(html, "<tr><td class=\"name\">{}</td>", escape(lockbox));
            for s in &strategies {
                let cell = column(s).and_then(|i| cells[i]);
                match cell {
                    Some(c) => {
                        // Ten trials a cell: the intervals are wide, so they are one hover
                        // away here, and in full in the pooled table above.
                        let _ = write!(
                            html,
                            "<td title=\"{}\">{} · {} · {}</td>",
                            cell_intervals(&c),
                            percent(c.success),
                            median_text(c.median),
                            percent(c.correct_fraction)
                        );
                    }
                    None => html.push_str("<td>–</td>"),
                }
            }
            html.push_str("</tr>\n");
        }
        html.push_str("<tr class=\"mean\"><th class=\"name\">mean over lockboxes</th>");
        for s in &strategies {
            let i = column(s);
            let pick = |f: fn(&Cell) -> Option<f64>| {
                mean(
                    rows.iter()
                        .map(|(_, cells)| i.and_then(|i| cells[i]).and_then(|c| f(&c))),
                )
            };
            let _ = write!(
                html,
                "<th>{} · – · {}</th>",
                percent(pick(|c| c.success)),
                percent(pick(|c| c.correct_fraction))
            );
        }
        html.push_str("</tr>\n</tbody>\n</table>\n");
    }
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cells_tooltip_holds_its_intervals() {
        let c = Cell {
            success: Some(0.7),
            median: Some(MedianSteps::Steps(12.0)),
            correct_fraction: Some(0.5),
            success_interval: Some((0.396_778, 0.892_209)),
            median_interval: Some((9.0, f64::INFINITY)),
        };
        assert_eq!(
            cell_intervals(&c),
            "95% intervals: success 70% [40%–89%] (Wilson); median steps 12 [9–∞] (bootstrap)"
        );
    }
}
