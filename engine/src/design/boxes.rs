//! Random lockboxes of a family and size, for a design search (docs/fitting.md, "Planning an
//! experiment").
//!
//! A generated box hides an opening order: a random permutation `π` of its joints, `π[0]` free
//! and the goal `π[N−1]`. Every joint after the first has a *first locker*, an earlier joint of
//! the order that locks it while closed — the joint just before it (`chain`), or any earlier
//! one (`tree`). `two_to_one` of them also get a *second locker* (a 2-to-1 dependency, as the
//! robot box has): an earlier joint locking it while closed, or a later joint locking it while
//! open (robot.toml's "locks the previous one once open"). Either kind of second locker keeps
//! `π` an opening sequence — when `π[i]` is opened, every earlier joint is open and every later
//! one closed — so every generated box can be opened in `N` actions.
//!
//! The box is written as layout TOML and read back through [`Layout::parse`], so it is checked
//! exactly as a file would be, and the text can be saved and used like any shipped layout.
//! Joints are doors turning 0 … 90 degrees at random points of a 10 × 10 square (distances
//! matter to the expert heuristic and the distance-based priors).

use std::fmt::Write;

use rand::seq::SliceRandom;
use rand::Rng;

use crate::layout::Layout;
use crate::rng::rng_from_seed;

/// How the first lockers are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Each joint of the order is locked by the one before it.
    Chain,
    /// Each joint of the order is locked by a uniformly drawn earlier one.
    Tree,
}

impl Family {
    /// `chain` or `tree`.
    pub fn named(name: &str) -> Option<Family> {
        match name {
            "chain" => Some(Family::Chain),
            "tree" => Some(Family::Tree),
            _ => None,
        }
    }

    /// The name a file gives it.
    pub fn name(self) -> &'static str {
        match self {
            Family::Chain => "chain",
            Family::Tree => "tree",
        }
    }
}

/// One rule of a generated box: `locker` locks `target` while closed (or open).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rule {
    /// The locking joint.
    pub locker: usize,
    /// The locked joint.
    pub target: usize,
    /// Whether the rule holds while the locker is open (else while it is closed).
    pub while_open: bool,
}

/// A generated box before it is a layout: what was drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawn {
    /// The layout's name.
    pub name: String,
    /// The family it was drawn from.
    pub family: Family,
    /// The hidden opening order.
    pub order: Vec<usize>,
    /// Every rule, first lockers first (in order of their target in `order`).
    pub rules: Vec<Rule>,
    /// Each joint's location.
    pub locations: Vec<(f64, f64)>,
}

/// Draws box `name` of `family` with `joints` joints, `two_to_one` of them with a second
/// locker, from `seed`. Needs `joints ≥ 2`, `two_to_one ≤ joints − 1`, and `joints ≥ 3` when
/// `two_to_one > 0` (two joints leave a second locker nowhere to come from); the file reader
/// checks them.
pub fn draw(family: Family, joints: usize, two_to_one: usize, seed: u64, name: &str) -> Drawn {
    let mut rng = rng_from_seed(seed);
    let mut order: Vec<usize> = (0..joints).collect();
    order.shuffle(&mut rng);
    let mut rules = Vec::new();
    for i in 1..joints {
        let first = match family {
            Family::Chain => i - 1,
            Family::Tree => rng.gen_range(0..i),
        };
        rules.push(Rule {
            locker: order[first],
            target: order[i],
            while_open: false,
        });
    }
    // The joints that get a second locker, among those with a first one.
    let mut targets: Vec<usize> = (1..joints).collect();
    targets.shuffle(&mut rng);
    let mut chosen: Vec<usize> = targets.into_iter().take(two_to_one).collect();
    chosen.sort_unstable();
    for i in chosen {
        let first = rules[i - 1].locker;
        // Earlier joints other than the first locker (while closed), later ones (while open).
        let mut options: Vec<(usize, bool)> = (0..i)
            .map(|k| order[k])
            .filter(|&k| k != first)
            .map(|k| (k, false))
            .collect();
        options.extend((i + 1..joints).map(|k| (order[k], true)));
        if let Some(&(locker, while_open)) = options.choose(&mut rng) {
            rules.push(Rule {
                locker,
                target: order[i],
                while_open,
            });
        }
    }
    let locations = (0..joints)
        .map(|_| {
            let x: f64 = rng.gen_range(0..=100) as f64 / 10.0;
            let y: f64 = rng.gen_range(0..=100) as f64 / 10.0;
            (x, y)
        })
        .collect();
    Drawn {
        name: name.to_string(),
        family,
        order,
        rules,
        locations,
    }
}

impl Drawn {
    /// The box as layout TOML, with a comment saying how it was drawn.
    pub fn to_toml(&self, how: &str) -> String {
        let n = self.order.len();
        let mut t = String::new();
        let _ = writeln!(t, "# {}: a generated box ({how}).", self.name);
        let order: Vec<String> = self.order.iter().map(|j| format!("j{j}")).collect();
        let _ = writeln!(t, "# Opening order: {}.", order.join(", "));
        let _ = writeln!(t, "name = \"{}\"", self.name);
        let _ = writeln!(t, "family = \"{}\"", self.family.name());
        let _ = writeln!(
            t,
            "description = \"Generated: {n} doors, {} rules, opening order {}.\"",
            self.rules.len(),
            order.join(" ")
        );
        let _ = writeln!(t, "goals = [\"j{}\"]", self.order[n - 1]);
        for (j, (x, y)) in self.locations.iter().enumerate() {
            let _ = writeln!(
                t,
                "\n[[joint]]\nname = \"j{j}\"\nkind = \"revolute\"\nlocation = [{x:?}, {y:?}]\nrange = [0, 90]"
            );
        }
        for r in &self.rules {
            let (interval, when) = if r.while_open {
                ("[45, 90]", "open")
            } else {
                ("[0, 45]", "closed")
            };
            let _ = writeln!(
                t,
                "\n# j{} is locked while j{} is {when}.\n[[rule]]\nlocker = \"j{}\"\ntarget = \"j{}\"\ninterval = {interval}",
                r.target, r.locker, r.locker, r.target
            );
        }
        t
    }

    /// The box as a checked layout (its TOML read back).
    pub fn layout(&self, how: &str) -> Layout {
        Layout::parse(&self.to_toml(how), &format!("{}.toml", self.name))
            .expect("a generated box is a valid layout")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    /// Opens the box by `order` under its truth: each joint, when tried in turn, must be free.
    fn opens_in_order(layout: &Layout, order: &[usize]) -> bool {
        let truth = layout.truth();
        let mut c = layout.initial_config();
        for &j in order {
            if truth.lock_probability(j, &c) > 0.0 {
                return false;
            }
            c = c.flipped(j);
        }
        c == Config::from_open(vec![true; order.len()])
    }

    #[test]
    fn every_generated_box_opens_by_its_order_and_has_its_two_to_one_joints() {
        for (family, n, k) in [
            (Family::Chain, 5, 2),
            (Family::Tree, 6, 3),
            (Family::Chain, 3, 2),
            (Family::Tree, 2, 0),
        ] {
            for seed in 0..50 {
                let d = draw(family, n, k, seed, "g-1");
                let layout = d.layout("test");
                assert!(opens_in_order(&layout, &d.order), "{family:?} {seed}");
                let truth = layout.truth();
                let two: usize = (0..n).filter(|&j| truth.lockers(j).len() == 2).count();
                assert_eq!(two, k, "{family:?} {seed}: {:?}", d.rules);
                // The first joint of the order is free, every other has a locker.
                assert!(truth.lockers(d.order[0]).is_empty());
                assert!((1..n).all(|i| !truth.lockers(d.order[i]).is_empty()));
                assert_eq!(layout.goals(), &[d.order[n - 1]]);
                // Only the order's first joint is free at the start.
                let free: Vec<usize> = (0..n)
                    .filter(|&j| truth.lock_probability(j, &layout.initial_config()) == 0.0)
                    .collect();
                assert_eq!(free, vec![d.order[0]], "{family:?} {seed}");
            }
        }
    }

    #[test]
    fn a_chain_locks_each_joint_by_its_predecessor_and_the_seed_fixes_the_box() {
        let d = draw(Family::Chain, 5, 0, 3, "c");
        for i in 1..5 {
            assert_eq!(d.rules[i - 1].locker, d.order[i - 1]);
            assert_eq!(d.rules[i - 1].target, d.order[i]);
        }
        assert_eq!(d, draw(Family::Chain, 5, 0, 3, "c"));
        assert_ne!(d.order, draw(Family::Chain, 5, 0, 4, "c").order);
    }
}
