//! [`RemoteRobot`]: a robot on the other end of the protocol, behind the [`Robot`] seam.
//!
//! The robot reports what it perceives — positions, the perceived lock, the failed phase, its
//! own duration — which is exactly a [`Perception`]: the client checks it and hands it on, and
//! the engine derives configurations and motion from it as from the simulator's
//! ([`crate::robot::Tracker`]), so the trial cannot tell a served simulator from the one in
//! process.

use std::time::Duration;

use super::link::{Address, Link};
use super::protocol::{Actuated, Reply, Request, BASE_PROTOCOL, STATE_PROTOCOL};
use crate::robot::{motion_fault, positions_fault, JointInfo, Perception, Robot, RobotError};

/// The per-call timeout when none is given: long enough for a real arm's slowest action
/// (approach, grasp, push, release, retract) with room to spare.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(60);

/// The longest wait for the reply to `bye`.
const BYE_TIMEOUT: Duration = Duration::from_secs(5);

/// A robot reached over the protocol.
pub struct RemoteRobot {
    link: Link,
    timeout: Duration,
    robot: String,
    joints: Vec<JointInfo>,
    next_id: u64,
    /// Where the joints are, as last reported: what a reply's motion is checked against.
    positions: Vec<f64>,
    closed: bool,
    /// The version the session speaks (what the hello asked for).
    protocol: u64,
}

impl RemoteRobot {
    /// Connects to the robot at `address` and shakes hands in protocol version 1, which every
    /// robot speaks; `timeout` bounds every call.
    pub fn connect(address: &Address, timeout: Duration) -> Result<RemoteRobot, RobotError> {
        RemoteRobot::connect_with(address, timeout, BASE_PROTOCOL)
    }

    /// Connects to resume a trial: the hello asks for protocol version 2, whose `state` says
    /// where the joints are. A robot of version 1 refuses it, and the error says what such a
    /// robot lacks.
    pub fn connect_to_resume(
        address: &Address,
        timeout: Duration,
    ) -> Result<RemoteRobot, RobotError> {
        let explain = |why: String| {
            RobotError::Unsupported(format!(
                "{why}\nresuming a trial needs a robot of protocol version {STATE_PROTOCOL}, which \
                 answers `state` with its joints' positions (docs/robot-protocol.md, \"Resuming \
                 a trial\"); this robot can run trials from their start only"
            ))
        };
        RemoteRobot::connect_with(address, timeout, STATE_PROTOCOL).map_err(|e| match e {
            RobotError::Unsupported(why) => explain(why),
            RobotError::Fault(why) if why.contains("refused request 0 (hello)") => explain(why),
            other => other,
        })
    }

    fn connect_with(
        address: &Address,
        timeout: Duration,
        protocol: u64,
    ) -> Result<RemoteRobot, RobotError> {
        let link = Link::open(address, timeout).map_err(RobotError::Fault)?;
        let mut remote = RemoteRobot {
            link,
            timeout,
            robot: String::new(),
            joints: Vec::new(),
            next_id: 0,
            positions: Vec::new(),
            closed: false,
            protocol,
        };
        match remote.call(Request::Hello { protocol })? {
            Reply::Hello {
                robot,
                joints,
                protocol: answered,
            } => {
                if answered != protocol {
                    return Err(RobotError::Unsupported(format!(
                        "{address}: asked for protocol version {protocol}, the robot answered \
                         version {answered}; a robot answers with the version asked, or refuses it"
                    )));
                }
                remote.robot = robot;
                remote.joints = joints;
            }
            other => unreachable!("parse returns the expected reply, not {other:?}"),
        }
        Ok(remote)
    }

    /// The robot's name, from its `hello`.
    pub fn name(&self) -> &str {
        &self.robot
    }

    /// Where the robot is.
    pub fn address(&self) -> &Address {
        self.link.address()
    }

    /// Ends the session with `bye` (also done, best effort, when the robot is dropped).
    pub fn close(mut self) -> Result<(), RobotError> {
        self.bye()
    }

    fn bye(&mut self) -> Result<(), RobotError> {
        if std::mem::replace(&mut self.closed, true) {
            return Ok(());
        }
        // A goodbye is not worth a real arm's full timeout.
        self.timeout = self.timeout.min(BYE_TIMEOUT);
        self.call(Request::Bye).map(|_| ())
    }

    /// Sends `request` and waits for its reply; an `error` reply is a fault with its message.
    fn call(&mut self, request: Request) -> Result<Reply, RobotError> {
        let id = self.next_id;
        self.next_id += 1;
        let kind = request.kind();
        let doing = match &request {
            Request::Actuate { joint } => {
                format!("waiting for request {id} (actuate joint {joint})")
            }
            _ => format!("waiting for request {id} ({kind})"),
        };
        self.link
            .send(&request.to_line(id), self.timeout)
            .map_err(RobotError::Fault)?;
        let line = self
            .link
            .receive(self.timeout, &doing)
            .map_err(RobotError::Fault)?;
        let address = self.link.address().to_string();
        match Reply::parse(&line, id, kind) {
            Ok(Reply::Error { message }) => Err(RobotError::Fault(format!(
                "{address}: the robot refused request {id} ({kind}): {message}"
            ))),
            Ok(reply) => Ok(reply),
            Err(e) => Err(RobotError::Fault(format!("{address}: {e}"))),
        }
    }

    /// Checks a reported position list ([`positions_fault`]).
    fn check_positions(&self, positions: &[f64], what: &str) -> Result<(), RobotError> {
        if positions.len() != self.joints.len() {
            return Err(RobotError::Fault(format!(
                "{}: the {what} reply has {} positions, but the robot described {} joints",
                self.link.address(),
                positions.len(),
                self.joints.len()
            )));
        }
        match positions_fault(&self.joints, positions) {
            None => Ok(()),
            Some(why) => Err(RobotError::Fault(format!(
                "{}: the {what} reply puts {why}: check the adapter's units and sensors",
                self.link.address()
            ))),
        }
    }
}

impl Robot for RemoteRobot {
    fn describe(&self) -> Vec<JointInfo> {
        self.joints.clone()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        let Reply::Reset { positions } = self.call(Request::Reset { seed })? else {
            unreachable!("parse returns the expected reply")
        };
        self.check_positions(&positions, "reset")?;
        self.positions = positions.clone();
        Ok(positions)
    }

    fn state(&mut self) -> Result<Vec<f64>, RobotError> {
        if self.protocol < STATE_PROTOCOL {
            return Err(RobotError::Unsupported(format!(
                "{}: the session speaks protocol version {}, which has no `state`; connect with \
                 RemoteRobot::connect_to_resume",
                self.link.address(),
                self.protocol
            )));
        }
        let Reply::State { positions } = self.call(Request::State)? else {
            unreachable!("parse returns the expected reply")
        };
        self.check_positions(&positions, "state")?;
        // The next action's motion is checked from where the robot says the joints are now.
        self.positions = positions.clone();
        Ok(positions)
    }

    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        let n_joints = self.joints.len();
        if joint >= n_joints {
            return Err(RobotError::NoSuchJoint { joint, n_joints });
        }
        if self.positions.is_empty() {
            return Err(RobotError::Fault(format!(
                "{}: actuate before reset; reset the robot first",
                self.link.address()
            )));
        }
        let Reply::Actuate(reply) = self.call(Request::Actuate { joint })? else {
            unreachable!("parse returns the expected reply")
        };
        let Actuated {
            joint: echoed,
            locked,
            positions,
            failed_phase,
            seconds,
        } = reply;
        let address = self.link.address();
        if echoed != joint {
            return Err(RobotError::Fault(format!(
                "{address}: asked to actuate joint {joint}, the robot replied for joint {echoed}"
            )));
        }
        self.check_positions(&positions, "actuate")?;
        match (locked, failed_phase) {
            (Some(_), Some(phase)) => {
                return Err(RobotError::Fault(format!(
                    "{address}: the actuate reply for joint {joint} says both `locked` and that phase {phase} failed; a failed action perceives nothing (send \"locked\": null)"
                )))
            }
            (None, None) => {
                return Err(RobotError::Fault(format!(
                    "{address}: the actuate reply for joint {joint} has `locked` null but no `failed_phase`; say which phase failed, or whether the joint was locked"
                )))
            }
            _ => {}
        }
        if seconds < 0.0 {
            return Err(RobotError::Fault(format!(
                "{address}: the actuate reply for joint {joint} says it took {seconds} s; durations are ≥ 0"
            )));
        }
        if let Some(why) = motion_fault(&self.joints, joint, &self.positions, &positions) {
            return Err(RobotError::Fault(format!("{address}: {why}")));
        }
        self.positions.clone_from(&positions);
        Ok(Perception {
            positions,
            locked,
            failed_phase,
            seconds: Some(seconds),
        })
    }
}

impl Drop for RemoteRobot {
    fn drop(&mut self) {
        // Best effort: a broken link refuses at once, a working one says goodbye.
        let _ = self.bye();
    }
}

/// Why a robot's description does not match a layout's joints, or `None` if it does: the
/// first difference, in the words of both (positions are compared exactly, as layouts write
/// them).
pub fn description_mismatch(robot: &[JointInfo], layout: &[JointInfo]) -> Option<String> {
    if robot.len() != layout.len() {
        return Some(format!(
            "the robot describes {} joints, the layout {}",
            robot.len(),
            layout.len()
        ));
    }
    for (j, (r, l)) in robot.iter().zip(layout).enumerate() {
        let differs = |what: &str, robot: String, layout: String| {
            Some(format!(
                "joint {j} ({}): the robot says {what} {robot}, the layout {layout}",
                l.name
            ))
        };
        if r.name != l.name {
            return differs("name", format!("{:?}", r.name), format!("{:?}", l.name));
        }
        if r.kind != l.kind {
            return differs("kind", r.kind.name().into(), l.kind.name().into());
        }
        if r.limits != l.limits {
            return differs(
                "limits",
                format!("{:?}", r.limits),
                format!("{:?}", l.limits),
            );
        }
        if r.open != l.open {
            return differs("open", r.open.name().into(), l.open.name().into());
        }
        if r.location != l.location {
            let at = |loc: &crate::location::Location| format!("{:?}", loc.coordinates());
            return differs("location", at(&r.location), at(&l.location));
        }
    }
    None
}
