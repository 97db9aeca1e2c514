//! `oracle`: knows the true mechanism and acts along a shortest opening sequence.
//!
//! Breadth-first search over (configuration, goals opened so far). Every action that starts some
//! shortest sequence is a candidate; ties are broken by the trial's generator. Once the box is
//! solved (or cannot be), the oracle acts uniformly at random: its job, being the bound for
//! opening, is done.

use std::collections::HashMap;

use crate::config::Config;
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
        let ever_open = EverOpen::after(start_of(ctx.history, ctx.config), ctx.history);
        let first = first_actions(&self.truth, ctx.config, ever_open);
        let candidates: Vec<usize> = match first {
            Some((_, mask)) if mask != 0 => (0..ctx.n_joints())
                .filter(|&j| mask >> j & 1 == 1)
                .collect(),
            _ => (0..ctx.n_joints()).collect(),
        };
        Ok(choose_uniform(&candidates, rng))
    }
}

fn goal_mask(truth: &Truth) -> u64 {
    truth.goals().iter().fold(0, |m, &g| m | 1 << g)
}

/// The length of a shortest opening sequence from `c` (with `ever_open` joints already opened)
/// and the set (bit mask) of actions that begin one; `None` if the goal cannot be reached.
/// Length 0 (mask 0) when the box is already solved.
pub fn first_actions(truth: &Truth, c: Config, ever_open: EverOpen) -> Option<(usize, u64)> {
    let goals = goal_mask(truth);
    let start = (c.0, ever_open.as_config().0 & goals);
    if start.1 == goals {
        return Some((0, 0));
    }
    // For each reached state: its depth and the set of first actions of shortest paths to it.
    let mut reached: HashMap<(u64, u64), (usize, u64)> = HashMap::new();
    reached.insert(start, (0, 0));
    let mut frontier = vec![start];
    let mut depth = 0;
    while !frontier.is_empty() {
        depth += 1;
        let mut next: Vec<(u64, u64)> = Vec::new();
        let mut found = 0u64;
        for &(bits, opened) in &frontier {
            let origin = reached[&(bits, opened)].1;
            for j in 0..truth.n_joints() {
                if truth.is_locked(j, Config(bits)) {
                    continue;
                }
                let after = Config(bits).flipped(j);
                let state = (after.0, opened | (after.0 & goals));
                let via = if depth == 1 { 1 << j } else { origin };
                if state.1 == goals {
                    found |= via;
                }
                match reached.get_mut(&state) {
                    Some((d, mask)) if *d == depth => *mask |= via,
                    Some(_) => {}
                    None => {
                        reached.insert(state, (depth, via));
                        next.push(state);
                    }
                }
            }
        }
        if found != 0 {
            return Some((depth, found));
        }
        frontier = next;
    }
    None
}

/// One shortest opening sequence from the box's initial configuration (the lowest-index choice
/// at each step), or `None` if the goal cannot be reached.
pub fn shortest_opening(truth: &Truth) -> Option<Vec<usize>> {
    let mut c = truth.initial();
    let mut ever_open = EverOpen::starting_at(c);
    let mut sequence = Vec::new();
    loop {
        let (length, mask) = first_actions(truth, c, ever_open)?;
        if length == 0 {
            return Some(sequence);
        }
        let j = mask.trailing_zeros() as usize;
        sequence.push(j);
        c = c.flipped(j);
        ever_open.record(c);
    }
}
