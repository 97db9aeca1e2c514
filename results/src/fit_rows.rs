//! The rows of the files `lockbox fit` writes (docs/fitting.md, "Output"), defined once: the
//! engine writes them and the fit report reads them through these structs, as the sweep's rows
//! above.
//!
//! [`FitRow`] is a row of `fits.csv`, [`ChoiceRow`] of `choices.csv`, [`SubjectRow`] of
//! `subjects.csv`, and with `--recover` [`RecoveryRow`] of `recovery.csv` and [`ConfusionRow`]
//! of `confusion.csv`. A fit's floats are spelled as [`codec::float_text_compact`] writes them
//! — the shortest text that reads back exactly, with an exponent when very small or large
//! (`2.0`, `1.15e-170`), infinities `Inf` — unlike a sweep's, which never use an exponent; they
//! read back from either spelling. A missing value is an empty field.
//!
//! Unlike a sweep's files, a fit's `model` column is always there (empty for `random`), so a
//! fit's file has [`Row::COLUMNS`] in full, never [`Row::columns`] without the model.
//!
//! ```
//! use lockbox_results::fit_rows::{ConfusionRow, FitRow};
//! use lockbox_results::Row;
//!
//! assert_eq!(FitRow::FILE, "fits.csv");
//! assert_eq!(FitRow::COLUMNS[..3], ["scope", "subject", "candidate"]);
//! assert_eq!(ConfusionRow::COLUMNS, ["layout", "generator", "assigned", "count", "fraction"]);
//! ```

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use crate::codec;
use crate::{format, Row};

/// The name of the file of [`FitRow`]s.
pub const FITS_FILE: &str = "fits.csv";

/// The name of the file of [`ChoiceRow`]s.
pub const CHOICES_FILE: &str = "choices.csv";

/// The name of the file of [`SubjectRow`]s.
pub const SUBJECTS_FILE: &str = "subjects.csv";

/// The name of the file of [`RecoveryRow`]s.
pub const RECOVERY_FILE: &str = "recovery.csv";

/// The name of the file of [`ConfusionRow`]s.
pub const CONFUSION_FILE: &str = "confusion.csv";

/// The scope of a fit of every subject's choices together.
pub const POOLED: &str = "pooled";

/// The scope of a fit of one subject's choices.
pub const SUBJECT: &str = "subject";

row! {
    /// One row of `fits.csv`: a candidate's maximum-likelihood fit, pooled or to one subject.
    ///
    /// The columns from `best` on are optional when reading: a file trimmed to the tidy
    /// columns before them (as the report's test fixtures are) reads with them empty.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct FitRow in FITS_FILE, added [best, params, prior_alpha, prior_beta, model] {
        /// [`POOLED`] (every subject together) or [`SUBJECT`].
        pub scope: String,
        /// The subject (empty for a pooled fit).
        pub subject: String,
        /// The candidate's name (`maxce/uniform`, `maxce.rhai(k=2)/uniform`).
        pub candidate: String,
        /// Its strategy.
        pub strategy: String,
        /// Its prior (empty for candidates that do not read the belief: random, expert).
        pub prior: String,
        /// The most joints a hypothesis of its belief may name.
        pub parents: usize,
        /// The number of fitted parameters.
        pub k: usize,
        /// The number of choices fitted.
        pub n: usize,
        /// The maximised log-likelihood.
        #[serde(with = "format::compact")]
        pub log_likelihood: f64,
        /// `2k − 2 ln L`.
        #[serde(with = "format::compact")]
        pub aic: f64,
        /// `k ln n − 2 ln L`.
        #[serde(with = "format::compact")]
        pub bic: f64,
        /// The likelihood-ratio statistic against random choice, `2 (ln L − ln L_random)`.
        #[serde(with = "format::compact")]
        pub lr_random: f64,
        /// The log-likelihood of uniform random choice on the same choices.
        #[serde(with = "format::compact")]
        pub log_likelihood_random: f64,
        /// The fitted inverse temperature (empty: the candidate has none).
        #[serde(with = "format::compact_option")]
        pub beta: Option<f64>,
        /// Its standard error by the delta method (empty: none, or degenerate).
        #[serde(with = "format::compact_option")]
        pub se_beta: Option<f64>,
        /// `ln β`, the scale it is fitted on.
        #[serde(with = "format::compact_option")]
        pub ln_beta: Option<f64>,
        /// The standard error of `ln β` from the observed information.
        #[serde(with = "format::compact_option")]
        pub se_ln_beta: Option<f64>,
        /// The fitted lapse rate (empty: the candidate has none).
        #[serde(with = "format::compact_option")]
        pub epsilon: Option<f64>,
        /// Its standard error by the delta method.
        #[serde(with = "format::compact_option")]
        pub se_epsilon: Option<f64>,
        /// The Akaike weight within the scope.
        #[serde(with = "format::compact")]
        pub akaike_weight: f64,
        /// The Schwarz (BIC) weight within the scope.
        #[serde(with = "format::compact")]
        pub schwarz_weight: f64,
        /// The rank by AIC within the scope, 1 = best.
        pub rank: usize,
        /// Why the fit is degenerate (a parameter at an edge of its range, information not
        /// positive definite), if it is; commas are written as `;`.
        pub degenerate: Option<String>,
        /// Whether this is the scope's rank-1 row.
        #[serde(default)]
        pub best: bool,
        /// A script strategy's parameters, `name=value` joined by `;`.
        #[serde(default)]
        pub params: String,
        /// The belief cells' Beta prior α (empty for random and expert).
        #[serde(default, with = "format::compact_option")]
        pub prior_alpha: Option<f64>,
        /// The belief cells' Beta prior β.
        #[serde(default, with = "format::compact_option")]
        pub prior_beta: Option<f64>,
        /// The belief model (empty for random).
        #[serde(default)]
        pub model: Option<String>,
    }
}

row! {
    /// One row of `choices.csv`: the probability a candidate at its pooled fit gave one
    /// recorded choice.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct ChoiceRow in CHOICES_FILE {
        /// The subject, as the recorded data name it.
        pub subject: String,
        /// The recorded trial's id.
        pub trial: String,
        /// The action within the trial, from 1.
        pub step: usize,
        /// The joint chosen, by its name in the layout.
        pub joint: String,
        /// The candidate.
        pub candidate: String,
        /// The probability it gave the choice.
        #[serde(with = "format::compact")]
        pub probability: f64,
    }
}

row! {
    /// One row of `subjects.csv` (`--per-subject`): a subject's best and second-best
    /// candidates by the AIC of its own fits.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct SubjectRow in SUBJECTS_FILE {
        /// The subject.
        pub subject: String,
        /// Its recorded choices.
        pub n: usize,
        /// Its best candidate.
        pub best: String,
        /// That candidate's Akaike weight.
        #[serde(with = "format::compact")]
        pub best_akaike_weight: f64,
        /// The runner-up (empty with one candidate).
        pub second: Option<String>,
        /// Its Akaike weight.
        #[serde(with = "format::compact_option")]
        pub second_akaike_weight: Option<f64>,
    }
}

row! {
    /// One row of `recovery.csv` (`--recover`): a simulated subject, its generator and what
    /// the fit found.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct RecoveryRow in RECOVERY_FILE {
        /// The layout simulated on.
        pub layout: String,
        /// The generating candidate.
        pub generator: String,
        /// The subject's id: the engine writes its index within its layout × generator ×
        /// parameter point (`0`, `1`, …).
        pub subject: String,
        /// The generator's true β (empty: it has none).
        #[serde(with = "format::compact_option")]
        pub true_beta: Option<f64>,
        /// The generator's true ε.
        #[serde(with = "format::compact_option")]
        pub true_epsilon: Option<f64>,
        /// The candidate ranked first by AIC.
        pub winner: String,
        /// Its Akaike weight.
        #[serde(with = "format::compact")]
        pub winner_akaike_weight: f64,
        /// The generator's own fit to the subject: β (empty: no β, or the generator is not
        /// among the candidates).
        #[serde(with = "format::compact_option")]
        pub fitted_beta: Option<f64>,
        /// Its standard error.
        #[serde(with = "format::compact_option")]
        pub se_beta: Option<f64>,
        /// The fitted ε.
        #[serde(with = "format::compact_option")]
        pub fitted_epsilon: Option<f64>,
        /// Its standard error.
        #[serde(with = "format::compact_option")]
        pub se_epsilon: Option<f64>,
        /// Why the generator's fit is degenerate, if it is (commas written as `;`).
        pub degenerate: Option<String>,
    }
}

row! {
    /// One row of `confusion.csv` (`--recover`): how many subjects of a generator were
    /// assigned a candidate, zeros included.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct ConfusionRow in CONFUSION_FILE {
        /// The layout.
        pub layout: String,
        /// The generating candidate.
        pub generator: String,
        /// The candidate assigned (AIC rank 1).
        pub assigned: String,
        /// How many subjects.
        pub count: usize,
        /// `count` over the generator's subjects on the layout.
        #[serde(with = "format::compact")]
        pub fraction: f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv_of<T: Row>(rows: &[T]) -> String {
        let mut out = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new());
        out.write_record(T::COLUMNS).unwrap();
        for row in rows {
            out.serialize(row).unwrap();
        }
        String::from_utf8(out.into_inner().unwrap()).unwrap()
    }

    fn read_back<T: Row>(text: &str) -> Vec<T> {
        csv::Reader::from_reader(text.as_bytes())
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap()
    }

    fn fit() -> FitRow {
        FitRow {
            scope: POOLED.into(),
            subject: String::new(),
            candidate: "mine.rhai(k=2)/uniform".into(),
            strategy: "mine.rhai".into(),
            prior: "uniform".into(),
            parents: 1,
            k: 2,
            n: 300,
            log_likelihood: -250.5,
            aic: 505.0,
            bic: 512.4077552789821,
            lr_random: 2.0,
            log_likelihood_random: -251.5,
            beta: Some(3.75),
            se_beta: None,
            ln_beta: Some(1.3217558399823195),
            se_ln_beta: None,
            epsilon: Some(6.14421235332821e-6),
            se_epsilon: None,
            akaike_weight: 1.15e-170,
            schwarz_weight: 1.0,
            rank: 2,
            degenerate: Some("ε at its lower edge (ε ≈ 6e-6)".into()),
            best: false,
            params: "k=2;c=0.5".into(),
            prior_alpha: Some(0.1),
            prior_beta: Some(0.1),
            model: Some("exact".into()),
        }
    }

    #[test]
    fn a_fit_row_is_spelled_compactly_and_reads_back() {
        let row = fit();
        let text = csv_of(std::slice::from_ref(&row));
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), FitRow::COLUMNS.join(","));
        assert_eq!(
            lines.next().unwrap(),
            "pooled,,mine.rhai(k=2)/uniform,mine.rhai,uniform,1,2,300,-250.5,505.0,\
             512.4077552789821,2.0,-251.5,3.75,,1.3217558399823195,,6.14421235332821e-6,,\
             1.15e-170,1.0,2,ε at its lower edge (ε ≈ 6e-6),false,k=2;c=0.5,0.1,0.1,exact"
        );
        assert_eq!(read_back::<FitRow>(&text), [row]);
    }

    #[test]
    fn a_fits_file_without_the_added_columns_reads_with_them_empty() {
        let row = fit();
        let text = csv_of(std::slice::from_ref(&row));
        let cut = |line: &str| line.splitn(24, ',').take(23).collect::<Vec<_>>().join(",");
        let old: String = text.lines().map(|l| cut(l) + "\n").collect();
        assert!(old.starts_with("scope,") && old.lines().next().unwrap().ends_with(",degenerate"));
        let back = read_back::<FitRow>(&old);
        let expected = FitRow {
            best: false,
            params: String::new(),
            prior_alpha: None,
            prior_beta: None,
            model: None,
            ..row
        };
        assert_eq!(back, [expected]);
        assert!(FitRow::required_columns().ends_with(&["rank", "degenerate"]));
    }

    #[test]
    fn infinities_and_quoted_fields_round_trip() {
        let row = FitRow {
            subject: "a, the first".into(),
            aic: f64::INFINITY,
            log_likelihood: f64::NEG_INFINITY,
            degenerate: None,
            model: None,
            ..fit()
        };
        let text = csv_of(std::slice::from_ref(&row));
        assert!(text.contains(",\"a, the first\","), "{text}");
        assert!(text.contains(",-Inf,Inf,"), "{text}");
        assert_eq!(read_back::<FitRow>(&text), [row]);
    }

    #[test]
    fn the_other_rows_round_trip() {
        let choice = ChoiceRow {
            subject: "007".into(),
            trial: "day1".into(),
            step: 3,
            joint: "door1".into(),
            candidate: "expert".into(),
            probability: 0.5,
        };
        let text = csv_of(std::slice::from_ref(&choice));
        assert!(text.ends_with("\n007,day1,3,door1,expert,0.5\n"), "{text}");
        assert_eq!(read_back::<ChoiceRow>(&text), [choice]);
        let subject = SubjectRow {
            subject: "a".into(),
            n: 30,
            best: "maxce/uniform".into(),
            best_akaike_weight: 1.0,
            second: None,
            second_akaike_weight: None,
        };
        let text = csv_of(std::slice::from_ref(&subject));
        assert!(text.ends_with("\na,30,maxce/uniform,1.0,,\n"), "{text}");
        assert_eq!(read_back::<SubjectRow>(&text), [subject]);
        let recovered = RecoveryRow {
            layout: "robot".into(),
            generator: "random".into(),
            subject: "4".into(),
            true_beta: None,
            true_epsilon: Some(0.1),
            winner: "random".into(),
            winner_akaike_weight: 0.25,
            fitted_beta: None,
            se_beta: None,
            fitted_epsilon: None,
            se_epsilon: None,
            degenerate: None,
        };
        let text = csv_of(std::slice::from_ref(&recovered));
        assert!(
            text.ends_with("\nrobot,random,4,,0.1,random,0.25,,,,,\n"),
            "{text}"
        );
        assert_eq!(read_back::<RecoveryRow>(&text), [recovered]);
        let cell = ConfusionRow {
            layout: "robot".into(),
            generator: "random".into(),
            assigned: "expert".into(),
            count: 0,
            fraction: 0.0,
        };
        let text = csv_of(std::slice::from_ref(&cell));
        assert!(text.ends_with("\nrobot,random,expert,0,0.0\n"), "{text}");
        assert_eq!(read_back::<ConfusionRow>(&text), [cell]);
    }
}
