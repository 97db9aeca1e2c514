//! The history of a trial as strategies see it: what was actuated, perceived and moved.

use crate::config::Config;

/// One past action.
#[derive(Clone, Debug, PartialEq)]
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

/// The joints that have been at their open limit at some time so far ("ever opened"): what
/// `not_opened` counts and what decides whether the box is solved (docs/model.md §4).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct EverOpen(Config);

impl EverOpen {
    /// Before any action: the joints open at the start.
    pub fn starting_at(start: Config) -> EverOpen {
        EverOpen(start)
    }

    /// After `history`, which began at `start`.
    pub fn after(start: &Config, history: &[Step]) -> EverOpen {
        let mut opened = EverOpen::starting_at(start.clone());
        for step in history {
            opened.record(&step.config_after);
        }
        opened
    }

    /// Notes that the box reached configuration `c`.
    pub fn record(&mut self, c: &Config) {
        self.0 = self.0.union(c);
    }

    /// Whether joint `j` has been open.
    pub fn is_open(&self, j: usize) -> bool {
        self.0.is_open(j)
    }

    /// Whether every one of `joints` has been open (for the goals: the box is solved).
    pub fn includes_all(&self, joints: &[usize]) -> bool {
        joints.iter().all(|&j| self.is_open(j))
    }

    /// How many of the first `n` joints have never been open.
    pub fn never_opened(&self, n: usize) -> usize {
        (0..n).filter(|&j| !self.is_open(j)).count()
    }

    /// The set as a configuration (bit `j` set: joint `j` has been open).
    pub fn as_config(&self) -> &Config {
        &self.0
    }
}

/// The configuration a trial started in: before its first action, or now if it has none.
pub fn start_of(history: &[Step], now: &Config) -> Config {
    history
        .first()
        .map_or_else(|| now.clone(), |step| step.config_before.clone())
}
