//! Shortest openings under a known mechanism: A* over (configuration, goals opened so far), with
//! an admissible, consistent heuristic from the box's dependency structure, and a budget.
//!
//! A plain breadth-first search visits every configuration it can reach before the shortest
//! opening's depth — exponential in the joint count (24 joints took seconds, 30 never ended).
//! The heuristic here is the *relaxed* distance to each unopened goal: the number of actions
//! needed if a joint, once moved to a limit, counted as being at both. On a chain it is exact,
//! so the search walks straight down the chain. It never overestimates and drops by at most one
//! per action, so A* still finds every shortest opening, and the same set of first actions the
//! breadth-first search found (a test compares the two).

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use thiserror::Error;

use crate::config::Config;
use crate::history::EverOpen;
use crate::truth::Truth;

/// States the search may hold before it gives up: about 100 MB.
pub const STATE_BUDGET: usize = 2_000_000;

/// A shortest opening from a state: its length and every action that begins one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// Actions needed (0: every goal has been open already).
    pub length: usize,
    /// The joints whose actuation begins a shortest opening, ascending (empty when solved).
    pub first: Vec<usize>,
}

/// Why no plan was found in time.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("the oracle's search for a shortest opening of this {joints}-joint box held more than {budget} states (about {megabytes} MB) without finishing; the box is too large to plan exactly")]
pub struct PlanError {
    /// The box's joint count.
    pub joints: usize,
    /// The state budget that was exceeded.
    pub budget: usize,
    /// Its memory, roughly.
    pub megabytes: usize,
}

/// A search state: the configuration and which goals have been open.
type State = (Config, Config);

/// The shortest openings from `c` (with `ever_open` joints opened before), within
/// [`STATE_BUDGET`]; `Ok(None)` when the goal can never be opened.
pub fn first_actions(
    truth: &Truth,
    c: &Config,
    ever_open: &EverOpen,
) -> Result<Option<Plan>, PlanError> {
    first_actions_within(truth, c, ever_open, STATE_BUDGET)
}

/// [`first_actions`] with a budget of `max_states` states.
pub(crate) fn first_actions_within(
    truth: &Truth,
    c: &Config,
    ever_open: &EverOpen,
    max_states: usize,
) -> Result<Option<Plan>, PlanError> {
    let goals = truth
        .goals()
        .iter()
        .fold(Config::CLOSED, |set, &g| set.with(g, true));
    let start: State = (c.clone(), ever_open.as_config().intersection(&goals));
    if start.1 == goals {
        return Ok(Some(Plan {
            length: 0,
            first: Vec::new(),
        }));
    }
    let relaxed = Relaxed::new(truth);
    let Some(h0) = relaxed.distance(&start, &goals) else {
        return Ok(None);
    };
    // Per state: the best depth found and the first actions (as a joint set) of the shortest
    // paths to it.
    let mut best: HashMap<State, (usize, Config)> =
        HashMap::from([(start.clone(), (0, Config::CLOSED))]);
    // Popped by f = g + h, then smaller g first, so that every shortest parent of a state is
    // expanded before it: its set of first actions is complete when it is popped.
    let mut open = BinaryHeap::from([Reverse((h0, 0usize, start))]);
    let mut found: Option<(usize, Config)> = None;
    while let Some(Reverse((f, g, state))) = open.pop() {
        if found.as_ref().is_some_and(|(length, _)| f > *length) {
            break;
        }
        let (known, via) = best[&state].clone();
        if g > known {
            continue; // a stale entry: the state was reached by a shorter path since
        }
        if state.1 == goals {
            let (_, mask) = found.get_or_insert((g, Config::CLOSED));
            *mask = mask.union(&via);
            continue;
        }
        for j in 0..truth.n_joints() {
            if truth.is_locked(j, &state.0) {
                continue;
            }
            let after = state.0.flipped(j);
            let opened = state.1.union(&after.intersection(&goals));
            let next: State = (after, opened);
            let Some(h) = relaxed.distance(&next, &goals) else {
                continue; // no opening from there at all
            };
            let via = if g == 0 {
                Config::CLOSED.flipped(j)
            } else {
                via.clone()
            };
            let depth = g + 1;
            match best.get(&next).map(|(d, _)| *d) {
                Some(d) if d < depth => {}
                Some(d) if d == depth => {
                    if let Some((_, mask)) = best.get_mut(&next) {
                        *mask = mask.union(&via);
                    }
                }
                known => {
                    if known.is_none() && best.len() >= max_states {
                        return Err(PlanError {
                            joints: truth.n_joints(),
                            budget: max_states,
                            megabytes: max_states * 50 / 1_000_000,
                        });
                    }
                    best.insert(next.clone(), (depth, via));
                    open.push(Reverse((depth + h, depth, next)));
                }
            }
        }
    }
    Ok(found.map(|(length, mask)| Plan {
        length,
        first: mask.open_joints().collect(),
    }))
}

/// The relaxed problem: a joint that has been at a limit counts as being there for good (and at
/// its other limit too, once it has been there). What is needed to move joint `j`: that every
/// lock on `j` which holds (probability ≥ ½, as the oracle plans) is lifted — a lock is one rule,
/// lifted when its locker is at a limit where the rule does not engage, or a group of rules,
/// lifted as soon as any one of them is.
struct Relaxed {
    /// Per joint, its locks; per lock, its rules: (locker, engages when closed, engages when
    /// open).
    locks_on: Vec<Vec<Vec<(usize, bool, bool)>>>,
}

impl Relaxed {
    fn new(truth: &Truth) -> Relaxed {
        let n = truth.n_joints();
        let mut locks_on: Vec<Vec<Vec<(usize, bool, bool)>>> = vec![Vec::new(); n];
        let mut seen_groups: Vec<usize> = Vec::new();
        for r in truth.rules() {
            let as_rule = |r: &crate::truth::DiscreteRule| {
                (r.locker, r.engages_when_closed, r.engages_when_open)
            };
            match r.group {
                None if r.probability >= 0.5 => locks_on[r.target].push(vec![as_rule(r)]),
                None => {}
                Some(g) if !seen_groups.contains(&g) => {
                    seen_groups.push(g);
                    let members: Vec<_> = truth
                        .rules()
                        .iter()
                        .filter(|m| m.group == Some(g))
                        .collect();
                    let holds: f64 = members.iter().map(|m| m.probability).product();
                    if holds >= 0.5 {
                        locks_on[r.target].push(members.into_iter().map(as_rule).collect());
                    }
                }
                Some(_) => {}
            }
        }
        Relaxed { locks_on }
    }

    /// A lower bound on the actions from `state` until every goal has been open; `None` when
    /// even the relaxed problem cannot open them all (nor then can the real one).
    fn distance(&self, state: &State, goals: &Config) -> Option<usize> {
        let n = self.locks_on.len();
        // level[j][b]: actions until joint j can be at limit b (0 closed, 1 open).
        let mut level = vec![[usize::MAX; 2]; n];
        for (j, l) in level.iter_mut().enumerate() {
            l[state.0.bit(j)] = 0;
        }
        let mut changed = true;
        while changed {
            changed = false;
            for j in 0..n {
                let mut need = 0;
                for lock in &self.locks_on[j] {
                    // The lock is lifted when its first rule can be: a rule engaging at both
                    // limits never is.
                    let mut lifted = usize::MAX;
                    for &(locker, when_closed, when_open) in lock {
                        let free_at = |b: usize| level[locker][b];
                        let earliest = match (when_closed, when_open) {
                            (true, false) => free_at(1),
                            (false, true) => free_at(0),
                            (false, false) => free_at(0).min(free_at(1)),
                            (true, true) => usize::MAX,
                        };
                        lifted = lifted.min(earliest);
                    }
                    need = need.max(lifted);
                }
                if need == usize::MAX {
                    continue;
                }
                for b in 0..2 {
                    let from = level[j][1 - b];
                    let reach = need.max(from).saturating_add(1);
                    if from != usize::MAX && reach < level[j][b] {
                        level[j][b] = reach;
                        changed = true;
                    }
                }
            }
        }
        let mut distance = 0;
        for g in (0..n).filter(|&g| goals.is_open(g) && !state.1.is_open(g)) {
            distance = distance.max(level[g][1]);
        }
        (distance != usize::MAX).then_some(distance)
    }
}
