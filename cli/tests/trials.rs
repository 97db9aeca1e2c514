//! End-to-end trials on the shipped layouts: the oracle's bound, seeding, `lockbox run`, and a
//! trial against a robot written here (not the simulator).

use std::collections::{HashSet, VecDeque};
use std::process::Command;

use lockbox::belief::prior::Uniform;
use lockbox::belief::BetaPrior;
use lockbox::experiment::{TrialRecord, TrialSeeds};
use lockbox::layout::{JointKind, Layout, Limit};
use lockbox::location::Location;
use lockbox::resolve;
use lockbox::robot::{JointInfo, Perception, Robot, RobotError};
use lockbox::script::{ScriptHost, ScriptLimits};
use lockbox::sim::DetectionMode;
use lockbox::strategy::{self, Role};

mod common;
use common::repo;

fn shipped_layouts() -> Vec<Layout> {
    let layouts = common::shipped_layouts();
    // The reference set's 19, robot-study and the three two-locker boxes.
    assert_eq!(layouts.len(), 23);
    layouts
}

/// Minimum number of actions that opens every goal, by a breadth-first search written here from
/// the layout's rules and joint limits (independent of the engine's `Truth` and oracle).
fn minimum_opening(layout: &Layout) -> usize {
    let joints = layout.joints();
    let at_limit = |k: usize, open_bits: u64| {
        if open_bits >> k & 1 == 1 {
            joints[k].info.open_limit()
        } else {
            joints[k].info.closed_limit()
        }
    };
    // A rule holds on its own, or with its group: a group holds only while all its rules do.
    let engaged = |r: &lockbox::layout::LockRule, bits: u64| {
        r.probability >= 0.5 && r.covers(at_limit(r.locker, bits))
    };
    let locked = |j: usize, bits: u64| {
        layout.rules().iter().any(|r| {
            r.target == j
                && match r.group {
                    None => engaged(r, bits),
                    Some(g) => layout
                        .rules()
                        .iter()
                        .filter(|m| m.group == Some(g))
                        .all(|m| engaged(m, bits)),
                }
        })
    };
    let goals: u64 = layout.goals().iter().map(|&g| 1u64 << g).sum();
    let start = layout
        .initial_config()
        .as_word()
        .expect("a shipped box has ≤ 64 joints");
    let mut seen = HashSet::from([(start, start & goals)]);
    let mut queue = VecDeque::from([(start, start & goals, 0usize)]);
    while let Some((bits, opened, depth)) = queue.pop_front() {
        if opened == goals {
            return depth;
        }
        for j in 0..joints.len() {
            if !locked(j, bits) {
                let next = bits ^ (1 << j);
                let state = (next, opened | (next & goals));
                if seen.insert(state) {
                    queue.push_back((state.0, state.1, depth + 1));
                }
            }
        }
    }
    panic!("{} cannot be opened", layout.name());
}

fn trial(layout: &Layout, name: &str, seed: u64, steps: usize) -> TrialRecord {
    trial_with_parents(layout, name, seed, steps, 1).unwrap()
}

fn trial_with_parents(
    layout: &Layout,
    name: &str,
    seed: u64,
    steps: usize,
    parents: usize,
) -> Result<TrialRecord, lockbox::experiment::TrialError> {
    let setup = common::Setup {
        goals: layout.goals(),
        steps,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: seed,
            strategy: seed,
        },
        trace: false,
        parents,
    };
    let truth = layout.truth();
    let mut policy = resolve::policy(name, Some(&truth), &ScriptHost::default()).unwrap();
    common::run_simulated(
        layout,
        DetectionMode::default(),
        &setup,
        &mut Uniform,
        policy.strategy.as_mut(),
    )
}

#[test]
fn oracle_opens_every_shipped_layout_in_the_minimum_number_of_actions() {
    for layout in shipped_layouts() {
        let minimum = minimum_opening(&layout);
        let record = trial(&layout, "oracle", 1, 30);
        assert_eq!(record.steps_to_open, Some(minimum), "{}", layout.name());
        // Chains need one action per joint from the closed start; opened-one saves the first.
        if layout.name().starts_with("serial")
            || layout.name().starts_with("zigzag")
            || layout.name().starts_with("ngram")
        {
            let expected = layout.n_joints() - usize::from(layout.name().ends_with("opened-one"));
            assert_eq!(minimum, expected, "{}", layout.name());
        }
        // The two-locker boxes, by hand (their files' headers): 0–4; 2, 3, 4; 0, 2, 0, 3, 4.
        let by_hand = [("pairs-5", 5), ("either-5", 3), ("crossed-5", 5)];
        if let Some(&(_, expected)) = by_hand.iter().find(|(name, _)| *name == layout.name()) {
            assert_eq!(minimum, expected, "{}", layout.name());
        }
    }
}

#[test]
fn same_seed_same_trajectory_different_seed_different() {
    let layout = Layout::load(&repo().join("lockboxes/robot.toml")).unwrap();
    for name in strategy::catalogue::NATIVE.iter().map(|s| s.name) {
        let a = trial(&layout, name, 11, 30);
        assert_eq!(a, trial(&layout, name, 11, 30), "{name}");
    }
    let joints = |r: &TrialRecord| r.rows.iter().map(|row| row.joint).collect::<Vec<_>>();
    assert_ne!(
        joints(&trial(&layout, "random", 11, 30)),
        joints(&trial(&layout, "random", 12, 30))
    );
    assert_ne!(
        joints(&trial(&layout, "maxce", 11, 30)),
        joints(&trial(&layout, "maxce", 12, 30))
    );
}

#[test]
fn every_native_strategy_runs_on_every_shipped_layout_with_sane_metrics() {
    for layout in shipped_layouts() {
        for name in strategy::catalogue::NATIVE.iter().map(|s| s.name) {
            let record = trial(&layout, name, 3, 15);
            assert_eq!(record.rows.len(), 16);
            for row in &record.rows {
                let m = row.metrics;
                let n = layout.n_joints() as f64;
                let (kl, correct, classified) = (
                    m.kl_truth.unwrap(),
                    m.correct.unwrap(),
                    m.classified.unwrap(),
                );
                assert!(
                    kl >= -1e-12 && m.entropy >= -1e-12,
                    "{name} on {}: {m:?}",
                    layout.name()
                );
                assert!(
                    (0.0..=n + 1e-9).contains(&correct) && (0.0..=n + 1e-9).contains(&classified)
                );
            }
            // Every joint open implies the goal open: solved no later than not_opened hits 0.
            if let Some(all_open) = record.rows.iter().position(|r| r.metrics.not_opened == 0) {
                assert!(
                    record.steps_to_open.is_some_and(|t| t <= all_open),
                    "{name} on {}",
                    layout.name()
                );
            }
        }
    }
}

#[test]
fn lockbox_run_prints_steps_and_writes_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("run.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args([
            "run",
            "--lockbox",
            repo().join("lockboxes/serial-4.toml").to_str().unwrap(),
            "--strategy",
            "oracle",
            "--prior",
            "adversarial",
            "--steps",
            "6",
            "--seed",
            "4",
            "--csv",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("kl_truth") && stdout.contains("solved: true, opened at step 4"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 7);
    assert!(text.starts_with("lockbox,family,prior,strategy,trial,seed,step,joint,observed"));

    let bad = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args([
            "run",
            "--lockbox",
            repo().join("lockboxes/serial-4.toml").to_str().unwrap(),
            "--strategy",
            "maxcee",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("unknown strategy \"maxcee\"") && stderr.contains("maxce2_full"),
        "{stderr}"
    );
}

/// A two-joint box written by hand, not the simulator: a door (joint 0) that is always free and
/// a drawer (joint 1) locked while the door is closed. It perceives exactly and counts resets.
struct DoorAndDrawer {
    open: [bool; 2],
    resets: usize,
}

impl Robot for DoorAndDrawer {
    fn describe(&self) -> Vec<JointInfo> {
        ["door", "drawer"]
            .iter()
            .enumerate()
            .map(|(j, name)| JointInfo {
                name: name.to_string(),
                kind: JointKind::Revolute,
                location: Location::spatial(j as f64, 0.0, 1.0),
                limits: (0.0, 90.0),
                open: Limit::Hi,
            })
            .collect()
    }

    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        self.open = [false; 2];
        self.resets += 1;
        Ok(vec![0.0, 0.0])
    }

    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        if joint > 1 {
            return Err(RobotError::NoSuchJoint { joint, n_joints: 2 });
        }
        let locked = joint == 1 && !self.open[0];
        if !locked {
            self.open[joint] = !self.open[joint];
        }
        let positions = self.open.iter().map(|&o| if o { 90.0 } else { 0.0 });
        Ok(Perception::completed(positions.collect(), locked))
    }
}

#[test]
fn a_trial_drives_any_robot_and_leaves_truth_metrics_empty_without_a_truth() {
    let limits = ScriptLimits::default();
    let setup = common::Setup {
        goals: &[1],
        steps: 8,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: 5,
            strategy: 5,
        },
        trace: false,
        parents: 1,
    };
    let mut robot = DoorAndDrawer {
        open: [false; 2],
        resets: 0,
    };
    let mut maxce = resolve::policy("maxce", None, &ScriptHost::new(limits)).unwrap();
    let record = common::run_trial(
        &setup,
        &mut robot,
        None,
        &mut Uniform,
        maxce.strategy.as_mut(),
    )
    .unwrap();
    assert_eq!(robot.resets, 1, "the trial resets the robot once, first");
    assert_eq!(record.rows.len(), 9);
    // Each action's observation is the robot's: the drawer is locked exactly while the door is
    // closed, and the belief's own metrics are recorded at every step.
    let mut door_open = false;
    for row in &record.rows[1..] {
        let j = row.joint.unwrap();
        assert_eq!(row.observed, Some(j == 1 && !door_open), "{record:?}");
        if row.observed == Some(false) && j == 0 {
            door_open = !door_open;
        }
        let m = row.metrics;
        assert_eq!((m.kl_truth, m.correct, m.classified), (None, None, None));
        assert!(m.entropy.is_finite() && m.entropy >= 0.0);
    }
    assert!(record.rows[8].metrics.entropy < record.rows[0].metrics.entropy);
    assert!(
        record.solved,
        "8 actions of maxce open the drawer: {record:?}"
    );

    // A bound needs the truth; without one it is refused with a message that says so.
    let err = resolve::policy("oracle", None, &ScriptHost::new(limits))
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("is a bound") && err.contains("true mechanism"),
        "{err}"
    );
    let oracle = resolve::policy(
        "oracle",
        Some(&common::load_layout("serial-4.toml").truth()),
        &ScriptHost::new(limits),
    )
    .unwrap();
    assert_eq!(oracle.role, Role::Bound);
    // Same seed, same trajectory on this robot too.
    let mut again = DoorAndDrawer {
        open: [true; 2],
        resets: 0,
    };
    let mut maxce = resolve::policy("maxce", None, &ScriptHost::new(limits)).unwrap();
    let replay = common::run_trial(
        &setup,
        &mut again,
        None,
        &mut Uniform,
        maxce.strategy.as_mut(),
    )
    .unwrap();
    assert_eq!(record, replay);
}

#[test]
fn lockbox_run_takes_the_robot_options_of_lockbox_sim() {
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_lockbox"))
            .args(["run", "--lockbox"])
            .arg(repo().join("lockboxes/serial-4.toml"))
            .args(["--strategy", "maxce", "--steps", "3"])
            .args(extra)
            .output()
            .unwrap()
    };
    let ok = run(&["--detection", "tracking", "--threshold", "0.2"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("tracking detection (threshold 0.2)"));
    for bad in [["--threshold", "-1"], ["--threshold", "5"]] {
        let out = run(&bad);
        assert!(!out.status.success());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("strictly between 0 and 1"), "{stderr}");
    }
}

#[test]
fn a_bad_csv_path_is_refused_before_the_trial_runs() {
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args(["run", "--lockbox"])
        .arg(repo().join("lockboxes/serial-4.toml"))
        .args(["--strategy", "maxce", "--csv", "/tmp"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--csv: cannot create /tmp"), "{stderr}");
    assert!(out.stdout.is_empty(), "nothing printed before the refusal");
}

#[test]
fn parent_sets_learn_the_two_locker_structure_and_refuse_what_cannot_be() {
    // 100 actions of maxce on the robot box: with pairs the MAP structure is the truth (every
    // joint classified, no ties) — which a 1-to-1 belief cannot reach for slide2, wheel3 and
    // slide4, whose true parent sets have two joints.
    let layout = Layout::load(&repo().join("lockboxes/robot.toml")).unwrap();
    let record = trial_with_parents(&layout, "maxce", 3, 100, 2).unwrap();
    let last = record.rows.last().unwrap().metrics;
    assert_eq!(last.classified, Some(5.0));
    let prior_kl = record.rows[0].metrics.kl_truth.unwrap();
    assert!(
        last.kl_truth.unwrap() < prior_kl / 4.0,
        "{:?} from {prior_kl}",
        last.kl_truth
    );
    // A size the model does not have, and a belief too large for memory, are refused.
    let err = trial_with_parents(&layout, "maxce", 3, 10, 4)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("parents = 4") && err.contains("1 to 3"),
        "{err}"
    );
    let mut text = String::from("name = \"wide\"\n");
    for j in 0..2000 {
        text += &format!(
            "[[joint]]\nname = \"j{j}\"\nkind = \"revolute\"\nlocation = [{j}, 0]\nrange = [0, 90]\n"
        );
    }
    let wide = Layout::parse(&text, "wide.toml").unwrap();
    let err = trial_with_parents(&wide, "random", 1, 1, 2)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("2001001 hypotheses") && err.contains("GiB") && err.contains("fewer parents"),
        "{err}"
    );
}
