//! `lockbox validate FILE...`: check layout files, one line per file.

use std::path::PathBuf;
use std::process::ExitCode;

use lockbox::layout::Layout;

/// Check lockbox layout files; exits 1 when any is invalid. `lockbox draw FILE…` draws them.
#[derive(clap::Args)]
pub struct Args {
    /// Layout files (`*.toml`) to check.
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

/// Configurations `validate` visits to decide whether a box can be opened.
const REACH_BUDGET: usize = 1 << 20;

/// Prints `path: ok: N joints, M rules`, a warning for a box whose goal can never be opened, or
/// the error for each file.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut all_valid = true;
    for path in &args.files {
        match Layout::load(path) {
            Ok(layout) => {
                let summary = format!(
                    "{}, {}",
                    count(layout.n_joints(), "joint"),
                    count(layout.rules().len(), "rule")
                );
                match openable(&layout) {
                    Ok(()) => outln!("{}: ok: {summary}", path.display()),
                    Err(warning) => outln!("{}: warning: {summary}; {warning}", path.display()),
                }
            }
            Err(err) => {
                all_valid = false;
                outln!("{err}");
            }
        }
    }
    if all_valid {
        // On stderr: stdout stays one line per file.
        errln!("to see a layout as a graph of who locks whom: lockbox draw FILE… (→ out/draw/)");
    }
    Ok(if all_valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Whether every goal can be opened from the start; if not, why, in words.
fn openable(layout: &Layout) -> Result<(), String> {
    let Some(reach) = layout.truth().reach(REACH_BUDGET) else {
        return Err(format!(
            "whether the goal can be opened was not checked: more than {REACH_BUDGET} \
             configurations are reachable"
        ));
    };
    let shut = reach.unopenable_goals(layout.goals());
    if shut.is_empty() {
        return Ok(());
    }
    let names = |joints: &mut dyn Iterator<Item = usize>| -> String {
        joints
            .map(|j| format!("\"{}\"", layout.joints()[j].info.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let stuck = names(&mut (0..layout.n_joints()).filter(|&j| !reach.movable[j]));
    Err(format!(
        "the box can never be opened: no sequence of actions opens goal {} (joints that can \
         never move: {stuck}); look for a lock cycle among their rules, or a rule whose interval \
         covers its locker's whole range",
        names(&mut shut.into_iter())
    ))
}

fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
