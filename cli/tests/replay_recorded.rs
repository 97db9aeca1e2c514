//! `lockbox replay DATA --lockbox L --out DIR` end to end: the shipped synthetic data replayed
//! into a results folder that `lockbox report` reads, a simulated trial written down as recorded
//! data replaying to the run's own metrics, and the folders and options it refuses.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{repo, scratch_folder, write_file};

fn lockbox(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .current_dir(repo())
        .args(args)
        .output()
        .unwrap()
}

fn succeeded(output: &Output) {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The rows of a CSV file as (header, rows).
fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// The metric columns of two steps files agree row by row.
fn same_metrics(a: &Path, b: &Path) {
    let (ha, ra) = table(a);
    let (hb, rb) = table(b);
    assert_eq!(ra.len(), rb.len(), "{} vs {}", a.display(), b.display());
    for metric in [
        "step",
        "joint",
        "observed",
        "kl_truth",
        "correct",
        "not_opened",
        "entropy",
        "classified",
    ] {
        let (i, j) = (column(&ha, metric), column(&hb, metric));
        for (t, (x, y)) in ra.iter().zip(&rb).enumerate() {
            assert_eq!(x[i], y[j], "{metric} at row {t}");
        }
    }
}

#[test]
fn the_synthetic_data_replay_into_a_folder_the_report_reads() {
    let dir = scratch_folder("replay_recorded", "synthetic");
    let out = dir.join("replayed");
    let out_text = out.display().to_string();
    succeeded(&lockbox(&[
        "replay",
        "data/synthetic/robot-expert.csv",
        "--lockbox",
        "lockboxes/robot.toml",
        "--out",
        &out_text,
    ]));
    let (header, rows) = table(&out.join("steps.csv"));
    // 10 subjects × 1 trial × (30 actions + the row t = 0).
    assert_eq!(rows.len(), 10 * 31);
    let strategy = column(&header, "strategy");
    let trial = column(&header, "trial");
    assert_eq!(rows[0][strategy], "subject:s0");
    assert_eq!(rows[31][strategy], "subject:s1");
    assert!(rows.iter().all(|r| r[trial] == "0"));
    let (theader, trials) = table(&out.join("trials.csv"));
    assert_eq!(trials.len(), 10);
    assert!(trials.iter().all(|r| r[column(&theader, "steps")] == "30"));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["strategies"].as_array().unwrap().len(), 10);
    assert_eq!(manifest["priors"][0], "uniform");
    let text = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    let typed = lockbox_results::manifest::Manifest::from_json(&text).unwrap();
    assert_eq!(typed.kind(), lockbox_results::manifest::Kind::Replay);
    assert_eq!(typed.to_json(), text);

    let report = dir.join("report");
    let report_text = report.display().to_string();
    succeeded(&lockbox(&["report", &out_text, "--out", &report_text]));
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(html.contains("subject:s9"), "every subject is plotted");

    // Replaying again over the replay's own folder is fine.
    succeeded(&lockbox(&[
        "replay",
        "data/synthetic/robot-expert.csv",
        "--lockbox",
        "lockboxes/robot.toml",
        "--model",
        "study",
        "--out",
        &out_text,
    ]));
    let (header, rows) = table(&out.join("steps.csv"));
    assert_eq!(rows[0][column(&header, "model")], "study");
}

/// A trial of `maxce` run on the simulator, its actions written down in the recorded-data
/// format, replays to exactly the run's metrics at every step.
#[test]
fn a_simulated_trial_written_as_recorded_data_replays_to_its_own_metrics() {
    let dir = scratch_folder("replay_recorded", "cross_check");
    let run_csv = dir.join("run.csv");
    succeeded(&lockbox(&[
        "run",
        "--lockbox",
        "lockboxes/robot.toml",
        "--strategy",
        "maxce",
        "--prior",
        "adversarial",
        "--seed",
        "4",
        "--steps",
        "25",
        "--csv",
        run_csv.to_str().unwrap(),
    ]));
    let (header, run_rows) = table(&run_csv);
    let (joint, observed) = (column(&header, "joint"), column(&header, "observed"));
    let mut recorded = String::from("subject,trial,step,joint,outcome\n");
    for (k, row) in run_rows[1..].iter().enumerate() {
        let outcome = if row[observed] == "true" {
            "locked"
        } else {
            "moved"
        };
        recorded.push_str(&format!("m1,a,{k},{},{outcome}\n", row[joint]));
    }
    let data = write_file(&dir, "m1.csv", &recorded);
    let out = dir.join("replayed");
    succeeded(&lockbox(&[
        "replay",
        &data,
        "--lockbox",
        "lockboxes/robot.toml",
        "--prior",
        "adversarial",
        "--out",
        out.to_str().unwrap(),
    ]));
    same_metrics(&run_csv, &out.join("steps.csv"));
}

#[test]
fn a_robot_recording_replays_into_a_folder_too() {
    let dir = scratch_folder("replay_recorded", "recording");
    let run_csv = dir.join("run.csv");
    let recording = dir.join("arm7.jsonl");
    let robot = common::bridge::serve_sim_exec("lockboxes/robot.toml");
    succeeded(&lockbox(&[
        "run",
        "--lockbox",
        "lockboxes/robot.toml",
        "--strategy",
        "minent",
        "--seed",
        "2",
        "--steps",
        "15",
        "--robot",
        &robot,
        "--record",
        recording.to_str().unwrap(),
        "--csv",
        run_csv.to_str().unwrap(),
    ]));
    let out = dir.join("replayed");
    succeeded(&lockbox(&[
        "replay",
        recording.to_str().unwrap(),
        "--lockbox",
        "lockboxes/robot.toml",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (header, rows) = table(&out.join("steps.csv"));
    assert_eq!(rows[0][column(&header, "strategy")], "subject:arm7");
    same_metrics(&run_csv, &out.join("steps.csv"));
}

#[test]
fn a_sweep_folder_and_misplaced_options_are_refused() {
    let dir = scratch_folder("replay_recorded", "refused");
    write_file(&dir, "manifest.json", "{\"name\": \"a sweep\"}\n");
    let ran = lockbox(&[
        "replay",
        "data/synthetic/robot-expert.csv",
        "--lockbox",
        "lockboxes/robot.toml",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ran.status.success());
    let err = String::from_utf8_lossy(&ran.stderr);
    assert!(err.contains("not a replay's"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("manifest.json")).unwrap(),
        "{\"name\": \"a sweep\"}\n",
        "the folder is left as it was"
    );

    let ran = lockbox(&["replay", "data/synthetic/robot-expert.csv"]);
    let err = String::from_utf8_lossy(&ran.stderr);
    assert!(!ran.status.success() && err.contains("--out DIR"), "{err}");

    let ran = lockbox(&[
        "replay",
        "data/synthetic/robot-expert.csv",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&ran.stderr);
    assert!(!ran.status.success() && err.contains("--lockbox"), "{err}");
}
