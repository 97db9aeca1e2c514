//! Bounds: policies that are given the ground truth, as reference lines for what strategies
//! achieve — the oracle's fewest steps to open, above all.
//!
//! A bound is not a strategy (docs/model.md §3): an explorer cannot know the truth, so a bound is
//! labelled `bound` in results and reports and never ranked against strategies. It is driven
//! through the same [`Strategy`] trait, which keeps the trial loop one loop; what sets it apart
//! is that only the constructors here (and script bounds, see [`crate::script`]) receive a
//! [`Truth`].

mod oracle;
pub mod plan;

pub use oracle::{shortest_opening, Oracle};
pub use plan::{first_actions, Plan, PlanError};

use crate::strategy::Strategy;
use crate::truth::Truth;

/// Names of the native bounds.
pub(crate) const NATIVE_BOUNDS: &[&str] = &["oracle"];

/// A native bound by name, planning under `truth`.
pub fn native(name: &str, truth: &Truth) -> Option<Box<dyn Strategy + Send>> {
    match name {
        "oracle" => Some(Box::new(Oracle::new(truth.clone()))),
        _ => None,
    }
}

#[cfg(test)]
mod tests;
