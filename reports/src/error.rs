//! What can go wrong while making a report, each case naming the file and the place.

use std::path::PathBuf;

/// An error that stops a report; every variant names the file and, for CSV, the line.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The results folder has none of the three results files.
    #[error(
        "{}: no results here (expected steps.csv, trials.csv and manifest.json, \
         as a sweep writes to out/<sweep>/)",
        dir.display()
    )]
    EmptyResults {
        /// The folder that was given.
        dir: PathBuf,
    },

    /// The path given as a results folder is not a folder.
    #[error("{}: no such folder; give the results folder of a sweep (e.g. out/quick, which `lockbox sweep scripts/quick.toml` writes)", dir.display())]
    NotAFolder {
        /// The path that was given.
        dir: PathBuf,
    },

    /// One of the three results files is missing.
    #[error("{}: missing (a results folder holds steps.csv, trials.csv and manifest.json)", path.display())]
    MissingFile {
        /// The file that should be there.
        path: PathBuf,
    },

    /// A file could not be read.
    // The I/O error is part of the message, not a `source`: error chains would print it twice.
    #[error("{}: cannot read: {cause}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        cause: std::io::Error,
    },

    /// A CSV header lacks a column that the results format requires.
    #[error("{}:1: missing column `{column}` (the header has: {found})", path.display())]
    MissingColumn {
        /// The CSV file.
        path: PathBuf,
        /// The required column.
        column: String,
        /// The header's columns, comma-separated.
        found: String,
    },

    /// A CSV field that does not parse or is out of range.
    #[error("{}:{line}: column `{column}`: {problem}", path.display())]
    Field {
        /// The CSV file.
        path: PathBuf,
        /// The line of the row (the header is line 1).
        line: u64,
        /// The column's name.
        column: String,
        /// What is wrong and what was expected.
        problem: String,
    },

    /// A CSV row that is wrong as a whole (field count, encoding, a duplicate, a gap).
    #[error("{}:{line}: {problem}", path.display())]
    Row {
        /// The CSV file.
        path: PathBuf,
        /// The line of the row (the header is line 1).
        line: u64,
        /// What is wrong.
        problem: String,
    },

    /// `manifest.json` is not valid JSON or lacks a key the report relies on.
    #[error("{}: {problem}", path.display())]
    Manifest {
        /// The manifest file.
        path: PathBuf,
        /// What is wrong, with line:column for a syntax error.
        problem: String,
    },

    /// The files are readable but hold nothing to report.
    #[error("{}: {problem}", path.display())]
    NoData {
        /// The file that should have held the data.
        path: PathBuf,
        /// What is missing.
        problem: String,
    },

    /// The output folder cannot be used without destroying something.
    #[error("{}: {problem}", path.display())]
    Output {
        /// The output folder.
        path: PathBuf,
        /// Why it is refused and what to do.
        problem: String,
    },

    /// Writing the report failed.
    #[error("{}: cannot write: {cause}", path.display())]
    Write {
        /// The file or folder being written.
        path: PathBuf,
        /// Why.
        cause: std::io::Error,
    },

    /// plotters failed to draw a figure.
    #[error("figure {figure}: drawing failed: {message}")]
    Plot {
        /// The figure's file name in the report.
        figure: String,
        /// plotters' message.
        message: String,
    },

    /// Results folders that cannot share one report, or a selection that names nothing.
    #[error("{problem}")]
    Combine {
        /// Which folders, what differs and what to do.
        problem: String,
    },

    /// A `--strategies` or `--label` choice that does not fit the results.
    #[error("{problem}")]
    Selection {
        /// What was asked, what exists.
        problem: String,
    },

    /// A PNG copy of a figure could not be made.
    #[error("figure {figure}: PNG export: {problem}")]
    Png {
        /// The figure's file name in the report.
        figure: String,
        /// What went wrong and what to do.
        problem: String,
    },
}
