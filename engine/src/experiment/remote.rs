//! Sweeps on a robot reached over the protocol (the sweep file's `robot` key): the trials run
//! one after another (there is one robot), each in its own session, each writing a recording
//! into `<out>/recordings/` as it goes. A trial whose robot fails is a failed trial like any
//! other, and the rerun of the sweep runs it again: it resumes the trial from its recording
//! where the robot can (protocol version 2, its joints where the trial stopped:
//! [`super::resume`]), and otherwise starts it again from a reset, the stopped recording kept
//! beside the new one (`….stopped.jsonl`).
//!
//! In the address, `{layout}` stands for the path of the trial's layout, so that
//! `robot = "exec:lockbox serve-sim {layout} --stdio"` serves every lockbox of a sweep — the
//! check that a sweep through the protocol gives the results of the simulator. Without it a
//! sweep on a robot names exactly one layout: the robot's box.

use std::ops::Range;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use crate::bridge::client::description_mismatch;
use crate::bridge::{Address, RemoteRobot, RobotGrants, DEFAULT_TIMEOUT};
use crate::recording::{Recorder, Recording, TrialInfo};
use crate::robot::{Robot, RobotError};
use crate::truth::Truth;

use super::resume::{resume_check, resume_checked};
use super::spec::{run, TrialSpec, Watch};
use super::sweep::{SweepLockbox, TrialPlan};
use super::trial::{TrialError, TrialRecord};

/// What stands for a trial's layout path in a sweep's robot address.
pub(crate) const LAYOUT_PLACEHOLDER: &str = "{layout}";

/// The robot of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRobot {
    /// The address as written, `{layout}` included.
    pub address: String,
    /// The per-call timeout.
    pub timeout: Duration,
}

impl SweepRobot {
    /// Checks the `robot` key (and `robot_timeout`, with its span) against the sweep's
    /// lockboxes; an error comes with the span to blame, if not the address's.
    pub(crate) fn check(
        address: &str,
        timeout: Option<(f64, Range<usize>)>,
        lockboxes: &[SweepLockbox],
    ) -> Result<SweepRobot, (Option<Range<usize>>, String)> {
        Address::parse(&address.replace(LAYOUT_PLACEHOLDER, "layout.toml"))
            .map_err(|e| (None, format!("key `robot`: {e}")))?;
        if !address.contains(LAYOUT_PLACEHOLDER) && lockboxes.len() != 1 {
            return Err((
                None,
                format!(
                    "key `robot`: one robot is one box, but `lockboxes` names {}; name the robot's layout only (or put {LAYOUT_PLACEHOLDER} in an exec address to start a robot per layout)",
                    lockboxes.len()
                ),
            ));
        }
        let timeout = match timeout {
            None => DEFAULT_TIMEOUT,
            Some((seconds, _)) if seconds.is_finite() && seconds > 0.0 && seconds <= 86_400.0 => {
                Duration::from_secs_f64(seconds)
            }
            Some((seconds, span)) => {
                return Err((
                    Some(span),
                    format!(
                    "key `robot_timeout`: {seconds} is not a number of seconds between 0 and 86400"
                ),
                ))
            }
        };
        Ok(SweepRobot {
            address: address.to_string(),
            timeout,
        })
    }

    /// Checks that `robots` allows the robot of every trial on `lockboxes`, before any starts;
    /// the refusal suggests the grant: the address, `{layout}` made a `*` pattern.
    pub(crate) fn check_granted(
        &self,
        lockboxes: &[SweepLockbox],
        robots: &RobotGrants,
    ) -> Result<(), String> {
        for lockbox in lockboxes {
            let address = self.address_for(lockbox)?;
            let grant = Address::parse(&self.address.replace(LAYOUT_PLACEHOLDER, "*"))?;
            robots
                .check(&address, &grant.to_string())
                .map_err(|why| format!("key `robot`: {why}"))?;
        }
        Ok(())
    }

    /// The address of the robot for a trial on `lockbox`.
    pub(crate) fn address_for(&self, lockbox: &SweepLockbox) -> Result<Address, String> {
        Address::parse(&self.address.replace(LAYOUT_PLACEHOLDER, &lockbox.path))
    }
}

/// Runs the trial `spec` of a sweep (at `plan`) on the sweep's robot for `lockbox`, recorded
/// into `out_dir/recordings/`; `watch` sees what the trial shows.
#[allow(clippy::too_many_arguments)]
pub(super) fn run_on_robot(
    robot: &SweepRobot,
    lockbox: &SweepLockbox,
    plan: &TrialPlan,
    spec: &TrialSpec,
    truth: &Truth,
    out_dir: &Path,
    stop: &AtomicBool,
    watch: Watch,
) -> Result<TrialRecord, String> {
    let address = robot.address_for(lockbox)?;
    let info = spec.recording_info();
    let folder = out_dir.join("recordings");
    std::fs::create_dir_all(&folder)
        .map_err(|e| format!("cannot create {}: {e}", folder.display()))?;
    let path = folder.join(recording_name(&info, plan.ordinal));
    let (shown, timeout) = (address.to_string(), robot.timeout);
    // A trial that stopped part way is continued where its robot can (protocol version 2, its
    // joints where the recording left them); otherwise it starts again from a reset, and the
    // stopped recording is kept beside the new one.
    if let Some(recording) = stopped_recording(&path, spec) {
        if let Some(mut remote) = connect_to_resume(&address, timeout, lockbox)? {
            let mut recorder = Recorder::append(&path, &mut remote, &recording)
                .map_err(|e| e.to_string())?
                .with_stop(stop);
            if let Ok(at) = resume_check(&recording, &mut recorder) {
                let outcome = resume_checked(&recording, &mut recorder, at, Some(truth), watch);
                return finish(recorder, outcome, &path);
            }
        }
        set_aside(&path)?;
    }
    let mut remote = connect(&address, timeout, lockbox)?;
    let name = remote.name().to_string();
    let mut recorder = Recorder::create(&path, &mut remote, &shown, &name, &info)
        .map_err(|e| e.to_string())?
        .with_stop(stop);
    let outcome = run(spec, &mut recorder, Some(truth), watch);
    finish(recorder, outcome, &path)
}

/// Connects to the robot of a trial and checks it is the layout's.
fn connect(
    address: &Address,
    timeout: Duration,
    lockbox: &SweepLockbox,
) -> Result<RemoteRobot, String> {
    let remote = RemoteRobot::connect(address, timeout).map_err(|e| e.to_string())?;
    check_description(&remote, address, lockbox)?;
    Ok(remote)
}

fn check_description(
    remote: &RemoteRobot,
    address: &Address,
    lockbox: &SweepLockbox,
) -> Result<(), String> {
    match description_mismatch(&remote.describe(), &lockbox.layout.joint_infos()) {
        None => Ok(()),
        Some(why) => Err(format!(
            "the robot at {address} does not match {}: {why}",
            lockbox.path
        )),
    }
}

/// The robot connected to resume a trial (protocol version 2), or `None` for a robot of
/// version 1, which cannot.
fn connect_to_resume(
    address: &Address,
    timeout: Duration,
    lockbox: &SweepLockbox,
) -> Result<Option<RemoteRobot>, String> {
    match RemoteRobot::connect_to_resume(address, timeout) {
        Ok(remote) => {
            check_description(&remote, address, lockbox)?;
            Ok(Some(remote))
        }
        Err(RobotError::Unsupported(_)) => Ok(None),
        Err(e) => Err(e.to_string()),
    }
}

/// The recording at `path`, if it holds this trial (`spec`) stopped part way after its reset.
fn stopped_recording(path: &Path, spec: &TrialSpec) -> Option<Recording> {
    let recording = Recording::load(path).ok()?;
    let same = TrialSpec::of_recording(&recording.header.trial).ok()? == *spec;
    (same && recording.start.is_some() && !recording.is_complete()).then_some(recording)
}

/// Moves a stopped recording out of the way of its trial's new one:
/// `…-3.jsonl` → `…-3.stopped.jsonl` (`.stopped-2.jsonl`, … if taken).
fn set_aside(path: &Path) -> Result<(), String> {
    let stem = path.with_extension("");
    let aside = (1..)
        .map(|n| match n {
            1 => stem.with_extension("stopped.jsonl"),
            n => stem.with_extension(format!("stopped-{n}.jsonl")),
        })
        .find(|p| !p.exists())
        .expect("a free name");
    std::fs::rename(path, &aside)
        .map_err(|e| format!("cannot move {} to {}: {e}", path.display(), aside.display()))
}

/// Ends the recording of a trial that ran (or failed).
fn finish(
    recorder: Recorder,
    outcome: Result<TrialRecord, TrialError>,
    path: &Path,
) -> Result<TrialRecord, String> {
    match outcome {
        Ok(record) => {
            recorder.finish(None).map_err(|e| e.to_string())?;
            Ok(record)
        }
        Err(error) => {
            let message = error.to_string();
            let _ = recorder.finish(Some(&message));
            Err(format!("{message} (recording: {})", path.display()))
        }
    }
}

/// `000042-serial-4-uniform-maxce-3.jsonl`: the ordinal first, so a listing is in sweep order.
fn recording_name(info: &TrialInfo, ordinal: usize) -> String {
    let safe = crate::recording::file_safe;
    format!(
        "{ordinal:06}-{}-{}-{}-{}.jsonl",
        safe(&info.lockbox),
        safe(&info.prior_label),
        safe(&info.strategy),
        info.trial
    )
}
