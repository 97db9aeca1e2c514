//! Candidate models: a strategy × a prior × belief settings, and what each says about every
//! recorded choice ([`choices`]), computed by replaying the recorded trial through the belief.
//!
//! The same [`decide`] serves the likelihood and the simulation of subjects
//! ([`super::simulate`]), so the model that generates synthetic data is, by construction, the
//! model that is fitted.

use std::sync::Arc;

use crate::belief::model::Untried;
use crate::belief::{Belief, BetaPrior, HypothesisSpace, Prior, PriorContext};
use crate::history::Step;
use crate::layout::Layout;
use crate::recorded::RecordedTrial;
use crate::resolve;
use crate::robot::BoxDescription;
use crate::strategy::{untried, DecisionContext, Expert, Lookahead, LookaheadRule};

use super::likelihood::{Choice, Policy};
use super::FitError;

/// Which policy a candidate follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Uniform over all joints: no parameter.
    Random,
    /// The expert heuristic: its choice set gets `1 − ε`; one parameter, `ε`.
    Expert,
    /// A belief strategy's scores under a softmax: `β` and `ε`.
    Scored(LookaheadRule),
}

impl Kind {
    /// A native strategy by name (script strategies are not fitted yet).
    pub fn named(name: &str) -> Option<Kind> {
        Some(match name {
            "random" => Kind::Random,
            "expert" => Kind::Expert,
            "minent" => Kind::Scored(LookaheadRule::MinEntropy),
            "maxce" => Kind::Scored(LookaheadRule::MaxCrossEntropy),
            "maxce2" => Kind::Scored(LookaheadRule::PseudoTwoStep),
            "maxce2_full" => Kind::Scored(LookaheadRule::FullTwoStep),
            _ => return None,
        })
    }

    /// The number of fitted parameters.
    pub fn n_params(self) -> usize {
        match self {
            Kind::Random => 0,
            Kind::Expert => 1,
            Kind::Scored(_) => 2,
        }
    }
}

/// One candidate model.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// `strategy/prior`, `/p<K>` appended for parent sets of up to `K > 1` (`random` and
    /// `expert` alone: their choices do not depend on the prior or the belief).
    pub name: String,
    /// The strategy's name.
    pub strategy: String,
    /// The prior's name or script path.
    pub prior: String,
    /// The policy.
    pub kind: Kind,
    /// The largest parent set of the belief (1 = the 1-to-1 model).
    pub parents: usize,
}

impl Candidate {
    /// The candidate `strategy × prior` with parent sets of up to `parents`; an unknown
    /// strategy is refused with the known names.
    pub fn new(strategy: &str, prior: &str, parents: usize) -> Result<Candidate, FitError> {
        let kind = Kind::named(strategy).ok_or_else(|| {
            FitError::new(format!(
                "strategy {strategy:?} cannot be fitted: use random, expert, minent, maxce, \
                 maxce2 or maxce2_full (script strategies are not supported yet)"
            ))
        })?;
        let mut name = match kind {
            Kind::Random | Kind::Expert => strategy.to_string(),
            Kind::Scored(_) => format!("{strategy}/{prior}"),
        };
        if parents > 1 && matches!(kind, Kind::Scored(_)) {
            name.push_str(&format!("/p{parents}"));
        }
        Ok(Candidate {
            name,
            strategy: strategy.to_string(),
            prior: prior.to_string(),
            kind,
            parents,
        })
    }

    /// The candidate's prior, resolved.
    pub fn load_prior(&self) -> Result<Box<dyn Prior + Send>, FitError> {
        resolve::prior(&self.prior)
            .map_err(|e| FitError::new(format!("candidate {}: {e}", self.name)))
    }
}

/// Scratch a candidate keeps across the steps of a trial.
pub struct Decider {
    kind: Kind,
    lookahead: Option<Lookahead>,
    scores: Vec<f64>,
}

impl Decider {
    /// A decider for `kind`.
    pub fn new(kind: Kind) -> Decider {
        Decider {
            kind,
            lookahead: match kind {
                Kind::Scored(rule) => Some(Lookahead::new(rule)),
                _ => None,
            },
            scores: Vec::new(),
        }
    }

    /// The candidate's policy at `ctx` (before `β`, `ε`): docs/fitting.md, "untried joints and
    /// ties". A belief strategy under the untried-first rule chooses uniformly among the untried
    /// joints while there are any, as the native strategy does; afterwards it is a softmax of
    /// its scores, in which tied scores get equal probability.
    pub fn decide(&mut self, ctx: &DecisionContext) -> Policy {
        let n = ctx.n_joints();
        match self.kind {
            Kind::Random => Policy::Set((0..n).collect()),
            Kind::Expert => Policy::Set(Expert::choices(ctx)),
            Kind::Scored(_) => {
                if ctx.belief.model().untried == Untried::First {
                    let untried = untried(ctx.belief);
                    if !untried.is_empty() {
                        return Policy::Set(untried);
                    }
                }
                let lookahead = self.lookahead.as_mut().expect("scored kinds have one");
                self.scores.clear();
                lookahead.score_all(ctx.belief, &ctx.config, &mut self.scores);
                Policy::Scores(self.scores.clone())
            }
        }
    }
}

/// The fresh belief a candidate starts a trial with.
pub fn initial_belief(
    candidate: &Candidate,
    description: &BoxDescription,
    prior: &mut dyn Prior,
) -> Result<Belief, FitError> {
    let n = description.n_joints();
    let ctx = PriorContext::new(description.clone()).with_parents(candidate.parents);
    let space = Arc::new(HypothesisSpace::with_parents(n, candidate.parents));
    Belief::new(space, BetaPrior::default(), prior, &ctx)
        .map_err(|e| FitError::new(format!("candidate {}: {e}", candidate.name)))
}

/// What `candidate` says about every choice of `trial`: the recorded history replayed through
/// the belief (`Belief::observe(j, config_before, locked)`), the policy taken before each step.
pub fn choices(
    candidate: &Candidate,
    layout: &Layout,
    prior: &mut dyn Prior,
    trial: &RecordedTrial,
) -> Result<Vec<Choice>, FitError> {
    let description = layout.box_description();
    let n = description.n_joints();
    let mut belief = initial_belief(candidate, &description, prior)?;
    let mut decider = Decider::new(candidate.kind);
    let mut history: Vec<Step> = Vec::with_capacity(trial.steps.len());
    let mut out = Vec::with_capacity(trial.steps.len());
    for (t, step) in trial.steps.iter().enumerate() {
        let ctx = DecisionContext {
            belief: &belief,
            config: step.config_before.clone(),
            step: t,
            history: &history,
            description: &description,
        };
        let policy = decider.decide(&ctx);
        out.push(Choice {
            n,
            chosen: step.joint,
            policy,
        });
        belief.observe(step.joint, &step.config_before, !step.moved);
        let after = if step.moved {
            step.config_before.flipped(step.joint)
        } else {
            step.config_before.clone()
        };
        history.push(Step {
            joint: step.joint,
            config_before: step.config_before.clone(),
            config_after: after,
            observed: Some(!step.moved),
            moved: step.moved,
        });
    }
    Ok(out)
}
