//! The report's section on structure: each lockbox drawn, what each strategy learned of it
//! (when the sweep traced its beliefs), and where the truth lies outside a belief's model.

use std::fmt::Write as _;
use std::path::Path;

use super::learned::{chosen_steps, learned_figure, LearnedStructure};
use super::svg::{draw_box, BoxState};
use crate::assemble::ReportFile;
use crate::error::ReportError;
use crate::html::escape;
use crate::load::Results;
use crate::ReportOptions;

/// The learned structure of the folders' `beliefs.csv` (the first folder that has one; `None`
/// without any, or for a sweep with a model axis, whose beliefs would pool models).
pub(crate) fn read_learned(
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
    learned: Option<&LearnedStructure>,
) -> (Vec<ReportFile>, String) {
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
    for lockbox in &results.lockboxes {
        let Some(graph) = options.layouts.iter().find(|g| g.name == lockbox.name) else {
            continue;
        };
        let slug: String = graph
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let _ = writeln!(
            html,
            "<details class=\"structure\" id=\"structure-{slug}\"><summary>{}</summary>",
            escape(&graph.name)
        );
        let path = format!("structure/{slug}.svg");
        let svg = draw_box(graph, &BoxState::default());
        let _ = writeln!(
            html,
            "<figure>{svg}<figcaption>{} <a href=\"{path}\">{path}</a></figcaption></figure>",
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
            let prior_slug: String = prior
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let path = format!("structure/{slug}-learned-{prior_slug}.svg");
            let _ = writeln!(
                html,
                "<figure>{svg}<figcaption>What each strategy learned of {} under {}: \
                 <a href=\"{path}\">{path}</a></figcaption></figure>",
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
