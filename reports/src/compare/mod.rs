//! Comparisons a paper can defend: every number with its interval, paired tests on common
//! random numbers, and aggregates across lockboxes as rliable computes them.
//!
//! Parts, bottom first: `bootstrap` (a seeded generator and percentile intervals),
//! `interval` (Wilson, the median's bootstrap), `significance` (McNemar, sign, Wilcoxon,
//! Holm), `paired` (two policies' trials paired by lockbox, prior and index), `marks` (the
//! table's best and tied cells), `across` (IQM, probability of improvement, performance
//! profiles), `page` (the report's section of them and its CSV), `two` (two policies compared
//! as rows: `lockbox compare`).

pub mod across;
pub mod bootstrap;
pub mod interval;
pub mod marks;
pub mod page;
pub mod paired;
pub mod significance;
pub mod two;
