//! `lockbox merge`: shards of one sweep into one results folder, byte-identical to an unsharded
//! run of the same sweep.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::manifest::Manifest;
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

/// Merges the results folders `inputs` into `out` (created if needed).
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeSummary, MergeError> {
    let mut manifest: Option<(Manifest, String)> = None;
    let mut merged: [Grouped; 3] = Default::default();
    let mut origin: std::collections::BTreeMap<usize, String> = Default::default();
    let files = [
        ResultsFile::Trials,
        ResultsFile::Steps,
        ResultsFile::Decisions,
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
    std::fs::create_dir_all(out).map_err(|cause| StoreError::Io {
        path: out.display().to_string(),
        cause,
    })?;
    store::write_atomic(&out.join("manifest.json"), &manifest.to_json())?;
    for (i, file) in files.into_iter().enumerate() {
        if file == ResultsFile::Decisions && merged[i].is_empty() {
            continue;
        }
        write_grouped(out, file, &merged[i])?;
    }
    let trials = merged[0].len();
    Ok(MergeSummary {
        trials,
        missing: manifest.total_trials() - trials,
    })
}
