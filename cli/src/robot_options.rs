//! The simulated robot's options, the same in `lockbox sim` and `lockbox run` (and, as keys
//! `detection` and `threshold`, in sweep files).

use lockbox::sim::DetectionMode;

/// How the simulated robot perceives a lock.
#[derive(clap::Args, Clone, Debug)]
pub struct RobotOptions {
    /// How the robot detects a lock.
    #[arg(long, value_enum, default_value_t = Detection::Force)]
    detection: Detection,
    /// Detection threshold, strictly between 0 and 1: force as a fraction of the force limit, or
    /// tracking error as a fraction of the joint's range (default 0.5 for force, 0.1 for
    /// tracking).
    #[arg(long, allow_negative_numbers = true)]
    threshold: Option<f64>,
}

/// The lock detection modes offered on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Detection {
    /// The force exceeds a threshold.
    Force,
    /// The tracking error exceeds a threshold.
    Tracking,
}

impl RobotOptions {
    /// The detection mode these options ask for, checked.
    pub fn detection(&self) -> anyhow::Result<DetectionMode> {
        let mode = match self.detection {
            Detection::Force => "force",
            Detection::Tracking => "tracking",
        };
        DetectionMode::parse(mode, self.threshold).map_err(|e| anyhow::anyhow!("--threshold: {e}"))
    }
}
