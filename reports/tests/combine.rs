//! Several results folders in one report; the strategies shown, their order and their names.

mod common;

use std::path::{Path, PathBuf};

use lockbox_reports::select::parse_label;
use lockbox_reports::{write_combined_report, ReportError, ReportOptions};

/// A synthetic folder named `name` (the manifest's `name`) with these strategies.
fn sweep(root: &Path, name: &str, strategies: Vec<&'static str>, steps: u32) -> PathBuf {
    let dir = root.join(name);
    let fixture = common::Fixture {
        strategies,
        steps,
        with_infinite_kl: false,
        ..common::Fixture::default()
    };
    fixture.write(&dir);
    let path = dir.join("manifest.json");
    let mut manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    manifest["name"] = serde_json::Value::String(name.into());
    std::fs::write(&path, manifest.to_string()).unwrap();
    dir
}

/// The texts of an SVG's `<text>` elements.
fn texts(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect()
}

/// The strategy names of the summary table, in table order (first prior only).
fn table_strategies(html: &str) -> Vec<String> {
    let mut names = Vec::new();
    let start = html
        .find("<table class=\"summary\">")
        .expect("a summary table");
    let table = &html[start..start + html[start..].find("</table>").unwrap()];
    let body = table.split("<tbody>").nth(1).expect("a table body");
    for row in body.split("<tr>").skip(1) {
        let Some(cell) = row.split("</span>").nth(1) else {
            continue;
        };
        let Some(name) = cell.split("</td>").next() else {
            continue;
        };
        let name = name.trim_end_matches(" (bound)").to_owned();
        if names.contains(&name) {
            break;
        }
        names.push(name);
    }
    names
}

fn combined_error(dirs: &[&Path], out: &Path) -> String {
    match write_combined_report(dirs, out, &ReportOptions::default()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("folders {dirs:?} should be refused"),
    }
}

#[test]
fn two_sweeps_that_agree_give_one_report_with_every_strategy() {
    let root = common::scratch("combine-agree");
    let a = sweep(&root, "first", vec!["random", "maxce", "oracle"], 30);
    let b = sweep(&root, "second", vec!["expert", "oracle"], 30);
    let out = root.join("report");
    let summary = write_combined_report(&[&a, &b], &out, &ReportOptions::default()).unwrap();
    assert_eq!(summary.trials, 2 * 2 * (3 + 2) * 5);
    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    assert_eq!(
        table_strategies(&html),
        [
            "random",
            "maxce",
            "oracle [first]",
            "expert",
            "oracle [second]"
        ]
    );
    let grid = texts(&out.join("all/grid.svg"));
    for name in [
        "random",
        "maxce",
        "expert",
        "oracle [first]",
        "oracle [second]",
    ] {
        assert!(grid.contains(&name.to_owned()), "{name} not in {grid:?}");
    }
    assert!(
        html.contains("first + second"),
        "the page names both sweeps"
    );
    // The results folders are untouched and the output holds neither.
    assert!(!a.join("report").exists());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn sweeps_of_different_problems_are_refused_naming_both_folders() {
    let root = common::scratch("combine-refuse");
    let a = sweep(&root, "first", vec!["random", "oracle"], 30);
    let shorter = sweep(&root, "shorter", vec!["maxce"], 20);
    let out = root.join("report");
    let e = combined_error(&[&a, &shorter], &out);
    assert!(e.contains(&a.display().to_string()), "{e}");
    assert!(e.contains(&shorter.display().to_string()), "{e}");
    assert!(
        e.contains("`steps`") && e.contains("30") && e.contains("20"),
        "{e}"
    );

    let other_priors = root.join("priors");
    common::Fixture {
        priors: vec!["uniform"],
        strategies: vec!["maxce"],
        ..common::Fixture::default()
    }
    .write(&other_priors);
    let e = combined_error(&[&a, &other_priors], &out);
    assert!(e.contains("priors differ"), "{e}");

    let other_boxes = root.join("boxes");
    common::Fixture {
        lockboxes: vec![("serial-4", "serial", 4)],
        strategies: vec!["maxce"],
        ..common::Fixture::default()
    }
    .write(&other_boxes);
    let e = combined_error(&[&a, &other_boxes], &out);
    assert!(
        e.contains("lockboxes differ") && e.contains("zigzag-5"),
        "{e}"
    );
    assert!(!out.exists(), "nothing is written on a refusal");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn strategies_are_chosen_ordered_and_renamed_everywhere() {
    let root = common::scratch("combine-select");
    let a = sweep(&root, "first", vec!["random", "maxce", "oracle"], 30);
    let out = root.join("report");
    let options = ReportOptions {
        strategies: vec!["oracle".into(), "random".into()],
        labels: vec![
            parse_label("random=Random baseline").unwrap(),
            parse_label("uniform = Uniform prior").unwrap(),
        ],
        ..ReportOptions::default()
    };
    let summary = write_combined_report(&[&a], &out, &options).unwrap();
    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    assert_eq!(table_strategies(&html), ["oracle", "Random baseline"]);
    assert!(!html.contains(">maxce<"));
    let grid = texts(&out.join("all/grid.svg"));
    let legend: Vec<&String> = grid
        .iter()
        .filter(|t| ["oracle", "Random baseline", "maxce", "random"].contains(&t.as_str()))
        .collect();
    assert_eq!(legend, ["oracle", "Random baseline"]);
    assert!(
        grid.iter().any(|t| t.ends_with("prior Uniform prior")),
        "{grid:?}"
    );
    assert!(
        !grid.iter().any(|t| t.ends_with("prior uniform")),
        "{grid:?}"
    );

    let unknown = ReportOptions {
        strategies: vec!["maxc".into()],
        ..ReportOptions::default()
    };
    let e = write_combined_report(&[&a], &out, &unknown).unwrap_err();
    assert!(matches!(e, ReportError::Selection { .. }));
    let e = e.to_string();
    assert!(
        e.contains("`maxc`") && e.contains("random, maxce, oracle"),
        "{e}"
    );
    let bad_label = ReportOptions {
        labels: vec![("nope".into(), "X".into())],
        ..ReportOptions::default()
    };
    let e = write_combined_report(&[&a], &out, &bad_label)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no strategy or prior `nope`"), "{e}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_label_needs_both_sides() {
    assert_eq!(
        parse_label("prior_rbf=RBF prior").unwrap(),
        ("prior_rbf".to_owned(), "RBF prior".to_owned())
    );
    assert_eq!(parse_label("a=b=c").unwrap().1, "b=c");
    for bad in ["", "abc", "=x", "x=", " = "] {
        let e = parse_label(bad).unwrap_err().to_string();
        assert!(e.contains("expected OLD=NEW"), "{bad}: {e}");
    }
}

/// The cells of the lockbox × strategy table of `prior`, as text, row by row.
fn matrix_rows(html: &str, prior: &str) -> Vec<Vec<String>> {
    let start = html
        .find("id=\"by-lockbox\"")
        .expect("a lockbox × strategy table");
    let part = &html[start..];
    let table = part
        .split(&format!("<h3>prior {prior}</h3>"))
        .nth(1)
        .unwrap()
        .split("</table>")
        .next()
        .unwrap();
    table
        .split("<tr")
        .skip(2)
        .map(|row| {
            row.split("<t")
                .skip(1)
                .filter_map(|c| c.split_once('>').map(|(_, rest)| rest))
                .map(|c| c.split("</t").next().unwrap().to_owned())
                .filter(|c| !c.is_empty())
                .collect()
        })
        .collect()
}

#[test]
fn the_lockbox_by_strategy_table_keeps_boxes_apart_and_counts_joints_as_fractions() {
    let root = common::scratch("combine-matrix");
    let a = sweep(&root, "first", vec!["random", "maxce", "oracle"], 30);
    let b = sweep(&root, "second", vec!["expert"], 30);
    let out = root.join("report");
    let summary = write_combined_report(&[&a, &b], &out, &ReportOptions::default()).unwrap();
    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    let rows = matrix_rows(&html, "uniform");
    assert_eq!(rows.len(), 3, "two lockboxes and the mean: {rows:?}");
    assert_eq!(rows[0][0], "serial-4");
    assert_eq!(rows[1][0], "zigzag-5");
    assert_eq!(rows[2][0], "mean over lockboxes");
    // A column per strategy of both sweeps, each cell success · median · correct fraction.
    assert_eq!(rows[0].len(), 1 + 4);
    for row in &rows[..2] {
        for cell in &row[1..] {
            let parts: Vec<&str> = cell.split(" · ").collect();
            assert_eq!(parts.len(), 3, "{cell}");
            assert!(parts[0].ends_with('%') && parts[2].ends_with('%'), "{cell}");
            let fraction: f64 = parts[2].trim_end_matches('%').parse().unwrap();
            assert!((0.0..=100.0).contains(&fraction), "{cell}");
        }
    }
    // The mean row averages the two boxes' success rates.
    let rate = |cell: &str| -> f64 { cell.split('%').next().unwrap().parse().unwrap() };
    for col in 1..rows[0].len() {
        let mean = (rate(&rows[0][col]) + rate(&rows[1][col])) / 2.0;
        assert!(
            (rate(&rows[2][col]) - mean).abs() <= 1.0,
            "column {col}: {rows:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&root);
}
