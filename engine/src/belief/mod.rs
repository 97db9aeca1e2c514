//! The exact belief over dependency structures (SPEC §2).
//!
//! `b(D) = Π_j b(D^j)`: one [`JointBelief`] per joint, each from its own sufficient statistics.
//! Joints are held behind `Arc`s so that a hypothetical step ([`Belief::outcomes`]) shares every
//! joint it does not change: it copies `N` pointers and rebuilds one joint, never the history.
//! The rebuilt joint remembers the joint it was stepped from ([`Origin`]), so that the divergence
//! and entropy a script reads from an outcome are the closed forms of `step.rs`, the very numbers
//! the native look-ahead adds up without building any outcome.
//! The belief does no I/O and knows nothing of scripts or the simulator.

mod definitional;
pub(crate) mod hypothesis;
mod joint;
pub(crate) mod math;
pub mod model;
pub mod prior;
pub(crate) mod step;

use std::sync::Arc;

use crate::config::Config;
use step::StepSums;

pub use hypothesis::{Hypothesis, HypothesisSpace, Model, MAX_PARENTS};
pub use joint::{BetaPrior, BetaPriorError, JointBelief, Origin};
pub use model::{BeliefModel, ModelError};
pub use prior::{Prior, PriorContext, PriorError};

/// The belief `b_t(D)` over every joint's dependency.
#[derive(Clone, Debug)]
pub struct Belief {
    space: Arc<HypothesisSpace>,
    beta: BetaPrior,
    /// Normalised prior per joint, shared by every belief of a trial.
    priors: Arc<Vec<Vec<f64>>>,
    joints: Vec<Arc<JointBelief>>,
    /// The belief model every reader computes under (docs/model.md's own by default).
    model: BeliefModel,
}

/// One outcome of a hypothetical step (SPEC §2): what would be observed, how likely it is, and
/// the belief and configuration it would leave.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The joint acted on.
    pub joint: usize,
    /// The observed locking state `ℓ` (true = locked).
    pub locked: bool,
    /// Its predictive probability.
    pub probability: f64,
    /// The belief with the observation added.
    pub belief: Belief,
    /// The configuration after: unchanged if locked, the joint flipped if it moved.
    pub config: Config,
}

impl Belief {
    /// The belief before any observation, from a prior given as raw weights per joint.
    ///
    /// Each joint's weights are validated and normalised ([`prior::validated_weights`]).
    pub fn new(
        space: Arc<HypothesisSpace>,
        beta: BetaPrior,
        prior: &mut dyn Prior,
        ctx: &PriorContext,
    ) -> Result<Belief, PriorError> {
        Belief::new_with_model(space, beta, prior, ctx, BeliefModel::EXACT)
    }

    /// [`Belief::new`] under a belief model: its α (when it sets one) replaces `beta`, and its
    /// `prior_self` may take the self hypothesis out of the prior (see `model.rs`).
    pub fn new_with_model(
        space: Arc<HypothesisSpace>,
        beta: BetaPrior,
        prior: &mut dyn Prior,
        ctx: &PriorContext,
        model: BeliefModel,
    ) -> Result<Belief, PriorError> {
        let mut priors = Vec::with_capacity(space.n_joints());
        for j in 0..space.n_joints() {
            let raw = prior.weights(ctx, j)?;
            let weights = prior::validated_weights(prior.name(), j, space.len(), raw)?;
            priors.push(model::prior_under(
                &model,
                prior.name(),
                &space,
                j,
                weights,
            )?);
        }
        let beta = model::beta_under(&model, beta);
        let mut belief = Belief::from_normalised_priors(space, beta, priors);
        belief.model = model;
        Ok(belief)
    }

    /// The belief before any observation, from priors already validated and normalised.
    pub fn from_normalised_priors(
        space: Arc<HypothesisSpace>,
        beta: BetaPrior,
        priors: Vec<Vec<f64>>,
    ) -> Belief {
        let joints = priors
            .iter()
            .map(|p| Arc::new(JointBelief::from_prior(&space, &beta, p)))
            .collect();
        Belief {
            space,
            beta,
            priors: Arc::new(priors),
            joints,
            model: BeliefModel::EXACT,
        }
    }

    /// A belief over the same hypotheses before any observation, from other priors (validated
    /// and normalised) and another Beta prior of the cells, under the exact model: what a
    /// planner that plans with its own prior replays the readings into.
    pub fn with_priors(&self, priors: Vec<Vec<f64>>, beta: BetaPrior) -> Belief {
        Belief::from_normalised_priors(self.space.clone(), beta, priors)
    }

    /// The belief model it computes under.
    pub fn model(&self) -> &BeliefModel {
        &self.model
    }

    /// Number of joints `N`.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// The hypothesis space (the same for every joint).
    pub fn space(&self) -> &HypothesisSpace {
        &self.space
    }

    /// The Beta prior of the cells.
    pub fn beta(&self) -> &BetaPrior {
        &self.beta
    }

    /// The normalised prior `π_j`.
    pub fn prior(&self, j: usize) -> &[f64] {
        &self.priors[j]
    }

    /// The bytes this belief holds on the heap (vector capacities; what it shares with the
    /// beliefs it was cloned from counted in full): what limits the joint count of a box
    /// ([`crate::config::MAX_JOINTS`]).
    pub fn heap_bytes(&self) -> usize {
        let priors: usize = self
            .priors
            .iter()
            .map(|p| p.capacity() * size_of::<f64>())
            .sum();
        let joints: usize = self.joints.iter().map(|b| b.heap_bytes()).sum();
        self.space.heap_bytes() + priors + joints + self.joints.capacity() * size_of::<usize>()
    }

    /// The belief over joint `j`'s dependency.
    pub fn joint(&self, j: usize) -> &JointBelief {
        &self.joints[j]
    }

    /// `b(D^j = h)` for every hypothesis `h`.
    pub fn posterior(&self, j: usize) -> &[f64] {
        self.joints[j].posterior()
    }

    /// Adds the observation of joint `j` at configuration `c` (before the action).
    pub fn observe(&mut self, j: usize, c: &Config, locked: bool) {
        let joint = Arc::make_mut(&mut self.joints[j]);
        if self.model.exact_likelihood() {
            joint.observe(&self.space, &self.beta, c, locked);
        } else {
            let prior = &self.priors[j];
            joint.observe_under(&self.model, &self.space, &self.beta, prior, c, locked);
        }
    }

    /// `P(ℓ^j = 1 | c, h_t)`, under the model's predictive.
    pub fn predictive_locked(&self, j: usize, c: &Config) -> f64 {
        if self.model.exact_predictive() {
            self.joints[j].predictive_locked(&self.space, c)
        } else {
            self.joints[j].predictive_under(&self.model, &self.space, &self.beta, c)
        }
    }

    /// `H[b(D^j)]`.
    pub fn joint_entropy(&self, j: usize) -> f64 {
        self.joints[j].entropy()
    }

    /// `H[b(D)] = Σ_j H[b(D^j)]`.
    pub fn entropy(&self) -> f64 {
        self.joints.iter().map(|b| b.entropy()).sum()
    }

    /// `KL(b(D^j) ‖ b'(D^j))`.
    ///
    /// When `b'`'s joint came from hypothetical steps ([`Belief::outcomes`]), the divergence is
    /// the one before the last step plus that step's closed form (`StepSums::kl_step` in
    /// `step.rs`), so it equals, bit for bit, what the native look-ahead adds for the same steps;
    /// otherwise it is taken from the posteriors.
    pub fn joint_kl(&self, j: usize, other: &Belief) -> f64 {
        self.kl_toward(&self.joints[j], &other.joints[j])
    }

    /// `KL(reference ‖ x)`, along `x`'s origin while it has one: for any `reference`,
    /// `KL(a ‖ b') = KL(a ‖ b) + ln P(ℓ) − Σ_h a_h ln q_h(ℓ)` when `b'` is `b` after one step.
    fn kl_toward(&self, reference: &Arc<JointBelief>, x: &Arc<JointBelief>) -> f64 {
        if Arc::ptr_eq(reference, x) {
            return 0.0;
        }
        match x.origin() {
            Some(o) => {
                // The step's divergence from its own parent is kept; from another, recomputed.
                let step = if Arc::ptr_eq(reference, &o.parent) {
                    o.kl
                } else {
                    self.step_sums(&o.parent, reference, &o.config)
                        .kl_step(o.locked)
                };
                self.kl_toward(reference, &o.parent) + step
            }
            None => reference.kl(x),
        }
    }

    /// The sums of a step from `from` at `c`, divergences measured from `reference`.
    fn step_sums(&self, from: &JointBelief, reference: &JointBelief, c: &Config) -> StepSums {
        from.step_sums(reference, |h| self.space.cell_index(h, c))
    }

    /// `E_ℓ KL(self ‖ b')` over the outcomes `b'` of acting on `j` from `b` at `c`: exactly
    /// `Σ_o o.p * self.kl(o.belief)` over `b.outcomes(j, c)`, term for term, without building
    /// the outcomes (scripts' `expected_kl`, docs/model.md §3). (Exactly as long as `b`'s joint
    /// is fewer hypothetical steps from a real belief than an outcome remembers, 8; past that
    /// an outcome's divergence is taken from its posterior, equal to rounding.)
    pub fn expected_kl(&self, b: &Belief, j: usize, c: &Config) -> f64 {
        if !b.model.exact_steps() {
            return definitional::expected_kl(self, b, j, c);
        }
        let before = self.joint_kl(j, b);
        self.step_sums(&b.joints[j], &self.joints[j], c)
            .score()
            .expected_with(|step| {
                // Belief::kl's sum, in joint order, with the stepped joint's divergence.
                (0..self.n_joints())
                    .map(|k| {
                        if k == j {
                            before + step
                        } else {
                            self.joint_kl(k, b)
                        }
                    })
                    .sum()
            })
    }

    /// `KL(b(D) ‖ b'(D)) = Σ_j KL(b(D^j) ‖ b'(D^j))`; joints the two share cost nothing.
    pub fn kl(&self, other: &Belief) -> f64 {
        (0..self.n_joints()).map(|j| self.joint_kl(j, other)).sum()
    }

    /// Cross entropy `H(b, b') = H[b] + KL(b ‖ b')` for joint `j`.
    pub fn joint_cross_entropy(&self, j: usize, other: &Belief) -> f64 {
        self.joint_entropy(j) + self.joint_kl(j, other)
    }

    /// Cross entropy of the whole belief, `H[b] + KL(b ‖ b')`.
    pub fn cross_entropy(&self, other: &Belief) -> f64 {
        self.entropy() + self.kl(other)
    }

    /// The two hypothetical steps of acting on `j` at configuration `c`: unlocked (`ℓ = 0`, the
    /// joint flips) first, then locked (`ℓ = 1`, nothing moves).
    ///
    /// Probabilities and the changed joint's entropy come from the closed forms of `step.rs`, and
    /// the changed joint remembers this one as its origin (see [`Belief::joint_kl`]).
    pub fn outcomes(&self, j: usize, c: &Config) -> [Outcome; 2] {
        if !self.model.exact_steps() {
            return self.outcomes_definitional(j, c);
        }
        let now = &self.joints[j];
        let cell = |h| self.space.cell_index(h, c);
        let sums = now.step_sums(now, cell);
        let entropy = now.entropy_sums(cell);
        let p = sums.probabilities();
        [false, true].map(|locked| {
            let stepped =
                JointBelief::stepped(now, &self.space, &self.beta, c, locked, (&sums, &entropy));
            let mut belief = self.clone();
            belief.joints[j] = Arc::new(stepped);
            Outcome {
                joint: j,
                locked,
                probability: p[locked as usize],
                belief,
                config: if locked { c.clone() } else { c.flipped(j) },
            }
        })
    }

    /// The log posterior of joint `j` recomputed from its counts with `ln Γ` (SPEC §2's formula
    /// as written); equal to the incremental one up to rounding.
    pub fn recomputed_log_posterior(&self, j: usize) -> Vec<f64> {
        let joint = &self.joints[j];
        let log_joint: Vec<f64> = (0..self.space.len())
            .map(|h| {
                self.priors[j][h].ln() + joint.log_marginal_likelihood(&self.space, &self.beta, h)
            })
            .collect();
        let total = math::log_sum_exp(&log_joint);
        log_joint.iter().map(|x| x - total).collect()
    }
}

#[cfg(test)]
mod tests;
