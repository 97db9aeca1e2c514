//! The log-likelihood of a fit's choices as a flat table, for the optimiser's thousands of
//! evaluations (docs/fitting.md, "Fitting").
//!
//! [`super::likelihood::log_likelihood`] walks the [`Choice`]s and, at every step of every
//! evaluation, scans the scores for `+∞`, allocates the softmax's arguments and takes `ln N` and
//! `ln |set|` again. None of that depends on `β` or `ε`. A [`ChoiceTable`] does it once: the
//! scores of every softmax step in one flat array with each step's best score beside it, and
//! every step whose `π(chosen)` does not depend on `β` (a choice set, the `+∞` joints, or any
//! step at `β = 0`) as one of a few distinct constants `(ln π, ln N)`, whose lapse mixture is
//! computed once per evaluation instead of once per step. An evaluation then allocates
//! nothing, and the exponential of a score equal to the best, which is 1, is not taken.
//!
//! Every number is computed by the same operations, in the same order, as the per-choice path
//! (the same products `β s_j`, the same sums taken joint by joint and step by step), so the two
//! give the same bits (tested), and a fit's every output is what it was before the table. That
//! is also why nothing cleverer is done: regrouping the sums, or precomputing `exp(β s)` across
//! `β`, would move the last digits of every fitted value.
//!
//! The optimiser evaluates some points more than once, and many `β` more than once with other
//! `ε` (the search is clamped to its box, so steps beyond an edge land on the same point or the
//! same `β`; the Hessian's points share three `β`): each table remembers the values it has
//! computed, and the softmax values `ln π` of the last few `β` it was asked for.

use std::cell::RefCell;
use std::collections::HashMap;

use super::likelihood::{lapse, softplus, Choice, Policy};

/// How one recorded step's probability is found.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Entry {
    /// `ln π(chosen)` does not depend on `β > 0`: the step's term is the table's constant
    /// `positive`, and `zero` at `β = 0` (where every softmax is uniform).
    Fixed { positive: usize, zero: usize },
    /// A softmax of `scores[start..start + len]`, every one below `+∞`, whose largest is
    /// `best`; `zero` as for [`Entry::Fixed`].
    Softmax {
        start: usize,
        len: usize,
        chosen: usize,
        best: f64,
        ln_n: f64,
        /// `1 / N`, for the derivatives' pass.
        inv_n: f64,
        zero: usize,
    },
}

/// A fit's choices, laid out for evaluating their log-likelihood at many `(β, ε)`.
#[derive(Debug)]
pub(crate) struct ChoiceTable {
    /// One entry per recorded step, in the order of the choices.
    entries: Vec<Entry>,
    /// The scores of every softmax step, concatenated.
    scores: Vec<f64>,
    /// The distinct `(ln π(chosen), ln N)` of the steps that do not depend on `β`.
    constants: Vec<(f64, f64)>,
    /// The lapse mixtures of `constants` at the `ε` being evaluated (scratch, so that an
    /// evaluation does not allocate).
    terms: RefCell<Vec<f64>>,
    /// The same for [`ChoiceTable::local`]: the constants' terms with their derivatives.
    local_terms: RefCell<Vec<[f64; 6]>>,
    /// The values computed so far, by the bits of `(β, logit ε)`.
    memo: RefCell<HashMap<(u64, u64), f64>>,
    /// `ln π(chosen)` of every softmax step at the last few `β`.
    rows: RefCell<Rows>,
    /// `(ln π, ∂ ln π, ∂² ln π)` in `ln β` of every softmax step at the last few `ln β`
    /// [`ChoiceTable::local`] was asked for, which every `ε` at those `β` reuses.
    moments: RefCell<Moments>,
}

/// How many `ln β` a table keeps the softmax moments of: the optimiser's grid of 29 (8 of
/// which the profile over `ε` looks at again for other modes) and the last few of a search.
const MOMENT_ROWS: usize = 48;

/// The softmax moments of a table at up to [`MOMENT_ROWS`] values of `ln β`, the least
/// recently used replaced first.
#[derive(Debug, Default)]
struct Moments {
    /// The bits of each row's `ln β`.
    keys: Vec<u64>,
    /// `(ln π, ∂ ln π, ∂² ln π)` of every softmax step, in table order, per row.
    values: Vec<Vec<[f64; 3]>>,
    /// When each row was last used, by `clock`.
    used: Vec<u64>,
    /// The number of lookups so far.
    clock: u64,
}

impl Moments {
    /// The row of `key`, computed by `fill` (into an empty row) if it is not kept.
    fn row(&mut self, key: u64, fill: impl FnOnce(&mut Vec<[f64; 3]>)) -> &[[f64; 3]] {
        self.clock += 1;
        let k = match self.keys.iter().position(|&b| b == key) {
            Some(k) => k,
            None => {
                let k = if self.keys.len() < MOMENT_ROWS {
                    self.keys.push(key);
                    self.values.push(Vec::new());
                    self.used.push(0);
                    self.keys.len() - 1
                } else {
                    let oldest = (0..self.used.len()).min_by_key(|&k| self.used[k]);
                    oldest.expect("a full cache has rows")
                };
                self.keys[k] = key;
                self.values[k].clear();
                fill(&mut self.values[k]);
                k
            }
        };
        self.used[k] = self.clock;
        &self.values[k]
    }
}

/// How many `β` a table keeps the softmax values of: the Hessian's three and one more.
const ROWS: usize = 4;

/// The softmax values of a table at up to [`ROWS`] values of `β`, the oldest replaced first.
#[derive(Debug, Default)]
struct Rows {
    /// The bits of each row's `β`.
    betas: Vec<u64>,
    /// `ln π(chosen)` of every softmax step, in table order, per row.
    values: Vec<Vec<f64>>,
    /// The row replaced next once all are in use.
    next: usize,
}

impl ChoiceTable {
    /// The table of `choices`, in their order.
    pub(crate) fn new<'a>(choices: impl IntoIterator<Item = &'a Choice>) -> ChoiceTable {
        let mut table = ChoiceTable {
            entries: Vec::new(),
            scores: Vec::new(),
            constants: Vec::new(),
            terms: RefCell::new(Vec::new()),
            local_terms: RefCell::new(Vec::new()),
            memo: RefCell::new(HashMap::new()),
            rows: RefCell::new(Rows::default()),
            moments: RefCell::new(Moments::default()),
        };
        let mut index: HashMap<(u64, u64), usize> = HashMap::new();
        let mut constant = |ln_pi: f64, ln_n: f64, constants: &mut Vec<(f64, f64)>| {
            *index
                .entry((ln_pi.to_bits(), ln_n.to_bits()))
                .or_insert_with(|| {
                    constants.push((ln_pi, ln_n));
                    constants.len() - 1
                })
        };
        for choice in choices {
            // The constants are those of `ln_policy`, computed by the same expressions.
            let ln_n = (choice.n as f64).ln();
            let entry = match &choice.policy {
                Policy::Set(set) => {
                    let ln_pi = if set.contains(&choice.chosen) {
                        -(set.len() as f64).ln()
                    } else {
                        f64::NEG_INFINITY
                    };
                    let k = constant(ln_pi, ln_n, &mut table.constants);
                    Entry::Fixed {
                        positive: k,
                        zero: k,
                    }
                }
                Policy::Scores(scores) => {
                    let zero = constant(-(scores.len() as f64).ln(), ln_n, &mut table.constants);
                    let infinite = scores.iter().filter(|&&s| s == f64::INFINITY).count();
                    if infinite > 0 {
                        let ln_pi = if scores[choice.chosen] == f64::INFINITY {
                            -(infinite as f64).ln()
                        } else {
                            f64::NEG_INFINITY
                        };
                        Entry::Fixed {
                            positive: constant(ln_pi, ln_n, &mut table.constants),
                            zero,
                        }
                    } else {
                        let start = table.scores.len();
                        table.scores.extend_from_slice(scores);
                        Entry::Softmax {
                            start,
                            len: scores.len(),
                            chosen: choice.chosen,
                            best: scores.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                            ln_n,
                            inv_n: 1.0 / choice.n as f64,
                            zero,
                        }
                    }
                }
            };
            table.entries.push(entry);
        }
        table
    }

    /// The log-likelihood at `β = beta ≥ 0` and lapse `ε = 1 / (1 + e^{−logit_eps})`: the same
    /// value, bit for bit, as [`super::likelihood::log_likelihood`] of the choices.
    pub(crate) fn log_likelihood(&self, beta: f64, logit_eps: f64) -> f64 {
        debug_assert!(beta >= 0.0, "β = {beta} is negative");
        let key = (beta.to_bits(), logit_eps.to_bits());
        if let Some(&value) = self.memo.borrow().get(&key) {
            return value;
        }
        let ln_eps = -softplus(-logit_eps);
        let ln_one_minus = -softplus(logit_eps);
        let mut terms = self.terms.borrow_mut();
        terms.clear();
        terms.extend(
            self.constants
                .iter()
                .map(|&(ln_pi, ln_n)| lapse(ln_pi, ln_n, ln_eps, ln_one_minus)),
        );
        let mut rows = self.rows.borrow_mut();
        let row = if beta > 0.0 {
            self.softmax_row(&mut rows, beta)
        } else {
            &[]
        };
        let mut softmax = row.iter();
        let value = self
            .entries
            .iter()
            .map(|entry| match *entry {
                Entry::Fixed { positive, zero } => terms[if beta > 0.0 { positive } else { zero }],
                Entry::Softmax { zero, .. } if beta == 0.0 => terms[zero],
                Entry::Softmax { ln_n, .. } => {
                    let ln_pi = *softmax.next().expect("a value per softmax step");
                    lapse(ln_pi, ln_n, ln_eps, ln_one_minus)
                }
            })
            .sum();
        self.memo.borrow_mut().insert(key, value);
        value
    }
}

/// The log-likelihood at a point of the search with its gradient and Hessian in
/// `(ln β, logit ε)` (for a one-parameter fit, only the first coordinate is used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Local {
    /// The log-likelihood.
    pub(crate) value: f64,
    /// Its gradient.
    pub(crate) grad: [f64; 2],
    /// Its Hessian.
    pub(crate) hess: [[f64; 2]; 2],
}

impl ChoiceTable {
    /// The log-likelihood at `β = e^{ln_beta}` and `logit ε = logit_eps`, with its gradient
    /// and Hessian in `(ln β, logit ε)`, in one pass (docs/fitting.md, "Fitting"). The value
    /// is [`ChoiceTable::log_likelihood`]'s to rounding (within ~10⁻¹⁵ relative, tested), by
    /// fewer transcendental functions.
    ///
    /// For a softmax step with `π = π(chosen)` and scores `s`, `∂ ln π / ∂ ln β = β (s_chosen −
    /// E_π[s]) = g` and `∂² ln π / ∂ (ln β)² = g − β² Var_π[s]`; the lapse mixture
    /// `p = (1 − ε) π + ε / N` follows by the chain rule with `a = (1 − ε) π / p`,
    /// `b = ε / (N p)` and `∂ε / ∂ logit ε = ε (1 − ε)`.
    pub(crate) fn local(&self, ln_beta: f64, logit_eps: f64) -> Local {
        let beta = ln_beta.exp();
        let ln_eps = -softplus(-logit_eps);
        let ln_one_minus = -softplus(logit_eps);
        let (eps, one_minus) = (ln_eps.exp(), ln_one_minus.exp());
        let mut out = Local {
            value: 0.0,
            grad: [0.0; 2],
            hess: [[0.0; 2]; 2],
        };
        // One step's term, given π, 1/N, g and h (`∂ ln π` and `∂² ln π` in ln β), from
        // `p = (1 − ε) π + ε / N` itself: one logarithm, where the log-sum-exp of
        // `ln_likelihood` takes an exponential and a `ln_1p`. `p ≥ ε / N` is never below
        // ~10⁻⁷ inside the box, so the sum of two positive terms loses nothing.
        let step = |pi: f64, inv_n: f64, g: f64, h: f64| -> [f64; 6] {
            let (x, y) = (one_minus * pi, eps * inv_n);
            let p = x + y;
            let (term, a, b) = if p > 0.0 {
                let inv = 1.0 / p;
                (p.ln(), x * inv, y * inv)
            } else {
                (f64::NEG_INFINITY, 0.0, 0.0)
            };
            let lu = a * g;
            let lv = one_minus * b - eps * a;
            [
                term,
                lu,
                lv,
                a * (h + g * g) - lu * lu,
                -eps * a * g - lu * lv,
                (1.0 - 2.0 * eps) * lv - lv * lv,
            ]
        };
        let mut constants = self.local_terms.borrow_mut();
        constants.clear();
        constants.extend(
            self.constants
                .iter()
                .map(|&(ln_pi, ln_n)| step(ln_pi.exp(), (-ln_n).exp(), 0.0, 0.0)),
        );
        let mut add = |t: &[f64; 6]| {
            out.value += t[0];
            out.grad[0] += t[1];
            out.grad[1] += t[2];
            out.hess[0][0] += t[3];
            out.hess[0][1] += t[4];
            out.hess[1][1] += t[5];
        };
        let mut moments = self.moments.borrow_mut();
        let row = moments.row(ln_beta.to_bits(), |row| {
            row.extend(
                self.softmax_steps()
                    .map(|(scores, chosen, best)| softmax_moments(scores, chosen, best, beta)),
            )
        });
        let mut softmax = row.iter();
        for entry in &self.entries {
            match *entry {
                Entry::Fixed { positive, .. } => add(&constants[positive]),
                Entry::Softmax { inv_n, .. } => {
                    let &[pi, g, h] = softmax.next().expect("moments per softmax step");
                    add(&step(pi, inv_n, g, h));
                }
            }
        }
        out.hess[1][0] = out.hess[0][1];
        out
    }
}

impl ChoiceTable {
    /// `ln π(chosen)` of every softmax step at `β > 0`, from `rows` or computed into them.
    fn softmax_row<'r>(&self, rows: &'r mut Rows, beta: f64) -> &'r [f64] {
        let bits = beta.to_bits();
        if let Some(k) = rows.betas.iter().position(|&b| b == bits) {
            return &rows.values[k];
        }
        let k = if rows.betas.len() < ROWS {
            rows.betas.push(bits);
            rows.values.push(Vec::new());
            rows.betas.len() - 1
        } else {
            let k = rows.next;
            rows.next = (k + 1) % ROWS;
            rows.betas[k] = bits;
            k
        };
        let values = &mut rows.values[k];
        values.clear();
        values.extend(
            self.softmax_steps()
                .map(|(scores, chosen, best)| ln_softmax(scores, chosen, best, beta)),
        );
        values
    }

    /// Every softmax step's scores, chosen joint and best score, in table order.
    fn softmax_steps(&self) -> impl Iterator<Item = (&[f64], usize, f64)> + '_ {
        self.entries.iter().filter_map(|entry| match *entry {
            Entry::Softmax {
                start,
                len,
                chosen,
                best,
                ..
            } => Some((&self.scores[start..start + len], chosen, best)),
            Entry::Fixed { .. } => None,
        })
    }
}

/// `ln π(chosen)` of the softmax of `scores` (none `+∞`, the largest `best`) at `β > 0`, by
/// the operations of `log_sum_exp` over `β s_j`: the largest `β s_j` is `β · best` (rounding
/// preserves order), and a score equal to the best contributes `exp(0) = 1` exactly.
fn ln_softmax(scores: &[f64], chosen: usize, best: f64, beta: f64) -> f64 {
    let max = beta * best;
    let lse = if max == f64::NEG_INFINITY {
        f64::NEG_INFINITY
    } else {
        let mut sum = 0.0;
        for &s in scores {
            sum += if s == best {
                1.0
            } else {
                (beta * s - max).exp()
            };
        }
        max + sum.ln()
    };
    beta * scores[chosen] - lse
}

/// `(π(chosen), ∂ ln π / ∂ ln β, ∂² ln π / ∂ (ln β)²)` of the softmax of `scores` at `β > 0`:
/// `π` as the chosen joint's share of the sum of `exp(β (s_j − best))`, the derivatives from
/// the mean and variance of the scores under `π` (as offsets from the best).
fn softmax_moments(scores: &[f64], chosen: usize, best: f64, beta: f64) -> [f64; 3] {
    let max = beta * best;
    if max == f64::NEG_INFINITY {
        return [f64::NAN, 0.0, 0.0];
    }
    let (mut sum, mut m1, mut m2, mut mine) = (0.0, 0.0, 0.0, 0.0);
    for (j, &s) in scores.iter().enumerate() {
        let w = if s == best {
            1.0
        } else {
            (beta * s - max).exp()
        };
        if j == chosen {
            mine = w;
        }
        sum += w;
        let d = s - best;
        m1 += w * d;
        m2 += w * d * d;
    }
    let (m1, m2) = (m1 / sum, m2 / sum);
    let g = beta * (scores[chosen] - best - m1);
    let var = (m2 - m1 * m1).max(0.0);
    [mine / sum, g, g - beta * beta * var]
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::fit::likelihood::log_likelihood;
    use crate::fit::likelihood::tests::scored;

    fn set(n: usize, members: &[usize], chosen: usize) -> Choice {
        Choice {
            n,
            chosen,
            policy: Policy::Set(members.to_vec()),
        }
    }

    /// The table's value and the per-choice path's, as bits.
    fn both(choices: &[Choice], beta: f64, logit: f64) -> (u64, u64) {
        let table = ChoiceTable::new(choices);
        (
            table.log_likelihood(beta, logit).to_bits(),
            log_likelihood(choices, beta, logit).to_bits(),
        )
    }

    #[test]
    fn a_hand_computed_softmax_step_and_a_set_step() {
        // Scores (0, 1, 2), β = 2, ε = 0.1, joint 2 chosen: π_2 = e^4 / (1 + e^2 + e^4),
        // p = 0.9 π_2 + 0.1 / 3 = 0.813465…; the set {1, 3} of 5 joints, joint 1 chosen:
        // p = 0.9 / 2 + 0.1 / 5 = 0.47.
        let choices = [scored(&[0.0, 1.0, 2.0], 2), set(5, &[1, 3], 1)];
        let table = ChoiceTable::new(&choices);
        let logit = (0.1f64 / 0.9).ln();
        let e4 = 4f64.exp();
        let p = 0.9 * e4 / (1.0 + 2f64.exp() + e4) + 0.1 / 3.0;
        assert!((p - 0.813_465).abs() < 1e-6);
        let expected = p.ln() + 0.47f64.ln();
        assert!((table.log_likelihood(2.0, logit) - expected).abs() < 1e-12);
        // The softmax step is the one entry with scores; the set step and the softmax's β = 0
        // value are constants.
        assert_eq!(table.scores, vec![0.0, 1.0, 2.0]);
        assert_eq!(table.constants.len(), 2);
    }

    #[test]
    fn steps_that_do_not_depend_on_beta_share_their_constant() {
        // 30 untried-first steps of three kinds, on 5 joints: three constants, whatever the
        // number of steps.
        let choices: Vec<Choice> = (0..30)
            .map(|t| match t % 3 {
                0 => set(5, &[0, 1, 2, 3, 4], t % 5),
                1 => set(5, &[2, 4], 2),
                _ => set(5, &[2, 4], 0),
            })
            .collect();
        let table = ChoiceTable::new(&choices);
        assert_eq!(table.constants.len(), 3);
        let (a, b) = both(&choices, 3.0, -1.0);
        assert_eq!(a, b);
    }

    #[test]
    fn infinite_scores_take_the_mass_above_beta_zero_and_none_at_it() {
        // The study's untried = infinite rule: joints 1 and 3 at +∞.
        let inf = f64::INFINITY;
        let choices = [
            scored(&[0.2, inf, 0.5, inf], 3),
            scored(&[0.2, inf, 0.5, inf], 0),
        ];
        for beta in [0.0, 1e-3, 1.0, 50.0] {
            for logit in [-12.0, -2.0, 0.0, 3.0] {
                let (a, b) = both(&choices, beta, logit);
                assert_eq!(a, b, "β = {beta}, logit ε = {logit}");
            }
        }
        // At β > 0 the first choice has π = ½, the second only the lapse ε / 4.
        let table = ChoiceTable::new(&choices);
        let (eps, logit) = (0.2f64, (0.2f64 / 0.8).ln());
        let expected = (0.8 * 0.5 + eps / 4.0).ln() + (eps / 4.0).ln();
        assert!((table.log_likelihood(1.0, logit) - expected).abs() < 1e-12);
        // At β = 0 both are uniform: π = ¼, p = ¼.
        assert!((table.log_likelihood(0.0, logit) - 2.0 * 0.25f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn a_remembered_value_is_the_computed_one() {
        let choices = [scored(&[0.1, -2.0, 0.7, 0.7, 3.0], 2), set(5, &[1], 1)];
        let table = ChoiceTable::new(&choices);
        let first = table.log_likelihood(4.0, -2.5);
        assert_eq!(table.memo.borrow().len(), 1);
        assert_eq!(table.log_likelihood(4.0, -2.5).to_bits(), first.to_bits());
        assert_eq!(table.memo.borrow().len(), 1);
        assert_eq!(
            first.to_bits(),
            log_likelihood(&choices, 4.0, -2.5).to_bits()
        );
    }

    #[test]
    fn the_softmax_values_of_a_beta_are_reused_and_replaced_oldest_first() {
        let choices = [scored(&[0.1, -2.0, 0.7, 0.7, 3.0], 2), set(5, &[1], 1)];
        let table = ChoiceTable::new(&choices);
        let at = |beta: f64, logit: f64| {
            let value = table.log_likelihood(beta, logit);
            assert_eq!(
                value.to_bits(),
                log_likelihood(&choices, beta, logit).to_bits()
            );
            table.rows.borrow().betas.clone()
        };
        let bits = |betas: &[f64]| betas.iter().map(|b| b.to_bits()).collect::<Vec<_>>();
        assert_eq!(at(1.0, 0.0), bits(&[1.0]));
        // Another ε at the same β: one row still.
        assert_eq!(at(1.0, -3.0), bits(&[1.0]));
        at(2.0, 0.0);
        at(3.0, 0.0);
        assert_eq!(at(4.0, 0.0), bits(&[1.0, 2.0, 3.0, 4.0]));
        // A fifth β replaces the oldest row, then the next.
        assert_eq!(at(5.0, 0.0), bits(&[5.0, 2.0, 3.0, 4.0]));
        assert_eq!(at(6.0, 0.0), bits(&[5.0, 6.0, 3.0, 4.0]));
        // β = 0 needs no row.
        assert_eq!(at(0.0, 1.0), bits(&[5.0, 6.0, 3.0, 4.0]));
    }

    /// Scores as the fit sees them: finite values with ties (levelled to the best), exact
    /// zeros, a few `+∞`.
    fn a_score() -> impl Strategy<Value = f64> {
        prop_oneof![
            6 => -3.0..3.0f64,
            1 => Just(0.0),
            1 => Just(1.25),
            1 => Just(f64::INFINITY),
        ]
    }

    fn a_choice() -> impl Strategy<Value = Choice> {
        (2usize..7).prop_flat_map(|n| {
            prop_oneof![
                (prop::collection::vec(a_score(), n), 0..n).prop_map(move |(s, c)| Choice {
                    n,
                    chosen: c,
                    policy: Policy::Scores(s),
                }),
                (prop::collection::btree_set(0..n, 1..=n), 0..n).prop_map(move |(s, c)| {
                    Choice {
                        n,
                        chosen: c,
                        policy: Policy::Set(s.into_iter().collect()),
                    }
                }),
            ]
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn the_table_gives_the_per_choice_bits(
            choices in prop::collection::vec(a_choice(), 0..40),
            u in -8.0..6.0f64,
            v in -12.0..12.0f64,
        ) {
            for beta in [0.0, u.exp(), 1.0] {
                let (a, b) = both(&choices, beta, v);
                prop_assert_eq!(a, b, "β = {}, logit ε = {}", beta, v);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        #[test]
        fn the_analytic_derivatives_are_the_central_differences(
            choices in prop::collection::vec(a_choice(), 1..30),
            u in -3.0..3.0f64,
            v in -6.0..6.0f64,
        ) {
            // The value is the table's to rounding (one logarithm of the mixture instead of
            // its log-sum-exp: a few ulps per step); the gradient matches central differences
            // of the value, the Hessian central differences of the analytic gradient.
            let table = ChoiceTable::new(&choices);
            let l = table.local(u, v);
            let value = table.log_likelihood(u.exp(), v);
            prop_assert!(l.value == value
                || (l.value - value).abs() <= 1e-14 * (choices.len() as f64) * value.abs().max(1.0),
                "{} vs {}", l.value, value);
            prop_assume!(value.is_finite());
            let h = 1e-5;
            let f = |a: f64, b: f64| table.log_likelihood(a.exp(), b);
            let numeric = [
                (f(u + h, v) - f(u - h, v)) / (2.0 * h),
                (f(u, v + h) - f(u, v - h)) / (2.0 * h),
            ];
            let (up, um) = (table.local(u + h, v), table.local(u - h, v));
            let (vp, vm) = (table.local(u, v + h), table.local(u, v - h));
            let hess = [
                [(up.grad[0] - um.grad[0]) / (2.0 * h), (vp.grad[0] - vm.grad[0]) / (2.0 * h)],
                [(up.grad[1] - um.grad[1]) / (2.0 * h), (vp.grad[1] - vm.grad[1]) / (2.0 * h)],
            ];
            let scale = 1.0 + value.abs();
            for i in 0..2 {
                prop_assert!((l.grad[i] - numeric[i]).abs() < 1e-5 * scale,
                    "∂{i}: {} vs {}", l.grad[i], numeric[i]);
                for (j, (&a, &b)) in l.hess[i].iter().zip(&hess[i]).enumerate() {
                    prop_assert!((a - b).abs() < 1e-5 * scale, "∂{i}∂{j}: {a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn the_moments_of_a_beta_are_kept_and_the_least_recently_used_replaced() {
        // Rows for MOMENT_ROWS values of ln β; looking at the first again keeps it, so the
        // next new one replaces the second; every value is the one computed afresh.
        let choices = [scored(&[0.0, 1.0, 2.0], 2), scored(&[3.0, 1.0], 0)];
        let table = ChoiceTable::new(&choices);
        let keys = |t: &ChoiceTable| t.moments.borrow().keys.clone();
        for k in 0..MOMENT_ROWS {
            table.local(k as f64 / 10.0, 0.0);
        }
        assert_eq!(keys(&table).len(), MOMENT_ROWS);
        let first = table.local(0.0, 1.0);
        table.local(-1.0, 0.0);
        let now = keys(&table);
        assert!(now.contains(&0f64.to_bits()) && now.contains(&(-1f64).to_bits()));
        assert!(!now.contains(&0.1f64.to_bits()));
        assert_eq!(table.local(0.0, 1.0), first);
        assert_eq!(ChoiceTable::new(&choices).local(0.0, 1.0), first);
    }
}
