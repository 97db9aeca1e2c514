//! The report's section on structure: each lockbox drawn, what each strategy learned of it
//! (when the sweep traced its beliefs), and where the truth lies outside a belief's model.

use std::fmt::Write as _;
use std::path::Path;

use super::explore::{explore_page, read_trials, TrialId};
use super::learned::{chosen_steps, learned_figure, LearnedStructure};
use super::svg::{draw_box, BoxState};
use crate::assemble::{ReportFile, Slugs};
use crate::error::ReportError;
use crate::html::escape;
use crate::load::Results;
use crate::ReportOptions;

/// What the structure section draws besides the layouts, read from the results folders.
#[derive(Default)]
pub(crate) struct StructureData {
    /// The learned structure, when the folders traced beliefs.
    learned: Option<LearnedStructure>,
    /// Explorer pages of a sample of trials: their id and page.
    explorers: Vec<(TrialId, String)>,
}

/// How many lockboxes get explorer pages in a report: trial 0 of every strategy under the
/// first prior, on the first lockboxes drawn.
const EXPLORED_LOCKBOXES: usize = 3;

/// Reads what the section needs: the learned structure and the sample's explorer pages.
pub(crate) fn read(
    dirs: &[&Path],
    results: &Results,
    options: &ReportOptions,
) -> Result<StructureData, ReportError> {
    Ok(StructureData {
        learned: read_learned(dirs, results, options)?,
        explorers: explorers(dirs, results, options)?,
    })
}

/// The explorer pages of the sample: only for one folder whose names the report shows as
/// they are (no --label), without a model axis.
fn explorers(
    dirs: &[&Path],
    results: &Results,
    options: &ReportOptions,
) -> Result<Vec<(TrialId, String)>, ReportError> {
    let ([dir], [], true) = (dirs, options.labels.as_slice(), results.models.len() <= 1) else {
        return Ok(Vec::new());
    };
    let Some(prior) = results.priors.first() else {
        return Ok(Vec::new());
    };
    let graphs: Vec<_> = results
        .lockboxes
        .iter()
        .filter_map(|l| options.layouts.iter().find(|g| g.name == l.name))
        .take(EXPLORED_LOCKBOXES)
        .collect();
    let ids: Vec<TrialId> = results
        .trials
        .iter()
        .filter(|t| t.index == 0 && t.prior == *prior && t.finished().is_some())
        .filter(|t| graphs.iter().any(|g| g.name == t.lockbox))
        .map(|t| TrialId {
            lockbox: t.lockbox.clone(),
            prior: t.prior.clone(),
            strategy: t.strategy.clone(),
            trial: 0,
        })
        .collect();
    if ids.is_empty() {
        return Ok(Vec::new());
    }
    let traces = read_trials(dir, &ids)?;
    Ok(ids
        .into_iter()
        .zip(traces)
        .filter_map(|(id, trace)| {
            let graph = graphs.iter().find(|g| g.name == id.lockbox)?;
            let page = explore_page(graph, &id, &trace, &[]);
            Some((id, page))
        })
        .collect())
}

/// The learned structure of the folders' `beliefs.csv` (the first folder that has one; `None`
/// without any, or for a sweep with a model axis, whose beliefs would pool models).
fn read_learned(
    dirs: &[&Path],
    results: &Results,
    options: &ReportOptions,
) -> Result<Option<LearnedStructure>, ReportError> {
    if options.layouts.is_empty() || results.models.len() > 1 {
        return Ok(None);
    }
    let steps = results
        .trials
        .iter()
        .filter_map(|t| t.finished().map(|f| f.steps as usize))
        .max()
        .unwrap_or(0);
    let rename = |name: &str| {
        options
            .labels
            .iter()
            .find(|(old, _)| old == name)
            .map_or_else(|| name.to_owned(), |(_, new)| new.clone())
    };
    let mut learned: Option<LearnedStructure> = None;
    for dir in dirs {
        let path = dir.join(lockbox_results::BELIEFS_FILE);
        if !path.is_file() {
            continue;
        }
        let part = LearnedStructure::read(&path, &chosen_steps(steps), &rename)?;
        match &mut learned {
            None => learned = Some(part),
            Some(all) => {
                for (key, weights) in part.cells {
                    all.cells.entry(key).or_insert(weights);
                }
            }
        }
    }
    Ok(learned)
}

/// The belief's largest parent set, from a prior's label (`… (parents=2)`; 1 without).
fn parents_of(prior: &str) -> usize {
    prior
        .rsplit_once("(parents=")
        .and_then(|(_, rest)| rest.strip_suffix(')'))
        .and_then(|k| k.parse().ok())
        .unwrap_or(1)
}

/// The section's figures (under `structure/`) and its HTML.
pub(crate) fn structure_section(
    results: &Results,
    options: &ReportOptions,
    data: &StructureData,
) -> (Vec<ReportFile>, String) {
    let learned = data.learned.as_ref();
    let mut files = Vec::new();
    let mut html = String::new();
    if options.layouts.is_empty() && options.layout_notes.is_empty() {
        return (files, html);
    }
    html.push_str("<h2 id=\"structure\">The boxes, and what was learned of them</h2>\n");
    html.push_str(
        "<p>Each lockbox as a graph: an arrow from each locker to its target, labelled with the \
         locker's positions that lock it. With <code>--trace-belief</code>, each strategy's \
         learned structure beside it: every locker → target edge at the mean posterior \
         probability over the trials, at a few steps and at the end.</p>\n",
    );
    for note in &options.layout_notes {
        let _ = writeln!(html, "<p class=\"warnings\">{}</p>", escape(note));
    }
    if learned.is_none() && !options.layouts.is_empty() {
        html.push_str(
            "<p>No <code>beliefs.csv</code> in the results: run the sweep with \
             <code>--trace-belief</code> to see what each strategy learned.</p>\n",
        );
    }
    let strategies = &results.strategies;
    let (mut slugs, mut prior_slugs, mut strategy_slugs) =
        (Slugs::default(), Slugs::default(), Slugs::default());
    for lockbox in &results.lockboxes {
        let Some(graph) = options.layouts.iter().find(|g| g.name == lockbox.name) else {
            continue;
        };
        let slug = slugs.slug(&graph.name);
        let _ = writeln!(
            html,
            "<details class=\"structure\" id=\"structure-{slug}\"><summary>{}</summary>",
            escape(&graph.name)
        );
        let pages: Vec<String> = data
            .explorers
            .iter()
            .filter(|(id, _)| id.lockbox == graph.name)
            .map(|(id, page)| {
                let path = format!("explore/{slug}-{}.html", strategy_slugs.slug(&id.strategy));
                let link = format!("<a href=\"{path}\">{}</a>", escape(&id.strategy));
                files.push(ReportFile {
                    path,
                    contents: page.clone(),
                });
                link
            })
            .collect();
        if !pages.is_empty() {
            let _ = writeln!(
                html,
                "<p>Step through trial 0 under {} (lockbox explore): {}</p>",
                escape(&crate::plot::prior_phrase(&results.priors[0])),
                pages.join(" · ")
            );
        }
        let path = format!("structure/{slug}.svg");
        let svg = draw_box(graph, &BoxState::default());
        let _ = writeln!(
            html,
            "<figure>{}<figcaption>{} <a href=\"{path}\">{path}</a></figcaption></figure>",
            super::inline(&svg),
            escape(&graph.description)
        );
        files.push(ReportFile {
            path,
            contents: svg,
        });
        for prior in &results.priors {
            let parents = parents_of(prior);
            let outside: Vec<&str> = (0..graph.joints.len())
                .filter(|&j| graph.lockers(j).len() > parents)
                .map(|j| graph.joints[j].name.as_str())
                .collect();
            if !outside.is_empty() {
                let _ = writeln!(
                    html,
                    "<p class=\"notice\">Under {}: the truth lies outside the belief's \
                     model — {} {} more lockers than parents = {parents} can name. kl_truth and \
                     classified then count any one true locker as right (they say whether a \
                     real locker was found, not the structure); correct compares models on \
                     equal terms.</p>",
                    escape(&crate::plot::prior_phrase(prior)),
                    escape(&outside.join(", ")),
                    if outside.len() == 1 { "has" } else { "have" }
                );
            }
            let Some(learned) = learned else { continue };
            let Some(svg) = learned_figure(graph, prior, strategies, learned) else {
                continue;
            };
            let prior_slug = prior_slugs.slug(prior);
            let path = format!("structure/{slug}-learned-{prior_slug}.svg");
            let _ = writeln!(
                html,
                "<figure>{}<figcaption>What each strategy learned of {} under {}: \
                 <a href=\"{path}\">{path}</a></figcaption></figure>",
                super::inline(&svg),
                escape(&graph.name),
                escape(&crate::plot::prior_phrase(prior))
            );
            files.push(ReportFile {
                path,
                contents: svg,
            });
        }
        html.push_str("</details>\n");
    }
    (files, html)
}

#[cfg(test)]
mod tests {
    use super::parents_of;

    #[test]
    fn parents_come_from_the_prior_label() {
        assert_eq!(parents_of("uniform"), 1);
        assert_eq!(parents_of("uniform (parents=2)"), 2);
        assert_eq!(parents_of("prior_rbf(l=0.5) (parents=3)"), 3);
    }
}
