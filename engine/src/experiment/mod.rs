//! Experiments: single trials, and (later) sweeps over lockboxes × priors × strategies.

pub mod resolve;
pub mod results;
pub mod trial;

pub use trial::{run_trial, StepRow, TrialError, TrialRecord, TrialSeeds, TrialSetup};
