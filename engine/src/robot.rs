//! The robot seam: what a trial drives, the same for the simulated robot and a real one
//! (docs/model.md §1, The action). Gymnasium-style and as small: [`Robot::describe`] the joints,
//! [`Robot::reset`] to the start, [`Robot::actuate`] one joint, each answered with what the
//! robot perceives ([`Perception`]); the engine derives the rest in one place, [`Tracker`].
//! What only a simulator can know, whether a lock truly held, is a separate trait
//! ([`KnowsTruth`]) a caller opts into ([`TrialRobot::knowing`]). Nothing here depends on the
//! simulator, the layout file or the ground truth.

use std::fmt;

use crate::config::Config;
use crate::location::Location;

/// What a trial drives: describe the joints, reset to the start, actuate one joint at a time.
/// A robot reports only what it perceives — where its joints are, whether the joint seemed
/// locked, which phase failed — and the engine derives the rest ([`Tracker`]).
pub trait Robot {
    /// The joints the robot can actuate, by index.
    fn describe(&self) -> Vec<JointInfo>;

    /// Puts the box back at its starting positions and returns every joint's position as the
    /// robot perceives it. `seed` reseeds the robot's own randomness (a simulator's latches,
    /// noise and failures); `None` keeps its generator where it is. A robot without randomness
    /// ignores it.
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError>;

    /// Approach joint `joint`, grasp it, try to move it to its other limit, release, retract;
    /// returns what the robot perceived.
    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError>;

    /// Where every joint is now, as the robot perceives it, without moving any: what resuming
    /// an interrupted trial checks against its recording (the `state` request of the robot
    /// protocol). Only a trial that resumes asks; a robot that cannot tell refuses, and the
    /// default does.
    fn state(&mut self) -> Result<Vec<f64>, RobotError> {
        Err(RobotError::Unsupported(
            "this robot cannot say where its joints are without moving them, so a trial on it \
             cannot be resumed"
                .into(),
        ))
    }
}

/// What a robot perceives of one action: what [`Robot::actuate`] returns. Configurations and
/// motion are not the robot's to compute: [`Tracker::observe`] derives them.
#[derive(Clone, Debug, PartialEq)]
pub struct Perception {
    /// Every joint's position after the action.
    pub positions: Vec<f64>,
    /// Whether the joint seemed locked; `None` when a phase failed, so that the action gives no
    /// locking observation.
    pub locked: Option<bool>,
    /// The phase that failed, if any.
    pub failed_phase: Option<Phase>,
    /// How long the action took, in seconds, as the robot measured it; `None` for a robot that
    /// does not say (the simulator). Recordings keep it beside the engine's wall time.
    pub seconds: Option<f64>,
}

impl Perception {
    /// An action that went through every phase: the joints at `positions`, the joint
    /// perceived `locked` or free.
    pub fn completed(positions: Vec<f64>, locked: bool) -> Perception {
        Perception {
            positions,
            locked: Some(locked),
            failed_phase: None,
            seconds: None,
        }
    }

    /// An action whose `phase` failed: the joints at `positions`, no locking observation.
    pub fn failed(positions: Vec<f64>, phase: Phase) -> Perception {
        Perception {
            positions,
            locked: None,
            failed_phase: Some(phase),
            seconds: None,
        }
    }
}

/// Where a robot's joints are as the engine last heard — from the reset, the last action, or
/// the robot's answer to [`Robot::state`] when a trial resumes — and the one place where what
/// the robot perceived becomes an [`Observation`]: the configurations the positions show
/// ([`config_at`]), whether and how far the joint moved. Every reader of a robot (the trial,
/// recordings, driver scripts, `lockbox sim`) derives through it, so they cannot disagree.
#[derive(Clone, Debug)]
pub struct Tracker {
    joints: Vec<JointInfo>,
    /// Empty before the reset.
    positions: Vec<f64>,
}

impl Tracker {
    /// The tracker of a robot with `joints`, before its reset.
    pub fn new(joints: Vec<JointInfo>) -> Tracker {
        Tracker {
            joints,
            positions: Vec::new(),
        }
    }

    /// The joints tracked.
    pub(crate) fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// Where the joints are (empty before the reset).
    pub fn positions(&self) -> &[f64] {
        &self.positions
    }

    /// The start of a trial whose reset put the joints at `positions` (checked by
    /// [`positions_fault`]).
    pub fn start(&mut self, positions: Vec<f64>) -> Result<Start, RobotError> {
        if let Some(why) = positions_fault(&self.joints, &positions) {
            return Err(RobotError::Fault(format!("the reset reports {why}")));
        }
        self.positions = positions.clone();
        Ok(Start {
            config: config_at(&self.joints, &positions),
            positions,
        })
    }

    /// The robot said its joints are at `positions` (a resumed trial's [`Robot::state`]): the
    /// next action starts there.
    pub fn place(&mut self, positions: &[f64]) {
        self.positions = positions.to_vec();
    }

    /// What the action on `joint` did, from what the robot `perceived` and where the joints
    /// were; the joints are then where it left them. Refused, as the robot's fault, when the
    /// positions cannot be the joints' ([`positions_fault`], [`motion_fault`]) or no reset came
    /// first.
    pub fn observe(
        &mut self,
        joint: usize,
        perceived: &Perception,
    ) -> Result<Observation, RobotError> {
        let n_joints = self.joints.len();
        if joint >= n_joints {
            return Err(RobotError::NoSuchJoint { joint, n_joints });
        }
        if self.positions.is_empty() {
            return Err(RobotError::Fault(
                "an action before the reset; reset the robot first".into(),
            ));
        }
        let after = &perceived.positions;
        let fault = positions_fault(&self.joints, after)
            .map(|why| format!("the action on joint {joint} reports {why}"))
            .or_else(|| motion_fault(&self.joints, joint, &self.positions, after));
        if let Some(why) = fault {
            return Err(RobotError::Fault(why));
        }
        if perceived.locked.is_some() == perceived.failed_phase.is_some() {
            return Err(RobotError::Fault(format!(
                "the action on joint {joint} perceived {:?} with failed phase {:?}: a completed \
                 action says whether the joint was locked, a failed one only which phase failed",
                perceived.locked, perceived.failed_phase
            )));
        }
        let before = std::mem::replace(&mut self.positions, after.clone());
        let distance = (after[joint] - before[joint]).abs();
        Ok(Observation {
            joint,
            config_before: config_at(&self.joints, &before),
            config_after: config_at(&self.joints, after),
            positions_before: before,
            positions_after: after.clone(),
            perceived_locked: perceived.locked,
            moved: distance > 0.0,
            distance,
            failed_phase: perceived.failed_phase,
        })
    }
}

/// What a simulator knows beyond what it perceives, outside the [`Robot`] contract: whether a
/// lock truly held the joint of the last action. Only the `truly_locked` column of `steps.csv`
/// reads it, and only when the caller hands the trial the robot as [`TrialRobot::Knowing`].
pub trait KnowsTruth: Robot {
    /// Whether a lock truly held the joint of the last `actuate`, whatever the robot perceived;
    /// `None` before any action, for an action that failed before the joint was pushed, and for
    /// a wrapper whose robot does not know.
    fn last_truly_locked(&self) -> Option<bool>;
}

/// A robot handed to a trial (or a recorder), and whether the trial may ask it the truth of
/// its locks. Any `&mut` robot converts into [`TrialRobot::Perceiving`]; a simulator's truth
/// is asked for explicitly, with [`TrialRobot::knowing`].
pub enum TrialRobot<'r> {
    /// A robot that tells what it perceives and nothing more (a real one): `truly_locked`
    /// stays empty.
    Perceiving(&'r mut dyn Robot),
    /// A simulator, or a wrapper forwarding one: its truth fills `truly_locked`.
    Knowing(&'r mut dyn KnowsTruth),
}

impl<'r> TrialRobot<'r> {
    /// `robot`, whose truth the trial reads.
    pub fn knowing(robot: &'r mut dyn KnowsTruth) -> TrialRobot<'r> {
        TrialRobot::Knowing(robot)
    }

    /// The robot, to drive.
    pub(crate) fn robot(&mut self) -> &mut dyn Robot {
        match self {
            TrialRobot::Perceiving(robot) => &mut **robot,
            TrialRobot::Knowing(robot) => &mut **robot,
        }
    }

    /// Its joints ([`Robot::describe`]).
    pub(crate) fn describe(&self) -> Vec<JointInfo> {
        match self {
            TrialRobot::Perceiving(robot) => robot.describe(),
            TrialRobot::Knowing(robot) => robot.describe(),
        }
    }

    /// Whether a lock truly held the joint of the last action, when the robot knows and was
    /// handed over knowing.
    pub(crate) fn truly_locked(&self) -> Option<bool> {
        match self {
            TrialRobot::Perceiving(_) => None,
            TrialRobot::Knowing(robot) => robot.last_truly_locked(),
        }
    }
}

impl<'r, R: Robot + 'r> From<&'r mut R> for TrialRobot<'r> {
    fn from(robot: &'r mut R) -> TrialRobot<'r> {
        TrialRobot::Perceiving(robot)
    }
}

impl<'r> From<&'r mut (dyn Robot + 'r)> for TrialRobot<'r> {
    fn from(robot: &'r mut (dyn Robot + 'r)) -> TrialRobot<'r> {
        TrialRobot::Perceiving(robot)
    }
}

/// Where a reset leaves the box, as the robot perceives it.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    /// Each joint at the limit it is nearest to.
    pub config: Config,
    /// Every joint's position.
    pub positions: Vec<f64>,
}

/// The mechanical kind of a joint (degrees for revolute, millimetres for prismatic).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A door or wheel turning about an axis.
    Revolute,
    /// A slide moving along a line.
    Prismatic,
}

impl JointKind {
    /// The kind's name as layout files write it.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// One end of a joint's range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// The lower end, `lo`.
    Lo,
    /// The upper end, `hi`.
    Hi,
}

impl Limit {
    /// `"lo"` or `"hi"`, as layout files write it.
    pub fn name(self) -> &'static str {
        match self {
            Limit::Lo => "lo",
            Limit::Hi => "hi",
        }
    }
}

/// What is known of one joint before touching it: the public facts of the box.
#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    /// The joint's name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Where the joint sits (only distances are compared).
    pub location: Location,
    /// The range `(lo, hi)`, `lo < hi`.
    pub limits: (f64, f64),
    /// Which limit counts as open.
    pub open: Limit,
}

impl JointInfo {
    /// The position of the open limit.
    pub fn open_limit(&self) -> f64 {
        match self.open {
            Limit::Lo => self.limits.0,
            Limit::Hi => self.limits.1,
        }
    }

    /// The position of the closed limit.
    pub fn closed_limit(&self) -> f64 {
        match self.open {
            Limit::Lo => self.limits.1,
            Limit::Hi => self.limits.0,
        }
    }

    /// Whether position `q` is nearer the open limit than the closed one (the midpoint counts as
    /// closed: a joint is open only once it is past half way).
    pub fn is_open_at(&self, q: f64) -> bool {
        (q - self.open_limit()).abs() < (q - self.closed_limit()).abs()
    }

    /// The length of the range, `hi − lo`.
    pub fn span(&self) -> f64 {
        self.limits.1 - self.limits.0
    }
}

/// How far past a joint's limits a reported position may lie, and how far a joint that was not
/// actuated may drift in one action, as a fraction of the joint's span: sensor noise, not
/// motion. Every reader of robot facts (the protocol client, recordings, replay) applies it.
pub const POSITION_TOLERANCE: f64 = 0.01;

/// Why `positions` cannot be the joints' positions (one finite number per joint, each within
/// its range give or take [`POSITION_TOLERANCE`] of the span), or `None` if they can.
pub fn positions_fault(joints: &[JointInfo], positions: &[f64]) -> Option<String> {
    if positions.len() != joints.len() {
        return Some(format!(
            "{} positions, but the robot has {} joints",
            positions.len(),
            joints.len()
        ));
    }
    joints
        .iter()
        .zip(positions)
        .enumerate()
        .find_map(|(j, (info, &q))| {
            let (lo, hi) = info.limits;
            let slack = POSITION_TOLERANCE * info.span();
            (!q.is_finite() || q < lo - slack || q > hi + slack).then(|| {
                format!(
                "joint {j} ({}) at {q}, outside its range [{lo}, {hi}] (give or take {}% of it)",
                info.name,
                POSITION_TOLERANCE * 100.0
            )
            })
        })
}

/// Why an action on `joint` cannot have taken the joints from `before` to `after` (another
/// joint moved more than [`POSITION_TOLERANCE`] of its span), or `None` if it can.
pub(crate) fn motion_fault(
    joints: &[JointInfo],
    joint: usize,
    before: &[f64],
    after: &[f64],
) -> Option<String> {
    joints.iter().enumerate().find_map(|(k, info)| {
        (k != joint && (after[k] - before[k]).abs() > POSITION_TOLERANCE * info.span()).then(|| {
            format!(
                "actuating joint {joint} moved joint {k} ({}) from {} to {}; an action moves only its own joint",
                info.name, before[k], after[k]
            )
        })
    })
}

/// The configuration the joints' positions show (each open past half way).
pub fn config_at(joints: &[JointInfo], positions: &[f64]) -> Config {
    Config::from_open(joints.iter().zip(positions).map(|(j, &q)| j.is_open_at(q)))
}

/// The public description of a box: what strategies and priors may know before acting. Its
/// joints (as a robot describes them) and the goal joints of the task; never the lock rules.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxDescription {
    /// The joints, by index.
    pub joints: Vec<JointInfo>,
    /// The joints whose opening solves the task.
    pub goals: Vec<usize>,
}

impl BoxDescription {
    /// Number of joints, `N`.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// `‖p_i − p_k‖`, the distance between joints `i` and `k`.
    pub fn distance(&self, i: usize, k: usize) -> f64 {
        self.joints[i].location.distance(&self.joints[k].location)
    }

    /// The joint names, by index.
    pub fn names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The joint locations, by index.
    pub fn locations(&self) -> Vec<Location> {
        self.joints.iter().map(|j| j.location).collect()
    }
}

/// The phases of one action, in the order the robot performs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Moving to the joint.
    Approach,
    /// Closing the gripper on the handle.
    Grasp,
    /// Pushing or pulling the joint towards its other limit.
    Actuate,
    /// Letting go of the handle.
    Release,
    /// Moving back home.
    Retract,
}

impl Phase {
    /// All phases, in order.
    pub const ALL: [Phase; 5] = [
        Phase::Approach,
        Phase::Grasp,
        Phase::Actuate,
        Phase::Release,
        Phase::Retract,
    ];

    /// The phase's name in lower case, as in layout files.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Approach => "approach",
            Phase::Grasp => "grasp",
            Phase::Actuate => "actuate",
            Phase::Release => "release",
            Phase::Retract => "retract",
        }
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What one action did, as the engine derives it from the robot's [`Perception`] and where
/// the joints were before ([`Tracker::observe`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// The joint acted on.
    pub joint: usize,
    /// The configuration before the action.
    pub config_before: Config,
    /// The configuration after the action.
    pub config_after: Config,
    /// Every joint's position before the action.
    pub positions_before: Vec<f64>,
    /// Every joint's position after the action.
    pub positions_after: Vec<f64>,
    /// Whether the robot perceived the joint as locked; `None` when a phase failed, so that the
    /// action gives no locking observation.
    pub perceived_locked: Option<bool>,
    /// Whether the joint's position changed.
    pub moved: bool,
    /// How far the joint moved, in its own units (degrees or millimetres).
    pub distance: f64,
    /// The phase that failed, if any.
    pub failed_phase: Option<Phase>,
}

/// Why a robot could not carry out an action.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// The joint index does not name a joint.
    #[error("joint {joint} does not exist: the robot has {n_joints} joints (0 to {last})", last = .n_joints.saturating_sub(1))]
    NoSuchJoint {
        /// The index asked for.
        joint: usize,
        /// How many joints there are.
        n_joints: usize,
    },
    /// The robot failed in a way that is not an observation (e.g. a real robot's fault).
    #[error("the robot failed: {0}")]
    Fault(String),
    /// The robot cannot do what was asked of it (an older robot asked to resume a trial).
    #[error("{0}")]
    Unsupported(String),
    /// The run was asked to stop (Ctrl-C) between two actions; nothing failed.
    #[error("stopped on request after {actions} actions")]
    Stopped {
        /// The actions done before the stop.
        actions: usize,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A door (0–90°, open at 90) and a slide (0–40 mm, open at 0).
    fn joints() -> Vec<JointInfo> {
        let joint = |name: &str, kind, limits, open| JointInfo {
            name: name.into(),
            kind,
            location: Location::planar(0.0, 0.0),
            limits,
            open,
        };
        vec![
            joint("door", JointKind::Revolute, (0.0, 90.0), Limit::Hi),
            joint("slide", JointKind::Prismatic, (0.0, 40.0), Limit::Lo),
        ]
    }

    #[test]
    fn the_tracker_derives_each_observation_from_what_the_robot_perceived() {
        let mut tracker = Tracker::new(joints());
        // Door shut at 0°, slide pushed in at 40 mm (closed): configuration 00.
        let start = tracker.start(vec![0.0, 40.0]).unwrap();
        assert_eq!(start.config, Config::from_open([false, false]));
        // The door swings to 90°: open, moved 90 (|90 − 0|), the slide untouched.
        let obs = tracker
            .observe(0, &Perception::completed(vec![90.0, 40.0], false))
            .unwrap();
        assert_eq!(obs.config_before, Config::from_open([false, false]));
        assert_eq!(obs.config_after, Config::from_open([true, false]));
        assert_eq!((obs.moved, obs.distance), (true, 90.0));
        assert_eq!(obs.positions_before, vec![0.0, 40.0]);
        // The slide is blocked part way at 25 mm: perceived locked, yet it moved 15 and is
        // still nearer its closed limit (|25 − 40| < |25 − 0|).
        let obs = tracker
            .observe(1, &Perception::completed(vec![90.0, 25.0], true))
            .unwrap();
        assert_eq!((obs.moved, obs.distance), (true, 15.0));
        assert_eq!(obs.config_after, Config::from_open([true, false]));
        assert_eq!(obs.positions_before, vec![90.0, 40.0]);
        // A grasp fails: nothing perceived, nothing moved.
        let obs = tracker
            .observe(1, &Perception::failed(vec![90.0, 25.0], Phase::Grasp))
            .unwrap();
        assert_eq!(
            (obs.perceived_locked, obs.failed_phase),
            (None, Some(Phase::Grasp))
        );
        assert_eq!((obs.moved, obs.distance), (false, 0.0));
        // A resumed trial's robot says the slide sits at 24 mm: the next action starts there.
        tracker.place(&[90.0, 24.0]);
        let obs = tracker
            .observe(1, &Perception::completed(vec![90.0, 0.0], false))
            .unwrap();
        assert_eq!((obs.distance, obs.positions_before[1]), (24.0, 24.0));
        assert_eq!(obs.config_after, Config::from_open([true, true]));
    }

    #[test]
    fn the_tracker_refuses_what_no_robot_can_perceive_naming_it() {
        let mut tracker = Tracker::new(joints());
        let early = tracker.observe(0, &Perception::completed(vec![0.0, 40.0], false));
        assert!(early.unwrap_err().to_string().contains("before the reset"));
        let far = tracker.start(vec![1000.0, 40.0]).unwrap_err().to_string();
        assert!(
            far.contains("the reset reports joint 0 (door) at 1000"),
            "{far}"
        );
        tracker.start(vec![0.0, 40.0]).unwrap();
        let cases: [(usize, Perception, &str); 5] = [
            (
                2,
                Perception::completed(vec![0.0, 40.0], true),
                "joint 2 does not exist",
            ),
            (
                0,
                Perception::completed(vec![90.0], false),
                "reports 1 positions, but the robot has 2 joints",
            ),
            (
                0,
                Perception::completed(vec![90.0, 0.0], false),
                "moved joint 1 (slide)",
            ),
            (
                0,
                Perception {
                    failed_phase: Some(Phase::Retract),
                    ..Perception::completed(vec![90.0, 40.0], false)
                },
                "a completed action says whether",
            ),
            (
                0,
                Perception {
                    locked: None,
                    ..Perception::completed(vec![90.0, 40.0], false)
                },
                "a failed one only which phase failed",
            ),
        ];
        for (joint, perceived, expected) in cases {
            let err = tracker.observe(joint, &perceived).unwrap_err().to_string();
            assert!(err.contains(expected), "{expected:?} in {err}");
        }
        // Nothing refused moved the tracker: the door still opens from 0.
        let obs = tracker
            .observe(0, &Perception::completed(vec![90.0, 40.0], false))
            .unwrap();
        assert_eq!(obs.positions_before, vec![0.0, 40.0]);
    }
}
