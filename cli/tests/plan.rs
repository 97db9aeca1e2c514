//! The planner `plan` through the binary: a sweep with it (a weight grid, parents = 2 and the
//! study model) gives byte-identical results with 1 and 2 threads, opens a box whose goal is
//! free at the first action, and a bad parameter is refused naming the sweep file, the key and
//! what it takes.

use std::fs;
use std::path::Path;

mod common;
use common::bridge::{run as lockbox, succeeded};
use common::{repo, scratch_folder, write_file};

/// A sweep of the planner on serial-4 and the robot box, its default and a weight grid, under
/// the exact and the study model, with `parents` lockers per joint.
fn plan_sweep(dir: &Path, name: &str, parents: usize, models: &str) -> String {
    let boxes = ["serial-4.toml", "robot.toml"].map(|b| {
        format!(
            "{:?}",
            repo().join("lockboxes").join(b).display().to_string()
        )
    });
    write_file(
        dir,
        &format!("{name}.toml"),
        &format!(
            "name = {name:?}\nlockboxes = [{}]\npriors = [\"uniform\", \"adversarial\"]\n\
             strategies = [\"plan\", {{ name = \"plan\", params = {{ weight = [0.0, 3.0], horizon = 1 }} }}]\n\
             trials = 2\nsteps = 12\nseed = 11\nparents = [{parents}]\nmodels = [{models}]\n",
            boxes.join(", ")
        ),
    )
}

#[test]
fn plan_sweeps_are_the_same_bytes_with_one_thread_or_two() {
    let dir = scratch_folder("plan", "threads");
    for (name, parents, models) in [
        ("one-locker", 1, "\"exact\", \"study\""),
        ("two-lockers", 2, "\"exact\""),
    ] {
        let file = plan_sweep(&dir, name, parents, models);
        let mut outs = Vec::new();
        for threads in ["1", "2"] {
            let out = dir.join(format!("{name}-{threads}"));
            succeeded(&lockbox(&[
                "sweep",
                &file,
                "--threads",
                threads,
                "--trace",
                "--out",
                out.to_str().unwrap(),
            ]));
            outs.push(out);
        }
        for file in ["steps.csv", "trials.csv", "decisions.csv"] {
            let a = fs::read(outs[0].join(file)).unwrap();
            assert!(!a.is_empty());
            assert_eq!(a, fs::read(outs[1].join(file)).unwrap(), "{name}: {file}");
        }
        let trials = fs::read_to_string(outs[0].join("trials.csv")).unwrap();
        // 2 boxes × 2 priors × 3 policies × 2 trials (× 2 models for the first), none failed.
        let rows = trials.lines().skip(1).count();
        assert_eq!(rows, if parents == 1 { 48 } else { 24 }, "{trials}");
        assert!(trials.contains("plan(horizon=1.0,weight=3.0)"), "{trials}");
        assert!(trials.lines().skip(1).all(|l| l.ends_with(',')), "{trials}");
    }
}

#[test]
fn a_goal_free_from_the_start_is_opened_by_the_first_action() {
    // Two joints, neither locked: the goal (j1) opens at the first action, whatever the seed.
    let dir = scratch_folder("plan", "free-goal");
    let layout = write_file(
        &dir,
        "free.toml",
        "name = \"free\"\ngoals = [\"j1\"]\n\
         [[joint]]\nname = \"j0\"\nkind = \"revolute\"\nlocation = [0, 0]\nrange = [0, 90]\n\
         [[joint]]\nname = \"j1\"\nkind = \"revolute\"\nlocation = [1, 0]\nrange = [0, 90]\n",
    );
    for seed in ["0", "1", "2", "3"] {
        let output = lockbox(&[
            "run",
            "--lockbox",
            &layout,
            "--strategy",
            "plan",
            "--steps",
            "3",
            "--seed",
            seed,
        ]);
        succeeded(&output);
        let text = String::from_utf8_lossy(&output.stdout);
        assert!(text.contains("opened at step 1"), "seed {seed}:\n{text}");
    }
}

#[test]
fn a_bad_parameter_is_refused_with_what_it_takes() {
    let dir = scratch_folder("plan", "bad-param");
    let layout = repo().join("lockboxes/serial-4.toml");
    let output = lockbox(&[
        "run",
        "--lockbox",
        layout.to_str().unwrap(),
        "--strategy",
        "plan",
        "--param",
        "horizon=9",
    ]);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("`horizon` must be a whole number from 1 to 4, got 9"),
        "{stderr}"
    );
    let file = write_file(
        &dir,
        "bad.toml",
        &format!(
            "name = \"bad\"\nlockboxes = [{:?}]\npriors = [\"uniform\"]\nstrategies = [{{ name = \"plan\", params = {{ depth = 2 }} }}]\ntrials = 1\nsteps = 3\n",
            layout.display().to_string()
        ),
    );
    let out = dir.join("out");
    let output = lockbox(&["sweep", &file, "--out", out.to_str().unwrap()]);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("bad.toml"), "{stderr}");
    assert!(
        stderr.contains("`depth` is not one of its parameters; it takes budget, horizon, learning_horizon, locality, optimism, samples, stuck, trust, unreachable, weight"),
        "{stderr}"
    );
    assert!(!out.join("trials.csv").exists(), "nothing written");
}
