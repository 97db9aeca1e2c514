//! The validated parts of a layout: joints, lock rules and noise settings.

use crate::robot::JointInfo;

/// One joint of a lockbox: its public facts and where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name (unique: letters, digits, `_`, `-`, `.`; not only digits), kind, location, range
    /// and open limit.
    pub info: JointInfo,
    /// Where the joint starts, within its range.
    pub initial: f64,
}

/// A lock rule: `locker` locks `target` while the locker's position lies in `interval`.
#[derive(Clone, Debug, PartialEq)]
pub struct LockRule {
    /// Index of the joint whose position decides whether the rule engages.
    pub locker: usize,
    /// Index of the joint the rule locks.
    pub target: usize,
    /// `[a, b]` within the locker's range, `a ≤ b`.
    pub interval: (f64, f64),
    /// Probability that the rule engages each time the target is tried while it is active.
    pub probability: f64,
    /// A partial block, strictly inside the target's range: when engaged, the target moves up
    /// to this position if it lies on its way, else stays put. `None` blocks the whole range.
    pub block_at: Option<f64>,
    /// The rule's group, if it has one: the rules of a group hold their target only while every
    /// one of them engages ("free as soon as either condition is lifted"). An index into the
    /// layout's groups; ungrouped rules hold on their own.
    pub group: Option<usize>,
}

impl LockRule {
    /// Whether the locker's position `q` lies in the rule's interval.
    pub fn covers(&self, q: f64) -> bool {
        self.interval.0 <= q && q <= self.interval.1
    }
}

/// Probability that each phase of an action fails (e.g. a grasp slips), giving no observation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseFailures {
    /// Moving to the joint.
    pub approach: f64,
    /// Closing the gripper on the handle.
    pub grasp: f64,
    /// Pushing or pulling the joint.
    pub actuate: f64,
    /// Letting go of the handle.
    pub release: f64,
    /// Moving back home.
    pub retract: f64,
}

/// Perception noise and action failures of a simulated robot. All zero by default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Noise {
    /// Probability that a joint that moved freely is perceived locked.
    pub false_locked: f64,
    /// Probability that a blocked joint is perceived free.
    pub false_free: f64,
    /// Probability of each phase failing.
    pub failure: PhaseFailures,
}

impl Noise {
    /// Whether the robot perceives exactly and never fails (the reference simulator).
    pub fn is_exact(&self) -> bool {
        *self == Noise::default()
    }
}
