//! Pictures of structure, end to end: `lockbox draw` draws exactly each layout's joints and
//! rules; the report's learned-structure figures carry the means of `beliefs.csv`; `lockbox
//! explore` writes one self-contained page per trial and says what it cannot find.

use std::collections::HashMap;
use std::path::Path;

mod common;
use common::bridge::{run as lockbox, succeeded, text};
use common::{scratch_folder, shipped_layout_files};
use lockbox::layout::Layout;
use lockbox_results::{codec, BeliefRow};

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn has_class(node: &roxmltree::Node, class: &str) -> bool {
    node.attribute("class")
        .is_some_and(|c| c.split(' ').any(|x| x == class))
}

#[test]
fn every_shipped_layout_is_drawn_with_exactly_its_joints_and_rules() {
    let dir = scratch_folder("structure", "draw");
    let out = dir.join("drawn");
    let files = shipped_layout_files();
    let mut args = vec!["draw".to_owned()];
    args.extend(files.iter().map(|f| f.display().to_string()));
    args.extend(["--out".to_owned(), out.display().to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let output = lockbox(&args);
    succeeded(&output);
    // One line per layout, then the sheet.
    let stdout = text(&output.stdout);
    assert_eq!(stdout.lines().count(), files.len() + 1, "{stdout}");
    assert!(stdout.contains("robot: 5 joints, 7 rules → "), "{stdout}");
    let sheet = read(&out.join("index.html"));
    for file in &files {
        let layout = Layout::load(file).unwrap();
        let svg = read(&out.join(format!("{}.svg", layout.name())));
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let joints: Vec<(usize, String, bool)> = doc
            .descendants()
            .filter(|n| has_class(n, "joint"))
            .map(|n| {
                (
                    n.attribute("data-index").unwrap().parse().unwrap(),
                    n.attribute("data-joint").unwrap().to_owned(),
                    n.attribute("data-goal") == Some("true"),
                )
            })
            .collect();
        let expected: Vec<(usize, String, bool)> = layout
            .joints()
            .iter()
            .enumerate()
            .map(|(j, joint)| (j, joint.info.name.clone(), layout.goals().contains(&j)))
            .collect();
        assert_eq!(joints, expected, "{}", file.display());
        // Every rule once, by its index in the file, between the right joints.
        let mut rules: Vec<(usize, String, String)> = doc
            .descendants()
            .filter(|n| has_class(n, "rule"))
            .map(|n| {
                (
                    n.attribute("data-rule").unwrap().parse().unwrap(),
                    n.attribute("data-locker").unwrap().to_owned(),
                    n.attribute("data-target").unwrap().to_owned(),
                )
            })
            .collect();
        rules.sort();
        let name = |j: usize| layout.joints()[j].info.name.clone();
        let expected: Vec<(usize, String, String)> = layout
            .rules()
            .iter()
            .enumerate()
            .map(|(i, r)| (i, name(r.locker), name(r.target)))
            .collect();
        assert_eq!(rules, expected, "{}", file.display());
        // A group is one condition: one junction per group, holding its rules.
        let groups = layout.rules().iter().filter_map(|r| r.group).max();
        let drawn_groups = doc.descendants().filter(|n| has_class(n, "group")).count();
        assert_eq!(
            drawn_groups,
            groups.map_or(0, |g| g + 1),
            "{}",
            file.display()
        );
        assert!(sheet.contains(&format!("data-lockbox=\"{}\"", layout.name())));
    }
    // either-5's group: j3 locked while j1 AND j2 hold.
    let either = read(&out.join("either-5.svg"));
    assert!(
        either.contains("data-target=\"j3\" data-lockers=\"j1 j2\""),
        "{either}"
    );

    // Drawing into a sweep's results folder would replace them: refused before anything.
    let sweep = dir.join("sweep");
    std::fs::create_dir_all(&sweep).unwrap();
    std::fs::write(sweep.join("trials.csv"), "x\n").unwrap();
    let refused = lockbox(&[
        "draw",
        "lockboxes/robot.toml",
        "--out",
        &sweep.display().to_string(),
    ]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(
        text(&refused.stderr).contains("a sweep's results"),
        "{}",
        text(&refused.stderr)
    );
    // A bad layout names its file and line; nothing is written.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[[joint]]\nname = 3\n").unwrap();
    let none = dir.join("none");
    let failed = lockbox(&[
        "draw",
        &bad.display().to_string(),
        "--out",
        &none.display().to_string(),
    ]);
    assert_eq!(failed.status.code(), Some(2));
    assert!(
        text(&failed.stderr).contains("bad.toml:3"),
        "{}",
        text(&failed.stderr)
    );
    assert!(!none.exists());
}

/// The mean over trials of the probability that `locker` is among `target`'s lockers at `step`,
/// computed from beliefs.csv directly.
fn mean_edges(beliefs: &Path) -> HashMap<(String, String, String, usize, usize, usize), f64> {
    let mut sums: HashMap<(String, String, String, usize, usize, usize), f64> = HashMap::new();
    let mut trials: HashMap<(String, String, String, usize), std::collections::HashSet<usize>> =
        HashMap::new();
    let mut reader = csv::Reader::from_path(beliefs).unwrap();
    for row in reader.deserialize::<BeliefRow>() {
        let row = row.unwrap();
        trials
            .entry((
                row.lockbox.clone(),
                row.prior.clone(),
                row.strategy.clone(),
                row.step,
            ))
            .or_default()
            .insert(row.trial);
        for k in codec::hypothesis_parents(&row.hypothesis).unwrap() {
            *sums
                .entry((
                    row.lockbox.clone(),
                    row.prior.clone(),
                    row.strategy.clone(),
                    row.step,
                    k,
                    row.joint,
                ))
                .or_default() += row.probability;
        }
    }
    sums.into_iter()
        .map(|(key, sum)| {
            let n = trials[&(key.0.clone(), key.1.clone(), key.2.clone(), key.3)].len();
            (key, sum / n as f64)
        })
        .collect()
}

/// `lockbox explore RESULTS --lockbox robot --prior uniform --strategy S --trial K --out OUT`.
fn explore_robot(results: &Path, strategy: &str, trial: &str, out: &Path) -> std::process::Output {
    let path = |p: &Path| p.display().to_string();
    lockbox(&[
        "explore",
        &path(results),
        "--lockbox",
        "robot",
        "--prior",
        "uniform",
        "--strategy",
        strategy,
        "--trial",
        trial,
        "--out",
        &path(out),
    ])
}

#[test]
fn the_learned_structure_is_the_mean_of_beliefs_csv_and_explore_steps_through_a_trial() {
    let dir = scratch_folder("structure", "learned");
    let results = dir.join("quick");
    let path = |p: &Path| p.display().to_string();
    succeeded(&lockbox(&[
        "sweep",
        "scripts/quick.toml",
        "--out",
        &path(&results),
        "--trace",
        "--trace-belief",
    ]));
    succeeded(&lockbox(&["report", &path(&results)]));
    let means = mean_edges(&results.join("beliefs.csv"));
    let layout = common::load_layout("robot.toml");
    let index = |name: &str| layout.joint_index(name).unwrap();
    let mut checked = 0;
    for prior in ["uniform", "adversarial"] {
        let svg = read(&results.join(format!("report/structure/robot-learned-{prior}.svg")));
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let panels: Vec<_> = doc
            .descendants()
            .filter(|n| has_class(n, "panel"))
            .collect();
        // 7 strategies × steps 5, 10, 30.
        assert_eq!(panels.len(), 21, "{prior}");
        for panel in panels {
            let strategy = panel.attribute("data-strategy").unwrap();
            let step: usize = panel.attribute("data-step").unwrap().parse().unwrap();
            let mut drawn = 0;
            for edge in panel.descendants().filter(|n| has_class(n, "edge")) {
                let (k, j) = (
                    index(edge.attribute("data-locker").unwrap()),
                    index(edge.attribute("data-target").unwrap()),
                );
                let weight: f64 = edge.attribute("data-weight").unwrap().parse().unwrap();
                let key = (
                    "robot".to_owned(),
                    prior.to_owned(),
                    strategy.to_owned(),
                    step,
                    k,
                    j,
                );
                let mean = means.get(&key).copied().unwrap_or(0.0);
                assert!(
                    (weight - mean).abs() < 1e-12,
                    "{key:?}: drawn {weight}, mean {mean}"
                );
                let is_true = layout.truth().lockers(j).contains(&k);
                assert_eq!(
                    edge.attribute("data-true"),
                    Some(if is_true { "true" } else { "false" })
                );
                drawn += 1;
                checked += 1;
            }
            // Every true edge is drawn; a false one only from 0.2.
            for ((l, p, s, t, k, j), mean) in &means {
                if l == "robot" && p == prior && s == strategy && *t == step {
                    let is_true = layout.truth().lockers(*j).contains(k);
                    let shown = panel.descendants().any(|e| {
                        has_class(&e, "edge")
                            && e.attribute("data-locker") == Some(&layout.joints()[*k].info.name)
                            && e.attribute("data-target") == Some(&layout.joints()[*j].info.name)
                    });
                    assert_eq!(shown, is_true || *mean >= 0.2, "{s} t={t} {k}→{j}: {mean}");
                }
            }
            assert!(drawn >= 7, "robot has 7 true edges");
        }
    }
    assert!(checked > 300, "{checked}");
    let page = read(&results.join("report/index.html"));
    assert!(page.contains("id=\"structure\""));
    // Still a page without scripts or addresses; the explorer pages it links sit beside it.
    for banned in ["http:", "https:", "<script"] {
        assert!(!page.contains(banned), "index.html contains {banned}");
    }
    assert!(page.contains("href=\"explore/robot-maxce.html\""));
    assert!(results.join("report/explore/robot-maxce.html").is_file());
    // The robot box has joints with two lockers: the page says the truth is outside the
    // 1-to-1 model.
    assert!(page.contains("the truth lies outside the belief's model"));

    // One trial as a page: its data inline, no network, no other file.
    let explore = dir.join("maxce.html");
    let output = explore_robot(&results, "maxce", "2", &explore);
    succeeded(&output);
    assert!(
        text(&output.stdout).contains("(30 steps, "),
        "{}",
        text(&output.stdout)
    );
    let html = read(&explore);
    // The SVG namespace is a name, not an address that is fetched.
    let fetched = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(
        !fetched.contains("http://") && !fetched.contains("https://") && !fetched.contains(" src=")
    );
    assert!(html.len() < 200_000, "{} bytes", html.len());
    let data_start = html.find("id=\"trial-data\">").unwrap() + "id=\"trial-data\">".len();
    let data_end = data_start + html[data_start..].find("</script>").unwrap();
    let data: serde_json::Value = serde_json::from_str(&html[data_start..data_end]).unwrap();
    assert_eq!(data["last"], 30);
    assert_eq!(data["steps"].as_array().unwrap().len(), 31);
    assert_eq!(data["hypotheses"].as_array().unwrap().len(), 6);
    // The prior at t = 0 is uniform over the 6 hypotheses of each joint.
    assert_eq!(data["steps"][0]["belief"][0][0], 0.1667);
    // Steps after the untried phase carry maxce's candidates, one of them chosen.
    let decided = data["steps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| !s["decisions"].as_array().unwrap().is_empty())
        .count();
    assert!(decided > 10, "{decided}");

    // A trial that is not there: the error names what the folder has.
    let missing = explore_robot(&results, "maxce9", "0", &dir.join("missing.html"));
    assert_eq!(missing.status.code(), Some(2));
    let err = text(&missing.stderr);
    assert!(
        err.contains("no rows of lockbox robot, prior uniform, strategy maxce9, trial 0"),
        "{err}"
    );
    assert!(
        err.contains("strategies random, expert, minent, maxce,"),
        "{err}"
    );
    assert!(err.contains("trials 0 … 2"), "{err}");
    // Its --out may not replace a results file.
    let over = explore_robot(&results, "maxce", "0", &results.join("steps.csv"));
    assert_eq!(over.status.code(), Some(2));
    assert!(
        text(&over.stderr).contains("never writes over"),
        "{}",
        text(&over.stderr)
    );
}

#[test]
fn run_says_when_the_truth_lies_outside_the_beliefs_model() {
    // either-5: j3 is locked by j1 AND j2, which a 1-to-1 belief cannot name.
    let args = [
        "run",
        "--lockbox",
        "lockboxes/either-5.toml",
        "--strategy",
        "maxce",
        "--steps",
        "5",
    ];
    let one = lockbox(&args);
    succeeded(&one);
    let err = text(&one.stderr);
    assert!(
        err.contains("note: the truth lies outside the belief's model: j3 (locked by j1 and j2)"),
        "{err}"
    );
    assert!(
        err.contains("With parents = 2 the truth is one of the hypotheses"),
        "{err}"
    );
    let mut two = args.to_vec();
    two.extend(["--parents", "2"]);
    let two = lockbox(&two);
    succeeded(&two);
    assert!(
        !text(&two.stderr).contains("outside the belief's model"),
        "{}",
        text(&two.stderr)
    );
    // The table on stdout is the same length either way: the note is not one of its lines.
    assert_eq!(
        text(&one.stdout).lines().count(),
        text(&two.stdout).lines().count()
    );
}

#[test]
fn a_replayed_subject_is_explored_with_the_fitted_models_probabilities_of_its_choices() {
    let dir = scratch_folder("structure", "fitted");
    let path = |p: &Path| p.display().to_string();
    let (replayed, fit) = (dir.join("replayed"), dir.join("fit"));
    let data = "data/synthetic/robot-maxce-uniform.csv";
    succeeded(&lockbox(&[
        "replay",
        data,
        "--lockbox",
        "lockboxes/robot.toml",
        "--out",
        &path(&replayed),
    ]));
    succeeded(&lockbox(&[
        "fit",
        data,
        "--lockbox",
        "lockboxes/robot.toml",
        "--candidates",
        "data/synthetic/candidates.toml",
        "--out",
        &path(&fit),
    ]));
    let page = dir.join("s0.html");
    let args = |strategy: &str| {
        vec![
            "explore".to_owned(),
            path(&replayed),
            "--lockbox".into(),
            "robot".into(),
            "--prior".into(),
            "uniform".into(),
            "--strategy".into(),
            strategy.into(),
            "--fit".into(),
            path(&fit),
            "--out".into(),
            path(&page),
        ]
    };
    let run = |strategy: &str| {
        let a = args(strategy);
        lockbox(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    succeeded(&run("subject:s0"));
    let html = read(&page);
    let start = html.find("id=\"trial-data\">").unwrap() + "id=\"trial-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    let shown: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
    // Every row of choices.csv for subject s0's trial 0, at its step, rounded to 4 decimals.
    let mut reader = csv::Reader::from_path(fit.join("choices.csv")).unwrap();
    let mut rows = 0;
    for record in reader.records() {
        let r = record.unwrap();
        if &r[0] != "s0" || &r[1] != "0" {
            continue;
        }
        let step: usize = r[2].parse().unwrap();
        let p: f64 = r[5].parse().unwrap();
        let at = shown["steps"][step]["choices"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["candidate"] == r[4])
            .unwrap_or_else(|| panic!("step {step}: no {}", &r[4]));
        assert_eq!(at["probability"].as_f64().unwrap(), (p * 1e4).round() / 1e4);
        // The subject's choice at that step is the joint the replayed row acted on.
        let joint = shown["steps"][step]["joint"].as_u64().unwrap() as usize;
        assert_eq!(shown["joints"][joint], r[3]);
        rows += 1;
    }
    assert_eq!(rows, 30 * 8, "30 actions × 8 candidates");
    // --fit needs a replayed subject.
    let wrong = run("maxce");
    assert_eq!(wrong.status.code(), Some(2));
    assert!(
        text(&wrong.stderr).contains("is not a replayed subject"),
        "{}",
        text(&wrong.stderr)
    );
}
