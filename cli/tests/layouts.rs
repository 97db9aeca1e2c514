//! End-to-end checks of layout loading: the shipped layouts, every kind of invalid file, and the
//! `lockbox validate` command.

use std::path::{Path, PathBuf};
use std::process::Command;

use lockbox::config::Config;
use lockbox::layout::{JointKind, Layout, LayoutError, Limit};

mod common;
use common::{load_layout as load, repo, shipped_layout_files as shipped};

fn lockboxes_dir() -> PathBuf {
    repo().join("lockboxes")
}

// ---------------------------------------------------------------------------------------------
// The reference set (docs/model.md §5).

#[test]
fn every_shipped_layout_validates() {
    let files = shipped();
    let mut names: Vec<String> = files
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    // The reference set, the study's variant of the robot box (docs/reproducing-the-study.md),
    // and the boxes whose joints have two lockers (multi-parent beliefs).
    let mut expected: Vec<String> = ["robot", "robot-study", "pairs-5", "either-5", "crossed-5"]
        .map(String::from)
        .to_vec();
    for family in ["serial", "zigzag", "ngram"] {
        for n in 4..=6 {
            expected.push(format!("{family}-{n}"));
            expected.push(format!("{family}-{n}-opened-one"));
        }
    }
    names.sort();
    expected.sort();
    assert_eq!(names, expected);
    for path in &files {
        let layout = Layout::load(path).unwrap_or_else(|err| panic!("{err}"));
        // The file's name is the layout's name, and every family is set explicitly.
        assert_eq!(path.file_stem().unwrap().to_str().unwrap(), layout.name());
        let text = std::fs::read_to_string(path).unwrap();
        assert!(
            text.contains(&format!("family = \"{}\"", layout.family())),
            "{}",
            layout.name()
        );
        assert!(
            layout.noise().is_exact(),
            "{}: shipped layouts are noise-free",
            layout.name()
        );
    }
}

#[test]
fn chains_lock_each_joint_on_the_previous_one() {
    for family in ["serial", "zigzag", "ngram"] {
        for n in 4..=6 {
            for opened_one in [false, true] {
                let suffix = if opened_one { "-opened-one" } else { "" };
                let layout = load(&format!("{family}-{n}{suffix}.toml"));
                let truth = layout.truth();
                assert_eq!(layout.family(), family);
                assert_eq!(layout.n_joints(), n);
                assert_eq!(layout.goals(), &[n - 1]);
                assert_eq!(layout.initial_config(), Config::CLOSED, "all start closed");
                for j in 0..n {
                    let expected: Vec<usize> = if j == 0 { vec![] } else { vec![j - 1] };
                    assert_eq!(truth.lockers(j), expected.as_slice());
                }
                for rule in truth.rules() {
                    let inverted = opened_one && rule.target == 1;
                    assert_eq!(rule.engages_when_closed, !inverted);
                    assert_eq!(rule.engages_when_open, inverted);
                    assert_eq!(rule.probability, 1.0);
                }
                // At the start: opened-one leaves joints 0 and 1 free, otherwise only joint 0.
                let free: Vec<usize> = (0..n)
                    .filter(|&j| !truth.is_locked(j, &Config::CLOSED))
                    .collect();
                assert_eq!(free, if opened_one { vec![0, 1] } else { vec![0] });
            }
        }
    }
}

#[test]
fn arrangements_place_joints_as_documented() {
    let serial = load("serial-5.toml");
    assert_eq!(
        coordinates(&serial),
        vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]]
    );

    let zigzag = load("zigzag-4.toml");
    assert_eq!(
        coordinates(&zigzag),
        vec![[0.0, 0.0], [1.0, 1.0], [0.0, 2.0], [1.0, 3.0]]
    );

    // n = 5: order 0, 3, 1, 4, 2 around the circle, so slot s holds joint order[s] and every
    // chain neighbour pair is two slots apart: the largest gap on a 5-circle, 2·sin(72°) ≈ 1.902.
    let ngram = load("ngram-5.toml");
    let order = [0, 3, 1, 4, 2];
    for (slot, &joint) in order.iter().enumerate() {
        let angle = std::f64::consts::TAU * slot as f64 / 5.0;
        let location = ngram.locations()[joint];
        let [x, y] = *location.coordinates() else {
            panic!("n-gram locations are planar")
        };
        assert!((x - angle.cos()).abs() < 1e-3 && (y - angle.sin()).abs() < 1e-3);
    }
    for j in 1..5 {
        let d = ngram.distance(j - 1, j);
        assert!(
            (d - 2.0 * 72f64.to_radians().sin()).abs() < 1e-3,
            "joints {} and {j}: {d}",
            j - 1
        );
    }
    // n = 6: order 0, 3, 1, 4, 2, 5 — joints 2 and 3 sit opposite.
    let ngram6 = load("ngram-6.toml");
    assert!((ngram6.distance(2, 3) - 2.0).abs() < 1e-3);
}

#[test]
fn robot_lockbox_is_two_to_one() {
    let robot = load("robot.toml");
    assert_eq!(robot.family(), "robot");
    assert_eq!(
        robot.names(),
        ["door1", "slide2", "wheel3", "slide4", "door5"]
    );
    let kinds: Vec<JointKind> = robot.joints().iter().map(|j| j.info.kind).collect();
    use JointKind::{Prismatic as P, Revolute as R};
    assert_eq!(kinds, [R, P, R, P, R]);
    assert_eq!(
        coordinates(&robot),
        vec![[6.0, 1.2], [6.8, 4.0], [6.8, 6.5], [4.0, 6.5], [2.2, 7.0]]
    );
    assert!(robot.joints().iter().all(|j| j.info.open == Limit::Hi));
    assert_eq!(robot.goals(), &[4]);
    assert_eq!(robot.initial_config(), Config::CLOSED);
    let truth = robot.truth();
    let lockers: Vec<Vec<usize>> = (0..5).map(|j| truth.lockers(j).to_vec()).collect();
    // Joint j is locked by j−1 (closed) and, for j = 0, 1, 2, by j+1 (open).
    assert_eq!(
        lockers,
        vec![vec![1], vec![0, 2], vec![1, 3], vec![2], vec![3]]
    );
    for rule in truth.rules() {
        let next_while_closed = rule.target == rule.locker + 1;
        assert_eq!(rule.engages_when_closed, next_while_closed);
        assert_eq!(rule.engages_when_open, !next_while_closed);
    }
}

#[test]
fn readme_example_parses() {
    let readme = std::fs::read_to_string(lockboxes_dir().join("README.md")).unwrap();
    let start = readme.find("```toml\n").unwrap() + "```toml\n".len();
    let end = start + readme[start..].find("```").unwrap();
    let layout = Layout::parse(&readme[start..end], "README.md").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(layout.name(), "mybox-3");
    assert_eq!(layout.family(), "mybox");
    assert_eq!(layout.n_joints(), 3);
    assert_eq!(layout.rules().len(), 2);
    assert_eq!(layout.rules()[1].probability, 0.9);
    assert_eq!(layout.goals(), &[2]);
}

// ---------------------------------------------------------------------------------------------
// Invalid layouts: each error names the file, the line and the key.

/// A valid two-joint layout; the tests below break one line of it. Line numbers are 1-based.
const BASE: &str = r#"name = "pair-2"
goals = ["slide"]

[[joint]]
name = "door"
kind = "revolute"
location = [0, 0]
range = [0, 90]

[[joint]]
name = "slide"
kind = "prismatic"
location = [1, 0]
range = [0, 40]

[[rule]]
locker = "door"
target = "slide"
interval = [0, 45]
"#;

/// `BASE` with line `line` (1-based) replaced by `with`.
fn base_with(line: usize, with: &str) -> String {
    let mut lines: Vec<&str> = BASE.lines().collect();
    lines[line - 1] = with;
    lines.join("\n") + "\n"
}

/// `BASE` with `extra` appended.
fn base_plus(extra: &str) -> String {
    format!("{BASE}{extra}")
}

#[track_caller]
fn expect_error(text: &str, line: usize, words: &[&str]) -> LayoutError {
    let err = match Layout::parse(text, "lockboxes/mine.toml") {
        Ok(_) => panic!("expected an error at line {line}, the layout was accepted:\n{text}"),
        Err(err) => err,
    };
    let shown = err.to_string();
    assert!(
        shown.starts_with(&format!("lockboxes/mine.toml:{line}: ")),
        "wrong place: {shown}\n{text}"
    );
    assert_eq!(err.line(), Some(line));
    for word in words {
        assert!(shown.contains(word), "{shown:?} does not mention {word:?}");
    }
    assert!(!shown.contains('\n'), "one line: {shown:?}");
    err
}

#[test]
fn base_layout_is_valid() {
    let layout = Layout::parse(BASE, "mine.toml").unwrap();
    assert_eq!(layout.names(), ["door", "slide"]);
    assert_eq!(layout.joint_index("slide"), Some(1));
    assert_eq!(layout.joint_index("lid"), None);
}

#[test]
fn unknown_joint_names_in_rules() {
    let err = expect_error(
        &base_with(17, r#"locker = "slide9""#),
        17,
        &["`locker`", r#""slide9""#, "does not define", "door, slide"],
    );
    assert_eq!(
        err.to_string(),
        "lockboxes/mine.toml:17: lock rule `locker` names joint \"slide9\", which the layout does \
         not define; use one of: door, slide"
    );
    expect_error(
        &base_with(18, r#"target = "lid""#),
        18,
        &["`target`", r#""lid""#],
    );
}

#[test]
fn duplicate_joint_names() {
    expect_error(
        &base_with(11, r#"name = "door""#),
        11,
        &["`name`", r#""door""#, "twice", "line 5"],
    );
}

#[test]
fn bad_joint_names() {
    expect_error(
        &base_with(5, r#"name = "front door""#),
        5,
        &["`name`", "front door"],
    );
    expect_error(&base_with(5, r#"name = "7""#), 5, &["`name`", "digits"]);
    expect_error(&base_with(5, r#"name = """#), 5, &["`name`", "empty"]);
    expect_error(&base_with(1, r#"name = "a,b""#), 1, &["`name`", "a,b"]);
}

#[test]
fn intervals_outside_the_lockers_range() {
    expect_error(
        &base_with(19, "interval = [0, 120]"),
        19,
        &["`interval`", "[0, 120]", "[0, 90]", r#""door""#],
    );
    expect_error(&base_with(19, "interval = [-1, 10]"), 19, &["`interval`"]);
    expect_error(
        &base_with(19, "interval = [50, 10]"),
        19,
        &["`interval`", "reversed"],
    );
    expect_error(
        &base_with(19, "interval = [10]"),
        19,
        &["`interval`", "[a, b]"],
    );
}

#[test]
fn ranges_must_be_ordered_pairs() {
    expect_error(&base_with(8, "range = [90, 0]"), 8, &["`range`", "lo < hi"]);
    expect_error(&base_with(8, "range = [5, 5]"), 8, &["`range`"]);
    expect_error(
        &base_with(8, "range = [0, 90, 180]"),
        8,
        &["`range`", "3 numbers"],
    );
    expect_error(
        &base_with(7, "location = [0]"),
        7,
        &["`location`", "[x, y]"],
    );
}

#[test]
fn initial_positions_outside_the_range() {
    let text = base_plus("").replace("range = [0, 40]", "range = [0, 40]\ninitial = 55");
    expect_error(&text, 15, &["`initial`", "55", "[0, 40]"]);
    let text = base_plus("").replace("range = [0, 90]", "range = [0, 90]\ninitial = -5");
    expect_error(&text, 9, &["`initial`", "-5"]);
    let text = base_plus("").replace("range = [0, 90]", "range = [0, 90]\ninitial = \"ajar\"");
    expect_error(&text, 9, &["`initial`", "ajar"]);
}

#[test]
fn block_positions_outside_the_targets_range() {
    expect_error(
        &base_plus("block_at = 60\n"),
        20,
        &["`block_at`", "60", "[0, 40]", "slide"],
    );
    expect_error(
        &base_plus("block_at = 40\n"),
        20,
        &["`block_at`", "strictly inside"],
    );
}

#[test]
fn non_finite_numbers() {
    expect_error(&base_with(8, "range = [0, nan]"), 8, &["`range`", "NaN"]);
    expect_error(&base_with(8, "range = [-inf, 90]"), 8, &["`range`", "inf"]);
    expect_error(
        &base_with(7, "location = [inf, 0]"),
        7,
        &["`location`", "inf"],
    );
    expect_error(
        &base_with(19, "interval = [0, nan]"),
        19,
        &["`interval`", "NaN"],
    );
    expect_error(
        &base_plus("probability = nan\n"),
        20,
        &["`probability`", "NaN"],
    );
    let text = base_plus("").replace("range = [0, 90]", "range = [0, 90]\ninitial = inf");
    expect_error(&text, 9, &["`initial`", "inf"]);
    expect_error(&base_plus("block_at = nan\n"), 20, &["`block_at`", "NaN"]);
}

#[test]
fn probabilities_outside_0_1() {
    expect_error(
        &base_plus("probability = 1.5\n"),
        20,
        &["`probability`", "1.5", "0 to 1"],
    );
    expect_error(
        &base_plus("probability = -0.1\n"),
        20,
        &["`probability`", "-0.1"],
    );
    expect_error(
        &base_plus("\n[noise]\nfalse_free = 2\n"),
        22,
        &["`false_free`", "2"],
    );
    expect_error(
        &base_plus("\n[noise]\nfalse_locked = -1\n"),
        22,
        &["`false_locked`"],
    );
    expect_error(
        &base_plus("\n[noise]\nfalse_free = 0.1\n\n[noise.failure]\ngrasp = 1.01\n"),
        25,
        &["`grasp`", "1.01"],
    );
}

#[test]
fn no_joints() {
    expect_error("name = \"empty\"\n", 1, &["no joints", "[[joint]]"]);
    expect_error("name = \"empty\"\njoint = []\n", 1, &["no joints"]);
}

#[test]
fn too_many_joints() {
    // The limit is what a trial's belief can hold in memory (6,192 joints in 4 GiB).
    let n = lockbox::config::MAX_JOINTS + 1;
    let mut text = String::from("name = \"big\"\n");
    for j in 0..n {
        text += &format!(
            "[[joint]]\nname = \"j{j}\"\nkind = \"revolute\"\nlocation = [{j}, 0]\nrange = [0, 1]\n"
        );
    }
    // Joint 6192 (the 6193rd) starts at line 2 + 6192·5.
    expect_error(
        &text,
        2 + (n - 1) * 5,
        &["6193 joints", "4.0 GiB", "at most 6192 joints"],
    );
}

#[test]
fn a_box_of_two_hundred_joints_loads_validates_and_runs() {
    let layout = load("large/serial-200.toml");
    assert_eq!(layout.n_joints(), 200);
    let truth = layout.truth();
    // Only joint 0 is free at the start; joint 199 moves once joint 198 is open.
    let free: Vec<usize> = (0..200)
        .filter(|&j| !truth.is_locked(j, &layout.initial_config()))
        .collect();
    assert_eq!(free, vec![0]);
    assert!(!truth.is_locked(199, &Config::from_open((0..200).map(|j| j == 198))));
    // A trial past the untried phase: every joint once, then maxce's own choices.
    let out = Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .current_dir(repo())
        .args(["run", "--lockbox", "lockboxes/large/serial-200.toml"])
        .args(["--strategy", "maxce", "--steps", "205"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("\n 205  "), "{stdout}");
    assert!(
        stdout.contains("j199"),
        "every joint is tried once: {stdout}"
    );
}

#[test]
fn goals_naming_unknown_joints() {
    expect_error(
        &base_with(2, r#"goals = ["lid"]"#),
        2,
        &["`goals`", r#""lid""#, "does not define", "door, slide"],
    );
    // A goal on a later line of a multi-line array is placed on that line.
    let text = base_with(2, "goals = [\n  \"slide\",\n  \"nut\",\n]");
    expect_error(&text, 4, &["`goals`", r#""nut""#]);
    expect_error(&base_with(2, "goals = []"), 2, &["`goals`", "empty"]);
    expect_error(
        &base_with(2, r#"goals = ["slide", "slide"]"#),
        2,
        &["`goals`", "twice"],
    );
}

#[test]
fn unknown_keys() {
    expect_error(&base_with(8, "rnage = [0, 90]"), 8, &["rnage", "range"]);
    expect_error(&base_with(2, "goal = [\"slide\"]"), 2, &["goal", "goals"]);
    expect_error(
        &base_plus("probabilty = 0.5\n"),
        20,
        &["probabilty", "probability"],
    );
    expect_error(
        &base_plus("\n[noise]\nfalse_lock = 0.1\n"),
        22,
        &["false_lock", "false_locked"],
    );
    expect_error(
        &base_plus("\n[noise.failure]\nslip = 0.1\n"),
        22,
        &["slip", "grasp"],
    );
    expect_error(
        &base_plus("\n[[rules]]\nlocker = \"door\"\n"),
        21,
        &["rules", "rule"],
    );
}

#[test]
fn bad_kinds_limits_and_types() {
    expect_error(
        &base_with(6, r#"kind = "hinge""#),
        6,
        &["`kind`", "hinge", "revolute"],
    );
    let text = base_plus("").replace("range = [0, 40]", "range = [0, 40]\nopen = \"top\"");
    expect_error(&text, 15, &["`open`", "top", "\"lo\""]);
    expect_error(
        &base_with(8, r#"range = [0, "ninety"]"#),
        8,
        &["`range`", "ninety"],
    );
    expect_error(&base_with(8, r#"range = "0..90""#), 8, &["`range`"]);
    expect_error(&base_with(1, "name = 3"), 1, &["`name`"]);
    expect_error(&base_with(6, ""), 4, &["missing", "`kind`"]);
    expect_error(&base_with(1, ""), 1, &["missing", "`name`"]);
}

#[test]
fn syntax_errors_name_the_line() {
    expect_error(&base_with(10, "[[joint]"), 10, &[]);
    expect_error(&base_with(6, "kind = revolute"), 6, &[]);
    expect_error(
        &base_with(12, r#"name = "x""#),
        12,
        &["duplicate", "`name`"],
    );
}

#[test]
fn unreadable_files_name_the_path() {
    let err = Layout::load(Path::new("no/such/layout.toml")).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("no/such/layout.toml: cannot read"),
        "{err}"
    );
    assert_eq!(err.line(), None);
}

#[test]
fn optional_keys_take_their_defaults() {
    let text = r#"
        name = "lone-1"
        [[joint]]
        name = "door"
        kind = "revolute"
        location = [0, 0]
        range = [-90, 0]
        open = "lo"
    "#;
    let layout = Layout::parse(text, "lone.toml").unwrap();
    assert_eq!(layout.family(), "lone");
    assert_eq!(layout.description(), "");
    assert_eq!(layout.goals(), &[0], "the last joint");
    assert!(layout.rules().is_empty());
    let door = &layout.joints()[0];
    assert_eq!(
        (door.info.open_limit(), door.info.closed_limit()),
        (-90.0, 0.0)
    );
    assert_eq!(door.initial, 0.0, "starts closed");
    assert_eq!(layout.initial_config(), Config::CLOSED);
}

// ---------------------------------------------------------------------------------------------
// `lockbox validate`.

#[test]
fn validate_command_reports_each_file() {
    let exe = env!("CARGO_BIN_EXE_lockbox");
    let files = shipped();
    let out = Command::new(exe)
        .arg("validate")
        .args(&files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.lines().count(), files.len());
    let robot = files.iter().find(|p| p.ends_with("robot.toml")).unwrap();
    assert!(
        stdout.contains(&format!("{}: ok: 5 joints, 7 rules", robot.display())),
        "{stdout}"
    );

    let dir = std::env::temp_dir().join(format!("lockbox-validate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("mine.toml");
    std::fs::write(&bad, base_with(17, r#"locker = "slide9""#)).unwrap();
    let out = Command::new(exe)
        .arg("validate")
        .arg(robot)
        .arg(&bad)
        .output()
        .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(lines[0].ends_with("ok: 5 joints, 7 rules"));
    assert!(
        lines[1].starts_with(&format!("{}:17: lock rule `locker`", bad.display())),
        "{stdout}"
    );
}

/// The layout's joint locations as coordinate arrays.
fn coordinates(layout: &Layout) -> Vec<Vec<f64>> {
    layout
        .locations()
        .iter()
        .map(|l| l.coordinates().to_vec())
        .collect()
}

#[test]
fn locations_may_be_three_dimensional_but_not_mixed() {
    let joint = |name: &str, location: &str| {
        format!("[[joint]]\nname = \"{name}\"\nkind = \"revolute\"\nlocation = {location}\nrange = [0, 90]\n")
    };
    let spatial = format!(
        "name = \"space-2\"\n{}{}",
        joint("a", "[0, 0, 0]"),
        joint("b", "[2, 3, 6]")
    );
    let layout = Layout::parse(&spatial, "space-2.toml").unwrap();
    assert_eq!(layout.locations()[1].coordinates(), &[2.0, 3.0, 6.0]);
    // √(2² + 3² + 6²) = 7.
    assert_eq!(layout.distance(0, 1), 7.0);

    let mixed = format!(
        "name = \"mixed-2\"\n{}{}",
        joint("a", "[0, 0]"),
        joint("b", "[2, 3, 6]")
    );
    let err = Layout::parse(&mixed, "mixed-2.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("mixed-2.toml:10:")
            && err.contains("has 3 coordinates but joint \"a\" has 2")
            && err.contains("[x, y, z]"),
        "{err}"
    );
    let four = format!("name = \"four-1\"\n{}", joint("a", "[0, 0, 0, 0]"));
    let err = Layout::parse(&four, "four-1.toml").unwrap_err().to_string();
    assert!(err.contains("has 4 numbers; write it as [x, y]"), "{err}");
}

/// Three revolute joints a, b, c on a line, and `rules` as TOML.
fn three_joints(name: &str, initial_b: &str, rules: &str) -> String {
    let joint = |n: &str, x: u8, extra: &str| {
        format!("[[joint]]\nname = \"{n}\"\nkind = \"revolute\"\nlocation = [{x}, 0]\nrange = [0, 90]\n{extra}")
    };
    format!(
        "name = \"{name}\"\n{}{}{}{rules}",
        joint("a", 0, ""),
        joint("b", 1, initial_b),
        joint("c", 2, "")
    )
}

fn rule(locker: &str, target: &str, interval: &str) -> String {
    format!("[[rule]]\nlocker = \"{locker}\"\ntarget = \"{target}\"\ninterval = {interval}\n")
}

#[test]
fn validate_warns_about_boxes_that_can_never_be_opened() {
    let tmp = tempfile::tempdir().unwrap();
    let cycle = [
        rule("a", "b", "[0, 45]"),
        rule("b", "c", "[0, 45]"),
        rule("c", "a", "[0, 45]"),
    ]
    .concat();
    let selfish = rule("c", "c", "[0, 90]");
    let files = [
        ("cycle.toml", three_joints("cycle-3", "", &cycle)),
        ("selfish.toml", three_joints("selfish-3", "", &selfish)),
    ];
    for (file, text) in &files {
        std::fs::write(tmp.path().join(file), text).unwrap();
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .arg("validate")
        .args(files.iter().map(|(f, _)| tmp.path().join(f)))
        .arg(repo().join("lockboxes/robot.toml"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(
        lines[0].contains("cycle.toml: warning:")
            && lines[0].contains("never be opened")
            && lines[0].contains("never move: \"a\", \"b\", \"c\""),
        "{stdout}"
    );
    assert!(
        lines[1].contains("selfish.toml: warning:") && lines[1].contains("never move: \"c\""),
        "{stdout}"
    );
    assert!(
        lines[2].ends_with("robot.toml: ok: 5 joints, 7 rules"),
        "{stdout}"
    );
    assert!(out.status.success(), "a warning is not an error");
}

#[test]
fn a_start_where_simulator_and_truth_disagree_is_refused() {
    // b starts at 30 (nearest its closed limit 0); the rule covers 0 but not 30: the simulator
    // would let a move while the truth says locked.
    let text = three_joints("start-3", "initial = 30\n", &rule("b", "a", "[0, 20]"));
    let err = Layout::parse(&text, "start-3.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("start-3.toml:18:")
            && err.contains("its locker \"b\" starts at 30")
            && err.contains("would disagree"),
        "{err}"
    );
    // Where both sides agree (30 and 0 both inside [0, 40]) the start is fine.
    let fine = three_joints("start-3", "initial = 30\n", &rule("b", "a", "[0, 40]"));
    assert!(Layout::parse(&fine, "start-3.toml").is_ok());
}

#[test]
fn name_examples_fit_the_kind_of_name() {
    let layout_err = Layout::parse("name = \"my box\"\n", "x.toml")
        .unwrap_err()
        .to_string();
    assert!(
        layout_err.contains("e.g. \"my-box-4\"") && !layout_err.contains("door1"),
        "{layout_err}"
    );
    let text = "name = \"ok-1\"\n[[joint]]\nname = \"a b\"\nkind = \"revolute\"\nlocation = [0, 0]\nrange = [0, 90]\n";
    let joint_err = Layout::parse(text, "x.toml").unwrap_err().to_string();
    assert!(joint_err.contains("e.g. \"door1\""), "{joint_err}");
}

#[test]
fn rule_groups_lock_only_together_and_are_validated() {
    // BASE's rule ends with its interval on line 19; a second rule on the slide follows.
    let second = "\n[[rule]]\nlocker = \"slide\"\ntarget = \"slide\"\ninterval = [30, 40]\n";
    let grouped = format!(
        "{}{}",
        base_with(19, "interval = [0, 45]\ngroup = \"either\""),
        second.replace("[30, 40]", "[0, 10]\ngroup = \"either\"")
    );
    let layout = Layout::parse(&grouped, "lockboxes/mine.toml").unwrap();
    let truth = layout.truth();
    // The slide is held only while the door is closed *and* the slide itself is closed.
    assert!(truth.is_locked(1, &Config::from_open([false, false])));
    assert!(!truth.is_locked(1, &Config::from_open([true, false])));
    assert!(!truth.is_locked(1, &Config::from_open([false, true])));
    assert_eq!(truth.lockers(1), &[0, 1]);
    // Without the group, either rule locks.
    let ungrouped = base_plus(&second.replace("[30, 40]", "[0, 10]"));
    let either = Layout::parse(&ungrouped, "lockboxes/mine.toml")
        .unwrap()
        .truth();
    assert!(either.is_locked(1, &Config::from_open([true, false])));
    // A group of one, an empty name, a partial block in a group.
    expect_error(
        &base_with(19, "interval = [0, 45]\ngroup = \"alone\""),
        20,
        &["`group` \"alone\"", "one rule", "second rule"],
    );
    expect_error(
        &base_with(19, "interval = [0, 45]\ngroup = \" \""),
        20,
        &["`group` is empty"],
    );
    let blocked = format!(
        "{}{}",
        base_with(19, "interval = [0, 45]\nblock_at = 20\ngroup = \"g\""),
        second.replace("[30, 40]", "[0, 10]\ngroup = \"g\"")
    );
    expect_error(
        &blocked,
        21,
        &["`block_at`", "remove `block_at` or `group`"],
    );
}
