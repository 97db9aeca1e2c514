//! The report's first table as CSV (`summary.csv` beside `index.html`): the numbers the page
//! rounds, at full precision, for a reader who recomputes or reuses them (docs/analysis.md
//! recomputes them from `trials.csv` with pandas).
//!
//! Values are spelled as in the results files (`lockbox_results::codec`): an infinity as `Inf`,
//! a missing value as an empty field, floats in their shortest round-trip form and always with
//! a decimal point or exponent (`1.0`, `0.8210526315789474`), as a fit's files write them, so
//! that a column of rates or medians that happen to be whole still reads as floats.

use lockbox_results::codec::float_text_compact as float_text;

use crate::aggregate::SummaryRow;
use crate::palette::Palette;
use crate::stats::{MeanBand, MedianSteps};

/// The columns of `summary.csv`, in order; `model` only in a table that compares belief
/// models.
pub const COLUMNS: &[&str] = &[
    "prior",
    "model",
    "strategy",
    "role",
    "trials",
    "failed",
    "solved",
    "success_rate",
    "success_rate_low",
    "success_rate_high",
    "success_rate_mark",
    "median_steps_to_open",
    "median_steps_to_open_low",
    "median_steps_to_open_high",
    "median_steps_to_open_mark",
    "final_kl_truth",
    "final_kl_truth_low",
    "final_kl_truth_high",
    "final_kl_truth_mark",
    "final_kl_truth_infinite",
    "final_correct",
    "final_correct_low",
    "final_correct_high",
    "final_correct_mark",
    "final_classified",
    "final_classified_low",
    "final_classified_high",
    "final_classified_mark",
    "no_truth",
];

/// A pair of interval bounds as two fields, empty without an interval.
fn interval_fields(interval: Option<(f64, f64)>) -> [String; 2] {
    interval.map_or([String::new(), String::new()], |(lo, hi)| {
        [float_text(lo), float_text(hi)]
    })
}

/// A mean's interval: its Student-t band, none when the mean is infinite or of one value.
fn band_interval(band: &MeanBand) -> Option<(f64, f64)> {
    if band.excluded > 0 {
        return None;
    }
    Some((band.lower()?, band.upper()?))
}

/// A mean's field: the mean over the trials that have the value, `Inf` when any trial's value
/// was infinite (the true mean; the page reads `∞ (k/n)`), empty when no trial has it.
fn mean_field(band: &MeanBand) -> String {
    if band.excluded > 0 {
        float_text(f64::INFINITY)
    } else if band.has_mean() {
        float_text(band.mean)
    } else {
        String::new()
    }
}

/// `summary.csv` of the table's `rows`, in the table's order (grouped by prior).
pub fn summary_csv(rows: &[SummaryRow], palette: &Palette) -> String {
    let with_model = rows.iter().any(|r| r.model.is_some());
    let mut out = csv::Writer::from_writer(Vec::new());
    let columns: Vec<&str> = COLUMNS
        .iter()
        .copied()
        .filter(|c| with_model || *c != "model")
        .collect();
    out.write_record(&columns).expect("writing to memory");
    for r in rows {
        let role = if palette.style(&r.strategy).bound {
            "bound"
        } else {
            "strategy"
        };
        let mut fields = vec![r.prior.clone()];
        if with_model {
            fields.push(r.model.clone().unwrap_or_default());
        }
        fields.extend([
            r.strategy.clone(),
            role.to_owned(),
            r.finished.to_string(),
            r.failed.to_string(),
            r.solved.to_string(),
            r.success_rate().map(float_text).unwrap_or_default(),
        ]);
        fields.extend(interval_fields(r.success_interval));
        fields.push(r.marks.success.word().into());
        fields.push(
            r.median_steps
                .map(|m| float_text(MedianSteps::value(m)))
                .unwrap_or_default(),
        );
        fields.extend(interval_fields(r.median_interval));
        fields.push(r.marks.median.word().into());
        fields.push(mean_field(&r.final_kl));
        fields.extend(interval_fields(band_interval(&r.final_kl)));
        fields.push(r.marks.kl.word().into());
        fields.push(r.final_kl.excluded.to_string());
        for (band, mark) in [
            (&r.final_correct, r.marks.correct),
            (&r.final_classified, r.marks.classified),
        ] {
            fields.push(mean_field(band));
            fields.extend(interval_fields(band_interval(band)));
            fields.push(mark.word().into());
        }
        fields.push(r.no_truth.to_string());
        out.write_record(&fields).expect("writing to memory");
    }
    String::from_utf8(out.into_inner().expect("writing to memory")).expect("text in, text out")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::marks::Mark;
    use crate::stats::{mean_band, median_steps};

    fn row(prior: &str, strategy: &str, steps: &[Option<u32>], kl: &[f64]) -> SummaryRow {
        SummaryRow {
            prior: prior.into(),
            model: None,
            strategy: strategy.into(),
            finished: steps.len(),
            failed: 0,
            solved: steps.iter().flatten().count(),
            steps_to_open: steps.to_vec(),
            median_steps: median_steps(steps),
            success_interval: None,
            median_interval: None,
            marks: Default::default(),
            no_truth: 0,
            final_kl: mean_band(kl.iter().copied()),
            final_correct: mean_band([2.0, 3.0, 4.0, 3.0].into_iter().take(steps.len())),
            final_classified: mean_band([1.0, 2.0, 2.0, 2.0].into_iter().take(steps.len())),
        }
    }

    #[test]
    fn the_table_is_written_at_full_precision_with_inf_and_empty_fields() {
        let palette = Palette::new(&["maxce".into(), "oracle".into()], &["oracle".into()]);
        // maxce: 3 trials, opened at 4 and 7, one never: median of {4, 7, +∞} = 7, success
        // 2/3; KL mean (1 + 2 + 4) / 3 = 7/3; correct (2 + 3 + 4) / 3 = 3; classified 5/3.
        let maxce = row(
            "uniform",
            "maxce",
            &[Some(4), Some(7), None],
            &[1.0, 2.0, 4.0],
        );
        // oracle: 4 trials, two never opened: median of {3, 5, +∞, +∞} = (5 + ∞) / 2 = +∞;
        // one infinite KL makes the mean +∞ (1 of 4 counted); correct 12/4 = 3, classified 7/4.
        let mut oracle = row(
            "uniform",
            "oracle",
            &[Some(3), Some(5), None, None],
            &[1.0, f64::INFINITY, 1.0, 2.0],
        );
        // And a robot's trials: no truth, so the three means are empty.
        let mut robot = row("uniform", "maxce", &[Some(6)], &[]);
        robot.prior = "adversarial".into();
        robot.no_truth = 1;
        robot.final_correct = mean_band([]);
        robot.final_classified = mean_band([]);
        oracle.failed = 2;
        // Intervals and marks as the table computed them (their formulas are tested where they
        // live): written as they are, an infinite bound as Inf.
        let mut maxce = maxce;
        maxce.success_interval = Some((0.25, 0.9));
        maxce.median_interval = Some((4.0, f64::INFINITY));
        maxce.marks.success = Mark::Best;
        maxce.marks.kl = Mark::Tied;
        let text = summary_csv(&[maxce, oracle, robot], &palette);
        // maxce's KL band: s² = (16 + 1 + 25)/9/2 = 7/3, s/√3 = 0.881917, t(2) = 4.302653 →
        // ±3.794583 around 7/3: −1.461250 … 6.127917. oracle's correct 2, 3, 4, 3: s² = 2/3,
        // s/2 = 0.408248, t(3) = 3.182446 → ±1.299228 around 3.
        assert_eq!(
            text,
            "prior,strategy,role,trials,failed,solved,success_rate,success_rate_low,\
             success_rate_high,success_rate_mark,median_steps_to_open,median_steps_to_open_low,\
             median_steps_to_open_high,median_steps_to_open_mark,final_kl_truth,\
             final_kl_truth_low,final_kl_truth_high,final_kl_truth_mark,final_kl_truth_infinite,\
             final_correct,final_correct_low,final_correct_high,final_correct_mark,\
             final_classified,final_classified_low,final_classified_high,final_classified_mark,\
             no_truth\n\
             uniform,maxce,strategy,3,0,2,0.6666666666666666,0.25,0.9,best,7.0,4.0,Inf,none,\
             2.3333333333333335,-1.461249938601998,6.127916605268664,tied,0,3.0,\
             0.5158621322204486,5.484137867779552,none,1.6666666666666667,0.2324489999999999,\
             3.1008843333333336,none,0\n\
             uniform,oracle,bound,4,2,2,0.5,,,none,Inf,,,none,Inf,,,none,1,3.0,\
             1.7007718610064408,4.299228138993559,none,1.75,0.9543885,2.5456115,none,0\n\
             adversarial,maxce,strategy,1,0,1,1.0,,,none,6.0,,,none,,,,none,0,,,,none,,,,none,1\n"
        );
    }

    #[test]
    fn a_table_comparing_models_has_a_model_column_after_the_prior() {
        let palette = Palette::new(&["maxce".into()], &[]);
        let mut r = row("uniform", "maxce", &[Some(4), Some(5)], &[1.0, 2.0]);
        r.model = Some("study".into());
        let text = summary_csv(&[r], &palette);
        assert!(
            text.starts_with("prior,model,strategy,role,")
                && text.contains(
                    // Two values: ±t(1)·s/√2 = ±12.706205·0.5 = ±6.3531025.
                    "\nuniform,study,maxce,strategy,2,0,2,1.0,,,none,4.5,,,none,1.5,-4.8531025,\
                     7.8531025,none,0,2.5,-3.8531025000000003,8.8531025,none,1.5,-4.8531025,\
                     7.8531025,none,0\n"
                ),
            "{text}"
        );
    }
}
