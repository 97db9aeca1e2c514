//! `lockbox design FILE`: which boxes, starts and numbers of actions tell the generating models
//! apart (docs/fitting.md, "Planning an experiment"). `--shard I/N` runs one shard of the search;
//! `--merge` validates from the shards' searches, giving the folder an unsharded run gives.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use lockbox::design::output::{self, read_search};
use lockbox::design::{ranking, search, validate, Origin, SearchRow, Study};
use lockbox_reports::design_page;
use lockbox_results::manifest::{Manifest, Shard};

use crate::guard;
use crate::script_options::ScriptOptions;

/// Rank candidate designs (boxes, starts, actions) by how well they tell models apart.
#[derive(clap::Args)]
pub struct Args {
    /// The design file (scripts/design.toml; docs/fitting.md, "Planning an experiment").
    file: PathBuf,
    /// The results folder (default: out/<the file's stem>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only shard I of N of the search (0-based), into <out>/shard-I-of-N/.
    #[arg(long, value_parser = Shard::parse, conflicts_with = "merge")]
    shard: Option<Shard>,
    /// Validate from the searches of <out>/shard-*-of-N/ instead of searching again.
    #[arg(long)]
    merge: bool,
    /// The limits of the generators' strategy and prior scripts.
    #[command(flatten)]
    script: ScriptOptions,
}

const FILES: &[&str] = &[
    "designs.csv",
    "confusion.csv",
    "curve.csv",
    "manifest.json",
    "design.html",
];

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let out = match &args.out {
        Some(dir) => dir.clone(),
        None => {
            let stem = args.file.file_stem().unwrap_or_default();
            Path::new("out").join(stem)
        }
    };
    let study = Study::load(&args.file, &args.script.host())?;
    if let Some(s) = args.shard {
        check_shard_count(&study, s, "--shard")?;
    }
    if !args.merge {
        study.check_search_size(args.shard)?;
    }
    let dir = match args.shard {
        Some(s) => out.join(format!("shard-{}-of-{}", s.index, s.count)),
        None => out.clone(),
    };
    check_outputs(&args, &study, &dir)?;
    let k = study.generators.len();
    errln!(
        "design: {} designs ({} from files), {k} generators × {} search subjects × {} actions; \
         validation {} subjects per generator, {} candidates",
        study.designs.len(),
        study
            .designs
            .iter()
            .filter(|d| matches!(d.origin, Origin::File(_)))
            .count(),
        study.search_subjects,
        study.actions,
        study.subjects,
        study.candidates.len()
    );
    let started = Instant::now();
    let progress = |stage: &str, done: usize, total: usize| {
        let every = (total / 20).max(1);
        if done.is_multiple_of(every) || done == total {
            errln!(
                "  {stage}: {done}/{total} subjects ({:.0} s)",
                started.elapsed().as_secs_f64()
            );
        }
    };
    if let Some(shard) = args.shard {
        let rows = search(&study, Some(shard), &progress)?;
        let seconds = started.elapsed().as_secs_f64();
        lockbox::fit::output::create_dir(&dir)?;
        lockbox::fit::output::retract_manifest(&dir, None)?;
        output::write(&dir, "search.csv", &output::search_csv(&rows))?;
        let manifest = output::manifest(&study, &[], None, Some(shard), seconds);
        output::write(&dir, "manifest.json", &Manifest::Design(manifest).to_json())?;
        errln!(
            "shard {}/{}: {} designs searched in {seconds:.1} s; wrote {}",
            shard.index,
            shard.count,
            rows.len(),
            dir.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let rows = if args.merge {
        merged_search(&study, &out)?
    } else {
        search(&study, None, &progress)?
    };
    let order = ranking(&rows);
    let validation = validate(&study, &order, &progress)?;
    let seconds = started.elapsed().as_secs_f64();
    lockbox::fit::output::create_dir(&dir)?;
    lockbox::fit::output::retract_manifest(&dir, Some("design.html"))?;
    output::write(
        &dir,
        "designs.csv",
        &output::designs_csv(&study, &rows, &order, &validation),
    )?;
    output::write(
        &dir,
        "confusion.csv",
        &output::confusion_csv(&study, &validation),
    )?;
    output::write(&dir, "curve.csv", &output::curve_csv(&study, &validation))?;
    output::write_boxes(&dir, &study, &validation)?;
    let manifest = output::manifest(&study, &order, Some(&validation), None, seconds);
    output::write(&dir, "manifest.json", &Manifest::Design(manifest).to_json())?;
    let page = design_page::write(&dir)?;
    for &d in &validation.designs {
        let Some(v) = validation.at(d, study.actions) else {
            continue;
        };
        let rank = order.iter().position(|&o| o == d).unwrap_or(0) + 1;
        errln!(
            "{:>4}  {:<24} held-out recovery {}/{} ({:.0} %, 95% {:.0}–{:.0} %)",
            rank,
            study.designs[d].name,
            v.correct,
            v.subjects,
            100.0 * v.recovery.value,
            100.0 * v.recovery.lo,
            100.0 * v.recovery.hi
        );
    }
    errln!(
        "{} designs in {seconds:.1} s; wrote {} and {}",
        study.designs.len(),
        dir.display(),
        page.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Refuses an `--out` that holds another command's results or names an input.
fn check_outputs(args: &Args, study: &Study, dir: &Path) -> anyhow::Result<()> {
    guard::check_folder("--out", dir, guard::Kind::Design)?;
    let mut inputs: Vec<PathBuf> = vec![args.file.clone()];
    let base = args.file.parent().unwrap_or(Path::new(""));
    for d in &study.designs {
        if let Origin::File(path) = &d.origin {
            inputs.push(base.join(path));
        }
    }
    let names: &[&str] = if args.shard.is_some() {
        &["search.csv", "manifest.json"]
    } else {
        FILES
    };
    let mut written: Vec<PathBuf> = names.iter().map(|f| dir.join(f)).collect();
    if args.shard.is_none() {
        if dir.join("search.csv").is_file() {
            bail!(
                "--out {}: the folder holds one shard's search (search.csv), which this run \
                 would leave beside results it does not belong to: give the folder above it \
                 (with --merge to validate from its shards) or another --out",
                dir.display()
            );
        }
        // The validated generated boxes are saved as boxes/NAME.toml: none may be an input.
        for d in &study.designs {
            let path = dir.join("boxes").join(format!("{}.toml", d.layout.name()));
            // A box from several starts is saved once.
            if d.toml.is_some() && !written.contains(&path) {
                written.push(path);
            }
        }
    }
    let outputs: Vec<(&str, &Path)> = written.iter().map(|w| ("--out", w.as_path())).collect();
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    guard::check_outputs(&outputs, &inputs)
}

/// Refuses a shard count above the designs' (`given` names where it came from): a shard would
/// search nothing, and a merge would look for that many folders.
fn check_shard_count(study: &Study, shard: Shard, given: &str) -> anyhow::Result<()> {
    if shard.count > study.designs.len() {
        bail!(
            "{given}: shard {}/{} of {} designs: with more shards than designs some would \
             search nothing; give N ≤ {}",
            shard.index,
            shard.count,
            study.designs.len(),
            study.designs.len()
        );
    }
    Ok(())
}

/// The shard a folder's name `shard-I-of-N` gives, or `None` for another name.
fn shard_of_name(name: &str) -> Option<Shard> {
    let (i, n) = name.strip_prefix("shard-")?.split_once("-of-")?;
    let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
    if !digits(i) || !digits(n) {
        return None;
    }
    Shard::parse(&format!("{i}/{n}")).ok()
}

/// The search rows of every design, read from the shard folders under `out`: all of one study
/// (by its hash), every shard of one count present once, each holding the designs it owns and
/// nothing else, every number as a search writes it.
fn merged_search(study: &Study, out: &Path) -> anyhow::Result<Vec<SearchRow>> {
    let mut shards: Vec<(Shard, PathBuf)> = Vec::new();
    let entries = std::fs::read_dir(out)
        .with_context(|| format!("--merge: cannot read the folder {}", out.display()))?;
    for entry in entries {
        let path = entry?.path();
        let Some(named) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(shard_of_name)
        else {
            continue;
        };
        if !path.is_dir() {
            continue;
        }
        let manifest_path = path.join("manifest.json");
        let text = std::fs::read_to_string(&manifest_path).with_context(|| {
            format!(
                "--merge: cannot read {} (a shard that did not finish has none): rerun that \
                 shard",
                manifest_path.display()
            )
        })?;
        let manifest = Manifest::from_json(&text)
            .map_err(|e| anyhow::anyhow!("{}: {e}", manifest_path.display()))?;
        let Manifest::Design(m) = manifest else {
            bail!(
                "--merge: {} is not a design study's shard",
                manifest_path.display()
            );
        };
        if m.design_hash != study.hash {
            bail!(
                "--merge: {} holds a search of another design file (or of other layouts): its \
                 hash differs from {}'s; rerun that shard",
                path.display(),
                study.source
            );
        }
        let Some(shard) = m.shard else {
            bail!("--merge: {} is not a shard", path.display());
        };
        if shard != named {
            bail!(
                "--merge: {} holds shard {}/{} by its manifest, not the {}/{} of its name; a \
                 shard folder is named by the run that wrote it: rerun that shard",
                path.display(),
                shard.index,
                shard.count,
                named.index,
                named.count
            );
        }
        check_shard_count(study, shard, &format!("--merge: {}", path.display()))?;
        shards.push((shard, path));
    }
    if shards.is_empty() {
        bail!(
            "--merge: no shard folders (shard-I-of-N) in {}: run `lockbox design FILE --shard \
             I/N` for every I first",
            out.display()
        );
    }
    shards.sort_by_key(|(s, _)| (s.count, s.index));
    let mut counts: Vec<usize> = shards.iter().map(|(s, _)| s.count).collect();
    counts.dedup();
    if counts.len() > 1 {
        let counts: Vec<String> = counts.iter().map(|n| format!("of {n}")).collect();
        bail!(
            "--merge: {} holds shards of different counts ({}); keep the folders of one \
             --shard I/N",
            out.display(),
            counts.join(", ")
        );
    }
    let count = counts[0];
    let missing: Vec<String> = (0..count)
        .filter(|i| !shards.iter().any(|(s, _)| s.index == *i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "--merge: shards {} are missing from {}; run them first",
            missing.join(", "),
            out.display()
        );
    }
    let subjects = study.generators.len() * study.search_subjects;
    let most_bits = (study.generators.len() as f64).log2() + 1e-9;
    let mut by_name: Vec<Option<SearchRow>> = vec![None; study.designs.len()];
    for (shard, path) in &shards {
        let file = path.join("search.csv");
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("--merge: cannot read {}", file.display()))?;
        for row in read_search(&text, &file.display().to_string())? {
            let Some(d) = study.designs.iter().position(|d| d.name == row.design) else {
                bail!(
                    "--merge: {} holds design {}, which the file does not define",
                    file.display(),
                    row.design
                );
            };
            if !shard.owns(d) {
                bail!(
                    "--merge: {} holds design {}, which shard {}/{} does not search (its file \
                     was copied from another shard?): rerun that shard",
                    file.display(),
                    row.design,
                    shard.index,
                    shard.count
                );
            }
            if row.score.subjects != subjects {
                bail!(
                    "--merge: {}: design {} was searched on {} subjects, not the {} generators \
                     × {} search_subjects = {subjects} of the file: rerun that shard",
                    file.display(),
                    row.design,
                    row.score.subjects,
                    study.generators.len(),
                    study.search_subjects
                );
            }
            if row.score.information.value > most_bits {
                bail!(
                    "--merge: {}: design {} has information_bits = {}, more than the log₂ {} \
                     = {most_bits:.3} bits {} generators can carry: rerun that shard",
                    file.display(),
                    row.design,
                    row.score.information.value,
                    study.generators.len(),
                    study.generators.len()
                );
            }
            if by_name[d].replace(row).is_some() {
                bail!(
                    "--merge: design {} appears twice in {}",
                    study.designs[d].name,
                    file.display()
                );
            }
        }
    }
    by_name
        .into_iter()
        .enumerate()
        .map(|(d, row)| {
            row.ok_or_else(|| {
                anyhow::anyhow!(
                    "--merge: no shard holds design {} (a shard's search.csv lost rows?); \
                     rerun its shard",
                    study.designs[d].name
                )
            })
        })
        .collect()
}
