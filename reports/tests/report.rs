//! End to end: a synthetic sweep → a report folder whose SVGs and page are checked.
//!
//! Set `LOCKBOX_REPORT_KEEP=<dir>` to keep the synthetic results and their report there (to
//! look at them, or to render them with .ci/render-report.sh).

mod common;

use std::path::{Path, PathBuf};

use lockbox_reports::aggregate::Scope;
use lockbox_reports::metric::Metric;
use lockbox_reports::{write_report, Breakdown, ReportOptions};

fn svg_files(dir: &Path, found: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            svg_files(&path, found);
        } else if path.extension().is_some_and(|e| e == "svg") {
            found.push(path);
        }
    }
}

/// Texts of all `<text>` elements of an SVG, which must be well-formed XML.
fn svg_texts(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{}: not well-formed XML: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let size: f64 = n.attribute("font-size").unwrap().parse().unwrap();
            assert!(
                size >= 11.9,
                "{}: text {:?} at {size}px",
                path.display(),
                n.text()
            );
            n.text().unwrap_or("").trim().to_owned()
        })
        .collect()
}

fn place(name: &str) -> PathBuf {
    match std::env::var_os("LOCKBOX_REPORT_KEEP") {
        Some(keep) => {
            let dir = PathBuf::from(keep).join(name);
            let _ = std::fs::remove_dir_all(&dir);
            dir
        }
        None => common::scratch(name),
    }
}

#[test]
fn synthetic_sweep_gives_well_formed_figures_and_a_self_contained_page() {
    let root = place("synthetic");
    let results = root.join("results");
    let fixture = common::Fixture {
        with_failed_trial: true,
        ..common::Fixture::default()
    };
    fixture.write(&results);
    let options = ReportOptions {
        breakdowns: vec![Breakdown::Family, Breakdown::Lockbox],
        ..ReportOptions::default()
    };
    let out = results.join("report");
    // A first, plain report is then replaced in place by the full one.
    write_report(&results, &out, &ReportOptions::default()).unwrap();
    assert!(!out.join("family").exists());
    let summary = write_report(&results, &out, &options).unwrap();
    assert_eq!(summary.out_dir, out);
    assert_eq!(summary.failed_trials, 1);
    assert_eq!(summary.trials, 2 * 2 * 3 * 5 - 1);
    assert_eq!(summary.warnings.len(), 1, "{:?}", summary.warnings);

    // all + 2 families + 2 lockboxes, each: grid, steps to open, 5 metrics × 2 priors; and the
    // performance profiles and the opening-against-learning figure of all lockboxes.
    let mut svgs = Vec::new();
    svg_files(&out, &mut svgs);
    assert_eq!(svgs.len(), 5 * (2 + 10) + 2);
    assert_eq!(summary.figures, svgs.len());
    for svg in &svgs {
        let texts = svg_texts(svg);
        // The oracle is a bound (trials.csv says so): labelled one for steps to open, a
        // policy like the others on the learning metrics.
        let steps_figure = svg.ends_with("steps-to-open.svg");
        // The profiles draw the strategies only: a bound's profile would say nothing.
        let profiles = svg.ends_with("profiles.svg");
        for strategy in &fixture.strategies {
            if profiles && fixture.bounds.contains(strategy) {
                assert!(!texts.contains(&strategy.to_string()), "{texts:?}");
                continue;
            }
            let entry = if fixture.bounds.contains(strategy) && steps_figure {
                format!("{strategy} (bound)")
            } else {
                strategy.to_string()
            };
            assert!(
                texts.contains(&entry),
                "{}: no legend entry {entry:?} in {texts:?}",
                svg.display()
            );
        }
    }
    let grid = svg_texts(&out.join("all/grid.svg"));
    for axis in [
        "kl_truth (nats)",
        "entropy (nats)",
        "correct (joints)",
        "not_opened (joints)",
        "classified (joints)",
        "step (actions)",
    ] {
        assert!(
            grid.contains(&axis.to_owned()),
            "grid lacks axis label {axis}"
        );
    }
    // The infinite kl_truth of one trial is counted where it is left out.
    let kl = svg_texts(&out.join("all/kl_truth-adversarial.svg"));
    assert!(
        kl.iter()
            .any(|t| t.contains("left out") && t.contains("random 6")),
        "{kl:?}"
    );
    let steps = svg_texts(&out.join("all/steps-to-open.svg"));
    assert!(steps.contains(&"not opened".to_owned()));

    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    let lower = html.to_lowercase();
    for banned in [
        "http:", "https:", "src=", "<script", "<link", "@import", "url(",
    ] {
        assert!(!lower.contains(banned), "index.html contains {banned}");
    }
    // Inline: every figure of the pooled section (grid, steps, trade-off, 10 single), and the
    // grid and steps figures of each of the 4 breakdown sections, and the performance profiles.
    assert_eq!(html.matches("<svg ").count(), 13 + 4 * 2 + 1);
    assert!(html.contains("Synthetic results for the report tests"));
    assert!(html.contains("class=\"best\""));
    assert!(html.contains("not opened"));
    assert!(html.contains("operations limit reached"));
    // The bound is ranked on the final metrics (and, knowing the truth, is best there: best
    // alone, or — five trials a cell are few for a paired test — tied with the runner-up), but
    // labelled and left unranked on steps to open.
    let oracle_rows = table_rows(&html, "oracle");
    assert!(!oracle_rows.is_empty());
    for row in &oracle_rows {
        assert!(
            row.contains("class=\"best\"") || row.contains("class=\"tied\""),
            "{row}"
        );
        assert_eq!(row.matches("(bound)").count(), 2, "{row}");
        assert_eq!(row.matches("class=\"bound\"").count(), 2, "{row}");
    }
    // Nothing but the report beside the results files.
    let mut names: Vec<String> = std::fs::read_dir(&results)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["manifest.json", "report", "steps.csv", "trials.csv"]
    );

    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}

/// The summary-table rows of `strategy`, in every section.
fn table_rows(html: &str, strategy: &str) -> Vec<String> {
    html.split("<tr>")
        .filter_map(|r| r.split("</tr>").next())
        .filter(|r| r.contains(&format!("</span>{strategy}</td>")))
        .map(str::to_owned)
        .collect()
}

#[test]
fn any_names_and_a_single_prior_need_no_code_changes() {
    let root = place("other-names");
    let results = root.join("results");
    let fixture = common::Fixture {
        lockboxes: vec![("robot arm", "robot", 5)],
        priors: vec!["my_prior"],
        strategies: vec![
            "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "oracle",
        ],
        // The role comes from trials.csv, not from a name: here s3 is the bound and a
        // strategy called oracle is none.
        bounds: vec!["s3"],
        without_truth: Vec::new(),
        trials: 1,
        steps: 4,
        with_infinite_kl: false,
        with_failed_trial: false,
    };
    fixture.write(&results);
    let out = root.join("elsewhere/report");
    let options = ReportOptions {
        breakdowns: vec![Breakdown::Lockbox],
        ..ReportOptions::default()
    };
    let summary = write_report(&results, &out, &options).unwrap();
    assert!(out.join("lockbox/robot_arm/grid.svg").is_file());
    for svg in [out.join("all/grid.svg"), out.join("all/steps-to-open.svg")] {
        let texts = svg_texts(&svg);
        assert!(texts.contains(&"s11".to_owned()));
        assert!(texts.contains(&"oracle".to_owned()), "{texts:?}");
        assert!(!texts.contains(&"oracle (bound)".to_owned()), "{texts:?}");
    }
    assert!(svg_texts(&out.join("all/steps-to-open.svg")).contains(&"s3 (bound)".to_owned()));
    assert!(svg_texts(&out.join("all/grid.svg")).contains(&"s3".to_owned()));
    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    assert!(table_rows(&html, "s3")[0].contains("(bound)"));
    assert!(!table_rows(&html, "oracle")[0].contains("(bound)"));
    // Two sections of grid, steps and five metrics; the pooled one's performance profiles and
    // trade-off figure.
    assert_eq!(summary.figures, 2 * (2 + 5) + 2);
    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}

#[test]
fn trials_without_a_truth_are_left_out_of_the_truth_metrics() {
    let root = place("no-truth");
    let results = root.join("results");
    let fixture = common::Fixture {
        without_truth: vec!["zigzag-5"],
        with_infinite_kl: false,
        ..common::Fixture::default()
    };
    fixture.write(&results);
    let options = ReportOptions {
        breakdowns: vec![Breakdown::Lockbox],
        ..ReportOptions::default()
    };
    let out = results.join("report");
    let summary = write_report(&results, &out, &options).unwrap();
    assert_eq!(summary.trials, 2 * 2 * 3 * 5);

    let loaded = lockbox_reports::load::read_results(&results).unwrap();
    let rows = lockbox_reports::aggregate::summary(&loaded, &Scope::All);
    for row in &rows {
        // Half of each strategy's trials (those on zigzag-5) have no truth.
        assert_eq!((row.finished, row.no_truth), (10, 5));
        assert_eq!((row.final_kl.n, row.final_kl.excluded), (5, 0));
        assert_eq!(row.final_correct.n, 5);
    }
    let zigzag = lockbox_reports::aggregate::summary(&loaded, &Scope::Lockbox("zigzag-5".into()));
    assert!(zigzag
        .iter()
        .all(|r| !r.final_kl.has_mean() && r.no_truth == 5));
    let kl = lockbox_reports::aggregate::curves(&loaded, &Scope::All, "uniform", Metric::KlTruth);
    assert!(kl.iter().all(|c| c.no_truth == 5 && c.points[0].n == 5));
    let entropy =
        lockbox_reports::aggregate::curves(&loaded, &Scope::All, "uniform", Metric::Entropy);
    assert!(entropy
        .iter()
        .all(|c| c.no_truth == 0 && c.points[0].n == 10));

    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    assert!(html.contains(">no truth</td>"));
    assert!(html.contains("(5 no truth)"));
    let grid = svg_texts(&out.join("lockbox/zigzag-5/grid.svg"));
    assert!(
        grid.iter().any(|t| t.contains("no truth: 15 trials")),
        "{grid:?}"
    );
    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}
