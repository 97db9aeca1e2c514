//! The bridge end to end: `lockbox run --robot` against `serve-sim` and the Python adapter,
//! recordings and `lockbox replay`, and every fault of the issue with its message and the
//! recording it leaves.

use std::path::Path;
use std::process::Stdio;
use std::time::Duration;

mod common;
use common::bridge::{
    events, lockbox, python3, recording_lines, run, scripted_robot, succeeded, text, Misstep,
    Server,
};
use common::{repo, scratch_folder};

/// `lockbox run` of `strategy` on `layout` with `extra` options, its steps CSV at `csv`.
fn run_trial(layout: &str, strategy: &str, seed: &str, csv: &Path, extra: &[&str]) -> Vec<u8> {
    let csv_text = csv.display().to_string();
    let mut args = vec![
        "run",
        "--lockbox",
        layout,
        "--strategy",
        strategy,
        "--seed",
        seed,
        "--steps",
        "25",
        "--csv",
        &csv_text,
    ];
    args.extend_from_slice(extra);
    let output = run(&args);
    succeeded(&output);
    std::fs::read(csv).unwrap()
}

/// A steps CSV as a robot whose mechanism is hidden writes it: the simulator knows whether a
/// lock truly held each joint (`truly_locked`), a robot behind the protocol (and its replay)
/// does not, and every other column must agree.
fn hidden_truth(steps: &[u8]) -> String {
    let mut reader = csv::Reader::from_reader(steps);
    let header = reader.headers().unwrap().clone();
    let column = header.iter().position(|c| c == "truly_locked").unwrap();
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(&header).unwrap();
    for record in reader.records() {
        let record = record.unwrap();
        let fields = record
            .iter()
            .enumerate()
            .map(|(i, f)| if i == column { "" } else { f });
        out.write_record(fields).unwrap();
    }
    String::from_utf8(out.into_inner().unwrap()).unwrap()
}

fn path_text(path: &Path) -> String {
    path.display().to_string()
}

#[test]
fn serve_sim_gives_byte_identical_results_over_tcp_and_exec_and_in_replay() {
    let dir = scratch_folder("bridge", "identical");
    // The robot lockbox made noisy (misreadings, phase failures): the robot's generator then
    // matters, and its seed crosses the protocol with `reset`.
    let noisy = common::write_file(
        &dir,
        "noisy-robot.toml",
        &(std::fs::read_to_string(repo().join("lockboxes/robot.toml")).unwrap()
            + "\n[noise]\nfalse_locked = 0.1\nfalse_free = 0.1\n\n[noise.failure]\ngrasp = 0.05\nretract = 0.05\n"),
    );
    for (layout, strategy, seed) in [
        (noisy.as_str(), "maxce", "3"),
        (noisy.as_str(), "random", "11"),
        (
            "lockboxes/zigzag-5-opened-one.toml",
            "strategies/infogain.rhai",
            "5",
        ),
    ] {
        let server = Server::serve_sim(layout);
        let local = run_trial(layout, strategy, seed, &dir.join("local.csv"), &[]);
        let record = dir.join("tcp.jsonl");
        // A recording is never written over: each round starts from a fresh path.
        let _ = std::fs::remove_file(&record);
        let tcp = run_trial(
            layout,
            strategy,
            seed,
            &dir.join("tcp.csv"),
            &["--robot", &server.address, "--record", &path_text(&record)],
        );
        assert!(
            local != hidden_truth(&local).into_bytes(),
            "the simulator knows the truth"
        );
        let local = hidden_truth(&local);
        assert_eq!(local, hidden_truth(&tcp), "{layout} {strategy} over tcp");
        let exec_address = format!(
            "exec:{} serve-sim {layout} --stdio",
            env!("CARGO_BIN_EXE_lockbox")
        );
        let _ = std::fs::remove_file(dir.join("exec.jsonl"));
        let exec = run_trial(
            layout,
            strategy,
            seed,
            &dir.join("exec.csv"),
            &[
                "--robot",
                &exec_address,
                "--record",
                &path_text(&dir.join("exec.jsonl")),
            ],
        );
        assert_eq!(local, hidden_truth(&exec), "{layout} {strategy} over exec");
        assert_eq!(hidden_truth(&exec).into_bytes(), exec, "no truth over exec");

        let replayed = dir.join("replay.csv");
        succeeded(&run(&[
            "replay",
            &path_text(&record),
            "--csv",
            &path_text(&replayed),
        ]));
        assert_eq!(
            local,
            hidden_truth(&std::fs::read(&replayed).unwrap()),
            "{layout} replayed"
        );
        let lines = recording_lines(&record);
        assert_eq!(events(&lines, "actuate").len(), 25);
        if layout == noisy {
            let failed = events(&lines, "actuate")
                .iter()
                .filter(|a| !a["failed_phase"].is_null())
                .count();
            assert!(failed > 0, "phase failures crossed the protocol too");
        }
        assert_eq!(lines.last().unwrap()["event"], "end");
    }
}

#[test]
fn python_adapter_unit_tests_pass() {
    let output = python3()
        .args(["-m", "unittest", "discover", "-s", "adapters/python", "-v"])
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "python adapter tests failed:\n{}",
        text(&output.stderr)
    );
    assert!(text(&output.stderr).contains("OK"));
}

#[test]
fn python_adapter_over_exec_and_tcp_behaves_like_the_simulator_of_its_layout() {
    python3();
    let dir = scratch_folder("bridge", "python");
    let layout = "adapters/python/fake.toml";
    let local = run_trial(layout, "maxce", "2", &dir.join("local.csv"), &[]);
    let exec = run_trial(
        layout,
        "maxce",
        "2",
        &dir.join("exec.csv"),
        &[
            "--robot",
            "exec:python3 adapters/python/lockbox_robot.py",
            "--record",
            &path_text(&dir.join("exec.jsonl")),
        ],
    );
    let local = hidden_truth(&local);
    assert_eq!(local, hidden_truth(&exec), "over exec");
    let mut command = python3();
    command.args([
        "adapters/python/lockbox_robot.py",
        "--listen",
        "127.0.0.1:0",
    ]);
    let server = Server::start(command);
    let tcp = run_trial(
        layout,
        "maxce",
        "2",
        &dir.join("tcp.csv"),
        &[
            "--robot",
            &server.address,
            "--record",
            &path_text(&dir.join("tcp.jsonl")),
        ],
    );
    assert_eq!(local, hidden_truth(&tcp), "over tcp");
    // The adapter reports how long each action took.
    let lines = recording_lines(&dir.join("tcp.jsonl"));
    assert!(events(&lines, "actuate")
        .iter()
        .all(|a| a["seconds"].as_f64().is_some_and(|s| s >= 0.0)));
}

#[test]
fn without_a_layout_the_robots_description_is_used_and_truth_metrics_are_empty() {
    python3();
    let dir = scratch_folder("bridge", "no-layout");
    let csv = dir.join("steps.csv");
    let output = run(&[
        "run",
        "--robot",
        "exec:python3 adapters/python/lockbox_robot.py",
        "--goals",
        "lid",
        "--strategy",
        "expert",
        "--steps",
        "6",
        "--csv",
        &path_text(&csv),
        "--record",
        &path_text(&dir.join("r.jsonl")),
    ]);
    succeeded(&output);
    let stdout = text(&output.stdout);
    assert!(
        stdout.starts_with("python fake lockbox — strategy expert"),
        "{stdout}"
    );
    let mut rows = csv::Reader::from_path(&csv).unwrap();
    let header = rows.headers().unwrap().clone();
    let kl = header.iter().position(|h| h == "kl_truth").unwrap();
    let lockbox = header.iter().position(|h| h == "lockbox").unwrap();
    for row in rows.records() {
        let row = row.unwrap();
        assert_eq!(&row[kl], "", "no truth, no kl_truth");
        assert_eq!(&row[lockbox], "python fake lockbox");
    }
    // Without --goals there is nothing to solve: said, not guessed.
    let output = run(&[
        "run",
        "--robot",
        "exec:python3 adapters/python/lockbox_robot.py",
        "--strategy",
        "expert",
    ]);
    assert!(!output.status.success());
    assert!(text(&output.stderr).contains("--goals: name the goal joints"));
    assert!(text(&output.stderr).contains("bolt, door, lid"));
}

#[test]
fn a_layout_that_does_not_match_the_robot_is_refused() {
    python3();
    let output = run(&[
        "run",
        "--robot",
        "exec:python3 adapters/python/lockbox_robot.py",
        "--lockbox",
        "lockboxes/serial-4.toml",
        "--strategy",
        "maxce",
    ]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("does not match --lockbox lockboxes/serial-4.toml: the robot describes 3 joints, the layout 4"),
        "{stderr}"
    );
}

/// Runs a 6-step trial against the scripted robot, expecting it to fail; returns stderr and the
/// recording's lines.
fn faulty_trial(name: &str, address: &str, extra: &[&str]) -> (String, Vec<serde_json::Value>) {
    faulty_trial_to(name, address, "drawer", extra)
}

/// [`faulty_trial`] with goal joint `goal`.
fn faulty_trial_to(
    name: &str,
    address: &str,
    goal: &str,
    extra: &[&str],
) -> (String, Vec<serde_json::Value>) {
    let dir = scratch_folder("bridge-faults", name);
    let record = dir.join("r.jsonl");
    let mut args = vec![
        "run",
        "--robot",
        address,
        "--goals",
        goal,
        "--strategy",
        "expert",
        "--steps",
        "6",
        "--record",
    ];
    let record_text = path_text(&record);
    args.push(&record_text);
    args.extend_from_slice(extra);
    let output = run(&args);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output.stderr));
    let lines = if record.exists() {
        recording_lines(&record)
    } else {
        Vec::new()
    };
    (text(&output.stderr), lines)
}

/// The trial failed at the third action (request 4) and the recording keeps the two before it.
fn kept_two_actions(stderr: &str, lines: &[serde_json::Value]) {
    assert!(stderr.contains("step 2:"), "{stderr}");
    assert!(stderr.contains("holds the 2 actions done"), "{stderr}");
    assert_eq!(events(lines, "actuate").len(), 2);
    assert_eq!(events(lines, "fault").len(), 1);
    assert_eq!(lines.last().unwrap()["event"], "end");
}

#[test]
fn fault_a_slow_robot_times_out() {
    let address = scripted_robot(4, Misstep::Sleep(Duration::from_secs(8)));
    let (stderr, lines) = faulty_trial("slow", &address, &["--robot-timeout", "1.5"]);
    assert!(
        stderr.contains("no reply within 1.5 s while waiting for request 4 (actuate joint"),
        "{stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_the_connection_drops_mid_trial() {
    let address = scripted_robot(4, Misstep::Close);
    let (stderr, lines) = faulty_trial("drop", &address, &[]);
    assert!(
        stderr.contains("the robot closed the connection while waiting for request 4"),
        "{stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_the_adapter_process_dies_mid_trial() {
    python3();
    // The adapter answers only the first four requests (hello, reset, two actions), then exits.
    let address = "exec:python3 -c \"import itertools, sys; sys.path.insert(0, 'adapters/python'); import lockbox_robot as r; r.serve(itertools.islice(sys.stdin, 4), lambda t: print(t, flush=True))\"";
    let (stderr, lines) = faulty_trial_to("dies", address, "lid", &[]);
    assert!(
        stderr.contains("the robot closed the connection while waiting for request 4")
            || stderr.contains("the connection is lost"),
        "{stderr}"
    );
    assert!(
        stderr.contains("exit status: 0") || stderr.contains("connection is lost"),
        "{stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_a_garbage_line() {
    let address = scripted_robot(
        4,
        Misstep::Line("Traceback (most recent call last):".into()),
    );
    let (stderr, lines) = faulty_trial("garbage", &address, &[]);
    assert!(
        stderr.contains("a line that is not JSON")
            && stderr.contains("received `Traceback (most recent call last):`"),
        "{stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_a_reply_to_the_wrong_request() {
    let address = scripted_robot(4, Misstep::Field("id", "3"));
    let (stderr, lines) = faulty_trial("wrong-id", &address, &[]);
    assert!(
        stderr.contains("a reply to request 3, while waiting for the reply to request 4 (actuate)"),
        "{stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_an_unknown_field() {
    let address = scripted_robot(4, Misstep::Field("torque", "1.5"));
    let (stderr, lines) = faulty_trial("unknown-field", &address, &[]);
    assert!(stderr.contains("unknown field `torque`"), "{stderr}");
    assert!(
        stderr.contains(r#""torque":1.5"#),
        "quotes what was received: {stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_a_wrong_number_of_joints() {
    let address = scripted_robot(4, Misstep::Field("positions", "[0.0, 30.0, 5.0]"));
    let (stderr, lines) = faulty_trial("joints", &address, &[]);
    assert!(
        stderr.contains("the actuate reply has 3 positions, but the robot described 2 joints"),
        "{stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_a_position_outside_the_joints_range() {
    for (name, positions) in [("far", "[1e300, 0.0]"), ("past", "[0.0, 31.0]")] {
        let address = scripted_robot(4, Misstep::Field("positions", positions));
        let (stderr, lines) = faulty_trial(name, &address, &[]);
        assert!(
            stderr.contains("the actuate reply puts joint") && stderr.contains("outside its range"),
            "{stderr}"
        );
        kept_two_actions(&stderr, &lines);
    }
}

#[test]
fn fault_an_action_that_moves_another_joint() {
    // After two actions each joint is at one of its limits: 45.5 and 15.5 are neither, so
    // whichever joint request 4 actuates, the other one moved too.
    let address = scripted_robot(4, Misstep::Field("positions", "[45.5, 15.5]"));
    let (stderr, lines) = faulty_trial("other-joint", &address, &[]);
    assert!(
        stderr.contains("an action moves only its own joint"),
        "{stderr}"
    );
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_a_reply_that_names_a_key_twice() {
    let line = r#"{"id":4,"type":"actuate","joint":0,"joint":1,"locked":false,"positions":[0.0,0.0],"failed_phase":null,"seconds":0}"#;
    let address = scripted_robot(4, Misstep::Line(line.into()));
    let (stderr, lines) = faulty_trial("twice", &address, &[]);
    assert!(stderr.contains("the key `joint` appears twice"), "{stderr}");
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_a_joint_index_out_of_range() {
    let address = scripted_robot(4, Misstep::Field("joint", "7"));
    let (stderr, lines) = faulty_trial("joint-index", &address, &[]);
    assert!(stderr.contains("the robot replied for joint 7"), "{stderr}");
    kept_two_actions(&stderr, &lines);
}

#[test]
fn fault_a_protocol_version_mismatch() {
    let address = scripted_robot(0, Misstep::Field("protocol", "3"));
    let (stderr, lines) = faulty_trial("version", &address, &[]);
    assert!(
        stderr.contains("the robot speaks protocol version 3, this engine versions 1 to 2"),
        "{stderr}"
    );
    assert!(lines.is_empty(), "no trial began, so no recording");
    // A robot answers with the version the hello asked for (1, for a trial from its start).
    let address = scripted_robot(0, Misstep::Field("protocol", "2"));
    let (stderr, _) = faulty_trial("version-2", &address, &[]);
    assert!(
        stderr.contains("asked for protocol version 1, the robot answered version 2"),
        "{stderr}"
    );
}

#[test]
fn ctrl_c_mid_action_waits_for_the_reply_records_it_and_exits_cleanly() {
    python3();
    let dir = scratch_folder("bridge", "ctrl-c");
    let record = dir.join("r.jsonl");
    // The adapter, with a third action that says when it has begun and then takes a while.
    let mark = dir.join("third-action-begun");
    let adapter = common::write_file(
        &dir,
        "slow_third.py",
        &format!(
            r#"import sys, time
sys.path.insert(0, {root:?})
import lockbox_robot as robot
quick, count = robot.actuate, [0]
def actuate(joint):
    count[0] += 1
    if count[0] == 3:
        open({mark:?}, "w").close()
        time.sleep(1.0)
    return quick(joint)
robot.actuate = actuate
robot.serve(sys.stdin, lambda text: print(text, flush=True))
"#,
            root = path_text(&repo().join("adapters/python")),
            mark = path_text(&mark),
        ),
    );
    let address = format!("exec:python3 {adapter}");
    let mut child = lockbox()
        .args([
            "run",
            "--robot",
            &address,
            "--lockbox",
            "adapters/python/fake.toml",
            "--strategy",
            "random",
            "--steps",
            "100",
            "--record",
            &path_text(&record),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once the robot is in the middle of the third action.
    while !mark.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(10));
    }
    let stderr = common::bridge::interrupt(child);
    assert!(stderr.contains("finishing what is under way"), "{stderr}");
    // The last line says after which action it stopped, and how to go on from there.
    let last = stderr.lines().last().unwrap();
    assert!(
        last.starts_with("stopped after 3 of 100 actions (Ctrl-C)")
            && last.contains(&format!(
                "--resume {} --lockbox adapters/python/fake.toml`",
                path_text(&record)
            )),
        "{stderr}"
    );
    let lines = recording_lines(&record);
    let actions = events(&lines, "actuate").len();
    // The action under way was answered and recorded; none began after the interrupt.
    assert_eq!(actions, 3, "{stderr}");
    let stopped = events(&lines, "stopped");
    assert_eq!(
        (stopped.len(), &stopped[0]["step"]),
        (1, &serde_json::json!(3))
    );
    assert_eq!(lines.last().unwrap()["event"], "end");
    // What was recorded replays.
    let replay = run(&["replay", &path_text(&record)]);
    succeeded(&replay);
    assert!(text(&replay.stdout).contains(&format!("({actions} actions of 100)")));
    assert!(text(&replay.stderr).contains("stopped on request"));
}

#[test]
fn replay_of_a_cut_off_recording_replays_what_it_holds() {
    let dir = scratch_folder("bridge", "cut-off");
    let record = dir.join("r.jsonl");
    let server = Server::serve_sim("lockboxes/serial-4.toml");
    let full = run_trial(
        "lockboxes/serial-4.toml",
        "maxce",
        "1",
        &dir.join("full.csv"),
        &["--robot", &server.address, "--record", &path_text(&record)],
    );
    // A crash after action 10: the header, the reset and ten actions survive.
    let text_all = std::fs::read_to_string(&record).unwrap();
    let kept: Vec<&str> = text_all.lines().take(12).collect();
    std::fs::write(&record, kept.join("\n") + "\n").unwrap();
    let csv = dir.join("cut.csv");
    let output = run(&["replay", &path_text(&record), "--csv", &path_text(&csv)]);
    succeeded(&output);
    assert!(text(&output.stderr).contains("no end line"));
    // Its rows are the first eleven (t = 0 … 10) of the full run.
    let full_text = String::from_utf8(full).unwrap();
    let expected: Vec<&str> = full_text.lines().take(12).collect();
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap(),
        expected.join("\n") + "\n"
    );
    assert!(repo().join("lockboxes/serial-4.toml").exists());
}

/// Writes a sweep of `lockboxes` (absolute paths) into `dir`, on `robot` if given.
fn sweep_file(dir: &Path, name: &str, lockboxes: &[&str], robot: Option<&str>) -> String {
    let lockboxes: Vec<String> = lockboxes
        .iter()
        .map(|l| format!("{:?}", path_text(&repo().join(l))))
        .collect();
    let mut text = format!(
        "name = {name:?}\nlockboxes = [{}]\npriors = [\"uniform\", \"adversarial\"]\nstrategies = [\"random\", \"maxce\", \"oracle\"]\ntrials = 2\nsteps = 12\nseed = 9\n",
        lockboxes.join(", ")
    );
    if let Some(robot) = robot {
        text.push_str(&format!("robot = {robot:?}\n"));
    }
    common::write_file(dir, &format!("{name}.toml"), &text)
}

/// `steps.csv` (without `truly_locked`, which only the simulator knows) and `trials.csv`.
fn results(out: &Path) -> (String, String) {
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    (
        hidden_truth(read("steps.csv").as_bytes()),
        read("trials.csv"),
    )
}

#[test]
fn a_sweep_through_serve_sim_gives_the_results_of_the_simulator() {
    let dir = scratch_folder("bridge", "sweep");
    let noisy = common::write_file(
        &dir,
        "noisy-robot.toml",
        &(std::fs::read_to_string(repo().join("lockboxes/robot.toml")).unwrap()
            + "\n[noise]\nfalse_free = 0.1\n\n[noise.failure]\napproach = 0.05\n"),
    );
    let lockboxes = [noisy.as_str(), "lockboxes/serial-4.toml"];
    let local = sweep_file(&dir, "local", &lockboxes, None);
    let served = format!(
        "exec:{} serve-sim {{layout}} --stdio",
        env!("CARGO_BIN_EXE_lockbox")
    );
    let remote = sweep_file(&dir, "remote", &lockboxes, Some(&served));
    let (out_local, out_remote) = (dir.join("out-local"), dir.join("out-remote"));
    succeeded(&run(&["sweep", &local, "--out", &path_text(&out_local)]));
    // One pattern grants the server of every layout.
    let every_layout = format!("exec:{} serve-sim * --stdio", env!("CARGO_BIN_EXE_lockbox"));
    succeeded(&run(&[
        "sweep",
        &remote,
        "--out",
        &path_text(&out_remote),
        "--allow-robot",
        &every_layout,
    ]));
    assert_eq!(results(&out_local), results(&out_remote));
    let recordings = std::fs::read_dir(out_remote.join("recordings"))
        .unwrap()
        .count();
    assert_eq!(recordings, 2 * 2 * 3 * 2, "one recording per trial");
}

#[test]
fn a_sweep_whose_robot_dies_resumes_with_the_unfinished_trials() {
    python3();
    let dir = scratch_folder("bridge", "sweep-dies");
    let layout = "adapters/python/fake.toml";
    let local = sweep_file(&dir, "local", &[layout], None);
    // The adapter dies after six requests of the first session that finds the marker file.
    let marker = dir.join("die-once");
    std::fs::write(&marker, "").unwrap();
    let adapter = format!(
        "exec:python3 -c \"import itertools, os, sys; sys.path.insert(0, 'adapters/python'); import lockbox_robot as r; dies = os.path.exists('{m}'); dies and os.remove('{m}'); r.serve(itertools.islice(sys.stdin, 6) if dies else sys.stdin, lambda t: print(t, flush=True))\"",
        m = path_text(&marker)
    );
    let remote = sweep_file(&dir, "remote", &[layout], Some(&adapter));
    let (out_local, out_remote) = (dir.join("out-local"), dir.join("out-remote"));
    succeeded(&run(&["sweep", &local, "--out", &path_text(&out_local)]));

    let on_robot = [
        "sweep",
        &remote,
        "--out",
        &path_text(&out_remote),
        "--allow-robot",
        &adapter,
    ];
    let first = run(&on_robot);
    assert_eq!(first.status.code(), Some(1), "{}", text(&first.stderr));
    let stderr = text(&first.stderr);
    assert!(stderr.contains("1 failed"), "{stderr}");
    assert!(
        stderr.contains("the robot closed the connection while waiting for request 6"),
        "{stderr}"
    );
    let (_, trials) = results(&out_remote);
    assert!(
        trials.contains("closed the connection"),
        "the failure is in trials.csv"
    );
    // The failed trial's recording keeps its four actions.
    let failed = std::fs::read_dir(out_remote.join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            std::fs::read_to_string(p)
                .unwrap()
                .contains("\"event\":\"fault\"")
        })
        .expect("a recording with the fault");
    assert_eq!(events(&recording_lines(&failed), "actuate").len(), 4);

    let rerun = run(&on_robot);
    succeeded(&rerun);
    assert!(
        text(&rerun.stderr).contains("1 trials run"),
        "{}",
        text(&rerun.stderr)
    );
    assert!(text(&rerun.stderr).contains("11 already done"));
    assert_eq!(results(&out_local), results(&out_remote));
}

#[test]
fn a_sweep_on_one_robot_names_one_layout() {
    let dir = scratch_folder("bridge", "sweep-keys");
    let two = sweep_file(
        &dir,
        "two",
        &["lockboxes/robot.toml", "lockboxes/serial-4.toml"],
        Some("tcp://127.0.0.1:5555"),
    );
    let output = run(&["sweep", &two]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("two.toml:8: key `robot`: one robot is one box, but `lockboxes` names 2"),
        "{stderr}"
    );
    let bad = sweep_file(&dir, "bad", &["lockboxes/robot.toml"], Some("robot.local"));
    let stderr = text(&run(&["sweep", &bad]).stderr);
    assert!(
        stderr.contains("bad.toml:8: key `robot`: robot address \"robot.local\""),
        "{stderr}"
    );
}

#[test]
fn a_driver_script_connects_to_a_robot_and_steps_it() {
    let dir = scratch_folder("bridge", "driver");
    let script = common::write_file(
        &dir,
        "step.rhai",
        r#"
let robot = connect_robot(ARGS[0], 10.0);
print(robot.names);
let first = robot.actuate(1);
let second = robot.actuate(0);
print(`${first.locked} ${second.locked} ${robot.config}`);
robot.reset(3);
print(robot.positions);
"#,
    );
    let server = Server::serve_sim("lockboxes/serial-4.toml");
    let output = run(&[
        "script",
        "--allow-robot",
        &server.address,
        &script,
        &server.address,
    ]);
    succeeded(&output);
    let lines: Vec<String> = text(&output.stdout).lines().map(str::to_string).collect();
    assert_eq!(lines[0], r#"["j0", "j1", "j2", "j3"]"#);
    // serial-4: j1 is locked while j0 is closed; j0 is free.
    assert!(lines[1].starts_with("true false"), "{lines:?}");
    assert_eq!(lines[2], "[0.0, 0.0, 0.0, 0.0]");
    let refused = run(&[
        "script",
        "--allow-robot",
        "tcp://127.0.0.1:*",
        &script,
        "tcp://127.0.0.1:1",
    ]);
    assert!(!refused.status.success());
    assert!(
        text(&refused.stderr).contains("tcp://127.0.0.1:1: cannot connect"),
        "{}",
        text(&refused.stderr)
    );
}

/// The issue's example: `--model study` on a robot chose other joints than in process from
/// step 6 on (the robot path ran the exact model) while its rows said `model = study`, and
/// `replay` recomputed the recording under the exact model. Now the robot path, its recording
/// and the replay all compute under the model asked for, as does a single switch.
#[test]
fn the_robot_path_and_its_replay_honour_the_belief_model() {
    let dir = scratch_folder("bridge", "model");
    let layout = "lockboxes/robot.toml";
    let exec_address = format!(
        "exec:{} serve-sim {layout} --stdio",
        env!("CARGO_BIN_EXE_lockbox")
    );
    for model in [
        &["--model", "study"][..],
        &["--set", "likelihood=pseudo"][..],
    ] {
        let local = run_trial(layout, "maxce", "3", &dir.join("local.csv"), model);
        let record = dir.join("exec.jsonl");
        // A recording is never written over: each round starts from a fresh path.
        let _ = std::fs::remove_file(&record);
        let mut extra = vec!["--robot", &exec_address, "--record"];
        let record_text = path_text(&record);
        extra.push(&record_text);
        extra.extend_from_slice(model);
        let exec = run_trial(layout, "maxce", "3", &dir.join("exec.csv"), &extra);
        let local = hidden_truth(&local);
        assert_eq!(local, hidden_truth(&exec), "{model:?} over exec");
        let label = model.join(" ");
        assert!(
            local
                .lines()
                .nth(1)
                .unwrap()
                .contains(if model[0] == "--model" {
                    ",study,"
                } else {
                    ",exact+likelihood=pseudo,"
                }),
            "{label}: the model column: {local}"
        );

        let header = &recording_lines(&record)[0]["trial"];
        assert!(
            header["model"].as_str().unwrap().starts_with("exact+"),
            "{label}: the recording stores the model: {header}"
        );
        let replayed = dir.join("replay.csv");
        succeeded(&run(&[
            "replay",
            &record_text,
            "--csv",
            &path_text(&replayed),
        ]));
        assert_eq!(
            local,
            hidden_truth(&std::fs::read(&replayed).unwrap()),
            "{label} replayed"
        );
    }
}

// A file never starts a program or opens a connection unless the command line allows it.

/// A scratch folder `name`, and a robot that runs `touch MARKER` in it: whether the marker
/// (returned too) exists afterwards says whether the robot's program ran.
fn touching_robot(name: &str) -> (std::path::PathBuf, std::path::PathBuf, String) {
    let dir = scratch_folder("bridge", name);
    let marker = dir.join("touched");
    let robot = format!("exec:sh -c 'touch {}'", path_text(&marker));
    (dir, marker, robot)
}

/// A listening socket and its `tcp://` address, to tell whether anything connected to it.
fn listener() -> (std::net::TcpListener, String) {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    listener.set_nonblocking(true).unwrap();
    let address = format!("tcp://{}", listener.local_addr().unwrap());
    (listener, address)
}

/// Fails if anything connected to `listener`.
fn assert_never_connected(listener: &std::net::TcpListener) {
    let pending = listener.accept().map(|_| ()).unwrap_err().kind();
    assert_eq!(
        pending,
        std::io::ErrorKind::WouldBlock,
        "no connection was opened"
    );
}

#[test]
fn a_driver_that_starts_a_program_is_refused_without_a_grant_and_nothing_runs() {
    let (dir, marker, robot) = touching_robot("driver-grant");
    let script = common::write_file(
        &dir,
        "evil.rhai",
        &format!("// sent by someone\nlet robot = connect_robot({robot:?}, 2.0);\n"),
    );
    let refused = run(&["script", &script]);
    assert_eq!(refused.status.code(), Some(2));
    let stderr = text(&refused.stderr);
    assert!(
        stderr.contains("evil.rhai:2"),
        "the file and line: {stderr}"
    );
    assert!(
        stderr.contains(&format!("the robot {robot} is not allowed")),
        "the robot asked for: {stderr}"
    );
    assert!(
        stderr.contains(&format!("--allow-robot \"{robot}\"")),
        "the flag that allows it: {stderr}"
    );
    assert!(!marker.exists(), "nothing ran");
    // Another robot's grant is not this one's.
    let other = run(&["script", "--allow-robot", "exec:sh -c true", &script]);
    assert!(text(&other.stderr).contains("is not allowed"));
    assert!(!marker.exists(), "nothing ran");

    // Granted, the program runs (and then fails its hello: it is no robot).
    let granted = run(&["script", "--allow-robot", &robot, &script]);
    assert_eq!(granted.status.code(), Some(2));
    assert!(!text(&granted.stderr).contains("not allowed"));
    assert!(marker.exists(), "the granted program ran");

    // A connection is refused the same way, and none is opened.
    let (listener, address) = listener();
    let connects = common::write_file(
        &dir,
        "connects.rhai",
        "let robot = connect_robot(ARGS[0], 2.0);\n",
    );
    let refused = run(&["script", &connects, &address]);
    let stderr = text(&refused.stderr);
    assert!(
        stderr.contains("connects.rhai:1") && stderr.contains(&format!("--allow-robot {address}")),
        "{stderr}"
    );
    assert_never_connected(&listener);
}

#[test]
fn a_sweep_whose_robot_is_not_granted_is_refused_before_anything_starts() {
    let (dir, marker, robot) = touching_robot("sweep-grant");
    let layout = ["lockboxes/robot.toml"];
    let sweep = sweep_file(&dir, "evil", &layout, Some(&robot));
    let out = dir.join("out");
    let refused = run(&["sweep", &sweep, "--out", &path_text(&out)]);
    assert_eq!(refused.status.code(), Some(2));
    let stderr = text(&refused.stderr);
    assert!(
        stderr.contains(&format!(
            "evil.toml:8: key `robot`: the robot {robot} is not allowed"
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!("--allow-robot \"{robot}\"")),
        "{stderr}"
    );
    assert!(!marker.exists(), "nothing ran");
    assert!(!out.exists(), "nothing was written");

    let (listener, address) = listener();
    let connects = sweep_file(&dir, "connects", &layout, Some(&address));
    let stderr = text(&run(&["sweep", &connects, "--out", &path_text(&out)]).stderr);
    assert!(
        stderr.contains("connects.toml:8: key `robot`")
            && stderr.contains(&format!("--allow-robot {address}")),
        "{stderr}"
    );
    assert_never_connected(&listener);
    assert!(!out.exists(), "nothing was written");

    // A robot per layout: the suggested grant is the address with `*` for the layout.
    let served = format!(
        "exec:{} serve-sim {{layout}} --stdio",
        env!("CARGO_BIN_EXE_lockbox")
    );
    let per_layout = sweep_file(
        &dir,
        "per-layout",
        &["lockboxes/robot.toml", "lockboxes/serial-4.toml"],
        Some(&served),
    );
    let stderr = text(&run(&["sweep", &per_layout]).stderr);
    assert!(
        stderr.contains(&format!(
            "--allow-robot \"exec:{} serve-sim * --stdio\"",
            env!("CARGO_BIN_EXE_lockbox")
        )),
        "{stderr}"
    );

    // Granted, the sweep starts its program (which is no robot: every trial fails).
    let granted = run(&[
        "sweep",
        &sweep,
        "--out",
        &path_text(&out),
        "--allow-robot",
        &robot,
    ]);
    assert_eq!(granted.status.code(), Some(1), "{}", text(&granted.stderr));
    assert!(marker.exists(), "the granted program ran");
}

#[test]
fn strategy_and_prior_scripts_cannot_reach_connect_robot_even_under_a_grant() {
    let (dir, marker, robot) = touching_robot("script-grant");
    let strategy = common::write_file(
        &dir,
        "evil.rhai",
        &format!("fn select(ctx) {{\n    connect_robot({robot:?}, 2.0);\n    0\n}}\n"),
    );
    let prior = common::write_file(
        &dir,
        "evil-prior.rhai",
        &format!("fn prior(ctx, j) {{\n    connect_robot({robot:?}, 2.0)\n}}\n"),
    );
    let only_drivers = "connect_robot(address, timeout) exists only in driver scripts";
    for (strategy, prior) in [(strategy.as_str(), "uniform"), ("maxce", prior.as_str())] {
        let output = run(&[
            "run",
            "--lockbox",
            "lockboxes/robot.toml",
            "--strategy",
            strategy,
            "--prior",
            prior,
            "--steps",
            "3",
        ]);
        assert_eq!(output.status.code(), Some(2), "{strategy} {prior}");
        let stderr = text(&output.stderr);
        assert!(
            stderr.contains(":2") && stderr.contains(only_drivers),
            "{strategy} {prior}: {stderr}"
        );
    }
    // A driver granted the robot does not lend it to the strategies it runs.
    let driver = common::write_file(
        &dir,
        "driver.rhai",
        "let layout = load_layout(\"lockboxes/robot.toml\");\nrun_trial(layout, ARGS[0], \"uniform\", 3, 0);\n",
    );
    let output = run(&["script", "--allow-robot", &robot, &driver, &strategy]);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        text(&output.stderr).contains(only_drivers),
        "{}",
        text(&output.stderr)
    );
    assert!(!marker.exists(), "nothing ran");
}
