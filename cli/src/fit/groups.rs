//! The group comparison of `lockbox fit --per-subject` (docs/fitting.md, "Group comparison"):
//! random-effects model selection of the candidates and their families over the subjects' fits,
//! and its summary on stderr.

use std::path::Path;

use lockbox::fit::candidates_file;
use lockbox::fit::group::families::{self, Partition};
use lockbox::fit::group::{self, Evidence};
use lockbox::fit::{Candidate, FitRow};
use lockbox_results::GroupRow;

/// The partitions of `candidates` to compare: the built-in ones and the `[[families]]` of the
/// candidates file at `candidates_path` — read and checked before any fitting, so that a bad
/// family costs no fit.
pub(super) fn partitions(
    candidates: &[Candidate],
    candidates_path: &Path,
) -> anyhow::Result<Vec<Partition>> {
    let user = candidates_file::load_families(candidates_path)?;
    let source = candidates_path.display().to_string();
    Ok(families::partitions(candidates, &user, &source)?)
}

/// The rows of `groups.csv` for the per-subject `rows` of `candidates`, each subject's evidence
/// approximated by `evidence`.
pub(super) fn compare(
    rows: &[FitRow],
    candidates: &[Candidate],
    partitions: &[Partition],
    evidence: Evidence,
) -> Vec<GroupRow> {
    let names: Vec<String> = candidates.iter().map(|c| c.name.clone()).collect();
    group::compare(rows, &names, partitions, evidence)
}

/// One line per partition: its family of highest protected exceedance probability, with its
/// frequency, interval and exceedance probabilities, and the partition's omnibus risk.
pub(super) fn print_summary(groups: &[GroupRow]) {
    let Some(first) = groups.first() else {
        return;
    };
    errln!(
        "group comparison of {} subjects (random-effects BMS over each subject's −{}/2; \
         frequency [95 % interval], exceedance xp, protected pxp, omnibus risk BOR):",
        first.subjects,
        first.evidence.to_uppercase()
    );
    let mut partitions: Vec<&str> = Vec::new();
    for g in groups {
        if !partitions.contains(&g.partition.as_str()) {
            partitions.push(&g.partition);
        }
    }
    let width = partitions.iter().map(|p| p.len()).max().unwrap_or(0) + 1;
    for partition in partitions {
        let rows: Vec<&GroupRow> = groups.iter().filter(|g| g.partition == partition).collect();
        let best = rows
            .iter()
            .copied()
            .reduce(|a, b| {
                if b.protected_exceedance > a.protected_exceedance {
                    b
                } else {
                    a
                }
            })
            .expect("a partition has families");
        let caution = if best.bor > 0.5 {
            ": equal frequencies not excluded"
        } else {
            ""
        };
        errln!(
            "  {:<width$} {} r = {:.2} [{:.2}, {:.2}], xp {:.3}, pxp {:.3}; BOR {:.3}{caution}",
            format!("{partition}:"),
            best.family,
            best.frequency,
            best.frequency_low,
            best.frequency_high,
            best.exceedance,
            best.protected_exceedance,
            best.bor,
        );
    }
}
