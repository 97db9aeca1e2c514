//! The paired comparison of two policies as rows: what `lockbox compare` prints and writes as
//! CSV. One row per prior and measure — success, steps to open, each final metric asked for —
//! and a last row per prior with the probability of improvement across lockboxes.

use lockbox_results::codec::float_text_compact as float_text;

use super::across::{probability_of_improvement, steps, strata};
use super::interval::{median_interval, wilson};
use super::paired::{
    final_value, metric_difference, pairs, steps_difference_of, success_difference, Arm, Pair,
};
use super::significance::holm;
use crate::aggregate::{priors_in, Scope};
use crate::load::Results;
use crate::metric::Metric;
use crate::stats::{mean_band, median_steps, MeanBand, MedianSteps};

/// The columns of `lockbox compare --csv`.
pub const COLUMNS: &[&str] = &[
    "prior",
    "a",
    "b",
    "measure",
    "pairs",
    "left_out",
    "a_value",
    "a_low",
    "a_high",
    "b_value",
    "b_low",
    "b_high",
    "difference",
    "difference_low",
    "difference_high",
    "test",
    "positive",
    "negative",
    "statistic",
    "p",
    "p_holm",
];

/// A value and its 95% interval, when there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Value {
    /// The value (`NaN` when there is none).
    pub value: f64,
    /// Its interval.
    pub interval: Option<(f64, f64)>,
}

impl Value {
    fn of_band(band: &MeanBand) -> Value {
        Value {
            value: band.mean,
            interval: band.lower().zip(band.upper()),
        }
    }
}

/// One measure of the comparison under one prior.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The prior.
    pub prior: String,
    /// `success_rate`, `steps_to_open`, `final_<metric>` or `probability_of_improvement`.
    pub measure: String,
    /// Pairs compared.
    pub pairs: usize,
    /// Pairs left out of this measure (a side without a finite value).
    pub left_out: usize,
    /// The first policy's value over the pairs (success rate with Wilson's interval, median
    /// with its bootstrap, mean with Student t); for the probability of improvement, none.
    pub a: Option<Value>,
    /// The second's.
    pub b: Option<Value>,
    /// The paired difference a − b (rate difference, median of the paired step differences,
    /// mean difference) with its interval; for the probability of improvement, P(a better).
    pub difference: Value,
    /// The test: `mcnemar_exact`, `sign`, `wilcoxon_exact`, `wilcoxon_normal`, or
    /// `stratified_bootstrap` (an interval, no test).
    pub test: &'static str,
    /// Pairs where a − b is positive (for success: only a opened the box).
    pub positive: usize,
    /// Pairs where it is negative.
    pub negative: usize,
    /// The signed-rank test's W+ (sum of the ranks of the positive differences).
    pub statistic: Option<f64>,
    /// The test's two-sided p-value.
    pub p: Option<f64>,
    /// The p-value corrected by Holm over the tests of this prior.
    pub p_holm: Option<f64>,
}

fn success_value(pairs: &[Pair<'_>], side: impl Fn(&Pair<'_>) -> bool) -> Value {
    let solved = pairs.iter().filter(|p| side(p)).count();
    Value {
        value: solved as f64 / pairs.len() as f64,
        interval: wilson(solved, pairs.len()),
    }
}

fn median_value(label: &str, steps: &[Option<u32>]) -> Value {
    Value {
        value: median_steps(steps).map_or(f64::NAN, MedianSteps::value),
        interval: median_interval(label, steps),
    }
}

/// Every row comparing `a` with `b`: under each prior (or only `prior`), pooled over the
/// lockboxes of `scope`, for the final `metrics`.
pub fn comparison_rows(
    results: &Results,
    scope: &Scope,
    a: &str,
    b: &str,
    prior: Option<&str>,
    metrics: &[Metric],
) -> Vec<Row> {
    let mut rows = Vec::new();
    for p in priors_in(results, scope) {
        if prior.is_some_and(|only| only != p) {
            continue;
        }
        let found = pairs(results, scope, &p, Arm::strategy(a), Arm::strategy(b));
        if found.is_empty() {
            continue;
        }
        let label = format!("compare|{}|{p}|{a}|{b}", scope.label());
        let first = rows.len();
        let n = found.len();
        let s = success_difference(&label, &found);
        rows.push(Row {
            prior: p.clone(),
            measure: "success_rate".into(),
            pairs: n,
            left_out: 0,
            a: Some(success_value(&found, |q| q.a.solved)),
            b: Some(success_value(&found, |q| q.b.solved)),
            difference: Value {
                value: s.difference,
                interval: s.interval,
            },
            test: "mcnemar_exact",
            positive: s.a_only,
            negative: s.b_only,
            statistic: None,
            p: Some(s.p),
            p_holm: None,
        });
        let st = steps_difference_of(&label, &found);
        let a_steps: Vec<Option<u32>> = found.iter().map(|q| q.a.steps_to_open).collect();
        let b_steps: Vec<Option<u32>> = found.iter().map(|q| q.b.steps_to_open).collect();
        rows.push(Row {
            prior: p.clone(),
            measure: "steps_to_open".into(),
            pairs: n,
            left_out: 0,
            a: Some(median_value(&format!("{label}|a"), &a_steps)),
            b: Some(median_value(&format!("{label}|b"), &b_steps)),
            difference: Value {
                value: st.median_difference,
                interval: st.interval,
            },
            test: "sign",
            positive: st.b_fewer,
            negative: st.a_fewer,
            statistic: None,
            p: Some(st.p),
            p_holm: None,
        });
        for &metric in metrics {
            let m = metric_difference(metric, &found);
            let side = |first: bool| {
                let values: Vec<f64> = found
                    .iter()
                    .filter_map(|q| final_value(if first { q.a } else { q.b }, metric))
                    .collect();
                Value::of_band(&mean_band(values))
            };
            let d: Vec<f64> = found
                .iter()
                .filter_map(|q| Some(final_value(q.a, metric)? - final_value(q.b, metric)?))
                .filter(|x| x.is_finite())
                .collect();
            rows.push(Row {
                prior: p.clone(),
                measure: format!("final_{}", metric.column()),
                pairs: n,
                left_out: m.left_out,
                a: Some(side(true)),
                b: Some(side(false)),
                difference: Value::of_band(&m.difference),
                test: match m.test {
                    Some(t) if !t.exact => "wilcoxon_normal",
                    _ => "wilcoxon_exact",
                },
                positive: d.iter().filter(|x| **x > 0.0).count(),
                negative: d.iter().filter(|x| **x < 0.0).count(),
                statistic: m.test.map(|t| t.w_plus),
                p: Some(m.p),
                p_holm: None,
            });
        }
        let adjusted = holm(&rows[first..].iter().filter_map(|r| r.p).collect::<Vec<_>>());
        for (row, p) in rows[first..].iter_mut().zip(adjusted) {
            row.p_holm = Some(p);
        }
        let (mut x, mut y) = (strata(results, &p, a), strata(results, &p, b));
        if let Scope::Lockbox(l) = scope {
            x.boxes.retain(|(name, _)| name == l);
            y.boxes.retain(|(name, _)| name == l);
        }
        if let Some(poi) = probability_of_improvement(&label, &x, &y, steps) {
            rows.push(Row {
                prior: p.clone(),
                measure: "probability_of_improvement".into(),
                pairs: n,
                left_out: 0,
                a: None,
                b: None,
                difference: Value {
                    value: poi.value,
                    interval: poi.interval,
                },
                test: "stratified_bootstrap",
                positive: 0,
                negative: 0,
                statistic: None,
                p: None,
                p_holm: None,
            });
        }
    }
    rows
}

/// The rows as CSV ([`COLUMNS`]), values spelled as in the results files.
pub fn comparison_csv(a: &str, b: &str, rows: &[Row]) -> String {
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(COLUMNS).expect("writing to memory");
    let opt = |v: Option<f64>| v.map(float_text).unwrap_or_default();
    let value = |v: &Option<Value>| -> [String; 3] {
        match v {
            Some(v) => [
                opt(Some(v.value).filter(|x| !x.is_nan())),
                opt(v.interval.map(|i| i.0)),
                opt(v.interval.map(|i| i.1)),
            ],
            None => Default::default(),
        }
    };
    for r in rows {
        let mut fields = vec![
            r.prior.clone(),
            a.to_owned(),
            b.to_owned(),
            r.measure.clone(),
            r.pairs.to_string(),
            r.left_out.to_string(),
        ];
        fields.extend(value(&r.a));
        fields.extend(value(&r.b));
        fields.extend(value(&Some(r.difference)));
        fields.extend([
            r.test.to_owned(),
            r.positive.to_string(),
            r.negative.to_string(),
            opt(r.statistic),
            opt(r.p),
            opt(r.p_holm),
        ]);
        out.write_record(&fields).expect("writing to memory");
    }
    String::from_utf8(out.into_inner().expect("writing to memory")).expect("text in, text out")
}
