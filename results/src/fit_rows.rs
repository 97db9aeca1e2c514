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
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct FitRow in FITS_FILE, added [
        best, params, prior_alpha, prior_beta, model, p_random, informative, profile_beta_low,
        profile_beta_high, profile_epsilon_low, profile_epsilon_high, flags
    ] {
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
        /// The p-value of `lr_random` as a likelihood-ratio test against random choice, `χ²`
        /// with `k` degrees of freedom (empty for random, `k = 0`); see [`chance_verdict`].
        #[serde(default, with = "format::compact_option")]
        pub p_random: Option<f64>,
        /// The choices whose probability under the candidate depends on `β` (empty for
        /// candidates without `β`): docs/fitting.md, "Informative choices".
        #[serde(default)]
        pub informative: Option<usize>,
        /// The lower end of β's 95 % profile-likelihood interval (the lower edge of its range,
        /// `e⁻⁸`, when the interval is open there; `flags` says so).
        #[serde(default, with = "format::compact_option")]
        pub profile_beta_low: Option<f64>,
        /// The upper end of β's profile-likelihood interval.
        #[serde(default, with = "format::compact_option")]
        pub profile_beta_high: Option<f64>,
        /// The lower end of ε's 95 % profile-likelihood interval.
        #[serde(default, with = "format::compact_option")]
        pub profile_epsilon_low: Option<f64>,
        /// The upper end of ε's profile-likelihood interval.
        #[serde(default, with = "format::compact_option")]
        pub profile_epsilon_high: Option<f64>,
        /// What a reader should know before trusting the row, `; `-separated: a profile
        /// interval open at an edge, Wald and profile intervals that disagree, too few
        /// informative choices (docs/fitting.md, "Verdicts").
        #[serde(default)]
        pub flags: Option<String>,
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

/// AIC values closer than this tie (docs/fitting.md, "Ties"): the fits are maximised to
/// about 10⁻⁹ in log-likelihood, so a smaller difference is the optimiser's, not the data's.
pub const AIC_TIE: f64 = 1e-6;

/// The level below which a likelihood ratio against random beats chance.
pub const CHANCE_LEVEL: f64 = 0.05;

/// Fewer informative choices than this, for a candidate with `β`, are flagged: `β` is then
/// fitted to a handful of choices (docs/fitting.md, "Informative choices").
pub const MIN_INFORMATIVE: usize = 10;

/// One scope's ranking by AIC: the order of `entries` (`(aic, k, name)`), best first, each with
/// its rank. AICs within [`AIC_TIE`] of the first of a group tie: they share the group's rank
/// (1, 1, 3, …) and are listed fewer parameters first, then by name.
pub fn ranking(entries: &[(f64, usize, &str)]) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..entries.len()).collect();
    order.sort_by(|&a, &b| entries[a].0.total_cmp(&entries[b].0));
    let mut ranked = Vec::with_capacity(order.len());
    let mut start = 0;
    while start < order.len() {
        let first = entries[order[start]].0;
        let tied = |i: &usize| {
            let aic = entries[*i].0;
            aic == first || (aic - first).abs() <= AIC_TIE
        };
        let end = start + order[start..].iter().take_while(|i| tied(i)).count();
        let mut group = order[start..end].to_vec();
        group.sort_by(|&a, &b| (entries[a].1, entries[a].2).cmp(&(entries[b].1, entries[b].2)));
        ranked.extend(group.into_iter().map(|i| (i, start + 1)));
        start = end;
    }
    ranked
}

/// A p-value as the verdicts print it: three decimals, or two significant digits with an
/// exponent below 0.001 (`1.2e-30`); `< 1e-300` when it underflowed.
pub fn p_text(p: f64) -> String {
    if p >= 0.001 {
        format!("{p:.3}")
    } else if p > 0.0 {
        format!("{p:.1e}")
    } else {
        "< 1e-300".into()
    }
}

/// What one scope's fits say about chance, in the words `lockbox fit` prints and the fit page
/// shows: "no candidate explains these data better than chance (likelihood ratio p = …)" when
/// no candidate's [`FitRow::p_random`] is below [`CHANCE_LEVEL`], naming the closest; else the
/// best candidate by AIC (ties named together) and its p. `None` without a tested candidate.
pub fn chance_verdict(rows: &[&FitRow]) -> Option<String> {
    let entries: Vec<(f64, usize, &str)> = rows
        .iter()
        .map(|r| (r.aic, r.k, r.candidate.as_str()))
        .collect();
    let order = ranking(&entries);
    let tested: Vec<(&FitRow, f64, usize)> = order
        .iter()
        .filter_map(|&(i, rank)| rows[i].p_random.map(|p| (rows[i], p, rank)))
        .collect();
    let closest = tested.iter().min_by(|a, b| a.1.total_cmp(&b.1)).copied()?;
    if closest.1 >= CHANCE_LEVEL {
        return Some(format!(
            "no candidate explains these data better than chance (likelihood ratio p = {} for \
             the closest, {})",
            p_text(closest.1),
            closest.0.candidate
        ));
    }
    let best_rank = tested[0].2;
    let best: Vec<&(&FitRow, f64, usize)> = tested
        .iter()
        .filter(|t| t.2 == best_rank && t.1 < CHANCE_LEVEL)
        .collect();
    let named = if best.is_empty() {
        vec![&closest]
    } else {
        best
    };
    let names: Vec<&str> = named.iter().map(|t| t.0.candidate.as_str()).collect();
    let p: Vec<String> = named.iter().map(|t| p_text(t.1)).collect();
    Some(if names.len() == 1 {
        format!(
            "{} explains these data better than chance (likelihood ratio p = {})",
            names[0], p[0]
        )
    } else {
        format!(
            "{} tie (equal AIC) and explain these data better than chance (likelihood ratio \
             p = {})",
            names.join(" and "),
            p.join(", ")
        )
    })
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
            p_random: Some(0.36787944117144233),
            informative: Some(12),
            profile_beta_low: Some(1.5),
            profile_beta_high: Some(9.25),
            profile_epsilon_low: Some(0.0),
            profile_epsilon_high: Some(0.125),
            flags: Some("ε's profile interval open at its lower edge".into()),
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
             1.15e-170,1.0,2,ε at its lower edge (ε ≈ 6e-6),false,k=2;c=0.5,0.1,0.1,exact,\
             0.36787944117144233,12,1.5,9.25,0.0,0.125,ε's profile interval open at its lower edge"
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
        // The added columns take their defaults: empty, and `best` false.
        let defaults = FitRow::default();
        let expected = FitRow {
            best: defaults.best,
            params: defaults.params,
            prior_alpha: None,
            prior_beta: None,
            model: None,
            p_random: None,
            informative: None,
            profile_beta_low: None,
            profile_beta_high: None,
            profile_epsilon_low: None,
            profile_epsilon_high: None,
            flags: None,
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
    fn ties_share_a_rank_fewer_parameters_first_then_by_name() {
        let entries = [
            (10.0, 2, "minent/uniform"),
            (8.0, 2, "maxce/uniform"),
            (8.0 + 1e-9, 2, "maxce.rhai/uniform"),
            (8.0, 1, "expert"),
            (8.5, 0, "random"),
            (f64::INFINITY, 2, "b"),
            (f64::INFINITY, 2, "a"),
        ];
        let ranked: Vec<(&str, usize)> = ranking(&entries)
            .into_iter()
            .map(|(i, rank)| (entries[i].2, rank))
            .collect();
        assert_eq!(
            ranked,
            [
                ("expert", 1),
                ("maxce.rhai/uniform", 1),
                ("maxce/uniform", 1),
                ("random", 4),
                ("minent/uniform", 5),
                ("a", 6),
                ("b", 6),
            ]
        );
        // Within the tolerance of the group's first, not chained: 8, 8 + 0.9e-6, 8 + 1.8e-6.
        let chain = [
            (8.0, 2, "x"),
            (8.0 + 0.9e-6, 2, "y"),
            (8.0 + 1.8e-6, 2, "z"),
        ];
        let ranks: Vec<usize> = ranking(&chain).into_iter().map(|(_, r)| r).collect();
        assert_eq!(ranks, [1, 1, 3]);
    }

    #[test]
    fn the_chance_verdict_names_the_closest_or_the_best() {
        let row = |name: &str, k: usize, aic: f64, p: Option<f64>| FitRow {
            candidate: name.into(),
            k,
            aic,
            p_random: p,
            ..fit()
        };
        let random = row("random", 0, 100.0, None);
        let maxce = row("maxce/uniform", 2, 101.5, Some(0.47));
        let expert = row("expert", 1, 101.9, Some(0.62));
        assert_eq!(
            chance_verdict(&[&random, &maxce, &expert]).unwrap(),
            "no candidate explains these data better than chance (likelihood ratio p = 0.470 \
             for the closest, maxce/uniform)"
        );
        let maxce = row("maxce/uniform", 2, 60.0, Some(2.5e-10));
        let script = row("maxce.rhai/uniform", 2, 60.0, Some(2.5e-10));
        assert_eq!(
            chance_verdict(&[&random, &maxce, &expert]).unwrap(),
            "maxce/uniform explains these data better than chance (likelihood ratio p = 2.5e-10)"
        );
        assert_eq!(
            chance_verdict(&[&random, &script, &maxce]).unwrap(),
            "maxce.rhai/uniform and maxce/uniform tie (equal AIC) and explain these data better \
             than chance (likelihood ratio p = 2.5e-10, 2.5e-10)"
        );
        assert_eq!(chance_verdict(&[&random]), None);
        assert_eq!(p_text(0.0), "< 1e-300");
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
