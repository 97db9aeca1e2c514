//! Hypothetical steps under a belief model whose step is not docs/model.md's (a pseudo
//! likelihood, a pooled predictive, …): taken from the definitions, not the closed forms.
//!
//! The closed forms of `step.rs` hold because the exact update renormalises by the mixture
//! predictive. Under another likelihood or predictive they do not, so here an outcome's joint is
//! updated by the model (`joint/refit.rs`), its probability is the model's predictive, and its
//! divergence and entropy are taken from the posteriors. Slower, and only ever used by the
//! non-exact models.

use std::sync::Arc;

use super::{Belief, JointBelief, Outcome};
use crate::config::Config;

impl Belief {
    /// [`Belief::outcomes`] from the definitions (unlocked first, then locked).
    pub(super) fn outcomes_definitional(&self, j: usize, c: &Config) -> [Outcome; 2] {
        let p_locked = self.predictive_locked(j, c);
        [false, true].map(|locked| {
            let mut stepped = JointBelief::clone(&self.joints[j]);
            self.step_joint_into(j, c, locked, &mut stepped);
            let mut belief = self.clone();
            belief.joints[j] = Arc::new(stepped);
            Outcome {
                joint: j,
                locked,
                probability: if locked { p_locked } else { 1.0 - p_locked },
                belief,
                config: if locked { c.clone() } else { c.flipped(j) },
            }
        })
    }

    /// Joint `j`'s belief with the observation (`c`, `locked`) added under the model, written
    /// into `scratch` (its buffers reused: no allocation once sized).
    pub fn step_joint_into(&self, j: usize, c: &Config, locked: bool, scratch: &mut JointBelief) {
        scratch.copy_from(&self.joints[j]);
        scratch.observe_under(
            &self.model,
            &self.space,
            &self.beta,
            &self.priors[j],
            c,
            locked,
        );
    }

    /// [`Belief::step_joint_into`] from a given belief of joint `j` rather than this belief's:
    /// a second hypothetical reading after a first.
    pub fn step_from_into(
        &self,
        j: usize,
        from: &JointBelief,
        c: &Config,
        locked: bool,
        scratch: &mut JointBelief,
    ) {
        scratch.copy_from(from);
        scratch.observe_under(
            &self.model,
            &self.space,
            &self.beta,
            &self.priors[j],
            c,
            locked,
        );
    }

    /// `P(ℓ = 1 | c)` of joint `j` under the model, for a given belief of that joint.
    pub fn predictive_of(&self, joint: &JointBelief, c: &Config) -> f64 {
        if self.model.exact_predictive() {
            joint.predictive_locked(&self.space, c)
        } else {
            joint.predictive_under(&self.model, &self.space, &self.beta, c)
        }
    }
}

/// `E_ℓ KL(reference ‖ b')` over the outcomes of acting on `j` from `b` at `c`, from the
/// definitions: `Σ_o o.p · reference.kl(o.belief)`.
pub(super) fn expected_kl(reference: &Belief, b: &Belief, j: usize, c: &Config) -> f64 {
    b.outcomes(j, c)
        .iter()
        .map(|o| o.probability * reference.kl(&o.belief))
        .sum()
}
