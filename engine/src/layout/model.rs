//! The validated parts of a layout: joints, lock rules and noise settings.

/// The mechanical kind of a joint (degrees for revolute, millimetres for prismatic).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A door or wheel turning about an axis.
    Revolute,
    /// A slide moving along a line.
    Prismatic,
}

/// One end of a joint's range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// The lower end, `lo`.
    Lo,
    /// The upper end, `hi`.
    Hi,
}

/// One joint of a lockbox.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Unique name (letters, digits, `_`, `-`, `.`; not only digits).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Position on the box's face (any unit; only distances are compared).
    pub location: [f64; 2],
    /// The range `(lo, hi)`, `lo < hi`, both finite.
    pub limits: (f64, f64),
    /// Where the joint starts, within `limits`.
    pub initial: f64,
    /// Which limit counts as open (the other is closed).
    pub open: Limit,
}

impl Joint {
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
