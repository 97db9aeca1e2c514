//! Every command ends quietly when its output is closed (`lockbox … | head -n 1`): no panic,
//! no message, exit status 141 (128 + SIGPIPE, as a shell reports a program a closed pipe
//! ended), and the files it was writing whole.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::bridge::{lockbox, serve_sim_exec, text};
use common::{repo, scratch_folder};

/// The writing end of a pipe whose reader has gone before the command starts, so that its
/// very first write fails, however fast it is.
fn closed_pipe() -> Stdio {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    Stdio::from(writer)
}

/// Runs `args` with stdout a pipe whose reader has already gone, and checks the quiet end:
/// status 141 for a command that prints on stdout.
fn with_stdout_closed(args: &[&str]) -> String {
    with_stdout_closed_ending(args, 141)
}

/// [`with_stdout_closed`] for a command that ends with `status` (0 when it prints nothing on
/// stdout: nothing was lost).
fn with_stdout_closed_ending(args: &[&str], status: i32) -> String {
    let output = lockbox()
        .args(args)
        .stdout(closed_pipe())
        .stderr(Stdio::piped())
        .output()
        .expect("lockbox starts");
    let stderr = text(&output.stderr);
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(!stderr.contains("Broken pipe"), "{args:?}: {stderr}");
    assert_eq!(output.status.code(), Some(status), "{args:?}: {stderr}");
    stderr
}

/// Runs `args` with both streams closed, as `lockbox … 2>&1 | head` leaves them: status 141,
/// nothing printed.
fn with_both_closed(args: &[&str]) {
    let status = lockbox()
        .args(args)
        .stdout(closed_pipe())
        .stderr(closed_pipe())
        .status()
        .expect("lockbox starts");
    assert_eq!(status.code(), Some(141), "{args:?}");
}

/// Every line of the CSV file at `path` has the header's number of fields.
fn whole_rows(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(
        text.ends_with('\n'),
        "{}: the last row is whole",
        path.display()
    );
    let mut lines = text.lines();
    let fields = lines.next().unwrap().split(',').count();
    let rows: Vec<&str> = lines.collect();
    for row in &rows {
        assert_eq!(row.split(',').count(), fields, "{}: {row}", path.display());
    }
    rows.len()
}

#[test]
fn every_command_ends_quietly_when_its_output_is_closed() {
    let dir = scratch_folder("pipes", "all");
    let at = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let serve = serve_sim_exec("lockboxes/robot.toml");
    let driver = common::write_file(
        &dir,
        "driver.rhai",
        "for i in 0..100 { print(`line ${i}`); }\n",
    );

    with_stdout_closed(&["validate", "lockboxes/robot.toml"]);
    with_stdout_closed(&["sim", "lockboxes/robot.toml", "--actions", "door1,slide2"]);
    with_stdout_closed(&[
        "run",
        "--lockbox",
        "lockboxes/robot.toml",
        "--strategy",
        "maxce",
        "--seed",
        "1",
        "--csv",
        &at("run.csv"),
    ]);
    whole_rows(&dir.join("run.csv"));
    with_stdout_closed(&[
        "run",
        "--robot",
        &serve,
        "--lockbox",
        "lockboxes/robot.toml",
        "--strategy",
        "maxce",
        "--seed",
        "1",
        "--record",
        &at("robot.jsonl"),
    ]);
    with_stdout_closed(&["replay", &at("robot.jsonl"), "--csv", &at("replay.csv")]);
    whole_rows(&dir.join("replay.csv"));
    // A sweep and a report talk on stderr only: with stdout closed they lose nothing.
    with_stdout_closed_ending(&["sweep", "scripts/quick.toml", "--out", &at("quick")], 0);
    whole_rows(&dir.join("quick/trials.csv"));
    // compare writes its CSV whole before it prints, then ends quietly.
    with_stdout_closed(&[
        "compare",
        &at("quick"),
        "maxce",
        "expert",
        "--csv",
        &at("c.csv"),
    ]);
    assert!(
        std::fs::read_to_string(dir.join("c.csv"))
            .unwrap()
            .lines()
            .count()
            > 1
    );
    with_stdout_closed_ending(&["report", &at("quick")], 0);
    with_stdout_closed(&["configs", &at("quick/steps.csv")]);
    // With stderr closed too, the sweep stops as a Ctrl-C stops it: what it wrote is whole and
    // the same command resumes it.
    with_both_closed(&["sweep", "scripts/quick.toml", "--out", &at("quick-2")]);
    whole_rows(&dir.join("quick-2/trials.csv"));
    let resumed = lockbox()
        .args(["sweep", "scripts/quick.toml", "--out", &at("quick-2")])
        .output()
        .unwrap();
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    assert_eq!(
        std::fs::read(dir.join("quick-2/trials.csv")).unwrap(),
        std::fs::read(dir.join("quick/trials.csv")).unwrap(),
        "the resumed sweep is the sweep"
    );
    with_stdout_closed(&[
        "fit",
        "data/synthetic/robot-maxce-uniform.csv",
        "--lockbox",
        "lockboxes/robot.toml",
        "--candidates",
        "data/synthetic/candidates.toml",
    ]);
    with_stdout_closed(&["script", &driver]);
    with_stdout_closed(&[
        "serve-sim",
        "lockboxes/robot.toml",
        "--listen",
        "127.0.0.1:0",
    ]);
}

#[test]
fn a_run_piped_into_head_prints_its_first_line_and_nothing_else_goes_wrong() {
    let dir = scratch_folder("pipes", "head");
    let csv = dir.join("steps.csv");
    let output = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "'{}' run --lockbox lockboxes/robot.toml --strategy random --steps 500 --seed 2 --csv '{}' | head -n 1",
            env!("CARGO_BIN_EXE_lockbox"),
            csv.display()
        ))
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(output.status.success());
    assert_eq!(text(&output.stdout).lines().count(), 1);
    assert!(text(&output.stderr).is_empty(), "{}", text(&output.stderr));
    assert!(whole_rows(&csv) > 0);
}
