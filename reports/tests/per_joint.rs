//! `--per-joint`: the joint counts of a 4- and a 6-joint box averaged as fractions of each
//! box's joints, by hand.

mod common;

use lockbox_reports::aggregate::{curves, summary, Scope};
use lockbox_reports::load::read_results;
use lockbox_reports::metric::Metric;
use lockbox_reports::per_joint::to_fractions;
use lockbox_reports::{write_report, ReportOptions};

const TRIALS: &str = "\
lockbox,family,prior,strategy,role,trial,seed,sim_seed,joints,steps,solved,steps_to_open,final_kl_truth,final_correct,final_not_opened,final_entropy,final_classified,error
four,serial,uniform,a,strategy,0,1,1,4,1,false,,1.0,3,2,0.5,1,
six,serial,uniform,a,strategy,0,2,2,6,1,false,,1.0,3,3,0.5,2,
";

const STEPS: &str = "\
lockbox,family,prior,strategy,trial,seed,step,joint,observed,kl_truth,correct,not_opened,entropy,classified
four,serial,uniform,a,0,1,0,,,2.0,2,4,1.5,0
four,serial,uniform,a,0,1,1,0,0,1.0,3,2,0.5,1
six,serial,uniform,a,0,2,0,,,2.0,3,6,1.5,0
six,serial,uniform,a,0,2,1,0,0,1.0,3,3,0.5,2
";

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn a_four_and_a_six_joint_box_average_as_fractions() {
    let dir = common::scratch("per-joint");
    common::write_hand_made(&dir, TRIALS, STEPS, &["uniform"], &["a"]);
    let mut results = read_results(&dir).unwrap();
    let mean = |r: &lockbox_reports::load::Results, metric: Metric, step: usize| {
        curves(r, &Scope::All, "uniform", metric)[0].points[step].mean
    };
    // As counts: not_opened at t = 1 is 2 of 4 and 3 of 6, a mean of 2.5 joints.
    assert!(close(mean(&results, Metric::NotOpened, 1), 2.5));
    to_fractions(&mut results);
    // As fractions: 2/4 = 0.5 and 3/6 = 0.5, a mean of 0.5; at t = 0 both are 1 (all closed).
    assert!(close(mean(&results, Metric::NotOpened, 1), 0.5));
    assert!(close(mean(&results, Metric::NotOpened, 0), 1.0));
    // correct: 3/4 and 3/6 → (0.75 + 0.5)/2 = 0.625 (as counts the mean would be 3).
    assert!(close(mean(&results, Metric::Correct, 1), 0.625));
    // classified: 1/4 and 2/6 → (0.25 + 1/3)/2 = 7/24.
    assert!(close(mean(&results, Metric::Classified, 1), 7.0 / 24.0));
    // KL and entropy are not joint counts: unchanged.
    assert!(close(mean(&results, Metric::KlTruth, 1), 1.0));
    assert!(close(mean(&results, Metric::Entropy, 1), 0.5));
    // The table's final values are fractions too, and a second call changes nothing.
    to_fractions(&mut results);
    let rows = summary(&results, &Scope::All);
    assert!(close(rows[0].final_correct.mean, 0.625));
    assert!(close(rows[0].final_classified.mean, 7.0 / 24.0));

    // The report says so: axes and table headers in fractions of joints.
    let out = dir.join("report");
    let options = ReportOptions {
        per_joint: true,
        ..ReportOptions::default()
    };
    write_report(&dir, &out, &options).unwrap();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("final correct<br>(fraction of joints)"));
    let svg = std::fs::read_to_string(out.join("all/not_opened-uniform.svg")).unwrap();
    assert!(
        svg.contains("not_opened (fraction of joints)"),
        "the axis label"
    );
    // Without the option, counts.
    write_report(&dir, &out, &ReportOptions::default()).unwrap();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("final correct<br>(joints)"));
}
