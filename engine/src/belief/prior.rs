//! Priors `π_j` over each joint's hypotheses, behind one interface.
//!
//! A prior gives one weight per hypothesis (index 0 = `I`, index `1 + k` = joint `k`, then the
//! larger parent sets in the order of [`parent_sets`] when the model has them); the weights are
//! validated (finite, non-negative, not all zero) and normalised here, whoever made them: a
//! built-in prior or a script.

use thiserror::Error;

use super::hypothesis::{count_parent_sets, parent_sets, Hypothesis};
use crate::location::Location;
use crate::robot::BoxDescription;

/// What a prior may know about the box: its public description — joints (names, kinds, ranges,
/// open limits, locations) and goals — never its rules.
#[derive(Clone, Debug)]
pub struct PriorContext {
    /// The box's public description.
    pub description: BoxDescription,
    /// The largest parent set of the belief's hypotheses (1: the 1-to-1 model).
    pub parents: usize,
}

impl PriorContext {
    /// The context of a box described by `description`, for the 1-to-1 model.
    pub fn new(description: BoxDescription) -> PriorContext {
        PriorContext {
            description,
            parents: 1,
        }
    }

    /// The same box for a belief over parent sets of at most `parents` joints.
    pub fn with_parents(mut self, parents: usize) -> PriorContext {
        self.parents = parents;
        self
    }

    /// The hypotheses a prior weighs, in index order (the same for every joint).
    pub fn hypotheses(&self) -> Vec<Hypothesis> {
        parent_sets(self.n_joints(), self.parents)
    }

    /// How many weights a prior gives per joint: `N + 1` in the 1-to-1 model.
    pub fn n_hypotheses(&self) -> usize {
        count_parent_sets(self.n_joints(), self.parents)
    }

    /// Number of joints `N`.
    pub fn n_joints(&self) -> usize {
        self.description.n_joints()
    }

    /// Joint locations `p_j` (any unit).
    pub fn locations(&self) -> Vec<Location> {
        self.description.locations()
    }

    /// Euclidean distance `‖p_i − p_k‖`.
    pub fn distance(&self, i: usize, k: usize) -> f64 {
        self.description.distance(i, k)
    }
}

/// Why a prior's weights were refused.
#[derive(Debug, Error, PartialEq)]
pub enum PriorError {
    /// Wrong number of weights.
    #[error("prior {prior:?} gave {got} weights for joint {joint}; it must give one weight per hypothesis, {expected} here (with one locker or none that is N+1: index 0 = I, index 1+k = joint k; with parent sets, the order of ctx.hypotheses)")]
    WrongLength {
        /// The prior's name.
        prior: String,
        /// The joint concerned.
        joint: usize,
        /// How many weights it gave.
        got: usize,
        /// How many it must give.
        expected: usize,
    },
    /// A NaN or infinite weight.
    #[error("prior {prior:?} gave a non-finite weight {value} for joint {joint}, hypothesis {index}; weights must be finite numbers ≥ 0")]
    NotFinite {
        /// The prior's name.
        prior: String,
        /// The joint concerned.
        joint: usize,
        /// The hypothesis index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A negative weight.
    #[error("prior {prior:?} gave a negative weight {value} for joint {joint}, hypothesis {index}; weights must be ≥ 0")]
    Negative {
        /// The prior's name.
        prior: String,
        /// The joint concerned.
        joint: usize,
        /// The hypothesis index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Every weight zero.
    #[error("prior {prior:?} gave only zero weights for joint {joint}; at least one hypothesis needs a positive weight")]
    AllZero {
        /// The prior's name.
        prior: String,
        /// The joint concerned.
        joint: usize,
    },
    /// Weights whose sum overflows (or that normalise to nothing).
    #[error("prior {prior:?} gave weights for joint {joint} that sum to {total}, too large to normalise; only their ratios matter, so scale them down (e.g. divide by the largest)")]
    Overflow {
        /// The prior's name.
        prior: String,
        /// The joint concerned.
        joint: usize,
        /// Their sum.
        total: f64,
    },
    /// A prior that cannot be formed for this box.
    #[error("prior {prior:?} cannot be used here: {reason}")]
    Unusable {
        /// The prior's name.
        prior: String,
        /// Why.
        reason: String,
    },
    /// An unknown prior name.
    #[error("unknown prior {name:?}; known priors: {known}, or a path to a prior script (*.rhai)")]
    Unknown {
        /// The name as written.
        name: String,
        /// The names that are known, comma-separated.
        known: String,
    },
}

/// A prior over every joint's hypotheses.
pub trait Prior {
    /// The prior's name as reports show it.
    fn name(&self) -> &str;
    /// Raw weights for joint `j` (validated and normalised by [`validated_weights`]).
    fn weights(&mut self, ctx: &PriorContext, j: usize) -> Result<Vec<f64>, PriorError>;
}

/// Checks a prior's weights for joint `j` and normalises them to sum to 1.
pub fn validated_weights(
    prior: &str,
    j: usize,
    expected: usize,
    mut weights: Vec<f64>,
) -> Result<Vec<f64>, PriorError> {
    if weights.len() != expected {
        return Err(PriorError::WrongLength {
            prior: prior.into(),
            joint: j,
            got: weights.len(),
            expected,
        });
    }
    for (index, &value) in weights.iter().enumerate() {
        if !value.is_finite() {
            return Err(PriorError::NotFinite {
                prior: prior.into(),
                joint: j,
                index,
                value,
            });
        }
        if value < 0.0 {
            return Err(PriorError::Negative {
                prior: prior.into(),
                joint: j,
                index,
                value,
            });
        }
    }
    let total: f64 = weights.iter().sum();
    if total <= 0.0 {
        return Err(PriorError::AllZero {
            prior: prior.into(),
            joint: j,
        });
    }
    for w in &mut weights {
        *w /= total;
    }
    // Finite weights can still sum to infinity (1e308 each): every normalised weight is then 0
    // and the belief would be NaN. Checked on the normalised weights; only their ratios matter,
    // so the prior can always scale them down.
    if !weights.iter().any(|&w| w > 0.0) || !total.is_finite() {
        return Err(PriorError::Overflow {
            prior: prior.into(),
            joint: j,
            total,
        });
    }
    Ok(weights)
}

/// Names of the built-in priors.
pub const BUILTIN_PRIORS: &[&str] = &["uniform", "adversarial", "proximity", "size-penalised"];

/// A built-in prior by name.
pub fn builtin(name: &str) -> Option<Box<dyn Prior + Send>> {
    match name {
        "uniform" => Some(Box::new(Uniform)),
        "adversarial" => Some(Box::new(Adversarial)),
        "proximity" => Some(Box::new(Proximity)),
        SizePenalised::NAME => Some(Box::new(SizePenalised::default())),
        _ => None,
    }
}

/// SPEC §2: `π_j(h) = 1/(N+1)`.
pub struct Uniform;

impl Prior for Uniform {
    fn name(&self) -> &str {
        "uniform"
    }
    fn weights(&mut self, ctx: &PriorContext, _j: usize) -> Result<Vec<f64>, PriorError> {
        let h = ctx.n_hypotheses();
        Ok(vec![1.0 / h as f64; h])
    }
}

/// SPEC §2: `π_j(I) = 0.7`, `π_j(k) = 0.3/(N−1)` for `k ≠ j`, `π_j(j) = 0`.
pub struct Adversarial;

impl Prior for Adversarial {
    fn name(&self) -> &str {
        "adversarial"
    }
    fn weights(&mut self, ctx: &PriorContext, j: usize) -> Result<Vec<f64>, PriorError> {
        // 0.7 on I; 0.3 spread evenly over the non-empty sets without j (with single lockers,
        // the N − 1 other joints).
        let sets = ctx.hypotheses();
        let without_j = |h: &Hypothesis| !h.parents().is_empty() && !h.has_parent(j);
        let count = sets.iter().filter(|h| without_j(h)).count();
        let mut w = vec![0.0; sets.len()];
        w[0] = 0.7;
        for (weight, h) in w.iter_mut().zip(&sets) {
            if without_j(h) {
                *weight = 0.3 / count as f64;
            }
        }
        Ok(w)
    }
}

/// SPEC §2 extra: `π_j(I) = 0.7`, the rest split in proportion to `1/‖p_j − p_k‖`, `k ≠ j`.
pub struct Proximity;

/// `size-penalised`: `P(|S| = k) ∝ γ^k` over the set sizes the model has, uniform among the
/// sets of one size (`C(N, k)` of them, `j` itself included). With single lockers and γ = 1 it
/// is 1/2 on `I` and 1/2 spread over the joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizePenalised {
    /// The penalty per parent, `γ > 0` (0.5 unless given as the parameter `gamma`).
    pub gamma: f64,
}

impl SizePenalised {
    /// The prior's name.
    pub const NAME: &'static str = "size-penalised";
}

impl Default for SizePenalised {
    fn default() -> SizePenalised {
        SizePenalised { gamma: 0.5 }
    }
}

impl Prior for SizePenalised {
    fn name(&self) -> &str {
        SizePenalised::NAME
    }

    fn weights(&mut self, ctx: &PriorContext, _j: usize) -> Result<Vec<f64>, PriorError> {
        let sets = ctx.hypotheses();
        let mut per_size = vec![0usize; ctx.parents.min(ctx.n_joints()) + 1];
        for h in &sets {
            per_size[h.parents().len()] += 1;
        }
        let size_weight: Vec<f64> = (0..per_size.len())
            .map(|k| self.gamma.powi(k as i32) / per_size[k] as f64)
            .collect();
        Ok(sets
            .iter()
            .map(|h| size_weight[h.parents().len()])
            .collect())
    }
}

impl Prior for Proximity {
    fn name(&self) -> &str {
        "proximity"
    }
    fn weights(&mut self, ctx: &PriorContext, j: usize) -> Result<Vec<f64>, PriorError> {
        // 0.7 on I; 0.3 over the non-empty sets without j, in proportion to the product of
        // 1/distance over the set's joints (with single lockers, 1/distance).
        let n = ctx.n_joints();
        let mut closeness = vec![0.0; n];
        for k in (0..n).filter(|&k| k != j) {
            let d = ctx.distance(j, k);
            if d <= 0.0 {
                return Err(PriorError::Unusable {
                    prior: "proximity".into(),
                    reason: format!(
                        "joints {j} and {k} share a location; give them distinct locations"
                    ),
                });
            }
            closeness[k] = 1.0 / d;
        }
        let sets = ctx.hypotheses();
        let mut w = vec![0.0; sets.len()];
        w[0] = 0.7;
        let mut total = 0.0;
        for (weight, h) in w.iter_mut().zip(&sets).skip(1) {
            *weight = h
                .parents()
                .iter()
                .map(|&k| closeness[k as usize])
                .product::<f64>();
            total += *weight;
        }
        if total > 0.0 {
            for x in &mut w[1..] {
                *x *= 0.3 / total;
            }
        }
        Ok(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx3() -> PriorContext {
        PriorContext::new(crate::test_support::description(&[
            [0.0, 0.0],
            [1.0, 0.0],
            [3.0, 0.0],
        ]))
    }

    #[test]
    fn builtin_priors_give_the_spec_numbers() {
        let ctx = ctx3();
        assert_eq!(Uniform.weights(&ctx, 1).unwrap(), vec![0.25; 4]);
        assert_eq!(
            Adversarial.weights(&ctx, 1).unwrap(),
            vec![0.7, 0.15, 0.0, 0.15]
        );
        // Joint 0: distances 1 and 3, inverse 1 and 1/3, shares 3/4 and 1/4 of 0.3.
        let w = Proximity.weights(&ctx, 0).unwrap();
        let expected = [0.7, 0.0, 0.225, 0.075];
        for (a, b) in w.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{w:?}");
        }
    }

    #[test]
    fn validation_refuses_bad_weights_and_normalises() {
        assert_eq!(
            validated_weights("p", 0, 2, vec![1.0, 3.0]).unwrap(),
            vec![0.25, 0.75]
        );
        assert!(matches!(
            validated_weights("p", 0, 3, vec![1.0]),
            Err(PriorError::WrongLength { .. })
        ));
        assert!(matches!(
            validated_weights("p", 0, 2, vec![f64::NAN, 1.0]),
            Err(PriorError::NotFinite { .. })
        ));
        assert!(matches!(
            validated_weights("p", 0, 2, vec![-1.0, 2.0]),
            Err(PriorError::Negative { .. })
        ));
        assert!(matches!(
            validated_weights("p", 0, 2, vec![0.0, 0.0]),
            Err(PriorError::AllZero { .. })
        ));
        assert!(matches!(
            validated_weights("p", 0, 3, vec![1e308; 3]),
            Err(PriorError::Overflow { .. })
        ));
        // Large but summable weights are fine.
        let big = 2f64.powi(1020);
        assert_eq!(
            validated_weights("p", 0, 2, vec![big, 3.0 * big]).unwrap(),
            vec![0.25, 0.75]
        );
        let err = validated_weights("mine", 2, 2, vec![0.0, -0.5])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("mine") && err.contains("joint 2") && err.contains("-0.5"),
            "{err}"
        );
    }
}
