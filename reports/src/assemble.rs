//! From loaded results to the report's files: which figures exist, their names, the page.

use std::collections::HashMap;

use crate::aggregate::{curve_set, summary, Scope};
use crate::compare::marks::mark;
use crate::compare::page::across;
use crate::error::ReportError;
use crate::html::{page, Figure, Section};
use crate::load::Results;
use crate::metric::Metric;
use crate::palette::Palette;
use crate::plot::{
    metric_figure, metric_grid, paper_metric_figure, paper_steps_figure, prior_phrase,
    small_multiples, steps_figure, tradeoff_figure, PaperStyle,
};
use crate::summary_csv::summary_csv;
use crate::{Breakdown, ReportOptions};

/// The first table of the page as CSV, beside `index.html` (`summary_csv`).
pub(crate) const SUMMARY_CSV: &str = "summary.csv";

/// The comparisons across lockboxes (IQM, probability of improvement) as CSV.
pub(crate) const COMPARISON_CSV: &str = "comparison.csv";

/// The performance profiles as CSV.
pub(crate) const PROFILES_CSV: &str = "profiles.csv";

/// A file of the report: its path inside the report folder and its contents.
pub(crate) struct ReportFile {
    pub(crate) path: String,
    pub(crate) contents: String,
}

/// File-name-safe names that stay distinct: `serial 4` → `serial_4`, a second `serial_4` → `serial_4-2`.
#[derive(Default)]
pub(crate) struct Slugs {
    given: HashMap<String, String>,
}

impl Slugs {
    /// The file-name-safe name of `name`, the same each time it is asked for.
    pub(crate) fn slug(&mut self, name: &str) -> String {
        if let Some(s) = self.given.get(name) {
            return s.clone();
        }
        let base: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let base = if base.is_empty() || base.starts_with('.') {
            format!("_{base}")
        } else {
            base
        };
        let mut slug = base.clone();
        let mut k = 2;
        while self.given.values().any(|s| s == &slug) {
            slug = format!("{base}-{k}");
            k += 1;
        }
        self.given.insert(name.to_owned(), slug.clone());
        slug
    }
}

/// Collects the report's files while sections are built.
struct Builder<'a> {
    results: &'a Results,
    palette: Palette,
    /// Prior names as they appear in file names, the same in every folder.
    prior_slugs: Slugs,
    files: Vec<ReportFile>,
    /// Whether the pooled section also draws small multiples (`--small-multiples`).
    small_multiples: bool,
}

impl Builder<'_> {
    /// Saves a figure as a file and returns it for the page.
    fn add(&mut self, path: String, caption: String, svg: String) -> Figure {
        self.files.push(ReportFile {
            path: path.clone(),
            contents: svg.clone(),
        });
        Figure {
            caption,
            file: path,
            svg,
        }
    }

    /// The figures and table of one scope, as files under `folder` and as a page section.
    ///
    /// The single-metric figures go on the page only if `inline_singles`: in per-family and
    /// per-lockbox sections they would double the page's size for figures the grid already shows.
    fn section(
        &mut self,
        scope: &Scope,
        folder: &str,
        id: String,
        title: String,
        inline_singles: bool,
        paper_style: Option<&PaperStyle>,
    ) -> Result<Section, ReportError> {
        let set = curve_set(self.results, scope);
        let mut rows = summary(self.results, scope);
        mark(self.results, scope, &mut rows, &self.palette);
        let path = format!("{folder}/grid.svg");
        let svg = metric_grid(&path, &set, &self.palette)?;
        let grid = self.add(
            path,
            format!("All five metrics by prior, {}", scope.label()),
            svg,
        );
        let path = format!("{folder}/steps-to-open.svg");
        let svg = steps_figure(
            &path,
            &scope.label(),
            &set.priors,
            &rows,
            set.max_steps,
            &self.palette,
        )?;
        let steps = self.add(
            path,
            format!("Steps to open by strategy and prior, {}", scope.label()),
            svg,
        );
        let mut more = Vec::new();
        // Opening against learning (plot/tradeoff.rs): in the pooled section only.
        let path = format!("{folder}/tradeoff.svg");
        let tradeoff = if inline_singles {
            tradeoff_figure(&path, &scope.label(), &set.priors, &rows, &self.palette)?
        } else {
            None
        };
        if let Some(svg) = tradeoff {
            let caption = format!("Opening against learning by policy, {}", scope.label());
            more.push(self.add(path, caption, svg));
        }
        for prior in &set.priors {
            let prior_slug = self.prior_slugs.slug(prior);
            for metric in Metric::ALL {
                let path = format!("{folder}/{}-{prior_slug}.svg", metric.column());
                let svg = metric_figure(&path, &set, metric, prior, &self.palette)?;
                let caption = format!(
                    "{} under {}, {}",
                    metric.column(),
                    prior_phrase(prior),
                    scope.label()
                );
                let figure = self.add(path, caption, svg);
                if inline_singles {
                    more.push(figure);
                }
                if inline_singles && self.small_multiples {
                    let path = format!("{folder}/multiples/{}-{prior_slug}.svg", metric.column());
                    let svg = small_multiples(&path, &set, metric, prior, &self.palette)?;
                    let caption = format!(
                        "{} under {}, {}: a panel per strategy",
                        metric.column(),
                        prior_phrase(prior),
                        scope.label()
                    );
                    more.push(self.add(path, caption, svg));
                }
            }
        }
        let mut paper = Vec::new();
        if let Some(style) = paper_style {
            for prior in &set.priors {
                let prior_slug = self.prior_slugs.slug(prior);
                for metric in Metric::ALL {
                    let path = format!("paper/{}-{prior_slug}.svg", metric.column());
                    let svg =
                        paper_metric_figure(&path, &set, metric, prior, &self.palette, style)?;
                    let caption = format!(
                        "{} under {}, {}, {} in wide",
                        metric.column(),
                        prior_phrase(prior),
                        scope.label(),
                        style.width_in
                    );
                    paper.push(self.add(path, caption, svg));
                }
                let path = format!("paper/steps-to-open-{prior_slug}.svg");
                let svg =
                    paper_steps_figure(&path, prior, &rows, set.max_steps, &self.palette, style)?;
                let caption = format!(
                    "steps to open under {}, {}, {} in wide",
                    prior_phrase(prior),
                    scope.label(),
                    style.width_in
                );
                paper.push(self.add(path, caption, svg));
            }
        }
        Ok(Section {
            id,
            title,
            summary: rows,
            figures: vec![grid, steps],
            more,
            paper,
            folder: folder.to_owned(),
            across: String::new(),
        })
    }
}

/// The scopes of one breakdown, each with its name.
fn breakdown_scopes(results: &Results, by: Breakdown) -> Vec<(Scope, String)> {
    match by {
        Breakdown::Family => {
            let mut families: Vec<String> = Vec::new();
            for l in &results.lockboxes {
                if !families.contains(&l.family) {
                    families.push(l.family.clone());
                }
            }
            families
                .into_iter()
                .map(|f| (Scope::Family(f.clone()), f))
                .collect()
        }
        Breakdown::Lockbox => results
            .lockboxes
            .iter()
            .map(|l| (Scope::Lockbox(l.name.clone()), l.name.clone()))
            .collect(),
    }
}

/// Every file of the report: the figures, `summary.csv`, index.html last.
pub(crate) fn report_files(
    results: &Results,
    options: &ReportOptions,
    structure: &crate::structure::section::StructureData,
) -> Result<Vec<ReportFile>, ReportError> {
    if results.models.len() > 1 {
        return model_facets(results, options);
    }
    let mut builder = Builder {
        results,
        palette: Palette::new(&results.strategies, &results.bounds),
        prior_slugs: Slugs::default(),
        files: Vec::new(),
        small_multiples: options.small_multiples,
    };
    let title = match results.models.first() {
        Some(model) => format!("All lockboxes, model {model}"),
        None => "All lockboxes".into(),
    };
    let mut main = builder.section(
        &Scope::All,
        "all",
        "summary".into(),
        title,
        true,
        options.paper.as_ref(),
    )?;
    // The comparisons across lockboxes: a section after the pooled table, and its files.
    let across = across(results, &builder.palette)?;
    main.across = across.html;
    let across_files = [
        (across.figure.0, across.figure.1),
        (COMPARISON_CSV.into(), across.comparison_csv),
        (PROFILES_CSV.into(), across.profiles_csv),
    ]
    .map(|(path, contents)| ReportFile { path, contents });
    let mut breakdowns = Vec::new();
    for &by in &options.breakdowns {
        let (heading, kind) = match by {
            Breakdown::Family => ("By family", "family"),
            Breakdown::Lockbox => ("By lockbox", "lockbox"),
        };
        let mut slugs = Slugs::default();
        let mut sections = Vec::new();
        for (scope, name) in breakdown_scopes(results, by) {
            let slug = slugs.slug(&name);
            sections.push(builder.section(
                &scope,
                &format!("{kind}/{slug}"),
                format!("{kind}-{slug}"),
                scope.label(),
                false,
                None,
            )?);
        }
        breakdowns.push((heading.to_owned(), sections));
    }
    let (structure, structure_html) =
        crate::structure::section::structure_section(results, options, structure);
    let index = page(
        results,
        &builder.palette,
        &main,
        &breakdowns,
        &structure_html,
    );
    let mut files = builder.files;
    files.extend(structure);
    files.push(ReportFile {
        path: SUMMARY_CSV.into(),
        contents: summary_csv(&main.summary, &builder.palette),
    });
    files.extend(across_files);
    files.push(ReportFile {
        path: "index.html".into(),
        contents: index,
    });
    Ok(files)
}

/// The report of a sweep with a model axis: one facet (section) per belief model, each with
/// its own figures and table under `model/<model>/`, and a first table that compares every
/// model, with a model column. The facets take the place of the family and lockbox
/// breakdowns, which are not drawn for such a sweep (`_options`).
fn model_facets(
    results: &Results,
    _options: &ReportOptions,
) -> Result<Vec<ReportFile>, ReportError> {
    let palette = Palette::new(&results.strategies, &results.bounds);
    let mut files = Vec::new();
    let mut slugs = Slugs::default();
    let mut sections = Vec::new();
    let mut all_rows = Vec::new();
    for model in &results.models {
        let facet = results.only_model(model);
        let mut builder = Builder {
            results: &facet,
            palette: palette.clone(),
            prior_slugs: Slugs::default(),
            files: Vec::new(),
            small_multiples: false,
        };
        let slug = slugs.slug(model);
        let section = builder.section(
            &Scope::All,
            &format!("model/{slug}"),
            format!("model-{slug}"),
            format!("Model {model}, all lockboxes"),
            false,
            None,
        )?;
        all_rows.extend(section.summary.iter().cloned().map(|mut r| {
            r.model = Some(model.clone());
            r
        }));
        files.extend(builder.files);
        sections.push(section);
    }
    // Rows grouped by prior, then in model order, then strategy order.
    let priors = &results.priors;
    all_rows.sort_by_key(|r| priors.iter().position(|p| *p == r.prior));
    mark(results, &Scope::All, &mut all_rows, &palette);
    let first = &sections[0];
    let main = Section {
        id: "summary".into(),
        title: format!(
            "All lockboxes: {} belief models compared (figures: model {})",
            results.models.len(),
            results.models[0]
        ),
        summary: all_rows,
        figures: first.figures.clone(),
        more: Vec::new(),
        paper: Vec::new(),
        folder: first.folder.clone(),
        across: String::new(),
    };
    let breakdowns = vec![("By model".to_owned(), sections)];
    let index = page(results, &palette, &main, &breakdowns, "");
    files.push(ReportFile {
        path: SUMMARY_CSV.into(),
        contents: summary_csv(&main.summary, &palette),
    });
    files.push(ReportFile {
        path: "index.html".into(),
        contents: index,
    });
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::Slugs;

    #[test]
    fn slugs_are_safe_and_distinct() {
        let mut s = Slugs::default();
        assert_eq!(s.slug("serial-4"), "serial-4");
        assert_eq!(s.slug("a b"), "a_b");
        assert_eq!(s.slug("a/b"), "a_b-2");
        assert_eq!(s.slug("a b"), "a_b");
        assert_eq!(s.slug(".."), "_..");
    }
}
