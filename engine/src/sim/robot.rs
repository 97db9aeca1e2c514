//! The robot action API: one atomic action, `actuate(joint)`, the same for a simulated robot and
//! a real one (SPEC §1, The action). Nothing here knows of the simulator.

use std::fmt;

use crate::config::Config;
use crate::layout::{JointKind, Limit};

/// What a robot does: describe its joints and actuate one of them.
pub trait Robot {
    /// The joints the robot can actuate, by index.
    fn describe(&self) -> Vec<JointInfo>;

    /// Approach joint `joint`, grasp it, try to move it to its other limit, release, retract.
    fn actuate(&mut self, joint: usize) -> Result<Observation, RobotError>;
}

/// What a robot knows of one joint before touching it.
#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    /// The joint's name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Position on the box's face.
    pub location: [f64; 2],
    /// The range `(lo, hi)`.
    pub limits: (f64, f64),
    /// Which limit counts as open.
    pub open: Limit,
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

/// The outcome of one `actuate`.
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
}
