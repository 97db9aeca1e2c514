//! The history of a trial as strategies see it: what was actuated, perceived and moved.

use crate::config::Config;

/// One past action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The joint actuated.
    pub joint: usize,
    /// The configuration before the action.
    pub config_before: Config,
    /// The configuration after the action.
    pub config_after: Config,
    /// The perceived locking state (true = locked); `None` when a phase failed.
    pub observed: Option<bool>,
    /// Whether the joint moved.
    pub moved: bool,
}
