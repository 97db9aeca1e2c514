//! The design page: `design.html` from the files `lockbox design FILE --out DIR` writes
//! (`designs.csv`, `confusion.csv`, `curve.csv`, `manifest.json`; docs/fitting.md, "Planning an
//! experiment"): the ranking table, the confusion matrices of the search's best design and of
//! the layout files' designs, and recovery against actions per subject.
//!
//! Like the other pages it reads files only, finds columns by name, draws everything in memory
//! and writes each file whole (a temporary renamed into place), the page last.

use std::collections::HashMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

use lockbox_results::manifest::{DesignManifest, Manifest};

use crate::error::ReportError;
use crate::fit_report::write_whole;
use crate::html::{escape, inline_svg, CSS};
use crate::plot::design::{recovery_curve_figure, RecoveryCurve};
use crate::plot::recovery::{confusion_figure, Confusion};

/// The folder, beside `design.html`, that holds its figures as files.
pub const DESIGN_FIGURES: &str = "design-figures";

/// How many of the ranking's rows the page's table shows (all are in designs.csv).
const TABLE_ROWS: usize = 20;

/// A CSV file's rows as maps from column to field.
struct Csv {
    path: PathBuf,
    rows: Vec<HashMap<String, String>>,
}

impl Csv {
    fn read(dir: &Path, name: &str) -> Result<Csv, ReportError> {
        let path = dir.join(name);
        if !path.is_file() {
            return Err(ReportError::MissingFile { path });
        }
        let mut reader = csv::Reader::from_path(&path).map_err(|e| ReportError::Row {
            path: path.clone(),
            line: 1,
            problem: e.to_string(),
        })?;
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| ReportError::Row {
                path: path.clone(),
                line: 1,
                problem: e.to_string(),
            })?
            .iter()
            .map(str::to_owned)
            .collect();
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let record = record.map_err(|e| ReportError::Row {
                path: path.clone(),
                line: i as u64 + 2,
                problem: e.to_string(),
            })?;
            rows.push(
                header
                    .iter()
                    .cloned()
                    .zip(record.iter().map(str::to_owned))
                    .collect(),
            );
        }
        Ok(Csv { path, rows })
    }

    /// Field `column` of row `i`; an error names the file, line and column.
    fn text<'a>(&'a self, i: usize, column: &str) -> Result<&'a str, ReportError> {
        self.rows[i]
            .get(column)
            .map(String::as_str)
            .ok_or_else(|| ReportError::MissingColumn {
                path: self.path.clone(),
                column: column.into(),
                found: self.rows[i].keys().cloned().collect::<Vec<_>>().join(","),
            })
    }

    /// A number, or `None` for an empty field.
    fn number(&self, i: usize, column: &str) -> Result<Option<f64>, ReportError> {
        let text = self.text(i, column)?;
        if text.is_empty() {
            return Ok(None);
        }
        text.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .map(Some)
            .ok_or_else(|| ReportError::Field {
                path: self.path.clone(),
                line: i as u64 + 2,
                column: column.into(),
                problem: format!("{text:?} is not a finite number"),
            })
    }

    /// A count (a whole number ≥ 0); an error names the file, line and column.
    fn count(&self, i: usize, column: &str) -> Result<usize, ReportError> {
        let text = self.text(i, column)?;
        text.parse().map_err(|_| ReportError::Field {
            path: self.path.clone(),
            line: i as u64 + 2,
            column: column.into(),
            problem: format!("{text:?} is not a count"),
        })
    }
}

/// Reads the design files in `dir` and writes `dir/design.html` and its figures (under
/// [`DESIGN_FIGURES`]); returns the page's path.
pub fn write(dir: &Path) -> Result<PathBuf, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::NotAFolder {
            dir: dir.to_owned(),
        });
    }
    let manifest_path = dir.join("manifest.json");
    let text = std::fs::read_to_string(&manifest_path).map_err(|cause| ReportError::Read {
        path: manifest_path.clone(),
        cause,
    })?;
    let manifest = match Manifest::from_json(&text) {
        Ok(Manifest::Design(m)) => m,
        Ok(other) => {
            return Err(ReportError::Manifest {
                path: manifest_path,
                problem: format!("holds {}, not a design study's", other.kind()),
            })
        }
        Err(e) => {
            return Err(ReportError::Manifest {
                path: manifest_path,
                problem: e.to_string(),
            })
        }
    };
    let designs = Csv::read(dir, "designs.csv")?;
    let confusion = Csv::read(dir, "confusion.csv")?;
    let curve = Csv::read(dir, "curve.csv")?;
    let (html, figures) = page(&manifest, &designs, &confusion, &curve)?;
    let folder = dir.join(DESIGN_FIGURES);
    std::fs::create_dir_all(&folder).map_err(|cause| ReportError::Write {
        path: folder.clone(),
        cause,
    })?;
    for (name, svg) in &figures {
        write_whole(&folder.join(name), svg)?;
    }
    let path = dir.join("design.html");
    write_whole(&path, &html)?;
    Ok(path)
}

/// `v [lo, hi]` with `digits` decimals.
fn interval(designs: &Csv, i: usize, column: &str, digits: usize) -> Result<String, ReportError> {
    let v = designs.number(i, column)?;
    let lo = designs.number(i, &format!("{column}_lo"))?;
    let hi = designs.number(i, &format!("{column}_hi"))?;
    Ok(match (v, lo, hi) {
        (Some(v), Some(lo), Some(hi)) => {
            format!("{v:.digits$} <span class=\"dim\">[{lo:.digits$}, {hi:.digits$}]</span>")
        }
        _ => "–".into(),
    })
}

/// The held-out recovery of row `i` in words: `62/160 (39 %, 95% 32–47 %)`.
fn recovery_words(designs: &Csv, i: usize) -> Result<Option<String>, ReportError> {
    let (Some(r), Some(lo), Some(hi)) = (
        designs.number(i, "recovery")?,
        designs.number(i, "recovery_lo")?,
        designs.number(i, "recovery_hi")?,
    ) else {
        return Ok(None);
    };
    Ok(Some(format!(
        "{}/{} ({:.0} %, 95% {:.0}–{:.0} %)",
        designs.text(i, "validated_correct")?,
        designs.text(i, "validated_subjects")?,
        100.0 * r,
        100.0 * lo,
        100.0 * hi
    )))
}

type Figures = Vec<(String, String)>;

fn page(
    m: &DesignManifest,
    designs: &Csv,
    confusion: &Csv,
    curve: &Csv,
) -> Result<(String, Figures), ReportError> {
    let mut figures = Vec::new();
    let mut html = String::new();
    let title = escape(&m.design_file);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>lockbox design: {title}</title>\n<style>{CSS}\ntr.top td {{ background: #d9f0d3; }}\n\
         td {{ white-space: nowrap; }}\n</style>\n</head>\n<body>\n\
         <h1>lockbox design study: {title}</h1>\n"
    );
    let _ = writeln!(
        html,
        "<p class=\"facts\">{} designs ({} from layout files, {} generated) · {} generators · \
         {} actions per subject · search: {} subjects per generator (parameters known) · \
         validation: {} fresh subjects per generator, fitted against {} candidates · β {} · ε {}</p>",
        m.designs,
        m.designs_from_files,
        m.designs_generated,
        m.generators.len(),
        m.actions,
        m.search_subjects,
        m.subjects,
        m.candidates.len(),
        escape(&join(&m.beta)),
        escape(&join(&m.epsilon)),
    );
    html.push_str(
        "<nav><a href=\"#ranking\">ranking</a><a href=\"#confusion\">confusion matrices</a>\
         <a href=\"#curve\">recovery against actions</a><a href=\"#reading\">how to read</a></nav>\n",
    );
    // The summary: the best design against the layout files' designs.
    let from_file: Vec<usize> = (0..designs.rows.len())
        .filter(|&i| designs.text(i, "origin").is_ok_and(|o| o == "file"))
        .collect();
    if !designs.rows.is_empty() {
        let best = designs.text(0, "design")?;
        let mut sentence = format!(
            "<p>The search's best design, <b>{}</b>, assigned {} of its held-out subjects to \
             their generator",
            escape(best),
            recovery_words(designs, 0)?.unwrap_or_else(|| "–".into())
        );
        for &i in from_file.iter().filter(|&&i| i != 0) {
            let _ = write!(
                sentence,
                "; {} {}",
                escape(designs.text(i, "design")?),
                recovery_words(designs, i)?.unwrap_or_else(|| "–".into())
            );
        }
        let _ = writeln!(
            sentence,
            " (chance: {:.0} %).</p>",
            100.0 / m.generators.len().max(1) as f64
        );
        html.push_str(&sentence);
    }
    // The ranking table: the first rows and every layout file's design.
    let _ = writeln!(
        html,
        "<h2 id=\"ranking\">Ranking</h2>\n<p>The first {TABLE_ROWS} designs of the search and \
         every layout file's; designs.csv has all {}.</p>\n<table>\n<tr><th>rank</th>\
         <th>design</th><th>origin</th><th>joints</th><th>2-to-1</th><th>information (bits)</th>\
         <th>posterior of the truth</th><th>MAP recovery</th><th>held-out recovery (AIC)</th></tr>",
        designs.rows.len()
    );
    for i in 0..designs.rows.len() {
        if i >= TABLE_ROWS && !from_file.contains(&i) {
            continue;
        }
        let class = if i == 0 { " class=\"top\"" } else { "" };
        let _ = writeln!(
            html,
            "<tr{class}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(designs.text(i, "rank")?),
            escape(designs.text(i, "design")?),
            escape(designs.text(i, "origin")?),
            escape(designs.text(i, "joints")?),
            escape(designs.text(i, "two_to_one")?),
            interval(designs, i, "information_bits", 2)?,
            interval(designs, i, "posterior_true", 2)?,
            interval(designs, i, "map_recovery", 2)?,
            recovery_words(designs, i)?.unwrap_or_else(|| "–".into()),
        );
    }
    html.push_str("</table>\n");
    // Confusion matrices: the best design's and each layout file's.
    html.push_str("<h2 id=\"confusion\">Confusion matrices</h2>\n");
    let mut shown: Vec<usize> = vec![0];
    shown.extend(from_file.iter().filter(|&&i| i != 0));
    for (n, &i) in shown.iter().enumerate() {
        if designs.rows.is_empty() {
            break;
        }
        let name = designs.text(i, "design")?;
        let cells: Vec<usize> = (0..confusion.rows.len())
            .filter(|&c| confusion.text(c, "design").is_ok_and(|d| d == name))
            .collect();
        if cells.is_empty() {
            continue;
        }
        let mut generators: Vec<String> = Vec::new();
        let mut assigned: Vec<String> = Vec::new();
        for &c in &cells {
            let g = confusion.text(c, "generator")?.to_string();
            let a = confusion.text(c, "assigned")?.to_string();
            if !generators.contains(&g) {
                generators.push(g);
            }
            if !assigned.contains(&a) {
                assigned.push(a);
            }
        }
        let mut fractions = vec![vec![None; assigned.len()]; generators.len()];
        for &c in &cells {
            let g = generators
                .iter()
                .position(|x| x == confusion.text(c, "generator").unwrap_or_default())
                .unwrap_or(0);
            let a = assigned
                .iter()
                .position(|x| x == confusion.text(c, "assigned").unwrap_or_default())
                .unwrap_or(0);
            fractions[g][a] = confusion.number(c, "fraction")?;
        }
        let file = format!("confusion-{}.svg", n + 1);
        let svg = confusion_figure(
            &file,
            &format!("Held-out recovery — {name}"),
            &format!(
                "row: generator · column: best fit by AIC · {} actions, {} subjects per generator",
                m.actions, m.subjects
            ),
            &Confusion {
                generators,
                assigned,
                fractions,
            },
        )?;
        let caption = format!(
            "{name} (rank {}): {}",
            designs.text(i, "rank")?,
            recovery_words(designs, i)?.unwrap_or_else(|| "–".into())
        );
        html.push_str(&figure(&svg, &caption, &file));
        figures.push((file, svg));
    }
    // Recovery against actions per subject.
    let mut curves: Vec<RecoveryCurve> = Vec::new();
    for r in 0..curve.rows.len() {
        let design = curve.text(r, "design")?.to_string();
        let point = (
            curve.count(r, "actions")?,
            curve.number(r, "recovery")?.unwrap_or(0.0),
            curve.number(r, "recovery_lo")?.unwrap_or(0.0),
            curve.number(r, "recovery_hi")?.unwrap_or(0.0),
        );
        match curves.iter_mut().find(|c| c.design == design) {
            Some(c) => c.points.push(point),
            None => curves.push(RecoveryCurve {
                design,
                points: vec![point],
            }),
        }
    }
    html.push_str("<h2 id=\"curve\">Recovery against actions per subject</h2>\n");
    if !curves.is_empty() {
        let file = "recovery-curve.svg".to_string();
        let svg = recovery_curve_figure(
            &file,
            &format!(
                "held-out subjects, {} per generator, each fitted against every candidate",
                m.subjects
            ),
            &curves,
            1.0 / m.generators.len().max(1) as f64,
        )?;
        html.push_str(&figure(
            &svg,
            "recovery against actions per subject: the search's best design and the layout files' (curve.csv)",
            &file,
        ));
        figures.push((file, svg));
    }
    html.push_str(READING);
    html.push_str("</body>\n</html>\n");
    Ok((html, figures))
}

fn join(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn figure(svg: &str, caption: &str, file: &str) -> String {
    format!(
        "<figure>\n{}\n<figcaption>{} <span class=\"dim\">(also saved as {DESIGN_FIGURES}/{})</span></figcaption>\n</figure>\n",
        inline_svg(svg, caption),
        escape(caption),
        escape(file)
    )
}

const READING: &str = r#"<h2 id="reading">How to read</h2>
<ul>
<li>Every design (a box and where it starts) was scored in two stages. The <b>search</b>
simulates subjects from every generator and asks how well the data name their generator when
the generators' β and ε are known: <b>information</b> is the mutual information between
generator and data in bits (0: the data say nothing; log₂ K: they always name it),
<b>posterior of the truth</b> the expected posterior probability of the true generator,
<b>MAP recovery</b> the fraction whose most probable generator is their own. Brackets are 95%
intervals (normal approximation, stratified by generator). Designs are ranked by information.</li>
<li>The <b>validation</b> runs the search's best designs and every layout file's on fresh
subjects (other seeds than the search's), fits every candidate to each subject with β and ε free,
and assigns the subject to its AIC rank 1, as <code>lockbox fit --recover</code> does.
<b>Held-out recovery</b> is the fraction assigned to their own generator, with a Wilson 95%
interval. It is lower than the MAP recovery: fitting β and ε costs information.</li>
<li>A confusion matrix's row is a generator, its column the candidate assigned; the diagonal
(outlined) is recovery. Generators that stay confused on every design choose alike on these
boxes.</li>
<li>The curve shows how recovery grows with actions per subject for the search's best design and
the layout files' designs; the dashed line is chance, 1/K.</li>
</ul>
"#;
