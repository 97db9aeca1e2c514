//! A CSV file read by column name: the fit's files are a contract of names, not positions, so a
//! column may move or a new one appear without breaking the page. Every problem names the file
//! and the line (the header is line 1).

use std::path::{Path, PathBuf};

use csv::StringRecord;

use crate::error::ReportError;

/// A CSV file's header and rows, each row with its line.
pub(crate) struct Table {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<(u64, StringRecord)>,
}

impl Table {
    /// Reads `path`; `#` starts a comment line.
    pub(crate) fn read(path: &Path) -> Result<Table, ReportError> {
        let text = std::fs::read_to_string(path).map_err(|cause| ReportError::Read {
            path: path.to_owned(),
            cause,
        })?;
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let row_error = |line: u64, problem: String| ReportError::Row {
            path: path.to_owned(),
            line,
            problem,
        };
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| row_error(1, format!("unreadable header: {e}")))?
            .iter()
            .map(|h| h.trim().to_owned())
            .collect();
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                row_error(line, format!("{e}"))
            })?;
            let line = record.position().map_or(0, |p| p.line());
            rows.push((line, record));
        }
        Ok(Table {
            path: path.to_owned(),
            header,
            rows,
        })
    }

    /// The file, for messages.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// The position of a required column; its absence is an error listing the header.
    pub(crate) fn column(&self, name: &str) -> Result<usize, ReportError> {
        self.optional(name)
            .ok_or_else(|| ReportError::MissingColumn {
                path: self.path.clone(),
                column: name.to_owned(),
                found: self.header.join(", "),
            })
    }

    /// The position of an optional column.
    pub(crate) fn optional(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The rows, in file order.
    pub(crate) fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.rows.iter().map(move |(line, record)| Row {
            table: self,
            line: *line,
            record,
        })
    }
}

/// One row of a [`Table`].
pub(crate) struct Row<'a> {
    table: &'a Table,
    /// The row's line in the file.
    pub(crate) line: u64,
    record: &'a StringRecord,
}

impl Row<'_> {
    /// An error at this row's `column`.
    pub(crate) fn error(&self, column: usize, problem: String) -> ReportError {
        ReportError::Field {
            path: self.table.path.clone(),
            line: self.line,
            column: self.table.header[column].clone(),
            problem,
        }
    }

    /// The field, trimmed.
    pub(crate) fn text(&self, column: usize) -> &str {
        self.record.get(column).unwrap_or("").trim()
    }

    /// The field, or `None` when it is empty (or the column is absent).
    pub(crate) fn optional_text(&self, column: Option<usize>) -> Option<String> {
        column
            .map(|c| self.text(c))
            .filter(|t| !t.is_empty())
            .map(str::to_owned)
    }

    /// A number, required.
    pub(crate) fn number(&self, column: usize) -> Result<f64, ReportError> {
        let text = self.text(column);
        if text.is_empty() {
            return Err(self.error(column, "empty; expected a number".into()));
        }
        text.parse::<f64>()
            .ok()
            .filter(|v| !v.is_nan())
            .ok_or_else(|| self.error(column, format!("{text:?} is not a number")))
    }

    /// A number, or `None` when the field is empty (or the column is absent).
    pub(crate) fn optional_number(
        &self,
        column: Option<usize>,
    ) -> Result<Option<f64>, ReportError> {
        match column {
            Some(c) if !self.text(c).is_empty() => self.number(c).map(Some),
            _ => Ok(None),
        }
    }

    /// A whole number, required.
    pub(crate) fn count(&self, column: usize) -> Result<usize, ReportError> {
        let text = self.text(column);
        text.parse::<usize>().map_err(|_| {
            self.error(
                column,
                format!("{text:?} is not a whole number (0, 1, 2, …)"),
            )
        })
    }

    /// A whole number, or `None` when the field is empty (or the column is absent).
    pub(crate) fn optional_count(
        &self,
        column: Option<usize>,
    ) -> Result<Option<usize>, ReportError> {
        match column {
            Some(c) if !self.text(c).is_empty() => self.count(c).map(Some),
            _ => Ok(None),
        }
    }

    /// A probability or fraction in [0, 1], required.
    pub(crate) fn fraction(&self, column: usize) -> Result<f64, ReportError> {
        let v = self.number(column)?;
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(self.error(column, format!("{v} is not between 0 and 1")))
        }
    }

    /// A yes/no field: empty, `false`, `0` or `no` = no; `true`, `1`, `yes` or any other
    /// text (the fit writes the reason) = yes, with the text.
    pub(crate) fn flag(&self, column: Option<usize>) -> Option<String> {
        let text = self.optional_text(column)?;
        match text.to_ascii_lowercase().as_str() {
            "false" | "0" | "no" => None,
            _ => Some(text),
        }
    }
}
