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
        Hypothesis::set(&[k])
    }

    /// The hypothesis that the joints `parents` (ascending, at most [`MAX_PARENTS`]) decide.
    pub fn set(parents: &[usize]) -> Hypothesis {
        debug_assert!(parents.len() <= MAX_PARENTS && parents.is_sorted());
        let mut stored = [0; MAX_PARENTS];
        for (slot, &k) in stored.iter_mut().zip(parents) {
            *slot = k as u16;
        }
        Hypothesis {
            parents: stored,
            len: parents.len() as u8,
        }
    }

    /// The parent joints, ascending.
    pub fn parents(&self) -> &[u16] {
        &self.parents[..self.len as usize]
    }

    /// Whether joint `k` is one of the parents.
    pub fn has_parent(&self, k: usize) -> bool {
        self.parents().contains(&(k as u16))
    }

    /// Number of Beta cells: one per joint configuration of the parents.
    pub fn n_cells(&self) -> usize {
        1 << self.len
    }

    /// The cell `z_h(c)` an observation at configuration `c` falls in.
    #[inline]
    pub fn cell(&self, c: &Config) -> usize {
        match self.len {
            // The 1-to-1 model's hypotheses, spelled out: the belief's hottest lookup.
            0 => 0,
            1 => c.bit(self.parents[0] as usize),
            _ => {
                let mut z = 0;
                for (i, &k) in self.parents().iter().enumerate() {
                    z |= c.bit(k as usize) << i;
                }
                z
            }
        }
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
    /// docs/model.md §2, "several lockers": `D^j` is a set of at most `max` joints (2 or 3),
    /// each configuration of the set with its own cell.
    ParentSets {
        /// The largest set size `K`.
        max: usize,
    },
}

/// Most parents the multi-parent model supports (`parents = 1 … 3`).
pub(crate) const MAX_MODEL_PARENTS: usize = 3;

/// `parents` as a parent-set size the belief has, or why not: the one check of every input
/// that names one (run, sweeps, candidates files, recordings, drivers), so all of them accept
/// and refuse the same values with the same words.
pub(crate) fn parents_size(parents: i64) -> Result<usize, String> {
    usize::try_from(parents)
        .ok()
        .filter(|k| (1..=MAX_MODEL_PARENTS).contains(k))
        .ok_or_else(|| {
            format!(
                "{parents} is not a parent-set size the belief has; use 1 (one locker or none) \
                 to {MAX_MODEL_PARENTS}"
            )
        })
}

/// The parent sets of a box of `n_joints` joints with at most `max` parents, in index order:
/// the empty set `I`, then every single joint `0 … N−1`, then every pair `{a, b}` (a < b) in
/// lexicographic order, then every triple. With `max = 1` this is the 1-to-1 list.
pub(crate) fn parent_sets(n_joints: usize, max: usize) -> Vec<Hypothesis> {
    let mut sets = vec![Hypothesis::INDEPENDENT];
    let mut current = Vec::with_capacity(max);
    for size in 1..=max.min(n_joints) {
        push_sets_of_size(n_joints, size, 0, &mut current, &mut sets);
    }
    sets
}

fn push_sets_of_size(
    n: usize,
    size: usize,
    from: usize,
    current: &mut Vec<usize>,
    out: &mut Vec<Hypothesis>,
) {
    if current.len() == size {
        out.push(Hypothesis::set(current));
        return;
    }
    for k in from..n {
        current.push(k);
        push_sets_of_size(n, size, k + 1, current, out);
        current.pop();
    }
}

/// How many parent sets [`parent_sets`] lists: `Σ_{s ≤ max} C(N, s)`.
pub(crate) fn count_parent_sets(n_joints: usize, max: usize) -> usize {
    let mut total = 0usize;
    let mut binomial = 1usize; // C(N, s)
    for s in 0..=max.min(n_joints) {
        total = total.saturating_add(binomial);
        binomial = binomial.saturating_mul(n_joints - s) / (s + 1);
    }
    total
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

    /// The multi-parent model with sets of at most `max` joints; with `max = 1`, exactly
    /// [`HypothesisSpace::one_to_one`].
    pub fn with_parents(n_joints: usize, max: usize) -> HypothesisSpace {
        if max <= 1 {
            return HypothesisSpace::one_to_one(n_joints);
        }
        let model = Model::ParentSets { max };
        HypothesisSpace::new(model, n_joints, parent_sets(n_joints, max))
    }

    /// The largest parent set a hypothesis may have (1 in the 1-to-1 model).
    pub fn max_parents(&self) -> usize {
        match self.model {
            Model::OneToOne => 1,
            Model::ParentSets { max } => max,
        }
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
    #[inline(always)]
    pub fn cell_index(&self, h: usize, c: &Config) -> usize {
        match self.model {
            // The belief's hottest lookup, in closed form: `I` has cell 0, "joint `k` decides"
            // (index `h = 1 + k`) the cells `2h − 1` (joint `k` closed) and `2h` (open); no
            // table is read.
            Model::OneToOne if h == 0 => 0,
            Model::OneToOne => 2 * h - 1 + c.bit(h - 1),
            Model::ParentSets { .. } => self.cell_offset[h] + self.hypotheses[h].cell(c),
        }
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
    /// `I` when there are none; in the 1-to-1 model any one true locker; with parent sets, the
    /// set of true lockers itself (`true_lockers` ascending).
    #[inline]
    pub fn consistent(&self, h: usize, true_lockers: &[usize]) -> bool {
        let parents = self.hypotheses[h].parents();
        match self.model {
            Model::OneToOne => match parents {
                [] => true_lockers.is_empty(),
                [k] => true_lockers.contains(&(*k as usize)),
                _ => false,
            },
            Model::ParentSets { .. } => {
                parents.len() == true_lockers.len()
                    && parents
                        .iter()
                        .zip(true_lockers)
                        .all(|(&a, &b)| a as usize == b)
            }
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

    #[test]
    fn parent_sets_are_listed_by_size_then_lexicographically() {
        let labels: Vec<String> = parent_sets(4, 2).iter().map(Hypothesis::label).collect();
        assert_eq!(
            labels,
            ["I", "0", "1", "2", "3", "0+1", "0+2", "0+3", "1+2", "1+3", "2+3"]
        );
        for (n, k) in [(4, 2), (6, 2), (12, 2), (6, 3), (2, 3), (5, 1)] {
            assert_eq!(
                parent_sets(n, k).len(),
                count_parent_sets(n, k),
                "N = {n}, K = {k}"
            );
        }
        assert_eq!(count_parent_sets(12, 2), 1 + 12 + 66);
        let one = HypothesisSpace::with_parents(5, 1);
        assert_eq!(one.model(), Model::OneToOne);
        assert_eq!(
            one.hypotheses(),
            HypothesisSpace::one_to_one(5).hypotheses()
        );
    }

    #[test]
    fn a_pair_has_four_cells_and_is_consistent_only_with_its_own_set() {
        let space = HypothesisSpace::with_parents(3, 2);
        // Hypotheses: I, 0, 1, 2, 0+1, 0+2, 1+2; cells 1 + 3·2 + 3·4.
        assert_eq!(space.len(), 7);
        assert_eq!(space.n_cells(), 1 + 6 + 12);
        let c = Config::from_open([true, false, true]);
        // 0+2: joint 0 open (bit 0 of the cell), joint 2 open (bit 1) → cell 3 of that set.
        assert_eq!(space.cell_index(5, &c), space.cells_of(5).start + 3);
        assert_eq!(space.cell_index(6, &c), space.cells_of(6).start + 2);
        assert!(space.consistent(5, &[0, 2]));
        assert!(!space.consistent(1, &[0, 2]) && !space.consistent(4, &[0, 2]));
        assert!(space.consistent(0, &[]) && space.consistent(2, &[1]));
        assert_eq!(space.readers(2), &[3, 5, 6]);
        assert_eq!(space.max_parents(), 2);
    }
}
