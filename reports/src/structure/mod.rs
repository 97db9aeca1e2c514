//! Pictures of structure: a lockbox drawn as a graph of who locks whom ([`draw_box`]), what a
//! strategy's belief learned of it ([`learned`]), and a trial to step through ([`explore`]).
//!
//! The crate does not read layouts (it never depends on the engine): the caller describes the
//! box as a [`BoxGraph`] — the `lockbox` binary builds one from a layout file — and everything
//! here draws from that description and from results files.
//!
//! Where joints go: at their layout locations, `y` up. A 3-D location `(x, y, z)` is drawn in
//! the cabinet projection `(x + z/2 · cos 30°, y + z/2 · sin 30°)`: the front face `z = 0` as it
//! is, depth receding up and to the right at half scale, so a box measured in space reads as a
//! box drawn on paper and two joints at the same `(x, y)` but different depths stay apart.

mod canvas;
pub mod explore;
pub mod learned;
pub(crate) mod section;
mod svg;
mod write;

pub use learned::{EdgeWeights, LearnedStructure};
pub use svg::{draw_box, draw_sheet, BoxState};
pub use write::{write_drawings, Drawings};

/// Revolute or prismatic, as a layout says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A door or wheel: drawn as a circle.
    Revolute,
    /// A slide: drawn as a rounded square.
    Prismatic,
}

/// One joint of a box to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct GraphJoint {
    /// The joint's name.
    pub name: String,
    /// What moves.
    pub kind: JointKind,
    /// Its location, two or three coordinates (see the module's projection).
    pub location: Vec<f64>,
    /// Whether opening it is the box's goal.
    pub goal: bool,
    /// Whether it starts at its open limit.
    pub starts_open: bool,
}

/// One lock rule: `locker` locks `target` while the locker's position lies in `interval`.
#[derive(Clone, Debug, PartialEq)]
pub struct GraphRule {
    /// The locking joint (an index into [`BoxGraph::joints`]).
    pub locker: usize,
    /// The locked joint.
    pub target: usize,
    /// The locker's positions that engage the rule, in its own units.
    pub interval: (f64, f64),
    /// Probability that the rule engages when tried (below 1: a latch).
    pub probability: f64,
    /// A partial block: the target stops at this position instead of not moving.
    pub block_at: Option<f64>,
    /// The rule's AND-group: the rules of one group hold their target only while all engage.
    pub group: Option<usize>,
}

/// A lockbox as a picture needs it: joints, rules, and noise worth a mark.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BoxGraph {
    /// The layout's name (the `lockbox` column of results).
    pub name: String,
    /// The layout's free-text description.
    pub description: String,
    /// The joints, by index.
    pub joints: Vec<GraphJoint>,
    /// The lock rules, in file order.
    pub rules: Vec<GraphRule>,
    /// The simulator's nonzero noise settings, as `(name, probability)`, e.g.
    /// `("false_locked", 0.05)`; empty for an exact robot.
    pub noise: Vec<(String, f64)>,
}

/// An SVG document of this module made fit to sit inside HTML (or inside another SVG): without
/// its namespace URL, which the HTML parser supplies itself, so that a page names no address.
pub(crate) fn inline(svg: &str) -> String {
    svg.replace(" xmlns=\"http://www.w3.org/2000/svg\"", "")
}

impl BoxGraph {
    /// The true lockers of joint `j`: the joints of the rules on it, ascending, each once.
    pub fn lockers(&self, j: usize) -> Vec<usize> {
        let mut lockers: Vec<usize> = self
            .rules
            .iter()
            .filter(|r| r.target == j)
            .map(|r| r.locker)
            .collect();
        lockers.sort_unstable();
        lockers.dedup();
        lockers
    }

    /// The unit a joint's positions are in, as layouts write ranges: degrees or millimetres.
    pub fn unit(&self, j: usize) -> &'static str {
        match self.joints[j].kind {
            JointKind::Revolute => "°",
            JointKind::Prismatic => " mm",
        }
    }
}

#[cfg(test)]
pub(crate) mod test_boxes {
    use super::*;

    fn joint(name: &str, x: f64, y: f64) -> GraphJoint {
        GraphJoint {
            name: name.into(),
            kind: JointKind::Revolute,
            location: vec![x, y],
            goal: false,
            starts_open: false,
        }
    }

    fn rule(locker: usize, target: usize, group: Option<usize>) -> GraphRule {
        GraphRule {
            locker,
            target,
            interval: (0.0, 45.0),
            probability: 1.0,
            block_at: None,
            group,
        }
    }

    /// either-5 of lockboxes/: j1 ← j0, j2 ← j0, j3 ← {j1 AND j2}, j4 ← j3; goal j4.
    pub(crate) fn either_5() -> BoxGraph {
        let mut joints: Vec<GraphJoint> = (0..5)
            .map(|i| joint(&format!("j{i}"), i as f64, 0.0))
            .collect();
        joints[4].goal = true;
        let mut rules = vec![
            rule(0, 1, None),
            rule(0, 2, None),
            rule(1, 3, Some(0)),
            rule(2, 3, Some(0)),
            rule(3, 4, None),
        ];
        rules[1].interval = (45.0, 90.0);
        BoxGraph {
            name: "either-5".into(),
            description: "OR box".into(),
            joints,
            rules,
            noise: Vec::new(),
        }
    }
}
