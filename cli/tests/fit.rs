//! `lockbox fit` end to end on the shipped synthetic data set: the ranking, the tidy CSV, the
//! simulated data reading back, and a bad data file refused with its file and line.

use std::process::Command;

mod common;
use common::repo;

fn lockbox(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .current_dir(repo())
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn fit_ranks_the_generating_model_of_the_synthetic_data_first() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fit.csv");
    let ran = lockbox(&[
        "fit",
        "data/synthetic/robot-expert.csv",
        "--lockbox",
        "lockboxes/robot.toml",
        "--candidates",
        "data/synthetic/candidates.toml",
        "--per-subject",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // random, expert and minent/maxce/maxce2 × 2 priors: 8 candidates, pooled and 10 subjects.
    assert_eq!(rows.len(), 8 * 11);
    let best = rows
        .iter()
        .find(|r| r[col("scope")] == "pooled" && r[col("rank")] == "1")
        .unwrap();
    assert_eq!(best[col("candidate")], "expert");
    let eps: f64 = best[col("epsilon")].parse().unwrap();
    assert!(eps > 0.0 && eps < 0.15, "ε = {eps}");
}

#[test]
fn simulated_data_read_back_and_bad_rows_name_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("sim.csv");
    let ran = lockbox(&[
        "fit",
        "--lockbox",
        "lockboxes/robot.toml",
        "--simulate",
        "maxce/uniform",
        "--subjects",
        "2",
        "--steps",
        "5",
        "--out",
        data.to_str().unwrap(),
    ]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let text = std::fs::read_to_string(&data).unwrap();
    assert!(text.starts_with("# SYNTHETIC"));
    assert_eq!(text.lines().count(), 2 + 10);
    // Line 4 names a joint the robot box does not have.
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "subject,trial,step,joint,outcome\na,1,0,door1,moved\na,1,1,lid,moved\n",
    )
    .unwrap();
    let ran = lockbox(&[
        "fit",
        bad.to_str().unwrap(),
        "--lockbox",
        "lockboxes/robot.toml",
        "--candidates",
        "data/synthetic/candidates.toml",
    ]);
    assert!(!ran.status.success());
    let err = String::from_utf8_lossy(&ran.stderr);
    assert!(err.contains("bad.csv:3: no joint \"lid\""), "{err}");
}
