//! The numbers of a report against a hand-made results folder, each derived in the comments.

mod common;

use lockbox_reports::aggregate::{curves, summary, Scope};
use lockbox_reports::load::read_results;
use lockbox_reports::metric::Metric;
use lockbox_reports::stats::MedianSteps;

const TRIALS: &str = "\
lockbox,family,prior,strategy,role,trial,seed,sim_seed,joints,steps,solved,steps_to_open,final_kl_truth,final_correct,final_not_opened,final_entropy,final_classified,error
box,serial,uniform,b,strategy,0,21,100,2,2,false,,0.8,1.0,1,0.5,1.0,
box,serial,uniform,a,strategy,0,11,100,2,2,true,1,0.25,1.0,0,0.4,2.0,
box,serial,uniform,a,strategy,1,12,101,2,2,true,2,0.40,1.5,0,0.4,2.0,
box,serial,uniform,b,strategy,1,22,101,2,2,false,,0.6,1.0,1,0.5,1.0,
box,serial,uniform,a,strategy,2,13,102,2,2,false,,inf,2.0,1,0.4,1.0,
box,serial,uniform,b,strategy,2,23,102,2,2,,,,,,,,script error in b.rhai:3:1
box,serial,uniform,b,strategy,3,24,103,2,2,true,2,0.4,1.0,0,0.5,1.0,
";

// Rows in the order trials finished, as the engine writes them (not sorted).
const STEPS: &str = "\
lockbox,family,prior,strategy,trial,seed,step,joint,observed,kl_truth,correct,not_opened,entropy,classified
box,serial,uniform,b,0,21,0,,,1.0,1.0,2,1.2,0.0
box,serial,uniform,b,0,21,1,0,1,0.9,1.0,1,0.8,1.0
box,serial,uniform,b,0,21,2,1,0,0.8,1.0,1,0.5,1.0
box,serial,uniform,a,0,11,0,,,1.0,1.0,2,1.2,0.0
box,serial,uniform,a,0,11,1,0,0,0.5,1.0,0,0.8,1.0
box,serial,uniform,a,0,11,2,1,0,0.25,1.0,0,0.4,2.0
box,serial,uniform,a,1,12,0,,,1.0,1.0,2,1.2,0.0
box,serial,uniform,a,1,12,1,0,1,0.7,1.0,1,0.8,1.0
box,serial,uniform,a,1,12,2,1,0,0.40,1.5,0,0.4,2.0
box,serial,uniform,b,1,22,0,,,1.0,1.0,2,1.2,0.0
box,serial,uniform,b,1,22,1,1,1,0.8,1.0,1,0.8,1.0
box,serial,uniform,b,1,22,2,0,1,0.6,1.0,1,0.5,1.0
box,serial,uniform,a,2,13,0,,,1.0,1.0,2,1.2,0.0
box,serial,uniform,a,2,13,1,1,1,0.9,1.0,1,0.8,1.0
box,serial,uniform,a,2,13,2,0,,inf,2.0,1,0.4,1.0
box,serial,uniform,b,3,24,0,,,1.0,1.0,2,1.2,0.0
box,serial,uniform,b,3,24,1,0,1,0.6,1.0,1,0.8,1.0
box,serial,uniform,b,3,24,2,1,0,0.4,1.0,0,0.5,1.0
";

/// Student t quantiles used below, from the table in `stats` (t_{0.975,1}, t_{0.975,2}).
const T1: f64 = 12.706205;
const T2: f64 = 4.302653;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-6
}

#[test]
fn means_bands_success_and_medians_by_hand() {
    let dir = common::scratch("aggregation");
    common::write_hand_made(&dir, TRIALS, STEPS, &["uniform"], &["a", "b"]);
    let results = read_results(&dir).unwrap();
    assert_eq!(results.strategies, ["a", "b"]);
    assert_eq!(
        results.warnings.len(),
        1,
        "one failed trial: {:?}",
        results.warnings
    );
    assert!(results.warnings[0].contains("script error in b.rhai:3:1"));

    let kl = curves(&results, &Scope::All, "uniform", Metric::KlTruth);
    assert_eq!(kl.len(), 2);
    let a = &kl[0];
    assert_eq!((a.strategy.as_str(), a.trials), ("a", 3));
    // Step 0: 1.0, 1.0, 1.0 → mean 1, s = 0, band of width 0.
    assert_eq!((a.points[0].mean, a.points[0].half_width), (1.0, Some(0.0)));
    // Step 1: 0.5, 0.7, 0.9 → mean 0.7; s² = (0.2² + 0 + 0.2²)/2 = 0.04, s = 0.2;
    // half width = t_{0.975,2} · 0.2/√3 = 4.302653 · 0.115470 = 0.496828.
    let p1 = a.points[1];
    assert!(close(p1.mean, 0.7) && p1.n == 3 && p1.excluded == 0);
    assert!(close(p1.half_width.unwrap(), T2 * 0.2 / 3f64.sqrt()));
    assert!((p1.half_width.unwrap() - 0.496828).abs() < 1e-6);
    // Step 2: 0.25, 0.40 and inf. The inf is left out and counted: n = 2, mean 0.325;
    // s² = (0.075² + 0.075²)/1 = 0.01125, s/√2 = 0.075; half width = 12.706205 · 0.075 = 0.952965.
    let p2 = a.points[2];
    assert_eq!((p2.n, p2.excluded), (2, 1));
    assert!(close(p2.mean, 0.325));
    assert!(close(p2.half_width.unwrap(), T1 * 0.075));
    assert_eq!(a.excluded(), 1);

    // Strategy b uses its three finished trials (the failed trial 2 has no steps).
    // Step 2: 0.8, 0.6, 0.4 → mean 0.6; s² = (0.2² + 0 + 0.2²)/2 = 0.04;
    // half width = 4.302653 · 0.2/√3 = 0.496828.
    let b2 = kl[1].points[2];
    assert_eq!((kl[1].trials, b2.n), (3, 3));
    assert!(close(b2.mean, 0.6));
    assert!((b2.half_width.unwrap() - 0.496828).abs() < 1e-6);

    let rows = summary(&results, &Scope::All);
    assert_eq!(rows.len(), 2);
    let (a, b) = (&rows[0], &rows[1]);
    // a: solved 2 of 3; steps to open 1, 2, unsolved → sorted 1, 2, +∞ → median 2.
    assert_eq!((a.finished, a.failed, a.solved), (3, 0, 2));
    assert!(close(a.success_rate().unwrap(), 2.0 / 3.0));
    assert_eq!(a.median_steps, Some(MedianSteps::Steps(2.0)));
    // b: the failed trial counts nowhere; solved 1 of 3; unsolved, unsolved, 2 →
    // sorted 2, +∞, +∞ → median +∞: not opened (dropping unsolved trials would say 2).
    assert_eq!((b.finished, b.failed, b.solved), (3, 1, 1));
    assert!(close(b.success_rate().unwrap(), 1.0 / 3.0));
    assert_eq!(b.median_steps, Some(MedianSteps::NotOpened));
    // Final values are means over trials at the last step (t = T = 2).
    // a: kl 0.25, 0.40, inf → mean of the finite 0.325, one excluded.
    assert_eq!((a.final_kl.n, a.final_kl.excluded), (2, 1));
    assert!(close(a.final_kl.mean, 0.325));
    // a: correct 1.0, 1.5, 2.0 → mean 1.5; s² = (0.25 + 0 + 0.25)/2 = 0.25, s = 0.5;
    // half width = 4.302653 · 0.5/√3 = 1.242069.
    assert!(close(a.final_correct.mean, 1.5));
    assert!((a.final_correct.half_width.unwrap() - 1.242069).abs() < 1e-6);
    // a: classified 2, 2, 1 → mean 5/3.
    assert!(close(a.final_classified.mean, 5.0 / 3.0));
    // b: kl 0.8, 0.6, 0.4 → 0.6; correct 1, 1, 1 → 1 with a band of width 0.
    assert!(close(b.final_kl.mean, 0.6) && b.final_kl.excluded == 0);
    assert_eq!(b.final_correct.half_width, Some(0.0));

    // The scope filters: the only lockbox and family give the same numbers, others none.
    let by_box = summary(&results, &Scope::Lockbox("box".into()));
    assert_eq!(by_box[0].median_steps, a.median_steps);
    assert!(summary(&results, &Scope::Family("zigzag".into())).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn not_opened_mean_per_step_by_hand() {
    let dir = common::scratch("aggregation-not-opened");
    common::write_hand_made(&dir, TRIALS, STEPS, &["uniform"], &["a", "b"]);
    let results = read_results(&dir).unwrap();
    let not_opened = curves(&results, &Scope::All, "uniform", Metric::NotOpened);
    // a at step 1: 0, 1, 1 → 2/3.
    assert!(close(not_opened[0].points[1].mean, 2.0 / 3.0));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Empties columns `columns` (0-based) of the rows of `text` that start with `prefix`.
fn without(text: &str, prefix: &str, columns: &[usize]) -> String {
    text.lines()
        .map(|l| {
            if !l.starts_with(prefix) {
                return l.to_owned();
            }
            let mut fields: Vec<&str> = l.split(',').collect();
            for &c in columns {
                fields[c] = "";
            }
            fields.join(",")
        })
        .map(|l| l + "\n")
        .collect()
}

#[test]
fn empty_truth_metrics_are_left_out_of_means_by_hand() {
    // Trial a/1 ran against a robot whose truth is unknown: kl_truth, correct and classified
    // (and their final_ forms) are empty; not_opened and entropy are there.
    let trials = without(TRIALS, "box,serial,uniform,a,strategy,1,", &[12, 13, 16]);
    let steps = without(STEPS, "box,serial,uniform,a,1,", &[9, 10, 13]);
    let dir = common::scratch("aggregation-no-truth");
    common::write_hand_made(&dir, &trials, &steps, &["uniform"], &["a", "b"]);
    let results = read_results(&dir).unwrap();

    let kl = curves(&results, &Scope::All, "uniform", Metric::KlTruth);
    let a = &kl[0];
    assert_eq!((a.trials, a.no_truth), (3, 1));
    // Step 1: 0.5 and 0.9 (a/1 left out) → mean 0.7 over n = 2.
    assert!(close(a.points[1].mean, 0.7) && a.points[1].n == 2);
    // Step 2: 0.25 and inf → the inf counted apart, n = 1, no band.
    let p2 = a.points[2];
    assert_eq!((p2.n, p2.excluded, p2.half_width), (1, 1, None));
    assert!(close(p2.mean, 0.25));
    // Metrics without the truth keep every trial: not_opened at step 1 is 0, 1, 1 → 2/3.
    let not_opened = curves(&results, &Scope::All, "uniform", Metric::NotOpened);
    assert_eq!(not_opened[0].no_truth, 0);
    assert!(close(not_opened[0].points[1].mean, 2.0 / 3.0));

    let rows = summary(&results, &Scope::All);
    let a = &rows[0];
    assert_eq!((a.finished, a.solved, a.no_truth), (3, 2, 1));
    // Final correct 1.0 and 2.0 → 1.5; classified 2 and 1 → 1.5; the success rate and the
    // median keep all three trials.
    assert_eq!(a.final_correct.n, 2);
    assert!(close(a.final_correct.mean, 1.5));
    assert!(close(a.final_classified.mean, 1.5));
    assert_eq!(a.median_steps, Some(MedianSteps::Steps(2.0)));
    assert_eq!(rows[1].no_truth, 0);
    let _ = std::fs::remove_dir_all(&dir);
}
