//! The ground truth of a lockbox, seen at the resolution of configurations.
//!
//! Metrics (docs/model.md §4) and bounds such as the oracle compare the belief against the true mechanism. They
//! need it as the belief sees the box: each joint at one of its two limits. A lock rule engages
//! when its locker's position lies in the rule's interval; at a configuration the locker sits at
//! its closed or open limit, so each rule reduces to "engages when the locker is closed" and/or
//! "engages when the locker is open", with its probability.

use crate::config::Config;

/// One lock rule, reduced to the two limits of its locker.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteRule {
    /// The joint whose position decides whether the rule engages.
    pub locker: usize,
    /// The joint the rule locks.
    pub target: usize,
    /// Whether the rule's interval contains the locker's closed limit.
    pub engages_when_closed: bool,
    /// Whether the rule's interval contains the locker's open limit.
    pub engages_when_open: bool,
    /// Probability that the rule engages each time the target is tried (1 for a plain lock).
    pub probability: f64,
    /// The rule's group: rules of one group lock their target only when all of them engage;
    /// `None` for a rule that locks on its own.
    pub group: Option<usize>,
}

impl DiscreteRule {
    /// Whether the rule is active (could engage) at configuration `c`.
    #[inline]
    pub fn active_at(&self, c: &Config) -> bool {
        if c.is_open(self.locker) {
            self.engages_when_open
        } else {
            self.engages_when_closed
        }
    }
}

/// The true mechanism at configuration resolution: lockers, locking probabilities, goals.
#[derive(Clone, Debug)]
pub struct Truth {
    n_joints: usize,
    rules: Vec<DiscreteRule>,
    /// `lockers[j]`: the distinct joints appearing in `j`'s rules, ascending.
    lockers: Vec<Vec<usize>>,
    /// `rules_on[j]`: the indices of `j`'s rules, in file order (what `lock_probability` reads).
    rules_on: Vec<Vec<usize>>,
    goals: Vec<usize>,
    initial: Config,
}

impl Truth {
    /// Builds the truth of a box with `n_joints` joints, its rules, goal joints and initial
    /// configuration. Indices must be `< n_joints` (the layout loader guarantees it).
    pub fn new(
        n_joints: usize,
        rules: Vec<DiscreteRule>,
        goals: Vec<usize>,
        initial: Config,
    ) -> Truth {
        let mut lockers = vec![Vec::new(); n_joints];
        let mut rules_on = vec![Vec::new(); n_joints];
        for (index, rule) in rules.iter().enumerate() {
            rules_on[rule.target].push(index);
        }
        for rule in &rules {
            let list: &mut Vec<usize> = &mut lockers[rule.target];
            if !list.contains(&rule.locker) {
                list.push(rule.locker);
            }
        }
        for list in &mut lockers {
            list.sort_unstable();
        }
        Truth {
            n_joints,
            rules,
            lockers,
            rules_on,
            goals,
            initial,
        }
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    /// The rules, reduced to limits.
    pub fn rules(&self) -> &[DiscreteRule] {
        &self.rules
    }

    /// `lockers(j)`: the ground-truth dependency of joint `j` (empty = independent).
    pub fn lockers(&self, j: usize) -> &[usize] {
        &self.lockers[j]
    }

    /// The goal joints: the box is solved when each has been at its open limit.
    pub fn goals(&self) -> &[usize] {
        &self.goals
    }

    /// The configuration the box starts in.
    pub fn initial(&self) -> &Config {
        &self.initial
    }

    /// Probability that joint `j` is locked when tried at configuration `c`: one minus the
    /// probability that no lock holds. A lock is an ungrouped rule, or a group of rules that
    /// holds when every one of them engages; rules engage independently.
    pub fn lock_probability(&self, j: usize, c: &Config) -> f64 {
        let mut free = 1.0;
        let on_j = &self.rules_on[j];
        for (at, &index) in on_j.iter().enumerate() {
            let rule = &self.rules[index];
            match rule.group {
                None if rule.active_at(c) => free *= 1.0 - rule.probability,
                None => {}
                // A group is counted once, at its first rule (a group's rules share a target).
                Some(g) if on_j[..at].iter().all(|&r| self.rules[r].group != Some(g)) => {
                    let mut holds = 1.0;
                    let members = on_j.iter().map(|&r| &self.rules[r]);
                    for member in members.filter(|r| r.group == Some(g)) {
                        holds *= if member.active_at(c) {
                            member.probability
                        } else {
                            0.0
                        };
                    }
                    free *= 1.0 - holds;
                }
                Some(_) => {}
            }
        }
        1.0 - free
    }

    /// Whether joint `j` is locked at `c`, counting a stochastic rule as engaged when its
    /// probability is at least one half (the most likely outcome).
    pub fn is_locked(&self, j: usize, c: &Config) -> bool {
        self.lock_probability(j, c) >= 0.5
    }
}

/// What can happen from a box's start: found by visiting every configuration it can reach.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reach {
    /// Per joint: whether some reachable configuration lets it move.
    pub movable: Vec<bool>,
    /// Per joint: whether it is open in some reachable configuration.
    pub ever_open: Vec<bool>,
    /// How many configurations are reachable.
    pub configurations: usize,
}

impl Reach {
    /// The goals that can never be opened, by index.
    pub fn unopenable_goals(&self, goals: &[usize]) -> Vec<usize> {
        goals
            .iter()
            .copied()
            .filter(|&g| !self.ever_open[g])
            .collect()
    }
}

impl Truth {
    /// Every configuration reachable from the start, moving one free joint at a time (a joint
    /// counts as free where its locking probability is below 1: a latch may stay disengaged).
    /// `None` when more than `budget` configurations are reachable: the question is then left
    /// open rather than answered slowly.
    pub fn reach(&self, budget: usize) -> Option<Reach> {
        let n = self.n_joints;
        let mut movable = vec![false; n];
        let mut ever_open = vec![false; n];
        let mut seen = std::collections::HashSet::from([self.initial.clone()]);
        let mut frontier = vec![self.initial.clone()];
        while let Some(c) = frontier.pop() {
            for j in 0..n {
                ever_open[j] |= c.is_open(j);
                if self.lock_probability(j, &c) >= 1.0 {
                    continue;
                }
                movable[j] = true;
                let next = c.flipped(j);
                if seen.insert(next.clone()) {
                    if seen.len() > budget {
                        return None;
                    }
                    frontier.push(next);
                }
            }
        }
        Some(Reach {
            movable,
            ever_open,
            configurations: seen.len(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_locks_follow_the_previous_joint() {
        let t = crate::test_support::chain(3);
        assert_eq!(t.lockers(0), &[] as &[usize]);
        assert_eq!(t.lockers(2), &[1]);
        assert!(!t.is_locked(0, &Config::CLOSED));
        assert!(t.is_locked(1, &Config::CLOSED));
        assert!(!t.is_locked(1, &Config::from_word(0b001)));
        assert!(t.is_locked(2, &Config::from_word(0b001)));
    }

    #[test]
    fn reach_finds_what_a_lock_cycle_keeps_shut() {
        // A chain opens joint by joint: 4 configurations in a row, every joint movable.
        let chain = crate::test_support::chain(3);
        let reach = chain.reach(100).unwrap();
        assert_eq!(reach.movable, vec![true; 3]);
        assert_eq!(reach.ever_open, vec![true; 3]);
        assert!(reach.unopenable_goals(chain.goals()).is_empty());
        // A cycle 0 → 1 → 2 → 0 (each locked while its locker is closed): nothing ever moves.
        let rule = |locker, target| DiscreteRule {
            locker,
            target,
            engages_when_closed: true,
            engages_when_open: false,
            probability: 1.0,
            group: None,
        };
        let cycle = Truth::new(
            3,
            vec![rule(0, 1), rule(1, 2), rule(2, 0)],
            vec![2],
            Config::CLOSED,
        );
        let reach = cycle.reach(100).unwrap();
        assert_eq!((&reach.movable, reach.configurations), (&vec![false; 3], 1));
        assert_eq!(reach.unopenable_goals(cycle.goals()), vec![2]);
        // A budget smaller than the reachable set leaves the question open.
        assert_eq!(chain.reach(2), None);
    }

    #[test]
    fn stochastic_rules_combine_independently() {
        let rule = |locker, p| DiscreteRule {
            locker,
            target: 2,
            engages_when_closed: true,
            engages_when_open: false,
            probability: p,
            group: None,
        };
        let t = Truth::new(3, vec![rule(0, 0.5), rule(1, 0.5)], vec![2], Config::CLOSED);
        assert!((t.lock_probability(2, &Config::CLOSED) - 0.75).abs() < 1e-15);
        assert!((t.lock_probability(2, &Config::from_word(0b01)) - 0.5).abs() < 1e-15);
        assert_eq!(t.lock_probability(2, &Config::from_word(0b11)), 0.0);
    }
}
