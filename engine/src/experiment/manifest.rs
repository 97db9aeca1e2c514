//! `manifest.json`: what a results folder holds — the sweep, its hash, the engine version, the
//! seeds — and the canonical order of its trials.

use serde::{Deserialize, Serialize};

use super::sweep::Sweep;
use crate::script::Params;

/// One lockbox as the manifest lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ManifestLockbox {
    /// Layout name.
    pub name: String,
    /// Layout family.
    pub family: String,
    /// The file it was loaded from.
    pub path: String,
    /// Number of joints.
    pub joints: usize,
}

/// Which part of a sweep a folder holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (0-based `I`, as Slurm's `--array=0-(N-1)` numbers tasks).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (i, n) = text.split_once('/').ok_or_else(|| {
            format!("shard {text:?}: write I/N, e.g. 0/4 for the first of four shards")
        })?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("shard {text:?}: {i:?} is not a whole number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("shard {text:?}: {n:?} is not a whole number"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "shard {text:?}: need 0 ≤ I < N (shards are numbered from 0)"
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether the trial at `ordinal` belongs to this shard (round robin, so that every shard
    /// gets a similar mix of cheap and expensive strategies).
    pub fn owns(&self, ordinal: usize) -> bool {
        ordinal % self.count == self.index
    }
}

/// The contents of `manifest.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The sweep's name.
    pub name: String,
    /// The sweep's description.
    pub description: String,
    /// The `lockbox` crate version that wrote the results.
    pub engine_version: String,
    /// SHA-256 of the sweep file and every layout and script it uses.
    pub sweep_hash: String,
    /// The sweep seed.
    pub seed: u64,
    /// Trials per lockbox × prior × strategy.
    pub trials: usize,
    /// Actions per trial.
    pub steps: usize,
    /// α of the cells' Beta prior.
    pub alpha: f64,
    /// β of the cells' Beta prior (= α).
    pub beta: f64,
    /// The lockboxes, in canonical order.
    pub lockboxes: Vec<ManifestLockbox>,
    /// Prior names as results show them, in canonical order.
    pub priors: Vec<String>,
    /// Belief-model labels as results show them (their `model` column), in canonical order;
    /// empty, and left out, when the sweep has no model axis.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub models: Vec<String>,
    /// Every switch of each model of [`Manifest::models`], as `key=value`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub model_switches: Vec<Vec<String>>,
    /// Strategy names as results show them, in canonical order.
    pub strategies: Vec<String>,
    /// Prior specs as resolved (names or script paths).
    pub prior_specs: Vec<String>,
    /// Strategy specs as resolved.
    pub strategy_specs: Vec<String>,
    /// The parameters each prior is given (left out when none is).
    #[serde(default, skip_serializing_if = "no_params")]
    pub prior_params: Vec<Params>,
    /// The parameters each strategy is given (left out when none is).
    #[serde(default, skip_serializing_if = "no_params")]
    pub strategy_params: Vec<Params>,
    /// How each trial's seeds derive from the sweep seed.
    pub seed_derivation: String,
    /// The shard this folder holds, or `None` for a whole sweep.
    pub shard: Option<Shard>,
}

/// Whether no entry has parameters (the manifest then leaves the key out, as before parameters
/// existed).
fn no_params(params: &[Params]) -> bool {
    params.iter().all(Params::is_empty)
}

/// The parameters of each entry, in order (empty when none has any).
fn params_of<'a>(entries: impl Iterator<Item = &'a Params>) -> Vec<Params> {
    let params: Vec<Params> = entries.cloned().collect();
    if no_params(&params) {
        Vec::new()
    } else {
        params
    }
}

impl Manifest {
    /// The manifest of `sweep` (for shard `shard`, if any).
    pub fn of(sweep: &Sweep, shard: Option<Shard>) -> Manifest {
        Manifest {
            name: sweep.name.clone(),
            description: sweep.description.clone(),
            engine_version: env!("CARGO_PKG_VERSION").to_string(),
            sweep_hash: sweep.hash.clone(),
            seed: sweep.seed,
            trials: sweep.trials,
            steps: sweep.steps,
            alpha: sweep.alpha,
            beta: sweep.alpha,
            lockboxes: sweep
                .lockboxes
                .iter()
                .map(|l| ManifestLockbox {
                    name: l.layout.name().to_string(),
                    family: l.layout.family().to_string(),
                    path: l.path.clone(),
                    joints: l.layout.n_joints(),
                })
                .collect(),
            priors: sweep.priors.iter().map(|p| p.label()).collect(),
            models: sweep.model_labels(),
            model_switches: if sweep.model_axis {
                sweep
                    .models
                    .iter()
                    .map(|m| {
                        m.model
                            .switches()
                            .into_iter()
                            .map(|(k, v)| format!("{k}={v}"))
                            .collect()
                    })
                    .collect()
            } else {
                Vec::new()
            },
            strategies: sweep.strategies.iter().map(|s| s.label()).collect(),
            prior_specs: sweep.priors.iter().map(|p| p.prior.spec.clone()).collect(),
            strategy_specs: sweep.strategies.iter().map(|s| s.spec.clone()).collect(),
            prior_params: params_of(sweep.priors.iter().map(|p| &p.prior.params)),
            strategy_params: params_of(sweep.strategies.iter().map(|s| &s.params)),
            seed_derivation: Sweep::SEED_DERIVATION.to_string(),
            shard,
        }
    }

    /// The canonical position of a trial given by its labels, or `None` if it is not part of
    /// this sweep. Matches [`Sweep::plan`]'s order.
    ///
    /// `model` is the row's `model` column: `None` exactly when the sweep has no model axis.
    pub fn ordinal(
        &self,
        lockbox: &str,
        prior: &str,
        model: Option<&str>,
        strategy: &str,
        trial: usize,
    ) -> Option<usize> {
        let l = self.lockboxes.iter().position(|x| x.name == lockbox)?;
        let p = self.priors.iter().position(|x| x == prior)?;
        let m = match model {
            None if self.models.is_empty() => 0,
            Some(model) => self.models.iter().position(|x| x == model)?,
            None => return None,
        };
        let s = self.strategies.iter().position(|x| x == strategy)?;
        (trial < self.trials).then(|| {
            (((l * self.priors.len() + p) * self.n_models() + m) * self.strategies.len() + s)
                * self.trials
                + trial
        })
    }

    /// Number of belief models: 1 without a model axis.
    pub(crate) fn n_models(&self) -> usize {
        self.models.len().max(1)
    }

    /// Number of trials in the whole sweep.
    pub fn total_trials(&self) -> usize {
        self.lockboxes.len()
            * self.priors.len()
            * self.n_models()
            * self.strategies.len()
            * self.trials
    }

    /// The manifest as pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("a manifest always serialises");
        text.push('\n');
        text
    }
}
