//! The files `lockbox fit … --out DIR` writes (`fits.csv`, `choices.csv`, `subjects.csv`;
//! docs/fit-report.md), read into rows. Columns are found by name; unknown ones are ignored.

use std::collections::HashSet;
use std::path::Path;

use super::table::Table;
use crate::error::ReportError;

/// One row of `fits.csv`: a candidate's maximum-likelihood fit, pooled or to one subject.
#[derive(Clone, Debug, PartialEq)]
pub struct FitRow {
    /// `pooled` (every subject together) or `subject`.
    pub scope: String,
    /// The subject (empty for a pooled fit).
    pub subject: String,
    /// The candidate's name.
    pub candidate: String,
    /// Fitted parameters, when given.
    pub k: Option<usize>,
    /// Choices fitted, when given.
    pub n: Option<usize>,
    /// Maximised log-likelihood.
    pub log_likelihood: f64,
    /// AIC = 2k − 2 log L.
    pub aic: f64,
    /// BIC = k ln n − 2 log L, when given.
    pub bic: Option<f64>,
    /// The likelihood-ratio statistic against random, when given.
    pub lr_random: Option<f64>,
    /// Fitted inverse temperature and its standard error (no β: empty).
    pub beta: Option<f64>,
    /// Standard error of β.
    pub se_beta: Option<f64>,
    /// ln β and its standard error, when given (β's interval on a log scale).
    pub ln_beta: Option<f64>,
    /// Standard error of ln β.
    pub se_ln_beta: Option<f64>,
    /// Fitted lapse rate (no ε: empty).
    pub epsilon: Option<f64>,
    /// Standard error of ε.
    pub se_epsilon: Option<f64>,
    /// Akaike weight within the scope, when given.
    pub akaike_weight: Option<f64>,
    /// Schwarz (BIC) weight within the scope, when given.
    pub schwarz_weight: Option<f64>,
    /// Why the fit is degenerate (an edge of the range, no information), if it is.
    pub degenerate: Option<String>,
}

/// One row of `choices.csv`: the probability a candidate, at its pooled fit, gave to one
/// recorded choice.
#[derive(Clone, Debug, PartialEq)]
pub struct ChoiceRow {
    /// The subject.
    pub subject: String,
    /// The recorded trial's id.
    pub trial: String,
    /// The step, from 1.
    pub step: usize,
    /// The candidate.
    pub candidate: String,
    /// The probability of the recorded choice.
    pub probability: f64,
}

/// One row of `subjects.csv`: a subject's best and second-best candidates.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectRow {
    /// The subject.
    pub subject: String,
    /// Its recorded choices, when given.
    pub n: Option<usize>,
    /// The best candidate by AIC of its own fits.
    pub best: String,
    /// Its Akaike weight.
    pub best_akaike_weight: Option<f64>,
    /// The runner-up, if any.
    pub second: Option<String>,
    /// Its Akaike weight.
    pub second_akaike_weight: Option<f64>,
}

/// A fit folder's contents.
#[derive(Clone, Debug, PartialEq)]
pub struct FitData {
    /// `fits.csv`, in file order.
    pub fits: Vec<FitRow>,
    /// `choices.csv`, when the folder has it.
    pub choices: Option<Vec<ChoiceRow>>,
    /// `subjects.csv`, when the folder has it.
    pub subjects: Option<Vec<SubjectRow>>,
    /// `groups.csv` (the group comparison), when the folder has it.
    pub groups: Option<Vec<lockbox_results::GroupRow>>,
}

impl FitData {
    /// Reads `dir/fits.csv` and, when present, `dir/choices.csv` and `dir/subjects.csv`.
    pub fn read(dir: &Path) -> Result<FitData, ReportError> {
        let fits_path = dir.join("fits.csv");
        if !fits_path.is_file() {
            return Err(ReportError::MissingFile { path: fits_path });
        }
        let fits = read_fits(&fits_path)?;
        let optional = |name: &str| Some(dir.join(name)).filter(|p| p.is_file());
        let choices = optional("choices.csv")
            .map(|p| read_choices(&p))
            .transpose()?;
        let subjects = optional("subjects.csv")
            .map(|p| read_subjects(&p))
            .transpose()?;
        let groups = optional(lockbox_results::GROUPS_FILE)
            .map(|p| super::group::read(&p))
            .transpose()?;
        Ok(FitData {
            fits,
            choices,
            subjects,
            groups,
        })
    }

    /// The pooled fits, in file order.
    pub fn pooled(&self) -> Vec<&FitRow> {
        self.fits.iter().filter(|f| f.scope == "pooled").collect()
    }
}

fn read_fits(path: &Path) -> Result<Vec<FitRow>, ReportError> {
    let t = Table::read(path)?;
    let scope = t.column("scope")?;
    let subject = t.optional("subject");
    let candidate = t.column("candidate")?;
    let log_likelihood = t.column("log_likelihood")?;
    let aic = t.column("aic")?;
    let opt = |name| t.optional(name);
    let mut rows = Vec::new();
    let mut seen = HashSet::new();
    for row in t.rows() {
        let scope_text = row.text(scope).to_owned();
        if scope_text != "pooled" && scope_text != "subject" {
            return Err(row.error(
                scope,
                format!("{scope_text:?}: expected `pooled` or `subject`"),
            ));
        }
        let fit = FitRow {
            subject: row.optional_text(subject).unwrap_or_default(),
            candidate: row.text(candidate).to_owned(),
            k: row.optional_count(opt("k"))?,
            n: row.optional_count(opt("n"))?,
            log_likelihood: row.number(log_likelihood)?,
            aic: row.number(aic)?,
            bic: row.optional_number(opt("bic"))?,
            lr_random: row.optional_number(opt("lr_random"))?,
            beta: row.optional_number(opt("beta"))?,
            se_beta: row.optional_number(opt("se_beta"))?,
            ln_beta: row.optional_number(opt("ln_beta"))?,
            se_ln_beta: row.optional_number(opt("se_ln_beta"))?,
            epsilon: row.optional_number(opt("epsilon"))?,
            se_epsilon: row.optional_number(opt("se_epsilon"))?,
            akaike_weight: row.optional_number(opt("akaike_weight"))?,
            schwarz_weight: row.optional_number(opt("schwarz_weight"))?,
            degenerate: row.flag(opt("degenerate")),
            scope: scope_text,
        };
        if fit.candidate.is_empty() {
            return Err(row.error(candidate, "empty; expected the candidate's name".into()));
        }
        if !seen.insert((
            fit.scope.clone(),
            fit.subject.clone(),
            fit.candidate.clone(),
        )) {
            return Err(ReportError::Row {
                path: t.path().to_owned(),
                line: row.line,
                problem: format!(
                    "a second {} fit of {}{}; each candidate is fitted once per scope",
                    fit.scope,
                    fit.candidate,
                    if fit.subject.is_empty() {
                        String::new()
                    } else {
                        format!(" to subject {}", fit.subject)
                    }
                ),
            });
        }
        rows.push(fit);
    }
    if !rows.iter().any(|r| r.scope == "pooled") {
        return Err(ReportError::NoData {
            path: path.to_owned(),
            problem: "no pooled fit (scope = pooled): nothing to rank".into(),
        });
    }
    Ok(rows)
}

fn read_choices(path: &Path) -> Result<Vec<ChoiceRow>, ReportError> {
    let t = Table::read(path)?;
    let subject = t.column("subject")?;
    let trial = t.column("trial")?;
    let step = t.column("step")?;
    let candidate = t.column("candidate")?;
    let probability = t.column("probability")?;
    t.rows()
        .map(|row| {
            let s = row.count(step)?;
            if s == 0 {
                return Err(row.error(step, "0: steps count from 1".into()));
            }
            Ok(ChoiceRow {
                subject: row.text(subject).to_owned(),
                trial: row.text(trial).to_owned(),
                step: s,
                candidate: row.text(candidate).to_owned(),
                probability: row.fraction(probability)?,
            })
        })
        .collect()
}

fn read_subjects(path: &Path) -> Result<Vec<SubjectRow>, ReportError> {
    let t = Table::read(path)?;
    let subject = t.column("subject")?;
    let best = t.column("best")?;
    let n = t.optional("n");
    let best_w = t.optional("best_akaike_weight");
    let second = t.optional("second");
    let second_w = t.optional("second_akaike_weight");
    t.rows()
        .map(|row| {
            Ok(SubjectRow {
                subject: row.text(subject).to_owned(),
                n: row.optional_count(n)?,
                best: row.text(best).to_owned(),
                best_akaike_weight: row.optional_number(best_w)?,
                second: row.optional_text(second),
                second_akaike_weight: row.optional_number(second_w)?,
            })
        })
        .collect()
}

/// One row of `recovery.csv`: a simulated subject, who generated it and what the fit found.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryRow {
    /// The layout simulated on.
    pub layout: String,
    /// The generating candidate.
    pub generator: String,
    /// The simulated subject.
    pub subject: String,
    /// The generator's β and ε (empty: the generator has none).
    pub true_beta: Option<f64>,
    /// The generator's ε.
    pub true_epsilon: Option<f64>,
    /// The candidate the fit ranked first.
    pub winner: String,
    /// Its Akaike weight.
    pub winner_akaike_weight: Option<f64>,
    /// The generator refitted: β, its standard error, ε and its standard error.
    pub fitted_beta: Option<f64>,
    /// Standard error of the fitted β.
    pub se_beta: Option<f64>,
    /// The fitted ε.
    pub fitted_epsilon: Option<f64>,
    /// Standard error of the fitted ε.
    pub se_epsilon: Option<f64>,
    /// Why the refit is degenerate, if it is.
    pub degenerate: Option<String>,
}

/// One row of `confusion.csv`: how often the subjects of a generator were assigned a candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfusionRow {
    /// The layout.
    pub layout: String,
    /// The generating candidate.
    pub generator: String,
    /// The candidate the fit assigned.
    pub assigned: String,
    /// How many subjects.
    pub count: usize,
    /// `count` over the generator's subjects.
    pub fraction: f64,
}

/// A recovery folder's contents.
#[derive(Clone, Debug, PartialEq)]
pub struct RecoveryData {
    /// `recovery.csv`, when the folder has it.
    pub recovery: Vec<RecoveryRow>,
    /// `confusion.csv`.
    pub confusion: Vec<ConfusionRow>,
}

impl RecoveryData {
    /// Reads `dir/confusion.csv` and `dir/recovery.csv`.
    pub fn read(dir: &Path) -> Result<RecoveryData, ReportError> {
        for name in ["confusion.csv", "recovery.csv"] {
            if !dir.join(name).is_file() {
                return Err(ReportError::MissingFile {
                    path: dir.join(name),
                });
            }
        }
        let data = RecoveryData {
            recovery: read_recovery(&dir.join("recovery.csv"))?,
            confusion: read_confusion(&dir.join("confusion.csv"))?,
        };
        if data.confusion.is_empty() {
            return Err(ReportError::NoData {
                path: dir.join("confusion.csv"),
                problem: "no rows: no generator was recovered".into(),
            });
        }
        Ok(data)
    }

    /// The layouts, in order of first appearance.
    pub fn layouts(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        let names = self
            .confusion
            .iter()
            .map(|c| &c.layout)
            .chain(self.recovery.iter().map(|r| &r.layout));
        for name in names {
            if !out.contains(name) {
                out.push(name.clone());
            }
        }
        out
    }
}

fn read_recovery(path: &Path) -> Result<Vec<RecoveryRow>, ReportError> {
    let t = Table::read(path)?;
    let layout = t.column("layout")?;
    let generator = t.column("generator")?;
    let subject = t.column("subject")?;
    let winner = t.column("winner")?;
    let opt = |name| t.optional(name);
    t.rows()
        .map(|row| {
            Ok(RecoveryRow {
                layout: row.text(layout).to_owned(),
                generator: row.text(generator).to_owned(),
                subject: row.text(subject).to_owned(),
                true_beta: row.optional_number(opt("true_beta"))?,
                true_epsilon: row.optional_number(opt("true_epsilon"))?,
                winner: row.text(winner).to_owned(),
                winner_akaike_weight: row.optional_number(opt("winner_akaike_weight"))?,
                fitted_beta: row.optional_number(opt("fitted_beta"))?,
                se_beta: row.optional_number(opt("se_beta"))?,
                fitted_epsilon: row.optional_number(opt("fitted_epsilon"))?,
                se_epsilon: row.optional_number(opt("se_epsilon"))?,
                degenerate: row.flag(opt("degenerate")),
            })
        })
        .collect()
}

fn read_confusion(path: &Path) -> Result<Vec<ConfusionRow>, ReportError> {
    let t = Table::read(path)?;
    let layout = t.column("layout")?;
    let generator = t.column("generator")?;
    let assigned = t.column("assigned")?;
    let count = t.column("count")?;
    let fraction = t.column("fraction")?;
    let mut seen = HashSet::new();
    t.rows()
        .map(|row| {
            let c = ConfusionRow {
                layout: row.text(layout).to_owned(),
                generator: row.text(generator).to_owned(),
                assigned: row.text(assigned).to_owned(),
                count: row.count(count)?,
                fraction: row.fraction(fraction)?,
            };
            if !seen.insert((c.layout.clone(), c.generator.clone(), c.assigned.clone())) {
                return Err(ReportError::Row {
                    path: t.path().to_owned(),
                    line: row.line,
                    problem: format!(
                        "a second cell for generator {} assigned {} on {}",
                        c.generator, c.assigned, c.layout
                    ),
                });
            }
            Ok(c)
        })
        .collect()
}
