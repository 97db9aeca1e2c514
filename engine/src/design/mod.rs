//! Experimental design: which box, starting configuration and number of actions would let the
//! choices of a subject tell the candidate models apart (`lockbox design FILE`, docs/fitting.md,
//! "Planning an experiment").
//!
//! A study ([`Study`], read from a design file) names generating models (a recovery file's
//! tables, with their true `β` and `ε`) and candidate designs: layout files and random boxes of
//! a family and size ([`boxes`]), each from one or more starting configurations. Every design
//! is scored by simulation in two stages ([`run`]): a cheap search with the generators'
//! parameters known ([`score`]: the expected posterior of the true generator and the mutual
//! information between generator and data), then a validation of the best designs and the
//! layout files' on fresh subjects, each fitted against every candidate as `lockbox fit
//! --recover` does (the confusion matrix and the recovery, also against actions per subject).
//! [`output`] writes the results folder.
//!
//! Everything the fit computes goes through the fit's own functions (simulation, replay,
//! likelihood, fitting), so a design study measures exactly what a fit of real data would do.

pub mod boxes;
pub mod file;
pub mod output;
pub mod run;
pub mod score;

use std::fmt;

pub use file::{Design, Origin, Study};
pub use run::{ranking, search, validate, SearchRow, Validated, Validation};

use crate::fit::FitError;

/// Why a design study could not be read or run; the message names the file and the key.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignError(pub String);

impl DesignError {
    /// An error saying `message`.
    pub fn new(message: impl Into<String>) -> DesignError {
        DesignError(message.into())
    }
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DesignError {}

impl From<FitError> for DesignError {
    fn from(e: FitError) -> DesignError {
        DesignError(e.0)
    }
}

/// A splitmix64 step: a well-mixed 64-bit value from `x`.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The seed of subject `index` of `generator` on the design called `name` in `stage`: mixed
/// (splitmix64) from `seed`, the stage, the name's FNV-1a hash, the generator and the index.
/// Named, not numbered, so that a design's subjects do not change when designs are added to
/// the file or run in another shard.
pub(crate) fn seed_of(seed: u64, stage: u64, name: &str, generator: usize, index: usize) -> u64 {
    let fnv = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    });
    [stage, fnv, generator as u64, index as u64]
        .iter()
        .fold(mix(seed), |h, &c| mix(h ^ c))
}

/// How subjects' seeds are derived, as the manifest says it.
pub const SEED_DERIVATION: &str = "splitmix64 over (seed, stage: 1 search / 2 validation, \
     FNV-1a of the design's name, generator, subject index); the subject's β and ε drawn \
     uniformly from the file's values by its own seed";

#[cfg(test)]
mod tests;
