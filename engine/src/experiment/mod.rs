//! Experiments: one trial, and sweeps over lockboxes × priors × strategies × trials that run in
//! parallel, reproducibly, resumably, and in shards for a cluster.

pub mod manifest;
pub mod merge;
pub(crate) mod remote;
pub mod results;
pub mod resume;
pub(crate) mod runner;
pub mod spec;
pub mod store;
pub(crate) mod sweep;
pub(crate) mod trial;

pub use manifest::{Manifest, Shard};
pub use runner::{run_sweep, run_sweep_until, Progress, RunError, RunOptions, SweepSummary};
pub use spec::{canonical, run, run_custom, TrialSpec, Watch};
pub use sweep::{Sweep, SweepError, TrialPlan};
pub use trial::{Shown, StepRow, TrialError, TrialRecord, TrialSeeds};
