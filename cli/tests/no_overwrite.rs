//! No command writes over one of its inputs (however the path is spelled), into a results folder
//! of another kind, or over a recording: each such command is refused before it does anything,
//! and the file it named is untouched.

mod common;

use std::path::Path;

use common::bridge::{run, serve_sim_exec, succeeded, text};
use common::{repo, scratch_folder};

/// Runs `args`, which must be refused with status 2 and a message containing `says`.
fn refused(args: &[&str], says: &str) {
    let output = run(args);
    let stderr = text(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(2),
        "{args:?} must be refused: {stderr}"
    );
    assert!(stderr.contains(says), "{args:?}: {says:?} in {stderr}");
}

/// `lockbox sweep scripts/quick.toml --out OUT`, which must succeed.
fn quick_sweep(out: &Path) {
    succeeded(&run(&[
        "sweep",
        "scripts/quick.toml",
        "--out",
        &out.to_string_lossy(),
    ]));
}

/// The bytes of `path`.
fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_fit_never_writes_over_its_data_or_a_sweeps_folder() {
    let dir = scratch_folder("no-overwrite", "fit");
    let data = dir.join("data.csv");
    std::fs::copy(repo().join("data/synthetic/robot-maxce-uniform.csv"), &data).unwrap();
    let before = bytes(&data);
    let data_text = data.to_string_lossy().into_owned();
    let fit = |out: &str| {
        vec![
            "fit".to_string(),
            data_text.clone(),
            "--lockbox".into(),
            "lockboxes/robot.toml".into(),
            "--candidates".into(),
            "data/synthetic/candidates.toml".into(),
            "--out".into(),
            out.to_string(),
        ]
    };
    let spelled = dir.join("sub/../data.csv").to_string_lossy().into_owned();
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    for out in [data_text.as_str(), spelled.as_str()] {
        let args = fit(out);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, "names the input");
    }
    // --simulate over someone's data.
    let args = [
        "fit",
        "--lockbox",
        "lockboxes/robot.toml",
        "--simulate",
        "maxce",
        "--out",
        &data_text,
    ];
    refused(&args, "not an earlier output of this command");
    assert_eq!(bytes(&data), before, "the data are untouched");

    // A sweep's folder is not a fit's.
    let sweep = dir.join("sweep");
    quick_sweep(&sweep);
    let manifest = bytes(&sweep.join("manifest.json"));
    let args = fit(&sweep.to_string_lossy());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused(&args, "holds a sweep's results");
    assert_eq!(bytes(&sweep.join("manifest.json")), manifest);
    // Nor a sweep's folder a replay's, nor a fit's folder a sweep's.
    let fitted = dir.join("fitted");
    let args = fit(&fitted.to_string_lossy());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    succeeded(&run(&args));
    refused(
        &[
            "sweep",
            "scripts/quick.toml",
            "--out",
            &fitted.to_string_lossy(),
        ],
        "holds a fit's results",
    );
    // The sweep resumes as before.
    quick_sweep(&sweep);
}

#[test]
fn a_recording_is_never_written_over() {
    let dir = scratch_folder("no-overwrite", "recordings");
    let serve = serve_sim_exec("lockboxes/robot.toml");
    let record = dir.join("r.jsonl");
    let record_text = record.to_string_lossy().into_owned();
    let robot_run = |extra: &[&str]| {
        let mut args = vec![
            "run",
            "--robot",
            &serve,
            "--lockbox",
            "lockboxes/robot.toml",
            "--strategy",
            "maxce",
            "--seed",
            "3",
            "--steps",
            "4",
        ];
        args.extend_from_slice(extra);
        run(&args)
    };
    succeeded(&robot_run(&["--record", &record_text]));
    let recorded = bytes(&record);
    // The same command again: refused, the first recording kept.
    let again = robot_run(&["--record", &record_text]);
    assert_eq!(again.status.code(), Some(2));
    assert!(text(&again.stderr).contains("a recording is never written over"));
    assert_eq!(bytes(&record), recorded);
    // Replay's --csv over the recording, spelled another way: refused.
    let spelled = dir.join(".").join("r.jsonl");
    refused(
        &["replay", &record_text, "--csv", &spelled.to_string_lossy()],
        "names the input",
    );
    assert_eq!(bytes(&record), recorded);

    // Default names: a second run with the same seed gets a fresh one.
    let out = dir.join("default");
    std::fs::create_dir_all(&out).unwrap();
    let default_run = || {
        let output = common::bridge::lockbox()
            .current_dir(&out)
            .args([
                "run",
                "--robot",
                &serve.replace("lockboxes/", &format!("{}/lockboxes/", repo().display())),
                "--strategy",
                "maxce",
                "--goals",
                "door5",
                "--seed",
                "3",
                "--steps",
                "3",
            ])
            .output()
            .unwrap();
        succeeded(&output);
    };
    default_run();
    default_run();
    let mut names: Vec<String> = std::fs::read_dir(out.join("out/recordings"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(names[1].ends_with("-seed3.jsonl") || names[0].ends_with("-seed3.jsonl"));
    assert!(
        names.iter().any(|n| n.ends_with("-seed3-2.jsonl")),
        "{names:?}"
    );
}

#[test]
fn a_runs_outputs_are_neither_its_inputs_nor_each_other() {
    let dir = scratch_folder("no-overwrite", "run");
    let layout = dir.join("box.toml");
    std::fs::copy(repo().join("lockboxes/serial-4.toml"), &layout).unwrap();
    let before = bytes(&layout);
    let layout_text = layout.to_string_lossy().into_owned();
    #[cfg(unix)]
    let link = {
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink(&layout, &link).unwrap();
        link.to_string_lossy().into_owned()
    };
    let base = ["run", "--lockbox", &layout_text, "--strategy", "maxce"];
    for (extra, says) in [
        (vec!["--csv", &layout_text], "names the input"),
        #[cfg(unix)]
        (vec!["--trace-belief", &link], "names the input"),
        (
            vec!["--csv", "same.csv", "--trace", "./same.csv"],
            "name the same file",
        ),
    ] {
        let mut args = base.to_vec();
        args.extend(extra);
        refused(&args, says);
    }
    assert_eq!(bytes(&layout), before);
    // A merge into one of its shards is refused too.
    let shard = dir.join("shard");
    quick_sweep(&shard);
    refused(
        &[
            "merge",
            &shard.to_string_lossy(),
            "--out",
            &shard.to_string_lossy(),
        ],
        "names the input",
    );
}

#[test]
fn a_subject_without_actions_is_reported_not_fitted() {
    let dir = scratch_folder("no-overwrite", "empty-subject");
    // A recording of a reset and no action, beside real data.
    let serve = serve_sim_exec("lockboxes/robot.toml");
    let record = dir.join("idle.jsonl");
    succeeded(&run(&[
        "run",
        "--robot",
        &serve,
        "--lockbox",
        "lockboxes/robot.toml",
        "--strategy",
        "maxce",
        "--steps",
        "0",
        "--record",
        &record.to_string_lossy(),
    ]));
    let output = run(&[
        "fit",
        "data/synthetic/robot-maxce-uniform.csv",
        &record.to_string_lossy(),
        "--lockbox",
        "lockboxes/robot.toml",
        "--candidates",
        "data/synthetic/candidates.toml",
        "--per-subject",
    ]);
    succeeded(&output);
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("subject idle has no actions: it is reported here and not fitted"),
        "{stderr}"
    );
    let fits = text(&output.stdout);
    assert!(!fits.contains("NaN") && !fits.contains(",idle,"), "{fits}");
}

#[test]
fn an_out_that_is_a_file_is_refused_before_any_work() {
    // Each folder-writing command checks `--out` first: a file there (or on its path) is refused
    // at once, with nothing printed of the work (no progress line) and the file untouched.
    let dir = scratch_folder("no-overwrite", "out-is-a-file");
    let file = dir.join("notes.txt");
    std::fs::write(&file, "mine\n").unwrap();
    let inside = file.join("results");
    for out in [&file, &inside] {
        let out = out.to_string_lossy().into_owned();
        let commands: [Vec<&str>; 4] = [
            vec!["sweep", "scripts/quick.toml", "--out", &out],
            vec!["fit", "--recover", "scripts/recovery.toml", "--out", &out],
            vec![
                "fit",
                "data/synthetic/robot-random.csv",
                "--lockbox",
                "lockboxes/robot.toml",
                "--candidates",
                "data/synthetic/candidates.toml",
                "--out",
                &out,
            ],
            vec!["design", "scripts/design.toml", "--out", &out],
        ];
        for args in commands {
            let output = run(&args);
            let stderr = text(&output.stderr);
            assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(stderr.contains("is a file"), "{args:?}: {stderr}");
            assert!(
                !stderr.contains("subjects"),
                "{args:?} worked first: {stderr}"
            );
        }
    }
    assert_eq!(bytes(&file), b"mine\n");
}
