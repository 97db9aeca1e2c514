//! A sweep's `manifest.json`, made from the sweep. The manifest itself — its keys, the
//! canonical order of its trials, shards — is `lockbox_results::manifest`, shared with every
//! reader of results folders; this module only fills it.

use lockbox_results::manifest::{no_params, ManifestParams};
pub use lockbox_results::manifest::{Manifest, ManifestLockbox, Shard, SweepManifest};

use super::sweep::Sweep;
use crate::script::Params;

/// The parameters of one entry as a manifest lists them.
pub(crate) fn manifest_params(params: &Params) -> ManifestParams {
    params
        .iter()
        .map(|(k, v)| {
            let value = serde_json::to_value(v).expect("a parameter value always serialises");
            (k.clone(), value)
        })
        .collect()
}

/// The parameters of each entry, in order (empty when none has any).
fn params_of<'a>(entries: impl Iterator<Item = &'a Params>) -> Vec<ManifestParams> {
    let params: Vec<ManifestParams> = entries.map(manifest_params).collect();
    if no_params(&params) {
        Vec::new()
    } else {
        params
    }
}

/// The manifest of `sweep` (for shard `shard`, if any).
pub fn sweep_manifest(sweep: &Sweep, shard: Option<Shard>) -> SweepManifest {
    SweepManifest {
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
                path: Some(l.path.clone()),
                joints: Some(l.layout.n_joints()),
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
