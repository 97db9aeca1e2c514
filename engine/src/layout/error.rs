//! Errors of loading a layout: the file, the line, what is wrong and how to fix it.

use crate::toml_position::Positioned;

/// Why a layout could not be loaded.
///
/// Displays as `file:line: message`, e.g.
/// `lockboxes/mine.toml:14: lock rule `locker` names joint "slide9", which the layout does not
/// define; use one of: door1, slide2`.
#[derive(Debug, thiserror::Error)]
pub enum LayoutError {
    /// The file could not be read.
    #[error("{path}: cannot read the layout file: {cause}")]
    Read {
        /// The path as given.
        path: String,
        /// The operating system's reason (shown in the message, so not a `source`).
        cause: std::io::Error,
    },
    /// The text is not a valid layout.
    #[error("{file}:{line}: {message}")]
    Invalid {
        /// The file name shown in the message.
        file: String,
        /// 1-based line of the offending key or value.
        line: usize,
        /// What is wrong and how to fix it, on one line.
        message: String,
    },
}

impl LayoutError {
    /// The 1-based line of the problem, when the text was read.
    pub fn line(&self) -> Option<usize> {
        match self {
            LayoutError::Read { .. } => None,
            LayoutError::Invalid { line, .. } => Some(*line),
        }
    }

    /// The message without the `file:line:` prefix.
    pub fn message(&self) -> String {
        match self {
            LayoutError::Read { cause, .. } => format!("cannot read the layout file: {cause}"),
            LayoutError::Invalid { message, .. } => message.clone(),
        }
    }
}

impl From<Positioned> for LayoutError {
    fn from(p: Positioned) -> LayoutError {
        LayoutError::Invalid {
            file: p.file,
            line: p.line,
            message: p.message,
        }
    }
}

/// Positions in a layout file, giving [`LayoutError`]s.
pub(crate) type Locator<'a> = crate::toml_position::Locator<'a, LayoutError>;

/// Where a layout's keys are documented, for "missing key" messages.
pub(crate) const LAYOUT_DOCS: &str = "lockboxes/README.md";
