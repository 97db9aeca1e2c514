//! Reading a results file into its row structs (`lockbox-results`), each failure naming the
//! file, the line and the column.

use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use csv::{DeserializeErrorKind, StringRecord};
use lockbox_results::Row;

use crate::error::ReportError;

/// A results file opened for reading rows of type `T`, its header checked.
pub(crate) struct Table<T> {
    path: PathBuf,
    reader: csv::Reader<std::fs::File>,
    header: StringRecord,
    row: PhantomData<T>,
}

impl<T: Row> Table<T> {
    /// Opens `path` and checks that its header has every column of `T`.
    pub(crate) fn open(path: &Path) -> Result<Table<T>, ReportError> {
        let file = std::fs::File::open(path).map_err(|cause| ReportError::Read {
            path: path.to_owned(),
            cause,
        })?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .from_reader(file);
        let header = reader.headers().map_err(|e| csv_error(path, e))?.clone();
        // The `model` column is there only when the sweep had a model axis, and the columns
        // added later only in folders written since.
        if let Some(column) = T::required_columns()
            .iter()
            .find(|c| !header.iter().any(|name| name == **c))
        {
            return Err(ReportError::MissingColumn {
                path: path.to_owned(),
                column: (*column).to_owned(),
                found: header.iter().collect::<Vec<_>>().join(", "),
            });
        }
        Ok(Table {
            path: path.to_owned(),
            reader,
            header,
            row: PhantomData,
        })
    }

    /// Calls `each` on every row, in file order, stopping at the first error.
    pub(crate) fn for_each_row(
        mut self,
        mut each: impl FnMut(&Place<'_>, T) -> Result<(), ReportError>,
    ) -> Result<(), ReportError> {
        let mut record = StringRecord::new();
        loop {
            match self.reader.read_record(&mut record) {
                Ok(false) => return Ok(()),
                Ok(true) => {
                    let place = Place {
                        path: &self.path,
                        line: record.position().map_or(0, csv::Position::line),
                    };
                    let row = record
                        .deserialize::<T>(Some(&self.header))
                        .map_err(|e| self.field_error(&place, &record, e))?;
                    each(&place, row)?;
                }
                Err(e) => return Err(csv_error(&self.path, e)),
            }
        }
    }

    /// A field that does not parse, in words, with its column.
    fn field_error(&self, place: &Place<'_>, record: &StringRecord, e: csv::Error) -> ReportError {
        let csv::ErrorKind::Deserialize { err, .. } = e.kind() else {
            return csv_error(&self.path, e);
        };
        let Some(index) = err
            .field()
            .map(|f| f as usize)
            .or_else(|| failing_column::<T>(&self.header, record))
        else {
            return place.error(err.kind().to_string());
        };
        let column = self.header.get(index).unwrap_or("?");
        let raw = record.get(index).unwrap_or("");
        let expected = |what: &str| {
            if raw.is_empty() {
                format!("empty, expected {what}")
            } else {
                format!("`{raw}` is not {what}")
            }
        };
        let problem = match err.kind() {
            DeserializeErrorKind::ParseFloat(_) => expected("a number"),
            DeserializeErrorKind::ParseInt(_) => expected("a non-negative integer"),
            DeserializeErrorKind::ParseBool(_) if raw.is_empty() => {
                "empty, expected true or false".to_owned()
            }
            DeserializeErrorKind::ParseBool(_) => format!("`{raw}`, expected true or false"),
            DeserializeErrorKind::Message(message) => message.clone(),
            other => other.to_string(),
        };
        place.field_error(column, problem)
    }
}

/// The column whose value `T` refuses, for an error that the csv reader did not place (one
/// raised by a field's own deserializer, such as an unknown role).
///
/// Reading only the first `k + 1` columns gives that error once they include the bad one, and
/// before that at most "missing field" for the columns left out; so the bad column is the
/// first `k` at which a shortened row fails otherwise.
fn failing_column<T: Row>(header: &StringRecord, record: &StringRecord) -> Option<usize> {
    (0..record.len().min(header.len())).find(|&k| {
        let header: StringRecord = header.iter().take(k + 1).collect();
        let record: StringRecord = record.iter().take(k + 1).collect();
        match record.deserialize::<T>(Some(&header)) {
            Ok(_) => false,
            Err(e) => !matches!(
                e.kind(),
                csv::ErrorKind::Deserialize { err, .. }
                    if matches!(err.kind(), DeserializeErrorKind::Message(m) if m.starts_with("missing field"))
            ),
        }
    })
}

/// Turns a csv crate error into one that names the file and line in words.
fn csv_error(path: &Path, e: csv::Error) -> ReportError {
    let line = e.position().map_or(0, csv::Position::line);
    match e.into_kind() {
        csv::ErrorKind::Io(cause) => ReportError::Read {
            path: path.to_owned(),
            cause,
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

/// Where a row is: its file and line, to name in errors about its values.
pub(crate) struct Place<'a> {
    path: &'a Path,
    line: u64,
}

impl Place<'_> {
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

    /// A name, which must not be empty.
    pub(crate) fn name(&self, column: &str, value: String) -> Result<String, ReportError> {
        if value.is_empty() {
            return Err(self.field_error(column, "empty, expected a name"));
        }
        Ok(value)
    }

    /// A count or index small enough for the report's `u32`s.
    pub(crate) fn small(&self, column: &str, value: usize) -> Result<u32, ReportError> {
        u32::try_from(value).map_err(|_| {
            self.field_error(
                column,
                format!("{value} is too large (at most {})", u32::MAX),
            )
        })
    }

    /// A metric value: never `NaN`, and infinite only when `allow_infinite` (and only `+inf`).
    pub(crate) fn metric(
        &self,
        column: &str,
        value: f64,
        allow_infinite: bool,
    ) -> Result<f64, ReportError> {
        if value.is_nan() {
            return Err(self.field_error(column, "NaN is not a valid metric value"));
        }
        if value.is_infinite() && !(allow_infinite && value > 0.0) {
            return Err(self.field_error(
                column,
                format!("`{value}`: only kl_truth may be infinite (and only +inf)"),
            ));
        }
        Ok(value)
    }
}
