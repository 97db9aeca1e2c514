//! Robot sessions that lose nothing, through the binary: `lockbox run` shows every step and
//! appends every `--csv` row as it completes (a robot that stalls after k actions has already
//! printed and written k), a trial whose robot dies says after which action and how to go on,
//! and `--resume RECORDING` continues it to the very trial that runs straight through — rows,
//! decisions and recording (bar the markers of the interruption) — over exec and TCP, for k
//! over the whole trial. A robot of protocol version 1 is refused a resume, clearly.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

mod common;
use common::bridge::{
    lockbox, recording_lines, run, scripted_robot, serve_sim_exec, succeeded, text, Misstep, Server,
};
use common::{repo, scratch_folder, write_file};

fn path_text(path: &Path) -> String {
    path.display().to_string()
}

/// The robot lockbox made noisy (misreadings, phase failures), so that the simulator's
/// generator is drawn at most actions: a resume that lost its place in it would show.
fn noisy_layout(dir: &Path) -> String {
    write_file(
        dir,
        "noisy-robot.toml",
        &(std::fs::read_to_string(repo().join("lockboxes/robot.toml")).unwrap()
            + "\n[noise]\nfalse_locked = 0.1\nfalse_free = 0.1\n\n[noise.failure]\ngrasp = 0.05\nretract = 0.05\n"),
    )
}

/// A recording's lines without what differs between two runs of one trial or marks its
/// interruption: the engine's timings and the robot's, the header's robot address, the
/// `fault`, `stopped`, `end` and `resume` lines but the last `end`.
fn comparable(path: &Path) -> Vec<serde_json::Value> {
    let mut lines = recording_lines(path);
    for line in &mut lines {
        let line = line.as_object_mut().unwrap();
        line.remove("wall_seconds");
        line.remove("seconds");
        line.remove("robot");
    }
    let last = lines.pop().unwrap();
    let markers = ["fault", "stopped", "end", "resume"];
    lines.retain(|v| !v["event"].as_str().is_some_and(|e| markers.contains(&e)));
    lines.push(last);
    lines
}

/// The lines of the table `run` printed (step rows only).
fn table_rows(stdout: &str) -> Vec<String> {
    stdout
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .map(str::to_string)
        .collect()
}

#[test]
fn a_robot_that_stalls_after_k_actions_has_already_shown_and_written_k() {
    let dir = scratch_folder("resume", "stall");
    let csv = dir.join("steps.csv");
    // Hello is request 0, reset 1, action i request 2 + i: the fourth action never answers.
    let k = 3;
    let address = scripted_robot(2 + k, Misstep::Sleep(Duration::from_secs(60)));
    let mut child = lockbox()
        .args([
            "run",
            "--robot",
            &address,
            "--goals",
            "drawer",
            "--strategy",
        ])
        .args(["expert", "--steps", "8", "--robot-timeout", "50", "--csv"])
        .arg(&csv)
        .arg("--record")
        .arg(dir.join("r.jsonl"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut rows = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(30);
    // Rows 0 … k: the start and the k actions answered.
    while rows.len() < k as usize + 1 {
        assert!(Instant::now() < deadline, "only {rows:?} within 30 s");
        let mut line = String::new();
        assert!(stdout.read_line(&mut line).unwrap() > 0, "stdout ended");
        if table_rows(&line).len() == 1 {
            rows.push(line);
        }
    }
    // While the robot stalls, the CSV already holds those rows, whole.
    let written = std::fs::read_to_string(&csv).unwrap();
    let _ = child.kill();
    let _ = child.wait();
    let lines: Vec<&str> = written.lines().collect();
    assert_eq!(lines.len(), 1 + k as usize + 1, "{written}");
    assert!(lines[0].starts_with("lockbox,family,prior"), "{written}");
    assert!(written.ends_with('\n'), "whole rows only");
    assert!(rows[k as usize].trim_start().starts_with(&k.to_string()));
}

/// The straight trial and its files, run on `robot` (an exec or TCP address).
struct Files {
    stdout: String,
    csv: String,
    decisions: String,
    recording: std::path::PathBuf,
}

fn trial_args<'a>(layout: &'a str, strategy: &'a str) -> Vec<&'a str> {
    vec![
        "--lockbox",
        layout,
        "--strategy",
        strategy,
        "--steps",
        "12",
        "--seed",
        "5",
    ]
}

fn outputs(dir: &Path, name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    (
        dir.join(format!("{name}.csv")),
        dir.join(format!("{name}-decisions.csv")),
    )
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn straight(dir: &Path, layout: &str, strategy: &str) -> Files {
    let (csv, decisions) = outputs(dir, &format!("{strategy}-straight"));
    let recording = dir.join(format!("{strategy}-straight.jsonl"));
    let mut args = vec!["run", "--robot"];
    let robot = serve_sim_exec(layout);
    args.push(&robot);
    args.extend(trial_args(layout, strategy));
    let (c, d, r) = (
        path_text(&csv),
        path_text(&decisions),
        path_text(&recording),
    );
    args.extend(["--csv", &c, "--trace", &d, "--record", &r]);
    let output = run(&args);
    succeeded(&output);
    Files {
        stdout: text(&output.stdout),
        csv: read(&csv),
        decisions: read(&decisions),
        recording,
    }
}

/// The trial on a robot at `dying` that dies at action k, then resumed on `restored` (a
/// function of the recording at death, which stands for the box left where it was): the files
/// of the resumed run.
fn interrupted(
    dir: &Path,
    layout: &str,
    strategy: &str,
    k: usize,
    dying: &str,
    restored: impl FnOnce(&Path) -> (String, Option<Server>),
) -> Files {
    let name = format!("{strategy}-{k}");
    let (csv, decisions) = outputs(dir, &name);
    let recording = dir.join(format!("{name}.jsonl"));
    let (c, d, r) = (
        path_text(&csv),
        path_text(&decisions),
        path_text(&recording),
    );
    let mut args = vec!["run", "--robot", dying];
    args.extend(trial_args(layout, strategy));
    args.extend(["--csv", &c, "--trace", &d, "--record", &r]);
    let died = run(&args);
    let stderr = text(&died.stderr);
    assert_eq!(died.status.code(), Some(2), "{stderr}");
    // Every step up to the death was printed and written.
    assert_eq!(table_rows(&text(&died.stdout)).len(), k + 1, "{stderr}");
    assert_eq!(read(&csv).lines().count(), 1 + k + 1);
    let last = stderr.lines().last().unwrap();
    assert!(
        last.contains(&format!("stopped after {k} of 12 actions"))
            && last.contains("continue with `lockbox run --robot")
            && last.contains(&format!(
                "--resume {r} --lockbox {layout} --csv {c} --trace {d}`"
            )),
        "{stderr}"
    );
    // The box stays where the robot left it: a simulator restored from the recording.
    let at_death = dir.join(format!("{name}-at-death.jsonl"));
    std::fs::copy(&recording, &at_death).unwrap();
    let (address, _server) = restored(&at_death);
    let resumed = run(&[
        "run",
        "--robot",
        &address,
        "--resume",
        &r,
        "--lockbox",
        layout,
        "--csv",
        &c,
        "--trace",
        &d,
    ]);
    succeeded(&resumed);
    assert!(
        text(&resumed.stderr).contains(&format!("resuming {r} after action {k} of 12")),
        "{}",
        text(&resumed.stderr)
    );
    Files {
        stdout: text(&resumed.stdout),
        csv: read(&csv),
        decisions: read(&decisions),
        recording,
    }
}

fn assert_same(resumed: &Files, straight: &Files, what: &str) {
    assert_eq!(
        table_rows(&resumed.stdout),
        table_rows(&straight.stdout),
        "{what}"
    );
    assert_eq!(resumed.csv, straight.csv, "{what}: steps.csv rows");
    assert_eq!(resumed.decisions, straight.decisions, "{what}: decisions");
    assert_eq!(
        comparable(&resumed.recording),
        comparable(&straight.recording),
        "{what}: recording"
    );
    let markers = recording_lines(&resumed.recording);
    assert_eq!(markers.iter().filter(|l| l["event"] == "resume").count(), 1);
}

#[test]
fn a_trial_whose_robot_dies_at_action_k_resumes_to_the_straight_trial_over_exec() {
    let dir = scratch_folder("resume", "exec");
    let layout = noisy_layout(&dir);
    for strategy in ["random", "maxce"] {
        let straight = straight(&dir, &layout, strategy);
        for k in [0, 1, 4, 7, 11] {
            let dying = format!("{} --die-after {k}", serve_sim_exec(&layout));
            let resumed = interrupted(&dir, &layout, strategy, k, &dying, |at_death| {
                let restored = format!(
                    "{} --restore {}",
                    serve_sim_exec(&layout),
                    path_text(at_death)
                );
                (restored, None)
            });
            assert_same(
                &resumed,
                &straight,
                &format!("{strategy}, died at action {k}"),
            );
        }
    }
}

#[test]
fn a_trial_whose_server_dies_resumes_over_tcp() {
    let dir = scratch_folder("resume", "tcp");
    let layout = noisy_layout(&dir);
    let straight = straight(&dir, &layout, "random");
    let k = 6;
    let mut dying = lockbox();
    dying.args([
        "serve-sim",
        &layout,
        "--listen",
        "127.0.0.1:0",
        "--die-after",
        &k.to_string(),
    ]);
    let dying = Server::start(dying);
    let resumed = interrupted(&dir, &layout, "random", k, &dying.address, |at_death| {
        let mut restored = lockbox();
        restored.args(["serve-sim", &layout, "--listen", "127.0.0.1:0", "--restore"]);
        restored.arg(at_death);
        let server = Server::start(restored);
        (server.address.clone(), Some(server))
    });
    assert_same(&resumed, &straight, "over TCP");
}

#[test]
fn a_resume_is_refused_clearly_by_a_version_one_robot_and_on_a_moved_box() {
    let dir = scratch_folder("resume", "refused");
    let record = dir.join("r.jsonl");
    // The scripted robot speaks protocol version 1 and closes at its third action.
    let address = scripted_robot(4, Misstep::Close);
    let died = run(&[
        "run",
        "--robot",
        &address,
        "--goals",
        "drawer",
        "--strategy",
        "expert",
        "--steps",
        "6",
        "--record",
        &path_text(&record),
    ]);
    assert_eq!(died.status.code(), Some(2));
    let before = std::fs::read(&record).unwrap();
    let old = scripted_robot(99, Misstep::Close);
    let refused = run(&["run", "--robot", &old, "--resume", &path_text(&record)]);
    let stderr = text(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("asked for protocol version 2, the robot answered version 1")
            && stderr.contains("answers `state`"),
        "{stderr}"
    );
    assert!(
        text(&refused.stdout).is_empty(),
        "no table for a trial that did not resume"
    );
    assert_eq!(
        std::fs::read(&record).unwrap(),
        before,
        "the recording is untouched"
    );

    // A simulator that starts afresh is not where the trial stopped.
    let layout = noisy_layout(&dir);
    let sim_record = dir.join("sim.jsonl");
    let dying = format!("{} --die-after 3", serve_sim_exec(&layout));
    let died = run(&[
        "run",
        "--robot",
        &dying,
        "--lockbox",
        &layout,
        "--strategy",
        "expert",
        "--steps",
        "6",
        "--record",
        &path_text(&sim_record),
    ]);
    assert_eq!(died.status.code(), Some(2));
    let fresh = run(&[
        "run",
        "--robot",
        &serve_sim_exec(&layout),
        "--resume",
        &path_text(&sim_record),
    ]);
    let stderr = text(&fresh.stderr);
    assert_eq!(fresh.status.code(), Some(2), "{stderr}");
    assert!(
        stderr
            .contains("the robot's joints show configuration 00000, the recording left the box at")
            && stderr.contains("put the box back as the recording left it after action 3"),
        "{stderr}"
    );
    // The trial's settings come from the recording: giving them again is refused.
    let twice = run(&[
        "run",
        "--robot",
        &serve_sim_exec(&layout),
        "--resume",
        &path_text(&sim_record),
        "--strategy",
        "maxce",
    ]);
    assert!(text(&twice.stderr).contains("cannot be used with"));
}

/// A robot whose box stays where the arm left it — the Python adapter over TCP, its fake box
/// shared by its sessions, as a real one is — stopped by Ctrl-C part way, is resumed in a new
/// session to the trial that ran straight through on a fresh adapter. The adapter's noise draws
/// from its own generator, which the resume does not touch.
#[test]
fn a_trial_stopped_by_ctrl_c_resumes_on_the_python_adapter() {
    common::bridge::python3();
    let dir = scratch_folder("resume", "python");
    let layout = "adapters/python/fake.toml";
    let adapter = || {
        let mut command = common::bridge::python3();
        command.args([
            "adapters/python/lockbox_robot.py",
            "--listen",
            "127.0.0.1:0",
        ]);
        command.args(["--delay", "0.05", "--noise", "0.1"]);
        Server::start(command)
    };
    let trial = [
        "--lockbox",
        layout,
        "--strategy",
        "random",
        "--steps",
        "40",
        "--seed",
        "7",
    ];
    let fresh = adapter();
    let (straight_csv, csv) = (dir.join("straight.csv"), dir.join("steps.csv"));
    let straight_record = dir.join("straight.jsonl");
    let mut args = vec!["run", "--robot", &fresh.address];
    args.extend(trial);
    let (s, r) = (path_text(&straight_csv), path_text(&straight_record));
    args.extend(["--csv", &s, "--record", &r]);
    succeeded(&run(&args));

    let robot = adapter();
    let record = dir.join("stopped.jsonl");
    let mut child = lockbox()
        .args(["run", "--robot", &robot.address])
        .args(trial)
        .arg("--csv")
        .arg(&csv)
        .arg("--record")
        .arg(&record)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once 5 steps are on the screen.
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut shown = 0;
    while shown < 6 {
        let mut line = String::new();
        assert!(
            stdout.read_line(&mut line).unwrap() > 0,
            "the run ended early"
        );
        shown += table_rows(&line).len();
    }
    let stderr = common::bridge::interrupt(child);
    let last = stderr.lines().last().unwrap();
    assert!(
        last.contains(" of 40 actions (Ctrl-C)") && last.contains("--resume"),
        "{stderr}"
    );

    // The same adapter, a new session: its box is where the trial stopped.
    let resumed = run(&[
        "run",
        "--robot",
        &robot.address,
        "--resume",
        &path_text(&record),
        "--csv",
        &path_text(&csv),
    ]);
    succeeded(&resumed);
    assert_eq!(
        read(&csv),
        read(&straight_csv),
        "the rows of the straight trial"
    );
    assert_eq!(comparable(&record), comparable(&straight_record));
    // Its recording holds the stop, the resume, and 40 actions.
    let lines = recording_lines(&record);
    assert_eq!(common::bridge::events(&lines, "stopped").len(), 1);
    assert_eq!(common::bridge::events(&lines, "resume").len(), 1);
    assert_eq!(common::bridge::events(&lines, "actuate").len(), 40);
}

/// A robot sweep whose robot dies part way through a trial: the rerun of the same command
/// resumes that trial from its recording (the robot, restarted at the same address, restored to
/// where the box was) and runs the trials after it, giving the results of the sweep that ran
/// straight through. A robot whose box was reset meanwhile cannot resume: the trial starts
/// again, the stopped recording kept beside the new one, and the results are the same.
#[test]
fn a_robot_sweep_resumes_the_trial_its_robot_died_in() {
    let dir = scratch_folder("resume", "sweep");
    let layout = noisy_layout(&dir);
    let serve = |listen: &str, extra: &[&str]| {
        let mut command = lockbox();
        command
            .args(["serve-sim", &layout, "--listen", listen])
            .args(extra);
        Server::start(command)
    };
    // A sweep named `name` on a new robot (with `extra` options): the robot, and the command
    // that runs the sweep into its folder.
    let sweep_on = |name: &str, extra: &[&str]| {
        let robot = serve("127.0.0.1:0", extra);
        let text = format!(
            "name = \"resumed\"\nlockboxes = [{layout:?}]\npriors = [\"uniform\"]\nstrategies = [\"random\", \"maxce\"]\ntrials = 2\nsteps = 12\nseed = 4\nrobot = {:?}\n",
            robot.address
        );
        let file = write_file(&dir, &format!("{name}.toml"), &text);
        let out = path_text(&dir.join(name));
        let command: Vec<String> = [
            "sweep",
            &file,
            "--out",
            &out,
            "--allow-robot",
            &robot.address,
        ]
        .map(String::from)
        .into();
        (robot, command, dir.join(name))
    };
    let sweep = |command: &[String]| {
        let args: Vec<&str> = command.iter().map(String::as_str).collect();
        run(&args)
    };
    let results = |out: &Path| ["steps.csv", "trials.csv"].map(|f| read(&out.join(f)));
    let recordings = |out: &Path| -> Vec<std::path::PathBuf> {
        let mut all: Vec<_> = std::fs::read_dir(out.join("recordings"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        all.sort();
        all
    };
    let count =
        |path: &Path, event: &str| common::bridge::events(&recording_lines(path), event).len();
    let (_robot, command, straight) = sweep_on("straight", &[]);
    succeeded(&sweep(&command));

    for restored in [true, false] {
        // The robot dies at action 21 of the sweep: action 8 of its second trial.
        let name = if restored { "restored" } else { "reset" };
        let (dying, command, out) = sweep_on(name, &["--die-after", "20"]);
        let first = sweep(&command);
        assert_eq!(first.status.code(), Some(1), "{}", text(&first.stderr));
        let stopped = recordings(&out)
            .into_iter()
            .find(|p| read(p).contains("\"event\":\"fault\""))
            .expect("the recording of the trial the robot died in");
        assert_eq!(count(&stopped, "actuate"), 8);
        // The robot comes back at the same address: its box where it was, or reset.
        let at_death = dir.join(format!("{name}-at-death.jsonl"));
        std::fs::copy(&stopped, &at_death).unwrap();
        let listen = dying.address.trim_start_matches("tcp://").to_string();
        drop(dying);
        let at_death = path_text(&at_death);
        let restore = ["--restore", at_death.as_str()];
        let _back = serve(&listen, if restored { &restore[..] } else { &[] });
        succeeded(&sweep(&command));
        assert_eq!(results(&out), results(&straight), "{name}");
        let aside: Vec<_> = recordings(&out)
            .into_iter()
            .filter(|p| p.to_string_lossy().ends_with(".stopped.jsonl"))
            .collect();
        if restored {
            assert_eq!(
                (count(&stopped, "resume"), count(&stopped, "actuate")),
                (1, 12)
            );
            assert!(aside.is_empty());
        } else {
            assert_eq!(aside.len(), 1, "the stopped recording kept beside");
            assert_eq!(count(&aside[0], "actuate"), 8);
            assert_eq!(
                (count(&stopped, "resume"), count(&stopped, "actuate")),
                (0, 12)
            );
        }
    }
}
