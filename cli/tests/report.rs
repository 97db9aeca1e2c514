//! `lockbox report` end to end: two sweeps run apart, one combined report with a paper figure,
//! and the refusals a user meets (folders that ran different problems, a missing --out).

use std::fs;
use std::path::Path;
use std::process::Command;

mod common;
use common::{repo, scratch_folder, write_file};

fn lockbox(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args(args)
        .current_dir(repo())
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs a two-trial sweep `name` of `strategies` for `steps` steps into `dir/name`.
fn sweep(dir: &Path, name: &str, strategies: &str, steps: u32) -> String {
    let layout = format!(
        "{:?}",
        repo().join("lockboxes/serial-4.toml").display().to_string()
    );
    let file = write_file(
        dir,
        &format!("{name}.toml"),
        &format!(
            "name = {name:?}\nlockboxes = [{layout}]\npriors = [\"uniform\", \"adversarial\"]\n\
             strategies = [{strategies}]\ntrials = 2\nsteps = {steps}\nseed = 3\n"
        ),
    );
    let out = dir.join(name).display().to_string();
    let (ok, err) = lockbox(&["sweep", &file, "--out", &out]);
    assert!(ok, "{err}");
    out
}

#[test]
fn two_sweeps_in_one_report_with_a_paper_figure() {
    let dir = scratch_folder("report", "combined");
    let a = sweep(&dir, "first", "\"random\", \"oracle\"", 10);
    let b = sweep(&dir, "second", "\"maxce\"", 10);
    let out = dir.join("both").display().to_string();
    let (ok, err) = lockbox(&[
        "report",
        &a,
        &b,
        "--out",
        &out,
        "--preset",
        "one-column",
        "--strategies",
        "maxce,random",
        "--label",
        "maxce=MaxCE",
        "--label",
        "uniform=Uniform prior",
    ]);
    assert!(ok, "{err}");
    let page = fs::read_to_string(dir.join("both/index.html")).unwrap();
    assert!(page.contains("first + second"));
    assert!(page.contains("</span>MaxCE</td>") && page.contains("</span>random</td>"));
    assert!(
        !page.contains("</span>oracle</td>"),
        "--strategies left the oracle out"
    );
    assert!(page.contains("Lockbox × strategy"));
    let paper = fs::read_to_string(dir.join("both/paper/kl_truth-Uniform_prior.svg")).unwrap();
    assert!(paper.contains("width=\"3.5in\""), "{}", &paper[..200]);
    assert!(paper.contains("MaxCE"));

    // Several folders need --out; a bad --font-scale and --font-scale alone are refused.
    let (ok, err) = lockbox(&["report", &a, &b]);
    assert!(!ok && err.contains("--out"), "{err}");
    let (ok, err) = lockbox(&[
        "report",
        &a,
        "--preset",
        "one-column",
        "--font-scale",
        "0.5",
    ]);
    assert!(!ok && err.contains("--font-scale 0.5"), "{err}");
    let (ok, err) = lockbox(&["report", &a, "--font-scale", "2"]);
    assert!(!ok && err.contains("--preset"), "{err}");
}

#[test]
fn sweeps_of_different_lengths_are_refused() {
    let dir = scratch_folder("report", "refused");
    let a = sweep(&dir, "ten", "\"random\"", 10);
    let b = sweep(&dir, "twelve", "\"maxce\"", 12);
    let out = dir.join("both");
    let (ok, err) = lockbox(&["report", &a, &b, "--out", out.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains(&a) && err.contains(&b) && err.contains("`steps`"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists());
}
