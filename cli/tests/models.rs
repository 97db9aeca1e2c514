//! Belief models end to end: a `models` axis in a sweep (common random numbers, the `model`
//! column, resumption, merging), `lockbox run --model/--set`, and what scripts see of the model.

use std::fs;
use std::path::Path;
use std::process::Command;

use lockbox::experiment::merge::merge;
use lockbox::experiment::{run_sweep, RunOptions, Shard, Sweep, SweepError};

mod common;
use common::{repo, scratch_folder, write_file};

/// A small sweep on two layouts, with `extra` lines appended (a `models` key, say).
fn sweep_text(name: &str, extra: &str) -> String {
    let layout = |f: &str| {
        format!(
            "{:?}",
            repo().join("lockboxes").join(f).display().to_string()
        )
    };
    format!(
        "name = {name:?}\nlockboxes = [{}, {}]\npriors = [\"uniform\", \"adversarial\"]\nstrategies = [\"random\", \"expert\", \"minent\", \"maxce\", \"maxce2\"]\ntrials = 2\nsteps = 12\nseed = 5\n{extra}",
        layout("serial-4.toml"),
        layout("robot-study.toml"),
    )
}

fn run(sweep: &Sweep, out: &Path, shard: Option<Shard>) {
    let options = RunOptions {
        out_dir: out.to_path_buf(),
        threads: 2,
        shard,
        trace: true,
        trace_belief: false,
    };
    let summary = run_sweep(sweep, &options, &|_| {}).unwrap();
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);
}

fn load(dir: &Path, name: &str, extra: &str) -> Sweep {
    let path = write_file(dir, &format!("{name}.toml"), &sweep_text(name, extra));
    Sweep::load(Path::new(&path)).unwrap()
}

/// The lines of `file` whose model (4th field with a model column) is `model`, with the column
/// taken out: what the line would be without a model axis.
fn lines_of_model(text: &str, model: &str, at: usize) -> Vec<String> {
    text.lines()
        .skip(1)
        .filter_map(|line| {
            let mut fields: Vec<&str> = line.split(',').collect();
            (fields[at] == model).then(|| {
                fields.remove(at);
                fields.join(",")
            })
        })
        .collect()
}

#[test]
fn a_model_axis_compares_models_on_common_random_numbers() {
    let dir = scratch_folder("models", "axis");
    let plain = load(&dir, "plain", "");
    let both = load(&dir, "both", "models = [\"exact\", \"study\"]\n");
    assert!(!plain.model_axis && both.model_axis);
    assert_eq!(both.total_trials(), 2 * plain.total_trials());
    run(&plain, &dir.join("out-plain"), None);
    run(&both, &dir.join("out-both"), None);
    for (file, at) in [("steps.csv", 3), ("trials.csv", 3), ("decisions.csv", 2)] {
        let plain_text = fs::read_to_string(dir.join("out-plain").join(file)).unwrap();
        let both_text = fs::read_to_string(dir.join("out-both").join(file)).unwrap();
        // The column follows the prior, and only a sweep with a model axis has it.
        let header = both_text.lines().next().unwrap();
        assert_eq!(header.split(',').nth(at), Some("model"), "{file}");
        assert!(!plain_text.lines().next().unwrap().contains("model"));
        // The exact model's trials are the plain sweep's, value for value (same seeds).
        let plain_lines: Vec<String> = plain_text.lines().skip(1).map(String::from).collect();
        assert_eq!(
            lines_of_model(&both_text, "exact", at),
            plain_lines,
            "{file}"
        );
        // The study's trials differ (another belief), on the same seeds; it scores more
        // decisions (it has no untried-first rule).
        let study = lines_of_model(&both_text, "study", at);
        if file != "decisions.csv" {
            assert_eq!(study.len(), plain_lines.len(), "{file}");
        }
        assert_ne!(study, plain_lines, "{file}");
    }
    // The report facets the models: a section and figures per model, a table with a model
    // column; also under the study's row convention.
    for rows in ["t0_to_T", "study_rows"] {
        let results = dir.join("out-both");
        let (ok, _, err) = lockbox(&["report", results.to_str().unwrap(), "--metric-rows", rows]);
        assert!(ok, "{err}");
        let page = fs::read_to_string(results.join("report/index.html")).unwrap();
        assert!(page.contains("<th class=\"name\">model</th>"), "{rows}");
        assert!(page.contains("Model study, all lockboxes"));
        for model in ["exact", "study"] {
            assert!(results
                .join(format!("report/model/{model}/grid.svg"))
                .is_file());
        }
    }
    // A sweep whose every model asks for the study's rows gets them by default.
    let study = load(&dir, "study-only", "models = [\"study\"]\n");
    let results = dir.join("out-study");
    run(&study, &results, None);
    let page = |rows: Option<&str>| {
        let mut args = vec!["report", results.to_str().unwrap()];
        if let Some(rows) = rows {
            args.extend(["--metric-rows", rows]);
        }
        let (ok, _, err) = lockbox(&args);
        assert!(ok, "{err}");
        fs::read_to_string(results.join("report/all/grid.svg")).unwrap()
    };
    let default = page(None);
    assert_eq!(default, page(Some("study_rows")));
    assert_ne!(default, page(Some("t0_to_T")));
    let manifest = fs::read_to_string(dir.join("out-both/manifest.json")).unwrap();
    assert!(manifest.contains("\"models\"") && manifest.contains("likelihood=pseudo"));
    assert!(!fs::read_to_string(dir.join("out-plain/manifest.json"))
        .unwrap()
        .contains("models"));
}

#[test]
fn a_model_axis_resumes_shards_and_merges_to_the_same_bytes() {
    let dir = scratch_folder("models", "shards");
    let sweep = load(
        &dir,
        "axis",
        "models = [\"exact\", \"exact+likelihood=pseudo\"]\n",
    );
    let whole = dir.join("whole");
    run(&sweep, &whole, None);
    // A rerun finds every trial done.
    let options = RunOptions {
        out_dir: whole.clone(),
        threads: 1,
        shard: None,
        trace: true,
        trace_belief: false,
    };
    let again = run_sweep(&sweep, &options, &|_| {}).unwrap();
    assert_eq!((again.ran, again.skipped), (0, sweep.total_trials()));
    let shards: Vec<_> = (0..3)
        .map(|i| {
            let out = dir.join(format!("shard-{i}"));
            run(&sweep, &out, Some(Shard { index: i, count: 3 }));
            out
        })
        .collect();
    let merged = dir.join("merged");
    merge(&shards, &merged).unwrap();
    for file in ["steps.csv", "trials.csv", "decisions.csv", "manifest.json"] {
        assert_eq!(
            fs::read(whole.join(file)).unwrap(),
            fs::read(merged.join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn bad_models_name_the_key_the_line_and_what_is_allowed() {
    let dir = scratch_folder("models", "errors");
    for (models, expected) in [
        (
            "models = [\"exact+likelihood=fast\"]",
            "allowed: exact (exact) or pseudo (study)",
        ),
        ("models = [\"paper\"]", "the presets are: exact, study"),
        (
            "models = [\"exact+speed=2\"]",
            "the switches are: alpha, likelihood",
        ),
        ("models = [\"study\", \"study\"]", "appears twice"),
        (
            "models = [{ preset = \"study\", set = { rng = \"unseeded\" } }]",
            "seeded only",
        ),
    ] {
        let path = write_file(&dir, "bad.toml", &sweep_text("bad", &format!("{models}\n")));
        let err = Sweep::load(Path::new(&path)).unwrap_err();
        assert!(matches!(err, SweepError::Invalid { line: 8, .. }), "{err}");
        let text = err.to_string();
        assert!(
            text.contains("bad.toml:8:")
                && text.contains("key `models`")
                && text.contains(expected),
            "{text}"
        );
    }
}

fn lockbox(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args(args)
        .current_dir(repo())
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn run_takes_a_model_and_single_switches() {
    let base = [
        "run",
        "--lockbox",
        "lockboxes/serial-4.toml",
        "--strategy",
        "maxce",
        "--prior",
        "adversarial",
        "--steps",
        "4",
    ];
    let (ok, out, err) = lockbox(&[&base[..], &["--model", "study"]].concat());
    assert!(ok, "{err}");
    // The study's α and its not_opened at t = 0: joint 0 is free, so 3, not 4.
    assert!(
        out.contains("α = β = 0.7") && out.contains("model study"),
        "{out}"
    );
    let first_row = out.lines().nth(2).unwrap();
    assert!(first_row.split_whitespace().nth(5) == Some("3"), "{out}");
    let (ok, out, err) = lockbox(&[&base[..], &["--set", "likelihood=pseudo"]].concat());
    assert!(
        ok && out.contains("model exact+likelihood=pseudo"),
        "{out}{err}"
    );
    let (ok, _, err) = lockbox(&[&base[..], &["--set", "likelihood"]].concat());
    assert!(!ok && err.contains("write key=value"), "{err}");
    let (ok, _, err) = lockbox(&[&base[..], &["--model", "paper"]].concat());
    assert!(!ok && err.contains("exact, study"), "{err}");
}

#[test]
fn scripts_read_the_active_model_and_its_switches() {
    let dir = scratch_folder("models", "script");
    // Acts on joint 2 under a pseudo-likelihood with α = 0.7, on joint 1 otherwise.
    let script = write_file(
        &dir,
        "which.rhai",
        "fn select(ctx) {\n    let m = ctx.model;\n    if m.likelihood == \"pseudo\" && m.alpha == 0.7 && ctx.belief.model.name != \"exact\" { 2 } else { 1 }\n}\n",
    );
    let run = |model: &str| {
        let (ok, out, err) = lockbox(&[
            "run",
            "--lockbox",
            "lockboxes/serial-4.toml",
            "--strategy",
            &script,
            "--steps",
            "1",
            "--model",
            model,
        ]);
        assert!(ok, "{err}");
        out.lines()
            .nth(3)
            .unwrap()
            .split_whitespace()
            .nth(1)
            .unwrap()
            .to_string()
    };
    assert_eq!(run("study"), "2");
    assert_eq!(run("exact"), "1");
}
