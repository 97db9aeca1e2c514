//! Replaying a recording: the recorded trial run again, its robot a [`ReplayRobot`] and its
//! strategy the recorded choices, so that the belief and every metric are recomputed by the
//! same code as the live run — and come out identical to it.
//!
//! A recording cut short (a fault, a crash, a Ctrl-C) replays up to its last recorded action.

use crate::belief::{BetaPrior, Prior};
use crate::experiment::{run_trial, TrialError, TrialRecord, TrialSeeds, TrialSetup};
use crate::recording::{Recording, ReplayRobot};
use crate::rng::TrialRng;
use crate::strategy::{DecisionContext, Strategy, StrategyError};
use crate::truth::Truth;

/// A strategy that chooses what a recording chose, in order.
pub struct Replayed {
    name: String,
    joints: Vec<usize>,
}

impl Replayed {
    /// The choices of `recording`.
    pub fn new(recording: &Recording) -> Replayed {
        Replayed {
            name: recording.header.trial.strategy.clone(),
            joints: recording.actions.iter().map(|o| o.joint).collect(),
        }
    }
}

impl Strategy for Replayed {
    fn name(&self) -> &str {
        &self.name
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        _rng: &mut TrialRng,
        _scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        self.joints.get(ctx.step).copied().ok_or_else(|| {
            StrategyError::Script(format!(
                "the recording has {} actions, none for step {}",
                self.joints.len(),
                ctx.step
            ))
        })
    }
}

/// The trial of `recording` recomputed: its recorded actions, the recorded trial's Beta prior
/// `beta` and `prior`, measured against `truth` when one is given.
pub fn replay(
    recording: &Recording,
    beta: BetaPrior,
    prior: &mut dyn Prior,
    truth: Option<&Truth>,
) -> Result<TrialRecord, TrialError> {
    let trial = &recording.header.trial;
    let setup = TrialSetup {
        goals: &trial.goals,
        steps: recording.actions.len().min(trial.steps),
        beta,
        seeds: TrialSeeds {
            sim: trial.sim_seed,
            strategy: trial.seed,
        },
        trace: false,
        parents: trial.parents,
    };
    let mut robot = ReplayRobot::new(recording);
    let mut strategy = Replayed::new(recording);
    run_trial(&setup, &mut robot, truth, prior, &mut strategy)
}
