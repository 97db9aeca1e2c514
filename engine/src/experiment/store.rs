//! The results files of one folder as lines grouped by trial: reading what an earlier (possibly
//! interrupted) run left, and rewriting the files in the sweep's canonical order.
//!
//! Every record the engine writes is one physical line (error messages are folded to one line),
//! and a trial's `steps.csv` (and `decisions.csv`, `beliefs.csv`) lines are written before its
//! `trials.csv` line,
//! which commits it. So after a crash, a trial counts as done only if its `trials.csv` line is
//! complete (ends in a newline), carries no error, and all its `steps.csv` lines are there.

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::manifest::Manifest;
use super::results::{BELIEFS_HEADER, DECISIONS_HEADER, STEPS_HEADER, TRIALS_HEADER};
use lockbox_results::{BeliefRow, DecisionRow, Row, StepRow, TrialRow, MODEL_COLUMN};

/// Why a results folder could not be read or written.
#[derive(Debug, Error)]
pub enum StoreError {
    /// A file could not be read or written.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        cause: std::io::Error,
    },
    /// A file does not look like what the engine writes.
    #[error("{path}:{line}: {message}")]
    Malformed {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong and how to fix it.
        message: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |cause| StoreError::Io {
        path: path.display().to_string(),
        cause,
    }
}

/// The results files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ResultsFile {
    /// `steps.csv`.
    Steps,
    /// `trials.csv`.
    Trials,
    /// `decisions.csv`.
    Decisions,
    /// `beliefs.csv`.
    Beliefs,
}

impl ResultsFile {
    /// The file name.
    pub(crate) fn name(self) -> &'static str {
        match self {
            ResultsFile::Steps => "steps.csv",
            ResultsFile::Trials => "trials.csv",
            ResultsFile::Decisions => "decisions.csv",
            ResultsFile::Beliefs => "beliefs.csv",
        }
    }

    /// The column names, in order; the `model` column only with a model axis.
    fn columns(self, with_model: bool) -> Vec<&'static str> {
        let all = match self {
            ResultsFile::Steps => STEPS_HEADER,
            ResultsFile::Trials => TRIALS_HEADER,
            ResultsFile::Decisions => DECISIONS_HEADER,
            ResultsFile::Beliefs => BELIEFS_HEADER,
        };
        all.iter()
            .copied()
            .filter(|c| with_model || *c != MODEL_COLUMN)
            .collect()
    }

    /// The columns added after the file first appeared (`lockbox_results::Row::ADDED`).
    fn added_columns(self) -> &'static [&'static str] {
        match self {
            ResultsFile::Steps => StepRow::ADDED,
            ResultsFile::Trials => TrialRow::ADDED,
            ResultsFile::Decisions => DecisionRow::ADDED,
            ResultsFile::Beliefs => BeliefRow::ADDED,
        }
    }

    /// The header line (with its newline); with the `model` column if `with_model`.
    pub(crate) fn header_for(self, with_model: bool) -> String {
        format!("{}\n", self.columns(with_model).join(","))
    }

    /// `record` (a line of this file, under `header`) as this version writes it: read through
    /// its row, which accepts the older spellings of `lockbox_results::codec` (`0100` for
    /// `c0100`, `1`/`0` for `true`/`false`, `inf`), and written back. So a folder written
    /// before a spelling changed is merged and resumed in the current one, never a mix; a line
    /// this version wrote comes back byte for byte.
    fn respelled(
        self,
        record: &csv::StringRecord,
        header: &csv::StringRecord,
    ) -> Result<String, String> {
        fn again<T: Row>(
            record: &csv::StringRecord,
            header: &csv::StringRecord,
        ) -> Result<String, String> {
            let row: T = record
                .deserialize(Some(header))
                .map_err(|e| format!("not a {} row: {e}", T::FILE))?;
            let mut out = csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(Vec::new());
            out.serialize(row).map_err(|e| e.to_string())?;
            let bytes = out.into_inner().map_err(|e| e.to_string())?;
            Ok(String::from_utf8(bytes).expect("CSV of strings is UTF-8"))
        }
        match self {
            ResultsFile::Steps => again::<StepRow>(record, header),
            ResultsFile::Trials => again::<TrialRow>(record, header),
            ResultsFile::Decisions => again::<DecisionRow>(record, header),
            ResultsFile::Beliefs => again::<BeliefRow>(record, header),
        }
    }

    /// Positions of (lockbox, prior, model, strategy, trial) in a record, found by name in the
    /// header (`model` only with a model axis).
    fn key_columns(self, with_model: bool) -> [Option<usize>; 5] {
        let columns = self.columns(with_model);
        ["lockbox", "prior", MODEL_COLUMN, "strategy", "trial"]
            .map(|key| columns.iter().position(|c| *c == key))
    }
}

/// The lines of one results file, grouped by trial ordinal, each group in file order.
pub(crate) type Grouped = BTreeMap<usize, Vec<String>>;

/// Reads `dir/<file>` (missing = empty) and groups its complete lines by trial.
pub(crate) fn read_grouped(
    dir: &Path,
    file: ResultsFile,
    manifest: &Manifest,
) -> Result<Grouped, StoreError> {
    let path = dir.join(file.name());
    let mut grouped = Grouped::new();
    let text = match fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(grouped),
        Err(cause) => {
            return Err(StoreError::Io {
                path: path.display().to_string(),
                cause,
            })
        }
    };
    let shown = path.display().to_string();
    let malformed = |line: u64, message: String| StoreError::Malformed {
        path: shown.clone(),
        line: line as usize,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut record = csv::StringRecord::new();
    let header = csv::StringRecord::from(file.columns(!manifest.models.is_empty()));
    let mut first = true;
    loop {
        let start = reader.position().byte() as usize;
        let line_number = reader.position().line();
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(_) if !text[start..].contains('\n') => break, // a cut-off last line
            Err(e) => return Err(malformed(line_number, format!("not a CSV record: {e}"))),
        }
        let end = reader.position().byte() as usize;
        let line = &text[start..end.min(text.len())];
        if !line.ends_with('\n') {
            break; // cut off by an interrupted run: not committed
        }
        if first {
            first = false;
            let header = file.header_for(!manifest.models.is_empty());
            if line != header {
                let added = file.added_columns();
                let older = file
                    .columns(!manifest.models.is_empty())
                    .into_iter()
                    .filter(|c| !added.contains(c))
                    .collect::<Vec<_>>()
                    .join(",");
                let message = if !added.is_empty() && line.trim_end() == older {
                    format!(
                        "written by an earlier version of lockbox, without the columns {}; its \
                         trials cannot be resumed into the new format: run into another results folder, \
                         or delete the folder to start over (a report still reads it)",
                        added.join(", ")
                    )
                } else {
                    format!("unexpected header; expected {}", header.trim_end())
                };
                return Err(malformed(1, message));
            }
            continue;
        }
        let ordinal = ordinal_of(&record, file, manifest)
            .map_err(|message| malformed(line_number, message))?;
        let line = file
            .respelled(&record, &header)
            .map_err(|message| malformed(line_number, message))?;
        grouped.entry(ordinal).or_default().push(line);
    }
    Ok(grouped)
}

fn ordinal_of(
    record: &csv::StringRecord,
    file: ResultsFile,
    manifest: &Manifest,
) -> Result<usize, String> {
    let [l, p, m, s, t] = file
        .key_columns(!manifest.models.is_empty())
        .map(|c| c.map(|c| record.get(c).unwrap_or("")));
    let (l, p, s, t) = (
        l.unwrap_or(""),
        p.unwrap_or(""),
        s.unwrap_or(""),
        t.unwrap_or(""),
    );
    let trial: usize = t
        .parse()
        .map_err(|_| format!("trial {t:?} is not a whole number"))?;
    manifest.ordinal(l, p, m, s, trial).ok_or_else(|| {
        let model = m.map(|m| format!(" / {m}")).unwrap_or_default();
        format!(
            "trial {l} / {p}{model} / {s} / {trial} is not part of sweep {:?} (see manifest.json)",
            manifest.name
        )
    })
}

/// Whether a `trials.csv` line of a folder written with (`with_model`) or without the `model`
/// column records a failure: its `error` column, found by name, is not empty. A line that does
/// not read as a record counts as failed, so that its trial runs again.
pub(crate) fn is_failure(trial_line: &str, with_model: bool) -> bool {
    let columns = ResultsFile::Trials.columns(with_model);
    let Some(error) = columns.iter().position(|c| *c == "error") else {
        return false;
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(trial_line.as_bytes());
    match reader.records().next() {
        Some(Ok(record)) => record.get(error).is_none_or(|e| !e.is_empty()),
        _ => true,
    }
}

/// Writes `dir/<file>` from grouped lines in canonical (ordinal) order, atomically: a temporary
/// file beside it, renamed into place.
pub(crate) fn write_grouped(
    dir: &Path,
    file: ResultsFile,
    grouped: &Grouped,
    with_model: bool,
) -> Result<(), StoreError> {
    let path = dir.join(file.name());
    let tmp = dir.join(format!(".{}.tmp", file.name()));
    replace_via(&tmp, &path, |out| {
        out.write_all(file.header_for(with_model).as_bytes())?;
        for lines in grouped.values() {
            for line in lines {
                out.write_all(line.as_bytes())?;
            }
        }
        Ok(())
    })
}

/// Writes `text` to `path` atomically.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), StoreError> {
    let tmp: PathBuf = path.with_extension("tmp");
    replace_via(&tmp, path, |out| out.write_all(text.as_bytes()))
}

/// Writes a file through the temporary `tmp` (synced, then renamed over `path`), so `path` is
/// either the old file or the whole new one. On any failure (a full disk, say) the temporary is
/// removed and `path` is left as it was.
fn replace_via(
    tmp: &Path,
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<fs::File>) -> std::io::Result<()>,
) -> Result<(), StoreError> {
    let attempt = || -> std::io::Result<()> {
        let mut out = std::io::BufWriter::new(fs::File::create(tmp)?);
        write(&mut out)?;
        out.into_inner().map_err(|e| e.into_error())?.sync_all()
    };
    let result = attempt()
        .map_err(io(tmp))
        .and_then(|()| fs::rename(tmp, path).map_err(io(path)));
    if result.is_err() {
        let _ = fs::remove_file(tmp);
    }
    result
}

/// Reads `dir/manifest.json`, or `None` if there is none.
pub(crate) fn read_manifest(dir: &Path) -> Result<Option<Manifest>, StoreError> {
    let path = dir.join("manifest.json");
    match fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| StoreError::Malformed {
                path: path.display().to_string(),
                line: e.line(),
                message: format!("not a lockbox manifest: {e}"),
            }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(cause) => Err(StoreError::Io {
            path: path.display().to_string(),
            cause,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::results::{write_trial, TrialKey};
    use crate::experiment::TrialSeeds;
    use crate::strategy::Role;

    /// The `trials.csv` line of a failed trial (`error` given) as the runner writes it.
    fn line(model: Option<&str>, error: &str) -> String {
        let key = TrialKey {
            lockbox: "serial-4".into(),
            family: "serial".into(),
            prior: "uniform".into(),
            model: model.map(String::from),
            strategy: "maxce".into(),
            role: Role::Strategy,
            trial: 0,
        };
        let seeds = TrialSeeds {
            sim: 1,
            strategy: 2,
        };
        let mut out = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new());
        write_trial(&mut out, &key, seeds, 4, 30, Err(error)).unwrap();
        String::from_utf8(out.into_inner().unwrap()).unwrap()
    }

    /// The `error` column is read by name, with and without the `model` column, whatever the
    /// message holds (commas, quotes); a line that is no record counts as failed.
    #[test]
    fn a_failure_is_read_from_the_error_column_by_name() {
        for model in [None, Some("study")] {
            let with_model = model.is_some();
            let failed = line(model, "step 3: the script said \"no\", then stopped,");
            assert!(is_failure(&failed, with_model), "{failed}");
            // A finished trial: its error column is empty (the other columns are filled in by
            // the record; here an empty message stands for none).
            let columns = ResultsFile::Trials.columns(with_model);
            let error = columns.iter().position(|c| *c == "error").unwrap();
            let mut fields: Vec<String> = vec![String::new(); columns.len()];
            fields[0] = "serial-4".into();
            let finished = fields.join(",") + "\n";
            assert!(!is_failure(&finished, with_model), "{finished}");
            fields[error] = "boom".into();
            assert!(is_failure(&(fields.join(",") + "\n"), with_model));
        }
        assert!(is_failure("\"unterminated\n", false));
    }
}
