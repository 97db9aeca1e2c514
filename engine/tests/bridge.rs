//! The bridge in one process: a `SimRobot` served on a thread and driven through `RemoteRobot`
//! perceives exactly what the same robot perceives in process, action for action — positions,
//! configurations, misreadings and failures all — on the robot lockbox made noisy.

use std::net::TcpListener;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use lockbox::bridge::server::{serve_listener, Limits};
use lockbox::bridge::{Address, RemoteRobot};
use lockbox::layout::Layout;
use lockbox::recording::{Recorder, Recording, TrialInfo};
use lockbox::rng::rng_from_seed;
use lockbox::robot::{Perception, Robot, RobotError};
use lockbox::sim::SimRobot;
use rand::Rng;

/// Misreadings and phase failures, so that the robot's generator matters: the seed crosses the
/// protocol with `reset`.
pub const NOISE: &str = "
[noise]
false_locked = 0.1
false_free = 0.1

[noise.failure]
grasp = 0.05
retract = 0.05
";

#[test]
fn a_served_simulator_is_the_simulator() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../lockboxes/robot.toml");
    let text = std::fs::read_to_string(path).unwrap() + NOISE;
    let layout = Layout::parse(&text, "robot.toml + noise").unwrap();
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let address = Address::parse(&format!("tcp://{}", listener.local_addr().unwrap())).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let (served, flag) = (layout.clone(), Arc::clone(&stop));
    let server = std::thread::spawn(move || {
        let robot_for =
            || -> Box<dyn Robot + Send> { Box::new(SimRobot::new(&served, rng_from_seed(0))) };
        serve_listener(
            &listener,
            "test",
            &robot_for,
            Limits::default(),
            &flag,
            &|_, _| {},
        )
        .unwrap();
    });

    let mut remote = RemoteRobot::connect(&address, Duration::from_secs(10)).unwrap();
    let mut local = SimRobot::new(&layout, rng_from_seed(0));
    assert_eq!(remote.describe(), local.describe());
    assert_eq!(remote.name(), "test");
    let mut choices = rng_from_seed(99);
    let mut failures = 0;
    for seed in [1, 2, 3] {
        assert_eq!(remote.reset(Some(seed)), local.reset(Some(seed)));
        for _ in 0..200 {
            let joint = choices.gen_range(0..layout.n_joints());
            let (far, near) = (
                remote.actuate(joint).unwrap(),
                local.actuate(joint).unwrap(),
            );
            failures += usize::from(near.failed_phase.is_some());
            // The protocol always carries the robot's duration; the served simulator says 0 s.
            assert_eq!(far.seconds, Some(0.0));
            let far = Perception {
                seconds: None,
                ..far
            };
            assert_eq!(far, near);
        }
    }
    assert!(
        failures > 0,
        "the layout's phase failures crossed the protocol too"
    );
    // The robot's own refusal comes back as a refusal, naming the joint.
    let refused = remote.actuate(99).unwrap_err();
    assert_eq!(
        refused,
        RobotError::NoSuchJoint {
            joint: 99,
            n_joints: 5
        }
    );
    remote.close().unwrap();
    stop.store(true, Ordering::SeqCst);
    server.join().unwrap();
}

/// Every check the recording reader applies holds for what a genuine simulator does —
/// misreadings, phase failures, stochastic latches and partial blocks included — so the
/// checks refuse only edited or broken recordings, never real ones.
#[test]
fn a_recorded_noisy_simulator_passes_every_check_of_the_reader() {
    let layout = Layout::parse(
        (r#"
name = "latched-3"
goals = ["lid"]
[[joint]]
name = "door"
kind = "revolute"
location = [0.0, 0.0]
range = [0, 90]
[[joint]]
name = "slide"
kind = "prismatic"
location = [1.0, 0.0]
range = [0, 40]
[[joint]]
name = "lid"
kind = "revolute"
location = [2.0, 0.0]
range = [0, 120]
initial = 30
[[rule]]
locker = "door"
target = "slide"
interval = [0, 45]
block_at = 12
[[rule]]
locker = "slide"
target = "lid"
interval = [0, 20]
probability = 0.7
"#
        .to_string()
            + NOISE)
            .as_str(),
        "latched-3.toml",
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("noisy.jsonl");
    let info = TrialInfo {
        lockbox: "latched-3".into(),
        family: "latched".into(),
        layout: None,
        prior: "uniform".into(),
        prior_params: serde_json::Map::new(),
        prior_label: "uniform".into(),
        strategy: "random".into(),
        role: lockbox_results::Role::Strategy,
        goals: vec![2],
        steps: 400,
        alpha: 0.1,
        parents: 1,
        sim_seed: 3,
        seed: 3,
        trial: 0,
        model: None,
        model_label: None,
        spec: None,
    };
    let mut sim = SimRobot::new(&layout, rng_from_seed(3));
    let mut choices = rng_from_seed(4);
    let mut live = Vec::new();
    {
        let mut recorder = Recorder::create(&path, &mut sim, "in-process", "sim", &info).unwrap();
        recorder.reset(Some(3)).unwrap();
        for _ in 0..400 {
            live.push(recorder.actuate(choices.gen_range(0..3)).unwrap());
        }
        recorder.finish(None).unwrap();
    }
    let recording = Recording::load(&path).unwrap();
    let recorded = &recording.actions;
    let misread = recorded
        .iter()
        .filter(|o| o.perceived_locked == Some(true) && o.moved)
        .count();
    let blocked_part_way = recorded
        .iter()
        .filter(|o| o.joint == 1 && o.moved && o.perceived_locked == Some(true))
        .count();
    let failed = recorded.iter().filter(|o| o.failed_phase.is_some()).count();
    assert!(
        misread > 0 && blocked_part_way > 0 && failed > 0,
        "the odd cases occur"
    );
    assert_eq!(recorded.len(), live.len());
    for (o, perceived) in recorded.iter().zip(&live) {
        assert_eq!(o.positions_after, perceived.positions);
        assert_eq!(o.perceived_locked, perceived.locked);
        assert_eq!(o.failed_phase, perceived.failed_phase);
    }
}
