//! The comparisons of a report end to end: a rerun writes the same bytes (every bootstrap is
//! seeded), the comparison files agree with each other and with the page, and the marks follow
//! their rule.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use lockbox_reports::{write_report, Breakdown, ReportOptions};

/// Every file under `dir`, by its path inside it.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, found: &mut BTreeMap<String, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, found);
            } else {
                let name = path.strip_prefix(root).unwrap().display().to_string();
                found.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    let mut found = BTreeMap::new();
    walk(dir, dir, &mut found);
    found
}

fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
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

fn number(field: &str) -> f64 {
    field.parse().unwrap()
}

#[test]
fn a_rerun_writes_the_same_bytes_and_the_files_agree() {
    let root = common::scratch("compare-rerun");
    let results = root.join("results");
    let fixture = common::Fixture {
        strategies: vec!["random", "maxce", "expert", "oracle"],
        trials: 8,
        ..common::Fixture::default()
    };
    fixture.write(&results);
    let options = ReportOptions {
        breakdowns: vec![Breakdown::Family],
        ..ReportOptions::default()
    };
    let first = write_report(&results, &root.join("first"), &options).unwrap();
    let second = write_report(&results, &root.join("second"), &options).unwrap();
    let (a, b) = (files(&first.out_dir), files(&second.out_dir));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(
            bytes == &b[name],
            "{name} differs between two runs of the same report"
        );
    }
    for name in ["comparison.csv", "profiles.csv", "all/profiles.svg"] {
        assert!(a.contains_key(name), "{name} missing: {:?}", a.keys());
    }

    // The probability of improvement both ways sums to 1, its interval holds it, and every
    // ordered pair of the three strategies (not the bound) is there, under each prior.
    let comparison = csv_rows(&first.out_dir.join("comparison.csv"));
    let poi = |prior: &str, x: &str, y: &str| {
        comparison
            .iter()
            .find(|r| {
                r["prior"] == prior
                    && r["statistic"] == "probability_of_improvement"
                    && r["strategy"] == x
                    && r["other"] == y
            })
            .unwrap_or_else(|| panic!("no P({x} > {y}) under {prior}"))
    };
    for prior in ["uniform", "adversarial"] {
        for (x, y) in [
            ("random", "maxce"),
            ("random", "expert"),
            ("maxce", "expert"),
        ] {
            let (xy, yx) = (poi(prior, x, y), poi(prior, y, x));
            assert!((number(&xy["value"]) + number(&yx["value"]) - 1.0).abs() < 1e-12);
            assert!(number(&xy["low"]) <= number(&xy["value"]) + 1e-12);
            assert!(number(&xy["value"]) <= number(&xy["high"]) + 1e-12);
            assert_eq!(xy["boxes"], "2");
        }
        assert!(!comparison
            .iter()
            .any(|r| r["strategy"] == "oracle" || r["other"] == "oracle"));
        let iqm: Vec<_> = comparison
            .iter()
            .filter(|r| r["prior"] == prior && r["statistic"] == "iqm_normalised_score")
            .collect();
        assert_eq!(iqm.len(), 3);
        for r in iqm {
            let v = number(&r["value"]);
            assert!(
                v >= 0.0 && number(&r["low"]) <= v && v <= number(&r["high"]),
                "{r:?}"
            );
        }
    }
    // Each profile is a fraction that never falls as the threshold grows, inside its band.
    let profiles = csv_rows(&first.out_dir.join("profiles.csv"));
    let mut last: BTreeMap<(String, String, String), f64> = BTreeMap::new();
    for r in &profiles {
        let key = (
            r["prior"].clone(),
            r["measure"].clone(),
            r["strategy"].clone(),
        );
        let f = number(&r["fraction"]);
        assert!((0.0..=1.0).contains(&f));
        assert!(number(&r["low"]) <= number(&r["high"]));
        if let Some(before) = last.insert(key, f) {
            assert!(f >= before, "{r:?}");
        }
    }
    assert_eq!(last.len(), 2 * 2 * 3);

    // The marks: in a column of a prior either one row is best and none tied, or no row is
    // best; a row reading "not opened" or ∞ is never marked.
    let summary = csv_rows(&first.out_dir.join("summary.csv"));
    for prior in ["uniform", "adversarial"] {
        for column in [
            "success_rate",
            "median_steps_to_open",
            "final_kl_truth",
            "final_correct",
            "final_classified",
        ] {
            let marks: Vec<&str> = summary
                .iter()
                .filter(|r| r["prior"] == prior)
                .map(|r| r[&format!("{column}_mark")].as_str())
                .collect();
            let best = marks.iter().filter(|m| **m == "best").count();
            let tied = marks.iter().filter(|m| **m == "tied").count();
            assert!(
                (best == 1 && tied == 0) || (best == 0 && tied >= 2) || best + tied == 0,
                "{prior} {column}: {marks:?}"
            );
            for r in summary.iter().filter(|r| r["prior"] == prior) {
                if r[column] == "Inf" {
                    assert_eq!(r[&format!("{column}_mark")], "none", "{r:?}");
                }
            }
        }
    }
    let page = String::from_utf8(a["index.html"].clone()).unwrap();
    assert!(page.contains("<h2 id=\"across\">Across lockboxes</h2>"));
    assert_eq!(page.matches("<table class=\"poi\">").count(), 2);
    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}
