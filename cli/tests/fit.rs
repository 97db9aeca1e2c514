//! `lockbox fit` end to end on the shipped synthetic data set: the ranking, the tidy CSV, the
//! simulated data reading back, and a bad data file refused with its file and line.

use std::process::Command;

use lockbox_results::manifest::{Kind, Manifest};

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

#[test]
fn out_folder_holds_fits_choices_subjects_and_a_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fit");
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
    let read = |name: &str| std::fs::read_to_string(out.join(name)).unwrap();
    let fits = read("fits.csv");
    assert!(fits.starts_with("scope,subject,candidate,strategy,prior,parents,k,n,"));
    assert_eq!(fits.lines().count(), 1 + 8 * 11);
    let choices = read("choices.csv");
    assert!(choices.starts_with("subject,trial,step,joint,candidate,probability\n"));
    // 10 subjects × 30 choices × 8 candidates.
    assert_eq!(choices.lines().count(), 1 + 300 * 8);
    let subjects = read("subjects.csv");
    assert_eq!(subjects.lines().count(), 1 + 10);
    assert!(subjects
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(2) == Some("expert")));
    let manifest: serde_json::Value = serde_json::from_str(&read("manifest.json")).unwrap();
    assert_eq!(manifest["choices"], 300);
    assert_eq!(manifest["candidates"].as_array().unwrap().len(), 8);
    // The shared Manifest reads it as a fit's, and writes it back byte for byte.
    let typed = Manifest::from_json(&read("manifest.json")).unwrap();
    assert_eq!(typed.kind(), Kind::Fit);
    assert_eq!(typed.to_json(), read("manifest.json"));
    // A fit's folder is not a sweep's to merge: refused with what it holds.
    let merged = dir.path().join("merged");
    let merge = lockbox(&[
        "merge",
        out.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(!merge.status.success());
    let stderr = String::from_utf8_lossy(&merge.stderr);
    assert!(
        stderr.contains("manifest.json:1: the folder holds a fit's results, not a sweep's"),
        "{stderr}"
    );
    assert!(!merged.exists());
    // The five files and the fit page with its figures; no temporary left behind.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "choices.csv",
            "fit-figures",
            "fit.html",
            "fits.csv",
            "groups.csv",
            "manifest.json",
            "subjects.csv"
        ],
    );
    assert!(read("fit.html").contains("expert"));
    // `lockbox report` on the folder draws the page again, in place.
    std::fs::remove_file(out.join("fit.html")).unwrap();
    let report = lockbox(&["report", out.to_str().unwrap()]);
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    assert!(out.join("fit.html").is_file());
    // A fit folder is not a sweep to be combined with others.
    let mixed = lockbox(&["report", out.to_str().unwrap(), "out/reference"]);
    assert!(!mixed.status.success());
    assert!(String::from_utf8_lossy(&mixed.stderr).contains("holds a fit"));
}

/// `dir/r.toml`: a recovery study on the robot box of random, expert and maxce, β = 4, two ε,
/// with the `sizes` lines (subjects, steps).
fn recovery_file(dir: &std::path::Path, sizes: &str) -> std::path::PathBuf {
    let file = dir.join("r.toml");
    let robot = repo().join("lockboxes/robot.toml");
    std::fs::write(
        &file,
        format!(
            "layouts = [{:?}]\nbeta = 4.0\nepsilon = [0.05, 0.1]\n{sizes}\nseed = 1\n\
             [[generators]]\nstrategies = [\"random\", \"expert\", \"maxce\"]\n",
            robot.to_str().unwrap()
        ),
    )
    .unwrap();
    file
}

/// `lockbox fit --recover FILE --out OUT`.
fn recover(file: &std::path::Path, out: &std::path::Path) -> std::process::Output {
    lockbox(&[
        "fit",
        "--recover",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn recover_writes_the_recovery_and_the_full_confusion_matrix() {
    let dir = tempfile::tempdir().unwrap();
    let file = recovery_file(dir.path(), "subjects = 2\nsteps = 20");
    let out = dir.path().join("rec");
    let ran = recover(&file, &out);
    let stderr = String::from_utf8_lossy(&ran.stderr);
    assert!(ran.status.success(), "{stderr}");
    assert!(stderr.contains("robot: "), "{stderr}");
    let recovery = std::fs::read_to_string(out.join("recovery.csv")).unwrap();
    // random once, expert per ε, maxce per β × ε: (1 + 2 + 2) points × 2 subjects.
    assert_eq!(recovery.lines().count(), 1 + 10);
    let confusion = std::fs::read_to_string(out.join("confusion.csv")).unwrap();
    assert!(confusion.starts_with("layout,generator,assigned,count,fraction\n"));
    assert_eq!(confusion.lines().count(), 1 + 3 * 3);
    assert!(out.join("manifest.json").exists());
    assert!(out.join("recovery.html").is_file());
}

/// A recovery study or a simulation too large for one run is refused with its size and the
/// limit at once, writing nothing, instead of running for hours or exhausting memory.
#[test]
fn absurd_recovery_and_simulation_sizes_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo().join("lockboxes/robot.toml");
    let robot = robot.to_str().unwrap();
    let out = dir.path().join("rec");
    for (sizes, expected) in [
        (
            "subjects = 100000000\nsteps = 30",
            "the study would simulate 500000000 subjects",
        ),
        (
            "subjects = 2\nsteps = 100000000",
            "and fit 3000000000 actions (× 1 trials × 100000000 steps × 3 candidates), more \
             than the 2000000 subjects and 100000000 actions",
        ),
    ] {
        let file = recovery_file(dir.path(), sizes);
        let started = std::time::Instant::now();
        let ran = recover(&file, &out);
        let stderr = String::from_utf8_lossy(&ran.stderr);
        assert_eq!(ran.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("r.toml: "), "{stderr}");
        assert!(stderr.contains(expected), "{expected:?} not in {stderr}");
        assert!(started.elapsed() < std::time::Duration::from_secs(2));
        assert!(!out.exists());
    }
    for (flag, value, expected) in [
        (
            "--subjects",
            "100000000",
            "100000000 subjects × 1 trials × 30 actions is more than",
        ),
        (
            "--steps",
            "100000000",
            "10 subjects × 1 trials × 100000000 actions is more than",
        ),
    ] {
        let csv = dir.path().join("sim.csv");
        let ran = lockbox(&[
            "fit",
            "--simulate",
            "maxce/uniform",
            "--lockbox",
            robot,
            flag,
            value,
            "--out",
            csv.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&ran.stderr);
        assert_eq!(ran.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(expected), "{expected:?} not in {stderr}");
        assert!(!csv.exists());
    }
}

/// A trial given twice — the same file twice, or two files of the same subjects' trials —
/// would weigh double in every fit: refused, naming both files.
#[test]
fn a_trial_in_two_data_files_is_refused() {
    for (a, b) in [
        ("robot-random.csv", "robot-random.csv"),
        ("robot-random.csv", "robot-expert.csv"),
    ] {
        let (a, b) = (format!("data/synthetic/{a}"), format!("data/synthetic/{b}"));
        let ran = lockbox(&[
            "fit",
            &a,
            &b,
            "--lockbox",
            "lockboxes/robot.toml",
            "--candidates",
            "data/synthetic/candidates.toml",
        ]);
        let stderr = String::from_utf8_lossy(&ran.stderr);
        assert_eq!(ran.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(&format!("{b}: subject \"s0\"'s trial \"0\" is also in {a}")),
            "{stderr}"
        );
        assert!(ran.stdout.is_empty());
    }
}

/// `--max-operations` bounds the candidates' scripts as it bounds `run`'s: a score script of
/// about 400 operations a call (a 100-pass loop) fits under the default limits and is stopped
/// under 100, the message naming the script, the setting and the flag.
#[test]
fn the_fit_runs_its_scripts_within_max_operations() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("busy.rhai"),
        "fn score(ctx, j) { let s = 0.0; for i in 0..100 { s += 0.0; } \
         s + ctx.belief.expected_kl(j) }\n",
    )
    .unwrap();
    let candidates = dir.path().join("candidates.toml");
    std::fs::write(
        &candidates,
        "[[candidates]]\nstrategies = [\"busy.rhai\"]\n",
    )
    .unwrap();
    let fit = |extra: &[&str]| {
        let out = dir.path().join(format!("fits{}.csv", extra.len()));
        let mut args = vec![
            "fit",
            "data/synthetic/robot-expert.csv",
            "--lockbox",
            "lockboxes/robot.toml",
            "--candidates",
            candidates.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        lockbox(&args)
    };
    let ran = fit(&[]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let stopped = fit(&["--max-operations", "100"]);
    let err = String::from_utf8_lossy(&stopped.stderr);
    assert!(!stopped.status.success(), "{err}");
    assert!(
        err.contains("busy.rhai")
            && err.contains("max_operations")
            && err.contains("--max-operations"),
        "{err}"
    );
}

/// The verdict printed after the ranking: on the shipped random-choice data no candidate beats
/// chance, and the wording says so with its p-value; on the maxce data the best candidate does.
#[test]
fn the_printed_verdict_says_when_no_candidate_beats_chance() {
    let fit = |data: &str| {
        let ran = lockbox(&[
            "fit",
            data,
            "--lockbox",
            "lockboxes/robot.toml",
            "--candidates",
            "data/synthetic/candidates.toml",
        ]);
        let stderr = String::from_utf8_lossy(&ran.stderr).into_owned();
        assert!(ran.status.success(), "{stderr}");
        stderr
    };
    let random = fit("data/synthetic/robot-random.csv");
    let verdict = random
        .lines()
        .find(|l| l.starts_with("verdict: "))
        .unwrap_or_else(|| panic!("no verdict in {random}"));
    assert!(
        verdict.starts_with(
            "verdict: no candidate explains these data better than chance (likelihood ratio p = "
        ),
        "{verdict}"
    );
    let p: f64 = verdict
        .split("p = ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!((0.05..=1.0).contains(&p), "{verdict}");
    // A parameter at an edge is named, never "coordinate 0".
    assert!(!random.contains("coordinate"), "{random}");
    assert!(random.contains("at its upper edge 1"), "{random}");

    let maxce = fit("data/synthetic/robot-maxce-uniform.csv");
    assert!(
        maxce.contains(
            "verdict: maxce2/uniform explains these data better than chance (likelihood ratio p = "
        ),
        "{maxce}"
    );
}
