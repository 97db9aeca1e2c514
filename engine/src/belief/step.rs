//! A hypothetical step in closed form (docs/model.md §2–§3).
//!
//! Observing `ℓ` of a joint at configuration `c` multiplies each hypothesis's weight by its cell
//! predictive `q_h(ℓ)` and renormalises by `P(ℓ) = Σ_h p_h q_h(ℓ)`, so
//! `ln p'_h = ln p_h + ln q_h(ℓ) − ln P(ℓ)`. Everything a look-ahead scores therefore follows from
//! a few sums over the hypotheses of the belief the step is taken *from*, without building `b'`:
//!
//! - for any belief `a` over the same joint (the root of a look-ahead, or `b` itself),
//!   `KL(a ‖ b') = KL(a ‖ b) + ln P(ℓ) − Σ_h a_h ln q_h(ℓ)`. With `a = b` this is the one-step
//!   divergence; applied once per step it chains the divergence along any number of steps;
//! - `H[b'] = ln P(ℓ) − Σ_h p_h q_h(ℓ) (ln p_h + ln q_h(ℓ)) / P(ℓ)`.
//!
//! The sums are taken pairwise over the hypotheses in one fixed binary tree ([`fold`], and
//! [`Trees`] for the same tree kept in memory). The two-step look-ahead changes the cell of the
//! few hypotheses that read the bit the first step flipped; with a fixed tree it recomputes one
//! leaf-to-root path and gets, bit for bit, the number a fresh fold at the new configuration gives.
//! So every route to a score (the native strategies, `Belief::outcomes` with `Belief::kl`, the
//! scripts' `expected_kl`) adds the same terms in the same order, and they agree exactly.

/// A hypothesis-wise quantity that can be added up pairwise.
pub(crate) trait Sums: Copy {
    /// The sum over no hypotheses.
    const EMPTY: Self;
    /// The sum of two disjoint groups (commutative, like the `+` of each component).
    fn merge(self, other: Self) -> Self;
}

/// One cell's predictive `q(ℓ = 1)` and the logs of both predictives, `[ln q(0), ln q(1)]`.
///
/// Cached per cell by the joint's belief: they change only when that cell's counts change.
/// `q(0)` is `1 − q(1)`, as the predictive of the unlocked reading has always been computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cell {
    pub q_locked: f64,
    pub ln_q: [f64; 2],
}

impl Cell {
    /// The cell whose predictive of a locked reading is `q_locked`.
    #[inline]
    pub(crate) fn new(q_locked: f64) -> Cell {
        Cell {
            q_locked,
            ln_q: [(1.0 - q_locked).ln(), q_locked.ln()],
        }
    }
}

/// The sums behind one step's probabilities and divergences (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StepSums {
    /// `P(ℓ = 1) = Σ_h p_h q_h(1)`, `p` the posterior of the belief the step is taken from.
    pub p_locked: f64,
    /// `Σ_h a_h ln q_h(ℓ)` for `ℓ = 0, 1`, `a` the posterior the divergence is measured from.
    pub log_q: [f64; 2],
    /// The smallest and largest `q_h(1)` over the hypotheses of positive posterior: equal when
    /// every possible hypothesis predicts alike.
    lo: f64,
    hi: f64,
}

impl Sums for StepSums {
    const EMPTY: StepSums = StepSums {
        p_locked: 0.0,
        log_q: [0.0; 2],
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    #[inline]
    fn merge(self, o: StepSums) -> StepSums {
        StepSums {
            p_locked: self.p_locked + o.p_locked,
            log_q: [self.log_q[0] + o.log_q[0], self.log_q[1] + o.log_q[1]],
            // Plain comparisons: no NaN reaches here (f64::min would test for one).
            lo: if o.lo < self.lo { o.lo } else { self.lo },
            hi: if o.hi > self.hi { o.hi } else { self.hi },
        }
    }
}

impl StepSums {
    /// Hypothesis `h`'s share: posterior `p` in the belief stepped from, `a` in the reference.
    #[inline]
    pub(crate) fn leaf(p: f64, a: f64, cell: &Cell) -> StepSums {
        let possible = p > 0.0;
        StepSums {
            p_locked: p * cell.q_locked,
            log_q: [a * cell.ln_q[0], a * cell.ln_q[1]],
            lo: if possible {
                cell.q_locked
            } else {
                f64::INFINITY
            },
            hi: if possible {
                cell.q_locked
            } else {
                f64::NEG_INFINITY
            },
        }
    }

    /// `[P(ℓ = 0), P(ℓ = 1)]`: the outcomes' probabilities, unlocked first.
    #[inline]
    pub(crate) fn probabilities(&self) -> [f64; 2] {
        [1.0 - self.p_locked, self.p_locked]
    }

    /// Whether every possible hypothesis predicts alike. The step then multiplies every weight
    /// by the same factor, which the update leaves out exactly ([`super::JointBelief::observe`]):
    /// the posterior does not move, so its divergence is 0 and its entropy unchanged, exactly.
    #[inline]
    pub(crate) fn uninformative(&self) -> bool {
        self.lo >= self.hi
    }

    /// `KL(a ‖ b') − KL(a ‖ b) = ln P(ℓ) − Σ_h a_h ln q_h(ℓ)` for the outcome `locked`.
    #[inline]
    pub(crate) fn kl_step(&self, locked: bool) -> f64 {
        if self.uninformative() {
            return 0.0;
        }
        let l = locked as usize;
        self.probabilities()[l].ln() - self.log_q[l]
    }

    /// The probabilities and divergence steps of both outcomes (two logarithms).
    #[inline]
    pub(crate) fn score(&self) -> StepScore {
        StepScore {
            p: self.probabilities(),
            kl: [self.kl_step(false), self.kl_step(true)],
        }
    }
}

/// Both outcomes of a step: their probabilities and their [`StepSums::kl_step`], unlocked first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StepScore {
    pub p: [f64; 2],
    pub kl: [f64; 2],
}

impl StepScore {
    /// `E_ℓ kl_after(step_ℓ)`, added as every script adds `o.p * b.kl(o.belief)` over
    /// `b.outcomes(j)`: from 0, unlocked first.
    #[inline]
    pub(crate) fn expected_with(&self, mut kl_after: impl FnMut(f64) -> f64) -> f64 {
        let mut e = 0.0;
        for l in 0..2 {
            e += self.p[l] * kl_after(self.kl[l]);
        }
        e
    }

    /// `E_ℓ KL(a ‖ b')` when `KL(a ‖ b) = before` and the step changes only this joint.
    #[inline]
    pub(crate) fn expected_kl(&self, before: f64) -> f64 {
        self.expected_with(|step| before + step)
    }
}

/// The sums behind the entropy after a step: `Σ_h p_h q_h(ℓ) (ln p_h + ln q_h(ℓ))`, `ℓ = 0, 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct EntropySums {
    pub b: [f64; 2],
}

impl Sums for EntropySums {
    const EMPTY: EntropySums = EntropySums { b: [0.0; 2] };

    #[inline]
    fn merge(self, o: EntropySums) -> EntropySums {
        EntropySums {
            b: [self.b[0] + o.b[0], self.b[1] + o.b[1]],
        }
    }
}

impl EntropySums {
    /// Hypothesis `h`'s share, from its posterior and log posterior (`0 ln 0 = 0`).
    #[inline]
    pub(crate) fn leaf(p: f64, ln_p: f64, cell: &Cell) -> EntropySums {
        if p > 0.0 {
            let q = [1.0 - cell.q_locked, cell.q_locked];
            EntropySums {
                b: [
                    p * q[0] * (ln_p + cell.ln_q[0]),
                    p * q[1] * (ln_p + cell.ln_q[1]),
                ],
            }
        } else {
            EntropySums::EMPTY
        }
    }

    /// `H[b']` after the outcome `locked`, from the entropy `before` of the belief stepped from.
    ///
    /// Rounding can take the closed form a few ulps below 0 for a nearly certain posterior; an
    /// entropy is not negative, so it is clamped there.
    #[inline]
    pub(crate) fn entropy_after(&self, step: &StepSums, before: f64, locked: bool) -> f64 {
        if step.uninformative() {
            return before;
        }
        let l = locked as usize;
        let p = step.probabilities()[l];
        (p.ln() - self.b[l] / p).max(0.0)
    }
}

/// `Σ` of `leaf(0) … leaf(n − 1)`, pairwise over the tree of [`Trees`] (`n` rounded up to a
/// power of two, the missing leaves empty), without keeping the tree.
///
/// Leaves are joined eight at a time in registers (a subtree of the padded tree: more padding
/// joins only empty sums, which changes nothing), and the blocks go into a stack of complete
/// subtrees (a binary counter); the incomplete ones are joined from the smallest up, which is
/// how the padded tree joins them.
#[inline]
pub(crate) fn fold<S: Sums>(n: usize, mut leaf: impl FnMut(usize) -> S) -> S {
    const BLOCK: usize = 4;
    const DEPTH: usize = 20;
    assert!(n < BLOCK << (DEPTH - 1), "{n} hypotheses");
    let join8 = |x: [S; BLOCK]| x[0].merge(x[1]).merge(x[2].merge(x[3]));
    let mut stack = [S::EMPTY; DEPTH];
    let mut len = 0;
    let mut start = 0;
    while start < n {
        let mut x = [S::EMPTY; BLOCK];
        // One call site of `leaf` in a loop of fixed length: the compiler unrolls it and
        // inlines `leaf` (two call sites, one per block kind, it would not inline).
        for (i, slot) in x.iter_mut().enumerate() {
            if start + i < n {
                *slot = leaf(start + i);
            }
        }
        let mut x = join8(x);
        // Block b completes one subtree per trailing zero of b + 1.
        for _ in 0..(start / BLOCK + 1).trailing_zeros() {
            len -= 1;
            x = stack[len].merge(x);
        }
        stack[len] = x;
        len += 1;
        start += BLOCK;
    }
    let mut total = S::EMPTY;
    if len > 0 {
        len -= 1;
        total = stack[len];
        while len > 0 {
            len -= 1;
            total = stack[len].merge(total);
        }
    }
    total
}

/// Several trees of [`StepSums`] over the same number of leaves, kept in one buffer: node `i`
/// of a tree is the merge of nodes `2i` and `2i + 1`, the leaves sit at `width … 2 width`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Trees {
    width: usize,
    leaves: usize,
    nodes: Vec<StepSums>,
}

impl Trees {
    /// Room for `count` trees of `leaves` leaves each (reusing the buffer).
    pub(crate) fn reset(&mut self, count: usize, leaves: usize) {
        self.width = leaves.next_power_of_two();
        self.leaves = leaves;
        self.nodes.clear();
        self.nodes.resize(count * 2 * self.width, StepSums::EMPTY);
    }

    fn tree_mut(&mut self, t: usize) -> &mut [StepSums] {
        let size = 2 * self.width;
        &mut self.nodes[t * size..(t + 1) * size]
    }

    fn tree(&self, t: usize) -> &[StepSums] {
        let size = 2 * self.width;
        &self.nodes[t * size..(t + 1) * size]
    }

    /// Fills tree `t` from `leaf(0) … leaf(leaves − 1)`; its root is then [`fold`] of them.
    #[inline]
    pub(crate) fn build(&mut self, t: usize, mut leaf: impl FnMut(usize) -> StepSums) {
        let (width, leaves) = (self.width, self.leaves);
        let tree = self.tree_mut(t);
        for (h, node) in tree[width..width + leaves].iter_mut().enumerate() {
            *node = leaf(h);
        }
        for i in (1..width).rev() {
            tree[i] = tree[2 * i].merge(tree[2 * i + 1]);
        }
    }

    /// The root of tree `t`.
    #[inline]
    pub(crate) fn root(&self, t: usize) -> StepSums {
        // (With a single leaf, the leaf is node 1.)
        self.tree(t)[1]
    }

    /// The root of tree `t` with leaf `h` replaced by `value`: one path, the tree untouched.
    #[inline]
    pub(crate) fn root_with(&self, t: usize, h: usize, value: StepSums) -> StepSums {
        let tree = self.tree(t);
        let mut i = self.width + h;
        let mut node = value;
        while i > 1 {
            // The sibling is i ^ 1; the left child (even index) comes first.
            node = if i & 1 == 0 {
                node.merge(tree[i | 1])
            } else {
                tree[i & !1].merge(node)
            };
            i >>= 1;
        }
        node
    }

    /// The root of tree `t` with several leaves replaced: `changes` holds `(leaf, value)` with
    /// leaves ascending, and is used (with `scratch`) as the buffer of the paths' nodes. Each
    /// node on a changed path is merged once, from its children as they are after the changes,
    /// so the root has the bits of a tree built with those leaves ([`Trees::root_with`] for one).
    pub(crate) fn root_with_leaves(
        &self,
        t: usize,
        changes: &mut Vec<(usize, StepSums)>,
        scratch: &mut Vec<(usize, StepSums)>,
    ) -> StepSums {
        let tree = self.tree(t);
        if changes.is_empty() {
            return tree[1];
        }
        for change in changes.iter_mut() {
            change.0 += self.width;
        }
        while changes[0].0 > 1 {
            scratch.clear();
            let mut i = 0;
            while i < changes.len() {
                let (node, value) = changes[i];
                let merged = if node & 1 == 0 {
                    match changes.get(i + 1) {
                        Some(&(sibling, right)) if sibling == node | 1 => {
                            i += 1;
                            value.merge(right)
                        }
                        _ => value.merge(tree[node | 1]),
                    }
                } else {
                    tree[node & !1].merge(value)
                };
                scratch.push((node >> 1, merged));
                i += 1;
            }
            std::mem::swap(changes, scratch);
        }
        changes[0].1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sums(values: &[(f64, f64, f64, f64)]) -> Vec<StepSums> {
        values
            .iter()
            .map(|&(p, a, q, _)| {
                StepSums::leaf(
                    if p < 0.2 { 0.0 } else { p },
                    a,
                    &Cell::new(q.clamp(0.01, 0.99)),
                )
            })
            .collect()
    }

    proptest! {
        /// The fold without a tree, the tree's root and a root with one leaf replaced all add
        /// the same terms in the same tree: bit for bit equal.
        #[test]
        fn fold_tree_and_path_agree(
            values in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 1..140),
            replace in 0usize..140,
            new in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0),
        ) {
            let leaves = sums(&values);
            let n = leaves.len();
            let mut trees = Trees::default();
            trees.reset(2, n);
            trees.build(1, |h| leaves[h]);
            prop_assert_eq!(trees.root(1), fold(n, |h| leaves[h]));
            let h = replace % n;
            let value = sums(&[(new.0, new.1, new.2, 0.0)])[0];
            let mut changed = leaves.clone();
            changed[h] = value;
            prop_assert_eq!(trees.root_with(1, h, value), fold(n, |i| changed[i]));
        }
    }

    #[test]
    fn fold_of_few_leaves() {
        let leaf = |x: f64| StepSums::leaf(x, x, &Cell::new(0.5));
        assert_eq!(fold(0, |_| leaf(1.0)), StepSums::EMPTY);
        assert_eq!(fold(1, |_| leaf(0.25)).p_locked, 0.125);
        // ((a + b) + c): three leaves pad to four.
        let xs = [0.1, 0.2, 0.3];
        let expected = (0.1 * 0.5 + 0.2 * 0.5) + 0.3 * 0.5;
        assert_eq!(fold(3, |h| leaf(xs[h])).p_locked, expected);
        // Nine leaves: the first eight pairwise, then the ninth.
        let xs: Vec<f64> = (1..=9).map(|i| 1.0 / i as f64).collect();
        let t = |i: usize| xs[i] * 0.5;
        let eight = ((t(0) + t(1)) + (t(2) + t(3))) + ((t(4) + t(5)) + (t(6) + t(7)));
        assert_eq!(fold(9, |h| leaf(xs[h])).p_locked, eight + t(8));
        let mut trees = Trees::default();
        trees.reset(1, 1);
        trees.build(0, |_| leaf(0.25));
        assert_eq!(trees.root(0), leaf(0.25));
        assert_eq!(trees.root_with(0, 0, leaf(0.5)), leaf(0.5));
    }
}
