//! The strategies a figure shows, in which order, and the names it shows them under.
//!
//! Both work on loaded results, before anything is aggregated or drawn, so that every figure,
//! table and colour of the report agrees: `--strategies a,b,c` keeps those strategies' trials
//! in that order (which also fixes their colours), and `--label "old=New name"` renames a
//! strategy or a prior everywhere it is shown. A name that matches nothing is an error listing
//! the names that exist, never silently ignored (a typo would otherwise drop a line).

use crate::error::ReportError;
use crate::load::Results;

/// Keeps only `chosen` strategies, in that order; empty `chosen` keeps all.
pub fn only_strategies(results: &mut Results, chosen: &[String]) -> Result<(), ReportError> {
    if chosen.is_empty() {
        return Ok(());
    }
    for (i, name) in chosen.iter().enumerate() {
        if !results.strategies.contains(name) {
            return Err(ReportError::Selection {
                problem: format!(
                    "--strategies: no strategy `{name}` in {}; the results have: {}",
                    results.dir.display(),
                    results.strategies.join(", ")
                ),
            });
        }
        if chosen[..i].contains(name) {
            return Err(ReportError::Selection {
                problem: format!("--strategies: `{name}` is given twice"),
            });
        }
    }
    results.trials.retain(|t| chosen.contains(&t.strategy));
    results.strategies = chosen.to_vec();
    results.bounds.retain(|b| chosen.contains(b));
    results.manifest.sweep.strategies = chosen.to_vec();
    Ok(())
}

/// Parses `old=New name` (the new name may contain `=`; neither side may be empty).
pub fn parse_label(text: &str) -> Result<(String, String), ReportError> {
    match text.split_once('=') {
        Some((old, new)) if !old.trim().is_empty() && !new.trim().is_empty() => {
            Ok((old.trim().to_owned(), new.trim().to_owned()))
        }
        _ => Err(ReportError::Selection {
            problem: format!(
                "--label {text:?}: expected OLD=NEW, e.g. --label \"prior_rbf=RBF prior\""
            ),
        }),
    }
}

/// Renames strategies and priors: each `(old, new)` must name one of them, and no new name may
/// collide with a name already shown.
pub fn relabel(results: &mut Results, labels: &[(String, String)]) -> Result<(), ReportError> {
    for (old, new) in labels {
        let is_strategy = results.strategies.contains(old);
        let is_prior = results.priors.contains(old);
        if !is_strategy && !is_prior {
            return Err(ReportError::Selection {
                problem: format!(
                    "--label {old}={new}: no strategy or prior `{old}` in {}; strategies: {}; priors: {}",
                    results.dir.display(),
                    results.strategies.join(", "),
                    results.priors.join(", ")
                ),
            });
        }
        if results.strategies.contains(new) || results.priors.contains(new) {
            return Err(ReportError::Selection {
                problem: format!(
                    "--label {old}={new}: `{new}` is already the name of a strategy or prior"
                ),
            });
        }
        let swap = |names: &mut Vec<String>| {
            for n in names.iter_mut() {
                if n == old {
                    *n = new.clone();
                }
            }
        };
        if is_strategy {
            swap(&mut results.strategies);
            swap(&mut results.bounds);
            swap(&mut results.manifest.sweep.strategies);
            for t in &mut results.trials {
                if &t.strategy == old {
                    t.strategy = new.clone();
                }
            }
        } else {
            swap(&mut results.priors);
            swap(&mut results.manifest.sweep.priors);
            for t in &mut results.trials {
                if &t.prior == old {
                    t.prior = new.clone();
                }
            }
        }
    }
    Ok(())
}
