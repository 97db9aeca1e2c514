//! Bad input names the file, the line and the column, and leaves nothing half-written.

mod common;

use std::path::Path;

use lockbox_reports::{write_report, ReportOptions};

/// Writes a small good sweep, lets `spoil` damage it, and returns the report's error text.
fn error_after(name: &str, spoil: impl FnOnce(&Path)) -> String {
    let root = common::scratch(name);
    let results = root.join("results");
    common::Fixture {
        trials: 2,
        steps: 3,
        ..common::Fixture::default()
    }
    .write(&results);
    spoil(&results);
    let out = root.join("report");
    let err = write_report(&results, &out, &ReportOptions::default())
        .expect_err("the damaged sweep should be refused");
    // Nothing half-written: no report, no temporary folder beside it.
    let left: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["results"], "left behind: {left:?}");
    let _ = std::fs::remove_dir_all(&root);
    err.to_string()
}

/// Replaces the `n`th (1-based) line of a file.
fn edit_line(path: &Path, n: usize, edit: impl FnOnce(&str) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines[n - 1] = edit(&lines[n - 1]);
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

/// Sets column `column` (0-based) of a CSV line.
fn set_field(line: &str, column: usize, value: &str) -> String {
    let mut fields: Vec<&str> = line.split(',').collect();
    fields[column] = value;
    fields.join(",")
}

#[test]
fn a_bad_number_names_file_line_and_column() {
    let err = error_after("bad-number", |dir| {
        edit_line(&dir.join("steps.csv"), 7, |l| set_field(l, 10, "lots"))
    });
    assert!(
        err.ends_with("steps.csv:7: column `correct`: `lots` is not a number"),
        "{err}"
    );
}

#[test]
fn nan_and_negative_infinity_are_refused() {
    let err = error_after("nan", |dir| {
        edit_line(&dir.join("steps.csv"), 3, |l| set_field(l, 13, "NaN"))
    });
    assert!(
        err.contains("steps.csv:3: column `classified`: NaN"),
        "{err}"
    );
    let err = error_after("inf-entropy", |dir| {
        edit_line(&dir.join("steps.csv"), 4, |l| set_field(l, 12, "inf"))
    });
    assert!(
        err.contains("steps.csv:4: column `entropy`: `inf`: only kl_truth"),
        "{err}"
    );
}

#[test]
fn a_missing_column_a_short_row_and_a_bad_flag() {
    let err = error_after("missing-column", |dir| {
        edit_line(&dir.join("trials.csv"), 1, |l| {
            l.replace("steps_to_open", "opened_at")
        })
    });
    assert!(
        err.contains("trials.csv:1: missing column `steps_to_open`"),
        "{err}"
    );
    let err = error_after("short-row", |dir| {
        edit_line(&dir.join("steps.csv"), 5, |l| {
            l.rsplit_once(',').unwrap().0.to_owned()
        })
    });
    assert!(
        err.contains("steps.csv:5: 18 fields, but the header has 19"),
        "{err}"
    );
    let err = error_after("bad-flag", |dir| {
        edit_line(&dir.join("trials.csv"), 3, |l| set_field(l, 10, "yes"))
    });
    assert!(
        err.contains("trials.csv:3: column `solved`: `yes`, expected true or false"),
        "{err}"
    );
}

#[test]
fn values_refused_by_the_row_types_name_their_column() {
    // Read by the field's own deserializer (not by csv's number parsing), yet placed.
    let err = error_after("bad-role", |dir| {
        edit_line(&dir.join("trials.csv"), 2, |l| set_field(l, 4, "referee"))
    });
    assert!(
        err.contains("trials.csv:2: column `role`: unknown variant `referee`"),
        "{err}"
    );
    let err = error_after("bad-observed", |dir| {
        edit_line(&dir.join("steps.csv"), 3, |l| set_field(l, 8, "2"))
    });
    assert!(
        err.contains("steps.csv:3: column `observed`: invalid value: string \"2\", expected true (locked), false (free) or empty"),
        "{err}"
    );
    let err = error_after("negative-step", |dir| {
        edit_line(&dir.join("steps.csv"), 4, |l| set_field(l, 6, "-1"))
    });
    assert!(
        err.ends_with("steps.csv:4: column `step`: `-1` is not a non-negative integer"),
        "{err}"
    );
    let err = error_after("empty-entropy", |dir| {
        edit_line(&dir.join("steps.csv"), 4, |l| set_field(l, 12, ""))
    });
    assert!(
        err.ends_with("steps.csv:4: column `entropy`: empty, expected a number"),
        "{err}"
    );
}

#[test]
fn a_strategy_has_one_role() {
    let err = error_after("two-roles", |dir| {
        let path = dir.join("trials.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        // The first oracle trial becomes a strategy; the others stay bounds.
        let n = text
            .lines()
            .position(|l| l.contains(",oracle,bound,"))
            .unwrap();
        edit_line(&path, n + 1, |l| {
            l.replace(",oracle,bound,", ",oracle,strategy,")
        });
    });
    assert!(err.contains("column `role`: "), "{err}");
    assert!(err.contains("(a strategy has one role)"), "{err}");
}

#[test]
fn duplicate_and_missing_steps_are_named() {
    let err = error_after("duplicate", |dir| {
        let path = dir.join("steps.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        let second = text.lines().nth(1).unwrap().to_owned();
        std::fs::write(&path, format!("{text}{second}\n")).unwrap();
    });
    assert!(err.contains("is already at line 2"), "{err}");
    let err = error_after("missing-step", |dir| {
        let path = dir.join("steps.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        let kept: Vec<&str> = text
            .lines()
            .enumerate()
            .filter(|(i, _)| *i != 3)
            .map(|(_, l)| l)
            .collect();
        std::fs::write(&path, kept.join("\n") + "\n").unwrap();
    });
    assert!(
        err.contains("steps.csv has no row for step 2 of this trial"),
        "{err}"
    );
}

#[test]
fn missing_files_bad_manifest_and_empty_folder() {
    let err = error_after("no-steps", |dir| {
        std::fs::remove_file(dir.join("steps.csv")).unwrap()
    });
    assert!(
        err.ends_with(
            "steps.csv: missing (a results folder holds steps.csv, trials.csv and manifest.json)"
        ),
        "{err}"
    );
    let err = error_after("bad-json", |dir| {
        std::fs::write(
            dir.join("manifest.json"),
            "{\n  \"name\": \"x\",\n  oops\n}",
        )
        .unwrap()
    });
    assert!(
        err.contains("manifest.json: line 3, column 3: not valid JSON"),
        "{err}"
    );
    let err = error_after("no-priors", |dir| {
        std::fs::write(
            dir.join("manifest.json"),
            r#"{"name":"x","description":"","lockboxes":[],"strategies":[]}"#,
        )
        .unwrap()
    });
    assert!(
        err.contains("manifest.json: line 1, column 60: missing field `priors`"),
        "{err}"
    );
    let err = error_after("header-only", |dir| {
        let header = std::fs::read_to_string(dir.join("trials.csv"))
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_owned();
        std::fs::write(dir.join("trials.csv"), header + "\n").unwrap();
    });
    assert!(err.contains("trials.csv: no trials"), "{err}");

    let root = common::scratch("empty");
    let err = write_report(&root, &root.join("report"), &ReportOptions::default()).unwrap_err();
    assert!(err.to_string().contains("no results here"), "{err}");
    assert_eq!(std::fs::read_dir(&root).unwrap().count(), 0);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_missing_folder_is_said_once_in_words() {
    let err = lockbox_reports::load::read_results(std::path::Path::new("/nonexistent/out"))
        .err()
        .unwrap();
    let shown = err.to_string();
    assert!(
        shown.starts_with("/nonexistent/out: no such folder;"),
        "{shown}"
    );
    assert!(
        std::error::Error::source(&err).is_none(),
        "no chained cause to print twice"
    );
}
