//! What `lockbox fit` prints on stderr after fitting: the pooled ranking (ties marked `=`),
//! the verdict against chance, and the subjects whose fits a reader should not trust as they
//! stand (docs/fitting.md, "Verdicts").

use lockbox::fit::{ranked, FitRow};
use lockbox_results::fit_rows::{chance_verdict, FitRow as FitsCsvRow, MIN_INFORMATIVE};

/// Prints the pooled ranking, its verdict, and per subject the verdict when no candidate
/// beats chance and the best candidate's informative choices when there are too few.
pub(super) fn print(rows: &[FitRow]) {
    let pooled: Vec<&FitRow> = rows.iter().filter(|r| r.scope == "pooled").collect();
    print_ranking(&pooled);
    if let Some(verdict) = verdict(&pooled) {
        errln!("verdict: {verdict}");
    }
    let mut subjects: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.scope == "subject") {
        if !subjects.contains(&r.subject.as_str()) {
            subjects.push(&r.subject);
        }
    }
    for subject in subjects {
        let own: Vec<&FitRow> = rows
            .iter()
            .filter(|r| r.scope == "subject" && r.subject == subject)
            .collect();
        let verdict = verdict(&own).unwrap_or_default();
        if verdict.starts_with("no candidate") {
            errln!("subject {subject}: {verdict}");
        }
        let best = ranked(&own)[0];
        if let Some(n) = best.fit.informative.filter(|&n| n < MIN_INFORMATIVE) {
            errln!(
                "subject {subject}: its best candidate, {}, has {n} informative choices (fewer \
                 than {MIN_INFORMATIVE}): its β rests on too few (docs/fitting.md, \"Informative \
                 choices\")",
                best.candidate.name
            );
        }
    }
}

/// The verdict against chance of one scope's rows.
fn verdict(block: &[&FitRow]) -> Option<String> {
    let rows: Vec<FitsCsvRow> = block.iter().map(|r| r.to_row()).collect();
    chance_verdict(&rows.iter().collect::<Vec<_>>())
}

/// The pooled fits in the ranking's order as a table; a rank that ties is written `=1`.
fn print_ranking(pooled: &[&FitRow]) {
    let order = ranked(pooled);
    errln!("rank  candidate                 logL      AIC   w_AIC  beta (se)         epsilon (se)");
    for r in &order {
        let f = &r.fit;
        let pm = |x: Option<f64>, se: Option<f64>| match (x, se) {
            (Some(x), Some(se)) => format!("{x:.3} ({se:.3})"),
            (Some(x), None) => format!("{x:.3} (—)"),
            _ => "—".to_string(),
        };
        let degenerate = match &f.degenerate {
            Some(why) => format!("  degenerate: {why}"),
            None => String::new(),
        };
        let tied = order.iter().filter(|o| o.rank == r.rank).count() > 1;
        let rank = if tied {
            format!("={}", r.rank)
        } else {
            r.rank.to_string()
        };
        errln!(
            "{rank:>4}  {:<22} {:>8.2} {:>8.2}  {:.3}  {:<17} {}{degenerate}",
            r.candidate.name,
            f.log_likelihood,
            f.aic(),
            r.akaike_weight,
            pm(f.beta, f.se_beta),
            pm(f.epsilon, f.se_epsilon),
        );
    }
}
