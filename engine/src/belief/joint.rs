//! The posterior over one joint's dependency `D^j`, kept from sufficient statistics.
//!
//! Each hypothesis `h` has a Bernoulli locking parameter per cell with a Beta(α, β) prior. Adding
//! an observation in cell `z` multiplies the marginal likelihood by the cell's predictive,
//! `B(α+n1+1, β+n0)/B(α+n1, β+n0) = (α+n1)/(α+β+n)` (or its complement), so an update costs one
//! logarithm per hypothesis and no `ln Γ`. The unnormalised log weights are kept with their
//! maximum at 0; a step whose predictive is the same under every hypothesis (the first
//! observation of a joint) adds exactly 0 to every weight and so leaves the posterior bit for bit
//! unchanged, which makes the "uninformative first action" scores exactly 0 (SPEC §2).

use super::hypothesis::HypothesisSpace;
use super::math::{entropy, kl_divergence, ln_beta, log_sum_exp};
use crate::config::Config;

/// The Beta(α, β) prior of every cell's locking parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BetaPrior {
    /// Pseudo-count of locked observations.
    pub alpha: f64,
    /// Pseudo-count of unlocked observations.
    pub beta: f64,
}

impl Default for BetaPrior {
    /// SPEC §2: α = β = 0.1.
    fn default() -> Self {
        BetaPrior {
            alpha: 0.1,
            beta: 0.1,
        }
    }
}

/// Why a Beta prior was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("α = β must be a positive finite number, got {0}")]
pub struct BetaPriorError(pub f64);

impl BetaPrior {
    /// The symmetric prior Beta(α, α) of docs/model.md §2; refuses α that is not a positive
    /// finite number (the one place this is checked).
    pub fn symmetric(alpha: f64) -> Result<BetaPrior, BetaPriorError> {
        if alpha.is_finite() && alpha > 0.0 {
            Ok(BetaPrior { alpha, beta: alpha })
        } else {
            Err(BetaPriorError(alpha))
        }
    }

    /// Predictive probability that a cell with counts `n1` locked and `n0` unlocked is locked.
    #[inline]
    pub fn locked_probability(&self, n1: u32, n0: u32) -> f64 {
        (self.alpha + n1 as f64) / (self.alpha + self.beta + (n1 + n0) as f64)
    }
}

/// Posterior over `D^j` for one joint, with its counts and cached probabilities.
#[derive(Clone, Debug, PartialEq)]
pub struct JointBelief {
    /// Unnormalised log weight per hypothesis (`ln π + ln ML` up to a constant, max 0).
    log_weight: Vec<f64>,
    /// Normalised log posterior per hypothesis.
    log_post: Vec<f64>,
    /// Posterior per hypothesis (`exp(log_post)`).
    post: Vec<f64>,
    /// Locked counts per (hypothesis, cell), flat as laid out by the space.
    n1: Vec<u32>,
    /// Unlocked counts per (hypothesis, cell).
    n0: Vec<u32>,
    /// Observations of this joint so far.
    n_obs: u32,
    /// `H[b(D^j)]`, cached.
    entropy: f64,
}

impl JointBelief {
    /// The belief before any observation: the prior `π_j` (normalised, finite, non-negative).
    pub fn from_prior(space: &HypothesisSpace, prior: &[f64]) -> JointBelief {
        debug_assert_eq!(prior.len(), space.len());
        let log_weight: Vec<f64> = prior.iter().map(|&p| p.ln()).collect();
        let mut belief = JointBelief {
            log_post: vec![0.0; space.len()],
            post: vec![0.0; space.len()],
            log_weight,
            n1: vec![0; space.n_cells()],
            n0: vec![0; space.n_cells()],
            n_obs: 0,
            entropy: 0.0,
        };
        belief.normalise();
        belief
    }

    /// Adds the observation "locked = `locked` at configuration `c`".
    pub fn observe(&mut self, space: &HypothesisSpace, beta: &BetaPrior, c: Config, locked: bool) {
        // The shift (the largest predictive's log) keeps the weights' scale; when every
        // hypothesis predicts alike each term is exactly 0, so the weights do not change at all.
        let mut best = 0.0f64;
        for h in 0..space.len() {
            if self.log_weight[h] > f64::NEG_INFINITY {
                best = best.max(self.predictive_of(space, beta, h, c, locked));
            }
        }
        let shift = best.ln();
        for h in 0..space.len() {
            let z = space.cell_index(h, c);
            if self.log_weight[h] > f64::NEG_INFINITY {
                self.log_weight[h] += self.predictive_of(space, beta, h, c, locked).ln() - shift;
            }
            if locked {
                self.n1[z] += 1;
            } else {
                self.n0[z] += 1;
            }
        }
        self.n_obs += 1;
        self.normalise();
    }

    /// Hypothesis `h`'s predictive probability of observing `locked` at `c`.
    #[inline]
    fn predictive_of(
        &self,
        space: &HypothesisSpace,
        beta: &BetaPrior,
        h: usize,
        c: Config,
        locked: bool,
    ) -> f64 {
        let z = space.cell_index(h, c);
        let p1 = beta.locked_probability(self.n1[z], self.n0[z]);
        if locked {
            p1
        } else {
            1.0 - p1
        }
    }

    fn normalise(&mut self) {
        let max = self
            .log_weight
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        if max != 0.0 && max.is_finite() {
            for w in &mut self.log_weight {
                *w -= max;
            }
        }
        let total = log_sum_exp(&self.log_weight);
        for h in 0..self.log_weight.len() {
            self.log_post[h] = self.log_weight[h] - total;
            self.post[h] = self.log_post[h].exp();
        }
        self.entropy = entropy(&self.post, &self.log_post);
    }

    /// The posterior `b(D^j = h)` for every hypothesis.
    pub fn posterior(&self) -> &[f64] {
        &self.post
    }

    /// The log posterior `ln b(D^j = h)` (`-inf` for a hypothesis with prior 0).
    pub fn log_posterior(&self) -> &[f64] {
        &self.log_post
    }

    /// `H[b(D^j)]` in nats.
    pub fn entropy(&self) -> f64 {
        self.entropy
    }

    /// `KL(self ‖ other)` between two beliefs over the same joint.
    pub fn kl(&self, other: &JointBelief) -> f64 {
        kl_divergence(&self.post, &self.log_post, &other.log_post)
    }

    /// Number of observations of this joint.
    pub fn n_observations(&self) -> u32 {
        self.n_obs
    }

    /// The counts `(n1, n0)` of locked and unlocked observations in cell `z` (an index from
    /// [`HypothesisSpace::cells_of`]); posterior sampling draws a cell's parameter from them.
    pub fn cell_counts(&self, z: usize) -> (u32, u32) {
        (self.n1[z], self.n0[z])
    }

    /// SPEC §2 predictive: `P(ℓ = 1 | c) = Σ_h b(h) (α + n1_z)/(α + β + n_z)`.
    pub fn predictive_locked(&self, space: &HypothesisSpace, beta: &BetaPrior, c: Config) -> f64 {
        let mut p = 0.0;
        for h in 0..space.len() {
            if self.post[h] > 0.0 {
                let z = space.cell_index(h, c);
                p += self.post[h] * beta.locked_probability(self.n1[z], self.n0[z]);
            }
        }
        p
    }

    /// `ln ML_j(h) = Σ_z ln B(α+n1_z, β+n0_z) − ln B(α, β)`, recomputed from the counts with ln Γ.
    ///
    /// The reference against which the incremental update is tested.
    pub fn log_marginal_likelihood(
        &self,
        space: &HypothesisSpace,
        beta: &BetaPrior,
        h: usize,
    ) -> f64 {
        let base = ln_beta(beta.alpha, beta.beta);
        space
            .cells_of(h)
            .map(|z| {
                ln_beta(
                    beta.alpha + self.n1[z] as f64,
                    beta.beta + self.n0[z] as f64,
                ) - base
            })
            .sum()
    }
}

impl JointBelief {
    /// Overwrites `self` with `other`, reusing `self`'s buffers (no allocation once sized).
    ///
    /// The hot paths of look-ahead keep one scratch belief per depth and copy into it.
    pub fn copy_from(&mut self, other: &JointBelief) {
        self.log_weight.clone_from(&other.log_weight);
        self.log_post.clone_from(&other.log_post);
        self.post.clone_from(&other.post);
        self.n1.clone_from(&other.n1);
        self.n0.clone_from(&other.n0);
        self.n_obs = other.n_obs;
        self.entropy = other.entropy;
    }
}
