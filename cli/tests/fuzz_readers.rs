//! Property tests over hostile input to the readers of robot facts and recorded behaviour: the
//! robot protocol in both directions (the engine reading any reply, a server reading any
//! line), recordings, the recorded-data CSV reader and the candidates file reader. Each case
//! asserts what must hold — a clear error that names the line (or key) and quotes or says what
//! was wrong, or a value that round-trips — not only that nothing panicked.
//!
//! The inputs are shipped files and real messages with random edits, and random bytes. The case
//! counts are fixed so that the file takes a few seconds in CI; `PROPTEST_CASES` raises them.

use std::sync::OnceLock;

use lockbox::bridge::protocol::{Reply, Request};
use lockbox::bridge::server::serve_session;
use lockbox::experiment::spec::LockboxSpec;
use lockbox::experiment::{run, TrialSpec, Watch};
use lockbox::fit::candidates_file;
use lockbox::recorded::RecordedData;
use lockbox::recording::{Recorder, Recording};
use lockbox::robot::{config_at, positions_fault};
use proptest::prelude::*;

mod common;
use common::{load_layout, repo};

/// One edit of a text, at a position taken modulo its length.
#[derive(Clone, Debug)]
enum Edit {
    /// Replace the character run at `at` (up to the next delimiter) with a nasty token.
    Token(usize, &'static str),
    /// Delete `len` bytes at `at`.
    Delete(usize, usize),
    /// Insert `text` at `at`.
    Insert(usize, String),
    /// Duplicate the line holding `at`.
    DuplicateLine(usize),
    /// Cut the text at `at` (a crash while writing).
    Truncate(usize),
}

/// Tokens that break readers: out-of-range numbers, wrong types, repeated keys.
const NASTY: &[&str] = &[
    "1e300",
    "-1e300",
    "NaN",
    "-1",
    "0",
    "1",
    "2",
    "99",
    "18446744073709551616",
    "null",
    "true",
    "\"\"",
    "\"x\"",
    "[]",
    "{}",
    "[1,2]",
    "0.5",
    "\"joint\":0,\"joint\":1",
    "-0",
    "1111111",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), prop::sample::select(NASTY)).prop_map(|(at, t)| Edit::Token(at, t)),
        (any::<usize>(), 1usize..12).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<usize>(), "[a-z0-9{}\\[\\]\",:. \\n\\\\-]{1,10}")
            .prop_map(|(at, s)| Edit::Insert(at, s)),
        any::<usize>().prop_map(Edit::DuplicateLine),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

/// The nearest character boundary at or below `at % (len + 1)`.
fn boundary(text: &str, at: usize) -> usize {
    let at = at % (text.len() + 1);
    (0..=at)
        .rev()
        .find(|&i| text.is_char_boundary(i))
        .unwrap_or(0)
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut text = text.to_string();
    for e in edits {
        match e {
            Edit::Token(at, token) => {
                let a = boundary(&text, *at);
                let end = text[a..]
                    .find([',', '}', ']', '\n'])
                    .map_or(text.len(), |i| a + i);
                text.replace_range(a..end, token);
            }
            Edit::Delete(at, len) => {
                let a = boundary(&text, *at);
                let b = boundary(&text, a + len).max(a);
                text.replace_range(a..b, "");
            }
            Edit::Insert(at, s) => {
                let a = boundary(&text, *at);
                text.insert_str(a, s);
            }
            Edit::DuplicateLine(at) => {
                let a = boundary(&text, *at);
                let start = text[..a].rfind('\n').map_or(0, |i| i + 1);
                let end = text[a..].find('\n').map_or(text.len(), |i| a + i + 1);
                let line = text[start..end].to_string();
                text.insert_str(start, &line);
            }
            Edit::Truncate(at) => {
                let a = boundary(&text, *at);
                text.truncate(a);
            }
        }
    }
    text
}

/// A valid line of each reply type, with its request's id and type.
fn valid_replies() -> Vec<(String, u64, &'static str)> {
    let hello = r#"{"id":0,"type":"hello","protocol":1,"robot":"r","joints":[{"name":"door","kind":"revolute","limits":[0.0,90.0],"location":[0.0,0.0],"open":"hi"},{"name":"slide","kind":"prismatic","limits":[0.0,40.0],"location":[1.0,0.5,2.0],"open":"lo"}]}"#;
    vec![
        (hello.to_string(), 0, "hello"),
        (r#"{"id":1,"type":"reset","positions":[0.0,40.0]}"#.into(), 1, "reset"),
        (
            r#"{"id":2,"type":"actuate","joint":0,"locked":false,"positions":[90.0,40.0],"failed_phase":null,"seconds":0.25}"#.into(),
            2,
            "actuate",
        ),
        (
            r#"{"id":3,"type":"actuate","joint":1,"locked":null,"positions":[90.0,40.0],"failed_phase":"grasp","seconds":1}"#.into(),
            3,
            "actuate",
        ),
        (r#"{"id":4,"type":"state","positions":[90.0,0.0]}"#.into(), 4, "state"),
        (r#"{"id":5,"type":"error","message":"arm e-stopped"}"#.into(), 5, "bye"),
        (r#"{"id":6,"type":"bye"}"#.into(), 6, "bye"),
    ]
}

/// A valid line of each request type.
const VALID_REQUESTS: &[&str] = &[
    r#"{"id":0,"type":"hello","protocol":2}"#,
    r#"{"id":1,"type":"reset","seed":3}"#,
    r#"{"id":2,"type":"actuate","joint":1}"#,
    r#"{"id":3,"type":"state"}"#,
    r#"{"id":4,"type":"actuate","joint":4}"#,
    r#"{"id":5,"type":"bye"}"#,
];

/// A recording with every kind of line a resumed trial has: a trial on the simulator that
/// stopped after action 5 and was resumed to its end (header, reset, actions, end, resume,
/// actions, end).
fn recording_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| {
        let layout = load_layout("robot.toml");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.jsonl");
        let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "random");
        spec.steps = 9;
        let mut sim = spec.sim_robot(&layout).unwrap();
        let info = spec.recording_info();
        let mut short = spec.clone();
        short.steps = 5;
        let mut recorder = Recorder::create(&path, &mut sim, "in-process", "sim", &info).unwrap();
        run(&short, &mut recorder, None, Watch::default()).unwrap();
        recorder.finish(Some("the arm faulted")).unwrap();
        let recording = Recording::load(&path).unwrap();
        let mut recorder = Recorder::append(&path, &mut sim, &recording).unwrap();
        lockbox::experiment::resume::resume(&recording, &mut recorder, None, Watch::default())
            .unwrap();
        recorder.finish(None).unwrap();
        std::fs::read_to_string(&path).unwrap()
    })
}

/// `message` begins `file:line:` with a line of the text (1 … its lines).
fn names_a_line(message: &str, file: &str, lines: usize) -> bool {
    message
        .strip_prefix(file)
        .and_then(|rest| rest.strip_prefix(':'))
        .and_then(|rest| rest.split(':').next())
        .and_then(|n| n.parse::<usize>().ok())
        .is_some_and(|n| (1..=lines.max(1)).contains(&n))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The engine reads any reply strictly: a reply it accepts is the one its line says (it
    /// round-trips), and a refusal quotes the line received.
    #[test]
    fn the_engine_reads_any_reply_as_what_it_says_or_quotes_it(
        which in 0usize..7,
        edits in prop::collection::vec(edit(), 0..3),
        noise in prop::option::of(any::<Vec<u8>>()),
    ) {
        let (line, id, kind) = valid_replies().swap_remove(which);
        let line = match noise {
            Some(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
            None => apply(&line, &edits),
        };
        match Reply::parse(&line, id, kind) {
            Ok(reply) => {
                let again = Reply::parse(&reply.to_line(id), id, kind);
                prop_assert_eq!(again, Ok(reply));
            }
            Err(e) => prop_assert!(e.contains("received `"), "{e} for {line:?}"),
        }
    }

    /// A server reads any bytes a client sends: every line that is not blank gets exactly one
    /// reply — a valid reply or an `error` with a message — until an accepted `bye`.
    #[test]
    fn a_server_answers_every_line_once_whatever_it_is(
        picks in prop::collection::vec((0usize..6, prop::collection::vec(edit(), 0..2)), 1..10),
        raw in prop::option::of(any::<Vec<u8>>()),
    ) {
        let mut input: Vec<u8> = Vec::new();
        for (which, edits) in &picks {
            input.extend(apply(VALID_REQUESTS[*which], edits).replace('\n', " ").as_bytes());
            input.push(b'\n');
        }
        if let Some(raw) = raw {
            input.extend(raw.iter().map(|&b| if b == b'\n' { b'x' } else { b }));
            input.push(b'\n');
        }
        let layout = load_layout("robot.toml");
        let mut sim = lockbox::sim::SimRobot::new(&layout, lockbox::rng::rng_from_seed(0));
        let mut out = Vec::new();
        serve_session(&mut sim, "sim", input.as_slice(), &mut out).unwrap();
        // The replies due: one per line that is not blank, up to an accepted bye.
        let mut due = 0;
        for line in input.split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
            match std::str::from_utf8(line) {
                Ok(text) if text.trim().is_empty() => continue,
                Ok(text) => {
                    due += 1;
                    if matches!(Request::parse(text), Ok((_, Request::Bye))) {
                        break;
                    }
                }
                Err(_) => due += 1,
            }
        }
        let replies: Vec<serde_json::Value> = String::from_utf8(out)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        prop_assert_eq!(replies.len(), due);
        for reply in &replies {
            let kind = reply["type"].as_str().unwrap_or("");
            prop_assert!(["hello", "reset", "actuate", "state", "bye", "error"].contains(&kind));
            if kind == "error" {
                prop_assert!(!reply["message"].as_str().unwrap_or("").is_empty());
            }
        }
    }

    /// An edited recording is read whole and self-consistent, or refused at a line of it.
    #[test]
    fn an_edited_recording_is_consistent_or_refused_at_its_line(
        edits in prop::collection::vec(edit(), 1..4),
    ) {
        let text = apply(recording_text(), &edits);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.jsonl");
        std::fs::write(&path, &text).unwrap();
        let shown = path.display().to_string();
        match Recording::load(&path) {
            Ok(recording) => {
                let joints = &recording.header.joints;
                let mut at = recording.start.as_ref().map(|s| s.positions.clone());
                for (i, a) in recording.actions.iter().enumerate() {
                    // Every recorded fact is one the protocol client would accept.
                    prop_assert!(positions_fault(joints, &a.positions_after).is_none());
                    prop_assert_eq!(&a.config_after, &config_at(joints, &a.positions_after));
                    if let Some((_, resumed)) = recording.resumes.iter().find(|(s, _)| *s == i) {
                        at = Some(resumed.clone());
                    }
                    prop_assert_eq!(Some(&a.positions_before), at.as_ref());
                    at = Some(a.positions_after.clone());
                }
                prop_assert!(recording.actions.len() <= text.lines().count());
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(names_a_line(&message, &shown, text.lines().count()), "{message}");
            }
        }
    }

    /// Edited recorded data (CSV) is read into trials that write back as the same data, or
    /// refused naming its line.
    #[test]
    fn edited_recorded_data_round_trips_or_is_refused_at_its_line(
        which in 0usize..2,
        edits in prop::collection::vec(edit(), 1..4),
    ) {
        let file = ["robot-expert.csv", "robot-maxce-uniform.csv"][which];
        let original = std::fs::read_to_string(repo().join("data/synthetic").join(file)).unwrap();
        let text = apply(&original, &edits);
        let layout = load_layout("robot.toml");
        match RecordedData::parse(&text, "data.csv", &layout) {
            Ok(data) => {
                // Written back and read again, the same trials (only the lines they came from
                // differ).
                let written = data.to_csv(&layout, None);
                let again = RecordedData::parse(&written, "again.csv", &layout);
                let facts = |data: RecordedData| {
                    let mut trials = data.trials;
                    trials.iter_mut().flat_map(|t| &mut t.steps).for_each(|s| s.line = 0);
                    trials
                };
                let same = again.map(facts) == Ok(facts(data));
                prop_assert!(same, "the data do not read back as written:\n{}", written);
            }
            Err(e) => {
                prop_assert_eq!(&e.source, "data.csv");
                prop_assert!(e.line <= text.lines().count(), "{e}");
                prop_assert!(!e.message.is_empty());
            }
        }
    }

    /// An edited candidates file gives candidates, or an error naming the file and the line
    /// (a TOML error) or the entry (`candidates[i]`) at fault.
    #[test]
    fn edited_candidates_files_give_candidates_or_say_where(
        edits in prop::collection::vec(edit(), 1..4),
    ) {
        let original =
            std::fs::read_to_string(repo().join("data/synthetic/candidates.toml")).unwrap();
        let text = apply(&original, &edits);
        match candidates_file::parse(&text, "candidates.toml") {
            Ok(candidates) => prop_assert!(!candidates.is_empty()),
            Err(e) => {
                let message = e.to_string();
                prop_assert!(message.starts_with("candidates.toml: "), "{message}");
                prop_assert!(
                    message.contains("line ") || message.contains("candidates[") || message.contains("no candidates"),
                    "{message}"
                );
            }
        }
    }
}

#[test]
fn the_edits_do_what_they_say() {
    assert_eq!(
        apply("{\"a\":12,\"b\":3}", &[Edit::Token(5, "1e300")]),
        "{\"a\":1e300,\"b\":3}"
    );
    assert_eq!(apply("ab\ncd\n", &[Edit::DuplicateLine(4)]), "ab\ncd\ncd\n");
    assert_eq!(apply("abcdef", &[Edit::Delete(1, 2)]), "adef");
    assert_eq!(apply("abcdef", &[Edit::Truncate(3)]), "abc");
    // The recording has every kind of line the reader knows.
    for event in ["reset", "actuate", "end", "resume"] {
        assert!(
            recording_text().contains(&format!("\"event\":\"{event}\"")),
            "{event}"
        );
    }
}
