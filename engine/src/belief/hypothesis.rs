//! The hypothesis space: what `D^j` may be, and which Beta cell an observation falls in.
//!
//! A hypothesis is a set of parent joints whose configuration decides `j`'s locking; its cells
//! are the joint configurations of those parents (`2^|parents|` cells). The 1-to-1 model of SPEC §2
//! has the empty set `I` and every single joint; the multi-parent model ("Beyond 1-to-1") would add
//! sets of up to `K` joints. Strategies see only hypothesis indices, so a new space needs no change
//! to them.

use crate::config::Config;

/// Most parents one hypothesis may have.
pub const MAX_PARENTS: usize = 4;

/// One hypothesis about a joint's dependency: the joints whose configuration decides its locking.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hypothesis {
    parents: [u16; MAX_PARENTS],
    len: u8,
}

impl Hypothesis {
    /// `I`: no joint locks this one; a single cell.
    pub const INDEPENDENT: Hypothesis = Hypothesis {
        parents: [0; MAX_PARENTS],
        len: 0,
    };

    /// The hypothesis that joint `k`'s configuration decides the locking.
    pub fn single(k: usize) -> Hypothesis {
        let mut parents = [0; MAX_PARENTS];
        parents[0] = k as u16;
        Hypothesis { parents, len: 1 }
    }

    /// The parent joints, ascending.
    pub fn parents(&self) -> &[u16] {
        &self.parents[..self.len as usize]
    }

    /// Number of Beta cells: one per joint configuration of the parents.
    pub fn n_cells(&self) -> usize {
        1 << self.len
    }

    /// The cell `z_h(c)` an observation at configuration `c` falls in.
    #[inline]
    pub fn cell(&self, c: &Config) -> usize {
        let mut z = 0;
        for (i, &k) in self.parents().iter().enumerate() {
            z |= c.bit(k as usize) << i;
        }
        z
    }

    /// A short label: `I` or the parents joined by `+`, e.g. `2` or `1+3`.
    pub fn label(&self) -> String {
        if self.len == 0 {
            return "I".to_string();
        }
        let names: Vec<String> = self.parents().iter().map(|k| k.to_string()).collect();
        names.join("+")
    }
}

/// Which dependency model a space implements; decides what counts as consistent with the truth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// SPEC §2: `D^j ∈ {I, 0, …, N−1}`.
    OneToOne,
}

/// The hypotheses of every joint (the same list for each) and their cell layout.
#[derive(Clone, Debug)]
pub struct HypothesisSpace {
    model: Model,
    n_joints: usize,
    hypotheses: Vec<Hypothesis>,
    /// `cell_offset[h]`: where hypothesis `h`'s cells start in a joint's flat count array.
    cell_offset: Vec<usize>,
    n_cells: usize,
    /// `readers[k]`: the hypotheses with `k` among their parents, whose cell depends on `c_k`.
    readers: Vec<Vec<usize>>,
}

impl HypothesisSpace {
    /// The 1-to-1 model: index 0 is `I`, index `1 + k` is "joint `k` decides".
    pub fn one_to_one(n_joints: usize) -> HypothesisSpace {
        let mut hypotheses = vec![Hypothesis::INDEPENDENT];
        hypotheses.extend((0..n_joints).map(Hypothesis::single));
        HypothesisSpace::new(Model::OneToOne, n_joints, hypotheses)
    }

    /// The bytes the space's vectors hold (their capacities).
    pub fn heap_bytes(&self) -> usize {
        let readers: usize = self.readers.iter().map(|r| r.capacity()).sum();
        self.hypotheses.capacity() * size_of::<Hypothesis>()
            + (self.cell_offset.capacity() + readers + self.readers.capacity() * 3)
                * size_of::<usize>()
    }

    fn new(model: Model, n_joints: usize, hypotheses: Vec<Hypothesis>) -> HypothesisSpace {
        let mut cell_offset = Vec::with_capacity(hypotheses.len());
        let mut n_cells = 0;
        let mut readers = vec![Vec::new(); n_joints];
        for (index, h) in hypotheses.iter().enumerate() {
            cell_offset.push(n_cells);
            n_cells += h.n_cells();
            for &k in h.parents() {
                readers[k as usize].push(index);
            }
        }
        HypothesisSpace {
            model,
            n_joints,
            hypotheses,
            cell_offset,
            n_cells,
            readers,
        }
    }

    /// The model this space implements.
    pub fn model(&self) -> Model {
        self.model
    }

    /// Number of joints `N`.
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    /// Number of hypotheses per joint (`N + 1` for the 1-to-1 model).
    pub fn len(&self) -> usize {
        self.hypotheses.len()
    }

    /// Whether the space is empty (never, for a box with joints).
    pub fn is_empty(&self) -> bool {
        self.hypotheses.is_empty()
    }

    /// The hypotheses, in index order.
    pub fn hypotheses(&self) -> &[Hypothesis] {
        &self.hypotheses
    }

    /// Total number of cells over all hypotheses of one joint.
    pub fn n_cells(&self) -> usize {
        self.n_cells
    }

    /// Index into a joint's flat count array of hypothesis `h`'s cell at configuration `c`.
    #[inline]
    pub fn cell_index(&self, h: usize, c: &Config) -> usize {
        self.cell_offset[h] + self.hypotheses[h].cell(c)
    }

    /// The hypotheses whose cell depends on joint `k`'s bit: flipping `c_k` moves exactly these
    /// to another cell (in the 1-to-1 model, "joint `k` decides" alone).
    pub fn readers(&self, k: usize) -> &[usize] {
        &self.readers[k]
    }

    /// The range of hypothesis `h`'s cells in a joint's flat count array.
    pub fn cells_of(&self, h: usize) -> std::ops::Range<usize> {
        self.cell_offset[h]..self.cell_offset[h] + self.hypotheses[h].n_cells()
    }

    /// Whether hypothesis `h` is consistent with the true lockers of a joint (SPEC §4, metric 1):
    /// `I` when there are none; in the 1-to-1 model any one true locker.
    pub fn consistent(&self, h: usize, true_lockers: &[usize]) -> bool {
        let parents = self.hypotheses[h].parents();
        match self.model {
            Model::OneToOne => match parents {
                [] => true_lockers.is_empty(),
                [k] => true_lockers.contains(&(*k as usize)),
                _ => false,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_to_one_space_has_n_plus_one_hypotheses_and_cells() {
        let space = HypothesisSpace::one_to_one(3);
        assert_eq!(space.len(), 4);
        assert_eq!(space.n_cells(), 1 + 2 * 3);
        let c = Config::from_open([false, true, false]);
        assert_eq!(space.cell_index(0, &c), 0);
        assert_eq!(space.cell_index(1, &c), 1); // joint 0 closed: first cell of h=1
        assert_eq!(space.cell_index(2, &c), 4); // joint 1 open: second cell of h=2
        assert_eq!(space.hypotheses()[2].label(), "1");
        assert!(space.consistent(0, &[]));
        assert!(!space.consistent(0, &[1]));
        assert!(space.consistent(2, &[1, 2]) && space.consistent(3, &[1, 2]));
        assert!(!space.consistent(1, &[1, 2]));
        assert_eq!(space.readers(1), &[2]);
    }
}
