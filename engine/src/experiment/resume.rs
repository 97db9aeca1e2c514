//! Resuming a trial on a robot that stopped part way (a fault, a dead battery, Ctrl-C): the
//! trial is rebuilt from its recording and goes on at the next action, as if it had never
//! stopped.
//!
//! Nothing is restored from saved state. The trial runs again from its stored specification
//! (same prior, policy, seeds) through the one trial loop, its robot a [`Resumed`]: the
//! recorded reset and actions are played back while the policy chooses them again — which
//! rebuilds the belief, the history and the policy's generator exactly, and checks that the
//! recording is this trial's — then the live robot takes over, never reset, once it has said
//! where its joints are ([`Robot::state`]) and that is where the recording left them. The
//! rows of a resumed trial are those of the trial run straight through; so is its recording,
//! bar the markers (`fault`, `end`, `resume`) of the interruption.

use crate::bridge::client::description_mismatch;
use crate::recording::{resume_fault, Recording, ReplayRobot};
use crate::robot::{JointInfo, KnowsTruth, Perception, Robot, RobotError, Tracker, TrialRobot};
use crate::truth::Truth;

use super::spec::{run_placed, TrialSpec, Watch};
use super::trial::{TrialError, TrialRecord};

/// Why a recording cannot be resumed on a robot, or `None` if it can: the trial must have
/// been reset and not be complete, and the robot must be the recorded one with its joints
/// where the recording left them. Asks the robot its [`Robot::state`] (which a recorder
/// appending to the recording writes as its `resume` marker) and returns the answer: where the
/// next action starts.
pub(crate) fn resume_check(
    recording: &Recording,
    robot: &mut dyn Robot,
) -> Result<Vec<f64>, TrialError> {
    let refuse = |why: String| Err(TrialError::Resume(why));
    let steps = recording.header.trial.steps;
    if recording.start.is_none() {
        return refuse(
            "the recording ends before the robot was reset: nothing to resume; start the trial \
             anew"
                .into(),
        );
    }
    if recording.is_complete() {
        return refuse(format!(
            "the recorded trial is complete ({steps} actions): nothing to resume"
        ));
    }
    if let Some(why) = description_mismatch(&robot.describe(), &recording.header.joints) {
        return refuse(format!(
            "the robot is not the recorded one: {why}; resume on the robot the trial ran on"
        ));
    }
    let positions = robot
        .state()
        .map_err(|e| TrialError::Resume(e.to_string()))?;
    if let Some(why) = resume_fault(
        &recording.header.joints,
        recording.last_positions(),
        &positions,
    ) {
        return refuse(format!(
            "{why}: put the box back as the recording left it after action {}, or start a new \
             trial",
            recording.actions.len()
        ));
    }
    Ok(positions)
}

/// Resumes the trial `recording` holds on `robot` (checked by [`resume_check`] first), with
/// its stored specification: the recorded steps are recomputed, then the trial goes on at the
/// next action. `watch` sees every step, the recorded ones first; `truth` measures. A live
/// robot handed over [`TrialRobot::knowing`] fills `truly_locked` from its actions on.
pub fn resume<'r>(
    recording: &Recording,
    robot: impl Into<TrialRobot<'r>>,
    truth: Option<&Truth>,
    watch: Watch,
) -> Result<TrialRecord, TrialError> {
    let mut robot = robot.into();
    let at = resume_check(recording, robot.robot())?;
    resume_checked(recording, robot, at, truth, watch)
}

/// [`resume`] on a robot [`resume_check`] has accepted, its joints at `at` (its answer; for a
/// caller that falls back to something else when it refuses).
pub(crate) fn resume_checked<'r>(
    recording: &Recording,
    robot: impl Into<TrialRobot<'r>>,
    at: Vec<f64>,
    truth: Option<&Truth>,
    watch: Watch,
) -> Result<TrialRecord, TrialError> {
    let spec = TrialSpec::of_recording(&recording.header.trial)?;
    let mut resumed = Resumed {
        recorded: ReplayRobot::new(recording),
        live: robot.into(),
        live_actions: 0,
    };
    // Each earlier resume, and this one, starts its next action where the robot said.
    let mut placed = recording.resumes.clone();
    placed.push((recording.actions.len(), at));
    let robot = TrialRobot::knowing(&mut resumed);
    run_placed(&spec, robot, truth, watch, &placed)
}

/// The robot of a resumed trial: the recording until its last action, the live robot after.
pub(crate) struct Resumed<'r> {
    recorded: ReplayRobot,
    live: TrialRobot<'r>,
    live_actions: usize,
}

impl Robot for Resumed<'_> {
    fn describe(&self) -> Vec<JointInfo> {
        self.live.describe()
    }

    /// The recorded start: the live robot is never reset (its joints are where the trial
    /// left them).
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        self.recorded.reset(None)
    }

    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        if self.recorded.remaining() > 0 {
            return self.recorded.actuate(joint).map_err(|e| {
                RobotError::Fault(format!(
                    "{e}: the trial does not choose what the recording did, so the recording is \
                     not of this trial as this engine computes it; it cannot be resumed"
                ))
            });
        }
        self.live_actions += 1;
        self.live.robot().actuate(joint)
    }

    fn state(&mut self) -> Result<Vec<f64>, RobotError> {
        self.live.robot().state()
    }
}

impl KnowsTruth for Resumed<'_> {
    fn last_truly_locked(&self) -> Option<bool> {
        if self.live_actions > 0 {
            self.live.truly_locked()
        } else {
            self.recorded.last_truly_locked()
        }
    }
}

/// Brings `robot`, a robot that reproduces the recording (a simulator of the recorded layout
/// with the recorded lock detection), to where the recording leaves the box: reset with the
/// trial's robot seed, then every recorded action, each checked to give what was recorded.
/// What a simulator standing in for a real box needs in order to be resumed after its process
/// ended (`lockbox serve-sim --restore`): a real box stays where the arm left it.
pub fn restore(robot: &mut dyn Robot, recording: &Recording) -> Result<(), String> {
    let seed = recording.header.trial.sim_seed;
    let mut tracker = Tracker::new(robot.describe());
    let start = robot
        .reset(Some(seed))
        .and_then(|positions| tracker.start(positions))
        .map_err(|e| e.to_string())?;
    if recording.start.as_ref().is_some_and(|s| *s != start) {
        return Err(format!(
            "the robot's reset (seed {seed}) is not the recorded one: serve the recorded layout"
        ));
    }
    for (i, recorded) in recording.actions.iter().enumerate() {
        let obs = robot
            .actuate(recorded.joint)
            .and_then(|perceived| tracker.observe(recorded.joint, &perceived))
            .map_err(|e| e.to_string())?;
        if obs != *recorded {
            return Err(format!(
                "action {i} (joint {}) does not give what the recording has (perceived {:?} at \
                 {:?}, recorded {:?} at {:?}): serve the recorded layout with the recorded lock \
                 detection",
                recorded.joint,
                obs.perceived_locked,
                obs.positions_after,
                recorded.perceived_locked,
                recorded.positions_after
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::experiment::spec::{run, LockboxSpec};
    use crate::experiment::TrialSeeds;
    use crate::layout::Layout;
    use crate::recording::Recorder;

    /// The robot lockbox made noisy (misreadings, phase failures), so that the simulator's
    /// generator is drawn at most actions and a resume that lost its place would show.
    fn noisy() -> Layout {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../lockboxes/robot.toml");
        let text = std::fs::read_to_string(path).unwrap()
            + "\n[noise]\nfalse_locked = 0.1\nfalse_free = 0.1\n\n[noise.failure]\ngrasp = 0.05\nretract = 0.05\n";
        Layout::parse(&text, "noisy-robot.toml").unwrap()
    }

    /// A robot that dies (a fault) at its action `k`, before touching the box.
    struct DiesAt<'r> {
        robot: &'r mut dyn KnowsTruth,
        k: usize,
        done: usize,
    }

    impl Robot for DiesAt<'_> {
        fn describe(&self) -> Vec<JointInfo> {
            self.robot.describe()
        }
        fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
            self.robot.reset(seed)
        }
        fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
            if self.done == self.k {
                return Err(RobotError::Fault("the arm's battery died".into()));
            }
            self.done += 1;
            self.robot.actuate(joint)
        }
    }

    impl KnowsTruth for DiesAt<'_> {
        fn last_truly_locked(&self) -> Option<bool> {
            self.robot.last_truly_locked()
        }
    }

    /// A recording's lines without what differs between two runs of one trial or marks an
    /// interruption: the engine's timings, and the `fault`, `end` and `resume` lines but the
    /// last `end`.
    fn comparable(path: &Path) -> Vec<serde_json::Value> {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines: Vec<serde_json::Value> = text
            .lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
                v.as_object_mut().unwrap().remove("wall_seconds");
                v
            })
            .collect();
        let last = lines.pop().unwrap();
        lines.retain(|v| !matches!(v["event"].as_str(), Some("fault" | "end" | "resume")));
        lines.push(last);
        lines
    }

    fn spec(layout: &Layout, policy: &str) -> TrialSpec {
        let mut spec = TrialSpec::new(LockboxSpec::of_layout(layout, None), policy);
        spec.steps = 24;
        spec.seeds = TrialSeeds {
            sim: 5,
            strategy: 9,
        };
        spec
    }

    /// The fault-injection check: a trial whose robot dies at action k, resumed from its
    /// recording on the same box, gives the rows, decisions and recording of the trial run
    /// straight through — for every k of the trial, under a policy that draws from its
    /// generator (random) and one that scores (maxce).
    #[test]
    fn a_trial_stopped_at_any_action_and_resumed_is_the_trial_run_straight_through() {
        let layout = noisy();
        let truth = layout.truth();
        let dir = tempfile::tempdir().unwrap();
        for policy in ["random", "maxce"] {
            let spec = spec(&layout, policy);
            let info = spec.recording_info();
            let straight_path = dir.path().join(format!("{policy}-straight.jsonl"));
            let mut sim = spec.sim_robot(&layout).unwrap();
            let knowing = TrialRobot::knowing(&mut sim);
            let mut recorder =
                Recorder::create(&straight_path, knowing, "in-process", "sim", &info).unwrap();
            let watch = Watch {
                trace: true,
                ..Watch::default()
            };
            let knowing = TrialRobot::knowing(&mut recorder);
            let straight = run(&spec, knowing, Some(&truth), watch).unwrap();
            recorder.finish(None).unwrap();
            assert!(
                straight.rows.iter().any(|r| r.observed.is_none()),
                "a phase failed"
            );
            let truly = |r: &super::super::StepRow| r.action.as_ref().and_then(|a| a.truly_locked);
            assert!(
                straight.rows.iter().any(|r| truly(r) == Some(true)),
                "the simulator's truth reaches the rows"
            );

            // Every action of the trial, the first and the last included.
            for k in 0..spec.steps {
                let path = dir.path().join(format!("{policy}-{k}.jsonl"));
                let mut sim = spec.sim_robot(&layout).unwrap();
                {
                    let mut dying = DiesAt {
                        robot: &mut sim,
                        k,
                        done: 0,
                    };
                    let knowing = TrialRobot::knowing(&mut dying);
                    let mut recorder =
                        Recorder::create(&path, knowing, "in-process", "sim", &info).unwrap();
                    let knowing = TrialRobot::knowing(&mut recorder);
                    let err = run(&spec, knowing, Some(&truth), Watch::default());
                    assert!(matches!(err, Err(TrialError::Robot { step, .. }) if step == k));
                    recorder.finish(Some("the arm's battery died")).unwrap();
                }
                let recording = Recording::load(&path).unwrap();
                assert_eq!(recording.actions.len(), k);
                // The box stayed where the arm left it: the same simulator resumes.
                let knowing = TrialRobot::knowing(&mut sim);
                let mut recorder = Recorder::append(&path, knowing, &recording).unwrap();
                let mut shown = Vec::new();
                let mut see = |s: super::super::Shown| shown.push(s.row.clone());
                let watch = Watch {
                    trace: true,
                    step: Some(&mut see),
                    ..Watch::default()
                };
                let knowing = TrialRobot::knowing(&mut recorder);
                let resumed = resume(&recording, knowing, Some(&truth), watch).unwrap();
                recorder.finish(None).unwrap();
                assert_eq!(resumed, straight, "{policy}, died at action {k}");
                assert_eq!(shown, straight.rows, "every step was shown, in order");
                assert_eq!(comparable(&path), comparable(&straight_path), "k = {k}");
                let whole = Recording::load(&path).unwrap();
                assert_eq!(whole.resumes.len(), 1);
                assert!(
                    whole.is_complete(),
                    "the resumed recording is a whole trial"
                );
            }
        }
    }

    /// A resume is refused, and the recording left as it was, when the robot's joints are not
    /// where the recording left them, when the robot cannot say, or when the trial is whole.
    #[test]
    fn a_resume_is_refused_clearly_and_leaves_the_recording_alone() {
        let layout = noisy();
        let dir = tempfile::tempdir().unwrap();
        let spec = spec(&layout, "maxce");
        let path = dir.path().join("stopped.jsonl");
        let mut sim = spec.sim_robot(&layout).unwrap();
        {
            let mut dying = DiesAt {
                robot: &mut sim,
                k: 4,
                done: 0,
            };
            let mut recorder = Recorder::create(
                &path,
                &mut dying,
                "in-process",
                "sim",
                &spec.recording_info(),
            )
            .unwrap();
            assert!(run(&spec, &mut recorder, None, Watch::default()).is_err());
        }
        let before = std::fs::read(&path).unwrap();
        let recording = Recording::load(&path).unwrap();
        // The box was reset meanwhile: its joints are where a new trial starts.
        let mut moved = spec.sim_robot(&layout).unwrap();
        moved.reset(None).unwrap();
        let opened = recording
            .actions
            .iter()
            .any(|a| a.config_after != a.config_before);
        assert!(opened, "the first actions moved a joint");
        let mut recorder = Recorder::append(&path, &mut moved, &recording).unwrap();
        let err = resume(&recording, &mut recorder, None, Watch::default()).unwrap_err();
        recorder.finish(Some("refused")).unwrap();
        let text = err.to_string();
        assert!(
            text.starts_with("cannot resume: the robot's joints show configuration"),
            "{text}"
        );
        assert!(text.contains("put the box back as the recording left it after action 4"));
        assert_eq!(std::fs::read(&path).unwrap(), before, "nothing appended");

        /// A robot with no `state`: the default of the trait.
        struct Mute<'r>(&'r mut dyn Robot);
        impl Robot for Mute<'_> {
            fn describe(&self) -> Vec<JointInfo> {
                self.0.describe()
            }
            fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
                self.0.reset(seed)
            }
            fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
                self.0.actuate(joint)
            }
        }
        let err = resume(&recording, &mut Mute(&mut sim), None, Watch::default()).unwrap_err();
        assert!(err.to_string().contains("cannot be resumed"), "{err}");
        assert_eq!(std::fs::read(&path).unwrap(), before);
    }
}
