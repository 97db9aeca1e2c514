//! Group model comparison: which candidates, and which families of candidates, are frequent in
//! the population the subjects come from (docs/fitting.md, "Group comparison").
//!
//! Per-subject Akaike and Schwarz weights say which candidate explains each subject best; a
//! group study asks how the candidates are distributed over subjects, allowing different
//! subjects different models. This is random-effects Bayesian model selection ([`rfx`]: Stephan
//! et al. 2009; the Bayesian omnibus risk and protected exceedance probabilities of Rigoux et
//! al. 2014) over each subject's log evidence of each candidate, approximated from its
//! maximum-likelihood fit by `−BIC/2 = ln L − (k/2) ln n` ([`Evidence::Bic`], the default) or
//! `−AIC/2` ([`Evidence::Aic`]). The Laplace approximation is not offered: it needs a prior over
//! β and ε, which a maximum-likelihood fit does not have, and the Hessian, which a degenerate fit
//! (ε at the edge of its range, common with thirty actions) does not have; BIC exists for every
//! fit.
//!
//! Families ([`families`]: Penny et al. 2010) are compared the same way, each subject's family
//! evidence being the log of the mean of its members' evidences — a uniform prior over the
//! members within a family — `ℓ_nf = ln Σ_{m∈f} exp(ℓ_nm) − ln |f|`.

mod exceedance;
pub mod families;
pub mod rfx;
mod special;

use lockbox_results::GroupRow;

use super::FitRow;
use crate::belief::math::log_sum_exp;
pub use families::FamilyEntry;
use families::Partition;
pub use rfx::{rfx, Rfx};

/// The approximation of a subject's log evidence under a candidate from its fit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Evidence {
    /// `−BIC/2 = ln L − (k/2) ln n` (Schwarz's approximation; consistent).
    #[default]
    Bic,
    /// `−AIC/2 = ln L − k`.
    Aic,
}

impl Evidence {
    /// Its name in `groups.csv` and on the command line: `bic` or `aic`.
    pub fn name(self) -> &'static str {
        match self {
            Evidence::Bic => "bic",
            Evidence::Aic => "aic",
        }
    }

    /// The approximation named `name`.
    pub fn named(name: &str) -> Option<Evidence> {
        match name {
            "bic" => Some(Evidence::Bic),
            "aic" => Some(Evidence::Aic),
            _ => None,
        }
    }

    /// The log evidence of `row`'s fit.
    fn of(self, row: &FitRow) -> f64 {
        match self {
            Evidence::Bic => -row.fit.bic() / 2.0,
            Evidence::Aic => -row.fit.aic() / 2.0,
        }
    }
}

/// The prior count of every model or family (Stephan et al. 2009; Rigoux et al. 2014).
const PRIOR_COUNT: f64 = 1.0;

/// The comparison of every partition over the subjects of `rows` (the `subject` scope of a
/// per-subject fit, `names` the candidates in the order of the partitions' indices): one
/// [`GroupRow`] per family, partitions in order. Empty when the rows hold no subject.
pub fn compare(
    rows: &[FitRow],
    names: &[String],
    partitions: &[Partition],
    evidence: Evidence,
) -> Vec<GroupRow> {
    let table = evidence_table(rows, names, evidence);
    let subjects = table.len() / names.len().max(1);
    if subjects == 0 {
        return Vec::new();
    }
    let mut out = Vec::new();
    for partition in partitions {
        let k = partition.families.len();
        let mut family_table = Vec::with_capacity(subjects * k);
        let mut scratch = Vec::new();
        for row in table.chunks_exact(names.len()) {
            for family in &partition.families {
                scratch.clear();
                scratch.extend(family.members.iter().map(|&m| row[m]));
                family_table.push(log_sum_exp(&scratch) - (scratch.len() as f64).ln());
            }
        }
        let result = rfx(&family_table, &vec![PRIOR_COUNT; k]);
        for (f, family) in partition.families.iter().enumerate() {
            let members: Vec<&str> = family.members.iter().map(|&m| names[m].as_str()).collect();
            out.push(GroupRow {
                partition: partition.name.clone(),
                family: family.name.clone(),
                members: members.join(";"),
                subjects,
                evidence: evidence.name().into(),
                alpha: result.alpha[f],
                frequency: result.frequency[f],
                frequency_low: result.interval[f].0,
                frequency_high: result.interval[f].1,
                exceedance: result.exceedance[f],
                protected_exceedance: result.protected_exceedance[f],
                bor: result.bor,
            });
        }
    }
    out
}

/// The subjects × candidates table of log evidences (row-major, subjects in order of first
/// appearance), from the rows of scope `subject`.
fn evidence_table(rows: &[FitRow], names: &[String], evidence: Evidence) -> Vec<f64> {
    let mut subjects: Vec<&str> = Vec::new();
    let mut table: Vec<f64> = Vec::new();
    for r in rows.iter().filter(|r| r.scope == "subject") {
        let s = match subjects.iter().position(|s| *s == r.subject) {
            Some(s) => s,
            None => {
                subjects.push(&r.subject);
                table.extend(std::iter::repeat_n(f64::NEG_INFINITY, names.len()));
                subjects.len() - 1
            }
        };
        if let Some(c) = names.iter().position(|n| *n == r.candidate.name) {
            table[s * names.len() + c] = evidence.of(r);
        }
    }
    table
}

/// `groups.csv` of `rows` (the header even when there are none: a fit without subjects).
pub fn to_csv(rows: &[GroupRow]) -> String {
    super::rows_csv(rows.iter().cloned())
}

#[cfg(test)]
mod tests;
