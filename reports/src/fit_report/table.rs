//! A CSV file read by column name into the rows `lockbox-results` defines: the fit's files are
//! a contract of names, not positions, so a column may move or a new one appear without
//! breaking the page. Every problem names the file and the line (the header is line 1), and a
//! bad value its column.

use std::path::{Path, PathBuf};

use csv::StringRecord;
use lockbox_results::Row as ResultsRow;

use crate::error::ReportError;

/// A CSV file's header and rows, each row with its line.
pub(crate) struct Table {
    path: PathBuf,
    header: StringRecord,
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
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let row_error = |line: u64, problem: String| ReportError::Row {
            path: path.to_owned(),
            line,
            problem,
        };
        let header = reader
            .headers()
            .map_err(|e| row_error(1, format!("unreadable header: {e}")))?
            .clone();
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
                found: self.header.iter().collect::<Vec<_>>().join(", "),
            })
    }

    /// The position of an optional column.
    pub(crate) fn optional(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The rows, in file order, each read into a `T` after the header was checked for the
    /// columns every file of `T` has (the ones added later may be missing).
    #[allow(clippy::type_complexity)]
    pub(crate) fn rows_of<T: ResultsRow>(
        &self,
    ) -> Result<impl Iterator<Item = Result<(Row<'_>, T), ReportError>>, ReportError> {
        for name in T::required_columns() {
            self.column(name)?;
        }
        Ok(self.rows().map(|row| {
            let value = row.parse::<T>()?;
            Ok((row, value))
        }))
    }

    fn rows(&self) -> impl Iterator<Item = Row<'_>> {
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
            column: self.table.header.get(column).unwrap_or("").to_owned(),
            problem,
        }
    }

    /// The row read into a `T`; a value that does not read names its column.
    fn parse<T: ResultsRow>(&self) -> Result<T, ReportError> {
        self.record
            .deserialize(Some(&self.table.header))
            .map_err(|e| match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => match err.field() {
                    Some(column) => self.error(column as usize, err.kind().to_string()),
                    None => ReportError::Row {
                        path: self.table.path.clone(),
                        line: self.line,
                        problem: err.kind().to_string(),
                    },
                },
                _ => ReportError::Row {
                    path: self.table.path.clone(),
                    line: self.line,
                    problem: e.to_string(),
                },
            })
    }

    /// Refuses `value` of `column` unless it is a probability or fraction, in [0, 1].
    pub(crate) fn check_fraction(&self, column: usize, value: f64) -> Result<(), ReportError> {
        if (0.0..=1.0).contains(&value) {
            Ok(())
        } else {
            Err(self.error(column, format!("{value} is not between 0 and 1")))
        }
    }
}
