//! `lockbox fit --per-subject`'s group comparison end to end: `groups.csv` of a group mixed from
//! the two synthetic data sets (10 expert subjects, 10 maxce/uniform subjects), its invariants
//! and the values its decisive subjects fix by hand; bad families refused before any fitting;
//! `--evidence aic`; an earlier `groups.csv` removed by a fit that is not per subject.

use std::path::Path;

use lockbox_results::{GroupRow, Row};

mod common;
use common::bridge::run as lockbox;
use common::repo;

/// The maxce/uniform data set with its subjects renamed `m0…m9`, so that it joins the expert
/// data set's `s0…s9` as ten more subjects.
fn renamed_maxce(dir: &Path) -> String {
    let text = std::fs::read_to_string(repo().join("data/synthetic/robot-maxce-uniform.csv"))
        .unwrap()
        .lines()
        .map(|l| match l.strip_prefix('s') {
            Some(rest) if !l.starts_with("subject") => format!("m{rest}"),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join("maxce-m.csv");
    std::fs::write(&path, text + "\n").unwrap();
    path.to_str().unwrap().to_string()
}

fn read_groups(path: &Path) -> Vec<GroupRow> {
    csv::Reader::from_path(path)
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap()
}

fn fit(data: &[&str], candidates: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["fit"];
    args.extend(data);
    args.extend([
        "--lockbox",
        "lockboxes/robot.toml",
        "--candidates",
        candidates,
        "--out",
        out.to_str().unwrap(),
    ]);
    args.extend(extra);
    lockbox(&args)
}

#[test]
fn a_mixed_group_is_compared_by_candidate_and_by_family() {
    let dir = tempfile::tempdir().unwrap();
    let maxce = renamed_maxce(dir.path());
    let out = dir.path().join("fit");
    let ran = fit(
        &["data/synthetic/robot-expert.csv", &maxce],
        "data/synthetic/candidates.toml",
        &out,
        &["--per-subject"],
    );
    let stderr = String::from_utf8_lossy(&ran.stderr);
    assert!(ran.status.success(), "{stderr}");
    assert!(
        stderr.contains(
            "group comparison of 20 subjects (random-effects BMS over each subject's −BIC/2"
        ),
        "{stderr}"
    );
    let text = std::fs::read_to_string(out.join("groups.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), GroupRow::COLUMNS.join(","));
    let groups = read_groups(&out.join("groups.csv"));
    let partitions: Vec<&str> = {
        let mut p: Vec<&str> = groups.iter().map(|g| g.partition.as_str()).collect();
        p.dedup();
        p
    };
    // The candidates file's own partition (`look-ahead`) after the built-in ones.
    assert_eq!(
        partitions,
        ["candidates", "strategy", "prior", "look-ahead"]
    );
    for partition in &partitions {
        let rows: Vec<&GroupRow> = groups
            .iter()
            .filter(|g| g.partition == *partition)
            .collect();
        let k = rows.len() as f64;
        // Σα = K prior counts + one count per subject; exceedance probabilities sum to 1; the
        // omnibus risk is the partition's; protected = (1 − BOR) xp + BOR / K.
        let alpha: f64 = rows.iter().map(|r| r.alpha).sum();
        let members: usize = rows.iter().map(|r| r.members.split(';').count()).sum();
        assert!(rows.iter().all(|r| r.subjects == 20 && r.evidence == "bic"));
        assert!(
            (alpha - (k + 20.0)).abs() < 1e-9,
            "{partition}: Σα = {alpha}"
        );
        let xp: f64 = rows.iter().map(|r| r.exceedance).sum();
        assert!((xp - 1.0).abs() < 1e-8, "{partition}: Σxp = {xp}");
        for r in &rows {
            assert_eq!(r.bor, rows[0].bor);
            let pxp = (1.0 - r.bor) * r.exceedance + r.bor / k;
            assert!((r.protected_exceedance - pxp).abs() < 1e-12);
            assert!(r.frequency_low < r.frequency && r.frequency < r.frequency_high);
        }
        if *partition == "look-ahead" {
            // random and expert are in no family of it: left out.
            assert_eq!(members, 6);
        } else {
            assert_eq!(members, 8, "{partition}");
        }
    }
    // The ten expert subjects are decisively expert (−BIC/2 29 to 44 nats above every other
    // candidate's), so expert's α is at least 1 + 10; the ten maxce subjects are barely above
    // chance each at 30 actions (the best belief candidate 0 to 4 nats above random, expert
    // 0 to 2 below), so they add a little to it, not a whole subject: 11 ≤ α < 13.
    let expert = groups
        .iter()
        .find(|g| g.partition == "candidates" && g.family == "expert")
        .unwrap();
    assert!(
        expert.alpha > 11.0 - 1e-6 && expert.alpha < 13.0,
        "{expert:?}"
    );
    assert!((expert.frequency - expert.alpha / 28.0).abs() < 1e-12);
    // By prior, random (a family alone) takes at most a share of the maxce subjects, the
    // uniform-prior family the largest share of them.
    let family = |partition: &str, name: &str| {
        groups
            .iter()
            .find(|g| g.partition == partition && g.family == name)
            .unwrap()
    };
    let (random, uniform) = (family("prior", "random"), family("prior", "uniform"));
    let adversarial = family("prior", "adversarial");
    assert!(uniform.alpha > random.alpha && uniform.alpha > adversarial.alpha);
    // The page shows the section.
    let page = std::fs::read_to_string(out.join("fit.html")).unwrap();
    assert!(page.contains("<h2 id=\"groups\">Group comparison</h2>"));
    assert_eq!(page.matches("<table class=\"groups\">").count(), 4);

    // --evidence aic: the same partitions, the evidence named, other numbers.
    let aic_out = dir.path().join("fit-aic");
    let ran = fit(
        &["data/synthetic/robot-expert.csv", &maxce],
        "data/synthetic/candidates.toml",
        &aic_out,
        &["--per-subject", "--evidence", "aic"],
    );
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let aic = read_groups(&aic_out.join("groups.csv"));
    assert_eq!(aic.len(), groups.len());
    assert!(aic.iter().all(|g| g.evidence == "aic"));
    assert_ne!(aic[0].alpha, groups[0].alpha);

    // A pooled-only fit into the folder removes the comparison it no longer matches.
    let ran = fit(
        &["data/synthetic/robot-expert.csv"],
        "data/synthetic/candidates.toml",
        &out,
        &[],
    );
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    assert!(!out.join("groups.csv").exists());
    assert!(!std::fs::read_to_string(out.join("fit.html"))
        .unwrap()
        .contains("<table class=\"groups\">"));
}

#[test]
fn bad_families_are_refused_before_any_fit() {
    let dir = tempfile::tempdir().unwrap();
    let candidates = dir.path().join("c.toml");
    let cases = [
        (
            "[[families]]\nname = \"a\"\nmembers = [\"maxce*\"]\n\n[[families]]\nname = \"b\"\nmembers = [\"nothing\"]\n",
            "families[1]: members: \"nothing\" matches no candidate",
        ),
        (
            "[[families]]\nname = \"a\"\nmembers = [\"maxce/*\"]\n\n[[families]]\nname = \"b\"\nmembers = [\"maxce/uniform\"]\n",
            "families[1]: maxce/uniform in family \"a\" and in family \"b\" of partition \"families\"",
        ),
        (
            "[[families]]\nname = \"a\"\nmembers = [\"maxce/*\"]\ncolour = \"red\"\n",
            "unknown field `colour`",
        ),
        (
            "[[families]]\nname = \"a\"\nmembers = [\"random\", \"random\"]\n\n[[families]]\nname = \"b\"\nmembers = [\"maxce/*\"]\n",
            "families[0]: members: \"random\" is listed twice in family \"a\"",
        ),
        (
            "[[families]]\nname = \"a\"\nmembers = [\"random\"]\npartition = \"\"\n",
            "families[0]: partition = \"\": give the partition a name",
        ),
    ];
    for ((families, expected), per_subject) in cases.iter().zip([true, false].iter().cycle()) {
        let text = format!(
            "[[candidates]]\nstrategies = [\"random\", \"maxce\"]\npriors = [\"uniform\", \"adversarial\"]\n\n{families}"
        );
        std::fs::write(&candidates, text).unwrap();
        let out = dir.path().join("fit");
        let ran = fit(
            &["data/synthetic/robot-expert.csv"],
            candidates.to_str().unwrap(),
            &out,
            // A mistake in the families is one whether or not they are compared.
            if *per_subject {
                &["--per-subject"]
            } else {
                &[]
            },
        );
        let stderr = String::from_utf8_lossy(&ran.stderr);
        assert!(!ran.status.success());
        assert!(stderr.contains("c.toml"), "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        // Refused before any fit: nothing was fitted, nothing written.
        assert!(!stderr.contains("fitted in"), "{stderr}");
        assert!(!out.exists());
    }
    // --evidence belongs to the group comparison, which needs --per-subject.
    let out = dir.path().join("fit");
    let ran = fit(
        &["data/synthetic/robot-expert.csv"],
        "data/synthetic/candidates.toml",
        &out,
        &["--evidence", "aic"],
    );
    assert!(!ran.status.success());
    assert!(String::from_utf8_lossy(&ran.stderr).contains("--per-subject"));
    assert!(!out.exists());
}

#[test]
fn the_fit_page_refuses_a_groups_csv_no_comparison_of_these_fits_writes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fit");
    let ran = fit(
        &["data/synthetic/robot-expert.csv"],
        "data/synthetic/candidates.toml",
        &out,
        &["--per-subject"],
    );
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let groups = std::fs::read_to_string(out.join("groups.csv")).unwrap();
    let page = std::fs::read_to_string(out.join("fit.html")).unwrap();
    // The first data row is candidates/random; its fields by column.
    let header: Vec<&str> = groups.lines().next().unwrap().split(',').collect();
    let first = groups.lines().nth(1).unwrap();
    assert!(
        first.starts_with("candidates,random,random,10,bic,"),
        "{first}"
    );
    let with = |column: &str, value: &str| {
        let k = header.iter().position(|h| *h == column).unwrap();
        let mut fields: Vec<&str> = first.split(',').collect();
        fields[k] = value;
        groups.replacen(first, &fields.join(","), 1)
    };
    // The candidates file's partition look-ahead has two families: one-step and two-step.
    let two_step = groups
        .lines()
        .find(|l| l.starts_with("look-ahead,two-step,"))
        .unwrap();
    let cases: Vec<(String, &str)> = vec![
        (
            with("frequency", "NaN"),
            "groups.csv:2: column `frequency`: NaN is not between 0 and 1",
        ),
        (
            with("bor", "1.5"),
            "groups.csv:2: column `bor`: 1.5 is not between 0 and 1",
        ),
        (
            with("alpha", "-1"),
            "groups.csv:2: column `alpha`: -1: a Dirichlet parameter is a positive number",
        ),
        (
            with("evidence", "laplace"),
            "groups.csv:2: column `evidence`: \"laplace\", expected bic or aic",
        ),
        (
            with("frequency_low", "0.999"),
            "groups.csv:2: column `frequency_low`: 0.999 is above frequency_high",
        ),
        (
            with("partition", ""),
            "groups.csv:2: column `partition`: empty, expected a name",
        ),
        (
            with("subjects", "11"),
            "groups.csv:3: column `subjects`: 10 subjects, but the rows above compare 11",
        ),
        (with("bor", "0.5"), "groups.csv:3: column `bor`: "),
        (
            groups.replace(",10,bic,", ",9,bic,"),
            "it compares 9 subjects, but fits.csv fits 10 on their own",
        ),
        (
            groups.replacen("candidates,random,random,", "candidates,zzz,zzz,", 1),
            "family zzz of partition candidates has the member zzz, which fits.csv does not fit",
        ),
        (
            groups.replace(&format!("{two_step}\n"), ""),
            "partition look-ahead has one family",
        ),
        (
            format!("{groups}{first},x\n"),
            "fields, but the header has 12",
        ),
    ];
    for (text, expected) in cases {
        std::fs::write(out.join("groups.csv"), &text).unwrap();
        let ran = lockbox(&["report", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&ran.stderr);
        assert_eq!(ran.status.code(), Some(2), "{expected}: {stderr}");
        assert!(stderr.contains(expected), "{expected:?} not in {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        // The page is not rewritten from a file it refuses.
        assert_eq!(std::fs::read_to_string(out.join("fit.html")).unwrap(), page);
    }
    // A folder where the file should be is an error, not an absence.
    std::fs::remove_file(out.join("groups.csv")).unwrap();
    std::fs::create_dir(out.join("groups.csv")).unwrap();
    let ran = lockbox(&["report", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&ran.stderr);
    assert_eq!(ran.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("groups.csv: cannot read: not a file"),
        "{stderr}"
    );
}
