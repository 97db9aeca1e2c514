//! Reading CSV rows by column name, each failure naming the file, the line and the column.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::error::ReportError;

/// A CSV file opened for reading, with its header resolved to column positions.
pub(crate) struct Table {
    path: PathBuf,
    reader: csv::Reader<std::fs::File>,
    columns: HashMap<String, usize>,
}

impl Table {
    /// Opens `path` and checks that its header has every column in `required`.
    pub(crate) fn open(path: &Path, required: &[&str]) -> Result<Table, ReportError> {
        let file = std::fs::File::open(path).map_err(|source| ReportError::Read {
            path: path.to_owned(),
            source,
        })?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(file);
        let header = reader.headers().map_err(|e| csv_error(path, e))?.clone();
        let columns: HashMap<String, usize> = header
            .iter()
            .enumerate()
            .map(|(i, name)| (name.trim().to_owned(), i))
            .collect();
        for column in required {
            if !columns.contains_key(*column) {
                return Err(ReportError::MissingColumn {
                    path: path.to_owned(),
                    column: (*column).to_owned(),
                    found: header.iter().collect::<Vec<_>>().join(", "),
                });
            }
        }
        Ok(Table {
            path: path.to_owned(),
            reader,
            columns,
        })
    }

    /// Calls `each` on every data row, in file order, stopping at the first error.
    pub(crate) fn for_each_row(
        mut self,
        mut each: impl FnMut(&Row<'_>) -> Result<(), ReportError>,
    ) -> Result<(), ReportError> {
        let mut record = csv::StringRecord::new();
        loop {
            match self.reader.read_record(&mut record) {
                Ok(false) => return Ok(()),
                Ok(true) => {
                    let line = record.position().map_or(0, csv::Position::line);
                    let row = Row {
                        path: &self.path,
                        line,
                        record: &record,
                        columns: &self.columns,
                    };
                    each(&row)?;
                }
                Err(e) => return Err(csv_error(&self.path, e)),
            }
        }
    }
}

/// Turns a csv crate error into one that names the file and line in words.
fn csv_error(path: &Path, e: csv::Error) -> ReportError {
    let line = e.position().map_or(0, csv::Position::line);
    match e.into_kind() {
        csv::ErrorKind::Io(source) => ReportError::Read {
            path: path.to_owned(),
            source,
        },
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => ReportError::Row {
            path: path.to_owned(),
            line,
            problem: format!("{len} fields, but the header has {expected_len}"),
        },
        csv::ErrorKind::Utf8 { err, .. } => ReportError::Row {
            path: path.to_owned(),
            line,
            problem: format!("not UTF-8 text ({err})"),
        },
        other => ReportError::Row {
            path: path.to_owned(),
            line,
            problem: format!("{other:?}"),
        },
    }
}

/// One data row of a [`Table`], read by column name.
pub(crate) struct Row<'a> {
    path: &'a Path,
    line: u64,
    record: &'a csv::StringRecord,
    columns: &'a HashMap<String, usize>,
}

impl Row<'_> {
    /// The row's line in the file (the header is line 1).
    pub(crate) fn line(&self) -> u64 {
        self.line
    }

    /// An error about this row as a whole.
    pub(crate) fn error(&self, problem: impl Into<String>) -> ReportError {
        ReportError::Row {
            path: self.path.to_owned(),
            line: self.line,
            problem: problem.into(),
        }
    }

    /// An error about one field of this row.
    pub(crate) fn field_error(&self, column: &str, problem: impl Into<String>) -> ReportError {
        ReportError::Field {
            path: self.path.to_owned(),
            line: self.line,
            column: column.to_owned(),
            problem: problem.into(),
        }
    }

    /// The raw text of a column (the header was checked, so the column exists).
    fn raw(&self, column: &str) -> &str {
        let i = self.columns[column];
        self.record.get(i).unwrap_or("").trim()
    }

    /// A string that must not be empty.
    pub(crate) fn name(&self, column: &str) -> Result<String, ReportError> {
        let raw = self.raw(column);
        if raw.is_empty() {
            return Err(self.field_error(column, "empty, expected a name"));
        }
        Ok(raw.to_owned())
    }

    /// A string that may be empty (`None`).
    pub(crate) fn optional_text(&self, column: &str) -> Option<String> {
        let raw = self.raw(column);
        (!raw.is_empty()).then(|| raw.to_owned())
    }

    /// A non-negative integer.
    pub(crate) fn integer<T: std::str::FromStr>(&self, column: &str) -> Result<T, ReportError> {
        self.optional_integer(column)?
            .ok_or_else(|| self.field_error(column, "empty, expected a non-negative integer"))
    }

    /// A non-negative integer, or empty (`None`).
    pub(crate) fn optional_integer<T: std::str::FromStr>(
        &self,
        column: &str,
    ) -> Result<Option<T>, ReportError> {
        let raw = self.raw(column);
        if raw.is_empty() {
            return Ok(None);
        }
        raw.parse()
            .map(Some)
            .map_err(|_| self.field_error(column, format!("`{raw}` is not a non-negative integer")))
    }

    /// `true` or `false`.
    pub(crate) fn boolean(&self, column: &str) -> Result<bool, ReportError> {
        match self.raw(column) {
            "true" => Ok(true),
            "false" => Ok(false),
            raw => Err(self.field_error(column, format!("`{raw}`, expected true or false"))),
        }
    }

    /// A float; `inf` is accepted only when `allow_infinite` (never `NaN` or `-inf`).
    pub(crate) fn float(&self, column: &str, allow_infinite: bool) -> Result<f64, ReportError> {
        let raw = self.raw(column);
        if raw.is_empty() {
            return Err(self.field_error(column, "empty, expected a number"));
        }
        let value: f64 = raw
            .parse()
            .map_err(|_| self.field_error(column, format!("`{raw}` is not a number")))?;
        if value.is_nan() {
            return Err(self.field_error(column, "NaN is not a valid metric value"));
        }
        if value.is_infinite() && !(allow_infinite && value > 0.0) {
            return Err(self.field_error(
                column,
                format!("`{raw}`: only kl_truth may be infinite (and only +inf)"),
            ));
        }
        Ok(value)
    }
}
