//! Running a sweep: trials in parallel on rayon, rows written as trials finish, resumable.
//!
//! Workers run trials; the calling thread alone writes files, so each trial's rows go out whole
//! (its `steps.csv` lines, its `decisions.csv` and `beliefs.csv` lines when traced, then its
//! `trials.csv` line, which commits it). When every trial is
//! done the files are rewritten in canonical order, so the bytes do not depend on the thread
//! count or on where an earlier run was interrupted.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use rayon::prelude::*;
use thiserror::Error;

use super::manifest::{sweep_manifest, Shard, SweepManifest};
use super::remote;
use super::results::{write_beliefs, write_decisions, write_steps, write_trial, BeliefTrace};
use super::spec::{run, Watch};
use super::store::{
    self, is_failure, read_grouped, write_grouped, Grouped, ResultsFile, StoreError,
};
use super::sweep::{Sweep, TrialPlan, MAX_RESULTS_BYTES};
use super::trial::TrialRecord;
use crate::robot::TrialRobot;
use crate::truth::Truth;

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The results folder.
    pub out_dir: PathBuf,
    /// Worker threads (0 = one per core; at most [`RunOptions::max_threads`]).
    pub threads: usize,
    /// Run only this shard of the trials.
    pub shard: Option<Shard>,
    /// Also write `decisions.csv` (every candidate's score at every step).
    pub trace: bool,
    /// Also write `beliefs.csv` (every joint's posterior at every step).
    pub trace_belief: bool,
}

impl RunOptions {
    /// The most worker threads a run starts: four per core. Trials are CPU-bound, so more
    /// threads only add switching (100,000 of them stall the machine).
    pub fn max_threads() -> usize {
        4 * std::thread::available_parallelism().map_or(1, |n| n.get())
    }

    fn traces(&self) -> Traces {
        Traces {
            decisions: self.trace,
            beliefs: self.trace_belief,
        }
    }

    /// The worker threads this run starts: `threads`, or one per core for 0, capped at
    /// [`RunOptions::max_threads`].
    pub(crate) fn effective_threads(&self) -> usize {
        match self.threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            t => t.min(Self::max_threads()),
        }
    }
}

/// Where a sweep stands, reported after each finished trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Trials finished in this run (including failures).
    pub done: usize,
    /// Trials this run has to do.
    pub total: usize,
    /// Trials that failed so far.
    pub failed: usize,
    /// Trials skipped because an earlier run finished them.
    pub skipped: usize,
}

/// What a finished sweep run did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SweepSummary {
    /// Trials of this sweep (or shard).
    pub total: usize,
    /// Trials an earlier run had finished.
    pub skipped: usize,
    /// Trials run now.
    pub ran: usize,
    /// `label: error` of every trial that failed.
    pub failures: Vec<String>,
}

/// Why a sweep could not run.
#[derive(Debug, Error)]
pub enum RunError {
    /// Reading or writing results failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The folder holds results of another sweep (or shard, or engine version).
    #[error("{dir} holds results of a different run ({what}); rerun into another results folder, or delete the folder to start over")]
    Mismatch {
        /// The results folder.
        dir: String,
        /// What differs.
        what: String,
    },
    /// The run would produce more results than it can hold.
    #[error("{what} would write about {gigabytes:.1} GB of steps.csv, more than the {limit:.0} GB one run keeps in memory (its rows are written in canonical order at the end); split it into N ≥ {shards} shards (`RunOptions::shard`), or use fewer trials or steps")]
    TooLarge {
        /// "this sweep" or "this shard".
        what: &'static str,
        /// The estimate.
        gigabytes: f64,
        /// The limit.
        limit: f64,
        /// The fewest shards that would fit.
        shards: u64,
    },
    /// Another process is writing into the same folder.
    #[error("{dir} is being written by another lockbox run ({holder}); wait for it to finish, or write to another results folder")]
    Busy {
        /// The results folder.
        dir: String,
        /// Who holds it, as far as known.
        holder: String,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} worker threads: {reason}")]
    Threads {
        /// The thread count asked for.
        threads: usize,
        /// Why.
        reason: String,
    },
}

/// A human label for a trial, used in error messages.
pub(crate) fn trial_label(sweep: &Sweep, plan: &TrialPlan) -> String {
    let key = sweep.spec(plan).key();
    let model = match &key.model {
        Some(m) => format!(" / {m}"),
        None => String::new(),
    };
    format!(
        "trial {} / {}{model} / {} / #{}",
        key.lockbox, key.prior, key.strategy, key.trial
    )
}

/// What to keep of a trial besides its rows: decisions' scores, beliefs.
#[derive(Clone, Copy, Debug)]
struct Traces {
    decisions: bool,
    beliefs: bool,
}

/// Runs one planned trial; any failure (including a panic) becomes its error text. With
/// `traces.beliefs`, `beliefs` receives the belief at every step.
fn run_planned(
    sweep: &Sweep,
    truths: &[Truth],
    plan: &TrialPlan,
    traces: Traces,
    (out_dir, stop): (&Path, &AtomicBool),
    beliefs: &mut BeliefTrace,
) -> Result<TrialRecord, String> {
    let attempt = || -> Result<TrialRecord, String> {
        *beliefs = BeliefTrace::default();
        let mut ignore = |_: usize, _: &crate::belief::Belief| {};
        let watch: &mut dyn FnMut(usize, &crate::belief::Belief) = if traces.beliefs {
            &mut |t, b| beliefs.watch(t, b)
        } else {
            &mut ignore
        };
        let spec = sweep.spec(plan);
        let truth = &truths[plan.lockbox];
        let watch = Watch {
            trace: traces.decisions,
            belief: Some(watch),
            step: None,
            scripts: Some(&sweep.scripts),
        };
        if let Some(robot) = &sweep.robot {
            let lockbox = &sweep.lockboxes[plan.lockbox];
            return remote::run_on_robot(robot, lockbox, plan, &spec, truth, out_dir, stop, watch);
        }
        let mut robot = spec
            .sim_robot(&sweep.lockboxes[plan.lockbox].layout)
            .map_err(|e| e.to_string())?;
        let robot = TrialRobot::knowing(&mut robot);
        run(&spec, robot, Some(truth), watch).map_err(|e| e.to_string())
    };
    match catch_unwind(AssertUnwindSafe(attempt)) {
        Ok(result) => result,
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("internal error (please report): {what}"))
        }
    }
}

/// One trial's rows in the results files, formatted (by the worker that ran it).
struct TrialRows {
    steps: String,
    decisions: String,
    beliefs: String,
    trial: String,
}

fn format_rows(
    sweep: &Sweep,
    plan: &TrialPlan,
    outcome: &Result<TrialRecord, String>,
    beliefs_trace: &BeliefTrace,
) -> csv::Result<TrialRows> {
    let spec = sweep.spec(plan);
    let (key, seeds) = (spec.key(), spec.seeds);
    let joints = sweep.lockboxes[plan.lockbox].layout.n_joints();
    // Rows only: the store writes each file's header.
    let writer = || {
        csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new())
    };
    let (mut steps, mut decisions, mut beliefs, mut trial) =
        (writer(), writer(), writer(), writer());
    match outcome {
        Ok(record) => {
            write_steps(&mut steps, &key, seeds, record)?;
            write_decisions(&mut decisions, &key, record)?;
            write_beliefs(&mut beliefs, &key, beliefs_trace)?;
            write_trial(&mut trial, &key, seeds, joints, sweep.steps, Ok(record))?;
        }
        Err(message) => {
            let one_line = message.split_whitespace().collect::<Vec<_>>().join(" ");
            write_trial(&mut trial, &key, seeds, joints, sweep.steps, Err(&one_line))?;
        }
    }
    let bytes = |w: csv::Writer<Vec<u8>>| -> csv::Result<String> {
        let bytes = w
            .into_inner()
            .map_err(|e| csv::Error::from(e.into_error()))?;
        // The rows hold only text and numbers written as text, so the output is UTF-8.
        Ok(String::from_utf8(bytes).expect("CSV of strings is UTF-8"))
    };
    Ok(TrialRows {
        steps: bytes(steps)?,
        decisions: bytes(decisions)?,
        beliefs: bytes(beliefs)?,
        trial: bytes(trial)?,
    })
}

fn open_append(dir: &Path, file: ResultsFile) -> Result<File, StoreError> {
    let path = dir.join(file.name());
    OpenOptions::new()
        .append(true)
        .create(true)
        .open(&path)
        .map_err(|cause| StoreError::Io {
            path: path.display().to_string(),
            cause,
        })
}

fn append(file: &mut File, dir: &Path, which: ResultsFile, bytes: &[u8]) -> Result<(), StoreError> {
    file.write_all(bytes)
        .and_then(|_| file.flush())
        .map_err(|cause| StoreError::Io {
            path: dir.join(which.name()).display().to_string(),
            cause,
        })
}

/// The rows of every finished trial, per file, by ordinal.
struct Collected {
    trials: Grouped,
    steps: Grouped,
    decisions: Grouped,
    beliefs: Grouped,
}

impl Collected {
    /// Keeps a trial's rows, each file's as one block of lines.
    fn add(&mut self, ordinal: usize, rows: TrialRows) {
        self.trials.insert(ordinal, vec![rows.trial]);
        self.steps.insert(ordinal, vec![rows.steps]);
        if !rows.decisions.is_empty() {
            self.decisions.insert(ordinal, vec![rows.decisions]);
        }
        if !rows.beliefs.is_empty() {
            self.beliefs.insert(ordinal, vec![rows.beliefs]);
        }
    }

    /// Rewrites the files in canonical order (with the `model` column if `with_model`); a
    /// trace file when traced now or by an earlier run.
    fn write(&self, dir: &Path, traces: Traces, with_model: bool) -> Result<(), StoreError> {
        write_grouped(dir, ResultsFile::Trials, &self.trials, with_model)?;
        write_grouped(dir, ResultsFile::Steps, &self.steps, with_model)?;
        if traces.decisions || dir.join(ResultsFile::Decisions.name()).exists() {
            write_grouped(dir, ResultsFile::Decisions, &self.decisions, with_model)?;
        }
        if traces.beliefs || dir.join(ResultsFile::Beliefs.name()).exists() {
            write_grouped(dir, ResultsFile::Beliefs, &self.beliefs, with_model)?;
        }
        Ok(())
    }
}

/// Checks (or writes) the folder's manifest and returns the rows of the trials already
/// finished, after rewriting the files to hold only those (dropping half-written and failed
/// trials).
fn prepare(
    sweep: &Sweep,
    options: &RunOptions,
    manifest: &SweepManifest,
) -> Result<Collected, RunError> {
    let dir = &options.out_dir;
    match store::read_manifest(dir)? {
        Some(existing) if !same_run(&existing, manifest) => {
            let what = if existing.sweep_hash != manifest.sweep_hash {
                format!(
                    "sweep hash {} there, {} now: the sweep file, a layout or a script changed",
                    short(&existing.sweep_hash),
                    short(&manifest.sweep_hash)
                )
            } else if existing.shard != manifest.shard {
                format!(
                    "{} there, {} now",
                    shard_words(existing.shard),
                    shard_words(manifest.shard)
                )
            } else {
                format!(
                    "engine {} there, {} now",
                    existing.engine_version, manifest.engine_version
                )
            };
            return Err(RunError::Mismatch {
                dir: dir.display().to_string(),
                what,
            });
        }
        Some(_) => {}
        None => store::write_atomic(&dir.join("manifest.json"), &manifest.to_json())?,
    }
    let mut trials = read_grouped(dir, ResultsFile::Trials, manifest)?;
    let mut steps = read_grouped(dir, ResultsFile::Steps, manifest)?;
    let mut decisions = read_grouped(dir, ResultsFile::Decisions, manifest)?;
    let mut beliefs = read_grouped(dir, ResultsFile::Beliefs, manifest)?;
    let done: BTreeSet<usize> = trials
        .iter()
        .filter(|(ordinal, lines)| {
            lines.len() == 1
                && !is_failure(&lines[0], sweep.model_axis)
                && steps.get(ordinal).map_or(0, Vec::len) == sweep.steps + 1
        })
        .map(|(&ordinal, _)| ordinal)
        .collect();
    trials.retain(|o, _| done.contains(o));
    steps.retain(|o, _| done.contains(o));
    decisions.retain(|o, _| done.contains(o));
    beliefs.retain(|o, _| done.contains(o));
    let collected = Collected {
        trials,
        steps,
        decisions,
        beliefs,
    };
    collected.write(dir, options.traces(), sweep.model_axis)?;
    Ok(collected)
}

/// Whether a folder's manifest is this run's. A folder written before layout paths were shown
/// folded (`scripts/../lockboxes/a.toml`, now `lockboxes/a.toml`) still is: the paths only
/// display what the sweep hash covers.
fn same_run(existing: &SweepManifest, manifest: &SweepManifest) -> bool {
    if existing == manifest {
        return true;
    }
    let mut folded = existing.clone();
    for lockbox in &mut folded.lockboxes {
        lockbox.path = lockbox
            .path
            .as_deref()
            .map(lockbox_results::paths::normalise);
    }
    folded == *manifest
}

/// A shard as people say it: "shard 0/3", or "the whole sweep".
fn shard_words(shard: Option<Shard>) -> String {
    match shard {
        Some(s) => format!("shard {}/{}", s.index, s.count),
        None => "the whole sweep".to_string(),
    }
}

/// Takes the folder's lock file, `.lock`, for the run: an OS lock, released when the process
/// ends however it ends. Holds the holder's process id, for the message another run shows.
fn lock_folder(dir: &Path) -> Result<File, RunError> {
    let path = dir.join(".lock");
    let io = |cause| StoreError::Io {
        path: path.display().to_string(),
        cause,
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => {
            let holder = fs::read_to_string(&path).unwrap_or_default();
            let holder = match holder.trim() {
                "" => "a process that has just started".to_string(),
                pid => format!("process {pid}"),
            };
            return Err(RunError::Busy {
                dir: dir.display().to_string(),
                holder,
            });
        }
        Err(fs::TryLockError::Error(cause)) => return Err(io(cause).into()),
    }
    file.set_len(0).map_err(io)?;
    write!(file, "{}", std::process::id()).map_err(io)?;
    Ok(file)
}

/// Refuses a run whose results could not be held in memory.
fn check_size(sweep: &Sweep, shard: Option<Shard>) -> Result<(), RunError> {
    let total = sweep.total_trials();
    let trials = shard.map_or(total, |s| total.div_ceil(s.count));
    let bytes = sweep.estimated_steps_bytes(trials);
    if bytes <= MAX_RESULTS_BYTES {
        return Ok(());
    }
    let whole = sweep.estimated_steps_bytes(total);
    let gb = |b: u64| b as f64 / 1e9;
    Err(RunError::TooLarge {
        what: if shard.is_some() {
            "this shard"
        } else {
            "this sweep"
        },
        gigabytes: gb(bytes),
        limit: gb(MAX_RESULTS_BYTES),
        shards: whole.div_ceil(MAX_RESULTS_BYTES),
    })
}

fn short(hash: &str) -> &str {
    &hash[..hash.len().min(12)]
}

/// Runs (or resumes) `sweep` into `options.out_dir`, calling `progress` after every trial.
pub fn run_sweep(
    sweep: &Sweep,
    options: &RunOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SweepSummary, RunError> {
    run_sweep_until(sweep, options, progress, &AtomicBool::new(false))
}

/// [`run_sweep`], stopping early once `interrupt` is set (Ctrl-C): no new trial starts, an
/// action under way on a robot finishes and is recorded, and a trial cut short is not
/// written, so the rerun of the sweep runs it again.
pub fn run_sweep_until(
    sweep: &Sweep,
    options: &RunOptions,
    progress: &(dyn Fn(Progress) + Sync),
    interrupt: &AtomicBool,
) -> Result<SweepSummary, RunError> {
    check_size(sweep, options.shard)?;
    let manifest = sweep_manifest(sweep, options.shard);
    fs::create_dir_all(&options.out_dir).map_err(|cause| StoreError::Io {
        path: options.out_dir.display().to_string(),
        cause,
    })?;
    let _lock = lock_folder(&options.out_dir)?;
    let mut collected = prepare(sweep, options, &manifest)?;
    let owned: Vec<TrialPlan> = sweep
        .plan()
        .filter(|p| options.shard.is_none_or(|s| s.owns(p.ordinal)))
        .collect();
    let total = owned.len();
    let jobs: Vec<TrialPlan> = owned
        .into_iter()
        .filter(|p| !collected.trials.contains_key(&p.ordinal))
        .collect();
    let skipped = total - jobs.len();
    let truths: Vec<Truth> = sweep.lockboxes.iter().map(|l| l.layout.truth()).collect();

    // One robot: its trials one after another.
    let threads = match sweep.robot {
        Some(_) => 1,
        None => options.effective_threads(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Threads {
            threads,
            reason: e.to_string(),
        })?;
    let dir = &options.out_dir;
    let mut steps_file = open_append(dir, ResultsFile::Steps)?;
    let mut trials_file = open_append(dir, ResultsFile::Trials)?;
    let mut decisions_file = if options.trace {
        Some(open_append(dir, ResultsFile::Decisions)?)
    } else {
        None
    };
    let mut beliefs_file = if options.trace_belief {
        Some(open_append(dir, ResultsFile::Beliefs)?)
    } else {
        None
    };

    let mut failures = Vec::new();
    let mut state = Progress {
        done: 0,
        total: jobs.len(),
        failed: 0,
        skipped,
    };
    progress(state);
    type Finished = (TrialPlan, Option<String>, csv::Result<TrialRows>);
    let (sender, receiver) = mpsc::channel::<Finished>();
    // Set when writing fails (a full disk, say): workers start no new trial, so the run stops
    // at the first failed write instead of computing every remaining trial for nothing.
    let stop = AtomicBool::new(false);
    let written: Result<(), RunError> = std::thread::scope(|scope| {
        let (truths, jobs, traces, stop) = (&truths, &jobs, options.traces(), &stop);
        scope.spawn(move || {
            pool.install(|| {
                jobs.par_iter().for_each_with(sender, |sender, plan| {
                    if stop.load(Ordering::Relaxed) || interrupt.load(Ordering::SeqCst) {
                        return;
                    }
                    let mut beliefs = BeliefTrace::default();
                    let outcome =
                        run_planned(sweep, truths, plan, traces, (dir, interrupt), &mut beliefs);
                    if outcome.is_err() && interrupt.load(Ordering::SeqCst) {
                        return; // cut short, not failed: the rerun runs it
                    }
                    let rows = format_rows(sweep, plan, &outcome, &beliefs);
                    // The receiver only goes away when writing failed; nothing left to do then.
                    let _ = sender.send((plan.clone(), outcome.err(), rows));
                });
            });
        });
        let mut write = |plan: TrialPlan, failure: Option<String>, rows: csv::Result<TrialRows>| {
            let rows = rows.map_err(|e| StoreError::Io {
                path: dir.display().to_string(),
                cause: e.into(),
            })?;
            append(
                &mut steps_file,
                dir,
                ResultsFile::Steps,
                rows.steps.as_bytes(),
            )?;
            if let Some(file) = decisions_file.as_mut() {
                append(file, dir, ResultsFile::Decisions, rows.decisions.as_bytes())?;
            }
            if let Some(file) = beliefs_file.as_mut() {
                append(file, dir, ResultsFile::Beliefs, rows.beliefs.as_bytes())?;
            }
            append(
                &mut trials_file,
                dir,
                ResultsFile::Trials,
                rows.trial.as_bytes(),
            )?;
            collected.add(plan.ordinal, rows);
            if let Some(message) = &failure {
                state.failed += 1;
                failures.push(format!("{}: {message}", trial_label(sweep, &plan)));
            }
            state.done += 1;
            progress(state);
            Ok::<(), RunError>(())
        };
        for (plan, failure, rows) in receiver {
            if let Err(err) = write(plan, failure, rows) {
                stop.store(true, Ordering::Relaxed);
                return Err(err);
            }
        }
        Ok(())
    });
    written?;
    drop((steps_file, trials_file, decisions_file, beliefs_file));
    collected.write(dir, options.traces(), sweep.model_axis)?;
    failures.sort();
    Ok(SweepSummary {
        total,
        skipped,
        ran: state.done,
        failures,
    })
}
