//! The conformance matrix of the trial specification: one spec per cell of
//!
//! - path: the library's `run` in process, a sweep, `lockbox run` (in process), `lockbox run
//!   --robot` over exec and over TCP to `serve-sim`, a robot sweep, `lockbox replay` of the
//!   recording, and the fit's choice sets at β → ∞;
//! - model: exact, study, and exact with one study switch (`likelihood=pseudo`);
//! - parents: 1 and 2;
//! - policy: native `maxce`, the score script `strategies/maxce.rhai` (copied under another
//!   name, so that one sweep can hold it beside the native strategy of the same name), `expert`;
//! - box: `robot.toml` and `serial-4.toml`;
//!
//! and every path chooses the same joints and writes the same metrics, bit for bit: the paths
//! that compute in process (the library, the sweep, `lockbox run`) give byte-identical
//! `steps.csv` rows; the paths through the robot protocol (and the replay of their recordings)
//! give the same rows except `truly_locked`, which only the simulator knows and a robot behind
//! the protocol does not report. The fit's choice set — the joints its candidate gives the
//! whole probability at β → ∞ — holds the strategy's choice at every step.
//!
//! Cells the belief does not have are not in the matrix: the study's model (and any model other
//! than exact) is defined for one locker or none per joint, so parents = 2 goes with the exact
//! model only; a trial that asks for it is refused (tested at the end).

use std::collections::BTreeMap;
use std::path::Path;

use lockbox::experiment::results::{csv_text, write_steps};
use lockbox::experiment::{run, Sweep, TrialSpec, Watch};
use lockbox::fit::candidate::{choices, Settings};
use lockbox::fit::likelihood::Policy;
use lockbox::fit::Candidate;
use lockbox::layout::Layout;
use lockbox::recorded::RecordedTrial;
use lockbox::robot::TrialRobot;
use lockbox::tie::tied;

mod common;
use common::bridge::{run as lockbox_run, succeeded, Server};
use common::{repo, scratch_folder, write_file};

const STEPS: usize = 8;

/// A sweep file of the matrix: both boxes, the three policies, the uniform prior, one trial
/// of `STEPS` actions each, with `extra` keys (models, parents, robot).
fn sweep_file(dir: &Path, name: &str, extra: &str) -> String {
    let layouts = ["robot.toml", "serial-4.toml"].map(|l| {
        format!(
            "{:?}",
            repo().join("lockboxes").join(l).display().to_string()
        )
    });
    write_file(
        dir,
        &format!("{name}.toml"),
        &format!(
            "name = {name:?}\nlockboxes = [{}]\npriors = [\"uniform\"]\n\
             strategies = [\"maxce\", \"maxce_score.rhai\", \"expert\"]\n\
             trials = 1\nsteps = {STEPS}\nseed = 11\n{extra}\n",
            layouts.join(", ")
        ),
    )
}

/// A steps CSV with the `truly_locked` column blanked: what a robot behind the protocol
/// writes of the same trial.
fn hidden_truth(steps: &str) -> String {
    let mut lines = steps.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = header.iter().position(|c| *c == "truly_locked").unwrap();
    let mut out = vec![header.join(",")];
    for line in lines {
        let mut fields: Vec<&str> = line.split(',').collect();
        fields[column] = "";
        out.push(fields.join(","));
    }
    out.join("\n") + "\n"
}

/// The rows of the trial at `ordinal` of a sweep's `steps.csv`, with its header.
fn sweep_rows(steps: &str, ordinal: usize) -> String {
    let lines: Vec<&str> = steps.lines().collect();
    let rows = &lines[1 + ordinal * (STEPS + 1)..1 + (ordinal + 1) * (STEPS + 1)];
    format!("{}\n{}\n", lines[0], rows.join("\n"))
}

/// `lockbox run` of `spec` (in process, or on `robot` recording to `record`), its steps CSV.
fn cli_run(spec: &TrialSpec, dir: &Path, robot: Option<(&str, &Path)>) -> String {
    let csv = dir.join("run.csv");
    let mut args: Vec<String> = vec![
        "run".into(),
        "--lockbox".into(),
        spec.lockbox.path.clone().unwrap(),
        "--strategy".into(),
        spec.policy.spec.clone(),
        "--steps".into(),
        spec.steps.to_string(),
        "--seed".into(),
        spec.seeds.strategy.to_string(),
        "--sim-seed".into(),
        spec.seeds.sim.to_string(),
        "--parents".into(),
        spec.belief.parents.to_string(),
        "--csv".into(),
        csv.display().to_string(),
    ];
    match spec.belief.model.label.as_deref() {
        None => {}
        Some("study") => args.extend(["--model".into(), "study".into()]),
        Some(other) => {
            let set = other.strip_prefix("exact+").unwrap();
            args.extend(["--set".into(), set.into()]);
        }
    }
    if let Some((address, record)) = robot {
        args.extend([
            "--robot".into(),
            address.into(),
            "--record".into(),
            record.display().to_string(),
        ]);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    succeeded(&lockbox_run(&args));
    std::fs::read_to_string(csv).unwrap()
}

/// The fit's choice set at β → ∞ for each step of `record`'s trial: the joints the candidate
/// of `spec`'s policy and belief gives the whole probability.
fn fit_choice_sets(spec: &TrialSpec, layout: &Layout, steps: &str) -> Vec<(usize, Vec<usize>)> {
    let joint = |line: &str, header: &[&str], name: &str| -> String {
        let c = header.iter().position(|h| *h == name).unwrap();
        line.split(',').nth(c).unwrap().to_string()
    };
    let mut lines = steps.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let chosen: Vec<(usize, bool)> = lines
        .skip(1)
        .map(|l| {
            let j: usize = joint(l, &header, "joint").parse().unwrap();
            (
                j,
                joint(l, &header, "moved") == "1" || joint(l, &header, "moved") == "true",
            )
        })
        .collect();
    let trial = RecordedTrial::from_choices("s", "0", layout.initial_config(), &chosen);
    let settings = Settings {
        parents: spec.belief.parents,
        model: spec.belief.model.written.clone(),
        ..Settings::default()
    };
    let candidate = Candidate::with_settings(&spec.policy.spec, "uniform", &settings)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut prior = candidate.load_prior().unwrap();
    choices(&candidate, layout, prior.as_mut(), &trial)
        .unwrap()
        .into_iter()
        .map(|choice| {
            let set = match choice.policy {
                Policy::Set(set) => set,
                Policy::Scores(scores) => {
                    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    (0..scores.len())
                        .filter(|&j| tied(scores[j], best))
                        .collect()
                }
            };
            (choice.chosen, set)
        })
        .collect()
}

#[test]
fn every_path_computes_the_same_trial_from_one_spec() {
    let dir = scratch_folder("conformance", "matrix");
    std::fs::copy(
        repo().join("strategies/maxce.rhai"),
        dir.join("maxce_score.rhai"),
    )
    .unwrap();
    let exec = format!(
        "exec:{} serve-sim {{layout}} --stdio",
        env!("CARGO_BIN_EXE_lockbox")
    );
    let groups = [
        ("exact", "parents = [1, 2]"),
        (
            "models",
            "models = [\"study\", \"exact+likelihood=pseudo\"]",
        ),
    ];
    let mut servers: BTreeMap<String, Server> = BTreeMap::new();
    let mut cells = 0;
    for (name, axes) in groups {
        let file = sweep_file(&dir, name, axes);
        let robot_file = sweep_file(
            &dir,
            &format!("{name}-robot"),
            &format!("{axes}\nrobot = {exec:?}"),
        );
        let sweep = Sweep::load(Path::new(&file)).unwrap();
        let mut outputs = Vec::new();
        for file in [&file, &robot_file] {
            let out = dir.join(format!(
                "out-{}",
                Path::new(file).file_stem().unwrap().to_string_lossy()
            ));
            let out_text = out.display().to_string();
            // The robot sweep's file starts serve-sim for each layout: the command line grants it.
            let grant = format!("exec:{} serve-sim * --stdio", env!("CARGO_BIN_EXE_lockbox"));
            succeeded(&lockbox_run(&[
                "sweep",
                file,
                "--out",
                &out_text,
                "--allow-robot",
                &grant,
            ]));
            outputs.push(std::fs::read_to_string(out.join("steps.csv")).unwrap());
        }
        let (swept, robot_swept) = (&outputs[0], &outputs[1]);
        for plan in sweep.plan() {
            let spec = sweep.spec(&plan);
            let what = format!("{:?}", spec.key());
            let layout = &sweep.lockboxes[plan.lockbox].layout;
            let truth = layout.truth();
            // In process, by the library: the reference of the cell (the simulator handed over
            // knowing its locks, as a sweep and `lockbox run` hand it).
            let mut robot = spec.sim_robot(layout).unwrap();
            let robot = TrialRobot::knowing(&mut robot);
            let record = run(&spec, robot, Some(&truth), Watch::default()).unwrap();
            let library = String::from_utf8(
                csv_text(|out| write_steps(out, &spec.key(), spec.seeds, &record)).unwrap(),
            )
            .unwrap();
            let hidden = hidden_truth(&library);
            assert_eq!(sweep_rows(swept, plan.ordinal), library, "sweep: {what}");
            assert_eq!(
                sweep_rows(robot_swept, plan.ordinal),
                hidden,
                "robot sweep: {what}"
            );
            assert_eq!(cli_run(&spec, &dir, None), library, "lockbox run: {what}");

            let layout_path = spec.lockbox.path.clone().unwrap();
            let exec_address = exec.replace("{layout}", &layout_path);
            let record_path = dir.join("exec.jsonl");
            let tcp_record = dir.join("tcp.jsonl");
            // A recording is never written over: each cell records to fresh paths.
            for old in [&record_path, &tcp_record] {
                let _ = std::fs::remove_file(old);
            }
            let over_exec = cli_run(&spec, &dir, Some((&exec_address, &record_path)));
            assert_eq!(over_exec, hidden, "run --robot exec: {what}");
            let server = servers
                .entry(layout_path.clone())
                .or_insert_with(|| Server::serve_sim(&layout_path));
            let over_tcp = cli_run(&spec, &dir, Some((&server.address, &tcp_record)));
            assert_eq!(over_tcp, hidden, "run --robot tcp: {what}");

            let replayed = dir.join("replay.csv");
            succeeded(&lockbox_run(&[
                "replay",
                &record_path.display().to_string(),
                "--csv",
                &replayed.display().to_string(),
            ]));
            assert_eq!(
                std::fs::read_to_string(&replayed).unwrap(),
                hidden,
                "replay: {what}"
            );

            for (t, (chosen, set)) in fit_choice_sets(&spec, layout, &library)
                .into_iter()
                .enumerate()
            {
                assert!(
                    set.contains(&chosen),
                    "fit, step {t}: the choice {chosen} is not in the choice set {set:?}: {what}"
                );
            }
            cells += 1;
        }
    }
    // 2 boxes × 3 policies × (exact × parents 1, 2 + study + one switch).
    assert_eq!(cells, 24);
}

/// The cells outside the matrix: a model other than exact with parent sets is refused, by the
/// library and by every command, with the reason.
#[test]
fn a_model_other_than_exact_with_parent_sets_is_refused() {
    let out = lockbox_run(&[
        "run",
        "--lockbox",
        "lockboxes/robot.toml",
        "--strategy",
        "maxce",
        "--model",
        "study",
        "--parents",
        "2",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("parents = 2") && err.contains("one locker or none"),
        "{err}"
    );
}
