//! Mechanisms the planner reads its opening distance from: one per joint, a hypothesis and which
//! of its cells are free, drawn from a belief (posterior sampling) or its most probable
//! structure, and the *relaxed* opening distance under one (what the oracle's A* heuristic
//! computes under a known mechanism, `bound::plan`). The native planner and the script API
//! (`ctx.plan_samples`, `b.map_mechanism`) share these functions, so a script planner and the
//! native one read the same distances.

use crate::belief::{Belief, JointBelief};
use crate::config::Config;

/// Most cells a sampled hypothesis has: `2^K` for `K ≤ 3` parents.
pub(crate) const MAX_CELLS: usize = 8;

/// Uniforms one joint's draw takes: one for the hypothesis, one per cell.
pub(crate) const UNIFORMS_PER_JOINT: usize = 1 + MAX_CELLS;

/// One joint's mechanism: its hypothesis and which of its cells are free (bit `z` set: the
/// joint moves when its parents are in cell `z`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Sampled {
    /// The hypothesis's index in the belief's space.
    pub(crate) hypothesis: u32,
    /// The free cells, one bit per cell.
    pub(crate) free: u8,
}

/// A mechanism for one joint drawn from its belief `joint` with the uniforms `u` (one for the
/// hypothesis, then one per cell): the hypothesis by inversion of the posterior; a cell with
/// readings locked when its predictive is ≥ ½ (the oracle's rule for a latch), a cell without
/// locked with its predictive probability.
pub(crate) fn sample_joint(belief: &Belief, joint: &JointBelief, u: &[f64]) -> Sampled {
    let posterior = joint.posterior();
    let total: f64 = posterior.iter().sum();
    let target = u[0] * total;
    let mut hypothesis = usize::MAX;
    let mut acc = 0.0;
    for (h, &p) in posterior.iter().enumerate() {
        acc += p;
        if p > 0.0 && target < acc {
            hypothesis = h;
            break;
        }
    }
    // Rounding may leave the running sum a little below the total: the last possible
    // hypothesis takes the rest.
    if hypothesis == usize::MAX {
        hypothesis = posterior.iter().rposition(|&p| p > 0.0).unwrap_or(0);
    }
    with_cells(belief, joint, hypothesis, |i, q| u[1 + i] < q)
}

/// The most probable mechanism for one joint: its most probable hypothesis (the lowest index
/// among ties), a cell with readings locked when its predictive is ≥ ½, a cell without readings
/// free (nothing says it locks: the plan it gives is one worth trying).
pub(crate) fn map_joint(belief: &Belief, joint: &JointBelief) -> Sampled {
    let posterior = joint.posterior();
    let mut hypothesis = 0;
    for (h, &p) in posterior.iter().enumerate() {
        if p > posterior[hypothesis] {
            hypothesis = h;
        }
    }
    with_cells(belief, joint, hypothesis, |_, _| false)
}

/// `hypothesis` with its cells: a cell with readings locked when its predictive `q` is ≥ ½,
/// one without as `empty(i, q)` says.
fn with_cells(
    belief: &Belief,
    joint: &JointBelief,
    hypothesis: usize,
    empty: impl Fn(usize, f64) -> bool,
) -> Sampled {
    let mut free = 0u8;
    for (i, z) in belief.space().cells_of(hypothesis).enumerate() {
        let (n1, n0) = joint.cell_counts(z);
        let q = belief.beta().locked_probability(n1, n0);
        let locked = if n1 + n0 > 0 { q >= 0.5 } else { empty(i, q) };
        if !locked {
            free |= 1 << i;
        }
    }
    Sampled {
        hypothesis: hypothesis as u32,
        free,
    }
}

/// The relaxed opening distance from `config` under the mechanism `of` (joint → its
/// [`Sampled`]) of a box whose hypotheses are `belief`'s: the actions until every goal of
/// `goals` not in `opened` has been at its open limit if a joint, once at a limit, counted as
/// being at both; `None` when it never can. `level` is scratch (per joint, the relaxed actions
/// until it can be at its closed and its open limit).
pub(crate) fn relaxed_distance(
    belief: &Belief,
    of: impl Fn(usize) -> Sampled,
    config: &Config,
    goals: &Config,
    opened: &Config,
    level: &mut Vec<[u32; 2]>,
) -> Option<u32> {
    let n = belief.n_joints();
    let hypotheses = belief.space().hypotheses();
    level.clear();
    level.resize(n, [u32::MAX; 2]);
    for (j, l) in level.iter_mut().enumerate() {
        l[config.bit(j)] = 0;
    }
    let mut changed = true;
    while changed {
        changed = false;
        for j in 0..n {
            let Sampled { hypothesis, free } = of(j);
            let parents = hypotheses[hypothesis as usize].parents();
            // The earliest a free cell of the parents can be reached.
            let mut moves_at = u32::MAX;
            for z in (0..1usize << parents.len()).filter(|z| free >> z & 1 == 1) {
                let mut at = 0;
                for (i, &k) in parents.iter().enumerate() {
                    at = at.max(level[k as usize][z >> i & 1]);
                }
                moves_at = moves_at.min(at);
            }
            if moves_at == u32::MAX {
                continue;
            }
            for b in 0..2 {
                let from = level[j][1 - b];
                if from == u32::MAX {
                    continue;
                }
                let reach = moves_at.max(from) + 1;
                if reach < level[j][b] {
                    level[j][b] = reach;
                    changed = true;
                }
            }
        }
    }
    let mut distance = 0;
    for g in goals.open_joints().filter(|&g| !opened.is_open(g)) {
        distance = distance.max(level[g][1]);
    }
    (distance != u32::MAX).then_some(distance)
}

/// The probability that `joint` reads locked at `config` when every cell with readings is
/// taken as deterministic, as the sampled mechanisms take it (locked when its predictive is
/// ≥ ½), and a cell without readings keeps its predictive: the branch weights of the
/// planner's look-ahead while the goal is unopened, so that trying a joint again where it
/// locked is worth nothing towards the goal, as under every sampled mechanism.
pub(crate) fn planned_locked(belief: &Belief, joint: &JointBelief, config: &Config) -> f64 {
    let space = belief.space();
    let mut locked = 0.0;
    for (h, &p) in joint.posterior().iter().enumerate() {
        if p <= 0.0 {
            continue;
        }
        let (n1, n0) = joint.cell_counts(space.cell_index(h, config));
        let q = belief.beta().locked_probability(n1, n0);
        locked += p * if n1 + n0 > 0 {
            if q >= 0.5 {
                1.0
            } else {
                0.0
            }
        } else {
            q
        };
    }
    locked.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::BetaPrior;
    use crate::test_support::uniform_belief;

    /// Joint `j`'s mechanism: hypothesis `h` (0 = I, 1 + k = joint k) with free cells `free`.
    fn m(h: u32, free: u8) -> Sampled {
        Sampled {
            hypothesis: h,
            free,
        }
    }

    #[test]
    fn the_relaxed_distance_of_a_chain_by_hand() {
        // Joint 0 free (I, its one cell free), joint 1 free while joint 0 is open (hypothesis
        // 0, cell c_0 = 1), joint 2 free while joint 1 is open: the goal (joint 2) opens after
        // 0, 1, 2 — three actions from 000, one from 010, none once it has been open.
        let belief = uniform_belief(3, BetaPrior::default());
        let chain = [m(0, 0b1), m(1, 0b10), m(2, 0b10)];
        let goal = Config::CLOSED.with(2, true);
        let mut level = Vec::new();
        let d = |c: Config, opened: Config, mech: &[Sampled], level: &mut Vec<[u32; 2]>| {
            relaxed_distance(&belief, |j| mech[j], &c, &goal, &opened, level)
        };
        assert_eq!(
            d(Config::CLOSED, Config::CLOSED, &chain, &mut level),
            Some(3)
        );
        let c = Config::CLOSED.with(1, true);
        assert_eq!(d(c, Config::CLOSED, &chain, &mut level), Some(1));
        assert_eq!(d(Config::CLOSED, goal.clone(), &chain, &mut level), Some(0));
        // Joint 1 free while joint 0 is *closed* (cell c_0 = 0): 1 then 2, two actions.
        let closed = [m(0, 0b1), m(1, 0b01), m(2, 0b10)];
        assert_eq!(
            d(Config::CLOSED, Config::CLOSED, &closed, &mut level),
            Some(2)
        );
        // The goal independent and locked (no free cell): it never opens.
        let stuck = [m(0, 0b1), m(1, 0b10), m(0, 0b0)];
        assert_eq!(d(Config::CLOSED, Config::CLOSED, &stuck, &mut level), None);
    }

    #[test]
    fn the_most_probable_mechanism_and_a_draw_read_the_cells_alike() {
        // Three joints, joint 1 read locked at 000 and free at 100: the posterior over
        // (I, 0, 1, 2) is (1, 6, 1, 1)/9 (docs/model.md §2, worked example), so its most
        // probable hypothesis is `0`, whose cells both hold a reading: c_0 = 0 locked
        // (predictive 11/12), c_0 = 1 free (1/12). A draw with u = 0.5 falls in `0` too
        // (cumulative 1/9 … 7/9) and reads its cells the same way, whatever their uniforms.
        let mut belief = uniform_belief(3, BetaPrior::default());
        belief.observe(1, &Config::CLOSED, true);
        belief.observe(1, &Config::CLOSED.with(0, true), false);
        let expected = m(1, 0b10);
        assert_eq!(map_joint(&belief, belief.joint(1)), expected);
        let mut u = [0.0; UNIFORMS_PER_JOINT];
        u[0] = 0.5;
        assert_eq!(sample_joint(&belief, belief.joint(1), &u), expected);
        // An untried joint: every hypothesis equally likely, the lowest index (I) most probable,
        // its empty cell free; a draw with u = 0.1 < ½ for its cell locks it.
        assert_eq!(map_joint(&belief, belief.joint(2)), m(0, 0b1));
        let mut u = [0.1; UNIFORMS_PER_JOINT];
        u[0] = 0.0;
        assert_eq!(sample_joint(&belief, belief.joint(2), &u), m(0, 0b0));
    }
}
