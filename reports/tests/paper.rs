//! Paper figures: drawn at print size, every font at least 8 pt when printed.
//!
//! Set `LOCKBOX_REPORT_KEEP=<dir>` to keep the report (to render its paper figures).

mod common;

use std::path::{Path, PathBuf};

use lockbox_reports::plot::PaperStyle;
use lockbox_reports::{write_report, ReportOptions};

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

/// What a paper figure prints: its width in inches, and every text with its size in points
/// at that width and its x position in viewBox units.
struct Printed {
    width_in: f64,
    view_width: f64,
    texts: Vec<(String, f64, f64)>,
}

fn printed(path: &Path) -> Printed {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{}: not well-formed XML: {e}", path.display()));
    let root = doc.root_element();
    let width = root.attribute("width").unwrap();
    let width_in: f64 = width
        .strip_suffix("in")
        .unwrap_or_else(|| panic!("{}: width {width} not in inches", path.display()))
        .parse()
        .unwrap();
    let view: Vec<f64> = root
        .attribute("viewBox")
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    // Points per viewBox unit at print size.
    let pt_per_unit = width_in * 72.0 / view[2];
    let texts = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let size: f64 = n.attribute("font-size").unwrap().parse().unwrap();
            let x: f64 = n.attribute("x").unwrap().parse().unwrap();
            (
                n.text().unwrap_or("").trim().to_owned(),
                size * pt_per_unit,
                x,
            )
        })
        .collect();
    Printed {
        width_in,
        view_width: view[2],
        texts,
    }
}

fn paper_figures(out: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(out.join("paper"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

#[test]
fn one_column_figures_print_every_text_at_8_pt_or_more_within_3_5_in() {
    let root = place("paper-one-column");
    let results = root.join("results");
    common::Fixture::default().write(&results);
    let out = root.join("report");
    let options = ReportOptions {
        paper: Some(PaperStyle::ONE_COLUMN),
        ..ReportOptions::default()
    };
    let summary = write_report(&results, &out, &options).unwrap();
    let files = paper_figures(&out);
    assert_eq!(
        files.len(),
        (5 + 1) * 2,
        "a paper figure per metric and prior, and the steps to open per prior"
    );
    for prior in ["uniform", "adversarial"] {
        assert!(out
            .join(format!("paper/steps-to-open-{prior}.svg"))
            .exists());
    }
    for file in &files {
        let p = printed(file);
        assert_eq!(p.width_in, 3.5, "{}", file.display());
        assert!(!p.texts.is_empty());
        for (text, pt, x) in &p.texts {
            assert!(
                *pt >= 7.999,
                "{}: {text:?} prints at {pt:.2} pt",
                file.display()
            );
            assert!(
                (0.0..p.view_width).contains(x),
                "{}: {text:?} starts outside the figure (x = {x})",
                file.display()
            );
        }
        // The legend (or the strip's rows) names every strategy, a bound as one.
        for s in ["random", "maxce", "oracle"] {
            assert!(
                p.texts
                    .iter()
                    .any(|(t, _, _)| t == s || *t == format!("{s} (bound)")),
                "{}: no {s}",
                file.display()
            );
        }
    }
    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    assert!(html.contains("Paper figures"));
    assert!(html.contains("paper/kl_truth-uniform.svg"));
    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}

#[test]
fn two_column_and_font_scale_change_width_and_text_sizes() {
    let root = place("paper-two-column");
    let results = root.join("results");
    common::Fixture::default().write(&results);
    let out = root.join("report");
    let style = PaperStyle {
        font_scale: 1.25,
        ..PaperStyle::TWO_COLUMN
    };
    let options = ReportOptions {
        paper: Some(style),
        ..ReportOptions::default()
    };
    write_report(&results, &out, &options).unwrap();
    let p = printed(&out.join("paper/entropy-adversarial.svg"));
    assert_eq!(p.width_in, 7.0);
    let smallest = p.texts.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    assert!(
        (smallest - 10.0).abs() < 1e-6,
        "8 pt × 1.25, found {smallest}"
    );

    // Without a preset there is no paper folder; a scale below 1 is refused.
    let plain = root.join("plain");
    write_report(&results, &plain, &ReportOptions::default()).unwrap();
    assert!(!plain.join("paper").exists());
    let small = ReportOptions {
        paper: Some(PaperStyle {
            font_scale: 0.5,
            ..PaperStyle::ONE_COLUMN
        }),
        ..ReportOptions::default()
    };
    let e = write_report(&results, &root.join("small"), &small)
        .unwrap_err()
        .to_string();
    assert!(e.contains("font scale 0.5"), "{e}");
    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}

#[test]
fn png_export_renders_every_figure_with_a_system_font() {
    let root = place("paper-png");
    let results = root.join("results");
    common::Fixture {
        priors: vec!["uniform"],
        ..common::Fixture::default()
    }
    .write(&results);
    let out = root.join("report");
    let options = ReportOptions {
        paper: Some(PaperStyle::ONE_COLUMN),
        png: true,
        ..ReportOptions::default()
    };
    let summary = match write_report(&results, &out, &options) {
        Ok(s) => s,
        // A machine without any sans-serif font gets a clear refusal instead.
        Err(e) => {
            let e = e.to_string();
            assert!(
                e.contains("no sans-serif font") && e.contains("apt-get"),
                "{e}"
            );
            return;
        }
    };
    let font = summary.png_font.expect("the font used");
    assert!(!font.is_empty());
    let mut svgs = Vec::new();
    for folder in ["all", "paper"] {
        for entry in std::fs::read_dir(out.join(folder)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "svg") {
                svgs.push(path);
            }
        }
    }
    assert_eq!(svgs.len(), summary.figures);
    for svg in &svgs {
        let png = std::fs::read(svg.with_extension("png"))
            .unwrap_or_else(|e| panic!("{}: no PNG beside it: {e}", svg.display()));
        assert_eq!(&png[1..4], b"PNG", "{}", svg.display());
        // IHDR: width and height, big-endian, at bytes 16..24.
        let width = u32::from_be_bytes(png[16..20].try_into().unwrap());
        if svg.parent().unwrap().ends_with("paper") {
            assert_eq!(width, 1050, "3.5 in at 300 dpi: {}", svg.display());
        } else {
            assert!(width > 1000, "{}", svg.display());
        }
    }
    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}

#[test]
fn small_multiples_give_a_panel_per_strategy_with_the_others_in_grey() {
    let root = place("small-multiples");
    let results = root.join("results");
    common::Fixture::default().write(&results);
    let out = root.join("report");
    let options = ReportOptions {
        small_multiples: true,
        ..ReportOptions::default()
    };
    let summary = write_report(&results, &out, &options).unwrap();
    let path = out.join("all/multiples/correct-uniform.svg");
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect();
    // A panel caption per strategy.
    for s in ["random", "maxce", "oracle"] {
        assert_eq!(
            texts.iter().filter(|t| *t == s).count(),
            1,
            "{s}: {texts:?}"
        );
    }
    // Each panel draws its strategy in colour and the other two in the reference grey.
    let grey = text.matches("#C4C4C4").count() + text.matches("#c4c4c4").count();
    assert!(
        grey >= 3 * 2,
        "the other strategies' lines are grey ({grey} found)"
    );
    assert!(
        text.contains("#0072B2") || text.contains("#0072b2"),
        "random keeps its blue"
    );
    let html = std::fs::read_to_string(&summary.index_html).unwrap();
    assert!(html.contains("all/multiples/correct-uniform.svg"));
    // Off by default.
    let plain = root.join("plain");
    write_report(&results, &plain, &ReportOptions::default()).unwrap();
    assert!(!plain.join("all/multiples").exists());
    if std::env::var_os("LOCKBOX_REPORT_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
}

#[test]
fn the_counts_of_a_one_column_strip_end_inside_the_figure() {
    // 2 lockboxes × 50 trials: each row's count is k/100, whose last digit used to fall past
    // the right edge ("29/100" printed as "29/10").
    let root = place("paper-counts");
    let results = root.join("results");
    common::Fixture {
        trials: 50,
        ..common::Fixture::default()
    }
    .write(&results);
    let out = root.join("report");
    let options = ReportOptions {
        paper: Some(PaperStyle::ONE_COLUMN),
        ..ReportOptions::default()
    };
    write_report(&results, &out, &options).unwrap();
    let path = out.join("paper/steps-to-open-uniform.svg");
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let view_width: f64 = doc
        .root_element()
        .attribute("viewBox")
        .unwrap()
        .split(' ')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    let mut counts = 0;
    for node in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let t = node.text().unwrap_or("").trim();
        let Some((k, n)) = t.split_once('/') else {
            continue;
        };
        if n != "100" || k.parse::<u32>().is_err() {
            continue;
        }
        let x: f64 = node.attribute("x").unwrap().parse().unwrap();
        let size: f64 = node.attribute("font-size").unwrap().parse().unwrap();
        // The report's own estimate of a text's width, 0.6 em a character.
        let end = x + 0.6 * size * t.chars().count() as f64;
        assert!(end <= view_width, "{t:?} ends at {end:.1} of {view_width}");
        counts += 1;
    }
    assert_eq!(counts, 3, "a count per strategy");
    let _ = std::fs::remove_dir_all(&root);
}
