//! Hostile scripts: each one stopped with an error naming where, never a panic, a stall or
//! unbounded memory — NaN scores, observations and histories from another box, data Rhai does
//! not measure, wall-clock time, overflowing priors, unknown names in a sweep.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use lockbox::belief::{Belief, BetaPrior, HypothesisSpace, PriorContext, PriorError};
use lockbox::driver::run_driver;
use lockbox::experiment::{Sweep, TrialError, TrialSeeds};
use lockbox::layout::Layout;
use lockbox::resolve;
use lockbox::script::{ScriptHost, ScriptLimits};
use lockbox::sim::DetectionMode;

mod common;
use common::repo;

fn folder(name: &str) -> PathBuf {
    common::scratch_folder("lockbox-hostile", name)
}

use common::write_file as write;

fn layout(name: &str) -> Layout {
    common::load_layout(&format!("{name}.toml"))
}

fn shipped(path: &str) -> String {
    repo().join(path).display().to_string()
}

/// The error of a trial of `strategy` on serial-4 within `limits`.
fn trial_error(strategy: &str, steps: usize, limits: &ScriptLimits) -> String {
    let b = layout("serial-4");
    let mut s = resolve::policy(strategy, Some(&b.truth()), &ScriptHost::new(*limits))
        .unwrap_or_else(|e| panic!("{e}"))
        .strategy;
    let mut p = resolve::prior("uniform").unwrap();
    let setup = common::Setup {
        goals: b.goals(),
        steps,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: 1,
            strategy: 2,
        },
        trace: false,
        parents: 1,
    };
    match common::run_simulated(&b, DetectionMode::default(), &setup, p.as_mut(), s.as_mut()) {
        Ok(_) => panic!("{strategy}: no error"),
        Err(e) => e.to_string(),
    }
}

fn assert_has(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "{part:?} not in: {text}");
    }
}

#[test]
fn nan_scores_in_argmax_are_errors_naming_the_joint_not_a_panic_or_a_silent_skip() {
    let dir = folder("argmax");
    let limits = ScriptLimits::default();
    let all = write(
        &dir,
        "all-nan.rhai",
        "fn select(ctx) {\n    let s = [];\n    for j in 0..ctx.n { s.push(0.0 / 0.0); }\n    ctx.argmax(s)\n}\n",
    );
    assert_has(
        &trial_error(&all, 3, &limits),
        &[
            "step 0: ",
            "all-nan.rhai:4:9: ctx.argmax: score 0",
            "is NaN",
            "finite",
        ],
    );
    let one = write(
        &dir,
        "one-nan.rhai",
        "fn select(ctx) {\n    if ctx.step < 2 { return 0; }\n    ctx.argmin([1.0, 2.0, 0.0 / 0.0, 0.5])\n}\n",
    );
    assert_has(
        &trial_error(&one, 4, &limits),
        &[
            "step 2: ",
            "one-nan.rhai:3:9: ctx.argmin: score 2 (of joint 2",
            "NaN",
        ],
    );
    let inf = write(
        &dir,
        "inf.rhai",
        "fn select(ctx) { ctx.argmax([1.0, infinity(), 0.0, 0.0]) }\n",
    );
    assert_has(&trial_error(&inf, 1, &limits), &["score 1", "is inf"]);
}

#[test]
fn scores_that_are_not_finite_numbers_name_the_script_step_and_joint() {
    let dir = folder("scores");
    let limits = ScriptLimits::default();
    for (name, value, shown) in [
        (
            "nan.rhai",
            "0.0 / 0.0",
            "returned NaN (a float) for joint 2",
        ),
        (
            "inf.rhai",
            "-infinity()",
            "returned -inf (a float) for joint 2",
        ),
        (
            "text.rhai",
            "\"high\"",
            "returned \"high\" (a string) for joint 2",
        ),
        ("unit.rhai", "()", "returned () (nothing"),
    ] {
        let path = write(
            &dir,
            name,
            &format!(
                "fn untried_first() {{ false }}\n\nfn score(ctx, j) {{\n    if j == 2 && ctx.step == 1 {{ {value} }} else {{ 1.0 }}\n}}\n"
            ),
        );
        assert_has(
            &trial_error(&path, 3, &limits),
            &[
                "step 1: ",
                &format!("{name}:3:1 (fn score) "),
                shown,
                "a score must be a finite number",
            ],
        );
    }
}

#[test]
fn a_driver_mixing_two_boxes_gets_an_error_not_a_panic() {
    let dir = folder("driver");
    let serial4 = shipped("lockboxes/serial-4.toml");
    let robot = shipped("lockboxes/robot.toml");
    let cases = [
        (
            "observe.rhai",
            format!("let small = load_layout({serial4:?});\nlet big = load_layout({robot:?});\nlet b = new_belief(small, \"uniform\");\nlet r = sim_robot(big, 1);\nlet obs = r.actuate(4);\nb.observe(obs);\n"),
            "observe.rhai:6:3: b.observe(obs): the observation is of a box with 5 joints, and this needs one with 4",
        ),
        (
            "history.rhai",
            format!("let small = load_layout({serial4:?});\nlet big = load_layout({robot:?});\nlet s = new_strategy(\"expert\", small, 1);\nlet b = new_belief(small, \"uniform\");\nlet r = sim_robot(big, 1);\nlet history = [r.actuate(4)];\ns.select(b, history);\n"),
            "history.rhai:7:3: s.select(belief, history): an observation of the history is of a box with 5 joints",
        ),
        (
            "belief.rhai",
            format!("let small = load_layout({serial4:?});\nlet big = load_layout({robot:?});\nlet s = new_strategy(\"maxce\", small, 1);\nlet b = new_belief(big, \"uniform\");\ns.select(b, []);\n"),
            "belief.rhai:5:3: s.select(belief, history): the belief is of a box with 5 joints",
        ),
        (
            "metrics.rhai",
            format!("let small = load_layout({serial4:?});\nlet big = load_layout({robot:?});\nlet b = new_belief(big, \"uniform\");\nmetrics(b, small, b.config, b.config);\n"),
            "metrics.rhai:4:1: metrics(belief, layout, …): the belief is of a box with 5 joints",
        ),
    ];
    for (name, text, message) in cases {
        let path = write(&dir, name, &text);
        let err = run_driver(Path::new(&path), &[], &ScriptHost::default(), |_| {})
            .unwrap_err()
            .to_string();
        assert_has(&err, &[message]);
    }
}

#[test]
fn a_call_is_stopped_by_its_time_limit_where_it_runs() {
    let dir = folder("time");
    let limits = ScriptLimits {
        max_operations: u64::MAX,
        max_seconds: 0.3,
        ..ScriptLimits::default()
    };
    let path = write(
        &dir,
        "spin.rhai",
        "fn select(ctx) {\n    let x = 0;\n    loop {\n        x += 1;\n    }\n}\n",
    );
    let started = Instant::now();
    let err = trial_error(&path, 2, &limits);
    assert_has(
        &err,
        &[
            "step 0: ",
            "spin.rhai:4:",
            "stopped after 0.3 s",
            "raise the time limit `max_seconds`",
        ],
    );
    // The call, and the re-run that locates it, each within the limit.
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "{:?}",
        started.elapsed()
    );
    // A prior too.
    let prior = write(
        &dir,
        "slow-prior.rhai",
        "fn prior(ctx, j) {\n    loop { }\n}\n",
    );
    let mut p = resolve::prior_in(&prior, &ScriptHost::new(limits)).unwrap();
    let ctx = PriorContext::new(layout("serial-4").box_description());
    let err = p.weights(&ctx, 0).unwrap_err().to_string();
    assert_has(&err, &["slow-prior.rhai:2:", "stopped after 0.3 s"]);
    // A sweep sets the limit as a key, checked.
    let sweep = |value: &str| {
        Sweep::parse(
            &format!(
                "name = \"t\"\nlockboxes = [{:?}]\npriors = [\"uniform\"]\nstrategies = [\"maxce\"]\ntrials = 1\nmax_seconds = {value}\n",
                shipped("lockboxes/serial-4.toml")
            ),
            &dir.join("t.toml"),
        )
    };
    assert_eq!(sweep("2.5").unwrap().limits.max_seconds, 2.5);
    assert_has(
        &sweep("0").unwrap_err().to_string(),
        &["t.toml:6:", "key `max_seconds`"],
    );
}

#[test]
fn data_that_rhai_does_not_measure_is_still_held_to_the_limits() {
    let dir = folder("data");
    let limits = ScriptLimits::default();
    // `m[k] = v` adds keys without Rhai measuring the map: the scan of the data in scope does.
    let map = write(
        &dir,
        "map.rhai",
        "fn select(ctx) {\n    let m = #{};\n    for i in 0..5000000 { m[`k${i}`] = i; }\n    0\n}\n",
    );
    let started = Instant::now();
    assert_has(
        &trial_error(&map, 1, &limits),
        &[
            "map.rhai:3:",
            "an object map larger than the limit of 65536 entries",
        ],
    );
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "{:?}",
        started.elapsed()
    );
    // Inside a closure's captured variable too.
    let captured = write(
        &dir,
        "captured.rhai",
        "fn select(ctx) {\n    let m = #{};\n    let fill = |n| { for i in 0..n { m[`k${i}`] = i; } };\n    fill.call(5000000);\n    0\n}\n",
    );
    assert_has(
        &trial_error(&captured, 1, &limits),
        &["captured.rhai:3:", "object map larger"],
    );
    // Pushes stop at the array limit.
    let small = ScriptLimits {
        max_array_size: 2000,
        ..ScriptLimits::default()
    };
    let pushes = write(
        &dir,
        "pushes.rhai",
        "fn select(ctx) {\n    let a = [];\n    for i in 0..100000 { a.push(i); }\n    0\n}\n",
    );
    assert_has(
        &trial_error(&pushes, 1, &small),
        &[
            "pushes.rhai:3:",
            "an array larger than the limit of 2000 elements",
        ],
    );
    // ctx.state lives outside the script's variables; it is measured when it is set.
    let few = ScriptLimits {
        max_map_size: 100,
        ..ScriptLimits::default()
    };
    let state = write(
        &dir,
        "state.rhai",
        "fn select(ctx) {\n    for i in 0..500 {\n        ctx.state[`k${ctx.step}-${i}`] = i;\n    }\n    0\n}\n",
    );
    assert_has(
        &trial_error(&state, 1, &few),
        &[
            "state.rhai:3:",
            "object map larger than the limit of 100 entries",
        ],
    );
}

#[test]
fn prior_weights_that_overflow_are_refused_naming_the_script() {
    let dir = folder("prior");
    let path = write(
        &dir,
        "huge.rhai",
        "fn prior(ctx, j) {\n    let w = []; w.pad(ctx.n + 1, 1e308); w\n}\n",
    );
    let mut prior = resolve::prior(&path).unwrap();
    let b = layout("serial-4");
    let ctx = PriorContext::new(b.box_description());
    let space = Arc::new(HypothesisSpace::one_to_one(b.n_joints()));
    let err = Belief::new(space, BetaPrior::default(), prior.as_mut(), &ctx).unwrap_err();
    assert!(
        matches!(err, PriorError::Overflow { joint: 0, .. }),
        "{err}"
    );
    assert_has(
        &err.to_string(),
        &["huge.rhai:1:1 (fn prior)", "sum to inf", "scale them down"],
    );
    // Through a trial, before any step.
    let mut s = resolve::policy("random", None, &ScriptHost::default())
        .unwrap()
        .strategy;
    let setup = common::Setup {
        goals: b.goals(),
        steps: 3,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: 1,
            strategy: 1,
        },
        trace: false,
        parents: 1,
    };
    let err = common::run_simulated(
        &b,
        DetectionMode::default(),
        &setup,
        prior.as_mut(),
        s.as_mut(),
    )
    .unwrap_err();
    assert!(
        matches!(err, TrialError::Prior(PriorError::Overflow { .. })),
        "{err}"
    );
}

#[test]
fn an_unknown_prior_or_strategy_name_in_a_sweep_is_refused_when_it_is_read() {
    let dir = folder("names");
    let text = |priors: &str, strategies: &str| {
        format!(
            "name = \"n\"\nlockboxes = [{:?}]\npriors = {priors}\nstrategies = {strategies}\ntrials = 1\n",
            shipped("lockboxes/serial-4.toml")
        )
    };
    let err = Sweep::parse(
        &text("[\"uniform\", \"adverserial\"]", "[\"maxce\"]"),
        &dir.join("p.toml"),
    )
    .unwrap_err()
    .to_string();
    assert_has(
        &err,
        &[
            "p.toml:3:",
            "key `priors`: unknown prior \"adverserial\"",
            "known priors: uniform, adversarial, proximity",
        ],
    );
    let err = Sweep::parse(&text("[\"uniform\"]", "[\"maxce3\"]"), &dir.join("s.toml"))
        .unwrap_err()
        .to_string();
    assert_has(
        &err,
        &["s.toml:4:", "key `strategies`: unknown strategy \"maxce3\""],
    );
    // A broken prior script too, with the script's own position.
    write(&dir, "broken.rhai", "fn prior(ctx, j) {\n    [1, 2\n}\n");
    let err = Sweep::parse(
        &text("[\"broken.rhai\"]", "[\"maxce\"]"),
        &dir.join("b.toml"),
    )
    .unwrap_err()
    .to_string();
    assert_has(&err, &["b.toml:3:", "broken.rhai:3:1: syntax error"]);
}

#[test]
fn a_score_that_never_returns_is_stopped_inside_fn_score() {
    let dir = folder("score-loop");
    let limits = ScriptLimits {
        max_operations: 200_000,
        ..ScriptLimits::default()
    };
    let path = write(
        &dir,
        "stuck.rhai",
        "fn untried_first() { false }\n\nfn score(ctx, j) {\n    if j == 3 { spin(); }\n    0.0\n}\n\nfn spin() {\n    loop { }\n}\n",
    );
    assert_has(
        &trial_error(&path, 2, &limits),
        &[
            "step 0: ",
            "stuck.rhai:9:",
            "stopped after 200000 operations",
            "(in fn score → fn spin)",
        ],
    );
}
