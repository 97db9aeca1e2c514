//! `lockbox sim LAYOUT --actions ...`: actuate joints of a simulated lockbox by hand.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use lockbox::layout::Layout;
use lockbox::rng::rng_from_seed;
use lockbox::robot::{Observation, Robot, Tracker};
use lockbox::sim::SimRobot;

use crate::robot_options::RobotOptions;

/// Actuate joints of a simulated lockbox and print what the robot perceives.
#[derive(clap::Args)]
pub struct Args {
    /// The layout file.
    layout: PathBuf,
    /// Joints to actuate, in order, by index or name, comma-separated (e.g. `0,1,door5`).
    #[arg(long, value_delimiter = ',', required = true)]
    actions: Vec<String>,
    /// Seed of the robot's generator (stochastic rules, perception noise, failures).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    robot: RobotOptions,
}

/// Runs the actions and prints one line per step.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let layout = Layout::load(&args.layout)?;
    let actions = args
        .actions
        .iter()
        .map(|action| joint_of(&layout, action.trim()))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let detection = args.robot.detection()?;
    let mut robot = SimRobot::new(&layout, rng_from_seed(args.seed)).with_detection(detection);
    let n = layout.n_joints();

    outln!(
        "{}: {} joints, seed {}, {detection}; start {}",
        layout.name(),
        n,
        args.seed,
        robot.config().to_bits(n)
    );
    let mut tracker = Tracker::new(robot.describe());
    tracker.place(robot.positions());
    for (step, &joint) in actions.iter().enumerate() {
        let perceived = robot.actuate(joint).context("actuating")?;
        let obs = tracker.observe(joint, &perceived).context("actuating")?;
        outln!("{:>3}. {}", step + 1, describe(&layout, &obs));
    }
    Ok(ExitCode::SUCCESS)
}

/// One step as `joint: perceived, movement; config bits`.
fn describe(layout: &Layout, obs: &Observation) -> String {
    let j = obs.joint;
    let perceived = match (obs.perceived_locked, obs.failed_phase) {
        (_, Some(phase)) => format!("no observation ({phase} failed)"),
        (Some(true), None) => "perceived locked".to_string(),
        (Some(false), None) => "perceived free".to_string(),
        (None, None) => "no observation".to_string(),
    };
    let movement = if obs.moved {
        format!(
            "moved {} -> {}",
            obs.positions_before[j], obs.positions_after[j]
        )
    } else {
        "did not move".to_string()
    };
    format!(
        "{} ({j}): {perceived}, {movement}; config {}",
        layout.joints()[j].info.name,
        obs.config_after.to_bits(layout.n_joints())
    )
}

/// The joint an action names: an index, or a joint name.
fn joint_of(layout: &Layout, action: &str) -> anyhow::Result<usize> {
    let n = layout.n_joints();
    if let Ok(index) = action.parse::<usize>() {
        if index >= n {
            bail!(
                "action {index}: {} has {n} joints, numbered 0 to {}",
                layout.name(),
                n - 1
            );
        }
        return Ok(index);
    }
    layout.joint_index(action).with_context(|| {
        format!(
            "action \"{action}\": {} has no joint of that name; the joints are: {}",
            layout.name(),
            layout.names().join(", ")
        )
    })
}
