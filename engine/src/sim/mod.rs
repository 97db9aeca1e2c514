//! The simulated mechanism and the robot action API.
//!
//! [`Robot`] is the action API a strategy drives, the same for a real robot; [`SimRobot`] is the
//! simulated lockbox behind it; [`Truth`] is the mechanism at configuration resolution, for
//! metrics and the oracle. Nothing here does I/O.

pub mod detection;
pub mod robot;
pub mod simulated;
pub mod truth;

pub use detection::DetectionMode;
pub use robot::{JointInfo, Observation, Phase, Robot, RobotError};
pub use simulated::SimRobot;
pub use truth::{DiscreteRule, Truth};
