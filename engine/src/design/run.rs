//! The two stages of a design study (docs/fitting.md, "Planning an experiment").
//!
//! **Search**: every design is scored on `search_subjects` subjects per generator by what the
//! data say when the generators' parameters are known ([`super::score`]): each subject is
//! simulated from its generator and every generator's likelihood of its choices is computed at
//! the true `β`, `ε` — one replay per generator, no fitting. Designs are ranked by the mutual
//! information between generator and data, then the expected posterior, then file order.
//!
//! **Validation**: the search's best `validate_top` designs and every layout file's design are
//! run as `lockbox fit --recover` runs a layout, on *fresh* subjects (seeds of another stage, so
//! none the search saw): `subjects` subjects per generator, each fitted alone against every
//! candidate (`β`, `ε` free), assigned to its AIC rank 1. The search's best design and the
//! layout files' designs are also validated at every `curve` number of actions.
//!
//! Every subject's seed is mixed from the file's seed, the stage, the design's name, the
//! generator and the subject's index; subjects run in parallel (rayon) and results are
//! collected in a fixed order, so the output does not depend on the number of threads, and a
//! design's search rows do not depend on which shard ran it.

use std::sync::atomic::{AtomicUsize, Ordering};

use rand::seq::SliceRandom;
use rayon::prelude::*;

use super::file::Study;
use super::score::{discrimination, subject_score, wilson, Discrimination, Estimate, SubjectScore};
use super::{seed_of, DesignError};
use crate::belief::math::log_sum_exp;
use crate::fit::candidate::choices;
use crate::fit::likelihood::{log_likelihood, Choice};
use crate::fit::simulate::simulate;
use crate::fit::{fit_all, Candidate};
use crate::layout::Layout;
use crate::recorded::RecordedData;
use crate::rng::rng_from_seed;
use lockbox_results::manifest::Shard;

/// The search stage's seeds.
const SEARCH: u64 = 1;
/// The validation stage's seeds: other subjects than the search's.
const VALIDATION: u64 = 2;

/// Called as subjects finish, from any thread: `(stage, done, total)`.
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// One design's search result.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchRow {
    /// The design's name.
    pub design: String,
    /// Its discrimination with known parameters.
    pub score: Discrimination,
}

/// One simulated subject: drawn parameters, data, seed.
fn subject(
    study: &Study,
    generator: &Candidate,
    layout: &Layout,
    actions: usize,
    seed: u64,
) -> Result<RecordedData, DesignError> {
    let mut rng = rng_from_seed(seed);
    let beta = *study.betas.choose(&mut rng).expect("betas is not empty");
    let epsilon = *study
        .epsilons
        .choose(&mut rng)
        .expect("epsilons is not empty");
    Ok(simulate(
        generator, layout, beta, epsilon, 1, 1, actions, seed,
    )?)
}

/// `ln p(D | h)` at the true parameters: the likelihood of `choices` averaged over the file's
/// `β` × `ε` grid (the subjects draw from it uniformly).
fn marginal(study: &Study, choices: &[Choice]) -> f64 {
    let mut lls = Vec::with_capacity(study.betas.len() * study.epsilons.len());
    for &beta in &study.betas {
        for &eps in &study.epsilons {
            lls.push(log_likelihood(choices, beta, (eps / (1.0 - eps)).ln()));
        }
    }
    log_sum_exp(&lls) - (lls.len() as f64).ln()
}

/// Every generator's `ln p(D | h)` of `data` (one trial) on `layout`.
fn generator_likelihoods(
    study: &Study,
    layout: &Layout,
    data: &RecordedData,
) -> Result<Vec<f64>, DesignError> {
    study
        .generators
        .iter()
        .map(|h| {
            let mut prior = h.load_prior()?;
            let ch = choices(h, layout, prior.as_mut(), &data.trials[0])?;
            Ok(marginal(study, &ch))
        })
        .collect()
}

/// The search: every design this shard owns (all without a shard), in file order.
pub fn search(
    study: &Study,
    shard: Option<Shard>,
    progress: Progress,
) -> Result<Vec<SearchRow>, DesignError> {
    study.check_search_size(shard)?;
    let owned: Vec<usize> = (0..study.designs.len())
        .filter(|&d| shard.is_none_or(|s| s.owns(d)))
        .collect();
    let k = study.generators.len();
    let per = study.search_subjects;
    let tasks: Vec<(usize, usize, usize)> = owned
        .iter()
        .flat_map(|&d| (0..k).flat_map(move |g| (0..per).map(move |s| (d, g, s))))
        .collect();
    let total = tasks.len();
    let done = AtomicUsize::new(0);
    let scores: Vec<SubjectScore> = tasks
        .into_par_iter()
        .map(|(d, g, s)| {
            let design = &study.designs[d];
            let seed = seed_of(study.seed, SEARCH, &design.name, g, s);
            let data = subject(
                study,
                &study.generators[g],
                &design.layout,
                study.actions,
                seed,
            )?;
            let lls = generator_likelihoods(study, &design.layout, &data)?;
            progress("search", done.fetch_add(1, Ordering::Relaxed) + 1, total);
            Ok(subject_score(g, &lls))
        })
        .collect::<Result<_, DesignError>>()?;
    Ok(owned
        .iter()
        .zip(scores.chunks(k * per))
        .map(|(&d, chunk)| SearchRow {
            design: study.designs[d].name.clone(),
            score: discrimination(chunk, k),
        })
        .collect())
}

/// The designs' indices, best first: by mutual information, then expected posterior, then
/// file order. `rows` are the search's rows of every design, in file order.
pub fn ranking(rows: &[SearchRow]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| {
        let (x, y) = (&rows[a].score, &rows[b].score);
        y.information
            .value
            .total_cmp(&x.information.value)
            .then(y.posterior.value.total_cmp(&x.posterior.value))
            .then(a.cmp(&b))
    });
    order
}

/// A design validated at one number of actions per subject.
#[derive(Clone, Debug, PartialEq)]
pub struct Validated {
    /// The design's index.
    pub design: usize,
    /// Actions per subject.
    pub actions: usize,
    /// `counts[g][c]`: subjects of generator `g` whose AIC rank 1 is candidate `c`.
    pub counts: Vec<Vec<usize>>,
    /// Subjects assigned to their own generator (candidate of the same name).
    pub correct: usize,
    /// Subjects in all.
    pub subjects: usize,
    /// `correct / subjects` with its Wilson interval.
    pub recovery: Estimate,
    /// The known-parameter discrimination on the same subjects.
    pub score: Discrimination,
}

/// The validation stage's result.
pub struct Validation {
    /// The designs validated at the file's `actions`, in ranking order (the top designs, then
    /// the layout files' designs not among them).
    pub designs: Vec<usize>,
    /// Every validated (design, actions), in the order of `designs` then actions.
    pub points: Vec<Validated>,
    /// The designs with a recovery-vs-actions curve: the search's best, then the layout files'.
    pub curves: Vec<usize>,
}

impl Validation {
    /// The point of `design` at `actions`, if it was validated there.
    pub fn at(&self, design: usize, actions: usize) -> Option<&Validated> {
        self.points
            .iter()
            .find(|p| p.design == design && p.actions == actions)
    }
}

/// The validation: fresh subjects, every candidate fitted to each, AIC rank 1 assigned.
pub fn validate(
    study: &Study,
    order: &[usize],
    progress: Progress,
) -> Result<Validation, DesignError> {
    let from_file = |d: &usize| matches!(study.designs[*d].origin, super::Origin::File(_));
    let mut designs: Vec<usize> = order.iter().take(study.validate_top).copied().collect();
    for d in order.iter().filter(|d| from_file(d)) {
        if !designs.contains(d) {
            designs.push(*d);
        }
    }
    let mut curves: Vec<usize> = order.first().copied().into_iter().collect();
    for d in (0..study.designs.len()).filter(from_file) {
        if !curves.contains(&d) {
            curves.push(d);
        }
    }
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for &d in &designs {
        let actions: Vec<usize> = if curves.contains(&d) {
            study.curve.clone()
        } else {
            vec![study.actions]
        };
        pairs.extend(actions.into_iter().map(|a| (d, a)));
    }
    for &d in &curves {
        for &a in &study.curve {
            if !pairs.contains(&(d, a)) {
                pairs.push((d, a));
            }
        }
    }
    let k = study.generators.len();
    let per = study.subjects;
    let tasks: Vec<(usize, usize, usize)> = (0..pairs.len())
        .flat_map(|p| (0..k).flat_map(move |g| (0..per).map(move |s| (p, g, s))))
        .collect();
    let same = study.generators.len() == study.candidates.len()
        && study
            .generators
            .iter()
            .zip(&study.candidates)
            .all(|(g, c)| g.name == c.name);
    let total = tasks.len();
    let done = AtomicUsize::new(0);
    let outcomes: Vec<(usize, SubjectScore)> = tasks
        .into_par_iter()
        .map(|(p, g, s)| {
            let (d, actions) = pairs[p];
            let design = &study.designs[d];
            let seed = seed_of(study.seed, VALIDATION, &design.name, g, s);
            let data = subject(study, &study.generators[g], &design.layout, actions, seed)?;
            let fitted = fit_all(&study.candidates, &design.layout, &data, false)?;
            let winner = fitted
                .rows
                .iter()
                .position(|r| r.rank == 1)
                .expect("a block has a rank 1");
            let lls: Vec<f64> = if same {
                fitted
                    .choices
                    .iter()
                    .map(|c| marginal(study, &c[0]))
                    .collect()
            } else {
                generator_likelihoods(study, &design.layout, &data)?
            };
            progress(
                "validation",
                done.fetch_add(1, Ordering::Relaxed) + 1,
                total,
            );
            Ok((winner, subject_score(g, &lls)))
        })
        .collect::<Result<_, DesignError>>()?;
    let points = pairs
        .iter()
        .zip(outcomes.chunks(k * per))
        .map(|(&(design, actions), chunk)| {
            let mut counts = vec![vec![0; study.candidates.len()]; k];
            let mut correct = 0;
            for (winner, score) in chunk {
                counts[score.generator][*winner] += 1;
                if study.candidates[*winner].name == study.generators[score.generator].name {
                    correct += 1;
                }
            }
            let scores: Vec<SubjectScore> = chunk.iter().map(|(_, s)| *s).collect();
            Validated {
                design,
                actions,
                counts,
                correct,
                subjects: chunk.len(),
                recovery: wilson(correct, chunk.len()),
                score: discrimination(&scores, k),
            }
        })
        .collect();
    Ok(Validation {
        designs,
        points,
        curves,
    })
}
