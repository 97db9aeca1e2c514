//! The rows of `groups.csv`, which `lockbox fit --per-subject --out DIR` writes: the group
//! model comparison — random-effects Bayesian model selection over the subjects' log evidences —
//! of every candidate and of every family of candidates (docs/fitting.md, "Group comparison").

use serde::{Deserialize, Serialize};

use crate::Row;

/// The name of the file of [`GroupRow`]s.
pub const GROUPS_FILE: &str = "groups.csv";

row! {
    /// One row of `groups.csv`: one family of one partition (a candidate alone in the
    /// partition `candidates`), what random-effects model selection says of its frequency in
    /// the population of subjects.
    ///
    /// Probabilities are written in the fit files' compact form (`1.2e-40`, not 40 zeros).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct GroupRow in GROUPS_FILE {
        /// The partition whose families are compared: `candidates` (each candidate alone),
        /// `strategy`, `prior`, or the `partition` of `[[families]]` tables (default
        /// `families`).
        pub partition: String,
        /// The family: a candidate's name, a strategy, a prior, or a `[[families]]` name.
        pub family: String,
        /// Its candidates, joined by `;`.
        pub members: String,
        /// The subjects compared.
        pub subjects: usize,
        /// The log evidence each subject's fit stands for: `bic` (`−BIC/2`) or `aic`
        /// (`−AIC/2`).
        pub evidence: String,
        /// The Dirichlet parameter `α` of the family's frequency (prior count 1 plus the
        /// subjects' expected assignments).
        #[serde(with = "compact")]
        pub alpha: f64,
        /// The expected frequency of the family in the population, `α / Σα`.
        #[serde(with = "compact")]
        pub frequency: f64,
        /// The 2.5 % quantile of the frequency's posterior marginal, `Beta(α, Σα − α)`.
        #[serde(with = "compact")]
        pub frequency_low: f64,
        /// Its 97.5 % quantile.
        #[serde(with = "compact")]
        pub frequency_high: f64,
        /// The exceedance probability: that this family's frequency is the largest.
        #[serde(with = "compact")]
        pub exceedance: f64,
        /// The protected exceedance probability, `(1 − bor) · exceedance + bor / K`.
        #[serde(with = "compact")]
        pub protected_exceedance: f64,
        /// The Bayesian omnibus risk of the partition (the same on each of its rows): the
        /// posterior probability that all its `K` families are equally frequent.
        #[serde(with = "compact")]
        pub bor: f64,
    }
}

/// A float in the compact spelling of [`crate::codec::float_text_compact`].
mod compact {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer, Serializer};

    use crate::codec;

    pub(crate) fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&codec::float_text_compact(*value))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        let text = <std::borrow::Cow<'de, str>>::deserialize(deserializer)?;
        codec::float_from_text(&text)
            .ok_or_else(|| D::Error::custom(format!("{text:?} is not a number")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_round_trips_with_compact_numbers() {
        let row = GroupRow {
            partition: "candidates".into(),
            family: "maxce/uniform".into(),
            members: "maxce/uniform".into(),
            subjects: 10,
            evidence: "bic".into(),
            alpha: 7.25,
            frequency: 0.604_166_666_666_666_6,
            frequency_low: 0.33,
            frequency_high: 0.84,
            exceedance: 1.5e-40,
            protected_exceedance: 0.5,
            bor: 1.0,
        };
        let mut out = csv::Writer::from_writer(Vec::new());
        out.serialize(&row).unwrap();
        let text = String::from_utf8(out.into_inner().unwrap()).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), GroupRow::COLUMNS.join(","));
        assert_eq!(
            lines.next().unwrap(),
            "candidates,maxce/uniform,maxce/uniform,10,bic,7.25,0.6041666666666666,0.33,0.84,1.5e-40,0.5,1.0"
        );
        let back: Vec<GroupRow> = csv::Reader::from_reader(text.as_bytes())
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap();
        assert_eq!(back, vec![row]);
    }
}
