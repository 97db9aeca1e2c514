//! End-to-end checks of the simulated robot: hand-checked runs on the robot lockbox, stochastic
//! rules, partial blocks, noise and failures, determinism, agreement with the ground truth, the
//! `lockbox sim` command, and property tests that no layout text or structure panics the loader
//! or the simulator.

use std::path::PathBuf;
use std::process::Command;

use lockbox::config::Config;
use lockbox::layout::Layout;
use lockbox::rng::rng_from_seed;
use lockbox::robot::{Observation, Phase, Robot, RobotError, Tracker};
use lockbox::sim::{DetectionMode, SimRobot};
use proptest::prelude::*;

mod common;
use common::load_layout as load;

fn lockbox_file(name: &str) -> PathBuf {
    common::repo().join("lockboxes").join(name)
}

fn robot_box(seed: u64) -> SimRobot {
    SimRobot::new(&load("robot.toml"), rng_from_seed(seed))
}

/// One action on `robot`, as the engine derives it from what the simulator perceives.
fn act(robot: &mut SimRobot, joint: usize) -> Observation {
    let mut tracker = Tracker::new(robot.describe());
    tracker.place(robot.positions());
    let perceived = robot.actuate(joint).unwrap();
    tracker.observe(joint, &perceived).unwrap()
}

// ---------------------------------------------------------------------------------------------
// The robot lockbox, by hand (rules in robot.toml: j+1 locked while j closed; j−1 locked while
// j open for j = 1, 2, 3).

#[test]
fn robot_opens_in_five_actions_along_the_chain() {
    let mut robot = robot_box(1);
    // Step k: joint k's only engaged-able rules are "k−1 closed" (k−1 is open by now) and
    // "k+1 open" (k+1 is still closed), so each moves; the configuration fills from the left.
    let expected = ["10000", "11000", "11100", "11110", "11111"];
    for (joint, bits) in expected.iter().enumerate() {
        let obs = act(&mut robot, joint);
        assert_eq!(obs.joint, joint);
        assert_eq!(obs.perceived_locked, Some(false), "joint {joint}");
        assert!(obs.moved);
        assert_eq!(obs.failed_phase, None);
        assert_eq!(obs.config_after.to_bits(5), *bits);
        assert_eq!(obs.config_after, obs.config_before.flipped(joint));
    }
    assert_eq!(robot.config(), Config::from_word(0b11111));
    assert_eq!(robot.positions(), &[90.0, 40.0, 180.0, 40.0, 90.0]);
}

#[test]
fn robot_goal_is_locked_at_the_start() {
    let mut robot = robot_box(1);
    // door5 is locked while slide4 is closed, and slide4 starts closed.
    let obs = act(&mut robot, 4);
    assert_eq!(obs.perceived_locked, Some(true));
    assert!(!obs.moved);
    assert_eq!(obs.distance, 0.0);
    assert_eq!(obs.config_before, Config::CLOSED);
    assert_eq!(obs.config_after, Config::CLOSED);
    assert_eq!(obs.positions_after, obs.positions_before);
    assert_eq!(robot.positions(), &[0.0; 5]);
}

#[test]
fn robot_opening_slide2_locks_door1() {
    let mut robot = robot_box(1);
    act(&mut robot, 0);
    act(&mut robot, 1);
    // door1 is locked while slide2 is open: the 2-to-1 part of the box.
    let obs = act(&mut robot, 0);
    assert_eq!(obs.perceived_locked, Some(true));
    assert!(!obs.moved);
    assert_eq!(obs.config_after.to_bits(5), "11000");
}

#[test]
fn out_of_range_joints_are_errors() {
    let mut robot = robot_box(1);
    assert_eq!(
        robot.actuate(5),
        Err(RobotError::NoSuchJoint {
            joint: 5,
            n_joints: 5
        })
    );
    assert!(robot.actuate(usize::MAX).is_err());
    assert_eq!(
        robot.config(),
        Config::CLOSED,
        "a refused action changes nothing"
    );
}

#[test]
fn describe_lists_the_layouts_joints() {
    let layout = load("robot.toml");
    let info = SimRobot::new(&layout, rng_from_seed(0)).describe();
    assert_eq!(info.len(), 5);
    for (info, joint) in info.iter().zip(layout.joints()) {
        assert_eq!(info, &joint.info);
    }
}

// ---------------------------------------------------------------------------------------------
// Stochastic rules, partial blocks, noise, failures.

/// A door and a slide; the slide is locked while the door is closed, with the extra lines.
fn pair(rule_extra: &str, noise: &str) -> Layout {
    let text = format!(
        r#"
name = "pair-2"
[[joint]]
name = "door"
kind = "revolute"
location = [0, 0]
range = [0, 90]
[[joint]]
name = "slide"
kind = "prismatic"
location = [1, 0]
range = [0, 40]
[[rule]]
locker = "door"
target = "slide"
interval = [0, 45]
{rule_extra}
{noise}
"#
    );
    Layout::parse(&text, "pair.toml").unwrap_or_else(|err| panic!("{err}"))
}

/// Perceived locking of 10,000 tries of the slide. The door stays closed, so the rule is active
/// on every try and draws once each time; when it does not engage the slide moves, and the next
/// try pushes it back, which is a try like any other.
fn stochastic_tries(seed: u64) -> Vec<bool> {
    let layout = pair("probability = 0.3", "");
    let mut robot = SimRobot::new(&layout, rng_from_seed(seed));
    (0..10_000)
        .map(|_| act(&mut robot, 1).perceived_locked.unwrap())
        .collect()
}

#[test]
fn stochastic_rule_engages_with_its_probability() {
    let tries = stochastic_tries(7);
    let engaged = tries.iter().filter(|&&locked| locked).count() as f64;
    // Binomial(10 000, 0.3): mean 3000, σ = √(10 000 · 0.3 · 0.7) ≈ 45.8.
    let sigma = (10_000.0f64 * 0.3 * 0.7).sqrt();
    assert!(
        (engaged - 3000.0).abs() < 3.0 * sigma,
        "engaged {engaged} times"
    );
}

#[test]
fn same_seed_same_sequence() {
    assert_eq!(stochastic_tries(7), stochastic_tries(7));
    assert_ne!(stochastic_tries(7), stochastic_tries(8));
}

#[test]
fn partial_block_stops_the_joint_and_reads_locked() {
    let layout = pair("block_at = 10", "");
    let mut robot = SimRobot::new(&layout, rng_from_seed(0));
    let obs = act(&mut robot, 1);
    assert_eq!(obs.perceived_locked, Some(true));
    assert!(obs.moved);
    assert_eq!(obs.distance, 10.0);
    assert_eq!(obs.positions_after[1], 10.0);
    // 10 of [0, 40] is nearer the closed limit: still closed.
    assert_eq!(obs.config_after, Config::CLOSED);
    // Pushed again it stays at the block (the goal is still the open limit).
    let again = act(&mut robot, 1);
    assert_eq!((again.perceived_locked, again.moved), (Some(true), false));
    // Once the door is open the rule is inactive and the slide goes all the way.
    act(&mut robot, 0);
    let free = act(&mut robot, 1);
    assert_eq!((free.perceived_locked, free.distance), (Some(false), 30.0));
    assert_eq!(free.config_after, Config::from_word(0b11));
}

#[test]
fn partial_block_past_half_way_opens_the_configuration() {
    let layout = pair("block_at = 30", "");
    let mut robot = SimRobot::new(&layout, rng_from_seed(0));
    let obs = act(&mut robot, 1);
    assert_eq!(obs.perceived_locked, Some(true));
    assert_eq!(
        obs.config_after,
        Config::from_word(0b10),
        "30 of [0, 40] counts as open"
    );
    // Nearer open now, the next push goes towards closed: the block is not on that way, and an
    // engaged rule whose block is not on the way holds the joint where it is.
    let back = act(&mut robot, 1);
    assert_eq!((back.perceived_locked, back.moved), (Some(true), false));
}

#[test]
fn tracking_detection_misses_a_block_close_to_the_goal() {
    // Stopped at 38 of 40: 5% of the range short of the goal.
    let layout = pair("block_at = 38", "");
    let tracking =
        SimRobot::new(&layout, rng_from_seed(0)).with_detection(DetectionMode::tracking());
    let mut tracking = tracking;
    assert_eq!(act(&mut tracking, 1).perceived_locked, Some(false));
    // Force detection feels the block at once.
    let mut force = SimRobot::new(&layout, rng_from_seed(0));
    assert_eq!(act(&mut force, 1).perceived_locked, Some(true));
    // A full block is a 100% tracking error.
    let mut full = SimRobot::new(&pair("", ""), rng_from_seed(0))
        .with_detection(DetectionMode::Tracking { threshold: 0.1 });
    assert_eq!(act(&mut full, 1).perceived_locked, Some(true));
}

#[test]
fn perception_noise_flips_readings() {
    let always_wrong = "[noise]\nfalse_locked = 1\nfalse_free = 1";
    for mode in [DetectionMode::default(), DetectionMode::tracking()] {
        let mut robot =
            SimRobot::new(&pair("", always_wrong), rng_from_seed(0)).with_detection(mode);
        let blocked = act(&mut robot, 1);
        assert_eq!(
            (blocked.perceived_locked, blocked.moved),
            (Some(false), false),
            "{mode}"
        );
        let free = act(&mut robot, 0);
        assert_eq!(
            (free.perceived_locked, free.moved),
            (Some(true), true),
            "{mode}"
        );
    }
    // At 20% false-free, about a fifth of blocked tries read free.
    let mut robot = SimRobot::new(&pair("", "[noise]\nfalse_free = 0.2"), rng_from_seed(3));
    let free = (0..10_000)
        .filter(|_| act(&mut robot, 1).perceived_locked == Some(false))
        .count();
    assert!((free as f64 - 2000.0).abs() < 3.0 * 40.0, "{free}");
}

#[test]
fn failed_phases_give_no_observation() {
    for (phase, key, moves) in [
        (Phase::Approach, "approach", false),
        (Phase::Grasp, "grasp", false),
        (Phase::Actuate, "actuate", false),
        (Phase::Release, "release", true),
        (Phase::Retract, "retract", true),
    ] {
        let layout = pair("", &format!("[noise.failure]\n{key} = 1"));
        let mut robot = SimRobot::new(&layout, rng_from_seed(0));
        let obs = act(&mut robot, 0);
        assert_eq!(obs.failed_phase, Some(phase));
        assert_eq!(obs.perceived_locked, None);
        assert_eq!(obs.moved, moves, "{phase}");
        assert_eq!(obs.config_after == Config::from_word(0b01), moves);
    }
}

#[test]
fn noisy_trajectories_repeat_with_the_seed() {
    let noisy = "[noise]\nfalse_locked = 0.1\nfalse_free = 0.1\n[noise.failure]\ngrasp = 0.1";
    let layout = pair("probability = 0.5", noisy);
    let run = |seed| {
        let mut robot = SimRobot::new(&layout, rng_from_seed(seed));
        (0..200).map(|k| act(&mut robot, k % 2)).collect::<Vec<_>>()
    };
    assert_eq!(run(11), run(11));
    assert_ne!(run(11), run(12));
}

// ---------------------------------------------------------------------------------------------
// Agreement with the ground truth, on every shipped layout.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// For deterministic, noise-free layouts without partial blocks, the simulator perceives
    /// exactly what `Truth` says at the configuration before each action, and flips the joint's
    /// bit exactly when it is free.
    #[test]
    fn simulator_agrees_with_truth(file in 0usize..23, actions in prop::collection::vec(0usize..6, 0..40)) {
        let files = shipped_names();
        let layout = load(&files[file]);
        let truth = layout.truth();
        let n = layout.n_joints();
        let mut robot = SimRobot::new(&layout, rng_from_seed(0));
        prop_assert_eq!(&robot.config(), truth.initial());
        for joint in actions.into_iter().map(|a| a % n) {
            let obs = act(&mut robot, joint);
            let locked = truth.is_locked(joint, &obs.config_before);
            prop_assert_eq!(obs.perceived_locked, Some(locked));
            let expected = if locked { obs.config_before.clone() } else { obs.config_before.flipped(joint) };
            prop_assert_eq!(obs.config_after, expected);
        }
    }
}

fn shipped_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(lockbox_file(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".toml"))
        .collect();
    names.sort();
    // The reference set's 19, robot-study and the three two-locker boxes.
    assert_eq!(names.len(), 23);
    names
}

// ---------------------------------------------------------------------------------------------
// `lockbox sim`.

fn run_sim(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .arg("sim")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn sim_command_prints_each_step() {
    let robot = lockbox_file("robot.toml");
    let robot = robot.to_str().unwrap();
    let (code, stdout, _) = run_sim(&[robot, "--actions", "door5,0,slide2,0", "--seed", "3"]);
    assert_eq!(code, Some(0));
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 5, "{stdout}");
    assert!(lines[0].contains("start 00000"), "{stdout}");
    assert!(
        lines[1].contains("door5 (4): perceived locked, did not move; config 00000"),
        "{stdout}"
    );
    assert!(
        lines[2].contains("door1 (0): perceived free, moved 0 -> 90; config 10000"),
        "{stdout}"
    );
    assert!(lines[3].contains("slide2 (1): perceived free"), "{stdout}");
    assert!(
        lines[4].contains("door1 (0): perceived locked, did not move; config 11000"),
        "{stdout}"
    );
}

#[test]
fn sim_command_rejects_unknown_joints() {
    let robot = lockbox_file("robot.toml");
    let robot = robot.to_str().unwrap();
    let (code, _, stderr) = run_sim(&[robot, "--actions", "0,slide9"]);
    assert_ne!(code, Some(0));
    assert!(stderr.contains("\"slide9\""), "{stderr}");
    assert!(
        stderr.contains("door1, slide2, wheel3, slide4, door5"),
        "{stderr}"
    );
    let (code, _, stderr) = run_sim(&[robot, "--actions", "5"]);
    assert_ne!(code, Some(0));
    assert!(stderr.contains("0 to 4"), "{stderr}");
}

// ---------------------------------------------------------------------------------------------
// No input panics the loader or the simulator.

/// A number as TOML writes it, including the non-finite ones.
fn toml_number(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{x:?}")
    }
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0f64..100.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(45.0),
        1 => Just(90.0),
        1 => Just(1e300),
    ]
}

fn probability() -> impl Strategy<Value = f64> {
    prop_oneof![
        20 => 0.0f64..=1.0,
        1 => -0.5f64..1.5,
        1 => Just(f64::NAN),
        5 => Just(0.0),
        5 => Just(1.0),
    ]
}

fn joint_name() -> impl Strategy<Value = String> {
    prop_oneof![
        40 => (0usize..4).prop_map(|i| format!("j{i}")),
        1 => Just("7".to_string()),
        1 => Just(String::new()),
        1 => Just("a b".to_string()),
    ]
}

/// Mostly ranges shared by many generated joints (so that generated intervals often fit and
/// many layouts load), sometimes anything.
fn range_list() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        10 => Just(vec![0.0, 90.0]),
        10 => Just(vec![0.0, 40.0]),
        5 => (-10.0f64..100.0, 0.5f64..100.0).prop_map(|(a, d)| vec![a, a + d]),
        1 => prop::collection::vec(number(), 0..4),
    ]
}

/// Mostly intervals within `[0, 40]`, sometimes anything.
fn interval_list() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        20 => (0.0f64..=40.0, 0.0f64..=40.0).prop_map(|(a, b)| vec![a.min(b), a.max(b)]),
        1 => prop::collection::vec(number(), 0..4),
    ]
}

fn location_list() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        20 => (-10.0f64..10.0, -10.0f64..10.0).prop_map(|(x, y)| vec![x, y]),
        1 => prop::collection::vec(number(), 0..4),
    ]
}

fn list(xs: &[f64]) -> String {
    xs.iter()
        .map(|&x| toml_number(x))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A `[[joint]]` table; `None` for the name means the regular name `j<index>`.
fn joint_toml() -> impl Strategy<Value = (Option<String>, String)> {
    (
        prop::option::weighted(0.03, joint_name()),
        prop_oneof![50 => Just("revolute"), 50 => Just("prismatic"), 1 => Just("hinge")],
        location_list(),
        range_list(),
        prop_oneof![
            60 => Just(None),
            15 => Just(Some("lo")),
            15 => Just(Some("hi")),
            1 => Just(Some("mid"))
        ],
        prop_oneof![
            20 => Just(None),
            5 => Just(Some("\"closed\"".to_string())),
            5 => Just(Some("\"open\"".to_string())),
            3 => (0.0f64..=40.0).prop_map(|q| Some(toml_number(q))),
            1 => number().prop_map(|q| Some(toml_number(q))),
            1 => Just(Some("\"ajar\"".to_string())),
            60 => Just(None),
        ],
    )
        .prop_map(|(name, kind, location, range, open, initial)| {
            let mut s = format!(
                "kind = \"{kind}\"\nlocation = [{}]\nrange = [{}]\n",
                list(&location),
                list(&range)
            );
            if let Some(open) = open {
                s += &format!("open = \"{open}\"\n");
            }
            if let Some(initial) = initial {
                s += &format!("initial = {initial}\n");
            }
            (name, s)
        })
}

/// A `[[rule]]` table with `{locker}` and `{target}` left for the layout to fill in.
fn rule_toml() -> impl Strategy<Value = String> {
    (
        interval_list(),
        prop::option::of(probability()),
        prop::option::weighted(0.3, prop_oneof![5 => 0.5f64..39.5, 1 => number()]),
    )
        .prop_map(|(interval, p, block)| {
            let mut s = format!(
                "[[rule]]\nlocker = \"{{locker}}\"\ntarget = \"{{target}}\"\ninterval = [{}]\n",
                list(&interval)
            );
            if let Some(p) = p {
                s += &format!("probability = {}\n", toml_number(p));
            }
            if let Some(block) = block {
                s += &format!("block_at = {}\n", toml_number(block));
            }
            s
        })
}

/// A rule's joint: mostly one of the layout's `n` joints, sometimes any name.
fn rule_joint(n: usize, pick: usize, other: &Option<String>) -> String {
    match other {
        Some(name) => name.clone(),
        None => format!("j{}", pick % n.max(1)),
    }
}

/// A layout built from random parts, valid or not.
fn layout_toml() -> impl Strategy<Value = String> {
    let rate = || prop::option::weighted(0.2, probability());
    (
        prop::option::weighted(0.3, prop::collection::vec(joint_name(), 0..3)),
        prop::collection::vec(joint_toml(), 1..7),
        prop::collection::vec(
            (
                rule_toml(),
                (any::<usize>(), prop::option::weighted(0.03, joint_name())),
                (any::<usize>(), prop::option::weighted(0.03, joint_name())),
            ),
            0..7,
        ),
        prop::collection::vec(rate(), 7),
    )
        .prop_map(|(goals, joints, rules, noise)| {
            let mut s = String::from("name = \"random-1\"\n");
            if let Some(goals) = goals {
                let goals: Vec<String> = goals.iter().map(|g| format!("\"{g}\"")).collect();
                // Usually valid only for small layouts: j0 … j3.
                s += &format!("goals = [{}]\n", goals.join(", "));
            }
            let keys = [
                "false_locked",
                "false_free",
                "approach",
                "grasp",
                "actuate",
                "release",
                "retract",
            ];
            s += "[noise]\n";
            for (key, rate) in keys.iter().zip(&noise).take(2) {
                if let Some(rate) = rate {
                    s += &format!("{key} = {}\n", toml_number(*rate));
                }
            }
            s += "[noise.failure]\n";
            for (key, rate) in keys.iter().zip(&noise).skip(2) {
                if let Some(rate) = rate {
                    s += &format!("{key} = {}\n", toml_number(*rate));
                }
            }
            let n = joints.len();
            for (i, (name, body)) in joints.into_iter().enumerate() {
                let name = name.unwrap_or_else(|| format!("j{i}"));
                s += &format!("[[joint]]\nname = \"{name}\"\n{body}");
            }
            for (rule, (locker, other_locker), (target, other_target)) in rules {
                s += &rule
                    .replace("{locker}", &rule_joint(n, locker, &other_locker))
                    .replace("{target}", &rule_joint(n, target, &other_target));
            }
            s
        })
}

/// Drives a loaded layout with `actions` and checks the invariants of every observation.
fn exercise(
    layout: &Layout,
    actions: &[usize],
    seed: u64,
    tracking: bool,
) -> Result<(), TestCaseError> {
    let n = layout.n_joints();
    let mode = if tracking {
        DetectionMode::tracking()
    } else {
        DetectionMode::default()
    };
    let mut robot = SimRobot::new(layout, rng_from_seed(seed)).with_detection(mode);
    let mut tracker = Tracker::new(robot.describe());
    tracker.place(robot.positions());
    for &joint in actions {
        match robot.actuate(joint) {
            Err(RobotError::NoSuchJoint { .. }) => prop_assert!(joint >= n),
            Err(err) => prop_assert!(false, "unexpected error {err}"),
            Ok(perceived) => {
                prop_assert!(joint < n);
                let obs = tracker.observe(joint, &perceived);
                prop_assert!(obs.is_ok(), "the engine takes what the simulator perceives");
                let obs = obs.unwrap();
                prop_assert_eq!(obs.config_after, robot.config());
                prop_assert_eq!(obs.moved, obs.distance > 0.0);
                prop_assert_eq!(obs.perceived_locked.is_none(), obs.failed_phase.is_some());
                for (q, spec) in robot.positions().iter().zip(layout.joints()) {
                    prop_assert!(spec.info.limits.0 <= *q && *q <= spec.info.limits.1);
                }
                for k in (0..n).filter(|&k| k != joint) {
                    prop_assert_eq!(obs.positions_before[k], obs.positions_after[k]);
                }
            }
        }
    }
    Ok(())
}

/// Random edits (deletions, insertions, replacements) of a real layout's text.
fn mutated_robot_toml() -> impl Strategy<Value = String> {
    let text = std::fs::read_to_string(lockbox_file("robot.toml")).unwrap();
    let alphabet: Vec<char> = "[]=\"#.,-0123456789 \nabceilnoprstuvxyz{}"
        .chars()
        .collect();
    prop::collection::vec(
        (
            any::<prop::sample::Index>(),
            0usize..3,
            prop::sample::select(alphabet),
        ),
        1..8,
    )
    .prop_map(move |edits| {
        let mut chars: Vec<char> = text.chars().collect();
        for (at, kind, c) in edits {
            let i = at.index(chars.len().max(1)).min(chars.len());
            match kind {
                0 if i < chars.len() => {
                    chars.remove(i);
                }
                1 => chars.insert(i, c),
                _ if i < chars.len() => chars[i] = c,
                _ => chars.push(c),
            }
        }
        chars.into_iter().collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_text_never_panics_the_loader(text in "[\\[\\]=\"#a-z0-9._ \n{},-]{0,300}") {
        let _ = Layout::parse(&text, "random.toml");
    }

    #[test]
    fn edited_layouts_never_panic(text in mutated_robot_toml(), actions in prop::collection::vec(0usize..7, 0..30), seed: u64) {
        match Layout::parse(&text, "edited.toml") {
            Ok(layout) => exercise(&layout, &actions, seed, seed % 2 == 0)?,
            Err(err) => {
                let shown = err.to_string();
                prop_assert!(shown.starts_with("edited.toml:"), "{}", shown);
                prop_assert!(!shown.contains('\n'));
            }
        }
    }

    #[test]
    fn random_layouts_never_panic(text in layout_toml(), actions in prop::collection::vec(0usize..8, 0..30), seed: u64) {
        match Layout::parse(&text, "random.toml") {
            Ok(layout) => {
                // A valid layout is valid through and through.
                let truth = layout.truth();
                prop_assert_eq!(truth.n_joints(), layout.n_joints());
                prop_assert!(layout.goals().iter().all(|&g| g < layout.n_joints()));
                exercise(&layout, &actions, seed, seed % 2 == 1)?;
            }
            Err(err) => prop_assert!(err.line().is_some()),
        }
    }
}

#[test]
fn lockbox_sim_refuses_thresholds_outside_zero_one() {
    for threshold in ["--threshold=-1", "--threshold=5", "--threshold=nan"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_lockbox"))
            .arg("sim")
            .arg(lockbox_file("serial-4.toml"))
            .args(["--actions", "0", threshold])
            .output()
            .unwrap();
        assert!(!out.status.success(), "{threshold} accepted");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("strictly between 0 and 1"),
            "{threshold}: {stderr}"
        );
    }
}
