//! Synthetic subjects: trials on the layout's simulated robot whose choices are drawn from a
//! candidate's own likelihood model — `p = (1 − ε) π_β + ε / N` from the same
//! [`Decider`] the fit uses — so a fit of the data they produce should recover `β` and `ε`.

use rand::Rng;

use crate::config::Config;
use crate::experiment::spec::{BeliefSpec, LockboxSpec, ModelSpec, Named};
use crate::experiment::sweep::MAX_STEPS;
use crate::experiment::{run_custom, TrialSeeds, TrialSpec, Watch};
use crate::layout::Layout;
use crate::recorded::{RecordedData, RecordedTrial};
use crate::rng::{rng_from_seed, TrialRng};
use crate::sim::SimRobot;
use crate::strategy::{DecisionContext, Strategy, StrategyError};

use super::candidate::{Candidate, Decider};
use super::likelihood::{ln_prob, softplus, Choice};
use super::FitError;

/// A strategy that draws from a candidate's choice probabilities.
struct Sampled {
    decider: Decider,
    beta: f64,
    logit_eps: f64,
    configs: Vec<Config>,
}

impl Strategy for Sampled {
    fn name(&self) -> &str {
        "sampled"
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        _scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        let n = ctx.n_joints();
        let policy = self
            .decider
            .decide(ctx)
            .map_err(|e| StrategyError::Script(e.to_string()))?;
        let (ln_eps, ln_one_minus) = (-softplus(-self.logit_eps), -softplus(self.logit_eps));
        let p: Vec<f64> = (0..n)
            .map(|j| {
                let c = Choice {
                    n,
                    chosen: j,
                    policy: policy.clone(),
                };
                ln_prob(&c, self.beta, ln_eps, ln_one_minus).exp()
            })
            .collect();
        self.configs.push(ctx.config.clone());
        let total: f64 = p.iter().sum();
        let mut u = rng.gen::<f64>() * total;
        for (j, &pj) in p.iter().enumerate() {
            if u < pj {
                return Ok(j);
            }
            u -= pj;
        }
        Ok(n - 1)
    }
}

/// The most actions one call of [`simulate`] makes, over all its subjects and trials: every
/// one is held in memory (a recorded step each) until the data are written.
pub const MAX_SIMULATED_ACTIONS: u64 = 10_000_000;

/// `subjects` synthetic subjects of `trials` trials × `steps` actions each from `candidate`
/// at `β = beta`, `ε = epsilon`, all seeded from `seed`. Subject `s` is named `s<s>`.
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    candidate: &Candidate,
    layout: &Layout,
    beta: f64,
    epsilon: f64,
    subjects: usize,
    trials: usize,
    steps: usize,
    seed: u64,
) -> Result<RecordedData, FitError> {
    if !(0.0..1.0).contains(&epsilon) || epsilon <= 0.0 || beta.is_nan() || beta < 0.0 {
        return Err(FitError::new(format!(
            "simulate needs β ≥ 0 and 0 < ε < 1, not β = {beta}, ε = {epsilon}"
        )));
    }
    let actions = (subjects as u64)
        .saturating_mul(trials as u64)
        .saturating_mul(steps as u64);
    if steps > MAX_STEPS || actions > MAX_SIMULATED_ACTIONS {
        return Err(FitError::new(format!(
            "simulate: {subjects} subjects × {trials} trials × {steps} actions is more than one \
             run simulates (at most {MAX_STEPS} actions a trial and {MAX_SIMULATED_ACTIONS} in \
             all: every action is held in memory until the data are written); simulate fewer \
             at a time"
        )));
    }
    let mut prior = candidate.load_prior()?;
    let mut seeds = rng_from_seed(seed);
    let mut out = Vec::new();
    for s in 0..subjects {
        for t in 0..trials {
            let trial_seed: u64 = seeds.gen();
            let mut spec = TrialSpec::new(LockboxSpec::of_layout(layout, None), "subject");
            spec.belief = BeliefSpec {
                model: ModelSpec::labelled(&candidate.model, None),
                alpha: candidate.beta_prior.alpha,
                beta: Some(candidate.beta_prior.beta),
                parents: candidate.parents,
                prior: Named::plain(&candidate.prior_spec),
            };
            spec.steps = steps;
            spec.seeds = TrialSeeds {
                sim: trial_seed,
                strategy: trial_seed ^ 0x5eed,
            };
            let mut robot = SimRobot::new(layout, rng_from_seed(trial_seed));
            let mut strategy = Sampled {
                decider: Decider::new(candidate)?,
                beta,
                logit_eps: (epsilon / (1.0 - epsilon)).ln(),
                configs: Vec::new(),
            };
            let record = run_custom(
                &spec,
                &mut robot,
                None,
                prior.as_mut(),
                &mut strategy,
                Watch::default(),
            )
            .map_err(|e| FitError::new(format!("simulating {}: {e}", candidate.name)))?;
            let mut choices = Vec::with_capacity(steps);
            for row in &record.rows[1..] {
                let locked = row.observed.ok_or_else(|| {
                    FitError::new(format!(
                        "layout {}: a simulated action failed and gave no observation; \
                         simulate on a layout without phase failures",
                        layout.name()
                    ))
                })?;
                choices.push((row.joint.expect("rows after 0 have a joint"), !locked));
            }
            let start = strategy
                .configs
                .first()
                .cloned()
                .unwrap_or_else(|| layout.initial_config());
            let trial =
                RecordedTrial::from_choices(&format!("s{s}"), &format!("{t}"), start, &choices);
            for (k, step) in trial.steps.iter().enumerate() {
                if step.config_before != strategy.configs[k] {
                    return Err(FitError::new(format!(
                        "layout {}: its simulator's configuration at step {k} is not what \
                         flipping each moved joint gives (a partial block?); recorded data \
                         could not describe it",
                        layout.name()
                    )));
                }
            }
            out.push(trial);
        }
    }
    Ok(RecordedData {
        source: format!(
            "synthetic: {} at β = {beta}, ε = {epsilon}, seed {seed}",
            candidate.name
        ),
        trials: out,
    })
}
