//! The belief strategies' scores from their definitions, for belief models whose scores the
//! closed forms of `lookahead.rs` do not give (a pseudo-likelihood, a pooled predictive, the
//! study's MinEnt and two-step forms; see `belief/model.rs`).
//!
//! Each hypothetical reading is an actual update of one joint's belief into a scratch belief
//! (no allocation once sized), and each divergence and entropy is taken from the posteriors.
//! With `G_i(x) = Σ_ℓ P(ℓ^i = ℓ | x) KL(b_i ‖ b_i^{+(x,ℓ)})`, the expected divergence of
//! observing joint `i` at configuration `x`:
//!
//! - `maxce`: `G_j(c)`;
//! - `minent`, `expected`: `H[b_j] − Σ_ℓ P(ℓ^j = ℓ | c) H[b_j^{+(c,ℓ)}]`; `all_joints`:
//!   `−Σ_i Σ_ℓ P(ℓ^i = ℓ | c^(j)) H[b_i^{+(c^(j),ℓ)}]`;
//! - two-step, `joint`: `Σ_ℓ1 w(ℓ1) [mean or max]_i E_ℓ2 KL(b ‖ b'')` with both readings added
//!   (docs/model.md §3); `second_only`: `Σ_ℓ1 w(ℓ1) [sum or max]_i G_i(c')`, the first reading
//!   never added, `c'` the configuration it would leave;
//! - weights `paper`: `w(ℓ1) = P(ℓ1 | c)`; `swapped`: `w(ℓ1) = P(1 − ℓ1 | c)`.
//!
//! The study sums the second-only score over `i` without dividing by `N`; `maxce2_full`, which
//! the study does not have, takes the best `i` instead, as it does in the `joint` form.

use super::catalogue::LookaheadRule;
use crate::belief::model::{MinEnt, TwoStepForm, TwoStepWeights};
use crate::belief::{Belief, JointBelief};
use crate::config::Config;

/// Scratch space for the definitional scores.
#[derive(Default)]
pub(crate) struct Definitional {
    /// One joint's belief after a first hypothetical reading.
    first: Option<JointBelief>,
    /// After a second.
    second: Option<JointBelief>,
    /// `G_i(c)` for every joint `i`.
    now: Vec<f64>,
}

impl Definitional {
    /// The score of every joint under `rule` and the belief's model, into `scores`.
    pub(super) fn score_all(
        &mut self,
        rule: LookaheadRule,
        belief: &Belief,
        c: &Config,
        scores: &mut Vec<f64>,
    ) {
        let n = belief.n_joints();
        let mut scratch = self
            .second
            .take()
            .unwrap_or_else(|| belief.joint(0).clone());
        scores.clear();
        let model = *belief.model();
        match rule {
            LookaheadRule::MaxCrossEntropy => {
                scores.extend((0..n).map(|j| expected_kl(belief, j, c, &mut scratch)))
            }
            LookaheadRule::MinEntropy => match model.minent {
                MinEnt::Expected => scores.extend((0..n).map(|j| {
                    belief.joint_entropy(j) - expected_entropy(belief, j, c, &mut scratch)
                })),
                MinEnt::AllJoints => scores.extend((0..n).map(|j| {
                    let moved = c.flipped(j);
                    let mut total = 0.0;
                    for i in 0..n {
                        total += expected_entropy(belief, i, &moved, &mut scratch);
                    }
                    -total
                })),
            },
            LookaheadRule::PseudoTwoStep | LookaheadRule::FullTwoStep => {
                let best = rule == LookaheadRule::FullTwoStep;
                self.now.clear();
                self.now
                    .extend((0..n).map(|i| expected_kl(belief, i, c, &mut scratch)));
                match model.two_step_form {
                    TwoStepForm::SecondOnly => {
                        for j in 0..n {
                            let w = weights(belief, j, c, model.two_step_weights);
                            let moved = c.flipped(j);
                            let (mut stay, mut go) = (Fold::new(best), Fold::new(best));
                            for i in 0..n {
                                stay.add(self.now[i]);
                                go.add(expected_kl(belief, i, &moved, &mut scratch));
                            }
                            scores.push(w[1] * stay.total(1) + w[0] * go.total(1));
                        }
                    }
                    TwoStepForm::Joint => {
                        let mut first =
                            self.first.take().unwrap_or_else(|| belief.joint(0).clone());
                        for j in 0..n {
                            let w = weights(belief, j, c, model.two_step_weights);
                            let mut score = 0.0;
                            for locked in [false, true] {
                                belief.step_joint_into(j, c, locked, &mut first);
                                let kl_first = belief.joint(j).kl(&first);
                                let after = if locked { c.clone() } else { c.flipped(j) };
                                let mut inner = Fold::new(best);
                                for i in 0..n {
                                    if i == j {
                                        let p1 = belief.predictive_of(&first, &after);
                                        let mut e = 0.0;
                                        for (l2, p) in [(false, 1.0 - p1), (true, p1)] {
                                            belief.step_from_into(
                                                j,
                                                &first,
                                                &after,
                                                l2,
                                                &mut scratch,
                                            );
                                            e += p * belief.joint(j).kl(&scratch);
                                        }
                                        inner.add(e);
                                    } else {
                                        let g = if locked {
                                            self.now[i]
                                        } else {
                                            expected_kl(belief, i, &after, &mut scratch)
                                        };
                                        inner.add(kl_first + g);
                                    }
                                }
                                score += w[locked as usize] * inner.total(n);
                            }
                            scores.push(score);
                        }
                        self.first = Some(first);
                    }
                }
            }
        }
        self.second = Some(scratch);
    }
}

/// `[w(ℓ1 = 0), w(ℓ1 = 1)]`, the two-step weights of acting on `j` at `c`.
fn weights(belief: &Belief, j: usize, c: &Config, how: TwoStepWeights) -> [f64; 2] {
    let locked = belief.predictive_locked(j, c);
    match how {
        TwoStepWeights::Paper => [1.0 - locked, locked],
        TwoStepWeights::Swapped => [locked, 1.0 - locked],
    }
}

/// `G_i(x)`: the expected divergence of observing joint `i` at `x`.
fn expected_kl(belief: &Belief, i: usize, x: &Config, scratch: &mut JointBelief) -> f64 {
    let p1 = belief.predictive_locked(i, x);
    let mut e = 0.0;
    for (locked, p) in [(false, 1.0 - p1), (true, p1)] {
        belief.step_joint_into(i, x, locked, scratch);
        e += p * belief.joint(i).kl(scratch);
    }
    e
}

/// `Σ_ℓ P(ℓ^i = ℓ | x) H[b_i^{+(x,ℓ)}]`.
fn expected_entropy(belief: &Belief, i: usize, x: &Config, scratch: &mut JointBelief) -> f64 {
    let p1 = belief.predictive_locked(i, x);
    let mut e = 0.0;
    for (locked, p) in [(false, 1.0 - p1), (true, p1)] {
        belief.step_joint_into(i, x, locked, scratch);
        e += p * scratch.entropy();
    }
    e
}

/// A sum (divided by `n` at the end, for a mean) or a maximum over the second actions.
struct Fold {
    best: bool,
    acc: f64,
}

impl Fold {
    fn new(best: bool) -> Fold {
        Fold {
            best,
            acc: if best { f64::NEG_INFINITY } else { 0.0 },
        }
    }

    fn add(&mut self, value: f64) {
        self.acc = if self.best {
            self.acc.max(value)
        } else {
            self.acc + value
        };
    }

    /// The maximum, or the sum divided by `n`.
    fn total(&self, n: usize) -> f64 {
        if self.best {
            self.acc
        } else {
            self.acc / n as f64
        }
    }
}
