//! `lockbox sweep`: run a sweep file in parallel, with progress, resumably.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use std::sync::atomic::{AtomicBool, Ordering};

use lockbox::experiment::{run_sweep_until, Progress, RunOptions, Shard, Sweep, SweepSummary};
use lockbox::script::ScriptLimits;

use crate::robot_grants::GrantOptions;

/// Run a sweep (TOML) of lockboxes × priors × strategies × trials.
#[derive(clap::Args)]
pub struct Args {
    /// The sweep file, e.g. scripts/quick.toml.
    pub file: PathBuf,
    /// Results folder (default: out/<sweep name>, or out/<name>/shard-I-of-N with --shard).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core; at most four per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Run only shard I of N (0-based, e.g. 0/4); merge the shards with `lockbox merge`.
    #[arg(long, value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Also write decisions.csv: every candidate joint's score at every step.
    #[arg(long)]
    pub trace: bool,
    /// Also write beliefs.csv: every joint's posterior over its hypotheses at every step.
    #[arg(long)]
    pub trace_belief: bool,
    /// The robot the file's `robot` key may name.
    #[command(flatten)]
    pub robots: GrantOptions,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    // The file's limits replace these.
    let host = crate::script_options::stderr_host(ScriptLimits::default());
    let sweep = Sweep::load_allowing(&args.file, &args.robots.grants(), &host)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&sweep, args.shard));
    crate::guard::check_folder("--out", &out, crate::guard::Kind::Sweep)?;
    let written: Vec<PathBuf> = ["steps.csv", "trials.csv", "manifest.json", "decisions.csv"]
        .iter()
        .map(|f| out.join(f))
        .collect();
    let outputs: Vec<(&str, &Path)> = written.iter().map(|w| ("--out", w.as_path())).collect();
    crate::guard::check_outputs(&outputs, &[args.file.as_path()])?;
    let summary = execute(
        &sweep,
        &out,
        args.threads,
        args.shard,
        (args.trace, args.trace_belief),
    )?;
    if interrupt_of(&sweep).load(Ordering::SeqCst) {
        errln!(
            "stopped on request: {} trials not run; rerun the same command to run them",
            summary.total - summary.skipped - summary.ran
        );
        return Ok(ExitCode::from(130));
    }
    Ok(if summary.failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Where a sweep's results go by default.
pub fn default_out(sweep: &Sweep, shard: Option<Shard>) -> PathBuf {
    let base = Path::new("out").join(&sweep.name);
    match shard {
        Some(s) => base.join(format!("shard-{}-of-{}", s.index, s.count)),
        None => base,
    }
}

/// Runs a sweep with a progress display and prints its summary; `(trace, trace_belief)` say
/// whether to write `decisions.csv` and `beliefs.csv`.
pub fn execute(
    sweep: &Sweep,
    out: &Path,
    threads: usize,
    shard: Option<Shard>,
    (trace, trace_belief): (bool, bool),
) -> anyhow::Result<SweepSummary> {
    let options = RunOptions {
        out_dir: out.to_path_buf(),
        threads,
        shard,
        trace,
        trace_belief,
    };
    if sweep.robot.is_some() && threads > 1 {
        errln!("note: --threads {threads} ignored: a sweep on a robot runs its trials one after another");
    } else if threads > RunOptions::max_threads() {
        errln!(
            "note: --threads {threads} capped at {} (four per core): trials are CPU-bound, more \
             threads only slow them down",
            RunOptions::max_threads()
        );
    }
    let started = Instant::now();
    let reporter = Reporter::new();
    let summary = run_sweep_until(
        sweep,
        &options,
        &|p| reporter.report(p),
        interrupt_of(sweep),
    )?;
    reporter.finish();
    let seconds = started.elapsed().as_secs_f64();
    errln!(
        "{}: {} trials run in {:.1} s ({:.0} trials/s), {} already done, {} failed → {}",
        sweep.name,
        summary.ran,
        seconds,
        summary.ran as f64 / seconds.max(1e-9),
        summary.skipped,
        summary.failures.len(),
        out.display()
    );
    if !summary.failures.is_empty() {
        errln!("failed trials (recorded in trials.csv, column `error`; rerun the same command to retry them):");
        for failure in summary.failures.iter().take(20) {
            errln!("  {failure}");
        }
        if summary.failures.len() > 20 {
            errln!("  … and {} more", summary.failures.len() - 20);
        }
    }
    Ok(summary)
}

/// What stops a sweep early: Ctrl-C for a sweep on a robot (whose action under way must finish
/// and be recorded); nothing for the simulator, whose trials are cheap to redo.
fn interrupt_of(sweep: &Sweep) -> &'static AtomicBool {
    static NEVER: AtomicBool = AtomicBool::new(false);
    match sweep.robot {
        Some(_) => crate::interrupt::stop_flag(),
        None => &NEVER,
    }
}

/// A progress bar on a terminal; a plain line every few seconds otherwise (logs, CI, Slurm).
struct Reporter {
    bar: Option<ProgressBar>,
    last_line: Mutex<Option<Instant>>,
    started: Instant,
}

impl Reporter {
    fn new() -> Reporter {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(0);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} trials  {per_sec}  ETA {eta}  {msg}",
                )
                .expect("a valid template"),
            );
            bar
        });
        Reporter {
            bar,
            last_line: Mutex::new(None),
            started: Instant::now(),
        }
    }

    fn report(&self, p: Progress) {
        if let Some(bar) = &self.bar {
            bar.set_length(p.total as u64);
            bar.set_position(p.done as u64);
            if p.failed > 0 {
                bar.set_message(format!("{} failed", p.failed));
            }
            return;
        }
        let mut last = self.last_line.lock().expect("progress lock");
        let due = last.is_none_or(|t| t.elapsed() >= Duration::from_secs(5)) || p.done == p.total;
        if due {
            let elapsed = self.started.elapsed().as_secs_f64();
            let rate = p.done as f64 / elapsed.max(1e-9);
            let eta = if rate > 0.0 {
                format!("{:.0} s", (p.total - p.done) as f64 / rate)
            } else {
                "?".into()
            };
            errln!("progress: {}/{} trials, {:.0} trials/s, ETA {eta}, {} failed, {} skipped (done before)", p.done, p.total, rate, p.failed, p.skipped);
            *last = Some(Instant::now());
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
