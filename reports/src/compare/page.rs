//! The report's "Across lockboxes" section: per prior, the interquartile mean of normalised
//! scores and the matrix of probabilities of improvement, each with its stratified bootstrap
//! interval, and the performance profiles figure; the same numbers as `comparison.csv` and
//! `profiles.csv` beside the page.

use std::fmt::Write as _;

use lockbox_results::codec::float_text_compact as float_text;

use super::across::{
    bound_medians, final_kl, iqm_of_scores, probability_of_improvement, profile, steps, strata,
    Estimate, Strata,
};
use super::paired::{final_value, steps_value};
use crate::aggregate::{max_steps, priors_in, strategies_in, Scope};
use crate::error::ReportError;
use crate::html::escape;
use crate::load::Results;
use crate::metric::Metric;
use crate::palette::Palette;
use crate::plot::profile::{profile_figure, PriorProfiles};
use crate::table::swatched;

/// What the section adds to a report: its HTML, its figure and its two CSV files.
pub struct Across {
    /// The section, figure inline.
    pub html: String,
    /// `(path, SVG)` of the performance profiles figure.
    pub figure: (String, String),
    /// `comparison.csv`.
    pub comparison_csv: String,
    /// `profiles.csv`.
    pub profiles_csv: String,
}

/// The figure's path in the report.
pub const FIGURE: &str = "all/profiles.svg";

/// Points of the kl_truth profile between 0 and the largest finite final value.
const KL_POINTS: usize = 61;

fn estimate_text(e: Option<Estimate>) -> String {
    match e {
        Some(Estimate {
            value,
            interval: Some((lo, hi)),
        }) => format!("{value:.2} <span class=\"dim\">[{lo:.2}–{hi:.2}]</span>"),
        Some(e) => format!("{:.2}", e.value),
        None => "–".into(),
    }
}

/// A cell's background: blue above ½ (the row's policy better), orange below, stronger
/// further from ½; white at ½.
fn shade(p: f64) -> String {
    let t = ((p - 0.5).abs() * 2.0).min(1.0);
    let (r, g, b) = if p >= 0.5 {
        (0x56, 0xa0, 0xd3)
    } else {
        (0xe6, 0x9f, 0x00)
    };
    let mix = |c: u8| (255.0 - t * 0.55 * (255.0 - f64::from(c))).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(r), mix(g), mix(b))
}

fn csv_row(out: &mut csv::Writer<Vec<u8>>, fields: &[String]) {
    out.write_record(fields).expect("writing to memory");
}

fn csv_text(out: csv::Writer<Vec<u8>>) -> String {
    String::from_utf8(out.into_inner().expect("writing to memory")).expect("text in, text out")
}

fn interval_fields(e: Option<Estimate>) -> [String; 3] {
    match e {
        Some(e) => {
            let (lo, hi) = e.interval.map_or((String::new(), String::new()), |(l, h)| {
                (float_text(l), float_text(h))
            });
            [float_text(e.value), lo, hi]
        }
        None => [String::new(), String::new(), String::new()],
    }
}

/// The section for the pooled scope of `results` (a folder without a model axis).
pub fn across(results: &Results, palette: &Palette) -> Result<Across, ReportError> {
    let mut html = String::from(
        "<h2 id=\"across\">Across lockboxes</h2>\n<p class=\"dim\">As rliable computes them \
         (Agarwal et al. 2021), with 95% stratified bootstrap intervals (2000 resamples of \
         each lockbox's trials within the box, seeded). <b>IQM</b>: the interquartile mean (the \
         mean of the middle half) of normalised scores over every trial of every box, a trial's \
         score being the bound's median steps to open on its box divided by its own steps (0 \
         when it did not open the box; 1 is as fast as the oracle). <b>P(row better than \
         column)</b>: on each box, the chance that a trial of the row's policy opens it in fewer \
         steps than one of the column's (ties count ½, unsolved trials as +∞), averaged over \
         the boxes; above 0.5 (blue) the row's policy is better, and an interval that excludes \
         0.5 is a difference beyond noise.</p>\n",
    );
    let mut comparison = csv::Writer::from_writer(Vec::new());
    csv_row(
        &mut comparison,
        &[
            "prior",
            "statistic",
            "strategy",
            "other",
            "value",
            "low",
            "high",
            "boxes",
        ]
        .map(String::from),
    );
    let mut profiles = csv::Writer::from_writer(Vec::new());
    csv_row(
        &mut profiles,
        &[
            "prior",
            "measure",
            "strategy",
            "threshold",
            "fraction",
            "low",
            "high",
        ]
        .map(String::from),
    );
    let t_max = max_steps(results, &Scope::All);
    let mut figure_priors = Vec::new();
    let mut shown: Vec<String> = Vec::new();
    for prior in priors_in(results, &Scope::All) {
        let policies: Vec<String> = strategies_in(results, &Scope::All, &prior)
            .into_iter()
            .filter(|s| !palette.style(s).bound)
            .collect();
        let bound = results
            .bounds
            .iter()
            .find(|b| strategies_in(results, &Scope::All, &prior).contains(b));
        let reference = bound.map(|b| bound_medians(&strata(results, &prior, b)));
        let all: Vec<Strata> = policies
            .iter()
            .map(|s| strata(results, &prior, s))
            .collect();
        let _ = writeln!(html, "<h3>prior {}</h3>", escape(&prior));
        let normalised = match (&reference, bound) {
            (Some(r), Some(b)) => {
                let with = r.iter().filter(|m| m.is_some()).count();
                let _ = writeln!(
                    html,
                    "<p class=\"dim\">Normalised by {}: {with} of {} lockboxes have a finite \
                     bound median{}.</p>",
                    escape(b),
                    r.len(),
                    if with < r.len() {
                        "; the others are left out of the IQM"
                    } else {
                        ""
                    }
                );
                Some((r, with))
            }
            _ => {
                html.push_str(
                    "<p class=\"dim\">No bound ran under this prior: no normalisation, so no \
                     IQM.</p>\n",
                );
                None
            }
        };
        html.push_str(
            "<table class=\"poi\">\n<thead><tr><th class=\"name\">P(row better than column)</th>",
        );
        for s in &policies {
            let _ = write!(html, "<th class=\"name\">{}</th>", swatched(palette, s));
        }
        html.push_str("<th>IQM of normalised score</th></tr></thead>\n<tbody>\n");
        // P(Y better than X) = 1 − P(X better than Y), ties counting ½ both ways: each pair is
        // resampled once, for the cell above the diagonal, and mirrored below it.
        let mut poi = vec![vec![None; all.len()]; all.len()];
        for i in 0..all.len() {
            for j in i + 1..all.len() {
                let (x, y) = (&all[i], &all[j]);
                let label = format!("{prior}|{}|{}", x.strategy, y.strategy);
                let e = probability_of_improvement(&label, x, y, steps);
                poi[i][j] = e;
                poi[j][i] = e.map(|e| Estimate {
                    value: 1.0 - e.value,
                    interval: e.interval.map(|(lo, hi)| (1.0 - hi, 1.0 - lo)),
                });
            }
        }
        for (i, x) in all.iter().enumerate() {
            let _ = write!(
                html,
                "<tr><td class=\"name\">{}</td>",
                swatched(palette, &x.strategy)
            );
            for (j, y) in all.iter().enumerate() {
                if i == j {
                    html.push_str("<td class=\"dim\">–</td>");
                    continue;
                }
                let poi = poi[i][j];
                let boxes = x
                    .boxes
                    .iter()
                    .zip(&y.boxes)
                    .filter(|((_, a), (_, b))| !a.is_empty() && !b.is_empty())
                    .count();
                let mut row = vec![
                    prior.clone(),
                    "probability_of_improvement".into(),
                    x.strategy.clone(),
                    y.strategy.clone(),
                ];
                row.extend(interval_fields(poi));
                row.push(boxes.to_string());
                csv_row(&mut comparison, &row);
                match poi {
                    Some(e) => {
                        let _ = write!(
                            html,
                            "<td style=\"background:{}\">{}</td>",
                            shade(e.value),
                            estimate_text(Some(e))
                        );
                    }
                    None => html.push_str("<td>–</td>"),
                }
            }
            let iqm = normalised
                .and_then(|(r, _)| iqm_of_scores(&format!("{prior}|{}", x.strategy), x, r));
            let mut row = vec![
                prior.clone(),
                "iqm_normalised_score".into(),
                x.strategy.clone(),
                String::new(),
            ];
            row.extend(interval_fields(iqm));
            row.push(normalised.map_or(0, |(_, with)| with).to_string());
            csv_row(&mut comparison, &row);
            let _ = writeln!(html, "<td>{}</td></tr>", estimate_text(iqm));
        }
        html.push_str("</tbody>\n</table>\n");

        // Profiles: every step 0 … T; kl_truth on an even grid up to its largest finite value.
        let step_x: Vec<f64> = (0..=t_max).map(f64::from).collect();
        let kl_max = all
            .iter()
            .flat_map(|s| s.boxes.iter().flat_map(|(_, t)| t.iter()))
            .filter_map(|t| final_value(t, Metric::KlTruth))
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max)
            .max(1e-9);
        let kl_x: Vec<f64> = (0..KL_POINTS)
            .map(|k| kl_max * k as f64 / (KL_POINTS - 1) as f64)
            .collect();
        let mut prior_profiles = PriorProfiles {
            prior: prior.clone(),
            steps: Vec::new(),
            kl: Vec::new(),
        };
        for s in &all {
            let label = format!("{prior}|{}", s.strategy);
            let by_steps = profile(&format!("steps|{label}"), s, &step_x, steps_value);
            // A trial without a truth has no kl_truth: it never reaches a threshold.
            let by_kl = profile(&format!("kl|{label}"), s, &kl_x, |t| {
                final_kl(t).unwrap_or(f64::INFINITY)
            });
            for (measure, p) in [("steps_to_open", &by_steps), ("final_kl_truth", &by_kl)] {
                let Some(p) = p else { continue };
                for k in 0..p.thresholds.len() {
                    csv_row(
                        &mut profiles,
                        &[
                            prior.clone(),
                            measure.into(),
                            p.strategy.clone(),
                            float_text(p.thresholds[k]),
                            float_text(p.fraction[k]),
                            float_text(p.band[k].0),
                            float_text(p.band[k].1),
                        ],
                    );
                }
            }
            prior_profiles.steps.extend(by_steps);
            prior_profiles.kl.extend(by_kl);
            if !shown.contains(&s.strategy) {
                shown.push(s.strategy.clone());
            }
        }
        figure_priors.push(prior_profiles);
    }
    let svg = profile_figure(FIGURE, "all lockboxes", &figure_priors, &shown, palette)?;
    let _ = writeln!(
        html,
        "<figure>\n{}\n<figcaption>Performance profiles: the fraction of trials that opened the \
         box within x steps (top) and that ended with a final kl_truth of at most x nats \
         (bottom), each lockbox weighing the same, with 95% stratified bootstrap bands. \
         <span class=\"dim\">(also saved as {FIGURE})</span></figcaption>\n</figure>",
        crate::html::inline_svg(&svg, "Performance profiles")
    );
    Ok(Across {
        html,
        figure: (FIGURE.to_owned(), svg),
        comparison_csv: csv_text(comparison),
        profiles_csv: csv_text(profiles),
    })
}
