//! Lockbox layouts: a TOML file describing joints and lock rules, checked into a [`Layout`].
//!
//! The format is documented with an annotated example in `lockboxes/README.md`. Loading never
//! panics: a bad file gives a [`LayoutError`] naming the file, the line, the problem and the fix.
//!
//! ```
//! use lockbox::layout::Layout;
//!
//! let text = r#"
//! name = "pair-2"
//! [[joint]]
//! name = "door"
//! kind = "revolute"
//! location = [0, 0]
//! range = [0, 90]
//! [[joint]]
//! name = "slide"
//! kind = "prismatic"
//! location = [1, 0]
//! range = [0, 40]
//! [[rule]]        # the slide is locked while the door is closed
//! locker = "door"
//! target = "slide"
//! interval = [0, 45]
//! "#;
//! let layout = Layout::parse(text, "pair-2.toml").unwrap();
//! assert_eq!(layout.family(), "pair");
//! assert_eq!(layout.goals(), &[1]);
//! assert_eq!(layout.truth().lockers(1), &[0]);
//! ```

mod build;
mod error;
mod model;
mod raw;

use std::path::Path;

pub use crate::robot::{JointKind, Limit};
pub use error::LayoutError;
pub use model::{Joint, LockRule, Noise, PhaseFailures};

use crate::config::Config;
use crate::location::Location;
use crate::robot::{BoxDescription, JointInfo};
use crate::truth::{DiscreteRule, Truth};
use error::Locator;

/// A validated lockbox: joints, lock rules, goals and noise settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    name: String,
    family: String,
    description: String,
    joints: Vec<Joint>,
    rules: Vec<LockRule>,
    goals: Vec<usize>,
    noise: Noise,
}

impl Layout {
    /// Reads and checks the layout file at `path`.
    pub fn load(path: &Path) -> Result<Layout, LayoutError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|cause| LayoutError::Read {
            path: shown.clone(),
            cause,
        })?;
        Layout::parse(&text, &shown)
    }

    /// Checks layout `text`; `source` is the file name shown in errors.
    pub fn parse(text: &str, source: &str) -> Result<Layout, LayoutError> {
        let loc = Locator::new(text, source, error::LAYOUT_DOCS);
        let raw: raw::RawLayout = toml::from_str(text).map_err(|err| loc.toml_error(&err))?;
        build::build(raw, &loc)
    }

    /// The layout's name (the `lockbox` column of results).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A free-text description.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The family the layout belongs to, e.g. `serial` (the `family` column of results).
    pub fn family(&self) -> &str {
        &self.family
    }

    /// Number of joints, `N`.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// The joints, in file order (their indices are the joint numbers).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.info.name == name)
    }

    /// The joint names, by index.
    pub fn names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.info.name.clone()).collect()
    }

    /// The joint locations, by index.
    pub fn locations(&self) -> Vec<Location> {
        self.joints.iter().map(|j| j.info.location).collect()
    }

    /// The distance between joints `i` and `k`.
    pub fn distance(&self, i: usize, k: usize) -> f64 {
        self.joints[i]
            .info
            .location
            .distance(&self.joints[k].info.location)
    }

    /// What strategies and priors may know of the box: its joints and goals, not its rules.
    pub fn box_description(&self) -> BoxDescription {
        BoxDescription {
            joints: self.joint_infos(),
            goals: self.goals.clone(),
        }
    }

    /// The public facts of every joint, as a robot describes them.
    pub fn joint_infos(&self) -> Vec<JointInfo> {
        self.joints.iter().map(|j| j.info.clone()).collect()
    }

    /// The goal joints: the box is solved once each has been at its open limit.
    pub fn goals(&self) -> &[usize] {
        &self.goals
    }

    /// The lock rules, in file order.
    pub fn rules(&self) -> &[LockRule] {
        &self.rules
    }

    /// Perception noise and action failure rates (all zero unless the file sets them).
    pub fn noise(&self) -> &Noise {
        &self.noise
    }

    /// The configuration the box starts in: each joint at the limit nearest its initial position.
    pub fn initial_config(&self) -> Config {
        Config::from_open(self.joints.iter().map(|j| j.info.is_open_at(j.initial)))
    }

    /// The same box starting at `start` instead: every joint at the limit `start` gives it
    /// (open or closed), for designs that compare starting configurations. `start` must have
    /// one bit per joint; bits past the joints are ignored.
    pub fn starting_at(&self, start: &Config) -> Layout {
        let mut out = self.clone();
        for (j, joint) in out.joints.iter_mut().enumerate() {
            joint.initial = if start.is_open(j) {
                joint.info.open_limit()
            } else {
                joint.info.closed_limit()
            };
        }
        out
    }

    /// The ground truth at configuration resolution: each rule reduced to whether its interval
    /// holds the locker's closed limit and its open limit.
    pub fn truth(&self) -> Truth {
        let rules = self
            .rules
            .iter()
            .map(|rule| {
                let locker = &self.joints[rule.locker].info;
                DiscreteRule {
                    locker: rule.locker,
                    target: rule.target,
                    engages_when_closed: rule.covers(locker.closed_limit()),
                    engages_when_open: rule.covers(locker.open_limit()),
                    probability: rule.probability,
                    group: rule.group,
                }
            })
            .collect();
        Truth::new(
            self.n_joints(),
            rules,
            self.goals.clone(),
            self.initial_config(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serial_4_truth_is_a_chain() {
        let text = include_str!("../../../lockboxes/serial-4.toml");
        let layout = Layout::parse(text, "serial-4.toml").unwrap();
        let truth = layout.truth();
        let lockers: Vec<Vec<usize>> = (0..4).map(|j| truth.lockers(j).to_vec()).collect();
        assert_eq!(lockers, vec![vec![], vec![0], vec![1], vec![2]]);
        assert_eq!(truth.goals(), &[3]);
        assert_eq!(truth.initial(), &Config::CLOSED);
        // All locked but the first: only joint 0 is free at the start.
        let locked: Vec<bool> = (0..4)
            .map(|j| truth.is_locked(j, &Config::CLOSED))
            .collect();
        assert_eq!(locked, vec![false, true, true, true]);
    }

    #[test]
    fn partial_positions_count_as_the_nearest_limit() {
        let text = r#"
            name = "one"
            [[joint]]
            name = "a"
            kind = "prismatic"
            location = [0, 0]
            range = [0, 40]
            open = "lo"
            initial = 15
        "#;
        let layout = Layout::parse(text, "one.toml").unwrap();
        // Open is lo = 0, closed is hi = 40; 15 is nearer 0.
        assert_eq!(layout.initial_config(), Config::from_word(1));
        assert_eq!(layout.family(), "one");
        assert!(layout.noise().is_exact());
    }
}
