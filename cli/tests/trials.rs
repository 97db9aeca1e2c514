//! End-to-end trials on the shipped layouts: the oracle's bound, seeding, and `lockbox run`.

use std::collections::{HashSet, VecDeque};
use std::process::Command;

use lockbox::belief::prior::Uniform;
use lockbox::belief::BetaPrior;
use lockbox::experiment::{run_trial, TrialRecord, TrialSeeds, TrialSetup};
use lockbox::layout::Layout;
use lockbox::strategy;

mod common;
use common::repo;

fn shipped_layouts() -> Vec<Layout> {
    let layouts = common::shipped_layouts();
    assert_eq!(layouts.len(), 19);
    layouts
}

/// Minimum number of actions that opens every goal, by a breadth-first search written here from
/// the layout's rules and joint limits (independent of the engine's `Truth` and oracle).
fn minimum_opening(layout: &Layout) -> usize {
    let joints = layout.joints();
    let at_limit = |k: usize, open_bits: u64| {
        if open_bits >> k & 1 == 1 {
            joints[k].open_limit()
        } else {
            joints[k].closed_limit()
        }
    };
    let locked = |j: usize, bits: u64| {
        layout
            .rules()
            .iter()
            .any(|r| r.target == j && r.probability >= 0.5 && r.covers(at_limit(r.locker, bits)))
    };
    let goals: u64 = layout.goals().iter().map(|&g| 1u64 << g).sum();
    let start = layout.initial_config().0;
    let mut seen = HashSet::from([(start, start & goals)]);
    let mut queue = VecDeque::from([(start, start & goals, 0usize)]);
    while let Some((bits, opened, depth)) = queue.pop_front() {
        if opened == goals {
            return depth;
        }
        for j in 0..joints.len() {
            if !locked(j, bits) {
                let next = bits ^ (1 << j);
                let state = (next, opened | (next & goals));
                if seen.insert(state) {
                    queue.push_back((state.0, state.1, depth + 1));
                }
            }
        }
    }
    panic!("{} cannot be opened", layout.name());
}

fn trial(layout: &Layout, name: &str, seed: u64, steps: usize) -> TrialRecord {
    let setup = TrialSetup {
        layout,
        steps,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: seed,
            strategy: seed,
        },
        trace: false,
    };
    let mut s = strategy::native(name, &layout.truth()).unwrap();
    run_trial(&setup, &mut Uniform, s.as_mut()).unwrap()
}

#[test]
fn oracle_opens_every_shipped_layout_in_the_minimum_number_of_actions() {
    for layout in shipped_layouts() {
        let minimum = minimum_opening(&layout);
        let record = trial(&layout, "oracle", 1, 30);
        assert_eq!(record.steps_to_open, Some(minimum), "{}", layout.name());
        // Chains need one action per joint from the closed start; opened-one saves the first.
        if layout.name().starts_with("serial")
            || layout.name().starts_with("zigzag")
            || layout.name().starts_with("ngram")
        {
            let expected = layout.n_joints() - usize::from(layout.name().ends_with("opened-one"));
            assert_eq!(minimum, expected, "{}", layout.name());
        }
    }
}

#[test]
fn same_seed_same_trajectory_different_seed_different() {
    let layout = Layout::load(&repo().join("lockboxes/robot.toml")).unwrap();
    for name in strategy::NATIVE_STRATEGIES {
        let a = trial(&layout, name, 11, 30);
        assert_eq!(a, trial(&layout, name, 11, 30), "{name}");
    }
    let joints = |r: &TrialRecord| r.rows.iter().map(|row| row.joint).collect::<Vec<_>>();
    assert_ne!(
        joints(&trial(&layout, "random", 11, 30)),
        joints(&trial(&layout, "random", 12, 30))
    );
    assert_ne!(
        joints(&trial(&layout, "maxce", 11, 30)),
        joints(&trial(&layout, "maxce", 12, 30))
    );
}

#[test]
fn every_native_strategy_runs_on_every_shipped_layout_with_sane_metrics() {
    for layout in shipped_layouts() {
        for name in strategy::NATIVE_STRATEGIES {
            let record = trial(&layout, name, 3, 15);
            assert_eq!(record.rows.len(), 16);
            for row in &record.rows {
                let m = row.metrics;
                let n = layout.n_joints() as f64;
                assert!(
                    m.kl_truth >= -1e-12 && m.entropy >= -1e-12,
                    "{name} on {}: {m:?}",
                    layout.name()
                );
                assert!(
                    (0.0..=n + 1e-9).contains(&m.correct)
                        && (0.0..=n + 1e-9).contains(&m.classified)
                );
            }
            // Every joint open implies the goal open: solved no later than not_opened hits 0.
            if let Some(all_open) = record.rows.iter().position(|r| r.metrics.not_opened == 0) {
                assert!(
                    record.steps_to_open.is_some_and(|t| t <= all_open),
                    "{name} on {}",
                    layout.name()
                );
            }
        }
    }
}

#[test]
fn lockbox_run_prints_steps_and_writes_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("run.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args([
            "run",
            "--lockbox",
            repo().join("lockboxes/serial-4.toml").to_str().unwrap(),
            "--strategy",
            "oracle",
            "--prior",
            "adversarial",
            "--steps",
            "6",
            "--seed",
            "4",
            "--csv",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("kl_truth") && stdout.contains("solved: true, opened at step 4"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 7);
    assert!(text.starts_with("lockbox,family,prior,strategy,trial,seed,step,joint,observed"));

    let bad = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args([
            "run",
            "--lockbox",
            repo().join("lockboxes/serial-4.toml").to_str().unwrap(),
            "--strategy",
            "maxcee",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("unknown strategy \"maxcee\"") && stderr.contains("maxce2_full"),
        "{stderr}"
    );
}
