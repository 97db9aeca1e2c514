//! The robot's side of the protocol for any [`Robot`]: what `lockbox serve-sim` runs, and a
//! reference for adapters (the Python one mirrors it).
//!
//! One session per connection, each with a robot of its own, on a thread of its own: one client
//! that connects and sends nothing, or sends and never reads, never holds up another. A session
//! that sends no request for [`Limits::idle`] is closed, a reply not taken within
//! [`Limits::write`] ends its session, and no line is held past the protocol's line limit. A
//! request the server cannot read gets an `error` reply naming what was wrong, and the session
//! goes on.

use std::io::{self, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread;
use std::time::{Duration, Instant};

use serde_json::json;

use super::link::{Lines, Next};
use super::protocol::{Actuated, Reply, Request, BASE_PROTOCOL, PROTOCOL_VERSION, STATE_PROTOCOL};
use crate::robot::Robot;

/// How a session ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SessionEnd {
    /// The engine said `bye`.
    Bye,
    /// The engine closed the connection without one.
    Closed,
    /// No request came for the idle limit; the client was told and disconnected.
    Idle,
    /// The server was asked to stop.
    Stopped,
}

/// Bounds on the sessions of a listener, so that no client can stall the server.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// A session with no whole request for this long is closed.
    pub idle: Duration,
    /// A reply the client does not take within this long ends its session.
    pub write: Duration,
    /// At most this many sessions at once; a client beyond them is told so and closed.
    pub sessions: usize,
}

impl Default for Limits {
    /// A minute of silence (an engine sends its next request within milliseconds of a reply;
    /// a robot sweep reconnects per trial), ten seconds to take a reply, 64 sessions.
    fn default() -> Limits {
        Limits {
            idle: Duration::from_secs(60),
            write: Duration::from_secs(10),
            sessions: 64,
        }
    }
}

/// How often a waiting session looks at its idle clock and the stop flag.
const TICK: Duration = Duration::from_millis(100);

/// Serves `robot`, named `name` in its `hello`, on one line stream until `bye` or its end (no
/// idle limit: for a stream the engine itself opened, such as a child's stdin and stdout).
pub fn serve_session(
    robot: &mut dyn Robot,
    name: &str,
    reader: impl Read,
    writer: impl Write,
) -> io::Result<SessionEnd> {
    session(robot, name, &mut Lines::new(reader), writer, None)
}

/// What a session on a listener watches besides its stream: the idle limit and the stop flag.
struct Watch<'a> {
    idle: Duration,
    stop: &'a AtomicBool,
}

fn session<R: Read>(
    robot: &mut dyn Robot,
    name: &str,
    lines: &mut Lines<R>,
    mut writer: impl Write,
    watch: Option<Watch>,
) -> io::Result<SessionEnd> {
    let mut heard = Instant::now();
    // The version the engine's hello asked for: what the session speaks.
    let mut protocol = BASE_PROTOCOL;
    loop {
        let line = match lines.next_line()? {
            Next::Line(line) => line,
            Next::End => return Ok(SessionEnd::Closed),
            Next::Bad(e) => {
                // A line too long or not UTF-8: say so; the next line may be fine.
                heard = Instant::now();
                write_line(&mut writer, &error_line(None, &e))?;
                continue;
            }
            Next::Waiting => {
                let Some(watch) = &watch else { continue };
                if watch.stop.load(Ordering::Relaxed) {
                    return Ok(SessionEnd::Stopped);
                }
                if heard.elapsed() >= watch.idle {
                    let why = format!(
                        "no request for {} s: the server closes this session (start a new one)",
                        watch.idle.as_secs_f64()
                    );
                    // The client may not be reading either: its loss.
                    let _ = write_line(&mut writer, &error_line(None, &why));
                    return Ok(SessionEnd::Idle);
                }
                continue;
            }
        };
        heard = Instant::now();
        if line.trim().is_empty() {
            continue;
        }
        let (reply, end) = match Request::parse(&line) {
            Err((id, message)) => (error_line(id, &message), false),
            Ok((id, request)) => {
                let end = request == Request::Bye;
                (answer(robot, name, id, request, &mut protocol), end)
            }
        };
        write_line(&mut writer, &reply)?;
        if end {
            return Ok(SessionEnd::Bye);
        }
    }
}

/// The reply line to one request; `protocol` is the session's version, which a `hello` sets.
fn answer(
    robot: &mut dyn Robot,
    name: &str,
    id: u64,
    request: Request,
    protocol: &mut u64,
) -> String {
    let reply = match request {
        Request::Hello { protocol: asked }
            if !(BASE_PROTOCOL..=PROTOCOL_VERSION).contains(&asked) =>
        {
            Reply::Error {
                message: format!(
                    "the engine speaks protocol version {asked}, this robot versions {BASE_PROTOCOL} to {PROTOCOL_VERSION}; use an engine and an adapter that agree"
                ),
            }
        }
        Request::Hello { protocol: asked } => {
            *protocol = asked;
            Reply::Hello {
                protocol: asked,
                robot: name.to_string(),
                joints: robot.describe(),
            }
        }
        Request::State if *protocol < STATE_PROTOCOL => Reply::Error {
            message: format!(
                "`state` is protocol version {STATE_PROTOCOL}; this session's hello asked for version {protocol}"
            ),
        },
        Request::State => match robot.state() {
            Ok(positions) => Reply::State { positions },
            Err(e) => Reply::Error {
                message: e.to_string(),
            },
        },
        Request::Reset { seed } => match robot.reset(seed) {
            Ok(positions) => Reply::Reset { positions },
            Err(e) => Reply::Error {
                message: e.to_string(),
            },
        },
        Request::Actuate { joint } => match robot.actuate(joint) {
            Ok(perceived) => Reply::Actuate(Actuated {
                joint,
                locked: perceived.locked,
                positions: perceived.positions,
                failed_phase: perceived.failed_phase,
                seconds: perceived.seconds.unwrap_or(0.0),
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
/// How long after a connection the listener counts as busy.
const BUSY_FOR: Duration = Duration::from_secs(2);

/// Serves sessions on `listener`, each on a thread of its own with a robot from `robot_for`,
/// within `limits`, until `stop` is set (then open sessions end at their next wait, and this
/// returns once they have). `on_session` hears of each session's end, with its peer (for the
/// program's log).
pub fn serve_listener(
    listener: &TcpListener,
    name: &str,
    robot_for: &(dyn Fn() -> Box<dyn Robot + Send> + Sync),
    limits: Limits,
    stop: &AtomicBool,
    on_session: &(dyn Fn(&str, io::Result<SessionEnd>) + Sync),
) -> io::Result<()> {
    listener.set_nonblocking(true)?;
    let open = AtomicUsize::new(0);
    let mut last_connection = Instant::now();
    thread::scope(|scope| {
        while !stop.load(Ordering::Relaxed) {
            let (stream, peer) = match listener.accept() {
                Ok(accepted) => accepted,
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    let busy = last_connection.elapsed() < BUSY_FOR;
                    thread::sleep(if busy { POLL_BUSY } else { POLL_IDLE });
                    continue;
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                // A connection that failed before it was accepted (reset by its peer, or the
                // process out of descriptors for a moment) is that client's problem.
                Err(e) if transient(&e) => {
                    thread::sleep(POLL_IDLE);
                    continue;
                }
                Err(e) => return Err(e),
            };
            last_connection = Instant::now();
            let peer = peer.to_string();
            if open.load(Ordering::SeqCst) >= limits.sessions {
                let why = format!(
                    "the server is serving {} sessions, its limit: try again when one ends",
                    limits.sessions
                );
                refuse(stream, limits.write, &why);
                on_session(&peer, Ok(SessionEnd::Closed));
                continue;
            }
            open.fetch_add(1, Ordering::SeqCst);
            let open = &open;
            scope.spawn(move || {
                let ended = serve_stream(stream, name, robot_for, limits, stop);
                open.fetch_sub(1, Ordering::SeqCst);
                on_session(&peer, ended);
            });
        }
        Ok(())
    })
}

/// One session on an accepted connection, its reads ticking so that it can watch the clock.
fn serve_stream(
    stream: TcpStream,
    name: &str,
    robot_for: &(dyn Fn() -> Box<dyn Robot + Send> + Sync),
    limits: Limits,
    stop: &AtomicBool,
) -> io::Result<SessionEnd> {
    stream.set_nonblocking(false)?;
    let _ = stream.set_nodelay(true);
    stream.set_read_timeout(Some(TICK.min(limits.idle).max(Duration::from_millis(1))))?;
    stream.set_write_timeout(Some(limits.write.max(Duration::from_millis(1))))?;
    let reader = stream.try_clone()?;
    let mut robot = robot_for();
    let watch = Watch {
        idle: limits.idle,
        stop,
    };
    session(
        robot.as_mut(),
        name,
        &mut Lines::new(reader),
        &stream,
        Some(watch),
    )
}

/// Tells a client it cannot be served now, without waiting on it for long.
fn refuse(stream: TcpStream, write: Duration, why: &str) {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_write_timeout(Some(write.max(Duration::from_millis(1))));
    let _ = write_line(&mut &stream, &error_line(None, why));
}

/// Errors of `accept` that concern one connection, not the listener.
fn transient(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::ConnectionAborted | io::ErrorKind::ConnectionReset
    ) || e.raw_os_error() == Some(24) // EMFILE: too many open files, for a moment
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::location::Location;
    use crate::robot::{JointInfo, JointKind, Limit, Perception, RobotError};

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
        fn reset(&mut self, _: Option<u64>) -> Result<Vec<f64>, RobotError> {
            self.0 = 0.0;
            Ok(vec![0.0])
        }
        fn state(&mut self) -> Result<Vec<f64>, RobotError> {
            Ok(vec![self.0])
        }
        fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
            if joint > 0 {
                return Err(RobotError::NoSuchJoint { joint, n_joints: 1 });
            }
            self.0 = 90.0 - self.0;
            Ok(Perception::completed(vec![self.0], false))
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
            r#"{"id":7,"type":"hello","protocol":3}"#,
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
            .contains("protocol version 3"));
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

    /// `state` answers only in a session whose hello asked for version 2: a version-1 session
    /// is told why, and the robot is not moved by the question.
    #[test]
    fn state_is_version_two() {
        let replies = session(concat!(
            r#"{"id":0,"type":"hello","protocol":1}"#,
            "\n",
            r#"{"id":1,"type":"state"}"#,
            "\n",
        ));
        assert_eq!(
            replies[0]["protocol"], 1,
            "a robot answers with the version asked"
        );
        let refusal = replies[1]["message"].as_str().unwrap();
        assert!(
            refusal.contains("`state` is protocol version 2"),
            "{refusal}"
        );
        let replies = session(concat!(
            r#"{"id":0,"type":"hello","protocol":2}"#,
            "\n",
            r#"{"id":1,"type":"reset","seed":null}"#,
            "\n",
            r#"{"id":2,"type":"actuate","joint":0}"#,
            "\n",
            r#"{"id":3,"type":"state"}"#,
            "\n",
            r#"{"id":4,"type":"state"}"#,
            "\n",
        ));
        assert_eq!(replies[0]["protocol"], 2);
        assert_eq!(
            replies[3],
            json!({"id": 3, "type": "state", "positions": [90.0]})
        );
        assert_eq!(
            replies[4]["positions"],
            json!([90.0]),
            "asking twice moves nothing"
        );
    }
}
