//! One joint's belief under a [`BeliefModel`] whose likelihood or predictive is not
//! docs/model.md's: the definitional path, recomputed from the counts.
//!
//! The exact model keeps the posterior incrementally (one logarithm per hypothesis per
//! observation, `joint.rs`). A pseudo-likelihood or a doubled independent likelihood has no such
//! product form worth keeping, and these models are for reproducing a study, not for speed, so
//! here the posterior is refitted from the counts after each observation:
//! `ln b(h) = ln π(h) + ln L(h) − ln Σ`, in log space. The likelihoods are shifted by their
//! largest value over the possible hypotheses first, so that when every hypothesis scores the
//! data alike the shift is exact and the posterior stays the prior bit for bit, as the exact
//! update does.

use super::JointBelief;
use crate::belief::hypothesis::HypothesisSpace;
use crate::belief::math::{entropy, ln_beta};
use crate::belief::model::{
    BeliefModel, IndepLikelihood, Likelihood, PredictiveForm, PredictiveIndep,
};
use crate::belief::step::Cell;
use crate::belief::BetaPrior;
use crate::config::Config;

impl JointBelief {
    /// Adds the observation (`c`, `locked`) under `model`; `prior` is this joint's normalised
    /// prior. The exact likelihood takes the incremental update of `joint.rs`.
    pub(crate) fn observe_under(
        &mut self,
        model: &BeliefModel,
        space: &HypothesisSpace,
        beta: &BetaPrior,
        prior: &[f64],
        c: &Config,
        locked: bool,
    ) {
        if model.exact_likelihood() {
            self.observe(space, beta, c, locked);
            return;
        }
        for h in 0..space.len() {
            let z = space.cell_index(h, c);
            if locked {
                self.n1[z] += 1;
            } else {
                self.n0[z] += 1;
            }
            self.cells[z] = Cell::new(beta.locked_probability(self.n1[z], self.n0[z]));
        }
        self.n_obs += 1;
        self.origin = None;
        self.refit(model, space, beta, prior);
    }

    /// Recomputes the posterior from the counts under `model`'s likelihoods.
    fn refit(
        &mut self,
        model: &BeliefModel,
        space: &HypothesisSpace,
        beta: &BetaPrior,
        prior: &[f64],
    ) {
        let mut shift = f64::NEG_INFINITY;
        for (h, &p) in prior.iter().enumerate() {
            if p > 0.0 {
                shift = shift.max(self.log_likelihood_under(model, space, beta, h));
            }
        }
        for (h, &p) in prior.iter().enumerate() {
            self.log_weight[h] = if p > 0.0 {
                p.ln() + (self.log_likelihood_under(model, space, beta, h) - shift)
            } else {
                f64::NEG_INFINITY
            };
        }
        self.normalise();
        self.entropy = entropy(&self.post, &self.log_post);
    }

    /// `ln L(h)` under `model`, from the counts:
    ///
    /// - a locker hypothesis, `exact`: `Σ_z ln B(α+n1_z, β+n0_z) − ln B(α, β)`; `pseudo`:
    ///   `Σ_z n1_z ln(α+n1_z) + n0_z ln(β+n0_z) − n_z ln(α+β+n_z)`;
    /// - `I`, `exact`: `ln B(α+n1, β+n0) − ln B(α, β)`; `double`:
    ///   `ln B(α+2n1, β+2n0) − ln B(α+n1, β+n0)`.
    pub fn log_likelihood_under(
        &self,
        model: &BeliefModel,
        space: &HypothesisSpace,
        beta: &BetaPrior,
        h: usize,
    ) -> f64 {
        let independent = space.hypotheses()[h].parents().is_empty();
        let (a, b) = (beta.alpha, beta.beta);
        match (independent, model.indep_likelihood, model.likelihood) {
            (true, IndepLikelihood::Double, _) => space
                .cells_of(h)
                .map(|z| {
                    let (n1, n0) = (self.n1[z] as f64, self.n0[z] as f64);
                    ln_beta(a + 2.0 * n1, b + 2.0 * n0) - ln_beta(a + n1, b + n0)
                })
                .sum(),
            (false, _, Likelihood::Pseudo) => space
                .cells_of(h)
                .map(|z| {
                    let (n1, n0) = (self.n1[z] as f64, self.n0[z] as f64);
                    let term = |n: f64, x: f64| if n > 0.0 { n * x.ln() } else { 0.0 };
                    term(n1, a + n1) + term(n0, b + n0) - term(n1 + n0, a + b + n1 + n0)
                })
                .sum(),
            _ => self.log_marginal_likelihood(space, beta, h),
        }
    }

    /// `P(ℓ = 1 | c)` under `model`'s predictive. With `m_h` the counts of the cell `c` selects
    /// under `h` and `H` the hypotheses used (all, or the lockers only when `I` is dropped):
    /// `mixture`: `Σ_h b(h) (α + m1_h)/(α + β + m_h)`, a dropped `I` predicting `α/(α+β)`;
    /// `pooled`: `(α + Σ_{h∈H} b(h) m1_h) / (α + β + Σ_{h∈H} b(h) m_h)`.
    pub fn predictive_under(
        &self,
        model: &BeliefModel,
        space: &HypothesisSpace,
        beta: &BetaPrior,
        c: &Config,
    ) -> f64 {
        let dropped = model.predictive_indep == PredictiveIndep::Dropped;
        let independent = |h: usize| space.hypotheses()[h].parents().is_empty();
        match model.predictive_form {
            PredictiveForm::Mixture => {
                let mut p = 0.0;
                for h in 0..space.len() {
                    let q = if dropped && independent(h) {
                        beta.locked_probability(0, 0)
                    } else {
                        let z = space.cell_index(h, c);
                        beta.locked_probability(self.n1[z], self.n0[z])
                    };
                    p += self.post[h] * q;
                }
                p
            }
            PredictiveForm::Pooled => {
                let (mut locked, mut all) = (0.0, 0.0);
                for h in 0..space.len() {
                    if dropped && independent(h) {
                        continue;
                    }
                    let z = space.cell_index(h, c);
                    locked += self.post[h] * self.n1[z] as f64;
                    all += self.post[h] * (self.n1[z] + self.n0[z]) as f64;
                }
                (beta.alpha + locked) / (beta.alpha + beta.beta + all)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use crate::belief::math::ln_beta;
    use crate::belief::prior::{Adversarial, Uniform};
    use crate::belief::{Belief, BeliefModel, BetaPrior, HypothesisSpace};
    use crate::config::Config;
    use crate::test_support::line_context;

    fn belief(model: BeliefModel, n: usize, uniform: bool) -> Belief {
        let space = Arc::new(HypothesisSpace::one_to_one(n));
        let ctx = line_context(n);
        if uniform {
            Belief::new_with_model(space, BetaPrior::default(), &mut Uniform, &ctx, model)
        } else {
            Belief::new_with_model(space, BetaPrior::default(), &mut Adversarial, &ctx, model)
        }
        .unwrap()
    }

    #[test]
    fn pseudo_and_double_likelihoods_by_hand() {
        // Two joints, α = 0.7, self excluded (study): joint 1 read locked at 00, then free at
        // 10 (joint 0 open). Hypotheses of joint 1: I and "joint 0" (self has prior 0).
        // I, doubled: B(2.7, 2.7)/B(1.7, 1.7) = 1.7² Γ(3.4)/Γ(5.4) = 2.89/(4.4 · 3.4).
        // Joint 0, pseudo: each cell one reading, (α+1)/(2α+1) = 1.7/2.4 each.
        let mut b = belief(BeliefModel::STUDY, 2, true);
        assert_eq!(b.prior(1), &[0.5, 0.5, 0.0]);
        b.observe(1, &Config::CLOSED, true);
        b.observe(1, &Config::CLOSED.flipped(0), false);
        let l_i = 2.89 / (4.4 * 3.4);
        let l_0 = (1.7f64 / 2.4).powi(2);
        let post = b.posterior(1);
        assert!((post[0] - l_i / (l_i + l_0)).abs() < 1e-14, "{post:?}");
        assert!((post[1] - l_0 / (l_i + l_0)).abs() < 1e-14, "{post:?}");
        assert_eq!(post[2], 0.0);
        let (space, beta, model) = (b.space(), b.beta(), b.model());
        let joint = b.joint(1);
        let double = joint.log_likelihood_under(model, space, beta, 0);
        assert!((double - (ln_beta(2.7, 2.7) - ln_beta(1.7, 1.7))).abs() < 1e-14);
        // The self hypothesis (cells c_1 = 0 twice): 1.7 · 1.7 / 3.4².
        let own = joint.log_likelihood_under(model, space, beta, 2);
        assert!((own - (2.89f64 / 11.56).ln()).abs() < 1e-14);
        // The pooled predictive without I at 10: cell "c_0 = 1" holds the free reading.
        let p = b.predictive_locked(1, &Config::CLOSED.flipped(0));
        assert!((p - 0.7 / (1.4 + post[1])).abs() < 1e-14, "{p}");
        // Joints never observed predict 1/2, and the mixture without I gives I 1/2.
        assert_eq!(b.predictive_locked(0, &Config::CLOSED), 0.5);
    }

    #[test]
    fn under_the_study_a_first_reading_teaches_nothing() {
        // Every hypothesis scores one reading (α+1)/(2α+1): the posterior stays the prior.
        for uniform in [true, false] {
            let mut b = belief(BeliefModel::STUDY, 4, uniform);
            let prior = b.prior(3).to_vec();
            b.observe(3, &Config::CLOSED, true);
            for (p, q) in b.posterior(3).iter().zip(&prior) {
                assert!((p - q).abs() < 1e-15);
            }
        }
        // The pseudo-likelihood alone does not: I keeps the exact α/(α+β) = 1/2 < 1.7/2.4.
        let pseudo = BeliefModel::parse("exact", &["likelihood=pseudo".into()]).unwrap();
        let mut b = belief(pseudo, 4, true);
        b.observe(3, &Config::CLOSED, true);
        assert!(b.posterior(3)[0] < 0.2);
    }

    #[test]
    fn the_exact_switches_of_the_refit_give_the_exact_posterior() {
        // A model whose likelihood is exact but whose predictive is not keeps the incremental
        // update; the refit with exact likelihoods agrees with it.
        let model = BeliefModel::parse("exact", &["predictive_form=pooled".into()]).unwrap();
        let mut a = belief(model, 3, true);
        let mut b = belief(BeliefModel::EXACT, 3, true);
        let readings = [
            (1, 0b000, true),
            (1, 0b001, false),
            (2, 0b011, false),
            (1, 0b011, true),
        ];
        for (j, bits, locked) in readings {
            let c = Config::from_open((0..3).map(|k| bits >> k & 1 == 1));
            a.observe(j, &c, locked);
            b.observe(j, &c, locked);
        }
        assert_eq!(a.posterior(1), b.posterior(1));
        let recomputed = b.recomputed_log_posterior(1);
        for (x, y) in a.joint(1).log_posterior().iter().zip(recomputed) {
            assert!((x - y).abs() < 1e-12);
        }
    }
}
