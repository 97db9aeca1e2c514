//! One trial shown as it runs (`lockbox run`, in process or on a robot): each step printed as
//! it completes, and each row appended to the `--csv`, `--trace FILE` and `--trace-belief`
//! files as soon as it is known — whole rows, flushed — so that a trial that stops (a fault,
//! Ctrl-C, a crash) leaves every step it took on the screen and in files that read. A trial on
//! a robot also shows its progress on stderr: the elapsed time and the time per action.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use lockbox::experiment::results::{belief_rows_at, decision_rows_at, step_row, TrialKey};
use lockbox::experiment::spec::with_parents;
use lockbox::experiment::{Shown, TrialRecord, TrialSeeds, TrialSpec, Watch};
use lockbox::script::params::label;

use crate::table::{print_header, print_row, print_summary};

/// The files a trial writes as it goes, created before it starts so that a bad path is said
/// before anything runs.
pub struct Files {
    steps: Option<RowFile>,
    decisions: Option<RowFile>,
    beliefs: Option<RowFile>,
    /// Whether `--trace` prints the scores under each step (no FILE given).
    scores_inline: bool,
}

impl Files {
    /// Creates the files of `--csv`, `--trace FILE` (`-` prints the scores instead) and
    /// `--trace-belief`.
    pub fn create(
        csv: Option<&Path>,
        trace: Option<&Path>,
        beliefs: Option<&Path>,
    ) -> anyhow::Result<Files> {
        let trace_file = trace.filter(|p| *p != Path::new("-"));
        Ok(Files {
            steps: csv.map(|p| RowFile::create(p, "--csv")).transpose()?,
            decisions: trace_file
                .map(|p| RowFile::create(p, "--trace"))
                .transpose()?,
            beliefs: beliefs
                .map(|p| RowFile::create(p, "--trace-belief"))
                .transpose()?,
            scores_inline: trace.is_some() && trace_file.is_none(),
        })
    }
}

/// One results file written a row at a time.
struct RowFile {
    out: csv::Writer<File>,
    path: PathBuf,
    option: &'static str,
}

impl RowFile {
    fn create(path: &Path, option: &'static str) -> anyhow::Result<RowFile> {
        let file = File::create(path)
            .with_context(|| format!("{option}: cannot create {}", path.display()))?;
        Ok(RowFile {
            out: csv::Writer::from_writer(file),
            path: path.to_path_buf(),
            option,
        })
    }

    /// Appends `rows` and hands them to the file at once (the header comes with the first).
    fn append<R: serde::Serialize>(
        &mut self,
        rows: impl IntoIterator<Item = R>,
    ) -> anyhow::Result<()> {
        for row in rows {
            self.out.serialize(row)?;
        }
        self.out
            .flush()
            .with_context(|| format!("{}: cannot write {}", self.option, self.path.display()))
    }
}

/// A trial being shown: the table printed and the files appended step by step.
pub struct Live {
    /// The trial's line, printed with the table's column names before the first step (so that
    /// a trial refused before it starts prints no table).
    header: Option<String>,
    key: TrialKey,
    seeds: TrialSeeds,
    names: Vec<String>,
    files: Files,
    progress: Option<Progress>,
    /// The first file that could not be written (then no longer written to).
    failed: Option<anyhow::Error>,
    /// Actions shown so far.
    pub actions: usize,
    /// Steps shown so far (0 until the robot was reset and step 0 shown).
    pub steps_shown: usize,
}

/// A robot trial's progress line: actions done of all, time taken, time per action.
struct Progress {
    steps: usize,
    /// Actions already done when the live ones began (a resumed trial's recorded ones).
    from: usize,
    started: Instant,
}

impl Live {
    /// Shows the trial `spec`, whose joints are `names`, into `files`, under a line naming it
    /// (with `robot_words`: the robot or the simulator's detection) and the table's columns.
    /// `progress_from`: for a trial on a robot, the actions already done before this run (a
    /// resumed trial's), after which the progress line is shown.
    pub fn start(
        spec: &TrialSpec,
        names: Vec<String>,
        files: Files,
        robot_words: &str,
        progress_from: Option<usize>,
    ) -> anyhow::Result<Live> {
        let key = spec.key();
        let model = spec.belief.model.model()?;
        let model_words = key
            .model
            .as_ref()
            .map(|m| format!(", model {m}"))
            .unwrap_or_default();
        let header = format!(
            "{} — {} {}, prior {}, seed {}, α = β = {}, {robot_words}{model_words}",
            key.lockbox,
            key.role.name(),
            // As given (a script by its path), with the parameters as the trial runs with them.
            label(&spec.policy.spec, &spec.policy.params),
            with_parents(
                label(&spec.belief.prior.spec, &spec.belief.prior.params),
                spec.belief.parents
            ),
            spec.seeds.strategy,
            model.alpha_in(spec.belief.alpha)
        );
        Ok(Live {
            header: Some(header),
            key,
            seeds: spec.seeds,
            names,
            files,
            progress: progress_from.map(|from| Progress {
                steps: spec.steps,
                from,
                started: Instant::now(),
            }),
            failed: None,
            actions: 0,
            steps_shown: 0,
        })
    }

    /// Shows one step as it completes: its line (and scores), its rows in the files, and on a
    /// robot the progress.
    pub fn show(&mut self, shown: Shown) {
        if let Some(header) = self.header.take() {
            outln!("{header}");
            print_header();
        }
        let row = shown.row;
        self.actions = row.step;
        self.steps_shown += 1;
        let (key, seeds) = (&self.key, self.seeds);
        let mut written = Vec::new();
        if let Some(file) = &mut self.files.steps {
            written.push(file.append([step_row(key, seeds, row)]));
        }
        if let (Some(file), Some(t)) = (&mut self.files.decisions, row.step.checked_sub(1)) {
            let rows = decision_rows_at(key, t, shown.scores, shown.components, row.joint);
            written.push(file.append(rows));
        }
        if let Some(file) = &mut self.files.beliefs {
            written.push(file.append(belief_rows_at(key, row.step, shown.belief)));
        }
        for result in written {
            if let Err(e) = result {
                self.failed.get_or_insert(e);
                self.files = Files {
                    steps: None,
                    decisions: None,
                    beliefs: None,
                    scores_inline: self.files.scores_inline,
                };
            }
        }
        // The files first: once a step is on the screen, it is in the files too.
        let scores = if self.files.scores_inline {
            shown.scores
        } else {
            &[]
        };
        print_row(row, &self.names, scores);
        if let Some(p) = &self.progress {
            if row.step > p.from {
                p.show(row.step);
            }
        }
    }

    /// Runs `trial` with a watch that shows each step here as it completes (and keeps every
    /// decision's scores if `trace`).
    pub fn watching<T>(&mut self, trace: bool, trial: impl FnOnce(Watch<'_>) -> T) -> T {
        let mut show = |shown: Shown| self.show(shown);
        trial(Watch {
            trace,
            step: Some(&mut show),
            ..Watch::default()
        })
    }

    /// The trial finished: whether it solved the box; an error if a file could not be written.
    pub fn finish(self, record: &TrialRecord) -> anyhow::Result<()> {
        print_summary(record);
        self.failed.map_or(Ok(()), Err)
    }

    /// The error of a file that could not be written, if one could not.
    pub fn failure(self) -> Option<anyhow::Error> {
        self.failed
    }
}

impl Progress {
    fn show(&self, done: usize) {
        let elapsed = self.started.elapsed().as_secs_f64();
        let live = (done - self.from) as f64;
        let per_action = elapsed / live;
        let left = per_action * self.steps.saturating_sub(done) as f64;
        errln!(
            "action {done}/{} · {} elapsed · {per_action:.prec$} s per action · about {} left",
            self.steps,
            duration(elapsed),
            duration(left),
            prec = if per_action < 10.0 { 2 } else { 0 }
        );
    }
}

/// Seconds as `42 s`, `3 min 05 s` or `2 h 10 min`.
fn duration(seconds: f64) -> String {
    let s = seconds.round() as u64;
    match s {
        0..=59 => format!("{s} s"),
        60..=3599 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::duration;

    #[test]
    fn durations_read_at_a_glance() {
        assert_eq!(duration(0.4), "0 s");
        assert_eq!(duration(59.4), "59 s");
        assert_eq!(duration(185.0), "3 min 05 s");
        assert_eq!(duration(7800.0), "2 h 10 min");
    }
}
