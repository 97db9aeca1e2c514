//! The simulated mechanism and the robot action API.

pub mod truth;

pub use truth::{DiscreteRule, Truth};
