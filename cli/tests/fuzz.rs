//! Property tests over hostile input: random edits of shipped sweep files, strategy and prior
//! scripts, and layouts, driven through the library and the `lockbox` binary (`validate`,
//! `run`, `sweep`). Each case must end — an answer or a clear error — without a panic, within
//! the script limits, and without leaving a half-written results folder.
//!
//! The case counts are fixed so that the whole file takes a bounded time in CI (see the README
//! for the figure); `PROPTEST_CASES` raises them for a longer hunt.

use std::fs;
use std::path::Path;
use std::process::Command;

use lockbox::belief::prior::Uniform;
use lockbox::belief::BetaPrior;
use lockbox::experiment::{run_sweep, RunOptions, Sweep, TrialSeeds};
use lockbox::layout::Layout;
use lockbox::resolve;
use lockbox::script::{ScriptHost, ScriptLimits};
use lockbox::sim::DetectionMode;
use proptest::prelude::*;

mod common;
use common::repo;

/// Values that tend to break parsers and arithmetic.
const NASTY: &[&str] = &[
    "-1",
    "0",
    "1",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "9223372036854775807",
    "18446744073709551616",
    "0.5",
    "\"\"",
    "[]",
    "{}",
    "\"x\"",
    "true",
    "()",
    "[0, 0, 0, 0]",
    "\"../../etc/passwd\"",
    "\"*\"",
    "1000000000000",
    "-0",
];

/// One edit of a text: replace a number, delete or duplicate a line, or insert a snippet.
#[derive(Clone, Debug)]
enum Edit {
    Number(usize, usize),
    DeleteLine(usize),
    DuplicateLine(usize),
    Insert(usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0..NASTY.len()).prop_map(|(at, v)| Edit::Number(at, v)),
        any::<usize>().prop_map(Edit::DeleteLine),
        any::<usize>().prop_map(Edit::DuplicateLine),
        (any::<usize>(), "[a-z_ ()\\[\\]{}=;.,\"0-9+*/<>!-]{0,12}")
            .prop_map(|(at, s)| Edit::Insert(at, s)),
    ]
}

/// `text` with `edits` applied in order.
fn apply(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for e in edits {
        if lines.is_empty() {
            break;
        }
        match e {
            Edit::Number(at, v) => {
                // The at-th run of digits in the text, replaced.
                let joined = lines.join("\n");
                let runs: Vec<(usize, usize)> = digit_runs(&joined);
                if let Some(&(a, b)) = runs.get(at % runs.len().max(1)) {
                    let replaced = format!("{}{}{}", &joined[..a], NASTY[*v], &joined[b..]);
                    lines = replaced.lines().map(str::to_string).collect();
                }
            }
            Edit::DeleteLine(at) => {
                let i = at % lines.len();
                lines.remove(i);
            }
            Edit::DuplicateLine(at) => {
                let i = at % lines.len();
                let line = lines[i].clone();
                lines.insert(i, line);
            }
            Edit::Insert(at, s) => {
                let i = at % lines.len();
                let line = &mut lines[i];
                let cut = (at / 7) % (line.len() + 1);
                let cut = (0..=cut)
                    .rev()
                    .find(|&c| line.is_char_boundary(c))
                    .unwrap_or(0);
                line.insert_str(cut, s);
            }
        }
    }
    lines.join("\n") + "\n"
}

fn digit_runs(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut runs = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            runs.push((start, i));
        } else {
            i += 1;
        }
    }
    runs
}

/// A small sweep over two shipped layouts, written with absolute paths, to be edited.
fn base_sweep() -> String {
    let layout = |f: &str| repo().join("lockboxes").join(f).display().to_string();
    let script = |f: &str| repo().join("strategies").join(f).display().to_string();
    format!(
        "name = \"fuzz\"\nlockboxes = [{:?}, {:?}]\npriors = [\"uniform\", \"adversarial\"]\n\
         strategies = [\"random\", \"maxce\", \"oracle\", {:?}]\ntrials = 2\nsteps = 6\nseed = 3\n\
         alpha = 0.1\nmax_operations = 200000\ndetection = \"force\"\n",
        layout("serial-4.toml"),
        layout("robot.toml"),
        script("infogain.rhai"),
    )
}

/// Limits small enough that every runaway script stops within milliseconds.
fn tight_limits() -> ScriptLimits {
    ScriptLimits {
        max_operations: 200_000,
        ..ScriptLimits::default()
    }
}

/// No results file is half-written: every `trials.csv` row names a trial whose `steps.csv` rows
/// are all there, and no temporary is left.
fn assert_whole(dir: &Path, steps: usize) -> Result<(), TestCaseError> {
    if !dir.exists() {
        return Ok(());
    }
    for entry in fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        prop_assert!(!name.ends_with(".tmp"), "temporary left: {}", name);
    }
    let (Ok(trials), Ok(step_rows)) = (
        fs::read_to_string(dir.join("trials.csv")),
        fs::read_to_string(dir.join("steps.csv")),
    ) else {
        return Ok(());
    };
    let done = trials.lines().skip(1).filter(|l| l.ends_with(',')).count();
    prop_assert_eq!(step_rows.lines().count() - 1, done * (steps + 1));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Edited sweep files are refused with `file:line` or run to whole results.
    #[test]
    fn edited_sweeps_are_refused_or_run_whole(edits in prop::collection::vec(edit(), 1..4)) {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("fuzz.toml");
        let text = apply(&base_sweep(), &edits);
        fs::write(&path, &text).unwrap();
        match Sweep::load(&path) {
            Err(err) => {
                let shown = err.to_string();
                prop_assert!(shown.contains("fuzz.toml"), "{}", shown);
            }
            Ok(sweep) => {
                let out = tmp.path().join("out");
                let options = RunOptions { out_dir: out.clone(), threads: 2, shard: None, trace: true, trace_belief: false };
                let small = sweep.total_trials() <= 400 && sweep.steps <= 200;
                if small {
                    let _ = run_sweep(&sweep, &options, &|_| {});
                    assert_whole(&out, sweep.steps)?;
                }
            }
        }
    }

    /// Edited strategy scripts load with a positioned error or run a trial to an answer or an
    /// error, within the operations limit.
    #[test]
    fn edited_strategy_scripts_never_panic(
        which in 0usize..6,
        edits in prop::collection::vec(edit(), 1..4),
        seed in 0u64..1000,
    ) {
        let names = ["maxce", "maxce2_full", "expert", "thompson", "expectimax", "minent"];
        let original = fs::read_to_string(repo().join(format!("strategies/{}.rhai", names[which]))).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join(format!("edited-{}.rhai", names[which]));
        fs::write(&path, apply(&original, &edits)).unwrap();
        let layout = common::load_layout("robot.toml");
        let truth = layout.truth();
        if let Ok(mut policy) = resolve::policy(path.to_str().unwrap(), Some(&truth), &ScriptHost::new(tight_limits())) {
            let setup = common::Setup {
                goals: layout.goals(),
                steps: 6,
                beta: BetaPrior::default(),
                seeds: TrialSeeds { sim: seed, strategy: seed },
                trace: true,
                parents: 1,
            };
            let result = common::run_simulated(&layout, DetectionMode::default(), &setup, &mut Uniform, policy.strategy.as_mut());
            if let Err(err) = result {
                let shown = err.to_string();
                prop_assert!(shown.contains("step"), "{}", shown);
            }
        }
    }

    /// Edited prior scripts are refused with a message naming the prior, or give a belief.
    #[test]
    fn edited_prior_scripts_never_panic(which in 0usize..3, edits in prop::collection::vec(edit(), 1..4)) {
        let names = ["uniform", "adversarial", "proximity"];
        let original = fs::read_to_string(repo().join(format!("strategies/priors/{}.rhai", names[which]))).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join(format!("edited-{}.rhai", names[which]));
        fs::write(&path, apply(&original, &edits)).unwrap();
        let layout = common::load_layout("serial-4.toml");
        if let Ok(mut prior) = resolve::prior_in(path.to_str().unwrap(), &ScriptHost::new(tight_limits())) {
            let mut maxce = resolve::policy("maxce", None, &ScriptHost::new(tight_limits())).unwrap();
            let setup = common::Setup {
                goals: layout.goals(),
                steps: 3,
                beta: BetaPrior::default(),
                seeds: TrialSeeds { sim: 1, strategy: 1 },
                trace: false,
                parents: 1,
            };
            let _ = common::run_simulated(&layout, DetectionMode::default(), &setup, prior.as_mut(), maxce.strategy.as_mut());
        }
    }
}

proptest! {
    // Each case starts the binary three times: fewer cases.
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Through the binary: `validate`, `run` and `sweep` on edited files exit 0, 1 or 2 with a
    /// message, never with a panic (exit 101).
    #[test]
    fn the_binary_never_panics_on_edited_files(
        layout_edits in prop::collection::vec(edit(), 1..4),
        sweep_edits in prop::collection::vec(edit(), 1..3),
        which in 0usize..23,
    ) {
        let files = common::shipped_layout_files();
        let tmp = tempfile::tempdir().unwrap();
        let layout = tmp.path().join("edited.toml");
        fs::write(&layout, apply(&fs::read_to_string(&files[which]).unwrap(), &layout_edits)).unwrap();
        let sweep = tmp.path().join("fuzz.toml");
        fs::write(&sweep, apply(&base_sweep(), &sweep_edits)).unwrap();
        let out = tmp.path().join("out");
        let runs = [
            vec!["validate".to_string(), layout.display().to_string()],
            vec!["run".into(), "--lockbox".into(), layout.display().to_string(), "--strategy".into(), "maxce2".into(), "--steps".into(), "5".into()],
            vec!["sweep".into(), sweep.display().to_string(), "--out".into(), out.display().to_string(), "--threads".into(), "2".into()],
        ];
        for args in &runs {
            let ran = Command::new(env!("CARGO_BIN_EXE_lockbox")).args(args).output().unwrap();
            let stderr = String::from_utf8_lossy(&ran.stderr);
            prop_assert!(matches!(ran.status.code(), Some(0..=2)), "{:?}: {:?}\n{}", args, ran.status, stderr);
            prop_assert!(!stderr.contains("panicked"), "{:?}\n{}", args, stderr);
        }
        if let Ok(parsed) = Layout::load(&layout) {
            prop_assert!(parsed.n_joints() >= 1);
        }
        if let Ok(parsed) = Sweep::load(&sweep) {
            assert_whole(&out, parsed.steps)?;
        }
    }
}

#[test]
fn edits_do_what_they_say() {
    let text = "a = 1\nb = 22\n";
    assert_eq!(apply(text, &[Edit::Number(1, 0)]), "a = 1\nb = -1\n");
    assert_eq!(apply(text, &[Edit::DeleteLine(0)]), "b = 22\n");
    assert_eq!(
        apply(text, &[Edit::DuplicateLine(1)]),
        "a = 1\nb = 22\nb = 22\n"
    );
    assert_eq!(
        apply(text, &[Edit::Insert(0, "x".into())]),
        "xa = 1\nb = 22\n"
    );
}
