//! The simulated robot: a lockbox mechanism at continuous positions behind the [`Robot`] API.
//!
//! Every random draw comes from the robot's own generator, in a fixed order per action, and only
//! for a probability strictly between 0 and 1, so that a deterministic, noise-free layout never
//! draws and the same seed always gives the same sequence:
//! 1. approach, grasp and actuate failures;
//! 2. each active stochastic rule on the joint, in file order;
//! 3. the misreading (false-locked or false-free rate, whichever applies);
//! 4. release and retract failures.

use rand::Rng;

use super::detection::DetectionMode;
use crate::config::Config;
use crate::layout::{Joint, Layout, LockRule, Noise};
use crate::rng::{rng_from_seed, TrialRng};
use crate::robot::{JointInfo, KnowsTruth, Perception, Phase, Robot, RobotError};

/// A simulated lockbox and the robot that actuates it.
#[derive(Clone, Debug)]
pub struct SimRobot {
    joints: Vec<Joint>,
    /// The joints as the robot describes them.
    infos: Vec<JointInfo>,
    /// `rules_on[j]`: the rules whose target is `j`, in file order.
    rules_on: Vec<Vec<LockRule>>,
    noise: Noise,
    detection: DetectionMode,
    positions: Vec<f64>,
    /// The configuration of `positions`, kept in step with them (read twice per action).
    config: Config,
    rng: TrialRng,
    /// Whether a lock stopped the joint of the last action short of its other limit (`None`
    /// before any, or when the action failed before the joint was pushed):
    /// [`KnowsTruth::last_truly_locked`].
    last_held: Option<bool>,
}

impl SimRobot {
    /// A robot at the layout's initial positions, drawing from `rng`, with force detection.
    /// [`Robot::reset`] with a seed replaces the generator.
    pub fn new(layout: &Layout, rng: TrialRng) -> SimRobot {
        let joints = layout.joints().to_vec();
        let mut rules_on = vec![Vec::new(); joints.len()];
        for rule in layout.rules() {
            rules_on[rule.target].push(rule.clone());
        }
        let positions: Vec<f64> = joints.iter().map(|j| j.initial).collect();
        SimRobot {
            config: config_of(&joints, &positions),
            infos: joints.iter().map(|j| j.info.clone()).collect(),
            positions,
            joints,
            rules_on,
            noise: *layout.noise(),
            detection: DetectionMode::default(),
            rng,
            last_held: None,
        }
    }

    /// This robot with lock detection `mode`.
    pub fn with_detection(mut self, mode: DetectionMode) -> SimRobot {
        self.detection = mode;
        self
    }

    /// The lock detection in use.
    pub fn detection(&self) -> DetectionMode {
        self.detection
    }

    /// The current configuration (each joint at its nearest limit).
    pub fn config(&self) -> Config {
        self.config.clone()
    }

    /// Every joint's current position.
    pub fn positions(&self) -> &[f64] {
        &self.positions
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    fn failure_rate(&self, phase: Phase) -> f64 {
        let f = &self.noise.failure;
        match phase {
            Phase::Approach => f.approach,
            Phase::Grasp => f.grasp,
            Phase::Actuate => f.actuate,
            Phase::Release => f.release,
            Phase::Retract => f.retract,
        }
    }
}

/// The configuration of joints at `positions`.
fn config_of(joints: &[Joint], positions: &[f64]) -> Config {
    Config::from_open(
        joints
            .iter()
            .zip(positions)
            .map(|(j, &q)| j.info.is_open_at(q)),
    )
}

impl Robot for SimRobot {
    fn describe(&self) -> Vec<JointInfo> {
        self.infos.clone()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        if let Some(seed) = seed {
            self.rng = rng_from_seed(seed);
        }
        for (q, joint) in self.positions.iter_mut().zip(&self.joints) {
            *q = joint.initial;
        }
        self.config = config_of(&self.joints, &self.positions);
        self.last_held = None;
        Ok(self.positions.clone())
    }

    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        let n_joints = self.joints.len();
        if joint >= n_joints {
            return Err(RobotError::NoSuchJoint { joint, n_joints });
        }
        self.last_held = None;

        for phase in [Phase::Approach, Phase::Grasp, Phase::Actuate] {
            let rate = self.failure_rate(phase);
            if chance(&mut self.rng, rate) {
                return Ok(Perception::failed(self.positions.clone(), phase));
            }
        }

        // Which rules hold the joint this time: active ones (locker in the interval), each
        // stochastic one drawn anew; a grouped rule holds only if its whole group engaged.
        let mut engaged = Vec::new();
        for rule in &self.rules_on[joint] {
            if rule.covers(self.positions[rule.locker]) && chance(&mut self.rng, rule.probability) {
                engaged.push(rule);
            }
        }
        let rules_on = &self.rules_on[joint];
        if rules_on.iter().any(|r| r.group.is_some()) {
            let whole_group = |g: usize, engaged: &[&LockRule]| {
                rules_on
                    .iter()
                    .filter(|r| r.group == Some(g))
                    .all(|r| engaged.iter().any(|e| std::ptr::eq(*e, r)))
            };
            let holding: Vec<&LockRule> = engaged
                .iter()
                .copied()
                .filter(|r| r.group.is_none_or(|g| whole_group(g, &engaged)))
                .collect();
            engaged = holding;
        }
        let spec = &self.joints[joint].info;
        let from = self.positions[joint];
        let goal = if spec.is_open_at(from) {
            spec.closed_limit()
        } else {
            spec.open_limit()
        };
        let span = spec.span();
        let stop = stop_position(from, goal, &engaged);
        self.positions[joint] = stop;
        self.config = self.config.with(joint, spec.is_open_at(stop));
        debug_assert_eq!(self.config, config_of(&self.joints, &self.positions));

        let shortfall = (goal - stop).abs() / span;
        // Truly locked: a lock stopped the joint short of its other limit, however it reads.
        self.last_held = Some(shortfall > 0.0);
        let misread_rate = if shortfall > 0.0 {
            self.noise.false_free
        } else {
            self.noise.false_locked
        };
        let misread = chance(&mut self.rng, misread_rate);
        let locked = self
            .detection
            .is_locked(self.detection.reading(shortfall, misread));

        for phase in [Phase::Release, Phase::Retract] {
            let rate = self.failure_rate(phase);
            if chance(&mut self.rng, rate) {
                return Ok(Perception::failed(self.positions.clone(), phase));
            }
        }
        Ok(Perception::completed(self.positions.clone(), locked))
    }

    fn state(&mut self) -> Result<Vec<f64>, RobotError> {
        Ok(self.positions.clone())
    }
}

impl KnowsTruth for SimRobot {
    fn last_truly_locked(&self) -> Option<bool> {
        self.last_held
    }
}

/// Draws `true` with probability `p`, consuming the generator only when `0 < p < 1`.
fn chance(rng: &mut TrialRng, p: f64) -> bool {
    if p <= 0.0 {
        false
    } else if p >= 1.0 {
        true
    } else {
        rng.gen::<f64>() < p
    }
}

/// Where a joint stops when pushed from `from` towards `goal` while `engaged` rules hold it.
fn stop_position(from: f64, goal: f64, engaged: &[&LockRule]) -> f64 {
    let mut stop = goal;
    for rule in engaged {
        let held = match rule.block_at {
            // A block on the way stops the joint there; one behind it holds it in place.
            Some(at) if (at - from) * (goal - from) > 0.0 => at,
            _ => from,
        };
        if (held - from).abs() < (stop - from).abs() {
            stop = held;
        }
    }
    stop
}
