//! The fit and recovery pages from small hand-written fixtures (tests/fixtures/fit/ and
//! tests/fixtures/recovery/): well-formed figures, the ranking and ΔAIC checked by hand, the
//! optional files optional, and bad files refused with the file and line.
//!
//! Set `LOCKBOX_REPORT_KEEP=<dir>` to keep the pages written (to look at them).

mod common;

use std::path::{Path, PathBuf};

use lockbox_reports::fit_report::{
    is_fit_folder, is_recovery_folder, write, write_recovery, FitReportOptions,
};

fn fixtures(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// A fresh folder holding copies of the fixture files `files` of `fixture`.
fn folder_with(test: &str, fixture: &str, files: &[&str]) -> PathBuf {
    let dir = match std::env::var_os("LOCKBOX_REPORT_KEEP") {
        Some(keep) => {
            let dir = PathBuf::from(keep).join(test);
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            dir
        }
        None => common::scratch(test),
    };
    for f in files {
        std::fs::copy(fixtures(fixture).join(f), dir.join(f)).unwrap();
    }
    dir
}

/// Every SVG under `dir`, parsed (which fails on XML that is not well-formed), with its texts.
fn svgs(dir: &Path) -> Vec<(PathBuf, Vec<String>)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "svg") {
            let text = std::fs::read_to_string(&path).unwrap();
            let doc = roxmltree::Document::parse(&text)
                .unwrap_or_else(|e| panic!("{}: not well-formed XML: {e}", path.display()));
            assert_eq!(doc.root_element().tag_name().name(), "svg");
            let texts = doc
                .descendants()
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
                .collect();
            out.push((path, texts));
        }
    }
    out.sort();
    out
}

/// The cells of each row of the first `<table class="ranking">`, tags stripped.
fn ranking_rows(html: &str) -> Vec<Vec<String>> {
    let start = html.find("<table class=\"ranking\">").unwrap();
    let end = start + html[start..].find("</table>").unwrap();
    let body = &html[start..end];
    body.split("<tr")
        .skip(2) // before the first row, and the header
        .map(|row| {
            row.split("<td")
                .skip(1)
                .map(|cell| {
                    let inner = &cell[cell.find('>').unwrap() + 1..];
                    let inner = inner.split("</td>").next().unwrap();
                    strip_tags(inner)
                })
                .collect()
        })
        .collect()
}

fn strip_tags(html: &str) -> String {
    let mut out = String::new();
    let mut inside = false;
    for c in html.chars() {
        match c {
            '<' => inside = true,
            '>' => inside = false,
            c if !inside => out.push(c),
            _ => {}
        }
    }
    out.trim()
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

#[test]
fn the_fit_page_ranks_by_aic_with_hand_checked_deltas_and_weights() {
    let dir = folder_with(
        "fit-full",
        "fit",
        &["fits.csv", "choices.csv", "subjects.csv"],
    );
    assert!(is_fit_folder(&dir) && !is_recovery_folder(&dir));
    let page = write(&dir, &FitReportOptions::default()).unwrap();
    assert_eq!(page, dir.join("fit.html"));
    let html = std::fs::read_to_string(&page).unwrap();

    let rows = ranking_rows(&html);
    let names: Vec<&str> = rows.iter().map(|r| r[1].as_str()).collect();
    // AIC 40 < 42 < 46 < 64.38, whatever the file's order.
    assert_eq!(
        names,
        ["maxce/uniform", "expert", "minent/uniform", "random"]
    );
    let delta: Vec<&str> = rows.iter().map(|r| r[5].as_str()).collect();
    assert_eq!(delta, ["0.00", "2.00", "6.00", "24.38"]);
    // exp(−Δ/2) = 1, e^−1, e^−3, e^−12.19, over their sum 1.417672: 0.705, 0.259, 0.035, tiny.
    let akaike: Vec<&str> = rows.iter().map(|r| r[6].as_str()).collect();
    assert_eq!(akaike, ["0.705", "0.259", "0.035", "<0.001"]);
    // BIC 42, 43, 48, 64.38: Δ = 0, 1, 6, 22.38 → 1, 0.6065, 0.0498, ~0 over 1.6563.
    let schwarz: Vec<&str> = rows.iter().map(|r| r[8].as_str()).collect();
    assert_eq!(schwarz, ["0.604", "0.366", "0.030", "<0.001"]);
    // Columns: rank, candidate, k, log L, AIC, ΔAIC, Akaike, BIC, Schwarz, LR, p vs random,
    // β ± se, β profile, ε ± se, ε profile, informative, fit.
    assert_eq!(rows[0][11], "4.000 ± 1.500");
    assert_eq!(rows[0][13], "0.100 ± 0.050");
    assert_eq!(rows[2][11], "3.000 (no se)");
    // The fixture predates p_random, the profile intervals and the informative counts.
    assert_eq!((rows[0][10].as_str(), rows[0][12].as_str()), ("–", "–"));
    assert!(
        rows[2][16].starts_with("degenerate: coordinate 1"),
        "{:?}",
        rows[2]
    );
    assert_eq!(rows[0][16], "ok");
    assert!(html.contains("1 of 2 subjects are best explained by the pooled winner"));

    let figures = svgs(&dir.join("fit-figures"));
    let files: Vec<String> = figures
        .iter()
        .map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files, ["choices.svg", "parameters.svg"]);
    let choice_texts = &figures[0].1;
    // The three best candidates but random, and random as the chance line (1/5).
    for expected in [
        "maxce/uniform",
        "expert",
        "minent/uniform",
        "random: 1/N = 0.2",
    ] {
        assert!(
            choice_texts.iter().any(|t| t == expected),
            "{expected} not in {choice_texts:?}"
        );
    }
    let parameter_texts = &figures[1].1;
    assert!(parameter_texts
        .iter()
        .any(|t| t == "minent/uniform (degenerate)"));
    assert!(
        !parameter_texts.iter().any(|t| t == "random"),
        "random has no parameter to draw"
    );
    // The page is self-contained: figures inline, no address outside it.
    assert!(html.matches("<svg").count() >= 2);
    assert!(!html.contains("http:") && !html.contains("https:"));
}

/// The columns the verdicts added: ties shown as `=1` in the documented order (fewer
/// parameters first), the verdict against chance, profile intervals, informative counts in red
/// below the threshold, and the flags beside a fit's reason.
#[test]
fn the_page_shows_ties_the_chance_verdict_profiles_and_informative_counts() {
    let dir = folder_with("fit-verdicts", "fit", &[]);
    let text = std::fs::read_to_string(fixtures("fit").join("fits.csv")).unwrap();
    let mut lines = text.lines();
    let mut csv = lines.next().unwrap().to_owned()
        + ",p_random,informative,profile_beta_low,profile_beta_high,profile_epsilon_low,\
           profile_epsilon_high,flags\n";
    for line in lines {
        // Expert's pooled AIC 42 → 40, maxce's: the two tie.
        let line = line.replace(
            ",expert,uniform,1,1,20,-20,42,",
            ",expert,uniform,1,1,20,-20,40,",
        );
        let extra = if line.contains(",random,random,") {
            ",,,,,,,".to_owned()
        } else if line.contains(",expert,") {
            ",0.3,,,,0.01,0.2,".to_owned()
        } else {
            ",0.5,4,2.5,9.75,0.01,0.3,β's profile interval open at its upper edge".to_owned()
        };
        csv += &(line + &extra + "\n");
    }
    std::fs::write(dir.join("fits.csv"), csv).unwrap();
    let html = std::fs::read_to_string(write(&dir, &FitReportOptions::default()).unwrap()).unwrap();
    let rows = ranking_rows(&html);
    let first: Vec<(&str, &str)> = rows
        .iter()
        .take(2)
        .map(|r| (r[0].as_str(), r[1].as_str()))
        .collect();
    assert_eq!(first, [("=1", "expert"), ("=1", "maxce/uniform")]);
    assert_eq!(rows[2][0], "3");
    assert!(html.contains(
        "<b>Verdict:</b> no candidate explains these data better than chance (likelihood \
         ratio p = 0.300 for the closest, expert)."
    ));
    assert!(html.contains("Tied first (equal AIC, within 1e-6): expert, maxce/uniform."));
    let maxce = &rows[1];
    assert_eq!(maxce[10], "0.500");
    assert_eq!(maxce[12], "[2.500, 9.750]");
    assert_eq!(maxce[14], "[0.010, 0.300]");
    assert_eq!(maxce[15], "4");
    assert!(html.contains("<span class=\"degenerate\">4</span>"));
    assert_eq!(maxce[16], "β&#39;s profile interval open at its upper edge");
}

#[test]
fn top_limits_the_choice_curves() {
    let dir = folder_with("fit-top", "fit", &["fits.csv", "choices.csv"]);
    let options = FitReportOptions {
        top: 1,
        title: Some("one <curve>".into()),
    };
    let html = std::fs::read_to_string(write(&dir, &options).unwrap()).unwrap();
    assert!(html.contains("lockbox fit: one &lt;curve&gt;"), "escaped");
    let figures = svgs(&dir.join("fit-figures"));
    let texts = &figures[0].1;
    assert!(texts.iter().any(|t| t == "maxce/uniform"));
    assert!(!texts.iter().any(|t| t == "expert"), "{texts:?}");
}

#[test]
fn without_subjects_csv_the_subjects_come_from_the_per_subject_fits() {
    let dir = folder_with("fit-no-subjects", "fit", &["fits.csv", "choices.csv"]);
    let html = std::fs::read_to_string(write(&dir, &FitReportOptions::default()).unwrap()).unwrap();
    assert!(html.contains("the folder has no subjects.csv"));
    // Subject a: AIC 22 (maxce) < 26 = 26; subject b: 18 (expert) < 23: as subjects.csv says.
    assert!(html.contains("1 of 2 subjects are best explained by the pooled winner"));
}

#[test]
fn only_fits_csv_is_required() {
    let dir = folder_with("fit-only-fits", "fit", &[]);
    let pooled: String = std::fs::read_to_string(fixtures("fit").join("fits.csv"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("subject,"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("fits.csv"), pooled).unwrap();
    let html = std::fs::read_to_string(write(&dir, &FitReportOptions::default()).unwrap()).unwrap();
    assert!(html.contains("no choices.csv"));
    assert!(html.contains("No per-subject fits"));
    assert_eq!(
        svgs(&dir.join("fit-figures")).len(),
        1,
        "the parameters only"
    );
}

#[test]
fn a_missing_column_or_a_bad_value_names_the_file_and_line() {
    let dir = folder_with("fit-bad", "fit", &["choices.csv"]);
    let text = std::fs::read_to_string(fixtures("fit").join("fits.csv")).unwrap();
    std::fs::write(dir.join("fits.csv"), text.replace(",aic,", ",AIC_typo,")).unwrap();
    let err = write(&dir, &FitReportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("fits.csv:1: missing column `aic`"), "{err}");
    assert!(!dir.join("fit.html").exists(), "nothing written");

    std::fs::write(dir.join("fits.csv"), &text).unwrap();
    let choices = std::fs::read_to_string(fixtures("fit").join("choices.csv")).unwrap();
    // Line 4 of the file is the third row.
    let mut lines: Vec<String> = choices.lines().map(String::from).collect();
    lines[3] = lines[3].rsplit_once(',').unwrap().0.to_owned() + ",1.5";
    std::fs::write(dir.join("choices.csv"), lines.join("\n") + "\n").unwrap();
    let err = write(&dir, &FitReportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("choices.csv:4: column `probability`: 1.5 is not between 0 and 1"),
        "{err}"
    );

    let empty = folder_with("fit-none", "fit", &[]);
    let err = write(&empty, &FitReportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("fits.csv: missing"), "{err}");
}

#[test]
fn the_recovery_page_has_a_heatmap_and_scatter_per_layout() {
    let dir = folder_with("recovery", "recovery", &["recovery.csv", "confusion.csv"]);
    assert!(is_recovery_folder(&dir) && !is_fit_folder(&dir));
    let page = write_recovery(&dir, &FitReportOptions::default()).unwrap();
    assert_eq!(page, dir.join("recovery.html"));
    let html = std::fs::read_to_string(&page).unwrap();
    // robot: 3 + 3 of 8 on the diagonal; serial-4: 3 + 1 of 5.
    assert!(
        html.contains("0.75 (6 of 8 subjects assigned their generator)"),
        "robot"
    );
    assert!(
        html.contains("0.80 (4 of 5 subjects assigned their generator)"),
        "serial-4"
    );
    let figures = svgs(&dir.join("recovery-figures"));
    let files: Vec<String> = figures
        .iter()
        .map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        files,
        [
            "beta-1-robot.svg",
            "beta-2-serial-4.svg",
            "confusion-1-robot.svg",
            "confusion-2-serial-4.svg",
            "epsilon-1-robot.svg",
            "epsilon-2-serial-4.svg",
        ]
    );
    // The robot heatmap: rows maxce/uniform, expert; columns those, then minent/uniform, random.
    let heat = &figures[2].1;
    for cell in ["0.75", "0.25"] {
        assert_eq!(heat.iter().filter(|t| *t == cell).count(), 2, "{heat:?}");
    }
    assert_eq!(heat.iter().filter(|t| *t == "–").count(), 4, "{heat:?}");
    // β on robot spans 1 … 64: a log scale; on serial-4 2 … 8: linear.
    assert!(html.contains("true vs fitted β on robot: 4 subjects (1 degenerate refits), log scale"));
    assert!(html.contains("true vs fitted β on serial-4: 3 subjects (0 degenerate refits) <span"));
}

#[test]
fn a_recovery_folder_needs_both_files() {
    let dir = folder_with("recovery-half", "recovery", &["confusion.csv"]);
    assert!(!is_recovery_folder(&dir));
    let err = write_recovery(&dir, &FitReportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("recovery.csv: missing"), "{err}");
}
