//! The fit page's "Group comparison" section: `groups.csv` (random-effects model selection of
//! the candidates and their families over the subjects, docs/fitting.md) as one table per
//! partition, each family's frequency drawn as a bar with its 95 % interval.

use std::fmt::Write as _;
use std::path::Path;

use lockbox_results::GroupRow;

use crate::error::ReportError;
use crate::html::escape;
use crate::load::fields::{Place, Table};

/// Reads `groups.csv` at `path`, in file order, refusing what the fit never writes: an empty
/// name, an evidence other than `bic` or `aic`, a Dirichlet parameter that is not positive, a
/// frequency, interval end, exceedance probability or omnibus risk outside [0, 1] (NaN
/// included), an interval whose ends are reversed, rows of different subject counts, a
/// partition whose rows disagree on its omnibus risk or that has one family, and a family
/// listed twice in a partition. Each error names the line (and the column).
pub(crate) fn read(path: &Path) -> Result<Vec<GroupRow>, ReportError> {
    let mut rows: Vec<GroupRow> = Vec::new();
    // Each partition's first line, for the errors that concern a whole partition.
    let mut first_lines: Vec<(String, u64)> = Vec::new();
    Table::<GroupRow>::open(path)?.for_each_row(|place, row| {
        check_row(place, &row)?;
        if let Some(first) = rows.first() {
            if row.subjects != first.subjects {
                return Err(place.field_error(
                    "subjects",
                    format!(
                        "{} subjects, but the rows above compare {}: one fit's comparison is \
                         over one group of subjects",
                        row.subjects, first.subjects
                    ),
                ));
            }
        }
        if let Some(same) = rows.iter().find(|r| r.partition == row.partition) {
            if same.bor != row.bor {
                return Err(place.field_error(
                    "bor",
                    format!(
                        "{}, but the partition {}'s rows above have {}: the omnibus risk is \
                         the partition's, the same on each of its rows",
                        row.bor, row.partition, same.bor
                    ),
                ));
            }
        } else {
            first_lines.push((row.partition.clone(), place.line()));
        }
        if rows
            .iter()
            .any(|r| r.partition == row.partition && r.family == row.family)
        {
            return Err(place.error(format!(
                "family {} appears twice in partition {}",
                row.family, row.partition
            )));
        }
        rows.push(row);
        Ok(())
    })?;
    for (partition, line) in &first_lines {
        if rows.iter().filter(|r| &r.partition == partition).count() < 2 {
            return Err(ReportError::Row {
                path: path.to_owned(),
                line: *line,
                problem: format!(
                    "partition {partition} has one family: a comparison needs two or more (the \
                     file lost rows?)"
                ),
            });
        }
    }
    Ok(rows)
}

/// Refuses one row's values that no group comparison gives.
fn check_row(place: &Place<'_>, row: &GroupRow) -> Result<(), ReportError> {
    for (column, value) in [
        ("partition", &row.partition),
        ("family", &row.family),
        ("members", &row.members),
    ] {
        if value.is_empty() {
            return Err(place.field_error(column, "empty, expected a name"));
        }
    }
    if row.evidence != "bic" && row.evidence != "aic" {
        return Err(place.field_error(
            "evidence",
            format!("{:?}, expected bic or aic", row.evidence),
        ));
    }
    if !(row.alpha.is_finite() && row.alpha > 0.0) {
        return Err(place.field_error(
            "alpha",
            format!("{}: a Dirichlet parameter is a positive number", row.alpha),
        ));
    }
    for (column, value) in [
        ("frequency", row.frequency),
        ("frequency_low", row.frequency_low),
        ("frequency_high", row.frequency_high),
        ("exceedance", row.exceedance),
        ("protected_exceedance", row.protected_exceedance),
        ("bor", row.bor),
    ] {
        if !(0.0..=1.0).contains(&value) {
            return Err(place.field_error(column, format!("{value} is not between 0 and 1")));
        }
    }
    if row.frequency_low > row.frequency_high {
        return Err(place.field_error(
            "frequency_low",
            format!(
                "{} is above frequency_high = {}: the interval's ends are reversed",
                row.frequency_low, row.frequency_high
            ),
        ));
    }
    Ok(())
}

/// A probability with three decimals, `<0.001` or `>0.999` near the ends.
fn probability(p: f64) -> String {
    if p > 0.0 && p < 0.0005 {
        "&lt;0.001".into()
    } else if p < 1.0 && p > 0.9995 {
        "&gt;0.999".into()
    } else {
        format!("{p:.3}")
    }
}

/// A frequency as a bar (its expected value) with a line over its 95 % interval, in an inline
/// SVG 120 px wide.
fn bar(row: &GroupRow) -> String {
    let x = |f: f64| 120.0 * f.clamp(0.0, 1.0);
    format!(
        "<svg width=\"120\" height=\"12\" role=\"img\" aria-label=\"frequency {:.2}, 95 % \
         interval {:.2} to {:.2}\"><rect x=\"0\" y=\"2\" width=\"{:.1}\" height=\"8\" \
         fill=\"#9ecae1\"/><line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"6\" y2=\"6\" stroke=\"#08519c\" \
         stroke-width=\"2\"/></svg>",
        row.frequency,
        row.frequency_low,
        row.frequency_high,
        x(row.frequency),
        x(row.frequency_low),
        x(row.frequency_high)
    )
}

/// What a partition is, for its heading.
fn describe(partition: &str) -> String {
    match partition {
        "candidates" => "every candidate on its own".into(),
        "strategy" => "families by strategy".into(),
        "prior" => "families by prior (random and expert, which read no prior, alone)".into(),
        other => format!(
            "families of the candidates file, partition {}",
            escape(other)
        ),
    }
}

/// The section's HTML: `groups` when the folder has `groups.csv`.
pub(crate) fn section(groups: Option<&[GroupRow]>) -> String {
    let mut html = String::from("<h2 id=\"groups\">Group comparison</h2>\n");
    let Some(groups) = groups.filter(|g| !g.is_empty()) else {
        html.push_str(
            "<p>No group comparison in this folder (it is made from per-subject fits: run the \
             fit with --per-subject).</p>\n",
        );
        return html;
    };
    let first = &groups[0];
    let _ = writeln!(
        html,
        "<p>Random-effects Bayesian model selection over {} subjects, each subject's log \
         evidence under a candidate approximated by −{}/2 of its own fit. Each table compares \
         the families of one partition; the row with the highest protected exceedance \
         probability is green.</p>",
        first.subjects,
        escape(&first.evidence.to_uppercase())
    );
    let mut partitions: Vec<&str> = Vec::new();
    for g in groups {
        if !partitions.contains(&g.partition.as_str()) {
            partitions.push(&g.partition);
        }
    }
    for partition in partitions {
        let rows: Vec<&GroupRow> = groups.iter().filter(|g| g.partition == partition).collect();
        let bor = rows[0].bor;
        // The first of the highest, so that tied families are not all marked.
        let top = (0..rows.len())
            .reduce(|a, b| {
                if rows[b].protected_exceedance > rows[a].protected_exceedance {
                    b
                } else {
                    a
                }
            })
            .expect("a partition has families");
        let _ = writeln!(
            html,
            "<h3>{}: {}</h3>\n<p>Bayesian omnibus risk (the probability that all {} are equally \
             frequent): <b>{}</b>{}</p>",
            escape(partition),
            describe(partition),
            rows.len(),
            probability(bor),
            if bor > 0.5 {
                " — these subjects do not tell the families apart"
            } else {
                ""
            }
        );
        html.push_str(
            "<table class=\"groups\">\n<tr><th>family</th><th>members</th><th>α</th>\
             <th>frequency [95% interval]</th><th></th><th>exceedance</th>\
             <th>protected exceedance</th></tr>\n",
        );
        for (i, r) in rows.iter().enumerate() {
            let members = if r.members == r.family {
                "–".to_string()
            } else {
                escape(&r.members.replace(';', ", "))
            };
            let _ = writeln!(
                html,
                "<tr{}><td style=\"text-align: left\">{}</td><td style=\"text-align: left\">{members}</td><td>{:.2}</td>\
                 <td style=\"white-space: nowrap\">{:.3} [{:.3}, {:.3}]</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                if i == top {
                    " class=\"top\""
                } else {
                    ""
                },
                escape(&r.family),
                r.alpha,
                r.frequency,
                r.frequency_low,
                r.frequency_high,
                bar(r),
                probability(r.exceedance),
                probability(r.protected_exceedance),
            );
        }
        html.push_str("</table>\n");
    }
    html.push_str(
        "<p class=\"dim\">Each subject is taken to follow one of the families, the families \
         having frequencies r in the population, r ~ Dirichlet(1, …, 1) a priori. α is the \
         posterior Dirichlet parameter, the frequency its mean α/Σα with the 2.5 % and 97.5 % \
         quantiles of its Beta marginal; the exceedance probability is the posterior \
         probability that the family is the most frequent; the protected one discounts it by \
         the omnibus risk, (1 − BOR) · xp + BOR/K, and is the one to report. A family's \
         evidence for a subject is the mean of its members' evidences.</p>\n",
    );
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(partition: &str, family: &str, pxp: f64, bor: f64) -> GroupRow {
        GroupRow {
            partition: partition.into(),
            family: family.into(),
            members: family.into(),
            subjects: 10,
            evidence: "bic".into(),
            alpha: 6.0,
            frequency: 0.5,
            frequency_low: 0.25,
            frequency_high: 0.75,
            exceedance: pxp,
            protected_exceedance: pxp,
            bor,
        }
    }

    #[test]
    fn the_section_marks_the_best_family_and_a_high_risk() {
        let groups = [
            row("candidates", "maxce/uniform", 0.8, 0.1),
            row("candidates", "random", 0.2, 0.1),
            row("strategy", "maxce", 0.5, 0.9),
            row("strategy", "random", 0.5, 0.9),
        ];
        let html = section(Some(&groups));
        assert_eq!(html.matches("<table class=\"groups\">").count(), 2);
        assert!(
            html.contains("<tr class=\"top\"><td style=\"text-align: left\">maxce/uniform</td>")
        );
        assert!(!html.contains("<tr class=\"top\"><td style=\"text-align: left\">random</td>"));
        // The interval bar spans 0.25–0.75 of 120 px.
        assert!(html.contains("x1=\"30.0\" x2=\"90.0\""));
        assert_eq!(html.matches("do not tell the families apart").count(), 1);
        assert!(section(None).contains("run the fit with --per-subject"));
    }

    #[test]
    fn a_family_twice_in_a_partition_is_refused_with_its_line() {
        let dir = std::env::temp_dir().join(format!("lockbox-groups-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("groups.csv");
        let header = "partition,family,members,subjects,evidence,alpha,frequency,\
                      frequency_low,frequency_high,exceedance,protected_exceedance,bor";
        let line = "candidates,random,random,3,bic,2.0,0.5,0.1,0.9,0.5,0.5,1.0";
        std::fs::write(&path, format!("{header}\n{line}\n{line}\n")).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(
            err.ends_with("groups.csv:3: family random appears twice in partition candidates"),
            "{err}"
        );
        std::fs::write(&path, format!("{header}\n{}\n", line.replace("2.0", "two"))).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("groups.csv:2: column `alpha`"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
