//! The belief strategies of SPEC §3: `minent`, `maxce`, `maxce2`, `maxce2_full`.
//!
//! Each scores every joint by an expectation over hypothetical steps and takes the best, after
//! the untried-first rule. A hypothetical step changes one joint's posterior, so the scores are
//! computed on scratch copies of single joints (no allocation once warmed up). The arithmetic is
//! the same, term for term and in the same order, as the shipped scripts that build the score
//! from `outcomes` and whole-belief `kl`, so native and scripted choices agree exactly.

use super::{choose_max, choose_uniform, untried, DecisionContext, Strategy, StrategyError};
use crate::belief::{Belief, JointBelief};
use crate::config::Config;
use crate::rng::TrialRng;

/// Which criterion a [`Lookahead`] strategy applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LookaheadRule {
    /// `minent`: `argmax_j H[b(D^j)] − E_ℓ H[b'(D^j)]`, the expected information gain (the
    /// argmin of the expected entropy change, with the same ties).
    MinEntropy,
    /// `maxce`: `argmax_j E_ℓ KL(b ‖ b')`.
    MaxCrossEntropy,
    /// `maxce2`: `argmax_j E_ℓ1 (1/N) Σ_j' E_ℓ2 KL(b ‖ b'')`.
    PseudoTwoStep,
    /// `maxce2_full`: `argmax_j E_ℓ1 max_j' E_ℓ2 KL(b ‖ b'')`.
    FullTwoStep,
}

impl LookaheadRule {
    /// The strategy name of SPEC §3.
    pub fn name(self) -> &'static str {
        match self {
            LookaheadRule::MinEntropy => "minent",
            LookaheadRule::MaxCrossEntropy => "maxce",
            LookaheadRule::PseudoTwoStep => "maxce2",
            LookaheadRule::FullTwoStep => "maxce2_full",
        }
    }
}

/// A belief strategy with its scratch buffers.
pub struct Lookahead {
    rule: LookaheadRule,
    /// Scratch for the joint changed by the first hypothetical step.
    first: Option<JointBelief>,
    /// Scratch for the joint changed by the second.
    second: Option<JointBelief>,
}

impl Lookahead {
    /// A strategy applying `rule`.
    pub fn new(rule: LookaheadRule) -> Lookahead {
        Lookahead {
            rule,
            first: None,
            second: None,
        }
    }

    /// The score of every joint under this strategy's rule, into `scores`.
    pub fn score_all(&mut self, belief: &Belief, c: Config, scores: &mut Vec<f64>) {
        let template = belief.joint(0);
        let first = self.first.get_or_insert_with(|| template.clone());
        let second = self.second.get_or_insert_with(|| template.clone());
        scores.clear();
        for j in 0..belief.n_joints() {
            let score = match self.rule {
                LookaheadRule::MinEntropy => expected_entropy_gain(belief, j, c, first),
                LookaheadRule::MaxCrossEntropy => expected_kl(belief, j, c, first),
                LookaheadRule::PseudoTwoStep => two_step(belief, j, c, first, second, Second::Mean),
                LookaheadRule::FullTwoStep => two_step(belief, j, c, first, second, Second::Max),
            };
            scores.push(score);
        }
    }
}

impl Strategy for Lookahead {
    fn name(&self) -> &str {
        self.rule.name()
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        let untried = untried(ctx.belief);
        if !untried.is_empty() {
            return Ok(choose_uniform(&untried, rng));
        }
        self.score_all(ctx.belief, ctx.config, scores);
        Ok(choose_max(scores, rng))
    }
}

/// `out` := joint `j`'s belief after observing `locked` at `c`, starting from `from`.
#[inline]
fn step_into(belief: &Belief, from: &JointBelief, c: Config, locked: bool, out: &mut JointBelief) {
    out.copy_from(from);
    out.observe(belief.space(), belief.beta(), c, locked);
}

/// The outcomes of acting at `c` on a joint whose belief is `joint`: (locked, probability,
/// configuration after), unlocked first, as [`Belief::outcomes`] orders them.
#[inline]
fn outcomes(belief: &Belief, joint: &JointBelief, j: usize, c: Config) -> [(bool, f64, Config); 2] {
    let p_locked = joint.predictive_locked(belief.space(), belief.beta(), c);
    [(false, 1.0 - p_locked, c.flipped(j)), (true, p_locked, c)]
}

/// `E_ℓ (H[b(D^j)] − H[b'(D^j)])`: exactly the negated expected entropy change (IEEE negation
/// commutes with the products and the sum), so its argmax is the old argmin, ties included.
fn expected_entropy_gain(belief: &Belief, j: usize, c: Config, first: &mut JointBelief) -> f64 {
    let now = belief.joint(j);
    let mut score = 0.0;
    for (locked, p, _) in outcomes(belief, now, j, c) {
        step_into(belief, now, c, locked, first);
        score += p * (now.entropy() - first.entropy());
    }
    score
}

/// `E_ℓ KL(b ‖ b')`; only `D^j` changes.
fn expected_kl(belief: &Belief, j: usize, c: Config, first: &mut JointBelief) -> f64 {
    let now = belief.joint(j);
    let mut score = 0.0;
    for (locked, p, _) in outcomes(belief, now, j, c) {
        step_into(belief, now, c, locked, first);
        score += p * now.kl(first);
    }
    score
}

/// How the second action of a two-step look-ahead is taken.
#[derive(Clone, Copy)]
enum Second {
    /// Uniformly at random, in expectation (`maxce2`).
    Mean,
    /// The best one, chosen after seeing the first outcome (`maxce2_full`).
    Max,
}

/// `E_ℓ1 [mean or max]_j' E_ℓ2 KL(b ‖ b'')`, where `b''` differs from `b` in `D^j` and `D^j'`.
fn two_step(
    belief: &Belief,
    j: usize,
    c: Config,
    first: &mut JointBelief,
    second: &mut JointBelief,
    how: Second,
) -> f64 {
    let n = belief.n_joints();
    let now_j = belief.joint(j);
    let mut score = 0.0;
    for (locked1, p1, c1) in outcomes(belief, now_j, j, c) {
        step_into(belief, now_j, c, locked1, first);
        let kl_first = now_j.kl(first);
        let mut inner = match how {
            Second::Mean => 0.0,
            Second::Max => f64::NEG_INFINITY,
        };
        for j2 in 0..n {
            let mut value = 0.0;
            if j2 == j {
                for (locked2, p2, _) in outcomes(belief, first, j2, c1) {
                    step_into(belief, first, c1, locked2, second);
                    value += p2 * now_j.kl(second);
                }
            } else {
                let now_j2 = belief.joint(j2);
                for (locked2, p2, _) in outcomes(belief, now_j2, j2, c1) {
                    step_into(belief, now_j2, c1, locked2, second);
                    value += p2 * (kl_first + now_j2.kl(second));
                }
            }
            match how {
                Second::Mean => inner += value,
                Second::Max => inner = inner.max(value),
            }
        }
        let inner = match how {
            Second::Mean => inner / n as f64,
            Second::Max => inner,
        };
        score += p1 * inner;
    }
    score
}
