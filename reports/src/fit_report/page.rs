//! The HTML of the fit and recovery pages: tables and inline figures, in the comparison
//! report's style (its CSS, escaping and inline SVG).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::data::{ChoiceRow, FitData, FitRow, RecoveryData, RecoveryRow, SubjectRow};
use super::ranking::{rank, Ranked};
use super::{FitReportOptions, PageFiles, FIT_FIGURES, RECOVERY_FIGURES};
use crate::error::ReportError;
use crate::html::{escape, inline_svg, CSS};
use crate::palette::Palette;
use crate::plot::fit::{choices_figure, parameters_figure, ChoiceCurve, Estimate, ParameterRow};
use crate::plot::recovery::{
    confusion_figure, recovery_figure, wide_range, Confusion, RecoveryPoint,
};
use crate::stats::mean_band;
use lockbox_results::fit_rows::{chance_verdict, p_text, AIC_TIE, MIN_INFORMATIVE, SUBJECT};

/// The candidate that is the chance reference, not one of the "best" curves.
const RANDOM: &str = "random";

/// z of a two-sided 95% interval.
const Z95: f64 = 1.96;

fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{CSS}\n.degenerate, td.other {{ color: #b03030; }}\n\
         tr.top td {{ background: #d9f0d3; }}\ntable.ranking td, table.subjects td {{ white-space: nowrap; }}\n</style>\n</head>\n<body>\n",
        escape(title)
    )
}

fn figure_html(svg: &str, caption: &str, file: &str) -> String {
    format!(
        "<figure>\n{}\n<figcaption>{} <span class=\"dim\">(also saved as {})</span></figcaption>\n</figure>\n",
        inline_svg(svg, caption),
        escape(caption),
        escape(file)
    )
}

/// `x` with `digits` decimals, `–` for none.
fn number(x: Option<f64>, digits: usize) -> String {
    match x {
        Some(v) => format!("{v:.digits$}"),
        None => "–".into(),
    }
}

/// A weight: three decimals, or `<0.001` for a tiny positive one.
fn weight(w: Option<f64>) -> String {
    match w {
        Some(w) if w > 0.0 && w < 0.0005 => "&lt;0.001".into(),
        other => number(other, 3),
    }
}

/// `x ± se`, `x (no se)` or `–`.
fn plus_minus(x: Option<f64>, se: Option<f64>) -> String {
    match (x, se) {
        (Some(x), Some(se)) => format!("{x:.3} ± {se:.3}"),
        (Some(x), None) => format!("{x:.3} <span class=\"dim\">(no se)</span>"),
        _ => "–".into(),
    }
}

/// β's 95% interval on the scale it was fitted on: `exp(ln β ± 1.96 se(ln β))`, from the
/// fit's `ln_beta` and `se_ln_beta` when it gives them, else from `se_beta`.
fn beta_estimate(fit: &FitRow) -> Option<Estimate> {
    let value = fit.beta?;
    let interval = match (fit.ln_beta, fit.se_ln_beta) {
        (Some(u), Some(s)) => Some(((u - Z95 * s).exp(), (u + Z95 * s).exp())),
        _ => fit.se_beta.map(|se| beta_interval(value, se)),
    };
    Some(Estimate { value, interval })
}

fn epsilon_estimate(fit: &FitRow) -> Option<Estimate> {
    let value = fit.epsilon?;
    Some(Estimate {
        value,
        interval: fit.se_epsilon.map(|se| epsilon_interval(value, se)),
    })
}

/// β's 95% interval from `se(β)`, on the scale β was fitted on: the fit's `se(β)` is
/// `β · se(ln β)`, so the interval is `β · exp(±1.96 se(ln β))` and stays positive.
fn beta_interval(beta: f64, se: f64) -> (f64, f64) {
    if beta > 0.0 {
        let s = se / beta;
        (beta * (-Z95 * s).exp(), beta * (Z95 * s).exp())
    } else {
        (beta - Z95 * se, beta + Z95 * se)
    }
}

/// ε's 95% interval from `se(ε)`, on the scale ε was fitted on: `se(ε)` is
/// `ε (1 − ε) · se(logit ε)`, so the interval is the logistic of `logit ε ± 1.96 se(logit ε)`
/// and stays inside (0, 1).
fn epsilon_interval(epsilon: f64, se: f64) -> (f64, f64) {
    if epsilon > 0.0 && epsilon < 1.0 {
        let s = se / (epsilon * (1.0 - epsilon));
        let logit = (epsilon / (1.0 - epsilon)).ln();
        let logistic = |v: f64| 1.0 / (1.0 + (-v).exp());
        (logistic(logit - Z95 * s), logistic(logit + Z95 * s))
    } else {
        ((epsilon - Z95 * se).max(0.0), (epsilon + Z95 * se).min(1.0))
    }
}

/// `[low, high]` of a profile-likelihood interval, or `–`.
fn range(low: Option<f64>, high: Option<f64>) -> String {
    match (low, high) {
        (Some(lo), Some(hi)) => format!("[{lo:.3}, {hi:.3}]"),
        _ => "–".into(),
    }
}

/// The ranking table of the pooled fits.
fn ranking_table(ranked: &[Ranked<'_>], palette: &Palette) -> String {
    let mut html = String::from(
        "<table class=\"ranking\">\n<thead><tr><th>rank</th><th class=\"name\">candidate</th>\
         <th>k</th><th>log L</th><th>AIC</th><th>ΔAIC</th><th>Akaike<br>weight</th><th>BIC</th>\
         <th>Schwarz<br>weight</th><th>LR vs<br>random</th><th>p vs<br>random</th><th>β ± se</th>\
         <th>β profile<br>95%</th><th>ε ± se</th><th>ε profile<br>95%</th>\
         <th>informative<br>choices</th><th class=\"name\">fit</th></tr></thead>\n<tbody>\n",
    );
    for r in ranked {
        let f = r.fit;
        let mut notes: Vec<String> = f
            .degenerate
            .iter()
            .map(|why| format!("degenerate: {why}"))
            .collect();
        notes.extend(f.flags.iter().cloned());
        let fit_cell = if notes.is_empty() {
            "<td class=\"name\">ok</td>".into()
        } else {
            let text = escape(&notes.join("; "));
            format!("<td class=\"name degenerate\" title=\"{text}\">{text}</td>")
        };
        let informative = match f.informative {
            Some(n) if n < MIN_INFORMATIVE => format!("<span class=\"degenerate\">{n}</span>"),
            Some(n) => n.to_string(),
            None => "–".into(),
        };
        let rank = if r.tied {
            format!("={}", r.rank)
        } else {
            r.rank.to_string()
        };
        let _ = writeln!(
            html,
            "<tr{}><td>{}</td><td class=\"name\"><span class=\"swatch\" style=\"background:{}\"></span>{}</td>\
             <td>{}</td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{informative}</td>{fit_cell}</tr>",
            if r.rank == 1 { " class=\"top\"" } else { "" },
            rank,
            palette.style(&f.candidate).css(),
            escape(&f.candidate),
            f.k,
            f.log_likelihood,
            f.aic,
            r.delta_aic,
            weight(Some(r.akaike_weight)),
            number(Some(f.bic), 2),
            weight(Some(r.schwarz_weight)),
            number(Some(f.lr_random), 2),
            f.p_random.map_or("–".into(), p_text),
            plus_minus(f.beta, f.se_beta),
            range(f.profile_beta_low, f.profile_beta_high),
            plus_minus(f.epsilon, f.se_epsilon),
            range(f.profile_epsilon_low, f.profile_epsilon_high),
        );
    }
    html.push_str("</tbody>\n</table>\n");
    html
}

/// Per step, the mean over subjects of each subject's mean probability at that step.
fn choice_curve(choices: &[ChoiceRow], candidate: &str) -> ChoiceCurve {
    // subject → step → probabilities of its trials.
    let mut by_subject: BTreeMap<&str, BTreeMap<usize, Vec<f64>>> = BTreeMap::new();
    for c in choices.iter().filter(|c| c.candidate == candidate) {
        by_subject
            .entry(&c.subject)
            .or_default()
            .entry(c.step)
            .or_default()
            .push(c.probability);
    }
    let steps = choices.iter().map(|c| c.step).max().unwrap_or(0);
    let points = (1..=steps)
        .map(|s| {
            mean_band(by_subject.values().filter_map(|steps| {
                steps
                    .get(&s)
                    .map(|p| p.iter().sum::<f64>() / p.len() as f64)
            }))
        })
        .collect();
    ChoiceCurve {
        candidate: candidate.to_owned(),
        points,
    }
}

/// The best and second candidate of each subject, from the subject-scope fits of `fits.csv`
/// when there is no `subjects.csv`.
fn subjects_from_fits(fits: &[FitRow]) -> Vec<SubjectRow> {
    let mut order: Vec<&str> = Vec::new();
    for f in fits.iter().filter(|f| f.scope == "subject") {
        if !order.contains(&f.subject.as_str()) {
            order.push(&f.subject);
        }
    }
    order
        .into_iter()
        .map(|s| {
            let own: Vec<&FitRow> = fits
                .iter()
                .filter(|f| f.scope == "subject" && f.subject == s)
                .collect();
            let ranked = rank(&own);
            SubjectRow {
                subject: s.to_owned(),
                n: ranked[0].fit.n,
                best: ranked[0].fit.candidate.clone(),
                best_akaike_weight: ranked[0].akaike_weight,
                second: ranked.get(1).map(|r| r.fit.candidate.clone()),
                second_akaike_weight: ranked.get(1).map(|r| r.akaike_weight),
            }
        })
        .collect()
}

fn subjects_table(
    rows: &[SubjectRow],
    fits: &[FitRow],
    pooled_best: &str,
    palette: &Palette,
) -> String {
    let mut html = String::from(
        "<table class=\"subjects\">\n<thead><tr><th class=\"name\">subject</th><th>choices</th>\
         <th class=\"name\">best</th><th>Akaike<br>weight</th><th>informative<br>choices</th>\
         <th class=\"name\">second</th><th>Akaike<br>weight</th><th class=\"name\">verdict</th>\
         </tr></thead>\n<tbody>\n",
    );
    let name = |c: &str| {
        format!(
            "<span class=\"swatch\" style=\"background:{}\"></span>{}",
            palette.style(c).css(),
            escape(c)
        )
    };
    for r in rows {
        let own: Vec<&FitRow> = fits
            .iter()
            .filter(|f| f.scope == SUBJECT && f.subject == r.subject)
            .collect();
        let informative = match own.iter().find(|f| f.candidate == r.best).and_then(|f| f.informative) {
            Some(n) if n < MIN_INFORMATIVE => format!(
                "<span class=\"degenerate\" title=\"fewer than {MIN_INFORMATIVE}: β rests on too few\">{n}</span>"
            ),
            Some(n) => n.to_string(),
            None => "–".into(),
        };
        let verdict = chance_verdict(&own)
            .filter(|v| v.starts_with("no candidate"))
            .map_or(String::new(), |v| {
                format!("<span class=\"degenerate\">{}</span>", escape(&v))
            });
        let _ = writeln!(
            html,
            "<tr><td class=\"name\">{}</td><td>{}</td><td class=\"name{}\">{}</td><td>{}</td>\
             <td>{informative}</td><td class=\"name\">{}</td><td>{}</td><td class=\"name\">{verdict}</td></tr>",
            escape(&r.subject),
            r.n,
            if r.best == pooled_best { "" } else { " other" },
            name(&r.best),
            weight(Some(r.best_akaike_weight)),
            r.second.as_deref().map_or("–".into(), name),
            weight(r.second_akaike_weight),
        );
    }
    html.push_str("</tbody>\n</table>\n");
    let same = rows.iter().filter(|r| r.best == pooled_best).count();
    let _ = writeln!(
        html,
        "<p class=\"dim\">{same} of {} subjects are best explained by the pooled winner ({}); \
         the others' best is in red.</p>",
        rows.len(),
        escape(pooled_best)
    );
    html
}

const HOW_TO_READ_FIT: &str = r#"<h2 id="reading">How to read this page</h2>
<ul>
<li>Each candidate is a strategy × prior whose choices are a softmax of its scores with inverse
temperature β, mixed with a lapse ε of uniform choice (docs/fitting.md); random has no
parameter, expert only ε. Each is fitted by maximum likelihood to every recorded choice.</li>
<li>AIC = 2k − 2 log L and BIC = k ln n − 2 log L (k parameters, n choices): lower is better.
ΔAIC is the distance to the best. The Akaike weight exp(−ΔAIC/2)/Σ is the weight of evidence
for a candidate among these candidates; the Schwarz weight is the same from BIC. Both are
computed on this page from the AIC and BIC shown. LR vs random = 2 (log L − log L<sub>random</sub>).</li>
<li>β ± se and ε ± se are estimates with their standard errors (from the observed
information); intervals drawn are 95% intervals on the scales fitted (ln β ± 1.96 se, logit ε ± 1.96 se, mapped back, so they stay positive and inside (0, 1)). A fit is
<span class="degenerate">degenerate</span> when its optimum is at the edge of the parameter
range or the information is not positive definite: its standard errors, if any, mean little.</li>
<li>The verdict tests the candidates against chance: the likelihood ratio against random,
2 (log L − log L<sub>random</sub>), against χ² with k degrees of freedom (p vs random). When no
candidate's p is below 0.05 the page says that no candidate explains the data better than
chance. Candidates whose AICs differ by less than 10<sup>−6</sup> tie: they share a rank,
shown as =1, fewer parameters first, then by name.</li>
<li>The profile intervals are 95% likelihood-ratio intervals: every value at which the
log-likelihood, maximised over the other parameter, is within 1.92 of its maximum. A profile
interval open at an edge of the fitted range, or one that disagrees with the Wald interval of
± se, is flagged in the fit column. Informative choices are those whose probability depends on
β (not an untried-first step, not tied scores); fewer than 10 are in red: β then rests on too
few choices.</li>
<li>The choice figure shows, per step, the probability the best candidates (at their pooled
fits) gave to what the subject actually did: the mean over subjects (each subject's trials
averaged first), with a 95% band. The dashed line is random's 1/N: a candidate below it at
some step explains that step worse than chance.</li>
</ul>
"#;

/// The fit page and its figures.
pub(crate) fn fit_page(
    data: &FitData,
    title: &str,
    options: &FitReportOptions,
) -> Result<PageFiles, ReportError> {
    let pooled = data.pooled();
    let ranked = rank(&pooled);
    let order: Vec<String> = ranked.iter().map(|r| r.fit.candidate.clone()).collect();
    let palette = Palette::new(&order, &[]);
    let best = &ranked[0];
    let mut figures = Vec::new();
    let mut html = head(&format!("lockbox fit: {title}"));
    let _ = writeln!(html, "<h1>lockbox fit: {}</h1>", escape(title));
    let subjects = {
        let mut s: Vec<&str> = data
            .fits
            .iter()
            .filter(|f| f.scope == "subject")
            .map(|f| f.subject.as_str())
            .collect();
        s.sort_unstable();
        s.dedup();
        s.len()
    };
    let _ = writeln!(
        html,
        "<p class=\"facts\">{} candidates · {} recorded choices (pooled){} · best by AIC: <b>{}</b> \
         (Akaike weight {})</p>",
        ranked.len(),
        best.fit.n,
        if subjects > 0 {
            format!(" · {subjects} subjects fitted on their own too")
        } else {
            String::new()
        },
        escape(&best.fit.candidate),
        weight(Some(best.akaike_weight)),
    );
    if let Some(verdict) = chance_verdict(&pooled) {
        let _ = writeln!(
            html,
            "<p class=\"verdict\"><b>Verdict:</b> {}.</p>",
            escape(&verdict)
        );
    }
    let tied: Vec<&str> = ranked
        .iter()
        .filter(|r| r.rank == 1 && r.tied)
        .map(|r| r.fit.candidate.as_str())
        .collect();
    if !tied.is_empty() {
        let _ = writeln!(
            html,
            "<p class=\"verdict\">Tied first (equal AIC, within {AIC_TIE:e}): {}.</p>",
            escape(&tied.join(", "))
        );
    }
    html.push_str(
        "<nav><a href=\"#ranking\">ranking</a><a href=\"#parameters\">parameters</a>\
         <a href=\"#choices\">choices</a><a href=\"#subjects\">subjects</a>\
         <a href=\"#groups\">group comparison</a>\
         <a href=\"#reading\">how to read</a></nav>\n",
    );

    html.push_str("<h2 id=\"ranking\">Ranking (pooled fits)</h2>\n");
    html.push_str(&ranking_table(&ranked, &palette));
    html.push_str(
        "<p class=\"dim\">Sorted by AIC; the best row is green. Weights below 0.001 read \
         &lt;0.001; hover a degenerate fit for the reason.</p>\n",
    );

    html.push_str("<h2 id=\"parameters\">Fitted parameters</h2>\n");
    let rows: Vec<ParameterRow> = ranked
        .iter()
        .filter(|r| r.fit.beta.is_some() || r.fit.epsilon.is_some())
        .map(|r| ParameterRow {
            candidate: r.fit.candidate.clone(),
            beta: beta_estimate(r.fit),
            epsilon: epsilon_estimate(r.fit),
            degenerate: r.fit.degenerate.is_some(),
        })
        .collect();
    if rows.is_empty() {
        html.push_str("<p>No candidate has a fitted parameter.</p>\n");
    } else {
        let name = "parameters.svg";
        let svg = parameters_figure(name, &rows)?;
        html.push_str(&figure_html(
            &svg,
            "β and ε of each candidate's pooled fit, best candidate at the top, with 95% intervals",
            &format!("{FIT_FIGURES}/{name}"),
        ));
        figures.push((name.to_owned(), svg));
    }

    html.push_str("<h2 id=\"choices\">Probability of each recorded choice</h2>\n");
    match &data.choices {
        None => html.push_str(
            "<p>This folder has no choices.csv, so there is no figure of the probability of \
             each choice.</p>\n",
        ),
        Some(choices) => {
            let top: Vec<&str> = ranked
                .iter()
                .map(|r| r.fit.candidate.as_str())
                .filter(|c| *c != RANDOM && choices.iter().any(|x| x.candidate == *c))
                .take(options.top)
                .collect();
            let curves: Vec<ChoiceCurve> = top.iter().map(|c| choice_curve(choices, c)).collect();
            let random: Vec<f64> = choices
                .iter()
                .filter(|c| c.candidate == RANDOM)
                .map(|c| c.probability)
                .collect();
            let chance =
                (!random.is_empty()).then(|| random.iter().sum::<f64>() / random.len() as f64);
            let n_subjects = {
                let mut s: Vec<&str> = choices.iter().map(|c| c.subject.as_str()).collect();
                s.sort_unstable();
                s.dedup();
                s.len()
            };
            let name = "choices.svg";
            let svg = choices_figure(
                name,
                &curves,
                chance,
                &format!(
                    "the {} best candidates by pooled AIC, at their pooled fits · n = {n_subjects} subjects",
                    curves.len()
                ),
                &palette,
            )?;
            html.push_str(&figure_html(
                &svg,
                "the probability each of the best candidates gave to the recorded choice, per step: mean over subjects with its 95% band; dashed: random's 1/N",
                &format!("{FIT_FIGURES}/{name}"),
            ));
            if chance.is_none() {
                html.push_str(
                    "<p class=\"dim\">random is not among the candidates of choices.csv, so \
                     there is no chance line.</p>\n",
                );
            }
            figures.push((name.to_owned(), svg));
        }
    }

    html.push_str("<h2 id=\"subjects\">Each subject's best candidate</h2>\n");
    let derived;
    let subject_rows = match &data.subjects {
        Some(rows) => Some(rows.as_slice()),
        None if subjects > 0 => {
            derived = subjects_from_fits(&data.fits);
            html.push_str(
                "<p class=\"dim\">From the per-subject fits of fits.csv (the folder has no \
                 subjects.csv).</p>\n",
            );
            Some(derived.as_slice())
        }
        None => None,
    };
    match subject_rows {
        Some(rows) => html.push_str(&subjects_table(
            rows,
            &data.fits,
            &best.fit.candidate,
            &palette,
        )),
        None => html.push_str(
            "<p>No per-subject fits in this folder (run the fit with --per-subject).</p>\n",
        ),
    }
    html.push_str(&super::group::section(data.groups.as_deref()));
    html.push_str(HOW_TO_READ_FIT);
    html.push_str("</body>\n</html>\n");
    Ok(PageFiles { html, figures })
}

/// A file-name-safe stem for layout `i` named `name`: distinct by its index.
fn stem(i: usize, name: &str) -> String {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{}-{safe}", i + 1)
}

/// In order of first appearance.
fn distinct<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        if !out.iter().any(|o| o == n) {
            out.push(n.to_owned());
        }
    }
    out
}

const HOW_TO_READ_RECOVERY: &str = r#"<h2 id="reading">How to read this page</h2>
<ul>
<li>Model recovery: subjects are simulated from each generating candidate with known β and ε,
and every candidate is fitted to each simulated subject. A row of the confusion matrix is one
generator; each cell the fraction of its subjects whose best fit (by AIC) was the column's
candidate. A perfect recovery is 1 on the outlined diagonal and 0 elsewhere.</li>
<li>Parameter recovery: each dot is a simulated subject, the generator refitted to it: the value
it was simulated with against the value fitted, with its 95% interval (1.96 standard errors on the fitted scale: ln β, logit ε). Dots on the
dashed identity line are recovered exactly. A hollow dot is a degenerate refit (at the edge of
the range, or no information): its interval means little. β is drawn on a log scale when the
values span more than a factor of 20.</li>
</ul>
"#;

/// The recovery page and its figures: per layout, the confusion matrix and parameter
/// recovery.
pub(crate) fn recovery_page(data: &RecoveryData, title: &str) -> Result<PageFiles, ReportError> {
    let layouts = data.layouts();
    let mut figures = Vec::new();
    let mut html = head(&format!("lockbox recovery: {title}"));
    let _ = writeln!(html, "<h1>lockbox model recovery: {}</h1>", escape(title));
    let _ = writeln!(
        html,
        "<p class=\"facts\">{} layouts · {} simulated subjects</p>",
        layouts.len(),
        data.recovery.len()
    );
    html.push_str("<nav>");
    for (i, l) in layouts.iter().enumerate() {
        let _ = write!(html, "<a href=\"#layout-{}\">{}</a>", i + 1, escape(l));
    }
    html.push_str("<a href=\"#reading\">how to read</a></nav>\n");
    for (i, layout) in layouts.iter().enumerate() {
        let _ = writeln!(html, "<h2 id=\"layout-{}\">{}</h2>", i + 1, escape(layout));
        let cells: Vec<_> = data
            .confusion
            .iter()
            .filter(|c| &c.layout == layout)
            .collect();
        let points: Vec<_> = data
            .recovery
            .iter()
            .filter(|r| &r.layout == layout)
            .collect();
        let generators = distinct(
            cells
                .iter()
                .map(|c| c.generator.as_str())
                .chain(points.iter().map(|r| r.generator.as_str())),
        );
        let palette = Palette::new(&generators, &[]);
        let file_stem = stem(i, layout);
        if !cells.is_empty() {
            let assigned = distinct(
                generators
                    .iter()
                    .map(String::as_str)
                    .chain(cells.iter().map(|c| c.assigned.as_str())),
            );
            let fractions = generators
                .iter()
                .map(|g| {
                    assigned
                        .iter()
                        .map(|a| {
                            cells
                                .iter()
                                .find(|c| &c.generator == g && &c.assigned == a)
                                .map(|c| c.fraction)
                        })
                        .collect()
                })
                .collect();
            let total: usize = cells.iter().map(|c| c.count).sum();
            let diagonal: usize = cells
                .iter()
                .filter(|c| c.generator == c.assigned)
                .map(|c| c.count)
                .sum();
            let overall = if total > 0 {
                format!(
                    "{:.2} ({diagonal} of {total} subjects assigned their generator)",
                    diagonal as f64 / total as f64
                )
            } else {
                "– (no subjects)".into()
            };
            let name = format!("confusion-{file_stem}.svg");
            let svg = confusion_figure(
                &name,
                &format!("Model recovery — {layout}"),
                "row: generating candidate · column: best fit by AIC · cell: fraction of the row's subjects",
                &Confusion {
                    generators: generators.clone(),
                    assigned,
                    fractions,
                },
            )?;
            html.push_str(&figure_html(
                &svg,
                &format!(
                    "confusion matrix on {layout}; the diagonal's overall fraction: {overall}"
                ),
                &format!("{RECOVERY_FIGURES}/{name}"),
            ));
            figures.push((name, svg));
        }
        for (parameter, pick) in [
            (
                "β",
                (|r: &RecoveryRow| (r.true_beta, r.fitted_beta, r.se_beta)) as Pick,
            ),
            ("ε", |r: &RecoveryRow| {
                (r.true_epsilon, r.fitted_epsilon, r.se_epsilon)
            }),
        ] {
            let interval = if parameter == "β" {
                beta_interval
            } else {
                epsilon_interval
            };
            let pts: Vec<RecoveryPoint> = points
                .iter()
                .filter_map(|r| {
                    let (truth, fitted, se) = pick(r);
                    let fitted = fitted?;
                    Some(RecoveryPoint {
                        generator: r.generator.clone(),
                        truth: truth?,
                        fitted,
                        interval: se.map(|se| interval(fitted, se)),
                        degenerate: r.degenerate.is_some(),
                    })
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            let log = parameter == "β" && wide_range(pts.iter().flat_map(|p| [p.truth, p.fitted]));
            let slug = if parameter == "β" { "beta" } else { "epsilon" };
            let name = format!("{slug}-{file_stem}.svg");
            let with_generator: Vec<String> = generators
                .iter()
                .filter(|g| pts.iter().any(|p| &p.generator == *g))
                .cloned()
                .collect();
            let svg = recovery_figure(
                &name,
                &format!("Parameter recovery: {parameter} — {layout}"),
                parameter,
                &pts,
                log,
                &palette,
                &with_generator,
            )?;
            let degenerate = pts.iter().filter(|p| p.degenerate).count();
            html.push_str(&figure_html(
                &svg,
                &format!(
                    "true vs fitted {parameter} on {layout}: {} subjects ({degenerate} degenerate refits){}",
                    pts.len(),
                    if log { ", log scale" } else { "" }
                ),
                &format!("{RECOVERY_FIGURES}/{name}"),
            ));
            figures.push((name, svg));
        }
        let weights_note: Vec<f64> = points.iter().map(|r| r.winner_akaike_weight).collect();
        if !weights_note.is_empty() {
            let _ = writeln!(
                html,
                "<p class=\"dim\">Mean Akaike weight of the winner over the {} subjects: {:.3}.</p>",
                weights_note.len(),
                weights_note.iter().sum::<f64>() / weights_note.len() as f64
            );
        }
    }
    html.push_str(HOW_TO_READ_RECOVERY);
    html.push_str("</body>\n</html>\n");
    Ok(PageFiles { html, figures })
}

/// Which of a recovery row's parameters a figure shows: (true, fitted, se).
type Pick = fn(&RecoveryRow) -> (Option<f64>, Option<f64>, Option<f64>);

#[cfg(test)]
mod tests {
    use super::*;

    fn choice(subject: &str, trial: &str, step: usize, p: f64) -> ChoiceRow {
        ChoiceRow {
            subject: subject.into(),
            trial: trial.into(),
            step,
            joint: "door1".into(),
            candidate: "maxce/uniform".into(),
            probability: p,
        }
    }

    /// Each subject's trials are averaged first, then the subjects: subject a's 0.2 and 0.4
    /// count as one 0.3 beside b's 0.7 — a mean of 0.5, not the 0.433 of the three trials.
    #[test]
    fn the_choice_curve_is_a_mean_over_subjects() {
        let rows = vec![
            choice("a", "1", 1, 0.2),
            choice("a", "2", 1, 0.4),
            choice("b", "1", 1, 0.7),
            choice("a", "1", 2, 0.9),
        ];
        let curve = choice_curve(&rows, "maxce/uniform");
        assert_eq!(curve.points.len(), 2);
        assert!((curve.points[0].mean - 0.5).abs() < 1e-12);
        assert_eq!(curve.points[0].n, 2);
        // Only subject a reached step 2: a mean without a band.
        assert_eq!(curve.points[1].n, 1);
        assert!((curve.points[1].mean - 0.9).abs() < 1e-12);
        assert!(curve.points[1].half_width.is_none());
        assert!(choice_curve(&rows, "expert")
            .points
            .iter()
            .all(|p| p.n == 0));
    }

    /// β's interval from ln β stays positive: exp(ln 4 ± 1.96 · 0.375) = 4 · e^{∓0.735}, and
    /// from se(β) = β se(ln β) alone the same; ε's comes from logit ε and stays in (0, 1).
    #[test]
    fn intervals_are_1_96_standard_errors_on_the_fitted_scales() {
        let mut fit = FitRow {
            scope: "pooled".into(),
            subject: String::new(),
            candidate: "maxce/uniform".into(),
            strategy: "maxce".into(),
            prior: "uniform".into(),
            parents: 1,
            k: 2,
            n: 20,
            log_likelihood: -18.0,
            aic: 40.0,
            bic: 42.0,
            lr_random: 28.38,
            log_likelihood_random: -32.19,
            beta: Some(4.0),
            se_beta: Some(1.5),
            ln_beta: Some(4f64.ln()),
            se_ln_beta: Some(0.375),
            epsilon: Some(0.05),
            se_epsilon: Some(0.05),
            akaike_weight: 0.705,
            schwarz_weight: 0.57,
            rank: 1,
            degenerate: None,
            best: true,
            // The rest (belief settings, verdict columns) plays no part in the intervals.
            ..FitRow::default()
        };
        let (lo, hi) = beta_estimate(&fit).unwrap().interval.unwrap();
        assert!((lo - 4.0 * (-0.735f64).exp()).abs() < 1e-12);
        assert!((hi - 4.0 * 0.735f64.exp()).abs() < 1e-12);
        // Without ln β, se(β) = β · se(ln β) gives the same interval: 1.5 = 4 · 0.375.
        fit.ln_beta = None;
        let (lo, hi) = beta_estimate(&fit).unwrap().interval.unwrap();
        assert!((lo - 4.0 * (-0.735f64).exp()).abs() < 1e-12);
        assert!((hi - 4.0 * 0.735f64.exp()).abs() < 1e-12);
        // ε on the logit scale: se(logit ε) = 0.05 / (0.05 · 0.95); logit 0.05 = ln(1/19);
        // the logistic of ln(1/19) ∓ 1.96 · 1.0526… is 0.006643 and 0.29291, inside (0, 1)
        // where ε ± 1.96 se would reach −0.048.
        let (lo, hi) = epsilon_estimate(&fit).unwrap().interval.unwrap();
        assert!((lo - 0.006642535280555865).abs() < 1e-12, "{lo}");
        assert!((hi - 0.2929123770941263).abs() < 1e-12, "{hi}");
    }
}
