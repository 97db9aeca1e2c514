//! `oracle`: knows the true mechanism and acts along a shortest opening sequence.
//!
//! The search is [`super::plan`]'s A* over (configuration, goals opened so far). Every action
//! that starts some shortest sequence is a candidate; ties are broken by the trial's generator. Once the box is
//! solved (or cannot be), the oracle acts uniformly at random: its job, being the bound for
//! opening, is done.

use super::plan::{first_actions, PlanError};
use crate::history::{start_of, EverOpen};
use crate::rng::TrialRng;
use crate::strategy::{choose_uniform, DecisionContext, Strategy, StrategyError};
use crate::truth::Truth;

/// The oracle strategy.
pub struct Oracle {
    truth: Truth,
}

impl Oracle {
    /// An oracle for the box whose truth is `truth`.
    pub fn new(truth: Truth) -> Oracle {
        Oracle { truth }
    }
}

impl Strategy for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        _scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        let ever_open = EverOpen::after(&start_of(ctx.history, &ctx.config), ctx.history);
        let plan = first_actions(&self.truth, &ctx.config, &ever_open)
            .map_err(|e| StrategyError::Bound(e.to_string()))?;
        let candidates: Vec<usize> = match plan {
            Some(plan) if !plan.first.is_empty() => plan.first,
            _ => (0..ctx.n_joints()).collect(),
        };
        Ok(choose_uniform(&candidates, rng))
    }
}

/// One shortest opening sequence from the box's initial configuration (the lowest-index choice
/// at each step), `Ok(None)` if the goal cannot be reached.
pub fn shortest_opening(truth: &Truth) -> Result<Option<Vec<usize>>, PlanError> {
    let mut c = truth.initial().clone();
    let mut ever_open = EverOpen::starting_at(c.clone());
    let mut sequence = Vec::new();
    loop {
        let Some(plan) = first_actions(truth, &c, &ever_open)? else {
            return Ok(None);
        };
        let Some(&j) = plan.first.first() else {
            return Ok(Some(sequence));
        };
        sequence.push(j);
        c = c.flipped(j);
        ever_open.record(&c);
    }
}
