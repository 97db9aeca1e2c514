//! Layout paths as the user wrote them: a sweep file in `scripts/` naming
//! `../lockboxes/a.toml` shows `lockboxes/a.toml` in the manifest and the report, relative to
//! where the command ran; a folder written with the unfolded path still resumes and reports
//! folded.

use std::fs;
use std::path::Path;
use std::process::Command;

mod common;
use common::repo;

fn lockbox(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "lockbox {args:?}: {text}");
    text
}

fn paths_in(manifest: &str) -> Vec<String> {
    let json: serde_json::Value = serde_json::from_str(manifest).unwrap();
    json["lockboxes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["path"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn paths_are_folded_in_the_manifest_and_the_report() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    fs::create_dir_all(root.join("scripts")).unwrap();
    fs::create_dir_all(root.join("lockboxes")).unwrap();
    fs::copy(
        repo().join("lockboxes/serial-4.toml"),
        root.join("lockboxes/serial-4.toml"),
    )
    .unwrap();
    fs::write(
        root.join("scripts/s.toml"),
        "name = \"s\"\ndescription = \"t\"\nlockboxes = [\"../lockboxes/./serial-4.toml\"]\npriors = [\"uniform\"]\nstrategies = [\"random\"]\ntrials = 1\nsteps = 3\nseed = 1\n",
    )
    .unwrap();
    lockbox(root, &["sweep", "scripts/s.toml", "--out", "out/s"]);
    let manifest = fs::read_to_string(root.join("out/s/manifest.json")).unwrap();
    assert_eq!(paths_in(&manifest), ["lockboxes/serial-4.toml"]);
    // Run from inside scripts/, the same file is ../lockboxes/serial-4.toml from there.
    lockbox(
        &root.join("scripts"),
        &["sweep", "s.toml", "--out", "../out/from-scripts"],
    );
    let manifest = fs::read_to_string(root.join("out/from-scripts/manifest.json")).unwrap();
    assert_eq!(paths_in(&manifest), ["../lockboxes/serial-4.toml"]);

    // A folder written before paths were folded: it resumes, and its report shows them folded.
    let old = manifest_with_path(root, "scripts/../lockboxes/serial-4.toml");
    fs::write(root.join("out/s/manifest.json"), old).unwrap();
    let resumed = lockbox(root, &["sweep", "scripts/s.toml", "--out", "out/s"]);
    assert!(resumed.contains("1 already done"), "{resumed}");
    lockbox(root, &["report", "out/s"]);
    let html = fs::read_to_string(root.join("out/s/report/index.html")).unwrap();
    assert!(
        html.contains(">lockboxes/serial-4.toml<"),
        "the lockbox table"
    );
    assert!(!html.contains("scripts/../lockboxes/serial-4.toml</td>"));
}

/// `out/s/manifest.json` with its one lockbox's path replaced by `path`.
fn manifest_with_path(root: &Path, path: &str) -> String {
    let text = fs::read_to_string(root.join("out/s/manifest.json")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["lockboxes"][0]["path"] = serde_json::Value::String(path.into());
    serde_json::to_string_pretty(&json).unwrap()
}
