//! The messages of the robot protocol (docs/robot-protocol.md): one JSON object per line, a
//! request from the engine and one reply from the robot, matched by `id`.
//!
//! Both sides are here, so that the client ([`super::client`]) and the server
//! ([`super::server`]) cannot drift apart: requests are written by the engine and read by a
//! server; replies the other way. Reading is strict — an unknown field, a missing one, a wrong
//! type or a value out of range is refused with a message that quotes what was received — so a
//! future protocol change is refused clearly rather than misread.

use serde::de::{Deserialize, Deserializer, Error as _, MapAccess, SeqAccess, Visitor};
use serde_json::{json, Map, Value};

use crate::config::MAX_JOINTS;
use crate::location::Location;
use crate::robot::{JointInfo, JointKind, Limit, Phase};

/// The newest protocol version this engine speaks. Version 2 adds `state` (where the joints
/// are, without moving them: what resuming a trial asks) to version 1's hello, reset, actuate
/// and bye. The engine's `hello` asks for the version a trial needs — 1 for a trial from its
/// start, so that every robot of version 1 keeps working, 2 to resume one — and a robot
/// answers with the version asked, or refuses it.
pub const PROTOCOL_VERSION: u64 = 2;

/// The version of a trial from its start: what every robot speaks.
pub const BASE_PROTOCOL: u64 = 1;

/// The version that adds `state`, which resuming a trial needs.
pub const STATE_PROTOCOL: u64 = 2;

/// Longest line either side accepts, in bytes: a description of [`MAX_JOINTS`] joints fits many
/// times over, and a runaway peer cannot fill the memory.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// How much of a received line an error message quotes.
const QUOTED_CHARS: usize = 200;

/// What the engine asks of a robot.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// The handshake: the engine's protocol version; the reply describes the robot.
    Hello {
        /// The version the engine speaks.
        protocol: u64,
    },
    /// Put the box back at its start; `seed` reseeds the robot's randomness if it has any.
    Reset {
        /// The trial's robot seed, or `None` to keep the robot's generator where it is.
        seed: Option<u64>,
    },
    /// Approach, grasp, move joint `joint` to its other limit, release, retract.
    Actuate {
        /// The joint, by index in the description.
        joint: usize,
    },
    /// Where every joint is, without moving any (version 2).
    State,
    /// The session is over.
    Bye,
}

impl Request {
    /// The message's `type`.
    pub fn kind(&self) -> &'static str {
        match self {
            Request::Hello { .. } => "hello",
            Request::Reset { .. } => "reset",
            Request::Actuate { .. } => "actuate",
            Request::State => "state",
            Request::Bye => "bye",
        }
    }

    /// The request as one line of JSON (without the newline).
    pub fn to_line(&self, id: u64) -> String {
        let value = match self {
            Request::Hello { protocol } => json!({"id": id, "type": "hello", "protocol": protocol}),
            Request::Reset { seed } => json!({"id": id, "type": "reset", "seed": seed}),
            Request::Actuate { joint } => json!({"id": id, "type": "actuate", "joint": joint}),
            Request::State => json!({"id": id, "type": "state"}),
            Request::Bye => json!({"id": id, "type": "bye"}),
        };
        value.to_string()
    }

    /// Reads a request line, as a server does: `(id, request)`. The error is the text of an
    /// `error` reply, with the id when one could be read.
    pub fn parse(line: &str) -> Result<(u64, Request), (Option<u64>, String)> {
        let fields = object(line).map_err(|e| (None, e))?;
        let id = fields.get("id").and_then(Value::as_u64);
        let read = || -> Result<(u64, Request), String> {
            let mut fields = Fields::new(fields.clone(), "the request");
            let id = fields.id()?;
            let kind = fields.text("type")?;
            let request = match kind.as_str() {
                "hello" => Request::Hello {
                    protocol: fields.unsigned("protocol")?,
                },
                "reset" => Request::Reset {
                    seed: fields.optional_unsigned("seed")?,
                },
                "actuate" => Request::Actuate {
                    joint: fields.unsigned("joint")? as usize,
                },
                "state" => Request::State,
                "bye" => Request::Bye,
                other => {
                    return Err(format!(
                        "unknown request type {other:?}; protocol {PROTOCOL_VERSION} has hello, reset, actuate, state, bye"
                    ))
                }
            };
            fields.finish()?;
            Ok((id, request))
        };
        read().map_err(|e| (id, e))
    }
}

/// What an actuate reply reports: what the robot perceived and where the joints ended up.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuated {
    /// The joint acted on (echoed, to catch a reply to another request).
    pub joint: usize,
    /// Perceived locked (`true`) or free; `None` when a phase failed.
    pub locked: Option<bool>,
    /// Every joint's position after the action, in its own units.
    pub positions: Vec<f64>,
    /// The phase that failed, if one did.
    pub failed_phase: Option<Phase>,
    /// How long the action took, in seconds, as the robot measured it.
    pub seconds: f64,
}

/// What a robot answers.
#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    /// The robot's protocol version and its description.
    Hello {
        /// The version the robot speaks.
        protocol: u64,
        /// A name for the robot, for messages and recordings.
        robot: String,
        /// Its joints, by index.
        joints: Vec<JointInfo>,
    },
    /// The starting positions.
    Reset {
        /// Every joint's position at the start.
        positions: Vec<f64>,
    },
    /// The outcome of an action.
    Actuate(Actuated),
    /// Where every joint is (version 2).
    State {
        /// Every joint's position now.
        positions: Vec<f64>,
    },
    /// The goodbye.
    Bye,
    /// The robot could not do what was asked.
    Error {
        /// Why, in the robot's words.
        message: String,
    },
}

impl Reply {
    /// The reply as one line of JSON (without the newline); `id` is that of its request (0 for
    /// a request whose id could not be read).
    pub fn to_line(&self, id: u64) -> String {
        let value = match self {
            Reply::Hello {
                protocol,
                robot,
                joints,
            } => json!({
                "id": id, "type": "hello", "protocol": protocol, "robot": robot,
                "joints": joints.iter().map(joint_to_json).collect::<Vec<_>>(),
            }),
            Reply::Reset { positions } => {
                json!({"id": id, "type": "reset", "positions": positions})
            }
            Reply::Actuate(a) => json!({
                "id": id, "type": "actuate", "joint": a.joint, "locked": a.locked,
                "positions": a.positions, "failed_phase": a.failed_phase.map(Phase::name),
                "seconds": a.seconds,
            }),
            Reply::State { positions } => {
                json!({"id": id, "type": "state", "positions": positions})
            }
            Reply::Bye => json!({"id": id, "type": "bye"}),
            Reply::Error { message } => json!({"id": id, "type": "error", "message": message}),
        };
        value.to_string()
    }

    /// Reads the reply to request `id` of type `expected` (the engine's side): an `error`
    /// reply, or one of the expected type. Anything else — not JSON, another id, another
    /// type, an unknown or missing field — is refused, the message quoting the line.
    pub fn parse(line: &str, id: u64, expected: &str) -> Result<Reply, String> {
        let quoted = || quote(line);
        let fields = object(line)?;
        let mut fields = Fields::new(fields, "the reply");
        let got = fields
            .id()
            .map_err(|e| format!("{e}: received {}", quoted()))?;
        if got != id {
            return Err(format!(
                "a reply to request {got}, while waiting for the reply to request {id} ({expected}): received {}",
                quoted()
            ));
        }
        let kind = fields
            .text("type")
            .map_err(|e| format!("{e}: received {}", quoted()))?;
        let read = |fields: &mut Fields| -> Result<Reply, String> {
            let reply = match kind.as_str() {
                "error" => Reply::Error {
                    message: fields.text("message")?,
                },
                _ if kind != expected => {
                    return Err(format!("a `{kind}` reply to a `{expected}` request"))
                }
                "hello" => {
                    // The version first: another version's fields are not this one's to judge.
                    let protocol = fields.unsigned("protocol")?;
                    if !(BASE_PROTOCOL..=PROTOCOL_VERSION).contains(&protocol) {
                        return Err(format!(
                            "the robot speaks protocol version {protocol}, this engine versions \
                             {BASE_PROTOCOL} to {PROTOCOL_VERSION}; use an adapter and an engine that agree"
                        ));
                    }
                    Reply::Hello {
                        protocol,
                        robot: fields.text("robot")?,
                        joints: fields.joints("joints")?,
                    }
                }
                "reset" => Reply::Reset {
                    positions: fields.numbers("positions")?,
                },
                "state" => Reply::State {
                    positions: fields.numbers("positions")?,
                },
                "actuate" => Reply::Actuate(Actuated {
                    joint: fields.unsigned("joint")? as usize,
                    locked: fields.optional_bool("locked")?,
                    positions: fields.numbers("positions")?,
                    failed_phase: fields.phase("failed_phase")?,
                    seconds: fields.number("seconds")?,
                }),
                "bye" => Reply::Bye,
                other => return Err(format!("unknown reply type {other:?}")),
            };
            fields.finish()?;
            Ok(reply)
        };
        read(&mut fields).map_err(|e| format!("{e}: received {}", quoted()))
    }
}

/// A joint as the protocol writes it: name, kind, limits `[lo, hi]`, location `[x, y(, z)]`,
/// open limit `"lo"`/`"hi"`.
pub(crate) fn joint_to_json(joint: &JointInfo) -> Value {
    json!({
        "name": joint.name,
        "kind": joint.kind.name(),
        "limits": [joint.limits.0, joint.limits.1],
        "location": joint.location.coordinates(),
        "open": joint.open.name(),
    })
}

/// Reads one joint of a description (`at` names it in errors).
pub(crate) fn joint_from_json(value: &Value, at: &str) -> Result<JointInfo, String> {
    let Value::Object(map) = value else {
        return Err(format!("{at} must be an object, not {value}"));
    };
    let mut fields = Fields::new(map.clone(), at);
    let name = fields.text("name")?;
    if name.trim().is_empty() {
        return Err(format!("{at}: `name` is empty; give every joint a name"));
    }
    let kind = match fields.text("kind")?.as_str() {
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        other => {
            return Err(format!(
                "{at}: `kind` {other:?} is neither \"revolute\" (degrees) nor \"prismatic\" (millimetres)"
            ))
        }
    };
    let limits = fields.numbers("limits")?;
    let [lo, hi] = limits[..] else {
        return Err(format!(
            "{at}: `limits` must be [lo, hi], got {} numbers",
            limits.len()
        ));
    };
    if lo >= hi {
        return Err(format!("{at}: `limits` [{lo}, {hi}]: lo must be below hi"));
    }
    let coordinates = fields.numbers("location")?;
    let location = Location::from_coordinates(&coordinates).ok_or_else(|| {
        format!(
            "{at}: `location` must be [x, y] or [x, y, z], got {} numbers",
            coordinates.len()
        )
    })?;
    let open = match fields.text("open")?.as_str() {
        "lo" => Limit::Lo,
        "hi" => Limit::Hi,
        other => {
            return Err(format!(
                "{at}: `open` {other:?} is neither \"lo\" nor \"hi\""
            ))
        }
    };
    fields.finish()?;
    Ok(JointInfo {
        name,
        kind,
        location,
        limits: (lo, hi),
        open,
    })
}

/// The line as a JSON object, every object in it with distinct keys.
fn object(line: &str) -> Result<Map<String, Value>, String> {
    match strict_json(line) {
        Ok(Value::Object(map)) => Ok(map),
        Ok(other) => Err(format!(
            "a line that is not a JSON object ({}): received {}",
            kind_of(&other),
            quote(line)
        )),
        Err(e) => Err(format!(
            "a line that is not JSON ({e}): received {}",
            quote(line)
        )),
    }
}

/// Reads one JSON text, refusing an object that names a key twice: serde_json's `Value` keeps
/// the last of repeated keys, and `{"type":"actuate","joint":0,"joint":1}` must not quietly mean
/// joint 1. Nesting is bounded by serde_json's recursion limit (128), so no input overflows the
/// stack.
pub(crate) fn strict_json(text: &str) -> Result<Value, serde_json::Error> {
    let mut reader = serde_json::Deserializer::from_str(text);
    let Strict(value) = Strict::deserialize(&mut reader)?;
    reader.end()?;
    Ok(value)
}

/// A JSON value read with [`strict_json`]'s rule.
struct Strict(Value);

impl<'de> Deserialize<'de> for Strict {
    fn deserialize<D: Deserializer<'de>>(reader: D) -> Result<Strict, D::Error> {
        reader.deserialize_any(StrictVisitor)
    }
}

struct StrictVisitor;

impl<'de> Visitor<'de> for StrictVisitor {
    type Value = Strict;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, b: bool) -> Result<Strict, E> {
        Ok(Strict(Value::Bool(b)))
    }
    fn visit_i64<E>(self, n: i64) -> Result<Strict, E> {
        Ok(Strict(Value::from(n)))
    }
    fn visit_u64<E>(self, n: u64) -> Result<Strict, E> {
        Ok(Strict(Value::from(n)))
    }
    fn visit_f64<E>(self, x: f64) -> Result<Strict, E> {
        Ok(Strict(Value::from(x)))
    }
    fn visit_str<E>(self, text: &str) -> Result<Strict, E> {
        Ok(Strict(Value::String(text.to_string())))
    }
    fn visit_string<E>(self, text: String) -> Result<Strict, E> {
        Ok(Strict(Value::String(text)))
    }
    fn visit_unit<E>(self) -> Result<Strict, E> {
        Ok(Strict(Value::Null))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut items: A) -> Result<Strict, A::Error> {
        let mut out = Vec::new();
        while let Some(Strict(item)) = items.next_element()? {
            out.push(item);
        }
        Ok(Strict(Value::Array(out)))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut entries: A) -> Result<Strict, A::Error> {
        let mut out = Map::new();
        while let Some(key) = entries.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(A::Error::custom(format!(
                    "the key `{key}` appears twice in one object; write it once"
                )));
            }
            let Strict(value) = entries.next_value()?;
            out.insert(key, value);
        }
        Ok(Strict(Value::Object(out)))
    }
}

/// The line, shortened, in backquotes, for messages.
pub(crate) fn quote(line: &str) -> String {
    let line = line.trim_end();
    if line.chars().count() > QUOTED_CHARS {
        let cut: String = line.chars().take(QUOTED_CHARS).collect();
        format!("`{cut}…`")
    } else {
        format!("`{line}`")
    }
}

fn kind_of(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The fields of one message, taken one by one; [`Fields::finish`] refuses any left over.
struct Fields {
    map: Map<String, Value>,
    what: String,
}

impl Fields {
    fn new(map: Map<String, Value>, what: &str) -> Fields {
        Fields {
            map,
            what: what.to_string(),
        }
    }

    fn take(&mut self, key: &str) -> Result<Value, String> {
        self.map
            .remove(key)
            .ok_or_else(|| format!("{}: missing field `{key}`", self.what))
    }

    fn wrong(&self, key: &str, wanted: &str, got: &Value) -> String {
        format!("{}: field `{key}` must be {wanted}, not {got}", self.what)
    }

    fn id(&mut self) -> Result<u64, String> {
        self.unsigned("id")
    }

    fn unsigned(&mut self, key: &str) -> Result<u64, String> {
        let v = self.take(key)?;
        v.as_u64()
            .ok_or_else(|| self.wrong(key, "a whole number ≥ 0", &v))
    }

    fn optional_unsigned(&mut self, key: &str) -> Result<Option<u64>, String> {
        match self.map.remove(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_u64()
                .map(Some)
                .ok_or_else(|| self.wrong(key, "a whole number ≥ 0 or null", &v)),
        }
    }

    fn text(&mut self, key: &str) -> Result<String, String> {
        let v = self.take(key)?;
        v.as_str()
            .map(str::to_string)
            .ok_or_else(|| self.wrong(key, "a string", &v))
    }

    fn optional_bool(&mut self, key: &str) -> Result<Option<bool>, String> {
        match self.take(key)? {
            Value::Null => Ok(None),
            Value::Bool(b) => Ok(Some(b)),
            v => Err(self.wrong(key, "true, false or null", &v)),
        }
    }

    fn number(&mut self, key: &str) -> Result<f64, String> {
        let v = self.take(key)?;
        v.as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| self.wrong(key, "a number", &v))
    }

    fn numbers(&mut self, key: &str) -> Result<Vec<f64>, String> {
        let v = self.take(key)?;
        let Value::Array(items) = &v else {
            return Err(self.wrong(key, "an array of numbers", &v));
        };
        items
            .iter()
            .map(|x| x.as_f64().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| self.wrong(key, "an array of numbers", &v))
    }

    fn phase(&mut self, key: &str) -> Result<Option<Phase>, String> {
        match self.take(key)? {
            Value::Null => Ok(None),
            Value::String(name) => Phase::ALL
                .into_iter()
                .find(|p| p.name() == name)
                .map(Some)
                .ok_or_else(|| {
                    format!(
                        "{}: field `{key}` {name:?} is not a phase (approach, grasp, actuate, release, retract) nor null",
                        self.what
                    )
                }),
            v => Err(self.wrong(key, "a phase name or null", &v)),
        }
    }

    fn joints(&mut self, key: &str) -> Result<Vec<JointInfo>, String> {
        let v = self.take(key)?;
        let Value::Array(items) = &v else {
            return Err(self.wrong(key, "an array of joints", &v));
        };
        if items.is_empty() || items.len() > MAX_JOINTS {
            return Err(format!(
                "{}: {} joints described; a robot has 1 to {MAX_JOINTS}",
                self.what,
                items.len()
            ));
        }
        let joints = items
            .iter()
            .enumerate()
            .map(|(j, item)| joint_from_json(item, &format!("joint {j}")))
            .collect::<Result<Vec<_>, _>>()?;
        for (j, joint) in joints.iter().enumerate() {
            if let Some(k) = joints[..j].iter().position(|o| o.name == joint.name) {
                return Err(format!(
                    "joints {k} and {j} are both named {:?}; joint names must be unique",
                    joint.name
                ));
            }
        }
        Ok(joints)
    }

    fn finish(&self) -> Result<(), String> {
        match self.map.keys().next() {
            None => Ok(()),
            Some(key) => Err(format!(
                "{}: unknown field `{key}` (protocol {PROTOCOL_VERSION}; see docs/robot-protocol.md)",
                self.what
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn door() -> JointInfo {
        JointInfo {
            name: "door".into(),
            kind: JointKind::Revolute,
            location: Location::planar(1.0, 2.5),
            limits: (0.0, 90.0),
            open: Limit::Hi,
        }
    }

    #[test]
    fn a_key_named_twice_is_refused_at_any_depth() {
        let (id, e) = Request::parse(r#"{"id":3,"type":"actuate","joint":0,"joint":1}"#)
            .expect_err("a repeated key is not the last one winning");
        assert_eq!(id, None);
        assert!(e.contains("the key `joint` appears twice"), "{e}");
        let hello = r#"{"id":0,"type":"hello","protocol":1,"robot":"r","joints":[{"name":"a","name":"b","kind":"revolute","limits":[0,1],"location":[0,0],"open":"hi"}]}"#;
        let e = Reply::parse(hello, 0, "hello").unwrap_err();
        assert!(e.contains("the key `name` appears twice"), "{e}");
        // The same keys once each are fine.
        assert_eq!(
            Request::parse(r#"{"id":3,"type":"actuate","joint":1}"#),
            Ok((3, Request::Actuate { joint: 1 }))
        );
    }

    #[test]
    fn deep_or_odd_json_is_an_error_not_a_crash() {
        let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
        let e = Request::parse(&deep).unwrap_err().1;
        assert!(e.contains("not JSON"), "{e}");
        let deep_object = format!(r#"{{"id":1,"type":"bye","x":{}"#, "[".repeat(100_000));
        assert!(Request::parse(&deep_object).is_err());
        for odd in ["", "{", "nul", "\"\\ud800\"", "1e999", "{} {}"] {
            assert!(Request::parse(odd).is_err(), "{odd:?} is refused");
        }
    }

    #[test]
    fn requests_round_trip() {
        for request in [
            Request::Hello { protocol: 1 },
            Request::Reset {
                seed: Some(u64::MAX),
            },
            Request::Reset { seed: None },
            Request::Actuate { joint: 3 },
            Request::State,
            Request::Bye,
        ] {
            assert_eq!(Request::parse(&request.to_line(7)), Ok((7, request)));
        }
    }

    #[test]
    fn replies_round_trip_with_exact_floats() {
        let replies = [
            Reply::Hello {
                protocol: 1,
                robot: "sim".into(),
                joints: vec![door()],
            },
            Reply::Reset {
                positions: vec![0.1 + 0.2, 1e-300, -5.0],
            },
            Reply::Actuate(Actuated {
                joint: 0,
                locked: None,
                positions: vec![std::f64::consts::PI],
                failed_phase: Some(Phase::Grasp),
                seconds: 0.25,
            }),
            Reply::State {
                positions: vec![90.0, 1.0 / 3.0],
            },
            Reply::Bye,
            Reply::Error {
                message: "arm e-stopped".into(),
            },
        ];
        for reply in replies {
            let kind = match &reply {
                Reply::Hello { .. } => "hello",
                Reply::Reset { .. } => "reset",
                Reply::Actuate(_) => "actuate",
                Reply::State { .. } => "state",
                Reply::Bye | Reply::Error { .. } => "bye",
            };
            assert_eq!(Reply::parse(&reply.to_line(4), 4, kind), Ok(reply));
        }
    }

    #[test]
    fn refuses_what_it_does_not_know() {
        let unknown = r#"{"id":1,"type":"bye","extra":true}"#;
        let err = Reply::parse(unknown, 1, "bye").unwrap_err();
        assert!(
            err.contains("unknown field `extra`") && err.contains(unknown),
            "{err}"
        );
        let wrong_id = Reply::parse(r#"{"id":2,"type":"bye"}"#, 1, "bye").unwrap_err();
        assert!(wrong_id.contains("reply to request 2") && wrong_id.contains("request 1"));
        let garbage = Reply::parse("hello?", 1, "bye").unwrap_err();
        assert!(
            garbage.contains("not JSON") && garbage.contains("`hello?`"),
            "{garbage}"
        );
        let wrong_type = Reply::parse(r#"{"id":1,"type":"reset","positions":[]}"#, 1, "bye");
        assert!(wrong_type
            .unwrap_err()
            .contains("a `reset` reply to a `bye` request"));
        let phase = r#"{"id":1,"type":"actuate","joint":0,"locked":null,"positions":[1],"failed_phase":"wiggle","seconds":0}"#;
        assert!(Reply::parse(phase, 1, "actuate")
            .unwrap_err()
            .contains("\"wiggle\" is not a phase"));
        let (id, err) = Request::parse(r#"{"id":5,"type":"dance"}"#).unwrap_err();
        assert_eq!(id, Some(5));
        assert!(err.contains("unknown request type \"dance\""));
    }

    #[test]
    fn descriptions_are_checked() {
        let reply = |joints: &str| {
            Reply::parse(
                &format!(r#"{{"id":0,"type":"hello","protocol":1,"robot":"r","joints":{joints}}}"#),
                0,
                "hello",
            )
        };
        let ok =
            r#"{"name":"a","kind":"prismatic","limits":[0,40],"location":[0,0,1],"open":"lo"}"#;
        assert!(reply(&format!("[{ok}]")).is_ok());
        assert!(reply("[]").unwrap_err().contains("0 joints described"));
        assert!(reply(&format!("[{ok},{ok}]"))
            .unwrap_err()
            .contains("both named \"a\""));
        let backwards = ok.replace("[0,40]", "[40,0]");
        assert!(reply(&format!("[{backwards}]"))
            .unwrap_err()
            .contains("lo must be below hi"));
        let flat = ok.replace("[0,0,1]", "[0]");
        assert!(reply(&format!("[{flat}]"))
            .unwrap_err()
            .contains("`location` must be [x, y] or [x, y, z]"));
    }
}
