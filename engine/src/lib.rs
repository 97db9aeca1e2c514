//! lockbox: physical exploration of lockboxes.
//!
//! A lockbox is a puzzle of joints that lock each other. A robot actuates one joint at a time,
//! observes whether it moved, keeps an exact Bayesian belief over which joint locks which, and
//! picks its next action by an exploration strategy. This crate is the engine: layouts, the
//! simulated robot, the belief, strategies (native and Rhai-scripted), metrics and experiments.
//! The science is `SPEC.md`; the architecture is `ARCHITECTURE.md`.

pub mod belief;
pub mod config;
pub mod experiment;
pub mod history;
pub mod layout;
pub mod metrics;
pub mod rng;
pub mod script;
pub mod sim;
pub mod strategy;

#[cfg(test)]
mod test_support;
