//! The options of `lockbox run` on a robot (`--robot`, `--robot-timeout`, `--record`,
//! `--goals`, `--resume`) and what they mean: the goals on the robot's joints, where the
//! recording goes, and the command that continues a trial that stopped.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context};
use lockbox::bridge::{Address, DEFAULT_TIMEOUT};
use lockbox::layout::Layout;
use lockbox::robot::RobotError;

use crate::run::Args;

/// Where the robot is and how long to wait for it.
#[derive(clap::Args, Clone, Debug)]
pub struct RemoteOptions {
    /// Run on a robot over the robot protocol instead of the simulator: `tcp://HOST:PORT` or
    /// "exec:COMMAND ARGS" (docs/robot-protocol.md). --lockbox is then optional.
    #[arg(long, value_name = "ADDRESS", value_parser = Address::parse)]
    pub robot: Option<Address>,
    /// Seconds to wait for each reply of the robot.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_TIMEOUT.as_secs_f64(), value_parser = timeout)]
    pub robot_timeout: f64,
    /// Where the recording of a trial on a robot goes (default:
    /// out/recordings/<lockbox>-<strategy>-seed<S>.jsonl, made unique: …-seed3-2.jsonl).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// The goal joints (names or indices, comma-separated) on a robot without --lockbox.
    #[arg(long, value_delimiter = ',')]
    pub goals: Vec<String>,
    /// Continue the trial this recording holds, which stopped part way (a fault, Ctrl-C), on
    /// the robot whose joints are where it stopped: the trial's settings come from the
    /// recording, which the continuation is appended to (docs/robot-protocol.md, "Resuming a
    /// trial").
    #[arg(
        long,
        value_name = "RECORDING",
        requires = "robot",
        conflicts_with_all = [
            "strategy", "params", "steps", "seed", "sim_seed", "prior", "prior_params", "alpha",
            "parents", "model", "set", "max_operations", "max_seconds", "detection",
            "threshold", "record", "goals",
        ]
    )]
    pub resume: Option<PathBuf>,
}

fn timeout(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= 86_400.0 => Ok(s),
        _ => Err(format!(
            "{text:?} is not a number of seconds between 0 and 86400"
        )),
    }
}

impl RemoteOptions {
    /// The per-call timeout.
    pub fn timeout(&self) -> Duration {
        Duration::from_secs_f64(self.robot_timeout)
    }
}

/// The goals: the layout's, or those named by --goals on the robot's joints.
pub fn goals(
    options: &RemoteOptions,
    layout: Option<&Layout>,
    joints: &[String],
) -> anyhow::Result<Vec<usize>> {
    if let Some(layout) = layout {
        if !options.goals.is_empty() {
            bail!(
                "--goals: the goals come from --lockbox {}; give one or the other",
                layout.name()
            );
        }
        return Ok(layout.goals().to_vec());
    }
    if options.goals.is_empty() {
        bail!(
            "--goals: name the goal joints (names or indices) when there is no --lockbox; the robot's joints are: {}",
            joints.join(", ")
        );
    }
    options
        .goals
        .iter()
        .map(|goal| {
            let goal = goal.trim();
            goal.parse::<usize>()
                .ok()
                .filter(|&j| j < joints.len())
                .or_else(|| joints.iter().position(|n| n == goal))
                .with_context(|| {
                    format!(
                        "--goals {goal}: the robot has no such joint; its joints are: {}",
                        joints.join(", ")
                    )
                })
        })
        .collect()
}

/// The default recording path of a trial (before it is made unique).
pub fn default_recording(lockbox: &str, strategy: &str, seed: u64) -> PathBuf {
    let safe = lockbox::recording::file_safe;
    Path::new("out").join("recordings").join(format!(
        "{}-{}-seed{seed}.jsonl",
        safe(lockbox),
        safe(strategy)
    ))
}

/// The command that continues the trial `args` ran, whose recording is at `recording`: the
/// same robot, layout, timeout and output files, `--resume RECORDING` in place of the trial's
/// settings (the recording has them). The output files are written again, whole.
pub fn continue_command(args: &Args, recording: &Path) -> String {
    let text = |p: &Path| p.display().to_string();
    let mut words: Vec<String> = vec!["lockbox".into(), "run".into()];
    let mut add = |flag: &str, value: Option<String>| {
        words.push(flag.to_string());
        words.extend(value);
    };
    if let Some(robot) = &args.remote.robot {
        add("--robot", Some(robot.to_string()));
    }
    add("--resume", Some(text(recording)));
    if let Some(layout) = &args.lockbox {
        add("--lockbox", Some(text(layout)));
    }
    if args.remote.robot_timeout != DEFAULT_TIMEOUT.as_secs_f64() {
        add(
            "--robot-timeout",
            Some(args.remote.robot_timeout.to_string()),
        );
    }
    if let Some(csv) = &args.csv {
        add("--csv", Some(text(csv)));
    }
    match args.trace.as_deref() {
        Some(p) if p == Path::new("-") => add("--trace", None),
        Some(p) => add("--trace", Some(text(p))),
        None => {}
    }
    if let Some(beliefs) = &args.trace_belief {
        add("--trace-belief", Some(text(beliefs)));
    }
    words
        .iter()
        .map(|w| shell_word(w))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `word` as a POSIX shell reads it back: as it is when it holds only safe characters, else in
/// single quotes.
fn shell_word(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_./:=,+@%".contains(c);
    if !word.is_empty() && word.chars().all(safe) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// A robot error's message without the generic "the robot failed:" of a fault.
pub fn bare(error: RobotError) -> String {
    match error {
        RobotError::Fault(message) => message,
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn words_are_quoted_only_when_a_shell_would_split_them() {
        assert_eq!(shell_word("out/r-1.jsonl"), "out/r-1.jsonl");
        assert_eq!(shell_word("tcp://127.0.0.1:5000"), "tcp://127.0.0.1:5000");
        assert_eq!(
            shell_word("exec:lockbox serve-sim x.toml --stdio"),
            "'exec:lockbox serve-sim x.toml --stdio'"
        );
        assert_eq!(shell_word("it's"), r"'it'\''s'");
        assert_eq!(shell_word(""), "''");
    }
}
