//! The oracle by hand, and its A* search against the plain breadth-first search it replaced.

use std::collections::HashMap;

use proptest::prelude::*;

use super::plan::{first_actions, first_actions_within, Plan};
use super::shortest_opening;
use crate::config::Config;
use crate::history::EverOpen;
use crate::test_support::chain;
use crate::truth::{DiscreteRule, Truth};

/// The breadth-first search the oracle used before: every state up to the shortest depth. Kept
/// as the definition the A* search must agree with.
fn breadth_first(truth: &Truth, c: &Config, ever_open: &EverOpen) -> Option<Plan> {
    let goals = truth.goals().iter().fold(0u64, |m, &g| m | 1 << g);
    let word = |c: &Config| {
        c.as_word()
            .expect("the breadth-first search is kept for boxes of ≤ 64 joints")
    };
    let start = (word(c), word(ever_open.as_config()) & goals);
    if start.1 == goals {
        return Some(Plan {
            length: 0,
            first: vec![],
        });
    }
    let mut reached: HashMap<(u64, u64), (usize, u64)> = HashMap::from([(start, (0, 0))]);
    let mut frontier = vec![start];
    let mut depth = 0;
    while !frontier.is_empty() {
        depth += 1;
        let mut next = Vec::new();
        let mut found = 0u64;
        for &(bits, opened) in &frontier {
            let origin = reached[&(bits, opened)].1;
            for j in 0..truth.n_joints() {
                if truth.is_locked(j, &Config::from_word(bits)) {
                    continue;
                }
                let after = Config::from_word(bits).flipped(j);
                let state = (word(&after), opened | (word(&after) & goals));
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
            let first = (0..truth.n_joints())
                .filter(|&j| found >> j & 1 == 1)
                .collect();
            return Some(Plan {
                length: depth,
                first,
            });
        }
        frontier = next;
    }
    None
}

fn rule(locker: usize, target: usize, closed: bool, open: bool, p: f64) -> DiscreteRule {
    DiscreteRule {
        locker,
        target,
        engages_when_closed: closed,
        engages_when_open: open,
        probability: p,
        group: None,
    }
}

#[test]
fn oracle_finds_shortest_openings() {
    assert_eq!(shortest_opening(&chain(4)), Ok(Some(vec![0, 1, 2, 3])));
    // Opened-one: joint 1 locked while joint 0 is OPEN; joints 0 and 1 start free.
    let mut rules = chain(4).rules().to_vec();
    rules[0].engages_when_closed = false;
    rules[0].engages_when_open = true;
    let opened_one = Truth::new(4, rules, vec![3], Config::CLOSED);
    assert_eq!(shortest_opening(&opened_one), Ok(Some(vec![1, 2, 3])));
    // An impossible box: joint 1 locks itself whatever it does.
    let stuck = Truth::new(
        2,
        vec![rule(1, 1, true, true, 1.0)],
        vec![1],
        Config::CLOSED,
    );
    assert_eq!(shortest_opening(&stuck), Ok(None));
}

#[test]
fn a_long_chain_is_planned_at_once_and_an_exhausted_budget_is_an_error() {
    // 60 joints: the breadth-first search would never finish; the relaxed distance is exact on
    // a chain, so A* walks straight down it.
    let long = chain(60);
    let plan = first_actions(
        &long,
        &Config::CLOSED,
        &EverOpen::starting_at(Config::CLOSED),
    )
    .unwrap();
    assert_eq!(
        plan,
        Some(Plan {
            length: 60,
            first: vec![0]
        })
    );
    // Every joint free and two goals far apart: many ties, a small budget runs out.
    let free = Truth::new(24, vec![], vec![0, 23], Config::CLOSED);
    let err = first_actions_within(
        &free,
        &Config::CLOSED,
        &EverOpen::starting_at(Config::CLOSED),
        10,
    )
    .unwrap_err();
    assert!(err.to_string().contains("more than 10 states"), "{err}");
    let plan = first_actions(
        &free,
        &Config::CLOSED,
        &EverOpen::starting_at(Config::CLOSED),
    )
    .unwrap();
    assert_eq!(
        plan,
        Some(Plan {
            length: 2,
            first: vec![0, 23]
        })
    );
}

/// A random box of `n ≤ 6` joints: each rule a (locker, target, when closed, when open, p).
fn random_truth() -> impl Strategy<Value = (Truth, u64, u64)> {
    (2usize..=6)
        .prop_flat_map(|n| {
            let rules = prop::collection::vec(
                (
                    0..n,
                    0..n,
                    any::<bool>(),
                    any::<bool>(),
                    prop::sample::select(vec![1.0, 0.7, 0.4]),
                ),
                0..(2 * n),
            );
            let goals = prop::collection::btree_set(0..n, 1..=2);
            let bits = || 0..(1u64 << n);
            (Just(n), rules, goals, (bits(), bits()), bits())
        })
        .prop_map(|(n, rules, goals, (a, b), opened)| {
            // Sparse starts (each joint open with probability ¼), so that most goals are still shut.
            let start = a & b;
            let rules = rules
                .into_iter()
                .map(|(l, t, c, o, p)| rule(l, t, c, o, p))
                .collect();
            (
                Truth::new(
                    n,
                    rules,
                    goals.into_iter().collect(),
                    Config::from_word(start),
                ),
                start,
                opened & a & b,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// A* gives the shortest length and exactly the breadth-first set of first actions.
    #[test]
    fn a_star_agrees_with_breadth_first_search((truth, start, opened) in random_truth()) {
        let ever_open = EverOpen::starting_at(Config::from_word(opened | start));
        let c = Config::from_word(start);
        let expected = breadth_first(&truth, &c, &ever_open);
        prop_assert_eq!(first_actions(&truth, &c, &ever_open).unwrap(), expected);
    }
}

#[test]
fn a_star_agrees_with_breadth_first_search_along_walks_on_every_shipped_layout() {
    use rand::Rng;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../lockboxes");
    let mut rng = crate::rng::rng_from_seed(11);
    let mut compared = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let truth = crate::layout::Layout::load(&path).unwrap().truth();
        for _ in 0..5 {
            let mut c = truth.initial().clone();
            let mut ever_open = EverOpen::starting_at(c.clone());
            for _ in 0..12 {
                let expected = breadth_first(&truth, &c, &ever_open);
                assert_eq!(
                    first_actions(&truth, &c, &ever_open).unwrap(),
                    expected,
                    "{}",
                    path.display()
                );
                compared += 1;
                let j = rng.gen_range(0..truth.n_joints());
                if !truth.is_locked(j, &c) {
                    c = c.flipped(j);
                    ever_open.record(&c);
                }
            }
        }
    }
    assert_eq!(
        compared,
        23 * 5 * 12,
        "every shipped layout (the 19 of the reference set, robot-study, three two-locker boxes)"
    );
}
