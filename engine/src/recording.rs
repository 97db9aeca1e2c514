//! Recordings: every trial against a robot writes what happened as it goes, one JSON line per
//! event, so that a crash, a dropped connection or a Ctrl-C keeps everything done so far and
//! `lockbox replay` can recompute the belief and every metric from it.
//!
//! A recording is a header line (the robot, its description and the trial's settings) then one
//! line per reset, action, fault or stop, and an `end` line when the trial is over
//! (docs/robot-protocol.md, "Recordings"). [`Recorder`] wraps any [`Robot`] and writes them;
//! [`Recording::load`] reads them back and [`ReplayRobot`] plays them to a trial again.

use std::fs::File;
use std::io::{LineWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use thiserror::Error;

use crate::bridge::protocol::{joint_from_json, joint_to_json, strict_json};
use crate::config::Config;
use crate::robot::{
    config_at, motion_fault, positions_fault, JointInfo, KnowsTruth, Observation, Perception,
    Phase, Robot, RobotError, Start, Tracker, TrialRobot,
};

/// The recording format's version, the header's `recording` field.
pub(crate) const RECORDING_VERSION: u64 = 1;

/// Why a recording could not be written or read.
#[derive(Debug, Error)]
pub enum RecordingError {
    /// The file could not be created, written or read.
    #[error("{path}: {cause}")]
    Io {
        /// The recording.
        path: String,
        /// The operating system's reason.
        cause: std::io::Error,
    },
    /// A line is not what a recording holds.
    #[error("{path}:{line}: {message}")]
    Invalid {
        /// The recording.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// The settings of the recorded trial: what a replay needs to recompute it, and the names its
/// results rows carry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialInfo {
    /// The lockbox's name in results (the layout's, or the robot's without a layout).
    pub lockbox: String,
    /// Its family in results.
    pub family: String,
    /// The layout file the robot was checked against, if one was given (its truth measures).
    pub layout: Option<String>,
    /// The prior as given: a built-in name or a script path.
    pub prior: String,
    /// The prior script's parameters.
    pub prior_params: Map<String, Value>,
    /// The prior's label in results.
    pub prior_label: String,
    /// The strategy's label in results.
    pub strategy: String,
    /// `strategy` or `bound`.
    pub role: lockbox_results::Role,
    /// The goal joints.
    pub goals: Vec<usize>,
    /// Actions the trial was to take.
    pub steps: usize,
    /// α = β of the cells' Beta prior as the run set it (a model that sets its own α, as
    /// `study` does, overrides it: see `model`).
    pub alpha: f64,
    /// The belief's largest parent set (1: one locker or none; absent in older recordings).
    #[serde(default = "one_parent")]
    pub parents: usize,
    /// The robot's seed (sent with `reset`).
    pub sim_seed: u64,
    /// The strategy's seed.
    pub seed: u64,
    /// The trial's index in its sweep (0 for `lockbox run`).
    pub trial: usize,
    /// The belief model, as a preset and its settings (`exact`, `study`,
    /// `exact+likelihood=pseudo`), which `BeliefModel::parse` reads back; absent in recordings
    /// made before models were recorded, which were made under `exact`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// The `model` column of the trial's results rows, when it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_label: Option<String>,
    /// The whole trial specification (`experiment::TrialSpec`, as JSON): what a replay
    /// rebuilds the trial from. Absent in recordings made before specifications existed; they
    /// replay from the fields above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spec: Option<Value>,
}

fn one_parent() -> usize {
    1
}

/// `s` with every character but letters, digits and `-_.=` replaced by `_`: a name part of a
/// recording's file that any file system takes.
pub fn file_safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.=".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The first line of a recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Where the robot was (`tcp://…`, `exec:…`, or `in-process`).
    pub robot: String,
    /// The robot's own name (from its `hello`).
    pub robot_name: String,
    /// The robot's description.
    pub joints: Vec<JointInfo>,
    /// The trial's settings.
    pub trial: TrialInfo,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeader {
    recording: u64,
    robot: String,
    robot_name: String,
    joints: Vec<Value>,
    trial: TrialInfo,
}

/// One line after the header.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "lowercase", deny_unknown_fields)]
pub(crate) enum Event {
    /// The robot was reset.
    Reset {
        /// The seed sent.
        seed: Option<u64>,
        /// The starting configuration, joint 0 first (`1` = open).
        config: String,
        /// The starting positions.
        positions: Vec<f64>,
        /// Seconds the reset took, measured by the engine.
        wall_seconds: f64,
    },
    /// One action and what the robot perceived.
    Actuate {
        /// Actions before this one.
        step: usize,
        /// The joint actuated.
        joint: usize,
        /// Perceived locked or free; `null` when a phase failed.
        locked: Option<bool>,
        /// The phase that failed, if one did.
        failed_phase: Option<String>,
        /// Whether the joint's position changed.
        moved: bool,
        /// How far it moved.
        distance: f64,
        /// The configuration before, joint 0 first.
        config_before: String,
        /// The configuration after.
        config_after: String,
        /// Every position before.
        positions_before: Vec<f64>,
        /// Every position after.
        positions_after: Vec<f64>,
        /// Seconds the action took as the robot measured it (`null` if it does not say).
        seconds: Option<f64>,
        /// Seconds the call took, measured by the engine (round trip included).
        wall_seconds: f64,
        /// Whether a lock truly held the joint, when the robot knows (a simulator in process);
        /// absent otherwise.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        truly_locked: Option<bool>,
    },
    /// An interrupted trial resumes here: the robot, asked where its joints are (without a
    /// reset), put them where the recording had left them.
    Resume {
        /// Actions done before the resume.
        step: usize,
        /// Every joint's position, as the robot reported it.
        positions: Vec<f64>,
        /// Seconds the question took, measured by the engine.
        wall_seconds: f64,
    },
    /// The robot failed (a fault, a timeout, a lost connection): the trial stops here.
    Fault {
        /// Actions done before the fault.
        step: usize,
        /// What happened.
        message: String,
    },
    /// The run was stopped on request (Ctrl-C) before this step.
    Stopped {
        /// Actions done.
        step: usize,
    },
    /// The trial is over.
    End {
        /// Actions done.
        actions: usize,
        /// Why it ended early, if it did.
        error: Option<String>,
    },
}

/// A robot whose every reset and action is written to a recording as it happens. Each action is
/// written as the engine derives it ([`Tracker`]); the recorder forwards what its robot
/// perceived, and a simulator's truth when it was handed one knowing.
pub struct Recorder<'r> {
    robot: TrialRobot<'r>,
    /// Where the joints are, for the derived facts of each action's line.
    tracker: Tracker,
    out: LineWriter<File>,
    path: String,
    n: usize,
    actions: usize,
    stop: Option<&'r AtomicBool>,
    /// Whether nothing more is to be written (the `end` line, or an appending recorder before
    /// its `resume` marker).
    ended: bool,
    /// For an appending recorder before its `resume` marker: where the recording left the
    /// joints.
    resuming: Option<Vec<f64>>,
}

impl<'r> Recorder<'r> {
    /// Opens the recording of an interrupted trial at `path`, read as `recording`, to append
    /// its continuation: the next action is numbered after the recorded ones, and the robot's
    /// answer to [`Robot::state`] is written as the `resume` marker. A last line a crash cut off
    /// is removed first (it was never read as part of the recording).
    pub fn append(
        path: &Path,
        robot: impl Into<TrialRobot<'r>>,
        recording: &Recording,
    ) -> Result<Recorder<'r>, RecordingError> {
        let shown = path.display().to_string();
        let io = |cause| RecordingError::Io {
            path: shown.clone(),
            cause,
        };
        let bytes = std::fs::read(path).map_err(io)?;
        let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io)?;
        file.set_len(whole as u64).map_err(io)?;
        let mut file = file;
        std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0)).map_err(io)?;
        let mut tracker = Tracker::new(recording.header.joints.clone());
        tracker.place(recording.last_positions());
        Ok(Recorder {
            n: recording.header.joints.len(),
            robot: robot.into(),
            tracker,
            out: LineWriter::new(file),
            path: shown,
            actions: recording.actions.len(),
            stop: None,
            ended: true,
            resuming: Some(recording.last_positions().to_vec()),
        })
    }

    /// Creates the recording at `path` (replacing one there) and writes its header.
    pub fn create(
        path: &Path,
        robot: impl Into<TrialRobot<'r>>,
        address: &str,
        robot_name: &str,
        trial: &TrialInfo,
    ) -> Result<Recorder<'r>, RecordingError> {
        let shown = path.display().to_string();
        let file = File::create(path).map_err(|cause| RecordingError::Io {
            path: shown.clone(),
            cause,
        })?;
        let robot = robot.into();
        let joints = robot.describe();
        let header = RawHeader {
            recording: RECORDING_VERSION,
            robot: address.to_string(),
            robot_name: robot_name.to_string(),
            joints: joints.iter().map(joint_to_json).collect(),
            trial: trial.clone(),
        };
        let mut recorder = Recorder {
            n: joints.len(),
            tracker: Tracker::new(joints.clone()),
            robot,
            out: LineWriter::new(file),
            path: shown,
            actions: 0,
            stop: None,
            ended: false,
            resuming: None,
        };
        let line = serde_json::to_string(&header).expect("a header is JSON");
        recorder.write(&line)?;
        Ok(recorder)
    }

    /// This recorder, refusing further actions once `stop` is set (the action under way, if
    /// any, finishes and is recorded first).
    pub fn with_stop(mut self, stop: &'r AtomicBool) -> Recorder<'r> {
        self.stop = Some(stop);
        self
    }

    /// Actions recorded so far.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// Writes the `end` line: the trial finished, or stopped with `error` (nothing, for an
    /// appending recorder whose resume was refused: the recording stays as it was).
    pub fn finish(mut self, error: Option<&str>) -> Result<(), RecordingError> {
        if std::mem::replace(&mut self.ended, true) {
            return Ok(());
        }
        let event = Event::End {
            actions: self.actions,
            error: error.map(str::to_string),
        };
        self.event(&event)
    }

    fn event(&mut self, event: &Event) -> Result<(), RecordingError> {
        let line = serde_json::to_string(event).expect("an event is JSON");
        self.write(&line)
    }

    fn write(&mut self, line: &str) -> Result<(), RecordingError> {
        // A LineWriter hands each complete line to the file at once: a crash loses nothing
        // written before it.
        writeln!(self.out, "{line}").map_err(|cause| RecordingError::Io {
            path: self.path.clone(),
            cause,
        })
    }

    /// An event the trial cannot go on without: a recording that cannot be written stops it.
    fn record(&mut self, event: &Event) -> Result<(), RobotError> {
        self.event(event)
            .map_err(|e| RobotError::Fault(format!("cannot write the recording: {e}")))
    }

    fn fault(&mut self, error: RobotError) -> RobotError {
        let event = Event::Fault {
            step: self.actions,
            message: error.to_string(),
        };
        match self.record(&event) {
            Ok(()) => error,
            Err(unwritten) => unwritten,
        }
    }
}

/// A configuration as a recording writes it: `0`/`1` per joint, joint 0 first.
pub fn config_bits(config: &Config, n: usize) -> String {
    (0..n)
        .map(|j| if config.is_open(j) { '1' } else { '0' })
        .collect()
}

/// Why a robot whose joints stand at `positions` cannot continue a trial whose recording left
/// them at `left`, or `None` if it can: the positions must be the joints' (finite, within
/// range), show the same configuration, and lie within [`crate::robot::POSITION_TOLERANCE`]
/// of the span of where they were left (sensor noise, not motion).
pub(crate) fn resume_fault(
    joints: &[JointInfo],
    left: &[f64],
    positions: &[f64],
) -> Option<String> {
    if let Some(why) = positions_fault(joints, positions) {
        return Some(format!("the robot puts {why}"));
    }
    let n = joints.len();
    let (now, then) = (config_at(joints, positions), config_at(joints, left));
    if now != then {
        return Some(format!(
            "the robot's joints show configuration {}, the recording left the box at {}",
            config_bits(&now, n),
            config_bits(&then, n)
        ));
    }
    joints.iter().enumerate().find_map(|(j, info)| {
        let tolerance = crate::robot::POSITION_TOLERANCE * info.span();
        ((positions[j] - left[j]).abs() > tolerance).then(|| {
            format!(
                "joint {j} ({}) is at {}, the recording left it at {} (more than {}% of its span away)",
                info.name,
                positions[j],
                left[j],
                crate::robot::POSITION_TOLERANCE * 100.0
            )
        })
    })
}

fn config_from_bits(bits: &str, n: usize) -> Result<Config, String> {
    if bits.len() != n || bits.chars().any(|c| c != '0' && c != '1') {
        return Err(format!(
            "configuration {bits:?} is not {n} characters 0 or 1 (one per joint)"
        ));
    }
    Ok(Config::from_open(bits.chars().map(|c| c == '1')))
}

impl Robot for Recorder<'_> {
    fn describe(&self) -> Vec<JointInfo> {
        self.robot.describe()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        let started = Instant::now();
        let start = self
            .robot
            .robot()
            .reset(seed)
            .and_then(|positions| self.tracker.start(positions))
            .map_err(|e| self.fault(e))?;
        self.record(&Event::Reset {
            seed,
            config: config_bits(&start.config, self.n),
            positions: start.positions.clone(),
            wall_seconds: started.elapsed().as_secs_f64(),
        })?;
        Ok(start.positions)
    }

    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        if self.stop.is_some_and(|s| s.load(Ordering::SeqCst)) {
            self.record(&Event::Stopped { step: self.actions })?;
            return Err(RobotError::Stopped {
                actions: self.actions,
            });
        }
        if self.resuming.is_some() {
            return Err(RobotError::Fault(
                "the trial resumes only once the robot's joints stand where the recording left \
                 them (ask its state first)"
                    .into(),
            ));
        }
        let started = Instant::now();
        let perceived = self
            .robot
            .robot()
            .actuate(joint)
            .map_err(|e| self.fault(e))?;
        let wall_seconds = started.elapsed().as_secs_f64();
        let obs = self
            .tracker
            .observe(joint, &perceived)
            .map_err(|e| self.fault(e))?;
        self.record(&Event::Actuate {
            step: self.actions,
            joint,
            locked: obs.perceived_locked,
            failed_phase: obs.failed_phase.map(|p| p.name().to_string()),
            moved: obs.moved,
            distance: obs.distance,
            config_before: config_bits(&obs.config_before, self.n),
            config_after: config_bits(&obs.config_after, self.n),
            positions_before: obs.positions_before,
            positions_after: obs.positions_after,
            seconds: perceived.seconds,
            wall_seconds,
            truly_locked: self.robot.truly_locked(),
        })?;
        self.actions += 1;
        Ok(perceived)
    }

    /// Asks the robot where its joints are. On a recorder opened by [`Recorder::append`], an
    /// answer that matches where the recording left the joints ([`resume_fault`]) is written
    /// as the `resume` marker, and the next action starts there; one that does not is returned
    /// unrecorded (the resume is refused and the recording stays as it was).
    fn state(&mut self) -> Result<Vec<f64>, RobotError> {
        let started = Instant::now();
        let positions = self.robot.robot().state()?;
        let Some(left) = &self.resuming else {
            return Ok(positions);
        };
        if resume_fault(self.tracker.joints(), left, &positions).is_none() {
            self.resuming = None;
            self.ended = false;
            self.tracker.place(&positions);
            self.record(&Event::Resume {
                step: self.actions,
                positions: positions.clone(),
                wall_seconds: started.elapsed().as_secs_f64(),
            })?;
        }
        Ok(positions)
    }
}

impl KnowsTruth for Recorder<'_> {
    fn last_truly_locked(&self) -> Option<bool> {
        self.robot.truly_locked()
    }
}

impl Drop for Recorder<'_> {
    /// A recorder dropped without [`Recorder::finish`] (an error on the way out) still says
    /// where it ended.
    fn drop(&mut self) {
        if !self.ended {
            let event = Event::End {
                actions: self.actions,
                error: Some("the trial did not finish".into()),
            };
            let _ = self.event(&event);
        }
    }
}

/// A recording, read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Its header.
    pub header: Header,
    /// The reset, if the trial got that far.
    pub start: Option<Start>,
    /// Every recorded action, in order.
    pub actions: Vec<Observation>,
    /// Per action, whether a lock truly held the joint, when the robot knew (a simulator in
    /// process; `None` otherwise): the `truly_locked` column of a replay.
    pub truly_locked: Vec<Option<bool>>,
    /// Where the trial was resumed: the actions done before each resume and where the robot
    /// then said its joints were.
    pub resumes: Vec<(usize, Vec<f64>)>,
    /// Why the trial stopped early, if it did (a fault, a stop, an error; `None` for a trial
    /// that ended normally or a recording cut off by a crash).
    pub stopped: Option<String>,
    /// Whether the recording has its `end` line (a crash leaves none).
    pub ended: bool,
    /// Set when the file ends in the middle of a line (a crash while writing it): what was cut
    /// off. The recording holds every whole line before it.
    pub cut_off: Option<String>,
}

impl Recording {
    /// Reads the recording at `path`; a bad line is an error naming it.
    pub fn load(path: &Path) -> Result<Recording, RecordingError> {
        let shown = path.display().to_string();
        let io = |cause| RecordingError::Io {
            path: shown.clone(),
            cause,
        };
        let bytes = std::fs::read(path).map_err(io)?;
        let invalid = |line: usize, message: String| RecordingError::Invalid {
            path: shown.clone(),
            line,
            message,
        };
        // Lines as written: a last line without its newline is one a crash cut short.
        let ends_whole = bytes.last() == Some(&b'\n');
        let mut raw_lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
        if ends_whole {
            raw_lines.pop();
        }
        let last = raw_lines.len();
        let text = |number: usize, raw: &[u8]| {
            std::str::from_utf8(raw)
                .map(|t| t.trim_end_matches('\r').to_string())
                .map_err(|_| invalid(number, "a line that is not UTF-8".into()))
        };
        let first = match raw_lines.first() {
            Some(raw) if !raw.is_empty() => text(1, raw)?,
            _ => {
                return Err(invalid(
                    1,
                    "the file is empty; a recording starts with its header".into(),
                ))
            }
        };
        let raw: RawHeader = strict_json(&first)
            .and_then(serde_json::from_value)
            .map_err(|e| invalid(1, format!("not a recording header: {e}")))?;
        if raw.recording != RECORDING_VERSION {
            return Err(invalid(
                1,
                format!(
                    "recording format {} is not the {RECORDING_VERSION} this engine reads",
                    raw.recording
                ),
            ));
        }
        let joints = raw
            .joints
            .iter()
            .enumerate()
            .map(|(j, v)| joint_from_json(v, &format!("joint {j}")))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| invalid(1, e))?;
        let n = joints.len();
        let mut recording = Recording {
            header: Header {
                robot: raw.robot,
                robot_name: raw.robot_name,
                joints,
                trial: raw.trial,
            },
            start: None,
            actions: Vec::new(),
            truly_locked: Vec::new(),
            resumes: Vec::new(),
            stopped: None,
            ended: false,
            cut_off: None,
        };
        for (index, raw_line) in raw_lines.iter().enumerate().skip(1) {
            let number = index + 1;
            let cut_short = number == last && !ends_whole;
            let line = match text(number, raw_line) {
                Ok(line) => line,
                Err(_) if cut_short => {
                    recording.cut_off = Some(cut_off_note(number));
                    break;
                }
                Err(e) => return Err(e),
            };
            if line.trim().is_empty() {
                continue;
            }
            let event: Event = match strict_json(&line).and_then(serde_json::from_value) {
                Ok(event) => event,
                Err(_) if cut_short => {
                    recording.cut_off = Some(cut_off_note(number));
                    break;
                }
                Err(e) => return Err(invalid(number, format!("not a recording event: {e}"))),
            };
            // Only a resume reopens a trial that ended (stopped by a fault, say).
            if recording.ended && !matches!(event, Event::Resume { .. }) {
                return Err(invalid(
                    number,
                    "a line after the `end` line (only a `resume` may follow it)".into(),
                ));
            }
            recording
                .add(event, n)
                .map_err(|message| invalid(number, message))?;
        }
        Ok(recording)
    }

    /// Where the recording leaves the joints: after its last resume, action or reset (empty
    /// before the reset).
    pub(crate) fn last_positions(&self) -> &[f64] {
        match self.resumes.last() {
            Some((step, positions)) if *step == self.actions.len() => positions,
            _ => match (self.actions.last(), &self.start) {
                (Some(last), _) => &last.positions_after,
                (None, Some(start)) => &start.positions,
                (None, None) => &[],
            },
        }
    }

    /// Whether the trial the recording holds ended with all its steps done, the recording
    /// whole.
    pub(crate) fn is_complete(&self) -> bool {
        self.ended && self.stopped.is_none() && self.actions.len() >= self.header.trial.steps
    }

    /// A reset's facts, checked as the protocol client checks a robot's: positions within the
    /// joints' ranges, and the configuration they show.
    fn check_reset(&self, config: &Config, positions: &[f64]) -> Result<(), String> {
        let joints = &self.header.joints;
        if let Some(why) = positions_fault(joints, positions) {
            return Err(format!("the reset puts {why}"));
        }
        let shown = config_at(joints, positions);
        if *config != shown {
            return Err(format!(
                "config {} contradicts the positions, which show {}",
                config_bits(config, joints.len()),
                config_bits(&shown, joints.len())
            ));
        }
        Ok(())
    }

    /// An action's facts, checked against its own positions and against the state the recording
    /// left before it, so that an edited or corrupted recording is refused rather than replayed
    /// (a `config_after` changed to all-open does not open the box).
    fn check_action(&self, o: &Observation) -> Result<(), String> {
        let joints = &self.header.joints;
        let n = joints.len();
        let positions = self.last_positions();
        let config = &config_at(joints, positions);
        for (what, p) in [
            ("positions_before", &o.positions_before),
            ("positions_after", &o.positions_after),
        ] {
            if let Some(why) = positions_fault(joints, p) {
                return Err(format!("{what} puts {why}"));
            }
        }
        if o.positions_before != *positions {
            return Err(format!(
                "positions_before {:?} differ from where the previous line left the joints, {positions:?}",
                o.positions_before
            ));
        }
        if let Some(why) = motion_fault(joints, o.joint, &o.positions_before, &o.positions_after) {
            return Err(why);
        }
        if o.config_before != *config {
            return Err(format!(
                "config_before {} differs from where the previous line left the box, {}",
                config_bits(&o.config_before, n),
                config_bits(config, n)
            ));
        }
        for (what, c, p) in [
            ("config_before", &o.config_before, &o.positions_before),
            ("config_after", &o.config_after, &o.positions_after),
        ] {
            let shown = config_at(joints, p);
            if *c != shown {
                return Err(format!(
                    "{what} {} contradicts the positions, which show {}",
                    config_bits(c, n),
                    config_bits(&shown, n)
                ));
            }
        }
        let distance = (o.positions_after[o.joint] - o.positions_before[o.joint]).abs();
        if o.distance != distance || o.moved != (distance > 0.0) {
            return Err(format!(
                "moved {} and distance {} contradict the positions, which show joint {} moved {distance}",
                o.moved, o.distance, o.joint
            ));
        }
        match (o.perceived_locked, o.failed_phase) {
            (Some(_), Some(_)) => {
                Err("both `locked` and a failed phase; a failed action perceives nothing".into())
            }
            (None, None) => Err("`locked` null without a failed phase".into()),
            _ => Ok(()),
        }
    }

    fn add(&mut self, event: Event, n: usize) -> Result<(), String> {
        let positions = |p: &[f64], what: &str| {
            if p.len() == n {
                Ok(())
            } else {
                Err(format!("{what}: {} positions for {n} joints", p.len()))
            }
        };
        match event {
            Event::Reset {
                config,
                positions: p,
                ..
            } => {
                if self.start.is_some() {
                    return Err("a second reset; a recording holds one trial".into());
                }
                positions(&p, "reset")?;
                let config = config_from_bits(&config, n)?;
                self.check_reset(&config, &p)?;
                self.start = Some(Start {
                    config,
                    positions: p,
                });
            }
            Event::Actuate {
                step,
                joint,
                locked,
                failed_phase,
                moved,
                distance,
                config_before,
                config_after,
                positions_before,
                positions_after,
                truly_locked,
                ..
            } => {
                if self.start.is_none() {
                    return Err("an action before the reset".into());
                }
                if step != self.actions.len() {
                    return Err(format!(
                        "action of step {step} where step {} comes next",
                        self.actions.len()
                    ));
                }
                if joint >= n {
                    return Err(format!("joint {joint} of a robot with {n} joints"));
                }
                positions(&positions_before, "positions_before")?;
                positions(&positions_after, "positions_after")?;
                let failed_phase = failed_phase
                    .map(|name| {
                        Phase::ALL
                            .into_iter()
                            .find(|p| p.name() == name)
                            .ok_or_else(|| format!("{name:?} is not a phase"))
                    })
                    .transpose()?;
                let observation = Observation {
                    joint,
                    config_before: config_from_bits(&config_before, n)?,
                    config_after: config_from_bits(&config_after, n)?,
                    positions_before,
                    positions_after,
                    perceived_locked: locked,
                    moved,
                    distance,
                    failed_phase,
                };
                self.check_action(&observation)?;
                self.actions.push(observation);
                self.truly_locked.push(truly_locked);
            }
            Event::Resume {
                step, positions: p, ..
            } => {
                if self.start.is_none() {
                    return Err("a resume before the reset".into());
                }
                if step != self.actions.len() {
                    return Err(format!(
                        "a resume after step {step}, where {} actions are recorded",
                        self.actions.len()
                    ));
                }
                positions(&p, "resume")?;
                if let Some(why) = resume_fault(&self.header.joints, self.last_positions(), &p) {
                    return Err(format!("the resume is not where the trial stopped: {why}"));
                }
                self.resumes.push((step, p));
                self.ended = false;
                self.stopped = None;
            }
            Event::Fault { message, .. } => self.stopped = Some(message),
            Event::Stopped { step } => {
                self.stopped = Some(format!("stopped on request after {step} actions"))
            }
            Event::End { error, .. } => {
                self.ended = true;
                if self.stopped.is_none() {
                    self.stopped = error;
                }
            }
        }
        Ok(())
    }
}

/// What a recording cut off at line `number` tells its reader.
fn cut_off_note(number: usize) -> String {
    format!(
        "line {number} is cut off (the file ends mid-line, as a crash while writing leaves it): \
         every whole line before it is read"
    )
}

/// A robot that plays a recording back: the recorded start, then the recorded actions in
/// order (asking for another joint than the recording has is an error).
pub(crate) struct ReplayRobot {
    joints: Vec<JointInfo>,
    start: Option<Start>,
    actions: Vec<Observation>,
    truly_locked: Vec<Option<bool>>,
    done: usize,
}

impl ReplayRobot {
    /// The robot of `recording`.
    pub(crate) fn new(recording: &Recording) -> ReplayRobot {
        ReplayRobot {
            joints: recording.header.joints.clone(),
            start: recording.start.clone(),
            actions: recording.actions.clone(),
            truly_locked: recording.truly_locked.clone(),
            done: 0,
        }
    }

    /// Recorded actions not yet played.
    pub(crate) fn remaining(&self) -> usize {
        self.actions.len() - self.done
    }
}

impl Robot for ReplayRobot {
    fn describe(&self) -> Vec<JointInfo> {
        self.joints.clone()
    }

    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        self.start
            .as_ref()
            .map(|start| start.positions.clone())
            .ok_or_else(|| RobotError::Fault("the recording ends before the reset".into()))
    }

    /// The recorded action's perception: the engine derives from it the very observation
    /// that was recorded (the recording was checked to be so derived when it was read).
    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        let obs = self.actions.get(self.done).ok_or_else(|| {
            RobotError::Fault(format!("the recording ends after {} actions", self.done))
        })?;
        if obs.joint != joint {
            return Err(RobotError::Fault(format!(
                "action {}: the replay asked for joint {joint}, the recording has joint {}",
                self.done, obs.joint
            )));
        }
        self.done += 1;
        Ok(Perception {
            positions: obs.positions_after.clone(),
            locked: obs.perceived_locked,
            failed_phase: obs.failed_phase,
            seconds: None,
        })
    }
}

impl KnowsTruth for ReplayRobot {
    fn last_truly_locked(&self) -> Option<bool> {
        self.done
            .checked_sub(1)
            .and_then(|i| self.truly_locked.get(i).copied().flatten())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::location::Location;
    use crate::robot::{JointKind, Limit};

    /// A chain of doors (0–90°, open at 90): door `i` is locked while door `i − 1` is closed.
    /// Written here rather than taken from the simulator, which sits at this module's layer.
    struct Chain(Vec<f64>);

    impl Robot for Chain {
        fn describe(&self) -> Vec<JointInfo> {
            (0..self.0.len())
                .map(|i| JointInfo {
                    name: format!("j{i}"),
                    kind: JointKind::Revolute,
                    location: Location::planar(i as f64, 0.0),
                    limits: (0.0, 90.0),
                    open: Limit::Hi,
                })
                .collect()
        }
        fn reset(&mut self, _: Option<u64>) -> Result<Vec<f64>, RobotError> {
            self.0.iter_mut().for_each(|q| *q = 0.0);
            Ok(self.0.clone())
        }
        fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
            let locked = joint > 0 && self.0[joint - 1] <= 45.0;
            if !locked {
                self.0[joint] = 90.0 - self.0[joint];
            }
            Ok(Perception::completed(self.0.clone(), locked))
        }
    }

    fn info() -> TrialInfo {
        TrialInfo {
            lockbox: "two".into(),
            family: "test".into(),
            layout: None,
            prior: "uniform".into(),
            prior_params: Map::new(),
            prior_label: "uniform".into(),
            strategy: "random".into(),
            role: lockbox_results::Role::Strategy,
            goals: vec![1],
            steps: 3,
            alpha: 0.1,
            parents: 1,
            sim_seed: 4,
            seed: 5,
            trial: 0,
            model: None,
            model_label: None,
            spec: None,
        }
    }

    #[test]
    fn records_and_plays_back_every_action() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trial.jsonl");
        let mut sim = Chain(vec![0.0; 4]);
        let joints = sim.describe();
        let mut live = Vec::new();
        {
            let mut recorder =
                Recorder::create(&path, &mut sim, "in-process", "sim", &info()).unwrap();
            assert_eq!(recorder.reset(Some(4)).unwrap(), vec![0.0; 4]);
            for joint in [1, 0, 1] {
                live.push(recorder.actuate(joint).unwrap());
            }
            assert_eq!(recorder.actions(), 3);
            assert_eq!(live[0].locked, Some(true));
            recorder.finish(None).unwrap();
        }
        let recording = Recording::load(&path).unwrap();
        assert_eq!(recording.header.trial, info());
        assert_eq!(recording.header.joints, joints);
        let start = recording.start.as_ref().unwrap();
        assert_eq!(start.config, Config::from_open([false; 4]));
        // Derived as written: joint 1 locked, then joint 0 opened 0 → 90, then joint 1 free.
        let a = &recording.actions;
        assert_eq!((a[0].joint, a[0].moved, a[0].distance), (1, false, 0.0));
        assert_eq!((a[1].joint, a[1].moved, a[1].distance), (0, true, 90.0));
        assert_eq!(a[1].config_before, Config::from_open([false; 4]));
        assert_eq!(
            a[1].config_after,
            Config::from_open([true, false, false, false])
        );
        assert_eq!(a[2].positions_before, vec![90.0, 0.0, 0.0, 0.0]);
        assert_eq!(a[2].positions_after, vec![90.0, 90.0, 0.0, 0.0]);
        for (recorded, perceived) in a.iter().zip(&live) {
            assert_eq!(recorded.positions_after, perceived.positions);
            assert_eq!(recorded.perceived_locked, perceived.locked);
        }
        assert!(recording.ended && recording.stopped.is_none());

        let mut replay = ReplayRobot::new(&recording);
        replay.reset(None).unwrap();
        assert_eq!(replay.actuate(1).unwrap(), live[0]);
        let wrong = replay.actuate(1).unwrap_err().to_string();
        assert!(
            wrong.contains("asked for joint 1, the recording has joint 0"),
            "{wrong}"
        );
    }

    #[test]
    fn a_stop_is_recorded_and_refuses_the_next_action() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("stopped.jsonl");
        let stop = AtomicBool::new(false);
        let mut sim = Chain(vec![0.0; 2]);
        {
            let mut recorder = Recorder::create(&path, &mut sim, "in-process", "sim", &info())
                .unwrap()
                .with_stop(&stop);
            recorder.reset(None).unwrap();
            recorder.actuate(0).unwrap();
            stop.store(true, Ordering::SeqCst);
            assert_eq!(recorder.actuate(1), Err(RobotError::Stopped { actions: 1 }));
            // Dropped without `finish`: the end line still comes.
        }
        let recording = Recording::load(&path).unwrap();
        assert_eq!(recording.actions.len(), 1);
        assert_eq!(
            recording.stopped.as_deref(),
            Some("stopped on request after 1 actions")
        );
        assert!(recording.ended);
    }

    #[test]
    fn bad_lines_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.jsonl");
        std::fs::write(&path, "{\"recording\": 1}\n").unwrap();
        let err = Recording::load(&path).unwrap_err().to_string();
        assert!(err.contains("bad.jsonl:1: not a recording header"), "{err}");
        let mut sim = Chain(vec![0.0; 2]);
        Recorder::create(&path, &mut sim, "x", "sim", &info())
            .unwrap()
            .finish(None)
            .unwrap();
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.insert_str(text.find('\n').unwrap() + 1, "{\"event\":\"dance\"}\n");
        std::fs::write(&path, text).unwrap();
        let err = Recording::load(&path).unwrap_err().to_string();
        assert!(err.contains("bad.jsonl:2: not a recording event"), "{err}");
    }

    /// A recording of `Chain` (4 joints): reset, then joints 0, 1, 0.
    fn chain_recording(dir: &Path) -> (std::path::PathBuf, String) {
        let path = dir.join("chain.jsonl");
        let mut sim = Chain(vec![0.0; 4]);
        let mut recorder = Recorder::create(&path, &mut sim, "in-process", "sim", &info()).unwrap();
        recorder.reset(None).unwrap();
        for joint in [0, 1, 0] {
            recorder.actuate(joint).unwrap();
        }
        recorder.finish(None).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        (path, text)
    }

    /// `text` with line `number` (1-based) rewritten by `edit`.
    fn edit_line(text: &str, number: usize, edit: impl Fn(&mut Value)) -> String {
        text.lines()
            .enumerate()
            .map(|(i, line)| {
                if i + 1 == number {
                    let mut value: Value = serde_json::from_str(line).unwrap();
                    edit(&mut value);
                    value.to_string()
                } else {
                    line.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n"
    }

    #[test]
    fn an_edited_recording_is_refused_with_the_line_and_the_fact() {
        let dir = tempfile::tempdir().unwrap();
        let (path, text) = chain_recording(dir.path());
        // Line 1 header, 2 reset, 3–5 actions, 6 end.
        // The line to edit, the edit, and what the refusal says.
        type Edit = (usize, fn(&mut Value), &'static str);
        let cases: [Edit; 7] = [
            (
                5,
                |v| v["config_after"] = "1111".into(),
                "config_after 1111 contradicts the positions",
            ),
            (
                4,
                |v| v["config_before"] = "0000".into(),
                "config_before 0000 differs from where the previous line left the box",
            ),
            (
                4,
                |v| v["positions_before"] = serde_json::json!([0.0, 0.0, 0.0, 0.0]),
                "positions_before [0.0, 0.0, 0.0, 0.0] differ",
            ),
            (
                3,
                |v| v["positions_after"] = serde_json::json!([1e300, 0.0, 0.0, 0.0]),
                "outside its range",
            ),
            (
                3,
                |v| v["positions_after"] = serde_json::json!([90.0, 0.0, 0.0, 90.0]),
                "moved joint 3",
            ),
            (
                3,
                |v| v["distance"] = 45.0.into(),
                "contradict the positions",
            ),
            (
                2,
                |v| v["config"] = "1000".into(),
                "config 1000 contradicts the positions",
            ),
        ];
        for (number, edit, expected) in cases {
            std::fs::write(&path, edit_line(&text, number, edit)).unwrap();
            let err = Recording::load(&path).unwrap_err().to_string();
            assert!(err.contains(&format!("chain.jsonl:{number}:")), "{err}");
            assert!(err.contains(expected), "{expected:?} in {err}");
        }
        // A key named twice is refused, not read as its last value.
        let twice = text.replacen("\"joint\":0,", "\"joint\":0,\"joint\":1,", 1);
        assert_ne!(twice, text);
        std::fs::write(&path, twice).unwrap();
        let err = Recording::load(&path).unwrap_err().to_string();
        assert!(err.contains("the key `joint` appears twice"), "{err}");
    }

    #[test]
    fn a_recording_cut_off_mid_line_reads_up_to_its_last_whole_line() {
        let dir = tempfile::tempdir().unwrap();
        let (path, text) = chain_recording(dir.path());
        let lines: Vec<&str> = text.lines().collect();
        // Cut in the middle of the third action (line 5), as a crash while writing it would.
        let whole = lines[..4].join("\n") + "\n";
        std::fs::write(&path, whole.clone() + &lines[4][..lines[4].len() / 2]).unwrap();
        let recording = Recording::load(&path).unwrap();
        assert_eq!(recording.actions.len(), 2);
        assert!(!recording.ended);
        let note = recording.cut_off.as_deref().unwrap();
        assert!(note.contains("line 5 is cut off"), "{note}");
        // Cut exactly at a line's end: nothing is cut off.
        std::fs::write(&path, &whole).unwrap();
        let recording = Recording::load(&path).unwrap();
        assert_eq!((recording.actions.len(), recording.cut_off), (2, None));
        // A broken line that is not the last, or that ends with its newline, is an error.
        std::fs::write(&path, whole + "{\"event\n").unwrap();
        assert!(Recording::load(&path).is_err());
    }
}
