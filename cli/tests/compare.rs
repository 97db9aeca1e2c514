//! `lockbox compare` end to end: a small sweep, the paired comparison of two strategies on the
//! terminal and as CSV, its counts against trials.csv, and the refusals a user meets.

use std::collections::HashMap;
use std::fs;
use std::path::Path;

mod common;
use common::bridge::{run, text};
use common::{repo, scratch_folder, write_file};

/// Runs `lockbox ARGS`: whether it succeeded, its stdout and its stderr.
fn lockbox(args: &[&str]) -> (bool, String, String) {
    let out = run(args);
    (out.status.success(), text(&out.stdout), text(&out.stderr))
}

/// A sweep of two layouts, both priors, expert, random and the oracle, 6 trials of 20 steps.
fn sweep(dir: &Path) -> String {
    let layouts = ["serial-4", "robot"]
        .map(|l| {
            format!(
                "{:?}",
                repo()
                    .join(format!("lockboxes/{l}.toml"))
                    .display()
                    .to_string()
            )
        })
        .join(", ");
    let file = write_file(
        dir,
        "sweep.toml",
        &format!(
            "name = \"compare\"\nlockboxes = [{layouts}]\npriors = [\"uniform\", \"adversarial\"]\n\
             strategies = [\"expert\", \"random\", \"oracle\"]\ntrials = 6\nsteps = 20\nseed = 5\n"
        ),
    );
    let out = dir.join("results").display().to_string();
    let (ok, _, err) = lockbox(&["sweep", &file, "--out", &out]);
    assert!(ok, "{err}");
    out
}

/// The CSV as maps from column to field, in order.
fn rows(csv_text: &str) -> Vec<HashMap<String, String>> {
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn two_strategies_compared_on_the_terminal_and_as_csv() {
    let dir = scratch_folder("compare", "pair");
    let results = sweep(&dir);
    let csv = dir.join("expert-random.csv").display().to_string();
    let (ok, out, err) = lockbox(&["compare", &results, "expert", "random", "--csv", &csv]);
    assert!(ok, "{err}");
    assert!(
        out.contains("prior uniform: expert vs random, 12 pairs"),
        "{out}"
    );
    assert!(
        out.contains("prior adversarial: expert vs random, 12 pairs"),
        "{out}"
    );
    for measure in [
        "success_rate",
        "steps_to_open",
        "final_kl_truth",
        "probability_of_improvement",
    ] {
        assert!(out.contains(measure), "{measure} missing:\n{out}");
    }
    let written = rows(&fs::read_to_string(&csv).unwrap());
    // Per prior: success, steps, the three default metrics, the probability of improvement.
    assert_eq!(written.len(), 2 * 6);
    // The discordant pairs, counted here from trials.csv: (lockbox, prior, trial) → solved.
    let trials = rows(&fs::read_to_string(Path::new(&results).join("trials.csv")).unwrap());
    let solved = |strategy: &str, t: &HashMap<String, String>| {
        trials
            .iter()
            .find(|u| {
                u["strategy"] == strategy
                    && ["lockbox", "prior", "trial"].iter().all(|k| u[*k] == t[*k])
            })
            .map(|u| u["solved"] == "true")
            .unwrap()
    };
    for prior in ["uniform", "adversarial"] {
        let of_expert: Vec<&HashMap<String, String>> = trials
            .iter()
            .filter(|t| t["strategy"] == "expert" && t["prior"] == prior)
            .collect();
        let only_expert = of_expert
            .iter()
            .filter(|t| solved("expert", t) && !solved("random", t))
            .count();
        let only_random = of_expert
            .iter()
            .filter(|t| !solved("expert", t) && solved("random", t))
            .count();
        let row = written
            .iter()
            .find(|r| r["prior"] == prior && r["measure"] == "success_rate")
            .unwrap();
        assert_eq!(row["pairs"], "12");
        assert_eq!(row["positive"], only_expert.to_string());
        assert_eq!(row["negative"], only_random.to_string());
        // McNemar's exact p: 2·P(X ≤ min) for X ~ Binomial(only_expert + only_random, ½).
        let n = only_expert + only_random;
        let k = only_expert.min(only_random);
        let mut tail = 0.0;
        let mut c = 1.0;
        for i in 0..=k {
            if i > 0 {
                c *= (n - i + 1) as f64 / i as f64;
            }
            tail += c / 2f64.powi(n as i32);
        }
        let p: f64 = row["p"].parse().unwrap();
        assert!((p - (2.0 * tail).min(1.0)).abs() < 1e-12, "{p} {tail}");
        // Holm over the prior's five tests is never below the raw p.
        for r in written
            .iter()
            .filter(|r| r["prior"] == prior && !r["p"].is_empty())
        {
            assert!(r["p_holm"].parse::<f64>().unwrap() >= r["p"].parse::<f64>().unwrap());
        }
    }
    // The same command again writes the same bytes: the bootstrap is seeded.
    let again = dir.join("again.csv").display().to_string();
    let (ok, _, err) = lockbox(&["compare", &results, "expert", "random", "--csv", &again]);
    assert!(ok, "{err}");
    assert_eq!(fs::read(&csv).unwrap(), fs::read(&again).unwrap());
    // One lockbox and one metric.
    let (ok, out, err) = lockbox(&[
        "compare",
        &results,
        "expert",
        "random",
        "--lockbox",
        "robot",
        "--prior",
        "uniform",
        "--metric",
        "entropy",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("lockbox robot") && out.contains("6 pairs"),
        "{out}"
    );
    assert!(
        out.contains("final_entropy") && !out.contains("final_kl_truth"),
        "{out}"
    );
    assert!(!out.contains("prior adversarial"), "{out}");
}

#[test]
fn bad_requests_are_refused_with_what_to_do() {
    let dir = scratch_folder("compare", "refusals");
    let results = sweep(&dir);
    let trials = Path::new(&results).join("trials.csv");
    let before = fs::read(&trials).unwrap();
    let cases: [(&[&str], &str); 7] = [
        (
            &["expert", "plan"],
            "no strategy plan; the strategies are expert, random, oracle",
        ),
        (&["expert", "expert"], "compared with itself"),
        (
            &["expert", "random", "--metric", "kl"],
            "--metric kl: not a metric",
        ),
        (
            &["expert", "random", "--prior", "rbf"],
            "--prior rbf: not a prior",
        ),
        (
            &["expert", "random", "--lockbox", "none"],
            "--lockbox none: not a lockbox",
        ),
        (
            &["expert", "random", "--model", "study"],
            "has no model axis",
        ),
        (
            &["expert", "random", "--csv", trials.to_str().unwrap()],
            "names the input",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["compare", results.as_str()];
        all.extend(args);
        let (ok, _, err) = lockbox(&all);
        assert!(!ok, "{args:?} should be refused");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert_eq!(
        fs::read(&trials).unwrap(),
        before,
        "trials.csv was written over"
    );
    let (ok, _, err) = lockbox(&["compare", dir.join("nothing").to_str().unwrap(), "a", "b"]);
    assert!(!ok && err.contains("nothing"), "{err}");
}

#[test]
fn a_sweep_with_a_model_axis_is_compared_one_model_at_a_time() {
    let dir = scratch_folder("compare", "models");
    let layout = format!(
        "{:?}",
        repo().join("lockboxes/serial-4.toml").display().to_string()
    );
    let file = write_file(
        &dir,
        "models.toml",
        &format!(
            "name = \"models\"\nlockboxes = [{layout}]\npriors = [\"uniform\"]\n\
             strategies = [\"expert\", \"maxce\"]\nmodels = [\"exact\", \"study\"]\n\
             trials = 3\nsteps = 15\nseed = 2\n"
        ),
    );
    let results = dir.join("results").display().to_string();
    let (ok, _, err) = lockbox(&["sweep", &file, "--out", &results]);
    assert!(ok, "{err}");
    let (ok, _, err) = lockbox(&["compare", &results, "expert", "maxce"]);
    assert!(
        !ok && err.contains("--model (one of exact, study)"),
        "{err}"
    );
    let (ok, out, err) = lockbox(&["compare", &results, "expert", "maxce", "--model", "study"]);
    assert!(ok, "{err}");
    // Three trials of one model, not six of two.
    assert!(out.contains("3 pairs"), "{out}");
}
