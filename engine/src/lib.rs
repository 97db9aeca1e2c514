//! lockbox: physical exploration of lockboxes.
//!
//! A lockbox is a puzzle of joints that lock each other. A robot actuates one joint at a time,
//! observes whether it moved, keeps an exact Bayesian belief over which joint locks which, and
//! picks its next action by an exploration strategy. This crate is the engine: layouts, the
//! robot seam and a simulated robot behind it, the belief, strategies (native and Rhai-scripted)
//! and bounds, metrics and experiments. The model is `docs/model.md`; the layering of the
//! modules is `ARCHITECTURE.md`. The engine does no printing: the `lockbox` program does.
//!
//! One trial of `maxce` on the simulated robot lockbox, with a uniform prior over dependencies.
//! A trial is one value, a [`experiment::TrialSpec`]: what every command fills in and every
//! recording stores.
//!
//! ```
//! use lockbox::experiment::spec::LockboxSpec;
//! use lockbox::experiment::{run, TrialSeeds, TrialSpec, Watch};
//! use lockbox::layout::Layout;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../lockboxes/robot.toml");
//! let layout = Layout::load(std::path::Path::new(path)).unwrap();
//! let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "maxce");
//! spec.seeds = TrialSeeds { sim: 1, strategy: 1 }; // 30 steps, α = β = 0.1, uniform prior
//! let mut robot = spec.sim_robot(&layout).unwrap(); // any `Robot` will do
//! let truth = layout.truth(); // only measures (kl_truth, correct, classified); never decides
//! let record = run(&spec, &mut robot, Some(&truth), Watch::default()).unwrap();
//! assert_eq!(record.rows.len(), 31); // t = 0 … 30
//! let (first, last) = (record.rows[0].metrics, record.rows[30].metrics);
//! assert!(last.kl_truth.unwrap() < first.kl_truth.unwrap()); // it learned something
//! ```
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod belief;
pub mod bound;
pub mod bridge;
pub mod config;
pub mod design;
pub mod driver;
pub mod experiment;
pub mod fit;
pub mod history;
pub mod layout;
pub mod location;
pub mod metrics;
pub mod recorded;
pub mod recording;
pub mod replay;
pub mod resolve;
pub mod rng;
pub mod robot;
pub mod script;
pub mod sim;
pub mod strategy;
pub mod tie;
mod toml_position;
pub mod truth;

#[cfg(test)]
mod test_support;
