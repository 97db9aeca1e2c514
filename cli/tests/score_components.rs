//! Score components: a script's `fn score` may return `#{ score: …, name: … }`; the `score`
//! entry is maximised, the others go to `decisions.csv`'s `components` column. A plain number
//! keeps the native fast path (the kernel); a map is interpreted, with the same choices.

use std::fs;
use std::path::Path;

use lockbox::belief::prior::Uniform;
use lockbox::belief::BetaPrior;
use lockbox::experiment::results::{decision_rows, TrialKey};
use lockbox::experiment::{TrialRecord, TrialSeeds};
use lockbox::script::{ScriptHost, ScriptStrategy};
use lockbox::sim::DetectionMode;
use lockbox::strategy::{self, Role, Strategy};

mod common;

/// The scalar score: one expression, so the host evaluates it natively.
const SCALAR: &str = "fn score(ctx, j) {\n    ctx.belief.expected_kl(j)\n}\n";

/// The same score with two components, in three lines.
const WITH_PARTS: &str = "fn score(ctx, j) {\n    let kl = ctx.belief.expected_kl(j);\n    #{ score: kl, kl: kl, half: kl / 2.0 }\n}\n";

fn script(dir: &Path, name: &str, text: &str) -> ScriptStrategy {
    let path = dir.join(format!("{name}.rhai"));
    fs::write(&path, text).unwrap();
    ScriptStrategy::load(&path, &ScriptHost::default()).unwrap()
}

fn traced(strategy: &mut dyn Strategy) -> TrialRecord {
    let layout = common::load_layout("robot.toml");
    let setup = common::Setup {
        goals: layout.goals(),
        steps: 20,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: 5,
            strategy: 5,
        },
        trace: true,
        parents: 1,
    };
    common::run_simulated(
        &layout,
        DetectionMode::default(),
        &setup,
        &mut Uniform,
        strategy,
    )
    .unwrap()
}

fn key() -> TrialKey {
    TrialKey {
        lockbox: "robot".into(),
        family: "robot".into(),
        prior: "uniform".into(),
        model: None,
        strategy: "s".into(),
        role: Role::Strategy,
        trial: 0,
    }
}

#[test]
fn a_map_score_writes_its_components_and_chooses_as_the_number_does() {
    let dir = tempfile::tempdir().unwrap();
    let mut scalar = script(dir.path(), "scalar", SCALAR);
    let mut parts = script(dir.path(), "parts", WITH_PARTS);
    assert!(
        scalar.has_kernel(),
        "a scalar one-expression score keeps the fast path"
    );
    assert!(!parts.has_kernel(), "a map score is the interpreter's");

    let a = traced(&mut scalar);
    let b = traced(&mut parts);
    let joints = |r: &TrialRecord| r.rows.iter().map(|row| row.joint).collect::<Vec<_>>();
    assert_eq!(joints(&a), joints(&b));
    assert_eq!(a.decisions, b.decisions);

    let key = key();
    let rows: Vec<_> = decision_rows(&key, &b).collect();
    assert!(
        rows.len() > 20,
        "the trace has scored decisions: {}",
        rows.len()
    );
    for row in &rows {
        // Components in name order: half, then kl; each as every float is written.
        let expected = format!("half={};kl={}", row.score / 2.0, row.score);
        assert_eq!(
            row.components.as_deref(),
            Some(expected.as_str()),
            "{row:?}"
        );
    }
    // The scalar script and a native strategy write no components.
    assert!(decision_rows(&key, &a).all(|r| r.components.is_none()));
    let mut maxce = strategy::native("maxce").unwrap();
    let native = traced(maxce.as_mut());
    assert!(decision_rows(&key, &native).count() > 0);
    assert!(decision_rows(&key, &native).all(|r| r.components.is_none()));
}

#[test]
fn a_map_without_a_score_or_with_a_bad_part_is_refused_with_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "noscore",
            "fn score(ctx, j) { #{ kl: 1.0 } }\n",
            "without a `score` entry",
        ),
        (
            "badpart",
            "fn score(ctx, j) { #{ score: 1.0, kl: \"x\" } }\n",
            "component `kl`",
        ),
        (
            "badname",
            "fn score(ctx, j) { #{ score: 1.0, \"a;b\": 2.0 } }\n",
            "may not be empty",
        ),
    ];
    for (name, text, says) in cases {
        let mut s = script(dir.path(), name, text);
        let layout = common::load_layout("serial-4.toml");
        let setup = common::Setup {
            goals: layout.goals(),
            steps: 10,
            beta: BetaPrior::default(),
            seeds: TrialSeeds {
                sim: 1,
                strategy: 1,
            },
            trace: true,
            parents: 1,
        };
        let err = common::run_simulated(
            &layout,
            DetectionMode::default(),
            &setup,
            &mut Uniform,
            &mut s,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains(says), "{name}: {err}");
        assert!(err.contains(&format!("{name}.rhai")), "{name}: {err}");
    }
}
