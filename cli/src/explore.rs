//! `lockbox explore RESULTS --lockbox … --prior … --strategy … --trial K`: one trial as a
//! self-contained page to step through.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use lockbox::layout::Layout;
use lockbox_reports::structure::explore::{explore_page, read_choices, read_trial, TrialId};

use crate::guard;

/// Write one trial of a results folder as an HTML page to step through: the box and its open
/// joints at each step, the action and what was perceived, the belief as an edge graph and a
/// heat map (with --trace-belief), the candidates' scores (with --trace), the metric curves.
///
/// Keys ← → Home End and buttons step; the address names the step (page.html#t=5). The page
/// needs no network and no other file.
#[derive(clap::Args)]
pub struct Args {
    /// The results folder (a sweep's, a replay's), e.g. out/quick.
    results: PathBuf,
    /// The trial's lockbox, as the results name it (e.g. robot).
    #[arg(long)]
    lockbox: String,
    /// Its prior, as the results name it (e.g. uniform, "uniform (parents=2)").
    #[arg(long)]
    prior: String,
    /// Its strategy, as the results name it (e.g. maxce).
    #[arg(long)]
    strategy: String,
    /// The trial's index within (lockbox, prior, strategy), from 0.
    #[arg(long, default_value_t = 0)]
    trial: usize,
    /// A fit's folder (`lockbox fit … --out DIR`) of the recorded data this folder replays:
    /// the page then shows, at each action of a subject (`--strategy subject:<id>`), the
    /// probability each fitted candidate gave the subject's choice (its choices.csv).
    #[arg(long, value_name = "DIR")]
    fit: Option<PathBuf>,
    /// The layout to draw [default: the one the manifest names].
    #[arg(long, value_name = "FILE")]
    layout: Option<PathBuf>,
    /// Where to write the page [default: RESULTS/explore/LOCKBOX-PRIOR-STRATEGY-K.html]; an
    /// earlier explorer page there is replaced.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

/// What marks a file as an explorer page, which may be replaced.
const MARK: &str = "<script type=\"application/json\" id=\"trial-data\">";

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let id = TrialId {
        lockbox: args.lockbox.clone(),
        prior: args.prior.clone(),
        strategy: args.strategy.clone(),
        trial: args.trial,
    };
    let out = args.out.clone().unwrap_or_else(|| {
        let slug: String = format!("{}-{}-{}-{}", id.lockbox, id.prior, id.strategy, id.trial)
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '-' | '.') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        args.results.join("explore").join(format!("{slug}.html"))
    });
    let mut inputs: Vec<PathBuf> = [
        "steps.csv",
        "trials.csv",
        "manifest.json",
        "beliefs.csv",
        "decisions.csv",
    ]
    .iter()
    .map(|f| args.results.join(f))
    .collect();
    inputs.extend(args.layout.clone());
    inputs.extend(args.fit.iter().map(|f| f.join("choices.csv")));
    let input_refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    guard::check_not_input("--out", &out, &input_refs)?;
    if out.exists() {
        let text = std::fs::read_to_string(&out).unwrap_or_default();
        if !text.contains(MARK) {
            anyhow::bail!(
                "--out {}: the file exists and is not an explorer page; give another --out",
                out.display()
            );
        }
    }
    let graph = match &args.layout {
        Some(path) => crate::draw::box_graph(&Layout::load(path)?),
        None => {
            let (graphs, notes) = crate::draw::results_layouts(&[args.results.as_path()]);
            match graphs.into_iter().find(|g| g.name == id.lockbox) {
                Some(graph) => graph,
                None => anyhow::bail!(
                    "lockbox {}: its layout is not found through {}/manifest.json{}; give it \
                     with --layout FILE",
                    id.lockbox,
                    args.results.display(),
                    if notes.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", notes.join("; "))
                    }
                ),
            }
        }
    };
    // A fit's choices belong to a replayed subject: said before anything is read.
    let subject = match &args.fit {
        None => None,
        Some(fit) => match id.strategy.strip_prefix("subject:") {
            Some(subject) => Some((fit, subject)),
            None => anyhow::bail!(
                "--fit {}: --strategy {} is not a replayed subject (`subject:<id>`, as \
                 `lockbox replay DATA --out DIR` names them)",
                fit.display(),
                id.strategy
            ),
        },
    };
    let mut trace = read_trial(&args.results, &id)?;
    if let Some((fit, subject)) = subject {
        let choices = fit.join("choices.csv");
        trace.choices = read_choices(&choices, subject, id.trial)?;
        if trace.choices.is_empty() {
            anyhow::bail!(
                "--fit {}: choices.csv has no rows of subject {subject}, trial {}; is it the \
                 fit of the data this folder replays?",
                fit.display(),
                id.trial
            );
        }
    }
    let html = explore_page(&graph, &id, &trace, &[]);
    write_whole(&out, html.as_bytes())?;
    outln!(
        "explore: {} ({} steps, {} KB)",
        out.display(),
        trace.steps.len().saturating_sub(1),
        html.len().div_ceil(1024)
    );
    Ok(ExitCode::SUCCESS)
}

/// Writes `bytes` to `path` through a temporary file beside it, so a failure leaves no half
/// page.
fn write_whole(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    let tmp = path.with_extension(format!("html.tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("{}: cannot write", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: cannot write", path.display())
    })
}
