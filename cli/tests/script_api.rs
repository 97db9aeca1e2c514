//! End-to-end tests of what researchers write: score scripts, parameters (command line and
//! sweep grids), `import` from a lib folder, what may stand outside functions, what `ctx` and
//! a prior's `ctx` show, the cell counts, and where `print` goes.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex};

use lockbox::belief::BetaPrior;
use lockbox::experiment::sweep_manifest;
use lockbox::experiment::{run_sweep, RunOptions, Sweep, TrialRecord, TrialSeeds};
use lockbox::layout::Layout;
use lockbox::resolve;
use lockbox::rng::derive_seed;
use lockbox::script::{Moment, ParamValue, Params, ScriptHost, ScriptLimits, ScriptMessage};
use lockbox::sim::DetectionMode;

mod common;
use common::repo;

fn folder(name: &str) -> PathBuf {
    common::scratch_folder("lockbox-script-api", name)
}

use common::write_file as write;

fn shipped(path: &str) -> String {
    repo().join(path).display().to_string()
}

fn layout(name: &str) -> Layout {
    common::load_layout(&format!("{name}.toml"))
}

/// A trial of `strategy` (with `params`) under `prior` on `layout`, its scripts run on `host`.
fn trial_on(
    host: &ScriptHost,
    layout: &Layout,
    strategy: &str,
    params: &Params,
    prior: &str,
    steps: usize,
) -> Result<TrialRecord, String> {
    let mut s = resolve::policy_with(strategy, params, Some(&layout.truth()), host)
        .map_err(|e| e.to_string())?
        .strategy;
    let mut p = resolve::prior_in(prior, host).map_err(|e| e.to_string())?;
    let setup = common::Setup {
        goals: layout.goals(),
        steps,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: 3,
            strategy: 4,
        },
        trace: true,
        parents: 1,
    };
    common::run_simulated(
        layout,
        DetectionMode::default(),
        &setup,
        p.as_mut(),
        s.as_mut(),
    )
    .map_err(|e| e.to_string())
}

fn trial(layout: &Layout, strategy: &str, steps: usize) -> Result<TrialRecord, String> {
    trial_on(
        &ScriptHost::default(),
        layout,
        strategy,
        &Params::new(),
        "uniform",
        steps,
    )
}

fn joints(record: &TrialRecord) -> Vec<usize> {
    record.rows.iter().filter_map(|r| r.joint).collect()
}

fn load_error(path: &str) -> String {
    match resolve::policy(path, None, &ScriptHost::default()) {
        Ok(_) => panic!("{path}: loaded"),
        Err(e) => e.to_string(),
    }
}

fn assert_has(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "{part:?} not in: {text}");
    }
}

fn params(pairs: &[(&str, ParamValue)]) -> Params {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// fn score(ctx, j)

#[test]
fn a_score_script_gets_untried_first_the_best_joint_and_every_score_recorded() {
    let dir = folder("score");
    let box4 = layout("serial-4");
    // Integer scores are numbers too: the last joint always scores best once all are tried.
    let last = write(&dir, "last.rhai", "fn score(ctx, j) { j }\n");
    let record = trial(&box4, &last, 8).unwrap();
    let chosen = joints(&record);
    let mut first: Vec<usize> = chosen[..4].to_vec();
    first.sort_unstable();
    assert_eq!(first, vec![0, 1, 2, 3], "untried joints first: {chosen:?}");
    assert_eq!(&chosen[4..], &[3, 3, 3, 3]);
    assert!(
        record.decisions[..4].iter().all(Vec::is_empty),
        "no scores while untried"
    );
    assert!(record.decisions[4..]
        .iter()
        .all(|d| d == &vec![0.0, 1.0, 2.0, 3.0]));

    // Without the rule the host scores from the first step.
    let eager = write(
        &dir,
        "eager.rhai",
        "fn untried_first() { false }\nfn score(ctx, j) { if j == 2 { 1.0 } else { 0.0 } }\n",
    );
    let record = trial(&box4, &eager, 3).unwrap();
    assert_eq!(joints(&record), vec![2, 2, 2]);
    assert_eq!(record.decisions[0], vec![0.0, 0.0, 1.0, 0.0]);

    // A score script is the same trial as the select script that spells the host's work out.
    let spelled = write(
        &dir,
        "spelled.rhai",
        "fn select(ctx) {\n    let untried = ctx.untried(); if !untried.is_empty() { return ctx.choose(untried); }\n    let s = []; for j in 0..ctx.n { s.push(ctx.belief.expected_kl(j)); }\n    ctx.argmax(s)\n}\n",
    );
    let scored = write(
        &dir,
        "scored.rhai",
        "fn score(ctx, j) { ctx.belief.expected_kl(j) }\n",
    );
    let robot = layout("robot");
    assert_eq!(
        trial(&robot, &spelled, 20).unwrap(),
        trial(&robot, &scored, 20).unwrap()
    );
}

#[test]
fn a_strategy_defines_select_or_score_and_says_so_when_it_does_not() {
    let dir = folder("entries");
    let both = write(
        &dir,
        "both.rhai",
        "fn select(ctx) { 0 }\n\nfn score(ctx, j) { 0 }\n",
    );
    assert_has(
        &load_error(&both),
        &[
            "both.rhai:3:1:",
            "defines both fn select(ctx) (line 1) and fn score(ctx, j)",
        ],
    );
    let neither = write(&dir, "neither.rhai", "fn helper(x) { x }\n");
    assert_has(
        &load_error(&neither),
        &[
            "neither.rhai:1:1: a strategy script must define `fn select(ctx)`",
            "`fn score(ctx, j)`",
            "it defines helper(x)",
        ],
    );
    let arity = write(&dir, "arity.rhai", "// j is missing\nfn score(ctx) { 0 }\n");
    assert_has(
        &load_error(&arity),
        &["arity.rhai:2:1:", "it defines score(ctx)"],
    );
    let misplaced = write(
        &dir,
        "misplaced.rhai",
        "fn untried_first() { false }\nfn select(ctx) { 0 }\n",
    );
    assert_has(
        &load_error(&misplaced),
        &[
            "misplaced.rhai:1:1: fn untried_first():",
            "only a score script",
        ],
    );
    let odd = write(
        &dir,
        "odd.rhai",
        "fn score(ctx, j) { 0 }\nfn untried_first() { 1 }\n",
    );
    assert_has(
        &load_error(&odd),
        &[
            "odd.rhai:2:1: fn untried_first(): fn untried_first() returned 1",
            "true or false",
        ],
    );
}

// ---------------------------------------------------------------------------------------------
// Parameters

#[test]
fn parameters_are_declared_with_defaults_read_as_ctx_params_and_checked() {
    let dir = folder("params");
    let box4 = layout("serial-4");
    let text = "fn params() { #{ c: 0.5, k: 2, on: true, mode: \"left\" } }\n\nfn select(ctx) {\n    let p = ctx.params;\n    if type_of(p.c) != \"f64\" || type_of(p.k) != \"i64\" { throw `types ${type_of(p.c)} ${type_of(p.k)}`; }\n    ctx.params.k\n}\n";
    let script = write(&dir, "knobs.rhai", text);
    // Defaults.
    let record = trial_on(
        &ScriptHost::default(),
        &box4,
        &script,
        &Params::new(),
        "uniform",
        2,
    )
    .unwrap();
    assert_eq!(joints(&record), vec![2, 2]);
    // Given values override; an integer where the default is a float becomes that float.
    let given = params(&[("k", ParamValue::Int(1)), ("c", ParamValue::Int(3))]);
    let record = trial_on(&ScriptHost::default(), &box4, &script, &given, "uniform", 2).unwrap();
    assert_eq!(joints(&record), vec![1, 1]);
    let limits = ScriptLimits::default();
    let error = |given: Params| {
        resolve::policy_with(&script, &given, None, &ScriptHost::new(limits))
            .err()
            .unwrap()
            .to_string()
    };
    assert_has(
        &error(params(&[("d", ParamValue::Int(1))])),
        &[
            "knobs.rhai:1:1:",
            "parameter \"d\" is not declared",
            "declares c, k, mode, on",
        ],
    );
    assert_has(
        &error(params(&[("k", ParamValue::Float(2.5))])),
        &[
            "knobs.rhai:1:1:",
            "parameter \"k\": the script's default is 2",
            "2.5 (a float)",
        ],
    );
    assert_has(
        &error(params(&[("on", ParamValue::Str("yes".into()))])),
        &["parameter \"on\"", "true (a boolean)"],
    );
    // Built-ins take none; a script without fn params() declares none.
    let native = resolve::policy_with(
        "maxce",
        &params(&[("c", ParamValue::Int(1))]),
        None,
        &ScriptHost::new(limits),
    )
    .err()
    .unwrap()
    .to_string();
    assert_has(
        &native,
        &[
            "strategy \"maxce\" is built in and takes no parameters",
            "remove c",
        ],
    );
    let plain = resolve::policy_with(
        &shipped("strategies/maxce.rhai"),
        &params(&[("c", ParamValue::Int(1))]),
        None,
        &ScriptHost::new(limits),
    )
    .err()
    .unwrap()
    .to_string();
    assert_has(
        &plain,
        &[
            "maxce.rhai:1:1:",
            "parameter \"c\" is not declared by the script",
        ],
    );
    let bad = write(
        &dir,
        "bad.rhai",
        "fn params() { 3 }\nfn select(ctx) { 0 }\n",
    );
    assert_has(
        &load_error(&bad),
        &[
            "bad.rhai:1:1: fn params(): fn params() returned 3",
            "object map",
        ],
    );
}

#[test]
fn prior_scripts_take_parameters_and_see_the_box() {
    let dir = folder("prior-params");
    let text = "fn params() { #{ independent: 0.7 } }\n\nfn prior(ctx, j) {\n    if ctx.names[j] != ctx.name(j) || ctx.goals != [ctx.n - 1] { throw \"description\"; }\n    if ctx.kind(j) != \"revolute\" || ctx.range(j) != [0.0, 90.0] || ctx.open_limit(j) != 90.0 || ctx.closed_limit(j) != 0.0 { throw \"joint\"; }\n    let w = []; w.pad(ctx.n + 1, (1.0 - ctx.params.independent) / ctx.n);\n    w[0] = ctx.params.independent;\n    w\n}\n";
    let path = write(&dir, "tunable.rhai", text);
    let limits = ScriptLimits::default();
    let ctx = lockbox::belief::PriorContext::new(layout("serial-4").box_description());
    let weights = |given: Params| {
        resolve::prior_with(&path, &given, &ScriptHost::new(limits))
            .unwrap()
            .weights(&ctx, 1)
            .unwrap()
    };
    assert_eq!(weights(Params::new())[0], 0.7);
    assert_eq!(
        weights(params(&[("independent", ParamValue::Float(0.2))]))[0],
        0.2
    );
    let native = resolve::prior_with(
        "uniform",
        &params(&[("x", ParamValue::Int(1))]),
        &ScriptHost::new(limits),
    )
    .err()
    .unwrap()
    .to_string();
    assert_has(
        &native,
        &["prior \"uniform\" is built in and takes no parameters"],
    );
}

// ---------------------------------------------------------------------------------------------
// Sweeps: entries with parameters, grids, labels, seeds, the manifest.

fn sweep_text(strategies: &str, priors: &str) -> String {
    format!(
        "name = \"grid\"\nlockboxes = [{:?}]\npriors = {priors}\nstrategies = {strategies}\ntrials = 2\nsteps = 6\nseed = 5\n",
        shipped("lockboxes/serial-4.toml")
    )
}

#[test]
fn a_list_of_parameter_values_in_a_sweep_is_a_grid_of_labelled_policies() {
    let dir = folder("grid");
    write(
        &dir,
        "ucb.rhai",
        "fn params() { #{ c: 0.5, k: 1 } }\nfn score(ctx, j) { ctx.belief.expected_kl(j) + ctx.params.c * ctx.params.k }\n",
    );
    write(
        &dir,
        "flat.rhai",
        "fn params() { #{ w: 1.0 } }\nfn prior(ctx, j) { let w = []; w.pad(ctx.n + 1, ctx.params.w); w }\n",
    );
    let text = sweep_text(
        "[\n  \"maxce\",\n  { name = \"random\" },\n  { script = \"ucb.rhai\", params = { k = [1, 2], c = [0.1, 1.0] } },\n]",
        "[\"uniform\", { script = \"flat.rhai\", params = { w = 2.0 } }]",
    );
    let path = dir.join("grid.toml");
    fs::write(&path, &text).unwrap();
    let sweep = Sweep::load(&path).unwrap();
    let labels: Vec<String> = sweep.strategies.iter().map(|s| s.label()).collect();
    assert_eq!(
        labels,
        [
            "maxce",
            "random",
            "ucb(c=0.1,k=1)",
            "ucb(c=0.1,k=2)",
            "ucb(c=1.0,k=1)",
            "ucb(c=1.0,k=2)"
        ]
    );
    let priors: Vec<String> = sweep.priors.iter().map(|p| p.label()).collect();
    assert_eq!(priors, ["uniform", "flat(w=2.0)"]);
    // Seeds derive from the labels.
    let plan = sweep
        .plan()
        .find(|p| p.strategy == 3 && p.prior == 1)
        .unwrap();
    assert_eq!(
        sweep.seeds(&plan).strategy,
        derive_seed(
            5,
            &[
                "serial-4",
                "flat(w=2.0)",
                "ucb(c=0.1,k=2)",
                &plan.trial.to_string()
            ]
        )
    );
    // The manifest records every policy's parameters; results carry the labels.
    let manifest = sweep_manifest(&sweep, None);
    assert_eq!(manifest.strategies[2], "ucb(c=0.1,k=1)");
    assert!(manifest.strategy_params[0].is_empty());
    assert_eq!(manifest.strategy_params[5]["c"], serde_json::json!(1.0));
    assert_eq!(manifest.strategy_params[5]["k"], serde_json::json!(2));
    assert_eq!(manifest.prior_params[1]["w"], serde_json::json!(2.0));
    let json = manifest.to_json();
    assert!(
        json.contains("\"strategy_params\"") && json.contains("\"k\": 2"),
        "{json}"
    );
    let out = dir.join("out");
    let summary = run_sweep(
        &sweep,
        &RunOptions {
            out_dir: out.clone(),
            threads: 1,
            shard: None,
            trace: false,
            trace_belief: false,
        },
        &|_| {},
    )
    .unwrap();
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);
    let trials = fs::read_to_string(out.join("trials.csv")).unwrap();
    assert!(
        trials.contains("flat(w=2.0),\"ucb(c=1.0,k=2)\""),
        "{trials}"
    );
    let report = lockbox_results_read(&out);
    assert_eq!(report, 2 * 6 * 2);

    // Without parameters the manifest has no parameter keys, as before they existed.
    let plain = dir.join("plain.toml");
    fs::write(&plain, sweep_text("[\"maxce\"]", "[\"uniform\"]")).unwrap();
    let json = sweep_manifest(&Sweep::load(&plain).unwrap(), None).to_json();
    assert!(!json.contains("params"), "{json}");
}

/// Trials listed in a results folder's trials.csv.
fn lockbox_results_read(dir: &Path) -> usize {
    fs::read_to_string(dir.join("trials.csv"))
        .unwrap()
        .lines()
        .count()
        - 1
}

#[test]
fn bad_entries_and_parameters_in_a_sweep_are_refused_with_their_line() {
    let dir = folder("bad-grid");
    write(
        &dir,
        "ucb.rhai",
        "fn params() { #{ c: 0.5 } }\nfn score(ctx, j) { ctx.params.c }\n",
    );
    let cases = [
        (
            "[\n  \"maxce\",\n  { script = \"ucb.rhai\", params = { d = [1, 2] } },\n]",
            "[\"uniform\"]",
            6,
            "parameter \"d\" is not declared",
        ),
        (
            "[\n  { name = \"maxce\", params = { c = 1 } },\n]",
            "[\"uniform\"]",
            5,
            "is built in and takes no parameters",
        ),
        (
            "[\"maxce\"]",
            "[\n  \"uniform\",\n  \"unifrom\",\n]",
            5,
            "unknown prior \"unifrom\"",
        ),
        (
            "[{ script = \"ucb.rhai\", params = { c = [] } }]",
            "[\"uniform\"]",
            4,
            "an empty list gives no policy",
        ),
        (
            "[{ script = \"ucb.rhai\", name = \"maxce\" }]",
            "[\"uniform\"]",
            4,
            "exactly one of `script`",
        ),
        (
            "[{ script = \"maxce\" }]",
            "[\"uniform\"]",
            4,
            "for a built-in write name = \"maxce\"",
        ),
        (
            "[{ script = \"ucb.rhai\", params = { c = [0.1, 0.1] } }]",
            "[\"uniform\"]",
            4,
            "appears twice",
        ),
        (
            "[{ script = \"ucb.rhai\", param = { c = 1 } }]",
            "[\"uniform\"]",
            4,
            "unknown key \"param\"",
        ),
        (
            "[{ script = \"ucb.rhai\", params = { c = { x = 1 } } }]",
            "[\"uniform\"]",
            4,
            "not a number, a boolean or a string",
        ),
        (
            "[3]",
            "[\"uniform\"]",
            4,
            "is not a name, a script path or a table",
        ),
    ];
    for (strategies, priors, line, message) in cases {
        let text = sweep_text(strategies, priors);
        let err = Sweep::parse(&text, &dir.join("bad.toml"))
            .unwrap_err()
            .to_string();
        assert_has(&err, &[&format!("bad.toml:{line}:"), message]);
    }
}

// ---------------------------------------------------------------------------------------------
// import from lib/, and what may stand outside functions.

#[test]
fn scripts_import_modules_from_the_nearest_lib_folder() {
    let dir = folder("imports");
    write(
        &dir,
        "lib/helpers.rhai",
        "// helpers\nimport \"helpers/inner\" as inner;\n\nfn scaled(x) { x * 2.0 + inner::one() }\n",
    );
    write(
        &dir,
        "lib/helpers/inner.rhai",
        "fn one() { 1.0 }\n\nfn fail() {\n    throw \"inner trouble\";\n}\n",
    );
    let strategy = write(
        &dir,
        "strategies/deep/mine.rhai",
        "import \"helpers\" as h;\nconst OFFSET = 10;\n\nfn score(ctx, j) {\n    if ctx.step == 7 { inner_fail(); }\n    h::scaled(j) + global::OFFSET\n}\n\nfn inner_fail() { h::inner::fail() }\n",
    );
    let box4 = layout("serial-4");
    let record = trial(&box4, &strategy, 6).unwrap();
    assert_eq!(record.decisions[4], vec![11.0, 13.0, 15.0, 17.0]);
    // An error inside a module names the module's file and line.
    let err = trial(&box4, &strategy, 9).unwrap_err();
    assert_has(&err, &["step 7:", "inner.rhai:4:5: inner trouble"]);
    // Priors import too.
    let prior = write(
        &dir,
        "strategies/flat.rhai",
        "import \"helpers/inner\" as inner;\nfn prior(ctx, j) { let w = []; w.pad(ctx.n + 1, inner::one()); w }\n",
    );
    trial_on(
        &ScriptHost::default(),
        &box4,
        "random",
        &Params::new(),
        &prior,
        2,
    )
    .unwrap();
}

#[test]
fn imports_that_cannot_be_resolved_are_refused_where_they_are_written() {
    let dir = folder("bad-imports");
    write(
        &dir,
        "lib/cycle_a.rhai",
        "import \"cycle_b\" as b;\nfn a() { 1 }\n",
    );
    write(
        &dir,
        "lib/cycle_b.rhai",
        "import \"cycle_a\" as a;\nfn b() { 2 }\n",
    );
    write(&dir, "lib/busy.rhai", "fn f() { 1 }\n\nlet x = 3;\n");
    write(&dir, "lib/broken.rhai", "fn f() {\n    let = 1;\n}\n");
    let case = |name: &str, import: &str| {
        let path = write(
            &dir,
            name,
            &format!("// imports\n{import}\nfn score(ctx, j) {{ 0 }}\n"),
        );
        load_error(&path)
    };
    assert_has(
        &case("dots.rhai", "import \"../secret\" as s;"),
        &["dots.rhai:2:1: import \"../secret\": a module name is letters, digits and _"],
    );
    assert_has(
        &case("absolute.rhai", "import \"/etc/passwd\" as s;"),
        &["absolute.rhai:2:1:", "a module name is"],
    );
    assert_has(
        &case("missing.rhai", "import \"nope\" as n;"),
        &[
            "missing.rhai:2:1: import \"nope\": there is no ",
            "lib/nope.rhai",
        ],
    );
    assert_has(
        &case("cycle.rhai", "import \"cycle_a\" as a;"),
        &[
            "cycle.rhai:2:1: import \"cycle_a\":",
            "cycle (cycle_a → cycle_b → cycle_a)",
        ],
    );
    assert_has(
        &case("busy.rhai", "import \"busy\" as b;"),
        &[
            "busy.rhai:2:1: import \"busy\":",
            "lib/busy.rhai:3:1: a lib module holds only",
        ],
    );
    assert_has(
        &case("broken.rhai", "import \"broken\" as b;"),
        &[
            "broken.rhai:2:1: import \"broken\":",
            "lib/broken.rhai:2:9: syntax error",
        ],
    );
    assert_has(
        &case("computed.rhai", "fn name() { \"x\" }\nimport name() as n;"),
        &["computed.rhai:3:1: import needs the module's name written out"],
    );
    // No lib/ folder above: the file system is not searched any further.
    let alone = folder("no-lib");
    let path = write(
        &alone,
        "solo.rhai",
        "import \"helpers\" as h;\nfn score(ctx, j) { 0 }\n",
    );
    assert_has(
        &load_error(&path),
        &["solo.rhai:1:1: import \"helpers\": no folder above the script has a lib/ folder"],
    );
    // Drivers run their own code and import nothing.
    let driver = write(&dir, "driver.rhai", "import \"busy\" as b;\nprint(1);\n");
    let err = lockbox::driver::run_driver(Path::new(&driver), &[], &ScriptHost::default(), |_| {})
        .unwrap_err()
        .to_string();
    assert_has(
        &err,
        &["driver.rhai:1:1: a driver script cannot import modules"],
    );
}

#[test]
fn code_outside_functions_is_refused_with_its_line_and_why() {
    let dir = folder("top-level");
    let cases = [
        (
            "loop.rhai",
            "fn select(ctx) { 0 }\n\nloop { }\n",
            "loop.rhai:3:1:",
            "never runs code outside them",
        ),
        (
            "let.rhai",
            "let weight = 2;\nfn select(ctx) { 0 }\n",
            "let.rhai:1:1:",
            "make it a `const` and read it as global::NAME",
        ),
        (
            "call.rhai",
            "fn select(ctx) { 0 }\nprint(\"hello\");\n",
            "call.rhai:2:1:",
            "move this into a function",
        ),
    ];
    for (name, text, at, why) in cases {
        let err = load_error(&write(&dir, name, text));
        assert_has(
            &err,
            &[
                at,
                "holds only `fn` definitions, `import` and `const` outside functions",
                why,
            ],
        );
    }
    let prior = write(
        &dir,
        "prior.rhai",
        "fn prior(ctx, j) { [1, 1, 1, 1, 1] }\nwhile true { }\n",
    );
    let err = resolve::prior(&prior).err().unwrap().to_string();
    assert_has(&err, &["prior.rhai:2:1:"]);
    // A constant is fine, and functions read it as global::NAME.
    let ok = write(
        &dir,
        "const.rhai",
        "const JOINT = 1;\nfn select(ctx) { global::JOINT }\n",
    );
    assert_eq!(
        joints(&trial(&layout("serial-4"), &ok, 2).unwrap()),
        vec![1, 1]
    );
}

// ---------------------------------------------------------------------------------------------
// What ctx shows.

#[test]
fn ctx_shows_the_boxs_public_description_history_and_cell_counts() {
    let dir = folder("ctx");
    let text = r#"
fn check(ok, what) { if !ok { throw what; } }

fn select(ctx) {
    check(ctx.names == ["door1", "slide2", "wheel3", "slide4", "door5"] && ctx.name(1) == "slide2", "names");
    check(ctx.kinds == ["revolute", "prismatic", "revolute", "prismatic", "revolute"] && ctx.kind(2) == "revolute", "kinds");
    check(ctx.range(2) == [0.0, 180.0] && ctx.open_limit(1) == 40.0 && ctx.closed_limit(1) == 0.0, "ranges");
    check(ctx.goals == [4] && ctx.joints == [0, 1, 2, 3, 4], "goals");
    check(ctx.history_from(0).len() == ctx.step && ctx.history_from(ctx.step).is_empty() && ctx.history_from(99).is_empty(), "history_from");
    if ctx.step > 0 {
        check(ctx.history_from(ctx.step - 1)[0].joint == ctx.history[ctx.step - 1].joint, "last step");
    }
    // The history's summaries, against the history itself.
    let last = []; let moved = [];
    for j in 0..ctx.n { last.push(-1); moved.push(-1); }
    let t = 0;
    for step in ctx.history { last[step.joint] = t; if step.moved { moved[step.joint] = t; } t += 1; }
    check(ctx.last_actuated() == last && ctx.last_moved() == moved, "last_actuated, last_moved");
    let others = [1, 2, 3, 4];
    let d = []; for j in others { d.push(ctx.distance(0, j)); }
    let near = []; for i in 0..4 { if tied(d[i], d.min()) { near.push(others[i]); } }
    check(ctx.nearest(0, others) == near && near.len() >= 1 && ctx.nearest(2, [2, 3]) == [2] && ctx.nearest(0, []) == [], "nearest");
    let b = ctx.belief;
    for j in 0..ctx.n {
        let counts = b.counts(j);
        check(counts.len() == ctx.n + 1 && counts[0].len() == 1 && counts[1].len() == 2, "cells per hypothesis");
        // Every hypothesis sees every observation of j in one of its cells.
        for cells in counts {
            let seen = 0;
            for cell in cells { seen += cell[0] + cell[1]; }
            check(seen == b.observations(j), `counts of joint ${j}`);
        }
        // Hypothesis I's one cell: the locked and the free readings of j.
        let locked = 0; let free = 0;
        for step in ctx.history { if step.joint == j && step.observed == true { locked += 1; } if step.joint == j && step.observed == false { free += 1; } }
        check(counts[0][0] == [locked, free], `cell of I for joint ${j}`);
        check((b.expected_entropy_reduction(j) - (b.outcomes(j)[0].p * (b.entropy(j) - b.outcomes(j)[0].belief.entropy(j)) + b.outcomes(j)[1].p * (b.entropy(j) - b.outcomes(j)[1].belief.entropy(j)))).abs() < 1e-15, "entropy reduction");
        check(b.expected_kls()[j] == b.expected_kl(j) && b.expected_kls(b)[j] == b.expected_kl(b, j), "expected_kls");
    }
    ctx.random_joint()
}
"#;
    let path = write(&dir, "ctx.rhai", text);
    trial(&layout("robot"), &path, 12).unwrap();
    // A joint whose open limit is its low end.
    let lo = layout_text_with_lo_open();
    let check = write(
        &dir,
        "lo.rhai",
        "fn select(ctx) {\n    if ctx.open_limit(0) != 0.0 || ctx.closed_limit(0) != 50.0 { throw `limits ${ctx.open_limit(0)}`; }\n    0\n}\n",
    );
    trial(&lo, &check, 1).unwrap();
}

/// A one-joint box whose joint opens towards its low end.
fn layout_text_with_lo_open() -> Layout {
    Layout::parse(
        "name = \"lo\"\n[[joint]]\nname = \"slide\"\nkind = \"prismatic\"\nlocation = [0, 0]\nrange = [0, 50]\nopen = \"lo\"\ninitial = \"closed\"\n",
        "lo.toml",
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

// ---------------------------------------------------------------------------------------------
// print and debug

/// The messages a host's sink receives.
fn collecting_host() -> (ScriptHost, Arc<Mutex<Vec<ScriptMessage>>>) {
    let seen: Arc<Mutex<Vec<ScriptMessage>>> = Arc::default();
    let sink = seen.clone();
    let host = ScriptHost::with_output(ScriptLimits::default(), move |m| {
        sink.lock().unwrap().push(m.clone())
    });
    (host, seen)
}

/// Every message reaches the sink of the host that ran the script, and no other: another
/// host's trial running at the same time, on another thread, prints into its own sink only
/// (no filtering by file is needed, though the test binary runs other tests at once).
#[test]
fn print_and_debug_go_to_the_hosts_sink_with_script_line_and_moment() {
    let dir = folder("print");
    let (host, seen) = collecting_host();
    let (other_host, other_seen) = collecting_host();
    let other = write(
        &dir,
        "other.rhai",
        "fn select(ctx) {\n    print(`other ${ctx.step}`);\n    0\n}\n",
    );
    let serial4 = layout("serial-4");
    let elsewhere = std::thread::spawn(move || {
        trial_on(&other_host, &serial4, &other, &Params::new(), "uniform", 3).unwrap();
    });
    let strategy = write(
        &dir,
        "talk.rhai",
        "fn score(ctx, j) {\n    if j == 0 { print(`step ${ctx.step}`); }\n    if j == 1 { debug([j, 2]); }\n    0\n}\n",
    );
    let prior = write(
        &dir,
        "talking-prior.rhai",
        "fn prior(ctx, j) {\n    print(j);\n    let w = []; w.pad(ctx.n + 1, 1.0); w\n}\n",
    );
    trial_on(
        &host,
        &layout("serial-4"),
        &strategy,
        &Params::new(),
        &prior,
        5,
    )
    .unwrap();
    elsewhere.join().unwrap();
    let messages = seen.lock().unwrap().clone();
    // The other host's: its three steps, nothing of this host's scripts.
    let others: Vec<String> = other_seen
        .lock()
        .unwrap()
        .iter()
        .map(|m| m.to_string())
        .collect();
    assert_eq!(others.len(), 3, "{others:?}");
    assert!(
        others.iter().all(|m| m.contains("other.rhai:2:5: step ")),
        "{others:?}"
    );
    assert!(others[2].ends_with("step 2: other 2"), "{others:?}");
    let prints: Vec<String> = messages.iter().map(|m| m.to_string()).collect();
    let of = |script: &str| {
        messages
            .iter()
            .filter(|m| m.script.ends_with(script))
            .collect::<Vec<_>>()
    };
    let priors = of("talking-prior.rhai");
    assert_eq!(priors.len(), 4, "{prints:?}");
    assert_eq!(priors[2].moment, Moment::Prior(2));
    assert_eq!(
        (priors[2].line, priors[2].column, priors[2].text.as_str()),
        (2, 5, "2")
    );
    assert_eq!(
        priors.len() + of("talk.rhai").len(),
        messages.len(),
        "{prints:?}"
    );
    let talk = of("talk.rhai");
    // Joints are scored from step 4 (untried first): one print and one debug per decision.
    assert_eq!(talk.len(), 2, "{prints:?}");
    assert_eq!(
        (talk[0].moment, talk[0].line, talk[0].text.as_str()),
        (Moment::Step(4), 2, "step 4")
    );
    assert!(talk[1].debug && talk[1].text == "[1, 2]", "{prints:?}");
    assert!(
        prints
            .iter()
            .any(|p| p.ends_with("talk.rhai:3:17: step 4: [debug] [1, 2]")),
        "{prints:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// The command line.

fn lockbox(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .current_dir(repo())
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn lockbox_run_takes_parameters_shows_scores_and_writes_decisions() {
    let dir = folder("cli");
    let (ok, stdout, stderr) = lockbox(&[
        "run",
        "--lockbox",
        "lockboxes/serial-4.toml",
        "--strategy",
        "strategies/expectimax.rhai",
        "--param",
        "depth=1",
        "--steps",
        "6",
        "--trace",
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("strategy strategies/expectimax.rhai(depth=1)"),
        "{stdout}"
    );
    let scored: Vec<&str> = stdout
        .lines()
        .filter(|l| l.trim_start().starts_with("scores"))
        .collect();
    assert_eq!(scored.len(), 2, "{stdout}");
    assert!(
        scored[0].contains("*: ") && scored[0].contains("3: "),
        "{stdout}"
    );

    let decisions = dir.join("decisions.csv");
    let (ok, _, stderr) = lockbox(&[
        "run",
        "--lockbox",
        "lockboxes/serial-4.toml",
        "--strategy",
        "maxce",
        "--steps",
        "6",
        "--trace",
        decisions.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let rows = fs::read_to_string(&decisions).unwrap();
    assert!(
        rows.starts_with("lockbox,prior,strategy,trial,step,joint,score,chosen,components\n"),
        "{rows}"
    );
    assert_eq!(rows.lines().count(), 1 + 2 * 4);

    let prior = write(&dir, "p.rhai", "fn params() { #{ w: 1.0 } }\nfn prior(ctx, j) { print(ctx.params.w); let w = []; w.pad(ctx.n + 1, ctx.params.w); w }\n");
    let (ok, stdout, stderr) = lockbox(&[
        "run",
        "--lockbox",
        "lockboxes/serial-4.toml",
        "--strategy",
        "random",
        "--prior",
        &prior,
        "--prior-param",
        "w=3",
        "--steps",
        "1",
    ]);
    assert!(ok, "{stderr}");
    // The parameter as the script runs with it: its default is a float, so 3 is 3.0.
    assert!(
        stdout.contains(&format!("prior {prior}(w=3.0)")),
        "{stdout}"
    );
    assert!(
        stderr.contains("p.rhai:2:20: prior of joint 0: 3.0"),
        "{stderr}"
    );
    let (ok, _, stderr) = lockbox(&[
        "run",
        "--lockbox",
        "lockboxes/serial-4.toml",
        "--strategy",
        "strategies/expectimax.rhai",
        "--param",
        "depht=2",
    ]);
    assert!(
        !ok && stderr.contains("parameter \"depht\" is not declared"),
        "{stderr}"
    );
    let (ok, _, stderr) = lockbox(&[
        "run",
        "--lockbox",
        "lockboxes/serial-4.toml",
        "--strategy",
        "random",
        "--param",
        "oops",
    ]);
    assert!(!ok && stderr.contains("write name=value"), "{stderr}");
}

#[test]
fn properties_of_ctx_beliefs_and_outcomes_are_read_only() {
    let dir = folder("read-only");
    let box4 = layout("serial-4");
    for (name, line) in [
        ("push.rhai", "ctx.history.push(1);"),
        (
            "assign.rhai",
            "ctx.belief = ctx.belief.at(ctx.config.flipped(0));",
        ),
        ("names.rhai", "ctx.names.push(\"extra\");"),
        (
            "outcome.rhai",
            "let o = ctx.belief.outcomes(0)[0]; o.belief = ctx.belief;",
        ),
    ] {
        let path = write(
            &dir,
            name,
            &format!("fn select(ctx) {{\n    {line}\n    0\n}}\n"),
        );
        let err = trial(&box4, &path, 1).unwrap_err();
        assert_has(
            &err,
            &[
                &format!("{name}:2:"),
                "is read-only: copy it into a variable",
            ],
        );
    }
    // Reading through properties, and changing a copy, are fine.
    let path = write(
        &dir,
        "copy.rhai",
        "fn select(ctx) {\n    let h = ctx.history; h.push(1);\n    let n = ctx.names.len() + ctx.belief.posterior(0).len();\n    ctx.config.is_open(0); ctx.belief.config.flipped(1);\n    if n != 9 { throw n; }\n    0\n}\n",
    );
    trial(&box4, &path, 2).unwrap();
}

#[test]
fn a_score_script_scores_every_joint_of_a_large_box() {
    // Up to 16 joints the host writes the calls out; beyond, it loops: the same scores.
    let dir = folder("large");
    let mut text = "name = \"serial-20\"\n".to_string();
    for i in 0..20 {
        text += &format!("[[joint]]\nname = \"j{i}\"\nkind = \"revolute\"\nlocation = [{i}, 0]\nrange = [0, 90]\n");
    }
    for i in 1..20 {
        text += &format!(
            "[[rule]]\nlocker = \"j{}\"\ntarget = \"j{i}\"\ninterval = [0, 45]\n",
            i - 1
        );
    }
    let big = Layout::parse(&text, "serial-20.toml").unwrap();
    let script = write(
        &dir,
        "index.rhai",
        "fn untried_first() { false }\nfn score(ctx, j) { j * 1.0 }\n",
    );
    let record = trial(&big, &script, 2).unwrap();
    let expected: Vec<f64> = (0..20).map(|j| j as f64).collect();
    assert_eq!(record.decisions[0], expected);
    assert_eq!(joints(&record), vec![19, 19]);
}

#[test]
fn scripts_see_parent_sets_and_prior_scripts_weigh_them() {
    let dir = folder("parent-sets");
    // A prior favouring the empty set and the pairs, by the sets the context lists.
    let prior = write(
        &dir,
        "pairs.rhai",
        "fn prior(ctx, j) {\n    if ctx.parents != 2 { throw \"expected pairs\"; }\n    \
         ctx.hypotheses.map(|s| if s.len() == 1 { 1.0 } else { 2.0 })\n}\n",
    );
    let robot = common::repo()
        .join("lockboxes/robot.toml")
        .display()
        .to_string();
    let driver = write(
        &dir,
        "sets.rhai",
        &format!(
            "let layout = load_layout({robot:?});\n\
             let b = new_belief(layout, {prior:?}, 0.1, 2);\n\
             print(b.parent_sets.len());\n\
             print(b.parent_sets[5]);\n\
             print(b.hypotheses[15]);\n\
             print(b.posterior(0)[0]);\n\
             print(b.posterior(0)[1]);\n\
             let run = run_trial(layout, \"maxce\", \"uniform\", 100, 3, 0.1, 2);\n\
             print(run.last.classified);\n\
             new_belief(layout, \"uniform\", 0.1, 4);\n"
        ),
    );
    let printed = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let sink = printed.clone();
    let err = lockbox::driver::run_driver(
        Path::new(&driver),
        &[],
        &ScriptHost::default(),
        move |line| sink.lock().unwrap().push(line.to_string()),
    )
    .unwrap_err()
    .to_string();
    // 16 sets for 5 joints: none, five singles ([4] is index 5), ten pairs (j3+j4 the last).
    let lines = printed.lock().unwrap().clone();
    // Weights 2 (I and the 10 pairs) and 1 (the 5 singles): 2/27 and 1/27.
    assert_eq!(lines[..3], ["16", "[4]", "j3+j4"]);
    assert_eq!(lines[3].parse::<f64>().unwrap(), 2.0 / 27.0);
    assert_eq!(lines[4].parse::<f64>().unwrap(), 1.0 / 27.0);
    assert_eq!(lines[5], "5.0");
    assert_has(
        &err,
        &["new_belief: 4 is not a parent-set size the belief has"],
    );
}

/// A parameter is its value, however it is written: `c = [2]` and `c = [2.0]` for a script
/// whose default is a float are one policy, labelled `tie(c=2.0)`, meeting the same random
/// numbers — and so byte-identical results. (Before, the integer gave the label `tie(c=2)` and
/// other seeds.) The score is the constant `c`, so every decision is a tie broken by the
/// policy's generator: any difference of seeds would show in the chosen joints. The same
/// holds for `lockbox run --param c=2` and `--param c=2.0`.
#[test]
fn an_integer_and_a_float_of_one_value_are_one_label_and_one_result() {
    let dir = folder("canonical");
    write(
        &dir,
        "tie.rhai",
        "fn params() { #{ c: 0.5 } }\nfn score(ctx, j) { ctx.params.c }\n",
    );
    let mut outputs = Vec::new();
    for (name, value) in [("int", "2"), ("float", "2.0")] {
        let text = sweep_text(
            &format!("[{{ script = \"tie.rhai\", params = {{ c = [{value}] }} }}]"),
            "[\"uniform\"]",
        )
        .replace("name = \"grid\"", &format!("name = \"{name}\""));
        let path = dir.join(format!("{name}.toml"));
        fs::write(&path, &text).unwrap();
        let out = dir.join(format!("out-{name}"));
        let status = Command::new(env!("CARGO_BIN_EXE_lockbox"))
            .args(["sweep"])
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(status.status.success(), "{status:?}");
        outputs.push(out);
    }
    for file in ["steps.csv", "trials.csv"] {
        let int = fs::read_to_string(outputs[0].join(file)).unwrap();
        let float = fs::read_to_string(outputs[1].join(file)).unwrap();
        assert!(int.contains("tie(c=2.0)"), "{file}: {int}");
        assert_eq!(int, float, "{file}");
    }

    let run = |value: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
            .args(["run", "--lockbox", &shipped("lockboxes/serial-4.toml")])
            .args(["--strategy", &dir.join("tie.rhai").display().to_string()])
            .args([
                "--param",
                &format!("c={value}"),
                "--steps",
                "8",
                "--seed",
                "4",
            ])
            .output()
            .unwrap();
        assert!(out.status.success(), "{out:?}");
        String::from_utf8(out.stdout).unwrap()
    };
    let int = run("2");
    assert!(
        int.lines().next().unwrap().contains("tie.rhai(c=2.0)"),
        "{int}"
    );
    assert_eq!(int, run("2.0"));
}

/// A driver passes script parameters: `new_strategy(path, layout, seed, #{ c: … })` gives a
/// strategy whose name carries them (canonical: the integer 2 is the float the script
/// declares), and `run_trial(layout, #{ strategy, params, model, … })` runs the trial that
/// `lockbox run` runs with the same settings — the same joints, step by step.
#[test]
fn a_driver_passes_script_parameters_and_a_whole_trial_specification() {
    let dir = folder("driver-params");
    // Scores that depend on c: with c = 0 every joint ties (uniform draws), with c > 0 the
    // joint with the highest index wins (until it has been tried); c changes the choices.
    let tie = write(
        &dir,
        "lean.rhai",
        "fn params() { #{ c: 0.5 } }\nfn score(ctx, j) { ctx.params.c * j }\n",
    );
    let robot = shipped("lockboxes/robot.toml");
    let driver = write(
        &dir,
        "params.rhai",
        &format!(
            "let layout = load_layout({robot:?});\n\
             let s = new_strategy({tie:?}, layout, 4, #{{ c: 2 }});\n\
             print(s.name);\n\
             let run = run_trial(layout, #{{ strategy: {tie:?}, params: #{{ c: 0.0 }}, \
                 steps: 8, seed: 4, model: \"study\" }});\n\
             print(run.joints);\n\
             run_trial(layout, #{{ strategy: \"maxce\", colour: 1 }});\n"
        ),
    );
    let printed = Arc::new(Mutex::new(Vec::new()));
    let sink = printed.clone();
    let err = lockbox::driver::run_driver(
        Path::new(&driver),
        &[],
        &ScriptHost::default(),
        move |line| sink.lock().unwrap().push(line.to_string()),
    )
    .unwrap_err()
    .to_string();
    assert_has(
        &err,
        &["run_trial: unknown option \"colour\"", "strategy, params"],
    );
    let lines = printed.lock().unwrap().clone();
    assert_eq!(lines[0], "lean(c=2.0)");

    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .args(["run", "--lockbox", &robot, "--strategy", &tie])
        .args(["--param", "c=0.0", "--model", "study"])
        .args(["--steps", "8", "--seed", "4", "--csv"])
        .arg(dir.join("run.csv"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let csv = fs::read_to_string(dir.join("run.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = header.iter().position(|c| *c == "joint").unwrap();
    let joints: Vec<String> = csv
        .lines()
        .skip(2)
        .map(|l| l.split(',').nth(column).unwrap().to_string())
        .collect();
    assert_eq!(lines[1], format!("[{}]", joints.join(", ")), "{csv}");
}
