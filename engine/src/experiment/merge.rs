//! `lockbox merge`: shards of one sweep into one results folder, byte-identical to an unsharded
//! run of the same sweep.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::manifest::SweepManifest;
use super::store::{self, read_grouped, write_grouped, Grouped, ResultsFile, StoreError};

/// Why shards could not be merged.
#[derive(Debug, Error)]
pub enum MergeError {
    /// Reading or writing failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A folder has no manifest.
    #[error("{0}: no manifest.json; is this a sweep's results folder?")]
    NoManifest(String),
    /// Folders of different sweeps.
    #[error("{a} and {b} hold different sweeps (sweep hash or settings differ); merge only shards of one sweep")]
    Different {
        /// One folder.
        a: String,
        /// The other folder.
        b: String,
    },
    /// The output folder is one of the inputs.
    #[error("the merged folder {0} is one of the folders being merged; merging into it would overwrite an input: write the merged results to another folder (e.g. the sweep's own folder, one level up)")]
    OutIsInput(String),
    /// The output folder holds another sweep's results.
    #[error("the merged folder {0} already holds the results of a different sweep (its manifest.json differs); merge into an empty or new folder, or delete that one first")]
    OutHoldsOther(String),
    /// The same trial in two folders.
    #[error("trial #{ordinal} of the sweep appears in both {a} and {b}; each shard must hold distinct trials")]
    Duplicate {
        /// The trial's canonical position.
        ordinal: usize,
        /// One folder.
        a: String,
        /// The other folder.
        b: String,
    },
}

/// What a merge produced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MergeSummary {
    /// Trials in the merged folder.
    pub trials: usize,
    /// Trials of the sweep missing from every shard.
    pub missing: usize,
}

/// Merges the results folders `inputs` into `out` (created if needed). `out` may not be one of
/// the inputs, nor hold another sweep's results.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeSummary, MergeError> {
    let out_shown = out.display().to_string();
    let out_real = real_path(out);
    if inputs.iter().any(|dir| real_path(dir) == out_real) {
        return Err(MergeError::OutIsInput(out_shown));
    }
    let mut manifest: Option<(SweepManifest, String)> = None;
    let mut merged: [Grouped; 4] = Default::default();
    let mut origin: std::collections::BTreeMap<usize, String> = Default::default();
    let files = [
        ResultsFile::Trials,
        ResultsFile::Steps,
        ResultsFile::Decisions,
        ResultsFile::Beliefs,
    ];
    for dir in inputs {
        let shown = dir.display().to_string();
        let mut this =
            store::read_manifest(dir)?.ok_or_else(|| MergeError::NoManifest(shown.clone()))?;
        this.shard = None;
        match &manifest {
            Some((first, first_dir)) if *first != this => {
                return Err(MergeError::Different {
                    a: first_dir.clone(),
                    b: shown,
                })
            }
            Some(_) => {}
            None => manifest = Some((this.clone(), shown.clone())),
        }
        for (i, file) in files.into_iter().enumerate() {
            for (ordinal, lines) in read_grouped(dir, file, &this)? {
                if file == ResultsFile::Trials {
                    if let Some(previous) = origin.insert(ordinal, shown.clone()) {
                        return Err(MergeError::Duplicate {
                            ordinal,
                            a: previous,
                            b: shown,
                        });
                    }
                }
                merged[i].entry(ordinal).or_default().extend(lines);
            }
        }
    }
    let (manifest, _) =
        manifest.ok_or_else(|| MergeError::NoManifest("(no folders given)".into()))?;
    if let Some(existing) = store::read_manifest(out)? {
        if existing != manifest {
            return Err(MergeError::OutHoldsOther(out_shown));
        }
    }
    std::fs::create_dir_all(out).map_err(|cause| StoreError::Io {
        path: out.display().to_string(),
        cause,
    })?;
    store::write_atomic(&out.join("manifest.json"), &manifest.to_json())?;
    for (i, file) in files.into_iter().enumerate() {
        let trace = matches!(file, ResultsFile::Decisions | ResultsFile::Beliefs);
        if trace && merged[i].is_empty() {
            continue;
        }
        write_grouped(out, file, &merged[i], !manifest.models.is_empty())?;
    }
    let trials = merged[0].len();
    Ok(MergeSummary {
        trials,
        missing: manifest.total_trials() - trials,
    })
}

/// `path` made absolute with symbolic links resolved, as far as it exists (a folder that does
/// not exist yet keeps its remaining components), so that two spellings of one folder compare
/// equal.
fn real_path(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut existing = absolute.as_path();
    let mut rest = Vec::new();
    while existing.canonicalize().is_err() {
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_owned());
                existing = parent;
            }
            _ => return absolute,
        }
    }
    let mut real = existing
        .canonicalize()
        .unwrap_or_else(|_| existing.to_path_buf());
    real.extend(rest.iter().rev());
    real
}
