//! The robot's side of the protocol for any [`Robot`]: what `lockbox serve-sim` runs, and a
//! reference for adapters (the Python one mirrors it).
//!
//! One session per connection, one connection at a time (there is one robot). A request the
//! server cannot read gets an `error` reply naming what was wrong, and the session goes on.

use std::io::{self, BufReader, Write};
use std::net::TcpListener;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::{Duration, Instant};

use serde_json::json;

use super::link::read_line;
use super::protocol::{Actuated, Reply, Request, PROTOCOL_VERSION};
use crate::robot::Robot;

/// How a session ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SessionEnd {
    /// The engine said `bye`.
    Bye,
    /// The engine closed the connection without one.
    Closed,
}

/// Serves `robot`, named `name` in its `hello`, on one line stream until `bye` or its end.
pub fn serve_session(
    robot: &mut dyn Robot,
    name: &str,
    reader: impl io::Read,
    mut writer: impl Write,
) -> io::Result<SessionEnd> {
    let mut reader = BufReader::new(reader);
    loop {
        let line = match read_line(&mut reader) {
            Ok(Some(line)) => line,
            Ok(None) => return Ok(SessionEnd::Closed),
            Err(e) => {
                // A line too long or not UTF-8: say so; the next line may be fine.
                write_line(&mut writer, &error_line(None, &e))?;
                continue;
            }
        };
        if line.trim().is_empty() {
            continue;
        }
        let (reply, end) = match Request::parse(&line) {
            Err((id, message)) => (error_line(id, &message), false),
            Ok((id, request)) => {
                let end = request == Request::Bye;
                (answer(robot, name, id, request), end)
            }
        };
        write_line(&mut writer, &reply)?;
        if end {
            return Ok(SessionEnd::Bye);
        }
    }
}

/// The reply line to one request.
fn answer(robot: &mut dyn Robot, name: &str, id: u64, request: Request) -> String {
    let reply = match request {
        Request::Hello { protocol } if protocol != PROTOCOL_VERSION => Reply::Error {
            message: format!(
                "the engine speaks protocol version {protocol}, this robot version {PROTOCOL_VERSION}; use an engine and an adapter that agree"
            ),
        },
        Request::Hello { protocol } => Reply::Hello {
            protocol,
            robot: name.to_string(),
            joints: robot.describe(),
        },
        Request::Reset { seed } => match robot.reset(seed) {
            Ok(start) => Reply::Reset {
                positions: start.positions,
            },
            Err(e) => Reply::Error {
                message: e.to_string(),
            },
        },
        Request::Actuate { joint } => match robot.actuate(joint) {
            Ok(obs) => Reply::Actuate(Actuated {
                joint,
                locked: obs.perceived_locked,
                positions: obs.positions_after,
                failed_phase: obs.failed_phase,
                seconds: robot.last_action_seconds().unwrap_or(0.0),
            }),
            Err(e) => Reply::Error {
                message: e.to_string(),
            },
        },
        Request::Bye => Reply::Bye,
    };
    reply.to_line(id)
}

fn error_line(id: Option<u64>, message: &str) -> String {
    json!({"id": id, "type": "error", "message": message}).to_string()
}

fn write_line(writer: &mut impl Write, line: &str) -> io::Result<()> {
    writer.write_all(line.as_bytes())?;
    writer.write_all(b"\n")?;
    writer.flush()
}

/// How often an idle listener looks for a connection and at its stop flag: often just after a
/// session (a sweep connects again at once for its next trial), rarely once idle.
const POLL_BUSY: Duration = Duration::from_millis(1);
const POLL_IDLE: Duration = Duration::from_millis(50);
/// How long after a session the listener counts as busy.
const BUSY_FOR: Duration = Duration::from_secs(2);

/// Serves sessions on `listener`, one after another, each with a robot from `robot_for`, until
/// `stop` is set (checked between connections and while idle). `on_session` hears of each
/// session's end, with its peer (for the program's log).
pub fn serve_listener(
    listener: &TcpListener,
    name: &str,
    robot_for: &mut dyn FnMut() -> Box<dyn Robot>,
    stop: &AtomicBool,
    on_session: &mut dyn FnMut(&str, io::Result<SessionEnd>),
) -> io::Result<()> {
    listener.set_nonblocking(true)?;
    let mut last_session = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        let (stream, peer) = match listener.accept() {
            Ok(accepted) => accepted,
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                let busy = last_session.elapsed() < BUSY_FOR;
                thread::sleep(if busy { POLL_BUSY } else { POLL_IDLE });
                continue;
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        stream.set_nonblocking(false)?;
        let _ = stream.set_nodelay(true);
        let mut robot = robot_for();
        let ended = stream
            .try_clone()
            .and_then(|reader| serve_session(robot.as_mut(), name, reader, stream));
        on_session(&peer.to_string(), ended);
        last_session = Instant::now();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::location::Location;
    use crate::robot::{JointInfo, JointKind, Limit, Observation, RobotError, Start};

    /// One door that always opens.
    struct Door(f64);

    impl Robot for Door {
        fn describe(&self) -> Vec<JointInfo> {
            vec![JointInfo {
                name: "door".into(),
                kind: JointKind::Revolute,
                location: Location::planar(0.0, 0.0),
                limits: (0.0, 90.0),
                open: Limit::Hi,
            }]
        }
        fn reset(&mut self, _: Option<u64>) -> Result<Start, RobotError> {
            self.0 = 0.0;
            Ok(Start {
                config: crate::config::Config::from_open([false]),
                positions: vec![0.0],
            })
        }
        fn actuate(&mut self, joint: usize) -> Result<Observation, RobotError> {
            if joint > 0 {
                return Err(RobotError::NoSuchJoint { joint, n_joints: 1 });
            }
            let before = self.0;
            self.0 = 90.0 - before;
            let c = |q: f64| crate::config::Config::from_open([q > 45.0]);
            Ok(Observation {
                joint,
                config_before: c(before),
                config_after: c(self.0),
                positions_before: vec![before],
                positions_after: vec![self.0],
                perceived_locked: Some(false),
                moved: true,
                distance: 90.0,
                failed_phase: None,
            })
        }
    }

    fn session(input: &str) -> Vec<serde_json::Value> {
        let mut out = Vec::new();
        serve_session(&mut Door(0.0), "door", input.as_bytes(), &mut out).unwrap();
        String::from_utf8(out)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    }

    #[test]
    fn answers_each_request() {
        let replies = session(concat!(
            r#"{"id":0,"type":"hello","protocol":1}"#,
            "\n",
            r#"{"id":1,"type":"reset","seed":3}"#,
            "\n",
            r#"{"id":2,"type":"actuate","joint":0}"#,
            "\n",
            r#"{"id":3,"type":"bye"}"#,
            "\n",
            r#"{"id":4,"type":"bye"}"#,
            "\n",
        ));
        assert_eq!(replies.len(), 4, "nothing after bye");
        assert_eq!(replies[0]["joints"][0]["name"], "door");
        assert_eq!(replies[1]["positions"], json!([0.0]));
        assert_eq!(replies[2]["positions"], json!([90.0]));
        assert_eq!(replies[2]["locked"], false);
        assert_eq!(replies[3], json!({"id": 3, "type": "bye"}));
    }

    #[test]
    fn says_what_it_could_not_read() {
        let replies = session(concat!(
            "garbage\n",
            r#"{"id":7,"type":"hello","protocol":2}"#,
            "\n",
            r#"{"id":8,"type":"actuate","joint":5}"#,
            "\n",
            r#"{"id":9,"type":"actuate","joint":0,"speed":2}"#,
            "\n",
        ));
        assert_eq!(replies[0]["id"], json!(null));
        assert!(replies[0]["message"]
            .as_str()
            .unwrap()
            .contains("`garbage`"));
        assert!(replies[1]["message"]
            .as_str()
            .unwrap()
            .contains("protocol version 2"));
        assert_eq!(replies[2]["id"], 8);
        assert!(replies[2]["message"]
            .as_str()
            .unwrap()
            .contains("joint 5 does not exist"));
        assert!(replies[3]["message"]
            .as_str()
            .unwrap()
            .contains("unknown field `speed`"));
    }
}
