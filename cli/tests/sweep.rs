//! End-to-end sweep tests: determinism across thread counts and shards, resume after a kill,
//! failures recorded without stopping the sweep.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use lockbox::experiment::merge::merge;
use std::sync::{Arc, Mutex};

use lockbox::bridge::RobotGrants;
use lockbox::experiment::{run_sweep, RunOptions, Shard, Sweep};
use lockbox::script::{ScriptHost, ScriptLimits};

mod common;
use common::repo;

/// Writes a sweep file into `dir` naming repo layouts by absolute path.
fn sweep_file(
    dir: &Path,
    name: &str,
    layouts: &[&str],
    strategies: &[&str],
    trials: usize,
    steps: usize,
) -> PathBuf {
    let lockboxes: Vec<String> = layouts
        .iter()
        .map(|l| {
            format!(
                "{:?}",
                repo().join("lockboxes").join(l).display().to_string()
            )
        })
        .collect();
    let strategies: Vec<String> = strategies.iter().map(|s| format!("{s:?}")).collect();
    let text = format!(
        "name = {name:?}\ndescription = \"test\"\nlockboxes = [{}]\npriors = [\"uniform\", \"adversarial\"]\nstrategies = [{}]\ntrials = {trials}\nsteps = {steps}\nseed = 7\n",
        lockboxes.join(", "),
        strategies.join(", ")
    );
    let path = dir.join(format!("{name}.toml"));
    fs::write(&path, text).unwrap();
    path
}

fn run(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    shard: Option<Shard>,
) -> lockbox::experiment::SweepSummary {
    let options = RunOptions {
        out_dir: out.to_path_buf(),
        threads,
        shard,
        trace: true,
        trace_belief: false,
    };
    run_sweep(sweep, &options, &|_| {}).unwrap()
}

fn assert_same_files(a: &Path, b: &Path) {
    for file in ["steps.csv", "trials.csv", "decisions.csv", "manifest.json"] {
        let x = fs::read(a.join(file)).unwrap();
        let y = fs::read(b.join(file)).unwrap();
        assert!(
            x == y,
            "{file} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn results_are_byte_identical_across_thread_counts_and_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let path = sweep_file(
        tmp.path(),
        "det",
        &["serial-4.toml", "robot.toml"],
        &["random", "expert", "maxce", "maxce2", "oracle"],
        3,
        12,
    );
    let sweep = Sweep::load(&path).unwrap();
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    assert_eq!(run(&sweep, &one, 1, None).ran, 2 * 2 * 5 * 3);
    run(&sweep, &two, 2, None);
    assert_same_files(&one, &two);

    let shards: Vec<PathBuf> = (0..3)
        .map(|i| tmp.path().join(format!("shard-{i}")))
        .collect();
    for (i, dir) in shards.iter().enumerate() {
        run(&sweep, dir, 2, Some(Shard { index: i, count: 3 }));
    }
    let merged = tmp.path().join("merged");
    let summary = merge(&shards, &merged).unwrap();
    assert_eq!((summary.trials, summary.missing), (60, 0));
    assert_same_files(&one, &merged);
    // Merging again into the same sweep's folder is fine; into an input, or onto another
    // sweep's results, is refused and changes nothing.
    merge(&shards, &merged).unwrap();
    assert_same_files(&one, &merged);
    let before = fs::read(shards[0].join("steps.csv")).unwrap();
    let spelled = tmp.path().join("shard-1/../shard-0");
    let err = merge(&shards, &spelled).unwrap_err().to_string();
    assert!(err.contains("is one of the folders being merged"), "{err}");
    assert_eq!(fs::read(shards[0].join("steps.csv")).unwrap(), before);
    let other = tmp.path().join("other");
    let other_sweep = sweep_file(tmp.path(), "other", &["serial-4.toml"], &["random"], 1, 3);
    run(&Sweep::load(&other_sweep).unwrap(), &other, 1, None);
    let err = merge(&shards, &other).unwrap_err().to_string();
    assert!(
        err.contains("already holds the results of a different sweep"),
        "{err}"
    );
}

#[test]
fn common_random_numbers_give_every_strategy_the_same_simulator_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let path = sweep_file(
        tmp.path(),
        "crn",
        &["serial-4.toml"],
        &["random", "maxce"],
        2,
        5,
    );
    let sweep = Sweep::load(&path).unwrap();
    let plan: Vec<_> = sweep.plan().collect();
    let sim_seeds = |trial: usize| -> Vec<u64> {
        plan.iter()
            .filter(|p| p.trial == trial)
            .map(|p| sweep.seeds(p).sim)
            .collect()
    };
    for trial in 0..2 {
        let seeds = sim_seeds(trial);
        assert!(seeds.iter().all(|&s| s == seeds[0]), "{seeds:?}");
    }
    assert_ne!(sim_seeds(0)[0], sim_seeds(1)[0]);
    let strategy_seeds: std::collections::HashSet<u64> =
        plan.iter().map(|p| sweep.seeds(p).strategy).collect();
    assert_eq!(
        strategy_seeds.len(),
        plan.len(),
        "strategy seeds differ per trial"
    );
}

/// `lockbox sweep PATH --threads 2 --trace --out OUT`.
fn sweep_command(path: &Path, out: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lockbox"));
    command.args([
        "sweep",
        path.to_str().unwrap(),
        "--threads",
        "2",
        "--trace",
        "--out",
        out.to_str().unwrap(),
    ]);
    command
}

/// Each trial key (lockbox … trial, the first six columns) appears exactly once in trials.csv
/// and has steps + 1 rows in steps.csv.
fn assert_every_trial_once(dir: &Path, trials: usize, steps: usize) {
    let text = fs::read_to_string(dir.join("trials.csv")).unwrap();
    let keys: Vec<String> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(6).collect::<Vec<_>>().join(","))
        .collect();
    let unique: std::collections::HashSet<&String> = keys.iter().collect();
    assert_eq!(keys.len(), trials, "trials.csv rows");
    assert_eq!(unique.len(), trials, "no duplicates");
    let step_rows = fs::read_to_string(dir.join("steps.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(step_rows, trials * (steps + 1));
}

#[test]
fn a_sweep_killed_mid_way_resumes_without_duplicates_or_gaps() {
    let tmp = tempfile::tempdir().unwrap();
    // Slow enough to kill mid-way in a debug build: many 2-step look-ahead trials.
    let path = sweep_file(
        tmp.path(),
        "resume",
        &["serial-6.toml", "robot.toml", "ngram-6.toml"],
        &["maxce2_full", "maxce2", "random"],
        20,
        30,
    );
    let out = tmp.path().join("out");
    let reference = tmp.path().join("reference");
    let sweep = Sweep::load(&path).unwrap();
    run(&sweep, &reference, 2, None);

    let mut child = sweep_command(&path, &out)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill (SIGKILL) once some trials are committed.
    let started = Instant::now();
    loop {
        let rows = fs::read_to_string(out.join("trials.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 20 || started.elapsed() > Duration::from_secs(60) {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let committed = fs::read_to_string(out.join("trials.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(
        committed < 3 * 2 * 3 * 20,
        "the kill came after the sweep had finished; make it slower"
    );
    // A torn last line, as a kill in the middle of a write would leave.
    let mut steps = fs::read(out.join("steps.csv")).unwrap();
    steps.extend_from_slice(b"serial-6,serial,uniform,maxce2_full,19,123,4,2,1,0.5");
    fs::write(out.join("steps.csv"), steps).unwrap();

    let status = sweep_command(&path, &out)
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    assert_every_trial_once(&out, 3 * 2 * 3 * 20, 30);
    assert_same_files(&reference, &out);
}

#[test]
fn a_failing_trial_is_recorded_and_the_rest_complete() {
    let tmp = tempfile::tempdir().unwrap();
    // Two joints at the same place: the proximity prior cannot be formed there.
    let layout = tmp.path().join("same-place.toml");
    fs::write(
        &layout,
        "name = \"same-place\"\n[[joint]]\nname = \"a\"\nkind = \"revolute\"\nlocation = [0, 0]\nrange = [0, 90]\n[[joint]]\nname = \"b\"\nkind = \"revolute\"\nlocation = [0, 0]\nrange = [0, 90]\n[[rule]]\nlocker = \"a\"\ntarget = \"b\"\ninterval = [0, 45]\n",
    )
    .unwrap();
    let text = format!(
        "name = \"fail\"\nlockboxes = [{:?}, {:?}]\npriors = [\"uniform\", \"proximity\"]\nstrategies = [\"maxce\"]\ntrials = 2\nsteps = 5\n",
        layout.display().to_string(),
        repo().join("lockboxes/serial-4.toml").display().to_string()
    );
    let path = tmp.path().join("fail.toml");
    fs::write(&path, text).unwrap();
    let sweep = Sweep::load(&path).unwrap();
    let out = tmp.path().join("out");
    let summary = run(&sweep, &out, 2, None);
    assert_eq!(summary.ran, 8);
    assert_eq!(summary.failures.len(), 2, "{:?}", summary.failures);
    assert!(
        summary.failures[0].contains("same-place / proximity")
            && summary.failures[0].contains("share a location"),
        "{:?}",
        summary.failures
    );
    let trials = fs::read_to_string(out.join("trials.csv")).unwrap();
    assert_eq!(trials.lines().count(), 1 + 8);
    assert_eq!(
        trials
            .lines()
            .filter(|l| l.contains("share a location"))
            .count(),
        2
    );
    // The CLI exits non-zero and names the failures.
    let output = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args([
            "sweep",
            path.to_str().unwrap(),
            "--out",
            tmp.path().join("cli").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stderr).contains("2 failed"));
}

#[test]
fn bad_sweep_files_name_the_key_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        ("name = \"x\"\nlockboxes = [\"nothing-*.toml\"]\npriors = [\"uniform\"]\nstrategies = [\"maxce\"]\ntrials = 1\n", "lockboxes", 2),
        ("name = \"x\"\nlockboxes = []\npriors = [\"uniform\"]\nstrategies = [\"maxce\"]\ntrials = 1\n", "lockboxes", 2),
        ("name = \"x\"\nlockboxes = [\"a.toml\"]\npriors = [\"uniform\"]\nstrategies = [\"maxce\"]\ntrials = 0\n", "trials", 5),
        ("name = \"x\"\nlockboxes = [\"a.toml\"]\npriors = [\"uniform\"]\nstratgies = [\"maxce\"]\ntrials = 1\n", "stratgies", 4),
        ("name = \"x\"\nlockboxes = [\"a.toml\"]\npriors = [\"uniform\"]\nstrategies = [\"maxce\"]\ntrials = 1\nalpha = -1\n", "alpha", 6),
        ("name = \"x\"\nlockboxes = [\"a.toml\"]\npriors = [\"uniform\"]\nstrategies = [\"no/such.rhai\"]\ntrials = 1\n", "strategies", 4),
    ];
    fs::copy(
        repo().join("lockboxes/serial-4.toml"),
        tmp.path().join("a.toml"),
    )
    .unwrap();
    for (text, key, line) in cases {
        let err = Sweep::parse(text, &tmp.path().join("bad.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains(key), "{err}");
        assert!(err.contains(&format!("bad.toml:{line}:")), "{err}");
    }
}

#[test]
fn a_sweep_with_a_broken_script_records_its_failures_and_completes_the_rest() {
    let tmp = tempfile::tempdir().unwrap();
    // Fine for two steps, then loops forever: the sweep's operations limit stops it.
    fs::write(
        tmp.path().join("stuck.rhai"),
        "fn select(ctx) {\n    if ctx.step < 2 { return 0; }\n    loop { }\n}\n",
    )
    .unwrap();
    fs::copy(
        repo().join("strategies/infogain.rhai"),
        tmp.path().join("infogain.rhai"),
    )
    .unwrap();
    let text = format!(
        "name = \"broken\"\nlockboxes = [{:?}]\npriors = [\"uniform\"]\nstrategies = [\"maxce\", \"stuck.rhai\", \"infogain.rhai\"]\ntrials = 2\nsteps = 6\nmax_operations = 20000\n",
        repo().join("lockboxes/serial-4.toml").display().to_string(),
    );
    let path = tmp.path().join("broken.toml");
    fs::write(&path, text).unwrap();
    let sweep = Sweep::load(&path).unwrap();
    let out = tmp.path().join("out");
    let summary = run(&sweep, &out, 2, None);
    assert_eq!(summary.ran, 6);
    assert_eq!(summary.failures.len(), 2, "{:?}", summary.failures);
    for failure in &summary.failures {
        assert!(failure.contains("serial-4 / uniform / stuck"), "{failure}");
        assert!(
            failure.contains("stuck.rhai:3:"),
            "names the script line: {failure}"
        );
        assert!(failure.contains("step 2"), "names the step: {failure}");
    }
    let trials = fs::read_to_string(out.join("trials.csv")).unwrap();
    let completed = trials.lines().skip(1).filter(|l| l.ends_with(',')).count();
    assert_eq!(
        completed, 4,
        "maxce and infogain trials all complete:\n{trials}"
    );
    assert_eq!(
        fs::read_to_string(out.join("steps.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 4 * 7
    );
}

#[test]
fn bounds_are_labelled_and_robot_options_are_sweep_keys() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(
        tmp.path().join("peek.rhai"),
        "// declares itself a bound: it may read the truth\nfn bound() { true }\nfn select(ctx) { ctx.choose(ctx.oracle_actions() + [0]) }\n",
    )
    .unwrap();
    let layout = repo().join("lockboxes/serial-4.toml").display().to_string();
    let text = |extra: &str| {
        format!(
            "name = \"roles\"\nlockboxes = [{layout:?}]\npriors = [\"uniform\"]\nstrategies = [\"maxce\", \"oracle\", \"peek.rhai\"]\ntrials = 1\nsteps = 5\n{extra}"
        )
    };
    let path = tmp.path().join("roles.toml");
    fs::write(&path, text("detection = \"tracking\"\nthreshold = 0.2\n")).unwrap();
    let sweep = Sweep::load(&path).unwrap();
    assert_eq!(
        sweep.detection,
        lockbox::sim::DetectionMode::Tracking { threshold: 0.2 }
    );
    let out = tmp.path().join("out");
    run(&sweep, &out, 1, None);
    let trials = fs::read_to_string(out.join("trials.csv")).unwrap();
    let roles: Vec<(String, String)> = trials
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[3].to_string(), f[4].to_string())
        })
        .collect();
    let expect = [
        ("maxce", "strategy"),
        ("oracle", "bound"),
        ("peek", "bound"),
    ];
    assert_eq!(
        roles,
        expect.map(|(s, r)| (s.to_string(), r.to_string())),
        "{trials}"
    );

    // A bad threshold and an unknown strategy are refused when the sweep is read, with the line.
    for (extra, strategies, needle, line) in [
        ("threshold = 5\n", None, "strictly between 0 and 1", 7),
        (
            "detection = \"sonar\"\n",
            None,
            "unknown detection mode \"sonar\"",
            7,
        ),
        (
            "",
            Some("[\"maxce\", \"oracel\"]"),
            "unknown strategy \"oracel\"",
            4,
        ),
    ] {
        let mut t = text(extra);
        if let Some(list) = strategies {
            t = t.replace("[\"maxce\", \"oracle\", \"peek.rhai\"]", list);
        }
        let err = Sweep::parse(&t, &path).unwrap_err().to_string();
        assert!(
            err.contains(needle) && err.contains(&format!("roles.toml:{line}:")),
            "{err}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Runs that cannot fit, two writers, full disks.

/// `lockbox sweep` with `args`, its exit status and stderr.
/// A sweep's worker threads share the host it was loaded on: the host's sink receives each
/// decision's `print` once, from every thread, and the results are those of a sweep whose
/// messages are discarded, byte for byte.
#[test]
fn a_sweeps_scripts_print_to_the_host_it_was_loaded_on() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(
        tmp.path().join("talk.rhai"),
        "fn select(ctx) {\n    print(`t${ctx.step}`);\n    ctx.step % ctx.n\n}\n",
    )
    .unwrap();
    let text = format!(
        "name = \"talk\"\nlockboxes = [{:?}]\npriors = [\"uniform\"]\nstrategies = [\"talk.rhai\"]\ntrials = 4\nsteps = 3\n",
        repo().join("lockboxes/serial-4.toml").display().to_string(),
    );
    let path = tmp.path().join("talk.toml");
    fs::write(&path, text).unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let sink = seen.clone();
    let host = ScriptHost::with_output(ScriptLimits::default(), move |m| {
        sink.lock().unwrap().push(m.to_string())
    });
    let talking = Sweep::load_allowing(&path, &RobotGrants::none(), &host).unwrap();
    run(&talking, &tmp.path().join("talking"), 2, None);
    let mut messages = seen.lock().unwrap().clone();
    messages.sort();
    let mut expected: Vec<String> = (0..3)
        .flat_map(|t| vec![format!("talk.rhai:2:5: step {t}: t{t}"); 4])
        .collect();
    expected.sort();
    let tails: Vec<String> = messages
        .iter()
        .map(|m| m.rsplit('/').next().unwrap().to_string())
        .collect();
    assert_eq!(tails, expected);
    let silent = Sweep::load(&path).unwrap();
    run(&silent, &tmp.path().join("silent"), 1, None);
    assert_same_files(&tmp.path().join("talking"), &tmp.path().join("silent"));
}

fn lockbox_sweep(args: &[&str]) -> (std::process::ExitStatus, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .arg("sweep")
        .args(args)
        .output()
        .unwrap();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn sweeps_too_large_to_hold_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    // 10^12 trials: refused with the figure, and no output folder is made.
    let huge = sweep_file(
        tmp.path(),
        "huge",
        &["serial-4.toml"],
        &["random", "maxce"],
        1_000_000_000_000,
        30,
    );
    let out = tmp.path().join("out-huge");
    let (status, stderr) = lockbox_sweep(&[huge.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!status.success());
    assert!(
        stderr.contains("GB of steps.csv") && stderr.contains("--shard I/N"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written for a refused sweep");
    // 10^8 steps: refused when the sweep is read, naming the key and the line.
    let long = sweep_file(
        tmp.path(),
        "long",
        &["serial-4.toml"],
        &["random"],
        1,
        100_000_000,
    );
    let err = Sweep::load(&long).unwrap_err().to_string();
    assert!(
        err.contains("long.toml:7: key `steps`") && err.contains("1000000"),
        "{err}"
    );
    // A count too large to even multiply out (2 priors × 2 strategies × 2^63 − 1).
    let text = fs::read_to_string(&huge)
        .unwrap()
        .replace("trials = 1000000000000", "trials = 9223372036854775807");
    let err = Sweep::parse(&text, &huge).unwrap_err().to_string();
    assert!(
        err.contains("key `trials`") && err.contains("more trials than can be counted"),
        "{err}"
    );
}

#[test]
fn thread_counts_beyond_four_per_core_are_capped_and_said() {
    let tmp = tempfile::tempdir().unwrap();
    let path = sweep_file(tmp.path(), "threads", &["serial-4.toml"], &["random"], 2, 3);
    let out = tmp.path().join("out");
    let (status, stderr) = lockbox_sweep(&[
        path.to_str().unwrap(),
        "--threads",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(status.success(), "{stderr}");
    assert!(stderr.contains("--threads 100000 capped at"), "{stderr}");
}

#[test]
fn a_second_writer_of_one_folder_is_refused_naming_the_first() {
    let tmp = tempfile::tempdir().unwrap();
    let path = sweep_file(
        tmp.path(),
        "busy",
        &["serial-4.toml", "robot.toml"],
        &["maxce2_full"],
        40,
        30,
    );
    let out = tmp.path().join("out");
    let mut first = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args([
            "sweep",
            path.to_str().unwrap(),
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the first run holds the folder (its lock file names it).
    let deadline = Instant::now() + Duration::from_secs(20);
    while fs::read_to_string(out.join(".lock"))
        .unwrap_or_default()
        .trim()
        != first.id().to_string()
    {
        assert!(
            Instant::now() < deadline,
            "the first run never took the folder"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let (status, stderr) = lockbox_sweep(&[path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let still_running = first.try_wait().unwrap().is_none();
    assert!(!status.success(), "{stderr}");
    if still_running {
        assert!(
            stderr.contains("is being written by another lockbox run")
                && stderr.contains(&format!("process {}", first.id())),
            "{stderr}"
        );
    }
    assert!(first.wait().unwrap().success());
    // Once the first is done, the folder is free again: a rerun resumes (nothing left to do).
    let (status, stderr) = lockbox_sweep(&[path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(
        status.success() && stderr.contains("0 trials run"),
        "{stderr}"
    );
}

#[test]
fn a_full_disk_stops_the_sweep_at_once_keeps_committed_trials_and_leaves_no_temporaries() {
    let tmp = tempfile::tempdir().unwrap();
    let path = sweep_file(
        tmp.path(),
        "full",
        &["serial-4.toml", "robot.toml"],
        &["random", "maxce"],
        20,
        30,
    );
    let out = tmp.path().join("out");
    // A file size limit of 64 KiB stands in for a full disk: writes past it fail (EFBIG) the way
    // they fail with ENOSPC, and SIGXFSZ is ignored so the write returns an error.
    let limited = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f 128; exec {} sweep {} --threads 2 --out {}",
            env!("CARGO_BIN_EXE_lockbox"),
            path.display(),
            out.display()
        ))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&limited.stderr);
    assert!(!limited.status.success(), "{stderr}");
    assert!(
        stderr.contains("steps.csv") && stderr.contains("too large"),
        "names the file and the cause: {stderr}"
    );
    let leftovers: Vec<String> = fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporaries left: {leftovers:?}");
    // With space again, the same command resumes to exactly what an uninterrupted run writes.
    let (status, stderr) = lockbox_sweep(&[path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(status.success(), "{stderr}");
    let clean = tmp.path().join("clean");
    let (status, _) = lockbox_sweep(&[path.to_str().unwrap(), "--out", clean.to_str().unwrap()]);
    assert!(status.success());
    for file in ["steps.csv", "trials.csv"] {
        assert!(
            fs::read(out.join(file)).unwrap() == fs::read(clean.join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn mismatch_and_bad_layout_messages_are_for_people() {
    let tmp = tempfile::tempdir().unwrap();
    let path = sweep_file(tmp.path(), "words", &["serial-4.toml"], &["random"], 2, 3);
    let shard = tmp.path().join("shard");
    let (status, _) = lockbox_sweep(&[
        path.to_str().unwrap(),
        "--shard",
        "0/3",
        "--out",
        shard.to_str().unwrap(),
    ]);
    assert!(status.success());
    let (status, stderr) =
        lockbox_sweep(&[path.to_str().unwrap(), "--out", shard.to_str().unwrap()]);
    assert!(!status.success());
    assert!(
        stderr.contains("shard 0/3 there, the whole sweep now"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("Some(") && !stderr.contains("None"),
        "{stderr}"
    );

    // A bad layout inside a sweep: its error is printed once, with both places.
    fs::write(tmp.path().join("bad.toml"), "name = \"bad\"\n").unwrap();
    let sweep = tmp.path().join("uses-bad.toml");
    fs::write(&sweep, "name = \"x\"\nlockboxes = [\"bad.toml\"]\npriors = [\"uniform\"]\nstrategies = [\"random\"]\ntrials = 1\n").unwrap();
    let (status, stderr) = lockbox_sweep(&[sweep.to_str().unwrap()]);
    assert!(!status.success());
    assert!(
        stderr.contains("uses-bad.toml:2: in key `lockboxes`: ") && stderr.contains("bad.toml:1:"),
        "{stderr}"
    );
    assert_eq!(stderr.matches("defines no joints").count(), 1, "{stderr}");
}

#[test]
fn parents_is_an_axis_with_shared_random_numbers_and_one_is_the_plain_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let base = sweep_file(tmp.path(), "plain", &["robot.toml"], &["maxce"], 3, 20);
    let text = fs::read_to_string(&base).unwrap();
    let one = tmp.path().join("one.toml");
    fs::write(&one, format!("{text}parents = [1]\n")).unwrap();
    let both = tmp.path().join("both.toml");
    fs::write(&both, format!("{text}parents = [1, 2]\n")).unwrap();
    // `parents = [1]` is the sweep without the key: the same rows, byte for byte.
    let (plain_out, one_out) = (tmp.path().join("plain-out"), tmp.path().join("one-out"));
    run(&Sweep::load(&base).unwrap(), &plain_out, 2, None);
    run(&Sweep::load(&one).unwrap(), &one_out, 1, None);
    for file in ["steps.csv", "trials.csv", "decisions.csv"] {
        assert_eq!(
            fs::read(plain_out.join(file)).unwrap(),
            fs::read(one_out.join(file)).unwrap(),
            "{file}"
        );
    }
    // Two values: each prior twice, the second labelled, with the first's seeds.
    let sweep = Sweep::load(&both).unwrap();
    let labels: Vec<String> = sweep.priors.iter().map(|p| p.label()).collect();
    assert_eq!(
        labels,
        [
            "uniform",
            "uniform (parents=2)",
            "adversarial",
            "adversarial (parents=2)"
        ]
    );
    let parents: Vec<usize> = sweep.priors.iter().map(|p| p.parents).collect();
    assert_eq!(parents, [1, 2, 1, 2]);
    let out = tmp.path().join("both-out");
    run(&sweep, &out, 2, None);
    let trials = fs::read_to_string(out.join("trials.csv")).unwrap();
    let seeds_of = |prior: &str| -> Vec<String> {
        trials
            .lines()
            .filter(|l| l.split(',').nth(2) == Some(prior))
            .map(|l| l.split(',').nth(6).unwrap().to_string())
            .collect()
    };
    assert_eq!(seeds_of("uniform").len(), 3);
    assert_eq!(seeds_of("uniform"), seeds_of("uniform (parents=2)"));
    // The plain rows of the two-valued sweep are the plain sweep's.
    let plain_trials = fs::read_to_string(plain_out.join("trials.csv")).unwrap();
    for line in plain_trials.lines().skip(1) {
        assert!(trials.contains(line), "{line}");
    }
    // Bad values name the key and the line.
    for (value, words) in [
        ("[0]", "0 is not a parent-set size"),
        ("[4]", "4 is not a parent-set size"),
        ("[2, 2]", "listed twice"),
        ("[]", "at least one value"),
    ] {
        let err = Sweep::parse(
            &format!("{text}parents = {value}\n"),
            &tmp.path().join("bad.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("key `parents`") && err.contains(words),
            "{err}"
        );
        assert!(err.contains("bad.toml:9:"), "{err}");
    }
}
