//! Recorded behaviour: what a subject (an animal, a person, a robot) did at a lockbox, read from
//! the CSV format of docs/recorded-format.md and checked against a layout.
//!
//! The reader is strict because a fit is only as good as its data: every joint name is checked
//! against the layout, every row must agree with the configuration the earlier rows imply, and a
//! row that contradicts itself or the layout is an error naming the file and line — never
//! skipped. The configuration is derived, not trusted: the box starts in the layout's initial
//! configuration and a joint that moved flips its bit (docs/model.md §1); an optional `config`
//! or `position` column is checked against that derivation.

use std::collections::HashSet;
use std::fmt;
use std::path::Path;

use crate::config::Config;
use crate::layout::Layout;
use crate::recording::Recording;

/// One recorded action.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedStep {
    /// The joint actuated.
    pub joint: usize,
    /// Whether it moved (reached its other limit); `false` = it did not move (locked).
    pub moved: bool,
    /// The configuration before the action, derived from the rows before.
    pub config_before: Config,
    /// The joint's position after the action, when recorded.
    pub position: Option<f64>,
    /// The time stamp, when recorded (any unit; non-decreasing within a trial).
    pub time: Option<f64>,
    /// The line of the data file the row came from (1-based; 0 for data not from a file).
    pub line: usize,
}

/// One recorded trial: a subject's consecutive actions at the box, from its initial
/// configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedTrial {
    /// The subject.
    pub subject: String,
    /// The trial (or session) id, unique per subject.
    pub trial: String,
    /// The configuration the trial starts in.
    pub start: Config,
    /// The actions, step 0 first.
    pub steps: Vec<RecordedStep>,
}

impl RecordedTrial {
    /// A trial from a list of `(joint, moved)` choices starting at `start`, the configuration
    /// derived as the reader derives it (for simulated data).
    pub fn from_choices(
        subject: &str,
        trial: &str,
        start: Config,
        choices: &[(usize, bool)],
    ) -> RecordedTrial {
        let mut config = start.clone();
        let mut steps = Vec::with_capacity(choices.len());
        for &(joint, moved) in choices {
            steps.push(RecordedStep {
                joint,
                moved,
                config_before: config.clone(),
                position: None,
                time: None,
                line: 0,
            });
            if moved {
                config = config.flipped(joint);
            }
        }
        RecordedTrial {
            subject: subject.to_string(),
            trial: trial.to_string(),
            start,
            steps,
        }
    }

    /// A robot recording from the bridge (`Recording::load`) as a recorded trial: each action's
    /// joint, whether it moved and its configuration before. Actions whose phase failed give no
    /// locking observation and are left out; the configuration is the recording's own.
    pub fn from_recording(recording: &Recording, subject: &str, trial: &str) -> RecordedTrial {
        let start = recording
            .actions
            .first()
            .map(|o| o.config_before.clone())
            .unwrap_or_else(|| Config::from_open(std::iter::empty()));
        let steps = recording
            .actions
            .iter()
            .filter(|o| o.perceived_locked.is_some())
            .map(|o| RecordedStep {
                joint: o.joint,
                moved: o.perceived_locked == Some(false),
                config_before: o.config_before.clone(),
                position: o.positions_after.get(o.joint).copied(),
                time: None,
                line: 0,
            })
            .collect();
        RecordedTrial {
            subject: subject.to_string(),
            trial: trial.to_string(),
            start,
            steps,
        }
    }
}

/// A recorded data set: its trials in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedData {
    /// Where it came from, for messages.
    pub source: String,
    /// The trials.
    pub trials: Vec<RecordedTrial>,
}

impl RecordedData {
    /// The subjects, in order of first appearance.
    pub fn subjects(&self) -> Vec<String> {
        let mut seen = HashSet::new();
        let mut out = Vec::new();
        for t in &self.trials {
            if seen.insert(t.subject.clone()) {
                out.push(t.subject.clone());
            }
        }
        out
    }

    /// Removes the subjects without a single action (a recording of a reset only, say) and
    /// names them: they carry no choice to fit, and a fit of nothing has no likelihood.
    pub fn drop_empty_subjects(&mut self) -> Vec<String> {
        let empty: Vec<String> = self
            .subjects()
            .into_iter()
            .filter(|s| {
                self.trials
                    .iter()
                    .filter(|t| t.subject == *s)
                    .all(|t| t.steps.is_empty())
            })
            .collect();
        self.trials.retain(|t| !empty.contains(&t.subject));
        empty
    }

    /// The number of recorded choices.
    pub fn n_choices(&self) -> usize {
        self.trials.iter().map(|t| t.steps.len()).sum()
    }

    /// Reads `path` against `layout`.
    pub fn load(path: &Path, layout: &Layout) -> Result<RecordedData, RecordedError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| RecordedError {
            source: source.clone(),
            line: 0,
            message: format!("cannot read the file: {e}"),
        })?;
        RecordedData::parse(&text, &source, layout)
    }

    /// Parses CSV `text` (named `source` in messages) against `layout`.
    pub fn parse(text: &str, source: &str, layout: &Layout) -> Result<RecordedData, RecordedError> {
        Parser::new(source, layout).parse(text)
    }

    /// The data as CSV in the documented format (with a `config` column), one comment line
    /// `# <comment>` first when given.
    pub fn to_csv(&self, layout: &Layout, comment: Option<&str>) -> String {
        let names = layout.names();
        let n = layout.n_joints();
        let mut out = String::new();
        if let Some(c) = comment {
            for line in c.lines() {
                out.push_str(&format!("# {line}\n"));
            }
        }
        out.push_str("subject,trial,step,joint,outcome,config\n");
        for t in &self.trials {
            for (k, s) in t.steps.iter().enumerate() {
                out.push_str(&format!(
                    "{},{},{},{},{},{}\n",
                    t.subject,
                    t.trial,
                    k,
                    names[s.joint],
                    if s.moved { "moved" } else { "locked" },
                    s.config_before.to_bits(n)
                ));
            }
        }
        out
    }
}

/// A problem with a data file: `file:line: message`.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedError {
    /// The file.
    pub source: String,
    /// The line (0 when the problem is the whole file).
    pub line: usize,
    /// What is wrong and what to do.
    pub message: String,
}

impl fmt::Display for RecordedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.source, self.message)
        } else {
            write!(f, "{}:{}: {}", self.source, self.line, self.message)
        }
    }
}

impl std::error::Error for RecordedError {}

/// Where each column is.
struct Columns {
    subject: usize,
    trial: usize,
    step: usize,
    joint: usize,
    outcome: usize,
    position: Option<usize>,
    time: Option<usize>,
    config: Option<usize>,
}

const REQUIRED: [&str; 5] = ["subject", "trial", "step", "joint", "outcome"];
const OPTIONAL: [&str; 3] = ["position", "time", "config"];

struct Parser<'a> {
    source: &'a str,
    layout: &'a Layout,
}

impl<'a> Parser<'a> {
    fn new(source: &'a str, layout: &'a Layout) -> Parser<'a> {
        Parser { source, layout }
    }

    fn error(&self, line: usize, message: String) -> RecordedError {
        RecordedError {
            source: self.source.to_string(),
            line,
            message,
        }
    }

    fn columns(&self, header: &csv::StringRecord, line: usize) -> Result<Columns, RecordedError> {
        let find = |name: &str| header.iter().position(|h| h.trim() == name);
        for h in header.iter() {
            let h = h.trim();
            if !REQUIRED.contains(&h) && !OPTIONAL.contains(&h) {
                return Err(self.error(
                    line,
                    format!(
                        "unknown column {h:?}; the columns are {} and optionally {} \
                         (docs/recorded-format.md)",
                        REQUIRED.join(", "),
                        OPTIONAL.join(", ")
                    ),
                ));
            }
        }
        let need = |name: &str| {
            find(name).ok_or_else(|| {
                self.error(
                    line,
                    format!(
                        "the header has no {name:?} column; the columns are {} and optionally {}",
                        REQUIRED.join(", "),
                        OPTIONAL.join(", ")
                    ),
                )
            })
        };
        Ok(Columns {
            subject: need("subject")?,
            trial: need("trial")?,
            step: need("step")?,
            joint: need("joint")?,
            outcome: need("outcome")?,
            position: find("position"),
            time: find("time"),
            config: find("config"),
        })
    }

    fn joint(&self, field: &str, line: usize) -> Result<usize, RecordedError> {
        let n = self.layout.n_joints();
        if let Some(j) = self.layout.joint_index(field) {
            return Ok(j);
        }
        if let Ok(j) = field.parse::<usize>() {
            if j < n {
                return Ok(j);
            }
            return Err(self.error(
                line,
                format!(
                    "joint index {j} is out of range: the layout has joints 0 … {}",
                    n - 1
                ),
            ));
        }
        Err(self.error(
            line,
            format!(
                "no joint {field:?} in layout {:?}; its joints are {}",
                self.layout.name(),
                self.layout.names().join(", ")
            ),
        ))
    }

    fn parse(&self, text: &str) -> Result<RecordedData, RecordedError> {
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .has_headers(false)
            .flexible(true)
            .from_reader(text.as_bytes());
        let mut records = reader.records();
        let n = self.layout.n_joints();
        let mut columns: Option<Columns> = None;
        let mut trials: Vec<RecordedTrial> = Vec::new();
        let mut seen: HashSet<(String, String)> = HashSet::new();
        let mut config = self.layout.initial_config();
        let mut last_time: Option<f64> = None;
        let mut width = 0;
        for record in &mut records {
            let record = record.map_err(|e| {
                let line = e.position().map(|p| p.line() as usize).unwrap_or(0);
                self.error(line, format!("not valid CSV: {e}"))
            })?;
            let line = record.position().map(|p| p.line() as usize).unwrap_or(0);
            if record.iter().all(|f| f.trim().is_empty()) {
                continue;
            }
            let Some(cols) = &columns else {
                columns = Some(self.columns(&record, line)?);
                width = record.len();
                continue;
            };
            if record.len() != width {
                return Err(self.error(
                    line,
                    format!("{} fields, but the header has {width}", record.len()),
                ));
            }
            let field = |i: usize| record.get(i).unwrap_or("").trim();
            let subject = field(cols.subject);
            let trial = field(cols.trial);
            if subject.is_empty() || trial.is_empty() {
                return Err(self.error(line, "subject and trial must not be empty".into()));
            }
            let step: usize = field(cols.step).parse().map_err(|_| {
                self.error(
                    line,
                    format!("step {:?} is not a whole number ≥ 0", field(cols.step)),
                )
            })?;
            let same_trial = trials
                .last()
                .is_some_and(|t| t.subject == subject && t.trial == trial);
            if !same_trial {
                if !seen.insert((subject.to_string(), trial.to_string())) {
                    return Err(self.error(
                        line,
                        format!(
                            "subject {subject:?} trial {trial:?} appeared earlier and again here; \
                             keep each trial's rows together, in step order"
                        ),
                    ));
                }
                config = self.layout.initial_config();
                last_time = None;
                trials.push(RecordedTrial {
                    subject: subject.to_string(),
                    trial: trial.to_string(),
                    start: config.clone(),
                    steps: Vec::new(),
                });
            }
            let current = trials.last_mut().expect("pushed above");
            let expected = current.steps.len();
            if step != expected {
                return Err(self.error(
                    line,
                    format!(
                        "step {step} out of order: subject {subject:?} trial {trial:?} expects \
                         step {expected} here (steps count 0, 1, 2, … without gaps)"
                    ),
                ));
            }
            let joint = self.joint(field(cols.joint), line)?;
            let moved = match field(cols.outcome) {
                "moved" => true,
                "locked" | "not_moved" => false,
                other => {
                    return Err(self.error(
                        line,
                        format!("outcome {other:?}: write moved, or locked (did not move)"),
                    ))
                }
            };
            if let Some(c) = cols.config {
                let text = field(c);
                if !text.is_empty() {
                    let want = config.to_bits(n);
                    // `0100`, or `c0100` as a results file spells it (lockbox_results::codec).
                    let bits = lockbox_results::codec::config_bits(text).unwrap_or(text);
                    if bits.len() != n || bits.chars().any(|ch| ch != '0' && ch != '1') {
                        return Err(self.error(
                            line,
                            format!(
                                "config {text:?} is not {n} digits 0/1 (one per joint, in layout \
                                 order, 1 = open), optionally after a `c` (`c0100`)"
                            ),
                        ));
                    }
                    if bits != want {
                        return Err(self.error(
                            line,
                            format!(
                                "config {bits} contradicts the earlier rows, which leave the box \
                                 at {want} (from the layout's initial configuration, each moved \
                                 joint flipping its bit)"
                            ),
                        ));
                    }
                }
            }
            let after = if moved {
                config.flipped(joint)
            } else {
                config.clone()
            };
            let position =
                match cols.position.map(field).filter(|s| !s.is_empty()) {
                    None => None,
                    Some(s) => {
                        let q: f64 =
                            s.parse()
                                .ok()
                                .filter(|q: &f64| q.is_finite())
                                .ok_or_else(|| {
                                    self.error(line, format!("position {s:?} is not a number"))
                                })?;
                        let info = &self.layout.joints()[joint].info;
                        let (lo, hi) = info.limits;
                        if q < lo || q > hi {
                            return Err(self.error(
                                line,
                                format!(
                                    "position {q} lies outside joint {}'s range [{lo}, {hi}]",
                                    info.name
                                ),
                            ));
                        }
                        if info.is_open_at(q) != after.is_open(joint) {
                            return Err(self.error(
                                line,
                                format!(
                                "position {q} of joint {} contradicts the outcome: it {} and so \
                                 should be {} after the action",
                                info.name,
                                if moved { "moved" } else { "did not move" },
                                if after.is_open(joint) { "open" } else { "closed" }
                            ),
                            ));
                        }
                        Some(q)
                    }
                };
            let time = match cols.time.map(field).filter(|s| !s.is_empty()) {
                None => None,
                Some(s) => {
                    let t: f64 = s
                        .parse()
                        .ok()
                        .filter(|t: &f64| t.is_finite())
                        .ok_or_else(|| self.error(line, format!("time {s:?} is not a number")))?;
                    if last_time.is_some_and(|l| t < l) {
                        return Err(
                            self.error(line, format!("time {t} is earlier than the step before's"))
                        );
                    }
                    last_time = Some(t);
                    Some(t)
                }
            };
            current.steps.push(RecordedStep {
                joint,
                moved,
                config_before: config.clone(),
                position,
                time,
                line,
            });
            config = after;
        }
        if columns.is_none() {
            return Err(self.error(0, "no header and no rows".into()));
        }
        if trials.is_empty() {
            return Err(self.error(0, "a header but no rows".into()));
        }
        Ok(RecordedData {
            source: self.source.to_string(),
            trials,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::robot_layout;

    fn err(text: &str) -> String {
        RecordedData::parse(text, "d.csv", &robot_layout())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn reads_names_indices_and_derives_configurations() {
        let text = "# a comment\nsubject,trial,step,joint,outcome,position,time\n\
                    a,1,0,door1,moved,90,0.5\na,1,1,1,moved,,1.0\na,1,2,door5,locked,0,\n\
                    b,1,0,slide2,locked,0,\n";
        let data = RecordedData::parse(text, "d.csv", &robot_layout()).unwrap();
        assert_eq!(data.trials.len(), 2);
        assert_eq!(data.subjects(), vec!["a", "b"]);
        let a = &data.trials[0];
        assert_eq!(a.steps[1].joint, 1);
        assert_eq!(a.steps[0].config_before.to_bits(5), "00000");
        assert_eq!(a.steps[1].config_before.to_bits(5), "10000");
        assert_eq!(a.steps[2].config_before.to_bits(5), "11000");
        assert!(!a.steps[2].moved);
        assert_eq!(a.steps[0].position, Some(90.0));
        assert_eq!(a.steps[2].line, 5);
        assert_eq!(data.n_choices(), 4);
    }

    #[test]
    fn to_csv_reads_back_identically() {
        let layout = robot_layout();
        let t = RecordedTrial::from_choices(
            "s",
            "1",
            layout.initial_config(),
            &[(0, true), (1, false), (0, true)],
        );
        let data = RecordedData {
            source: "x".into(),
            trials: vec![t],
        };
        let back =
            RecordedData::parse(&data.to_csv(&layout, Some("synthetic")), "x", &layout).unwrap();
        assert_eq!(back.trials[0].steps.len(), 3);
        for (a, b) in back.trials[0].steps.iter().zip(&data.trials[0].steps) {
            assert_eq!(
                (a.joint, a.moved, &a.config_before),
                (b.joint, b.moved, &b.config_before)
            );
        }
    }

    #[test]
    fn a_config_reads_bare_or_spelled_as_results_files_spell_it() {
        // door1 opens (joint 0), then slide2 (joint 1): the configurations before each action
        // are 00000, 10000, 11000, written bare or with the results files' prefix, mixed.
        let h = "subject,trial,step,joint,outcome,config\n";
        let text = format!(
            "{h}a,1,0,door1,moved,c00000\na,1,1,slide2,moved,10000\na,1,2,door5,locked,c11000\n"
        );
        let data = RecordedData::parse(&text, "d.csv", &robot_layout()).unwrap();
        let before: Vec<String> = data.trials[0]
            .steps
            .iter()
            .map(|s| s.config_before.to_bits(5))
            .collect();
        assert_eq!(before, ["00000", "10000", "11000"]);
        assert!(err(&format!("{h}a,1,0,door1,moved,c10000\n"))
            .starts_with("d.csv:2: config 10000 contradicts"));
        for bad in ["c0000", "x00000", "cc00000", "c"] {
            let e = err(&format!("{h}a,1,0,door1,moved,{bad}\n"));
            assert!(
                e.starts_with(&format!("d.csv:2: config \"{bad}\" is not 5 digits")),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn contradictions_are_errors_with_file_and_line() {
        let h = "subject,trial,step,joint,outcome,position,config\n";
        assert!(err(&format!("{h}a,1,0,lid,moved,,\n")).starts_with("d.csv:2: no joint \"lid\""));
        assert!(
            err(&format!("{h}a,1,0,door1,moved,,\na,1,2,door1,moved,,\n"))
                .starts_with("d.csv:3: step 2 out of order")
        );
        assert!(err(&format!("{h}a,1,1,door1,moved,,\n")).starts_with("d.csv:2: step 1"));
        // Moved, yet the position says it stayed closed.
        assert!(err(&format!("{h}a,1,0,door1,moved,0,\n"))
            .starts_with("d.csv:2: position 0 of joint door1 contradicts"));
        // The recorded configuration disagrees with what the rows before imply.
        assert!(err(&format!(
            "{h}a,1,0,door1,moved,,00000\na,1,1,door1,locked,,00000\n"
        ))
        .starts_with("d.csv:3: config 00000 contradicts"));
        assert!(err(&format!("{h}a,1,0,door1,opened,,\n")).starts_with("d.csv:2: outcome"));
        assert!(err(&format!("{h}a,1,0,9,moved,,\n")).starts_with("d.csv:2: joint index 9"));
        assert!(err(&format!(
            "{h}a,1,0,door1,moved,,\nb,1,0,door1,moved,,\na,1,1,door1,moved,,\n"
        ))
        .starts_with("d.csv:4: subject \"a\" trial \"1\" appeared earlier"));
        assert!(
            err("subject,trial,step,joint\n").starts_with("d.csv:1: the header has no \"outcome\"")
        );
        assert!(err("subject,trial,step,joint,outcome,colour\n").contains("unknown column"));
        assert!(err(
            "subject,trial,step,joint,outcome,time\na,1,0,door1,moved,2\na,1,1,door1,moved,1\n"
        )
        .starts_with("d.csv:3: time 1 is earlier"));
    }

    #[test]
    fn a_robot_recording_becomes_a_recorded_trial_step_by_step() {
        use crate::recording::{Recorder, Recording, TrialInfo};
        use crate::rng::rng_from_seed;
        use crate::robot::Robot;
        use crate::sim::SimRobot;

        let layout = robot_layout();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.jsonl");
        let info = TrialInfo {
            lockbox: "robot".into(),
            family: "robot".into(),
            layout: None,
            prior: "uniform".into(),
            prior_params: serde_json::Map::new(),
            prior_label: "uniform".into(),
            strategy: "random".into(),
            role: lockbox_results::Role::Strategy,
            goals: layout.goals().to_vec(),
            steps: 6,
            alpha: 0.1,
            parents: 1,
            sim_seed: 4,
            seed: 5,
            trial: 0,
            model: None,
            model_label: None,
            spec: None,
        };
        let mut sim = SimRobot::new(&layout, rng_from_seed(4));
        {
            let mut recorder =
                Recorder::create(&path, &mut sim, "in-process", "sim", &info).unwrap();
            recorder.reset(Some(4)).unwrap();
            // door1 opens (moved), slide2 then moves, door1 again, the lid (locked at first).
            for joint in [0, 1, 0, 4, 2, 3] {
                recorder.actuate(joint).unwrap();
            }
            recorder.finish(None).unwrap();
        }
        let recording = Recording::load(&path).unwrap();
        let live = &recording.actions;
        let trial = RecordedTrial::from_recording(&recording, "robot-run", "1");
        assert_eq!(
            (trial.subject.as_str(), trial.trial.as_str()),
            ("robot-run", "1")
        );
        assert_eq!(trial.steps.len(), 6, "every action had a perception");
        assert_eq!(trial.start, live[0].config_before);
        for (step, obs) in trial.steps.iter().zip(live) {
            assert_eq!(step.joint, obs.joint);
            assert_eq!(step.moved, obs.perceived_locked == Some(false));
            assert_eq!(step.config_before, obs.config_before);
        }
        // The robot box's door1 is free at the start: the first action moves it.
        assert!(trial.steps[0].moved);
        assert_eq!(trial.steps[1].config_before.to_bits(5), "10000");
        // The converted trial passes the CSV reader's consistency checks unchanged.
        let data = RecordedData {
            source: "recording".into(),
            trials: vec![trial.clone()],
        };
        let back = RecordedData::parse(&data.to_csv(&layout, None), "r.csv", &layout).unwrap();
        let joints: Vec<(usize, bool)> = back.trials[0]
            .steps
            .iter()
            .map(|s| (s.joint, s.moved))
            .collect();
        let expected: Vec<(usize, bool)> = trial.steps.iter().map(|s| (s.joint, s.moved)).collect();
        assert_eq!(joints, expected);
    }
}
