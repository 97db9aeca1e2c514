//! Which strategy and prior explain recorded behaviour (docs/fitting.md).
//!
//! Each candidate model (a strategy × a prior, [`candidate`]) gives every recorded choice a
//! probability: a softmax of the strategy's scores at inverse temperature `β`, mixed with a
//! lapse `ε` towards uniform ([`likelihood`]). `β` and `ε` are fitted by maximum likelihood on
//! log and logit scales (Newton steps on the analytic derivatives of the table, `table.rs`) with
//! standard errors from the observed information ([`optimize`]);
//! candidates are compared by AIC, BIC, their weights and the likelihood ratio against random
//! choice. [`simulate`] draws synthetic subjects from a candidate with known parameters, for
//! recovery checks and the example data set.

pub mod candidate;
pub mod candidates_file;
pub mod evidence;
pub mod group;
pub mod likelihood;
pub(crate) mod optimize;
pub mod output;
pub mod profile;
pub mod recover;
pub mod simulate;
mod table;

use std::fmt;

use lockbox_results::fit_rows::FitRow as FitsCsvRow;
use lockbox_results::Row;

use crate::layout::Layout;
use crate::recorded::RecordedData;

pub use candidate::{Candidate, Kind};
use likelihood::{ceiling_at_lapse, log_likelihood_random, Choice};
use optimize::{maximise_newton, maximise_profiled, BETA, EPSILON, LN_BETA_RANGE, LOGIT_EPS_RANGE};
pub use profile::ProfileInterval;
use table::{ChoiceTable, Local};

/// Why a fit could not be made; the message names the candidate, file or key.
#[derive(Clone, Debug, PartialEq)]
pub struct FitError(pub String);

impl FitError {
    /// An error saying `message`.
    pub fn new(message: impl Into<String>) -> FitError {
        FitError(message.into())
    }
}

impl fmt::Display for FitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FitError {}

/// The fitted parameters of one candidate on some choices.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamFit {
    /// The maximised log-likelihood.
    pub log_likelihood: f64,
    /// The number of fitted parameters `k`.
    pub k: usize,
    /// The number of choices `n`.
    pub n: usize,
    /// `β` (`None` for candidates without scores).
    pub beta: Option<f64>,
    /// Its standard error by the delta method, `β · se(ln β)`.
    pub se_beta: Option<f64>,
    /// `ln β` and its standard error.
    pub ln_beta: Option<(f64, Option<f64>)>,
    /// `ε` (`None` for random).
    pub epsilon: Option<f64>,
    /// Its standard error by the delta method, `ε (1 − ε) · se(logit ε)`.
    pub se_epsilon: Option<f64>,
    /// Why the fit is degenerate, if it is.
    pub degenerate: Option<String>,
    /// The log-likelihood of uniform random choice on the same data.
    pub log_likelihood_random: f64,
    /// The choices whose probability depends on `β` ([`evidence::informative`]; `None`
    /// without `β`).
    pub informative: Option<usize>,
    /// `ln β`'s 95 % profile-likelihood interval (`None` without `β`, or when not computed).
    pub ln_beta_profile: Option<ProfileInterval>,
    /// `logit ε`'s 95 % profile-likelihood interval (`None` without `ε`, or when not computed).
    pub logit_epsilon_profile: Option<ProfileInterval>,
}

impl ParamFit {
    /// `2k − 2 ln L`.
    pub fn aic(&self) -> f64 {
        2.0 * self.k as f64 - 2.0 * self.log_likelihood
    }

    /// `k ln n − 2 ln L`.
    pub(crate) fn bic(&self) -> f64 {
        self.k as f64 * (self.n as f64).ln() - 2.0 * self.log_likelihood
    }

    /// The likelihood-ratio statistic against random choice, `2 (ln L − ln L_random)`.
    pub(crate) fn lr_random(&self) -> f64 {
        2.0 * (self.log_likelihood - self.log_likelihood_random)
    }

    /// The p-value of [`ParamFit::lr_random`] against `χ²` with `k` degrees of freedom (`None`
    /// for random, `k = 0`): docs/fitting.md, "Verdicts".
    pub fn p_random(&self) -> Option<f64> {
        (self.k > 0).then(|| evidence::chi_square_survival(self.k, self.lr_random()))
    }

    /// What a reader should know before trusting this fit, beside `degenerate`: profile
    /// intervals open at an edge, Wald and profile intervals that disagree, too few
    /// informative choices.
    pub fn flags(&self) -> Vec<String> {
        let mut flags = Vec::new();
        // The Wald intervals on the fitted scales: `ln β ± 1.96 se(ln β)`, and for ε
        // `logit ε ± 1.96 se(logit ε)` with `se(logit ε) = se(ε) / (ε (1 − ε))`.
        let ln_beta = self.ln_beta.and_then(|(u, se)| se.map(|s| (u, s)));
        let logit_epsilon = match (self.epsilon, self.se_epsilon) {
            (Some(e), Some(se)) => Some(((e / (1.0 - e)).ln(), se / (e * (1.0 - e)))),
            _ => None,
        };
        for (name, profile, estimate) in [
            ("β", self.ln_beta_profile, ln_beta),
            ("ε", self.logit_epsilon_profile, logit_epsilon),
        ] {
            let Some(p) = profile else { continue };
            for (open, edge) in [(p.open_low, "lower"), (p.open_high, "upper")] {
                if open {
                    flags.push(format!("{name}'s profile interval open at its {edge} edge"));
                }
            }
            if let Some((x, se)) = estimate {
                if profile::disagree(&p, x, se) {
                    flags.push(format!("Wald and profile intervals of {name} disagree"));
                }
            }
        }
        if let Some(n) = self.informative {
            if n < lockbox_results::fit_rows::MIN_INFORMATIVE {
                flags.push(format!(
                    "{n} informative choices (fewer than {}): β rests on too few",
                    lockbox_results::fit_rows::MIN_INFORMATIVE
                ));
            }
        }
        flags
    }
}

/// The number of threads fits and recoveries run on (rayon's pool; `RAYON_NUM_THREADS` sets
/// it), as manifests record it.
pub fn threads() -> usize {
    rayon::current_num_threads()
}

/// The starts of the expert's search over `logit ε` (its likelihood is concave in `ε`, so
/// they meet; the belief candidates' two-parameter search is `maximise_profiled`'s).
const STARTS_LOGIT_EPS: [f64; 3] = [-3.0, 0.0, 2.0];

/// Fits `kind`'s parameters to `choices` by maximum likelihood, with profile-likelihood
/// intervals when `intervals` (a recovery, which writes none, skips their cost).
pub(crate) fn fit_choices(kind: Kind, choices: &[Choice], intervals: bool) -> ParamFit {
    // Every evaluation below goes through the table, built once.
    let table = ChoiceTable::new(choices);
    let log_likelihood = |beta: f64, logit_eps: f64| table.log_likelihood(beta, logit_eps);
    let random = log_likelihood_random(choices);
    let base = ParamFit {
        log_likelihood: random,
        k: kind.n_params(),
        n: choices.len(),
        beta: None,
        se_beta: None,
        ln_beta: None,
        epsilon: None,
        se_epsilon: None,
        degenerate: None,
        log_likelihood_random: random,
        informative: None,
        ln_beta_profile: None,
        logit_epsilon_profile: None,
    };
    let eps_of = |v: f64| 1.0 / (1.0 + (-v).exp());
    // What the profile intervals know beforehand: at ε's upper edge the likelihood is at most
    // random choice's and a little (`ceiling_at_lapse`); elsewhere nothing.
    let ceiling = |edge: f64| {
        if edge >= LOGIT_EPS_RANGE.1 {
            ceiling_at_lapse(choices, edge)
        } else {
            f64::INFINITY
        }
    };
    let unknown = |_: f64| f64::INFINITY;
    match kind {
        Kind::Random => ParamFit {
            log_likelihood: log_likelihood(0.0, 0.0),
            ..base
        },
        Kind::Expert => {
            // β = e⁰ = 1; the one coordinate is logit ε.
            let local = |x: &[f64]| {
                let l = table.local(0.0, x[0]);
                Local {
                    value: l.value,
                    grad: [l.grad[1], 0.0],
                    hess: [[l.hess[1][1], 0.0], [0.0, 0.0]],
                }
            };
            let starts: Vec<Vec<f64>> = STARTS_LOGIT_EPS.iter().map(|&v| vec![v]).collect();
            let o = maximise_newton(&local, &[EPSILON], &starts);
            let eps = eps_of(o.x[0]);
            let bounds = [LOGIT_EPS_RANGE];
            ParamFit {
                log_likelihood: o.value,
                epsilon: Some(eps),
                se_epsilon: o.se.as_ref().map(|se| eps * (1.0 - eps) * se[0]),
                logit_epsilon_profile: intervals.then(|| {
                    let se = o.se.as_ref().map(|se| se[0]);
                    profile::interval_newton(&local, &bounds, &o.x, o.value, 0, se, &ceiling)
                }),
                degenerate: o.degenerate,
                ..base
            }
        }
        Kind::Scored(_) | Kind::Script { .. } => {
            let params = [BETA, EPSILON];
            let bounds = [LN_BETA_RANGE, LOGIT_EPS_RANGE];
            let local = |x: &[f64]| table.local(x[0], x[1]);
            // Where the likelihood does not depend on β, the lower edge (β → 0) is reported.
            let o = maximise_profiled(&local, &params);
            let beta = o.x[0].exp();
            let eps = eps_of(o.x[1]);
            ParamFit {
                log_likelihood: o.value,
                beta: Some(beta),
                se_beta: o.se.as_ref().map(|se| beta * se[0]),
                ln_beta: Some((o.x[0], o.se.as_ref().map(|se| se[0]))),
                epsilon: Some(eps),
                se_epsilon: o.se.as_ref().map(|se| eps * (1.0 - eps) * se[1]),
                informative: Some(evidence::count_informative(choices)),
                ln_beta_profile: intervals.then(|| {
                    let se = o.se.as_ref().map(|se| se[0]);
                    profile::interval_newton(&local, &bounds, &o.x, o.value, 0, se, &unknown)
                }),
                logit_epsilon_profile: intervals.then(|| {
                    let se = o.se.as_ref().map(|se| se[1]);
                    profile::interval_newton(&local, &bounds, &o.x, o.value, 1, se, &ceiling)
                }),
                degenerate: o.degenerate,
                ..base
            }
        }
    }
}

/// One row of a fit's results: a candidate on the pooled data or on one subject.
#[derive(Clone, Debug, PartialEq)]
pub struct FitRow {
    /// `pooled` or `subject`.
    pub scope: &'static str,
    /// The subject (empty when pooled).
    pub subject: String,
    /// The candidate.
    pub candidate: Candidate,
    /// Its fit.
    pub fit: ParamFit,
    /// Akaike weight within the scope.
    pub akaike_weight: f64,
    /// Schwarz (BIC) weight within the scope.
    pub schwarz_weight: f64,
    /// Rank by AIC within the scope (1 = best).
    pub rank: usize,
}

/// `exp(−Δ/2)` normalised over `values` (AIC or BIC values).
pub fn weights(values: &[f64]) -> Vec<f64> {
    let best = values.iter().copied().fold(f64::INFINITY, f64::min);
    let raw: Vec<f64> = values.iter().map(|v| (-(v - best) / 2.0).exp()).collect();
    let total: f64 = raw.iter().sum();
    raw.iter().map(|r| r / total).collect()
}

/// Each candidate's choices per trial of `data` (computed once: the expensive part).
pub(crate) fn all_choices(
    candidates: &[Candidate],
    layout: &Layout,
    data: &RecordedData,
) -> Result<Vec<Vec<Vec<Choice>>>, FitError> {
    use rayon::prelude::*;
    candidates
        .par_iter()
        .map(|c| {
            let mut prior = c.load_prior()?;
            data.trials
                .iter()
                .map(|t| candidate::choices(c, layout, prior.as_mut(), t))
                .collect()
        })
        .collect()
}

/// Fits every candidate to `data`, pooled and (when `per_subject`) per subject, ranked and
/// weighted within each scope.
pub fn fit_data(
    candidates: &[Candidate],
    layout: &Layout,
    data: &RecordedData,
    per_subject: bool,
) -> Result<Vec<FitRow>, FitError> {
    Ok(fit_all(candidates, layout, data, per_subject)?.rows)
}

/// A fit's rows with what every candidate said about every recorded choice (per candidate,
/// per trial of the data, per step), for the per-choice probabilities of `choices.csv`.
pub struct Fitted {
    /// The rows, pooled first, then each subject's block in order of first appearance.
    pub rows: Vec<FitRow>,
    /// `choices[c][t][s]`: candidate `c` on trial `t`'s step `s`.
    pub choices: Vec<Vec<Vec<Choice>>>,
}

/// [`fit_data`] keeping every candidate's choices. Scopes are fitted in parallel; every fit is
/// deterministic, so the rows do not depend on the number of threads.
pub fn fit_all(
    candidates: &[Candidate],
    layout: &Layout,
    data: &RecordedData,
    per_subject: bool,
) -> Result<Fitted, FitError> {
    fit_scopes(candidates, layout, data, per_subject, true)
}

/// [`fit_all`], with profile-likelihood intervals only when `intervals`.
pub(crate) fn fit_scopes(
    candidates: &[Candidate],
    layout: &Layout,
    data: &RecordedData,
    per_subject: bool,
    intervals: bool,
) -> Result<Fitted, FitError> {
    use rayon::prelude::*;
    let choices = all_choices(candidates, layout, data)?;
    let mut scopes: Vec<(&'static str, String)> = vec![("pooled", String::new())];
    if per_subject {
        scopes.extend(data.subjects().into_iter().map(|s| ("subject", s)));
    }
    // Every scope × candidate is its own task: the pooled fits are as costly as all the
    // subjects' together, so parallel scopes alone would leave the pooled block on one thread.
    let tasks: Vec<(usize, usize)> = (0..scopes.len())
        .flat_map(|s| (0..candidates.len()).map(move |c| (s, c)))
        .collect();
    let fits: Vec<ParamFit> = tasks
        .into_par_iter()
        .map(|(s, c)| {
            let (scope, subject) = &scopes[s];
            let picked: Vec<Choice> = choices[c]
                .iter()
                .zip(&data.trials)
                .filter(|(_, t)| *scope == "pooled" || t.subject == *subject)
                .flat_map(|(ch, _)| ch.iter().cloned())
                .collect();
            fit_choices(candidates[c].kind, &picked, intervals)
        })
        .collect();
    let mut fits = fits.into_iter();
    let blocks: Vec<Vec<FitRow>> = scopes
        .iter()
        .map(|(scope, subject)| {
            let mut block: Vec<FitRow> = candidates
                .iter()
                .zip(fits.by_ref())
                .map(|(c, fit)| FitRow {
                    scope,
                    subject: subject.clone(),
                    candidate: c.clone(),
                    fit,
                    akaike_weight: 0.0,
                    schwarz_weight: 0.0,
                    rank: 0,
                })
                .collect();
            rank(&mut block);
            block
        })
        .collect();
    Ok(Fitted {
        rows: blocks.into_iter().flatten().collect(),
        choices,
    })
}

/// `(β, logit ε)` at which `fit` evaluates its candidate's choices: the fitted values, and for
/// parameters the candidate does not have, values its likelihood does not depend on.
pub(crate) fn fitted_point(fit: &ParamFit) -> (f64, f64) {
    let beta = fit.beta.unwrap_or(1.0);
    let logit = fit.epsilon.map(|e| (e / (1.0 - e)).ln()).unwrap_or(0.0);
    (beta, logit)
}

/// One scope's rows in the order of its ranking: by AIC, ties (which share a rank) fewer
/// parameters first, then by name (`lockbox_results::fit_rows::ranking`).
pub fn ranked<'a>(block: &[&'a FitRow]) -> Vec<&'a FitRow> {
    let entries: Vec<(f64, usize, &str)> = block
        .iter()
        .map(|r| (r.fit.aic(), r.fit.k, r.candidate.name.as_str()))
        .collect();
    lockbox_results::fit_rows::ranking(&entries)
        .into_iter()
        .map(|(i, _)| block[i])
        .collect()
}

/// Weights and AIC ranks within one scope; AICs within `AIC_TIE` share a rank.
fn rank(block: &mut [FitRow]) {
    let aic: Vec<f64> = block.iter().map(|r| r.fit.aic()).collect();
    let bic: Vec<f64> = block.iter().map(|r| r.fit.bic()).collect();
    let (wa, wb) = (weights(&aic), weights(&bic));
    let entries: Vec<(f64, usize, &str)> = block
        .iter()
        .map(|r| (r.fit.aic(), r.fit.k, r.candidate.name.as_str()))
        .collect();
    let ranks = lockbox_results::fit_rows::ranking(&entries);
    for (i, rank) in ranks {
        block[i].rank = rank;
    }
    for (i, row) in block.iter_mut().enumerate() {
        row.akaike_weight = wa[i];
        row.schwarz_weight = wb[i];
    }
}

/// The columns of `fits.csv` (docs/fitting.md, "Output"), from its row in `lockbox-results`:
/// the tidy columns, then `best` (`true` on each scope's rank-1 row), `params` (a script
/// strategy's parameters, `name=value` joined by `;`), the cells' Beta prior `prior_alpha`,
/// `prior_beta` and the belief `model`.
pub const FITS_COLUMNS: &[&str] = FitsCsvRow::COLUMNS;

/// The CSV text of `rows`, the header of `T` first (even with no rows, so that an empty fit
/// still names its columns); fields holding a comma or a quote are quoted (RFC 4180).
pub(crate) fn rows_csv<T: Row>(rows: impl IntoIterator<Item = T>) -> String {
    let mut out = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    out.write_record(T::COLUMNS).expect("writing to memory");
    for row in rows {
        out.serialize(row).expect("writing to memory");
    }
    let bytes = out.into_inner().expect("writing to memory");
    String::from_utf8(bytes).expect("every field is text")
}

/// A reason a fit is degenerate as a field of a fit's files: commas written as `;`, so that
/// the field is never quoted.
pub(crate) fn reason_field(reason: &Option<String>) -> Option<String> {
    reason.as_ref().map(|r| r.replace(',', ";"))
}

/// `1 / (1 + e^{−v})`: ε from `logit ε`.
fn logistic(v: f64) -> f64 {
    1.0 / (1.0 + (-v).exp())
}

impl FitRow {
    /// This row as `fits.csv` holds it.
    pub fn to_row(&self) -> FitsCsvRow {
        let f = &self.fit;
        let c = &self.candidate;
        let belief = c.kind.reads_belief();
        let params: Vec<String> = c.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
        FitsCsvRow {
            scope: self.scope.to_string(),
            subject: self.subject.clone(),
            candidate: c.name.clone(),
            strategy: c.strategy.clone(),
            prior: if belief {
                c.prior.clone()
            } else {
                String::new()
            },
            parents: c.parents,
            k: f.k,
            n: f.n,
            log_likelihood: f.log_likelihood,
            aic: f.aic(),
            bic: f.bic(),
            lr_random: f.lr_random(),
            log_likelihood_random: f.log_likelihood_random,
            beta: f.beta,
            se_beta: f.se_beta,
            ln_beta: f.ln_beta.map(|(u, _)| u),
            se_ln_beta: f.ln_beta.and_then(|(_, s)| s),
            epsilon: f.epsilon,
            se_epsilon: f.se_epsilon,
            akaike_weight: self.akaike_weight,
            schwarz_weight: self.schwarz_weight,
            rank: self.rank,
            degenerate: reason_field(&f.degenerate),
            best: self.rank == 1,
            params: params.join(";"),
            prior_alpha: belief.then_some(c.beta_prior.alpha),
            prior_beta: belief.then_some(c.beta_prior.beta),
            model: (c.kind != Kind::Random).then(|| c.model_name.clone()),
            p_random: f.p_random(),
            informative: f.informative,
            profile_beta_low: f.ln_beta_profile.map(|p| p.low.exp()),
            profile_beta_high: f.ln_beta_profile.map(|p| p.high.exp()),
            profile_epsilon_low: f.logit_epsilon_profile.map(|p| logistic(p.low)),
            profile_epsilon_high: f.logit_epsilon_profile.map(|p| logistic(p.high)),
            flags: Some(f.flags().join("; ")).filter(|t| !t.is_empty()),
        }
    }
}

/// The tidy CSV of `rows` (`fits.csv`, [`FITS_COLUMNS`]).
pub fn to_csv(rows: &[FitRow]) -> String {
    rows_csv(rows.iter().map(FitRow::to_row))
}

#[cfg(test)]
mod tests;
