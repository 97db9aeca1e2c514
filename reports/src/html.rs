//! The one self-contained page: inline SVG, inline CSS, no scripts, no external resources.

use std::fmt::Write as _;

use serde_json::Value;

use crate::aggregate::SummaryRow;
use crate::load::Results;
use crate::palette::Palette;
use crate::table::summary_table;

/// One inline figure and the file it is also saved as.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The caption under the figure.
    pub caption: String,
    /// The report-relative path of the same figure as a file.
    pub file: String,
    /// The SVG document.
    pub svg: String,
}

/// One scope's part of the page: its table and figures.
#[derive(Clone, Debug)]
pub struct Section {
    /// The HTML id to link to.
    pub id: String,
    /// The heading.
    pub title: String,
    /// The summary table's rows.
    pub summary: Vec<SummaryRow>,
    /// Figures shown open.
    pub figures: Vec<Figure>,
    /// Figures behind a "details" toggle (the single metric figures).
    pub more: Vec<Figure>,
    /// Figures at print size (`--preset`), behind their own toggle; empty without a preset.
    pub paper: Vec<Figure>,
    /// The section's folder in the report, where all its figures are saved.
    pub folder: String,
    /// The comparisons across lockboxes, after the table (HTML; empty but for the pooled scope).
    pub across: String,
}

/// Escapes text for HTML content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// An SVG document made fit to sit inside HTML: no XML namespace URL (the HTML parser puts
/// `<svg>` in the SVG namespace itself, and the page must not name any http: address).
pub(crate) fn inline_svg(svg: &str, label: &str) -> String {
    let svg = svg.trim_start_matches(|c: char| c.is_whitespace());
    let svg = svg.trim_start_matches("<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    svg.replacen(
        " xmlns=\"http://www.w3.org/2000/svg\"",
        &format!(" role=\"img\" aria-label=\"{}\"", escape(label)),
        1,
    )
}

pub(crate) const CSS: &str = r#"
body { font-family: "DejaVu Sans", "Liberation Sans", Arial, sans-serif; font-size: 15px;
       line-height: 1.45; color: #222; margin: 0 auto; padding: 16px 28px 60px; max-width: 1500px; }
h1 { font-size: 26px; margin: 8px 0 4px; }
h2 { font-size: 20px; margin: 34px 0 8px; border-bottom: 1px solid #ccc; padding-bottom: 3px; }
h3 { font-size: 17px; margin: 22px 0 6px; }
.description { font-size: 16px; max-width: 70em; }
.facts { color: #444; }
nav a { margin-right: 14px; }
.warnings { background: #fff4e0; border: 1px solid #e0b060; padding: 6px 14px; }
table { border-collapse: collapse; margin: 8px 0; }
th, td { border: 1px solid #ccc; padding: 4px 10px; text-align: right; }
th { background: #f2f2f2; }
td.name, th.name { text-align: left; }
tr.prior th { text-align: left; background: #e6e6e6; }
td.best { font-weight: bold; background: #d9f0d3; }
td.tied { background: #ecf7e8; }
td.bound { color: #555; font-style: italic; }
.swatch { display: inline-block; width: 12px; height: 12px; margin-right: 6px;
          vertical-align: -1px; border-radius: 2px; }
.dim { color: #666; font-size: 13px; }
figure { margin: 12px 0 24px; }
figure svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #555; font-size: 13px; }
details { margin: 8px 0; }
summary { cursor: pointer; font-weight: bold; }
pre { background: #f6f6f6; padding: 8px; overflow-x: auto; font-size: 13px; }
"#;

fn figure_html(f: &Figure) -> String {
    format!(
        "<figure>\n{}\n<figcaption>{} <span class=\"dim\">(also saved as {})</span></figcaption>\n</figure>\n",
        inline_svg(&f.svg, &f.caption),
        escape(&f.caption),
        escape(&f.file)
    )
}

/// A section's table and figures, under a heading if `heading` (not inside a `<details>`,
/// whose summary already is the title).
fn section_html(s: &Section, palette: &Palette, heading: bool, joints: &str) -> String {
    let mut html = if heading {
        format!("<h2 id=\"{}\">{}</h2>\n", escape(&s.id), escape(&s.title))
    } else {
        String::new()
    };
    html.push_str(&summary_table(&s.summary, palette, joints));
    html.push_str(&s.across);
    for f in &s.figures {
        html.push_str(&figure_html(f));
    }
    if !s.more.is_empty() {
        html.push_str("<details>\n<summary>Each metric and prior as its own figure</summary>\n");
        for f in &s.more {
            html.push_str(&figure_html(f));
        }
        html.push_str("</details>\n");
    } else {
        let _ = writeln!(
            html,
            "<p class=\"dim\">Each metric and prior as its own figure: {}/&lt;metric&gt;-&lt;prior&gt;.svg in the report folder.</p>",
            escape(&s.folder)
        );
    }
    if !s.paper.is_empty() {
        html.push_str(
            "<details class=\"paper\">\n<summary>Paper figures (at print size; fonts in points)</summary>\n",
        );
        for f in &s.paper {
            html.push_str(&figure_html(f));
        }
        html.push_str("</details>\n");
    }
    html
}

/// A manifest value in one line for the facts list.
fn short_value(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => "none".into(),
        other => other.to_string(),
    }
}

fn manifest_html(results: &Results) -> String {
    let m = &results.manifest;
    let mut html = String::from("<h2 id=\"manifest\">Sweep</h2>\n<table>\n");
    for (key, value) in &m.all {
        if matches!(key.as_str(), "name" | "description" | "lockboxes")
            || matches!(value, Value::Array(a) if a.len() > 12)
            || matches!(value, Value::Object(_))
        {
            continue;
        }
        let shown = match value {
            Value::Array(items) => items.iter().map(short_value).collect::<Vec<_>>().join(", "),
            other => short_value(other),
        };
        let _ = writeln!(
            html,
            "<tr><th class=\"name\">{}</th><td class=\"name\">{}</td></tr>",
            escape(key),
            escape(&shown)
        );
    }
    html.push_str("</table>\n<h3>Lockboxes</h3>\n<table>\n<tr><th class=\"name\">name</th><th class=\"name\">family</th><th>joints</th><th class=\"name\">layout</th></tr>\n");
    for l in &results.lockboxes {
        let _ = writeln!(
            html,
            "<tr><td class=\"name\">{}</td><td class=\"name\">{}</td><td>{}</td><td class=\"name\">{}</td></tr>",
            escape(&l.name),
            escape(&l.family),
            l.joints.map_or("–".into(), |j| j.to_string()),
            escape(l.path.as_deref().unwrap_or("–"))
        );
    }
    html.push_str("</table>\n<details>\n<summary>manifest.json as written</summary>\n<pre>");
    let pretty = serde_json::to_string_pretty(&Value::Object(m.all.clone())).unwrap_or_default();
    html.push_str(&escape(&pretty));
    html.push_str("</pre>\n</details>\n");
    html
}

const HOW_TO_READ: &str = r#"<h2 id="reading">How to read this report</h2>
<ul>
<li>Each line is the mean of a metric over a strategy's trials after each action (step 0 is
before the first action). The shaded band is the 95% confidence interval of that mean:
mean ± t<sub>0.975, n−1</sub>·s/√n with s the sample standard deviation over the n trials
(Student t). Where bands do not overlap, the difference is unlikely to be chance; with one trial
there is no band.</li>
<li>Numbers in brackets are 95% intervals (Wilson's for a success rate, a seeded bootstrap for
a median), ± the Student-t interval of a mean. A mark on green is the best of its column or a
row a paired test cannot tell from it; bold only when the best stands alone. "Across
lockboxes" compares each pair of strategies head to head (reports/README.md, "Comparisons").</li>
<li>kl_truth and entropy are in nats; correct, not_opened and classified count joints; a step is
one action.</li>
<li>kl_truth is ∞ when the belief gives the truth probability 0. Such values are left out of the
plotted means and counted in the figure; in the table a final KL with any ∞ reads ∞ (its true
mean) with the count, and is never marked best.</li>
<li>Steps to open: one dot per trial; trials that never opened the box sit in the grey
"not opened" column with their count. The median counts them as +∞.</li>
<li>Trials that stopped with an error are listed in the warnings and left out of everything
else. "All lockboxes" pools every trial of a strategy and prior across lockboxes.</li>
<li>A bound (role <code>bound</code> in trials.csv, such as the oracle) is given the ground
truth: it is drawn grey and dashed. For steps to open it is a reference, labelled (bound) and not
ranked; on the learning metrics it is a policy like the others, ranked with them.</li>
<li>kl_truth, correct and classified need the truth. Trials run against a robot whose truth is
unknown have none: they are left out of those means and bands, and the table says "no truth".</li>
</ul>
"#;

/// The whole page.
pub fn page(
    results: &Results,
    palette: &Palette,
    main: &Section,
    breakdowns: &[(String, Vec<Section>)],
) -> String {
    let m = &results.manifest;
    let finished = results
        .trials
        .iter()
        .filter(|t| t.finished().is_some())
        .count();
    let joints = if results.per_joint {
        "fraction of joints"
    } else {
        "joints"
    };
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>lockbox report: {}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
        escape(&m.name)
    );
    let _ = writeln!(html, "<h1>lockbox report: {}</h1>", escape(&m.name));
    let _ = writeln!(
        html,
        "<p class=\"description\">{}</p>",
        escape(&m.description)
    );
    let _ = writeln!(
        html,
        "<p class=\"facts\">{} lockboxes · priors: {} · strategies: {} · {} trials</p>",
        results.lockboxes.len(),
        escape(&results.priors.join(", ")),
        escape(
            &main
                .summary
                .iter()
                .fold(Vec::<&str>::new(), |mut v, r| {
                    if !v.contains(&r.strategy.as_str()) {
                        v.push(&r.strategy);
                    }
                    v
                })
                .join(", ")
        ),
        finished
    );
    if results.per_joint {
        html.push_str(
            "<p class=\"facts\">correct, not_opened and classified are shown as fractions of \
             each box's joints (0 … 1; --per-joint), divided trial by trial before any mean.</p>\n",
        );
    }
    html.push_str("<nav><a href=\"#summary\">summary</a>");
    if results.models.len() <= 1 {
        html.push_str("<a href=\"#across\">across lockboxes</a>");
        html.push_str("<a href=\"#by-lockbox\">lockbox × strategy</a>");
    }
    for (i, (heading, _)) in breakdowns.iter().enumerate() {
        let _ = write!(html, "<a href=\"#breakdown-{i}\">{}</a>", escape(heading));
    }
    html.push_str("<a href=\"#manifest\">sweep</a><a href=\"#reading\">how to read</a></nav>\n");
    if !results.warnings.is_empty() {
        html.push_str("<div class=\"warnings\"><p><b>Warnings</b></p><ul>\n");
        for w in &results.warnings {
            let _ = writeln!(html, "<li>{}</li>", escape(w));
        }
        html.push_str("</ul></div>\n");
    }
    html.push_str(&section_html(main, palette, true, joints));
    // With a model axis the models would be pooled in each cell: left out there.
    if results.models.len() <= 1 {
        html.push_str(&crate::matrix::matrix_html(results, palette));
    }
    for (i, (heading, sections)) in breakdowns.iter().enumerate() {
        let _ = writeln!(html, "<h2 id=\"breakdown-{i}\">{}</h2>", escape(heading));
        for s in sections {
            let _ = writeln!(
                html,
                "<details id=\"{}\">\n<summary>{}</summary>",
                escape(&s.id),
                escape(&s.title)
            );
            html.push_str(&section_html(s, palette, false, joints));
            html.push_str("</details>\n");
        }
    }
    html.push_str(&manifest_html(results));
    html.push_str(HOW_TO_READ);
    html.push_str("</body>\n</html>\n");
    html
}
