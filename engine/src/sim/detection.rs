//! How a robot perceives that a joint is locked: the two detection modes of the study.
//!
//! The simulator produces the reading a real robot would see and compares it to a threshold, so
//! that a badly chosen threshold misperceives the way it would on hardware. Readings are
//! normalised: force as a fraction of the controller's force limit, tracking error as a fraction
//! of the joint's range.

use std::fmt;

/// Force a blocked joint reaches: the controller pushes until its limit.
const STALL_FORCE: f64 = 1.0;
/// Force needed to move a free joint (friction).
const FRICTION_FORCE: f64 = 0.1;

/// How the robot decides that the joint it pushed is locked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DetectionMode {
    /// Locked when the force exceeds `threshold` (fraction of the force limit, 0 … 1).
    Force {
        /// The force above which the joint counts as locked.
        threshold: f64,
    },
    /// Locked when the tracking error between commanded and measured position exceeds
    /// `threshold` (fraction of the joint's range, 0 … 1). A partial block that stops the joint
    /// closer to its goal than the threshold is perceived as free, as on a real robot.
    Tracking {
        /// The tracking error above which the joint counts as locked.
        threshold: f64,
    },
}

impl Default for DetectionMode {
    /// Force detection at half the force limit: any block reads as locked.
    fn default() -> DetectionMode {
        DetectionMode::Force { threshold: 0.5 }
    }
}

impl DetectionMode {
    /// Tracking detection with its default threshold (a tenth of the range).
    pub fn tracking() -> DetectionMode {
        DetectionMode::Tracking { threshold: 0.1 }
    }

    /// The mode named `mode` (`force` or `tracking`) with `threshold`, or the mode's default
    /// threshold. A threshold is a fraction strictly between 0 and 1: at or below 0 every push
    /// reads locked, at or above 1 none does.
    pub fn parse(mode: &str, threshold: Option<f64>) -> Result<DetectionMode, String> {
        let default = match mode {
            "force" => DetectionMode::default(),
            "tracking" => DetectionMode::tracking(),
            other => {
                return Err(format!(
                    "unknown detection mode {other:?}; use \"force\" or \"tracking\""
                ))
            }
        };
        let Some(t) = threshold else {
            return Ok(default);
        };
        if !(t.is_finite() && t > 0.0 && t < 1.0) {
            return Err(format!(
                "threshold {t} is not a fraction strictly between 0 and 1 (force: of the force \
                 limit; tracking: of the joint's range)"
            ));
        }
        Ok(match default {
            DetectionMode::Force { .. } => DetectionMode::Force { threshold: t },
            DetectionMode::Tracking { .. } => DetectionMode::Tracking { threshold: t },
        })
    }

    /// The reading after a push that stopped `shortfall` (fraction of the range) short of the
    /// commanded limit; `misread` turns it into the opposite reading (perception noise).
    pub fn reading(self, shortfall: f64, misread: bool) -> f64 {
        let blocked = shortfall > 0.0;
        match self {
            DetectionMode::Force { .. } => {
                if blocked != misread {
                    STALL_FORCE
                } else {
                    FRICTION_FORCE
                }
            }
            DetectionMode::Tracking { .. } => match (blocked, misread) {
                (_, false) => shortfall,
                (true, true) => 0.0,
                (false, true) => 1.0,
            },
        }
    }

    /// Whether `reading` counts as locked.
    pub fn is_locked(self, reading: f64) -> bool {
        match self {
            DetectionMode::Force { threshold } | DetectionMode::Tracking { threshold } => {
                reading > threshold
            }
        }
    }
}

impl fmt::Display for DetectionMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DetectionMode::Force { threshold } => {
                write!(f, "force detection (threshold {threshold})")
            }
            DetectionMode::Tracking { threshold } => {
                write!(f, "tracking detection (threshold {threshold})")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readings_separate_blocked_from_free() {
        let force = DetectionMode::default();
        assert!(force.is_locked(force.reading(1.0, false)));
        assert!(force.is_locked(force.reading(0.01, false)));
        assert!(!force.is_locked(force.reading(0.0, false)));
        assert!(!force.is_locked(force.reading(1.0, true)));
        assert!(force.is_locked(force.reading(0.0, true)));

        let tracking = DetectionMode::tracking();
        assert!(tracking.is_locked(tracking.reading(1.0, false)));
        // Stopped 5% short of the goal: within the tracking tolerance, so it reads as free.
        assert!(!tracking.is_locked(tracking.reading(0.05, false)));
        assert!(!tracking.is_locked(tracking.reading(0.0, false)));
        assert!(tracking.is_locked(tracking.reading(0.0, true)));
    }
}
