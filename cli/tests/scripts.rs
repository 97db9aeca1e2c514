//! End-to-end tests of the Rhai host: the shipped scripts against the native strategies and
//! priors, the sandbox's positioned errors, the script API, and driver scripts.

use std::path::Path;
use std::process::Command;
use std::sync::{Arc, Mutex};

use lockbox::belief::prior::builtin;
use lockbox::belief::{Belief, BetaPrior, HypothesisSpace, PriorContext, PriorError};
use lockbox::driver::{run_driver, DriverError};
use lockbox::experiment::{TrialError, TrialRecord, TrialSeeds};
use lockbox::layout::Layout;
use lockbox::resolve::{self, ResolveError};
use lockbox::rng::derive_seed;
use lockbox::script::{ScriptHost, ScriptLimits};
use lockbox::sim::DetectionMode;
use lockbox::strategy::{Strategy, StrategyError};

mod common;
use common::{repo as root, shipped_layouts as layouts};

/// The absolute path of a file of the repository.
fn shipped(path: &str) -> String {
    root().join(path).display().to_string()
}

fn layout(name: &str) -> Layout {
    common::load_layout(&format!("{name}.toml"))
}

/// A serial chain of `n` joints on a line: joint i is locked while joint i−1 is closed.
fn serial(n: usize) -> Layout {
    let mut text = format!("name = \"serial-{n}\"\n");
    for i in 0..n {
        text += &format!("[[joint]]\nname = \"j{i}\"\nkind = \"revolute\"\nlocation = [{i}, 0]\nrange = [0, 90]\n");
    }
    for i in 1..n {
        text += &format!(
            "[[rule]]\nlocker = \"j{}\"\ntarget = \"j{i}\"\ninterval = [0, 45]\n",
            i - 1
        );
    }
    Layout::parse(&text, "serial.toml").unwrap()
}

/// Writes `text` to a script file of its own and returns its path.
fn script_file(name: &str, text: &str) -> String {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lockbox-script-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

fn setup(layout: &Layout, steps: usize, seed: u64) -> common::Setup<'_> {
    common::Setup {
        goals: layout.goals(),
        steps,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: seed,
            strategy: seed ^ 0x5eed,
        },
        trace: true,
        parents: 1,
    }
}

/// The policy `spec` (a strategy, or a bound given `layout`'s truth) within `limits`.
fn strategy_on(
    spec: &str,
    layout: &Layout,
    limits: &ScriptLimits,
) -> Result<Box<dyn Strategy + Send>, ResolveError> {
    resolve::policy(spec, Some(&layout.truth()), &ScriptHost::new(*limits)).map(|p| p.strategy)
}

/// A trial on `layout`'s simulated robot.
fn run_trial(
    setup: &common::Setup,
    layout: &Layout,
    prior: &mut dyn lockbox::belief::Prior,
    strategy: &mut dyn Strategy,
) -> Result<TrialRecord, TrialError> {
    common::run_simulated(layout, DetectionMode::default(), setup, prior, strategy)
}

/// One trial of `strategy` with `prior` (names or paths) within `limits`.
fn trial_with(
    layout: &Layout,
    strategy: &str,
    prior: &str,
    steps: usize,
    seed: u64,
    limits: &ScriptLimits,
) -> Result<TrialRecord, TrialError> {
    let mut s = strategy_on(strategy, layout, limits).unwrap_or_else(|e| panic!("{e}"));
    let mut p =
        resolve::prior_in(prior, &ScriptHost::new(*limits)).unwrap_or_else(|e| panic!("{e}"));
    run_trial(&setup(layout, steps, seed), layout, p.as_mut(), s.as_mut())
}

fn trial(
    layout: &Layout,
    strategy: &str,
    prior: &str,
    steps: usize,
    seed: u64,
) -> Result<TrialRecord, TrialError> {
    trial_with(
        layout,
        strategy,
        prior,
        steps,
        seed,
        &ScriptLimits::default(),
    )
}

fn joints(record: &TrialRecord) -> Vec<usize> {
    record.rows.iter().filter_map(|row| row.joint).collect()
}

/// Runs `script` against `native` on the same seeds and asserts the same trial, decision traces
/// included; returns how many decisions were scored.
fn assert_twins(
    layout: &Layout,
    native: &str,
    script: &str,
    prior: &str,
    steps: usize,
    seed: u64,
    what: &str,
) -> usize {
    let a = trial(layout, native, prior, steps, seed).unwrap();
    let script_prior = shipped(&format!("strategies/priors/{prior}.rhai"));
    let b =
        trial(layout, script, &script_prior, steps, seed).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(
        joints(&a),
        joints(&b),
        "{what}: {native} on {} with {prior}, seed {seed}",
        layout.name()
    );
    assert_eq!(a, b, "{what}: same joints, different metrics or scores");
    a.decisions.iter().filter(|d| !d.is_empty()).count()
}

// ---------------------------------------------------------------------------------------------
// Cross-check: scripts and native strategies choose alike.

#[test]
fn script_strategies_choose_exactly_as_the_native_ones() {
    // 200 trials of 30 steps spread over the 22 layouts × 7 strategies × 2 priors: trial k runs
    // layout k mod 22 and strategy k mod 7 (coprime, so the first 154 trials meet every layout
    // with every strategy) with the prior alternating every 7 trials. The scripted side also
    // uses the prior scripts, so the whole chain is compared: every joint chosen, every metric,
    // and every score the strategy computed (the decision traces).
    // The shipped layouts but robot-study, the study's variant of the robot box, which the
    // spread below leaves out so that it stays the one described.
    let layouts: Vec<_> = layouts()
        .into_iter()
        .filter(|l| l.name() != "robot-study")
        .collect();
    assert_eq!(layouts.len(), 22, "the shipped layouts but robot-study");
    let strategies = [
        "random",
        "expert",
        "minent",
        "maxce",
        "maxce2",
        "maxce2_full",
        "oracle",
    ];
    let priors = ["uniform", "adversarial"];
    let mut scored = 0;
    for k in 0..200 {
        let layout = &layouts[k % layouts.len()];
        let strategy = strategies[k % strategies.len()];
        let prior = priors[(k / strategies.len()) % 2];
        let seed = derive_seed(
            20_240_601,
            &[layout.name(), prior, strategy, &k.to_string()],
        );
        let script = shipped(&format!("strategies/{strategy}.rhai"));
        scored += assert_twins(
            layout,
            strategy,
            &script,
            prior,
            30,
            seed,
            &format!("trial {k}"),
        );
    }
    // 4 belief strategies × ~28 trials × ~24 scored steps each.
    assert!(
        scored > 2000,
        "the belief strategies scored {scored} decisions"
    );
}

#[test]
fn spelled_out_and_expectimax_lookaheads_choose_as_the_native_ones() {
    // strategies/outcomes/ spells the look-ahead out with `outcomes` and whole-belief `kl`;
    // expectimax at depth 1 is maxce and at depth 2 maxce2_full. One trial per layout each.
    let expectimax = std::fs::read_to_string(root().join("strategies/expectimax.rhai")).unwrap();
    assert!(expectimax.contains("#{ depth: 3 }"));
    let depth = |d: usize| {
        script_file(
            &format!("expectimax-{d}.rhai"),
            &expectimax.replace("#{ depth: 3 }", &format!("#{{ depth: {d} }}")),
        )
    };
    let twins = [
        ("minent", shipped("strategies/outcomes/minent.rhai")),
        ("maxce", shipped("strategies/outcomes/maxce.rhai")),
        ("maxce2", shipped("strategies/outcomes/maxce2.rhai")),
        (
            "maxce2_full",
            shipped("strategies/outcomes/maxce2_full.rhai"),
        ),
        ("maxce", depth(1)),
        ("maxce2_full", depth(2)),
    ];
    for (i, layout) in layouts().iter().enumerate() {
        for (t, (native, script)) in twins.iter().enumerate() {
            let prior = ["uniform", "adversarial"][(i + t) % 2];
            let seed = derive_seed(99, &[layout.name(), script, &i.to_string()]);
            assert_twins(layout, native, script, prior, 15, seed, script);
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_trial_for_every_shipped_script() {
    let box4 = layout("serial-4");
    for name in [
        "random",
        "expert",
        "minent",
        "minent_joint",
        "maxce",
        "maxce2",
        "maxce2_full",
        "infogain",
        "expectimax",
        "thompson",
        "oracle",
    ] {
        let script = shipped(&format!("strategies/{name}.rhai"));
        let a = trial(&box4, &script, "uniform", 12, 5).unwrap_or_else(|e| panic!("{name}: {e}"));
        let b = trial(&box4, &script, "uniform", 12, 5).unwrap();
        assert_eq!(a, b, "{name}");
    }
    // Thompson sampling and the oracle open a serial box; the oracle in the fewest steps.
    let oracle = trial(&box4, &shipped("strategies/oracle.rhai"), "uniform", 30, 1).unwrap();
    assert_eq!(oracle.steps_to_open, Some(4));
    let thompson = trial(
        &box4,
        &shipped("strategies/thompson.rhai"),
        "uniform",
        30,
        1,
    )
    .unwrap();
    assert!(thompson.solved, "thompson opens serial-4 in 30 steps");
}

// ---------------------------------------------------------------------------------------------
// Priors.

#[test]
fn script_priors_give_exactly_the_native_numbers() {
    for layout in layouts() {
        let ctx = PriorContext::new(layout.box_description());
        for name in ["uniform", "adversarial", "proximity"] {
            let mut native = builtin(name).unwrap();
            let mut script =
                resolve::prior(&shipped(&format!("strategies/priors/{name}.rhai"))).unwrap();
            assert_eq!(script.name(), name);
            for j in 0..layout.n_joints() {
                assert_eq!(
                    native.weights(&ctx, j).unwrap(),
                    script.weights(&ctx, j).unwrap(),
                    "{name} on {}, joint {j}",
                    layout.name()
                );
            }
            let space = Arc::new(HypothesisSpace::one_to_one(layout.n_joints()));
            let a =
                Belief::new(space.clone(), BetaPrior::default(), native.as_mut(), &ctx).unwrap();
            let b = Belief::new(space, BetaPrior::default(), script.as_mut(), &ctx).unwrap();
            for j in 0..layout.n_joints() {
                assert_eq!(a.prior(j), b.prior(j));
                assert_eq!(a.posterior(j), b.posterior(j));
            }
        }
    }
}

#[test]
fn bad_prior_scripts_are_refused_with_file_position_and_joint() {
    let ctx = PriorContext::new(serial(3).box_description());
    let weights = |name: &str, text: &str| {
        let path = script_file(name, text);
        resolve::prior(&path)
            .unwrap()
            .weights(&ctx, 1)
            .unwrap_err()
            .to_string()
    };
    let short = weights("short.rhai", "fn prior(ctx, j) {\n    [1.0, 2.0]\n}\n");
    assert!(
        short.contains("short.rhai:1:1 (fn prior)")
            && short.contains("gave 2 weights for joint 1")
            && short.contains("4 here (with one locker or none that is N+1"),
        "{short}"
    );
    let negative = weights("negative.rhai", "fn prior(ctx, j) { [1, -1, 1, 1] }\n");
    assert!(
        negative.contains("negative.rhai:1:1 (fn prior)")
            && negative.contains("negative weight -1"),
        "{negative}"
    );
    let text = weights("text.rhai", "fn prior(ctx, j) { [1, \"x\", 1, 1] }\n");
    assert!(
        text.contains("element 1 is \"x\" (a string), not a number"),
        "{text}"
    );
    let scalar = weights("scalar.rhai", "fn prior(ctx, j) { 0.5 }\n");
    assert!(
        scalar.contains("returned 0.5 (a float) for joint 1")
            && scalar.contains("array of 4 weights, one per entry of ctx.hypotheses"),
        "{scalar}"
    );
    let thrown = weights("thrown.rhai", "fn prior(ctx, j) {\n    if j == 1 { throw \"no prior for joint 1\"; }\n    [1, 1, 1, 1]\n}\n");
    assert!(
        thrown.contains("thrown.rhai:2:17: no prior for joint 1"),
        "{thrown}"
    );
    // Through the belief, the refusal stops the trial before it starts.
    let path = script_file("zero.rhai", "fn prior(ctx, j) { [0, 0, 0, 0, 0] }\n");
    let err = trial(&layout("serial-4"), "random", &path, 3, 1).unwrap_err();
    assert!(
        matches!(err, TrialError::Prior(PriorError::AllZero { .. })),
        "{err}"
    );
    assert!(
        err.to_string().contains("zero.rhai:1:1 (fn prior)"),
        "{err}"
    );
    let missing = script_file("noprior.rhai", "fn weights(ctx, j) { [1] }\n");
    let err = resolve::prior(&missing).err().unwrap().to_string();
    assert!(
        err.contains("noprior.rhai:1:1: a prior script must define `fn prior(ctx, j)`"),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------------
// The sandbox: every case gives its own positioned error, and none panics or hangs.

/// The error of the first decision of the strategy script `text`, within `limits`.
fn select_error(name: &str, text: &str, limits: &ScriptLimits) -> StrategyError {
    let path = script_file(name, text);
    let b = layout("serial-4");
    let mut s = strategy_on(&path, &b, limits).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut p = resolve::prior("uniform").unwrap();
    match run_trial(&setup(&b, 3, 1), &b, p.as_mut(), s.as_mut()) {
        Err(TrialError::Strategy { step: 0, error }) => error,
        other => panic!("{name}: expected an error at step 0, got {other:?}"),
    }
}

fn message(name: &str, text: &str, limits: &ScriptLimits) -> String {
    match select_error(name, text, limits) {
        StrategyError::Script(m) => m,
        other => panic!("{name}: expected a script error, got {other}"),
    }
}

fn load_error(name: &str, text: &str) -> String {
    let path = script_file(name, text);
    match strategy_on(&path, &layout("serial-4"), &ScriptLimits::default()) {
        Err(err @ ResolveError::Script(_)) => err.to_string(),
        Err(other) => panic!("{name}: {other}"),
        Ok(_) => panic!("{name}: loaded"),
    }
}

fn assert_has(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "{part:?} not in: {text}");
    }
}

#[test]
fn an_endless_loop_is_stopped_by_the_operations_limit_where_it_loops() {
    let limits = ScriptLimits {
        max_operations: 100_000,
        ..ScriptLimits::default()
    };
    let m = message(
        "loop.rhai",
        "fn select(ctx) {\n    let x = 0;\n    loop { x += 1; }\n}\n",
        &limits,
    );
    assert_has(
        &m,
        &[
            "loop.rhai:3:",
            "stopped after 100000 operations",
            "an endless loop",
            "raise the operations limit `max_operations`",
        ],
    );
    assert!(!m.contains("--"), "a library error names no flag: {m}");
    // Inside a helper: the helper's line, and the call chain.
    let m = message(
        "spin.rhai",
        "fn select(ctx) { spin() }\n\nfn spin() {\n    while true { }\n}\n",
        &limits,
    );
    assert_has(&m, &["spin.rhai:4:5:", "stopped after", "(in fn spin)"]);
}

#[test]
fn deep_recursion_is_stopped_at_the_recursive_call() {
    let m = message(
        "recursion.rhai",
        "fn select(ctx) { down(0) }\nfn down(k) { down(k + 1) }\n",
        &ScriptLimits::default(),
    );
    assert_has(
        &m,
        &[
            "recursion.rhai:2:14:",
            "more than 24 levels deep",
            "runaway recursion",
            "(in fn down (×24))",
        ],
    );
}

#[test]
fn huge_data_is_refused_where_it_is_built() {
    let m = message(
        "huge.rhai",
        "fn select(ctx) {\n    let a = [];\n    a.pad(100000000, 0);\n    0\n}\n",
        &ScriptLimits::default(),
    );
    assert_has(
        &m,
        &[
            "huge.rhai:3:7:",
            "an array larger than the limit of 65536 elements",
        ],
    );
    let small = ScriptLimits {
        max_array_size: 1000,
        ..ScriptLimits::default()
    };
    let m = message(
        "grow.rhai",
        "fn select(ctx) {\n    let a = [];\n    for i in 0..5000 { a.push(i); }\n    0\n}\n",
        &small,
    );
    assert_has(
        &m,
        &[
            "grow.rhai:3:",
            "an array larger than the limit of 1000 elements",
        ],
    );
    let m = message(
        "string.rhai",
        "fn select(ctx) {\n    let s = \"x\";\n    loop { s += s; }\n}\n",
        &ScriptLimits::default(),
    );
    assert_has(
        &m,
        &[
            "string.rhai:3:",
            "a string longer than the limit of 1048576 bytes",
        ],
    );
    // Rhai checks a map's size when the map is used (here by `len`), not at each new key.
    let m = message("map.rhai", "fn select(ctx) {\n    let m = #{};\n    for i in 0..100 { m[`k${i}`] = i; m.len(); }\n    0\n}\n", &ScriptLimits { max_map_size: 10, ..ScriptLimits::default() });
    assert_has(
        &m,
        &[
            "map.rhai:3:",
            "an object map larger than the limit of 10 entries",
        ],
    );
}

#[test]
fn eval_modules_and_unknown_functions_are_not_available() {
    let e = load_error("eval.rhai", "fn select(ctx) {\n    eval(\"1\")\n}\n");
    assert_has(
        &e,
        &[
            "eval.rhai:2:5: syntax error",
            "'eval' is disabled",
            "not available to scripts",
        ],
    );
    // A module comes from a lib/ folder above the script, and from nowhere else.
    let e = load_error(
        "import.rhai",
        "import \"os\" as os;\nfn select(ctx) { 0 }\n",
    );
    assert_has(
        &e,
        &["import.rhai:1:1: import \"os\": no folder above the script has a lib/ folder"],
    );
    let m = message(
        "file.rhai",
        "fn select(ctx) {\n    let f = open_file(\"secrets.txt\");\n    0\n}\n",
        &ScriptLimits::default(),
    );
    assert_has(
        &m,
        &[
            "file.rhai:2:13:",
            "there is no function open_file",
            "no file, network, eval or module access",
        ],
    );
    // The driver API is not part of the strategy sandbox.
    let m = message(
        "layout.rhai",
        "fn select(ctx) {\n    load_layout(\"lockboxes/robot.toml\");\n    0\n}\n",
        &ScriptLimits::default(),
    );
    assert_has(
        &m,
        &["layout.rhai:2:5:", "there is no function load_layout"],
    );
}

#[test]
fn syntax_errors_and_missing_select_are_refused_when_loading() {
    let e = load_error("syntax.rhai", "fn select(ctx) {\n    let x = ;\n}\n");
    assert_has(&e, &["syntax.rhai:2:13: syntax error"]);
    let e = load_error("undefined.rhai", "fn select(ctx) {\n    ctx.n + count\n}\n");
    assert_has(&e, &["undefined.rhai:2:13: syntax error", "count"]);
    let e = load_error("missing.rhai", "fn choose(ctx) { 0 }\n");
    assert_has(
        &e,
        &[
            "missing.rhai:1:1: a strategy script must define `fn select(ctx)`",
            "it defines choose(ctx)",
        ],
    );
    let e = load_error("arity.rhai", "// no context\n\nfn select() { 0 }\n");
    assert_has(
        &e,
        &["arity.rhai:3:1:", "`fn select(ctx)`", "it defines select()"],
    );
    let missing = shipped("strategies/no-such-strategy.rhai");
    let e = strategy_on(&missing, &layout("serial-4"), &ScriptLimits::default())
        .err()
        .unwrap()
        .to_string();
    assert_has(&e, &["no-such-strategy.rhai: cannot read the script"]);
}

#[test]
fn a_return_value_that_is_not_a_joint_is_an_error_naming_it() {
    let cases = [
        (
            "string.rhai",
            "fn select(ctx) {\n    \"left\"\n}\n",
            "\"left\" (a string)",
        ),
        ("float.rhai", "fn select(ctx) { 2.5 }\n", "2.5 (a float)"),
        ("negative.rhai", "fn select(ctx) { -1 }\n", "-1"),
        ("range.rhai", "fn select(ctx) { ctx.n }\n", "4"),
        (
            "unit.rhai",
            "fn select(ctx) { if ctx.step > 5 { 1 } }\n",
            "() (nothing",
        ),
    ];
    for (name, text, value) in cases {
        match select_error(name, text, &ScriptLimits::default()) {
            StrategyError::NotAJoint {
                strategy,
                value: got,
                max,
            } => {
                assert!(
                    strategy.ends_with(&format!("{name}:1:1 (fn select)")),
                    "{strategy}"
                );
                assert!(got.starts_with(value), "{name}: {got}");
                assert_eq!(max, 3);
            }
            other => panic!("{name}: {other}"),
        }
    }
    let err = select_error(
        "string2.rhai",
        "fn select(ctx) { \"left\" }\n",
        &ScriptLimits::default(),
    )
    .to_string();
    assert_has(
        &err,
        &[
            "string2.rhai:1:1 (fn select)",
            "returned \"left\" (a string), which is not a joint index (0 … 3)",
        ],
    );
}

#[test]
fn errors_inside_functions_carry_the_inner_position_and_the_trial_step() {
    let path = script_file(
        "inner.rhai",
        "fn select(ctx) {\n    if ctx.step < 2 { return ctx.random_joint(); }\n    score(ctx.belief)\n}\n\nfn score(b) {\n    b.entropy(17)\n}\n",
    );
    let b = layout("serial-4");
    let err = trial(&b, &path, "uniform", 5, 1).unwrap_err().to_string();
    assert_has(
        &err,
        &[
            "step 2: ",
            "inner.rhai:7:7: joint 17 does not exist: the box has 4 joints, 0 to 3 (in fn score)",
        ],
    );
    let m = message(
        "thrown.rhai",
        "fn select(ctx) {\n    throw \"stuck\";\n}\n",
        &ScriptLimits::default(),
    );
    assert_has(&m, &["thrown.rhai:2:5: stuck"]);
    let m = message(
        "choose.rhai",
        "fn select(ctx) {\n    ctx.choose([])\n}\n",
        &ScriptLimits::default(),
    );
    assert_has(
        &m,
        &["choose.rhai:2:9: ctx.choose([]): there are no joints to choose from"],
    );
}

#[test]
fn the_default_limits_are_generous_for_every_shipped_script_at_twelve_joints() {
    // A tenth of the default operations limit is enough for one decision of each shipped
    // script at N = 12 (expectimax at depth 3 is the most expensive: 6912 one-step KLs), so the
    // default leaves a margin of at least ten. 14 steps: 12 untried, then 2 scored decisions.
    let box12 = serial(12);
    let tenth = ScriptLimits {
        max_operations: ScriptLimits::DEFAULT_MAX_OPERATIONS / 10,
        ..ScriptLimits::default()
    };
    let mut names: Vec<String> = [
        "random",
        "expert",
        "minent",
        "minent_joint",
        "maxce",
        "maxce2",
        "maxce2_full",
        "infogain",
        "expectimax",
        "thompson",
        "oracle",
    ]
    .iter()
    .map(|n| format!("strategies/{n}.rhai"))
    .collect();
    names.extend(
        ["minent", "maxce", "maxce2", "maxce2_full"]
            .iter()
            .map(|n| format!("strategies/outcomes/{n}.rhai")),
    );
    for (i, name) in names.iter().enumerate() {
        let prior = shipped(
            [
                "strategies/priors/uniform.rhai",
                "strategies/priors/adversarial.rhai",
                "strategies/priors/proximity.rhai",
            ][i % 3],
        );
        let record = trial_with(&box12, &shipped(name), &prior, 14, 3, &tenth)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(record.rows.len(), 15);
    }
}

// ---------------------------------------------------------------------------------------------
// The API scripts see.

#[test]
fn the_context_belief_and_outcomes_read_as_documented() {
    // Checks inside the script throw with their line; the trial runs 8 steps on serial-4.
    let text = r#"
fn check(ok, what) { if !ok { throw what; } }

fn select(ctx) {
    check(ctx.n == 4 && ctx.n_joints == 4 && ctx.joints == [0, 1, 2, 3], "size");
    check(ctx.names[2] == "j2" && ctx.name(3) == "j3", "names");
    check(ctx.locations[1][0] == 1.0 && ctx.distance(0, 3) == 3.0, "locations");
    check(ctx.step == ctx.history.len(), "step");
    check(ctx.config.len() == 4 && ctx.config.to_string().len() == 4, "config");
    let b = ctx.belief;
    check(b.config == ctx.config && b.n == 4, "belief config");
    check(b.hypotheses == ["none", "j0", "j1", "j2", "j3"], "hypotheses");
    for j in 0..4 {
        check((b.posterior(j).sum() - 1.0).abs() < 1e-12, "posterior sums to 1");
        let os = b.outcomes(j);
        check(os.len() == 2 && !os[0].locked && os[1].locked && os[0].joint == j, "outcome order");
        check((os[0].p + os[1].probability - 1.0).abs() < 1e-12, "outcome probabilities");
        check(os[1].p == b.predictive(j) && b.predictive(j) == b.predictive(j, b.config), "predictive");
        check(os[0].config == ctx.config.flipped(j) && os[1].config == ctx.config, "outcome configs");
        check(os[0].belief.config == os[0].config, "outcome belief at its config");
        check(os[1].belief.observations(j) == b.observations(j) + 1, "outcome observed");
        check(b.kl(j, os[1].belief) == b.kl(os[1].belief) && b.kl_joint(j, os[1].belief) == b.kl(j, os[1].belief), "kl of one joint");
        check(b.cross_entropy(os[1].belief) == b.entropy() + b.kl(os[1].belief), "cross entropy");
        check(b.cross_entropy(j, os[1].belief) == b.entropy(j) + b.kl(j, os[1].belief), "joint cross entropy");
        check(b.expected_kl(j) == os[0].p * b.kl(os[0].belief) + os[1].p * b.kl(os[1].belief), "expected kl");
        check(b.expected_kl(b, j) == b.expected_kl(j), "expected kl from a root");
    }
    for step in ctx.history {
        check(step.moved == (step.config_before != step.config_after), "moved");
        check(step.observed == !step.moved, "observed");
    }
    // The state map lasts for the trial.
    if ctx.state.calls == () { ctx.state.calls = 0; }
    ctx.state.calls += 1;
    check(ctx.state.calls == ctx.step + 1, "state");
    check([0.5, 2.0, 1.5].max() == 2.0 && [0.5, 2.0].min() == 0.5 && [1, 2.5].sum() == 3.5, "reductions");
    check(tied(1.0, 1.0 + 1e-13) && !tied(1.0, 1.001), "tied");
    check(fixed(2.0 / 3.0, 3) == "0.667" && "ab".padded(4) == "ab  ", "formatting");
    ctx.random_joint()
}
"#;
    let path = script_file("api.rhai", text);
    trial(&layout("serial-4"), &path, "uniform", 8, 2).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn script_strategies_are_named_by_their_file_stem() {
    let serial4 = layout("serial-4");
    let defaults = ScriptLimits::default();
    let s = strategy_on(&shipped("strategies/maxce2_full.rhai"), &serial4, &defaults).unwrap();
    assert_eq!(s.name(), "maxce2_full");
    assert_eq!(
        resolve::display_name("strategies/maxce2_full.rhai"),
        "maxce2_full"
    );
    let e = strategy_on("maxce3", &serial4, &defaults)
        .err()
        .unwrap()
        .to_string();
    assert_has(
        &e,
        &[
            "unknown strategy \"maxce3\"",
            "a path to a strategy script (*.rhai)",
        ],
    );
}

// ---------------------------------------------------------------------------------------------
// Driver scripts.

fn drive(path: &str, args: &[&str], limits: &ScriptLimits) -> (Result<(), DriverError>, String) {
    let out = Arc::new(Mutex::new(String::new()));
    let sink = out.clone();
    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    let result = run_driver(
        Path::new(path),
        &args,
        &ScriptHost::new(*limits),
        move |line| {
            let mut text = sink.lock().unwrap();
            text.push_str(line);
            text.push('\n');
        },
    );
    let text = out.lock().unwrap().clone();
    (result, text)
}

#[test]
fn explore_drives_the_same_trial_as_run_trial() {
    let serial4 = shipped("lockboxes/serial-4.toml");
    let maxce = shipped("strategies/maxce.rhai");
    let uniform = shipped("strategies/priors/uniform.rhai");
    let (result, out) = drive(
        &shipped("scripts/explore.rhai"),
        &[&serial4, &maxce, &uniform, "12", "7"],
        &ScriptLimits::default(),
    );
    result.unwrap();
    let b = layout("serial-4");
    let setup = common::Setup {
        goals: b.goals(),
        steps: 12,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: 7,
            strategy: 7,
        },
        trace: false,
        parents: 1,
    };
    let mut s = strategy_on(&maxce, &b, &ScriptLimits::default()).unwrap();
    let mut p = resolve::prior(&uniform).unwrap();
    let record = run_trial(&setup, &b, p.as_mut(), s.as_mut()).unwrap();
    assert!(
        out.contains(&format!("joints: {:?}", joints(&record))),
        "{out}"
    );
    let last = record.rows.last().unwrap().metrics;
    assert!(
        out.contains(&format!("{:.4}", last.kl_truth.unwrap())),
        "{out}"
    );
    assert_eq!(
        out.lines()
            .filter(|l| l.starts_with(char::is_numeric))
            .count(),
        12,
        "{out}"
    );
}

#[test]
fn compare_priors_prints_one_row_per_prior() {
    // The script names the prior scripts relative to the repository root, where it is run.
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .current_dir(root())
        .args([
            "script",
            "scripts/compare_priors.rhai",
            "lockboxes/serial-4.toml",
            "maxce",
            "2",
            "20",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for prior in ["uniform", "adversarial", "proximity"] {
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with(prior) && l.contains("/2")),
            "{prior}: {stdout}"
        );
    }
}

#[test]
fn the_binary_adds_the_flag_to_a_limit_the_library_names() {
    let path = script_file(
        "loop-run.rhai",
        "fn select(ctx) {\n    let x = 0;\n    loop { x += 1; }\n}\n",
    );
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .current_dir(root())
        .args(["run", "--lockbox", "lockboxes/serial-4.toml", "--strategy"])
        .arg(&path)
        .args(["--max-operations", "20000", "--steps", "2"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_has(
        &stderr,
        &[
            "loop-run.rhai:3:",
            "stopped after 20000 operations",
            "raise the operations limit `max_operations`",
            "\n  on the command line: --max-operations",
        ],
    );
}

#[test]
fn driver_errors_are_positioned_too() {
    let limits = ScriptLimits {
        max_operations: 50_000,
        ..ScriptLimits::default()
    };
    let path = script_file(
        "driver-loop.rhai",
        "let n = 0;\nprint(\"start\");\nwhile true {\n    n += 1;\n}\n",
    );
    let (result, out) = drive(&path, &[], &limits);
    assert_eq!(out, "start\n");
    assert_has(
        &result.unwrap_err().to_string(),
        &["driver-loop.rhai:4:5:", "stopped after 50000 operations"],
    );
    let path = script_file(
        "driver-layout.rhai",
        "let b = load_layout(\"no/such/box.toml\");\n",
    );
    let (result, _) = drive(&path, &[], &limits);
    assert_has(
        &result.unwrap_err().to_string(),
        &["driver-layout.rhai:1:9:", "no/such/box.toml"],
    );
    let path = script_file(
        "driver-args.rhai",
        "print(ARGS.len());\nprint(ARGS[1]);\nARGS.push(1);\n",
    );
    let (result, out) = drive(&path, &["a", "b"], &limits);
    assert_eq!(out, "2\nb\n");
    assert_has(&result.unwrap_err().to_string(), &["driver-args.rhai:3:"]);
}

#[test]
fn the_lockbox_script_command_runs_drivers_and_reports_errors() {
    let exe = env!("CARGO_BIN_EXE_lockbox");
    let out = Command::new(exe)
        .current_dir(root())
        .args([
            "script",
            "scripts/explore.rhai",
            "lockboxes/serial-4.toml",
            "strategies/oracle.rhai",
            "strategies/priors/uniform.rhai",
            "6",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("opened at step 4"), "{stdout}");
    let bad = script_file("cli-bad.rhai", "let x = 1;\nx.frobnicate();\n");
    let out = Command::new(exe).args(["script", &bad]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cli-bad.rhai:2:3: there is no function frobnicate"),
        "{stderr}"
    );
    // `lockbox run` takes a strategy script by path.
    let out = Command::new(exe)
        .current_dir(root())
        .args([
            "run",
            "--lockbox",
            "lockboxes/serial-4.toml",
            "--strategy",
            "strategies/expert.rhai",
            "--steps",
            "5",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn script_strategies_on_many_threads_choose_as_on_one() {
    // Each thread builds its own engine and compiles each script once; the trials must not
    // notice (an Engine and AST per worker thread).
    let b = layout("robot");
    let names = ["maxce", "maxce2_full", "expert", "thompson"];
    let run = |name: &str, seed: u64| {
        joints(
            &trial(
                &b,
                &shipped(&format!("strategies/{name}.rhai")),
                "uniform",
                12,
                seed,
            )
            .unwrap(),
        )
    };
    let alone: Vec<Vec<usize>> = names
        .iter()
        .enumerate()
        .map(|(i, n)| run(n, i as u64))
        .collect();
    let parallel: Vec<Vec<usize>> = std::thread::scope(|scope| {
        let handles: Vec<_> = names
            .iter()
            .enumerate()
            .map(|(i, n)| scope.spawn(move || run(n, i as u64)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(alone, parallel);
}

// ---------------------------------------------------------------------------------------------
// Bounds: only a script that declares itself one sees the truth.

#[test]
fn a_strategy_cannot_read_the_truth_and_a_declared_bound_can() {
    let serial4 = layout("serial-4");
    let cheat = script_file(
        "cheat.rhai",
        "fn select(ctx) {\n    ctx.oracle_actions()[0]\n}\n",
    );
    let err = message(
        "cheat.rhai",
        "fn select(ctx) {\n    ctx.oracle_actions()[0]\n}\n",
        &ScriptLimits::default(),
    );
    assert!(
        err.contains("cheat.rhai:2:9")
            && err.contains("which a strategy never sees")
            && err.contains("fn bound() { true }"),
        "{err}"
    );
    let limits = ScriptLimits::default();
    assert_eq!(
        resolve::policy(&cheat, None, &ScriptHost::new(limits))
            .unwrap()
            .role,
        lockbox::strategy::Role::Strategy
    );

    // Declared, the same one line opens serial-4 in the minimum 4 actions — as a bound.
    let text = "fn bound() { true }\nfn select(ctx) {\n    ctx.oracle_actions()[0]\n}\n";
    let bound = script_file("declared.rhai", text);
    let policy = resolve::policy(&bound, Some(&serial4.truth()), &ScriptHost::new(limits)).unwrap();
    assert_eq!(policy.role, lockbox::strategy::Role::Bound);
    let record = trial(&serial4, &bound, "uniform", 4, 1).unwrap();
    assert_eq!(record.steps_to_open, Some(4));
    // Without a truth a bound is refused, saying why.
    let err = resolve::policy(&bound, None, &ScriptHost::new(limits))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("is a bound"), "{err}");

    // `fn bound()` must say true.
    let odd = script_file("odd.rhai", "fn bound() { 42 }\nfn select(ctx) { 0 }\n");
    let err = resolve::policy(&odd, None, &ScriptHost::new(limits))
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("odd.rhai:1:1: fn bound(): fn bound() returned 42"),
        "{err}"
    );
}
