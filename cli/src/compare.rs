//! `lockbox compare RESULTS A B`: the paired comparison of two policies of a sweep, pooled
//! over its lockboxes, prior by prior, on the terminal and (`--csv`) as CSV.
//!
//! The numbers are the report's (`lockbox_reports::compare`): trials paired by lockbox, prior
//! and trial index (common random numbers), McNemar's exact test for success, the sign test for
//! steps to open, Wilcoxon's signed-rank test for each final metric, Holm's correction over one
//! prior's tests, and the probability of improvement across lockboxes with its stratified
//! bootstrap interval.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use lockbox::experiment::store::write_atomic;
use lockbox_reports::aggregate::Scope;
use lockbox_reports::compare::two::{comparison_csv, comparison_rows, Row, Value};
use lockbox_reports::load::read_results;
use lockbox_reports::metric::Metric;

/// Compare two policies of a results folder, paired on common random numbers.
#[derive(clap::Args)]
pub struct Args {
    /// The results folder (steps.csv, trials.csv, manifest.json), e.g. out/reference.
    results: PathBuf,
    /// The first policy (a strategy name as trials.csv has it).
    a: String,
    /// The second policy.
    b: String,
    /// The final metrics to compare, comma-separated (kl_truth, correct, not_opened, entropy,
    /// classified) [default: kl_truth,correct,classified].
    #[arg(long, value_delimiter = ',', value_name = "M,…")]
    metric: Vec<String>,
    /// Only this prior [default: every prior of the sweep].
    #[arg(long, value_name = "PRIOR")]
    prior: Option<String>,
    /// The belief model, in a folder whose sweep has a model axis (`models`; required there).
    #[arg(long, value_name = "MODEL")]
    model: Option<String>,
    /// Only this lockbox (its name in trials.csv) [default: every lockbox, pooled].
    #[arg(long, value_name = "NAME")]
    lockbox: Option<String>,
    /// Also write the comparison as CSV here (columns in docs/results-format.md).
    #[arg(long, value_name = "PATH")]
    csv: Option<PathBuf>,
}

/// The metrics of `--metric`, or the report's three.
fn metrics(names: &[String]) -> anyhow::Result<Vec<Metric>> {
    if names.is_empty() {
        return Ok(vec![Metric::KlTruth, Metric::Correct, Metric::Classified]);
    }
    names
        .iter()
        .map(|n| {
            Metric::ALL
                .into_iter()
                .find(|m| m.column() == n.trim())
                .with_context(|| {
                    let known: Vec<&str> = Metric::ALL.iter().map(|m| m.column()).collect();
                    format!(
                        "--metric {n}: not a metric; the metrics are {}",
                        known.join(", ")
                    )
                })
        })
        .collect()
}

fn percent(v: f64) -> String {
    format!("{:.0}%", 100.0 * v)
}

fn steps(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 { "∞" } else { "−∞" }.into()
    } else if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

fn number(v: f64) -> String {
    format!("{v:.3}")
}

/// `value [lo, hi]` in the measure's own format.
fn with_interval(v: &Value, show: fn(f64) -> String) -> String {
    if v.value.is_nan() {
        return "–".into();
    }
    match v.interval {
        Some((lo, hi)) => format!("{} [{}, {}]", show(v.value), show(lo), show(hi)),
        None => show(v.value),
    }
}

fn format_of(measure: &str) -> fn(f64) -> String {
    match measure {
        "success_rate" => percent,
        "steps_to_open" => steps,
        _ => number,
    }
}

fn print(rows: &[Row], a: &str, b: &str) {
    let mut prior = None;
    for r in rows {
        if prior != Some(&r.prior) {
            prior = Some(&r.prior);
            outln!();
            outln!(
                "prior {}: {a} vs {b}, {} pairs (same lockbox and trial index)",
                r.prior,
                r.pairs
            );
            outln!(
                "  {:<26} {:<20} {:<20} {:<26} {:<20} {:>8} {:>8}",
                "measure",
                a,
                b,
                format!("{a} − {b}"),
                "test",
                "p",
                "p (Holm)"
            );
        }
        let show = format_of(&r.measure);
        let side = |v: &Option<Value>| v.as_ref().map_or("".into(), |v| with_interval(v, show));
        let difference = if r.measure == "probability_of_improvement" {
            format!("P({a} better) {}", with_interval(&r.difference, number))
        } else if r.measure == "steps_to_open" {
            format!("median {}", with_interval(&r.difference, steps))
        } else {
            with_interval(&r.difference, show)
        };
        let p = |v: Option<f64>| v.map_or("".into(), |p| format!("{p:.4}"));
        let left_out = if r.left_out > 0 {
            format!("  ({} pairs left out: no finite value)", r.left_out)
        } else {
            String::new()
        };
        outln!(
            "  {:<26} {:<20} {:<20} {:<26} {:<20} {:>8} {:>8}{left_out}",
            r.measure,
            side(&r.a),
            side(&r.b),
            difference,
            r.test,
            p(r.p),
            p(r.p_holm)
        );
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let metrics = metrics(&args.metric)?;
    let inputs: Vec<PathBuf> = ["steps.csv", "trials.csv", "manifest.json"]
        .map(|f| args.results.join(f))
        .into();
    if let Some(csv) = &args.csv {
        let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        crate::guard::check_outputs(&[("--csv", csv.as_path())], &inputs)?;
    }
    let results = read_results(&args.results)?;
    // Pairs of one belief model: pooling the models would mix different problems in one test.
    let results = match (&args.model, results.models.as_slice()) {
        (None, []) => results,
        (None, [_]) => results,
        (Some(m), models) if models.contains(m) => results.only_model(m),
        (None, models) => bail!(
            "{} has a model axis: say which belief model to compare with --model (one of {})",
            args.results.display(),
            models.join(", ")
        ),
        (Some(m), []) => bail!(
            "--model {m}: {} has no model axis; leave out --model",
            args.results.display()
        ),
        (Some(m), models) => bail!(
            "--model {m}: not a model of {}; the models are {}",
            args.results.display(),
            models.join(", ")
        ),
    };
    for name in [&args.a, &args.b] {
        if !results.strategies.contains(name) {
            bail!(
                "{}: no strategy {name}; the strategies are {}",
                args.results.display(),
                results.strategies.join(", ")
            );
        }
    }
    if args.a == args.b {
        bail!(
            "{} is compared with itself: give two different strategies",
            args.a
        );
    }
    if let Some(prior) = &args.prior {
        if !results.priors.contains(prior) {
            bail!(
                "--prior {prior}: not a prior of {}; the priors are {}",
                args.results.display(),
                results.priors.join(", ")
            );
        }
    }
    let scope = match &args.lockbox {
        None => Scope::All,
        Some(name) if results.lockboxes.iter().any(|l| &l.name == name) => {
            Scope::Lockbox(name.clone())
        }
        Some(name) => bail!(
            "--lockbox {name}: not a lockbox of {}; the lockboxes are {}",
            args.results.display(),
            results
                .lockboxes
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let rows = comparison_rows(
        &results,
        &scope,
        &args.a,
        &args.b,
        args.prior.as_deref(),
        &metrics,
    );
    if rows.is_empty() {
        bail!(
            "{} and {} have no trials on the same lockbox, prior and trial index in {}",
            args.a,
            args.b,
            args.results.display()
        );
    }
    if let Some(csv) = &args.csv {
        write_atomic(csv, &comparison_csv(&args.a, &args.b, &rows))
            .with_context(|| format!("--csv {}", csv.display()))?;
    }
    outln!(
        "{}: {} vs {}, {}; 95% intervals (Wilson, seeded bootstrap, Student t)",
        args.results.display(),
        args.a,
        args.b,
        match &args.lockbox {
            Some(name) => format!("lockbox {name}"),
            None => "pooled over lockboxes".into(),
        }
    );
    print(&rows, &args.a, &args.b);
    Ok(ExitCode::SUCCESS)
}
